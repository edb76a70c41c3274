//! The toy's commands: `analyze toy` (its planned cycles) and `simulate toy` (reset after
//! reset from a start next to one of them, against the closed-form return map v ↦ v sin v).

use crate::verbs::{Loader, load_own};
use anyhow::{Context, Result, bail};
use nalgebra::Vector2;

use super::model::ToySystem;
use super::planner::plan_toy_cycle;
use crate::dynamics::{HybridSim, SimOptions, StepOutcome};

/// `analyze toy`: the planner's cycles θ̇+ = 2πn + π/2, n = 0..5, and their stability.
pub fn analyze(json: bool) -> Result<()> {
    let mut cycles = Vec::new();
    for n in 0..=5 {
        // A guess a quarter turn away from the answer: the planner must find it.
        let guess = 2.0 * std::f64::consts::PI * n as f64 + 1.2;
        cycles.push(plan_toy_cycle(n, guess).with_context(|| format!("toy cycle n = {n}"))?);
    }
    if json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({ "cycles": cycles }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Toy system: theta'' + theta = 0 on theta > 0; at theta = 0: dtheta+ = dtheta- sin(dtheta-)"
    );
    crate::outln!(
        "  n  dtheta+ (planner)   2 pi n + pi/2       |diff|     residual   min sing. val.  P'(v*)     P''(v*)"
    );
    for c in &cycles {
        crate::outln!(
            "  {}  {:<18.12} {:<18.12} {:.1e}    {:.1e}    {:.1e}         {:.6}   {:.4}",
            c.n,
            c.theta_dot_plus,
            c.analytic,
            (c.theta_dot_plus - c.analytic).abs(),
            c.residual,
            c.smallest_singular_value,
            c.multiplier,
            c.second_derivative
        );
    }
    if let Some(c) = cycles.first() {
        crate::outln!("  stability: {}", c.verdict);
    }
    Ok(())
}

/// One reset of `simulate toy`.
#[derive(Clone, Copy, Debug, serde::Serialize)]
struct Reset {
    /// The reset's number (1, 2, …).
    reset: usize,
    /// When it happened, s.
    t_s: f64,
    /// θ̇ just before it, rad/s.
    v_minus_rad_s: f64,
    /// θ̇ just after it, rad/s.
    v_plus_rad_s: f64,
    /// The closed-form return map's image of the previous θ̇+, v sin v, rad/s.
    map_rad_s: f64,
    /// θ̇+ − v* of the chosen cycle, rad/s.
    distance_rad_s: f64,
}

/// `simulate toy`: from (0, v*_n + δv), `steps` resets (or until the motion leaves θ ≥ 0 or
/// dies out), each against the return map v ↦ v sin v.
fn simulate(a: &SimulateArgs, load: Loader) -> Result<()> {
    let settings: super::ToySettings = match &a.scenario {
        Some(name) => {
            let sc = load_own(load, name, &super::SYSTEM)?;
            sc.config()
        }
        None => super::ToySettings::default(),
    };
    let cycle_n = a.cycle.unwrap_or(settings.cycle_n);
    if cycle_n > super::MAX_CYCLE {
        bail!(
            "--cycle {cycle_n}: the toy's cycles here are n = 0..={}",
            super::MAX_CYCLE
        );
    }
    let mut dv = settings.perturbation_rad_s;
    if let Some(text) = &a.perturb {
        for (name, v) in
            crate::seam::parse_assignments("--perturb", text).map_err(anyhow::Error::msg)?
        {
            match name.as_str() {
                "dv" => dv = v,
                other => bail!("--perturb: unknown name {other:?} (the toy's is dv, rad/s)"),
            }
        }
    }
    if let Some(path) = &a.csv {
        crate::output::check_writable([path.as_path()])?;
    }
    let v_star = ToySystem::cycle_velocity(cycle_n);
    let v0 = v_star + dv;
    if v0 <= 0.0 {
        bail!("v = v* + dv = {v0} rad/s ≤ 0 leaves θ ≥ 0 at once; choose a smaller dv");
    }
    let mut sim = HybridSim::new(
        &ToySystem,
        0.0,
        Vector2::new(0.0, v0),
        SimOptions::with_tol(a.tol),
    )?;
    let mut resets = Vec::with_capacity(a.steps);
    let mut v_prev = v0;
    let mut ended = None;
    while resets.len() < a.steps {
        match sim.step(f64::INFINITY)? {
            StepOutcome::Event(ev) => {
                let r = Reset {
                    reset: resets.len() + 1,
                    t_s: ev.t_s,
                    v_minus_rad_s: ev.pre[1],
                    v_plus_rad_s: ev.post[1],
                    map_rad_s: v_prev * v_prev.sin(),
                    distance_rad_s: ev.post[1] - v_star,
                };
                resets.push(r);
                v_prev = ev.post[1];
                if v_prev <= 1e-9 {
                    ended = Some(if v_prev <= 0.0 {
                        "θ̇+ ≤ 0 sends the motion into θ < 0, where the toy is not defined"
                    } else {
                        "the motion died out at θ = 0 (v ↦ v sin v ≈ v² goes to 0)"
                    });
                    break;
                }
            }
            StepOutcome::InternalStep | StepOutcome::EndTime => {}
        }
    }
    let worst = resets
        .iter()
        .map(|r| (r.v_plus_rad_s - r.map_rad_s).abs())
        .fold(0.0, f64::max);
    if let Some(path) = &a.csv {
        let mut t = crate::table::CsvTable::new(
            crate::output::OutFile::create(path)?,
            &[
                "reset",
                "t_s",
                "v_minus_rad_s",
                "v_plus_rad_s",
                "map_rad_s",
                "distance_rad_s",
            ],
        )?;
        for r in &resets {
            t.row(r)?;
        }
        t.finish()?.commit()?;
    }
    if a.json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "cycle_n": cycle_n,
                "v_star_rad_s": v_star,
                "v0_rad_s": v0,
                "resets": resets,
                "max_map_difference_rad_s": worst,
                "ended": ended,
            }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Toy from v = v* {dv:+} rad/s next to the cycle n = {cycle_n} (v* = 2πn + π/2 = {v_star:.9} rad/s), tol {:e}",
        a.tol
    );
    crate::outln!("  reset  t (s)          dθ/dt+ (rad/s)    v sin v (rad/s)   dθ/dt+ − v*");
    for r in &resets {
        crate::outln!(
            "  {:<5}  {:<13.9}  {:<16.12}  {:<16.12}  {:+.6e}",
            r.reset,
            r.t_s,
            r.v_plus_rad_s,
            r.map_rad_s,
            r.distance_rad_s
        );
    }
    crate::outln!(
        "  the simulated resets agree with the closed-form return map v ↦ v sin v within {worst:.1e} rad/s"
    );
    if let Some(why) = ended {
        crate::outln!("  stopped after reset {}: {why}", resets.len());
    }
    Ok(())
}

/// Options of `simulate toy`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    /// A toy scenario (built-in `toy` or a file): its cycle and δv.
    #[arg(long)]
    scenario: Option<String>,
    /// Resets to simulate (1–1 000 000).
    #[arg(long, value_parser = crate::verbs::count(1, crate::verbs::MAX_STEPS))]
    steps: usize,
    /// The cycle n to start next to (0–3; default: the scenario's).
    #[arg(long)]
    cycle: Option<usize>,
    /// The start's offset from the cycle, `dv=VALUE` (rad/s; default: the scenario's).
    #[arg(long, allow_hyphen_values = true)]
    perturb: Option<String>,
    /// Integration tolerance (rtol = atol).
    #[arg(long, default_value_t = 1e-12)]
    tol: f64,
    /// Write every reset as CSV.
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `analyze toy`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// A toy scenario (the toy has no parameters: the file is only checked).
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The toy's command line.
pub struct ToyCli;

impl crate::verbs::SystemCli for ToyCli {
    fn why_not(&self, verb: crate::verbs::Verb) -> &'static str {
        match verb {
            crate::verbs::Verb::Sweep => {
                "the toy has no parameter to follow: its cycles θ̇+ = 2πn + π/2 are fixed"
            }
            crate::verbs::Verb::Basin => {
                "its section is one-dimensional (θ̇+): `analyze toy` gives each cycle's P′ and P″, which decide its one-sided basin"
            }
            crate::verbs::Verb::Plan => {
                "`analyze toy` plans its cycles (the planning equations, then the simulated check)"
            }
            _ => "not written yet",
        }
    }

    fn id(&self) -> &'static str {
        super::ID
    }

    fn command(&self, verb: crate::verbs::Verb) -> Option<clap::Command> {
        match verb {
            crate::verbs::Verb::Analyze => Some(crate::verbs::command::<AnalyzeArgs>(
                super::ID,
                "The lecture's toy system θ̈ + θ = 0 on θ > 0, θ̇⁺ = θ̇⁻ sin θ̇⁻ at θ = 0: its planned cycles θ̇+ = 2πn + π/2 and their semi-stability.",
            )),
            crate::verbs::Verb::Simulate => Some(crate::verbs::command::<SimulateArgs>(
                super::ID,
                "Reset after reset from v* + δv next to a cycle, each against the closed-form return map v ↦ v sin v.",
            )),
            _ => None,
        }
    }

    fn run(&self, verb: crate::verbs::Verb, m: &clap::ArgMatches, load: Loader) -> Result<()> {
        match verb {
            crate::verbs::Verb::Analyze => {
                let a = crate::verbs::args::<AnalyzeArgs>(m)?;
                if let Some(name) = &a.scenario {
                    load_own(load, name, &super::SYSTEM)?;
                }
                analyze(a.json)
            }
            crate::verbs::Verb::Simulate => simulate(&crate::verbs::args::<SimulateArgs>(m)?, load),
            _ => crate::verbs::unanswered(super::ID, verb),
        }
    }
}
