//! The planned compass's command: `analyze planned-compass [--scenario compass-planned|
//! compass-limping|FILE] [--json]` — the plan the app walks, where each jump lands against
//! γ+, and the closed loop's multipliers next to the zero dynamics' ∏ δ²Ψ.

use crate::verbs::{Loader, load_own};
use anyhow::{Result, bail};

use super::config::PlannedConfig;
use super::plan::plan_view;
use crate::systems::compass::model::CompassBiped;

/// `analyze planned-compass`: plans the scenario's cycle and prints what the app shows.
pub fn analyze(config: &PlannedConfig, jumps: usize, json: bool) -> Result<()> {
    let model = CompassBiped::new(config.params)?;
    let view = plan_view(&model, config, jumps).map_err(anyhow::Error::msg)?;
    if json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "cycle": view.cycle,
                "period_s": view.gait.period_s,
                "gaps": view.gaps,
                "multipliers": view.multipliers,
                "zero_dynamics_multiplier": view.zero_dynamics_multiplier,
                "plan_ms": view.plan_ms,
            }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Planned {}-jump cycle of the actuated compass at ψ = {:.4}° (φ = {:?} of degree {}), computed torque kp = {}, kd = {}",
        jumps,
        config.params.slope_rad.to_degrees(),
        config.basis,
        config.degree,
        crate::systems::compass::planner::ConstraintTorque::KP,
        crate::systems::compass::planner::ConstraintTorque::KD
    );
    crate::outln!(
        "  residual {:.2e} ({} iterations), planned and analysed in {:.0} ms",
        view.cycle.residual,
        view.cycle.iterations,
        view.plan_ms
    );
    for (k, (a, g)) in view.cycle.arcs.iter().zip(&view.gaps).enumerate() {
        let b = a.boundary;
        crate::outln!(
            "  arc {}: theta+ {:+.6}, theta- {:+.6}, dtheta+ {:+.6}, dtheta- {:+.6}; {:.6} s, max |u| {:.3} N·m",
            k + 1,
            b[0],
            b[1],
            b[2],
            b[3],
            a.duration_s,
            a.max_torque_nm
        );
        crate::outln!(
            "         |F(gamma{0}-) - gamma{0}+| = {1:.3e} (own surface), |F(gamma{0}-) - gamma{2}+| = {3:.3e} (next arc)",
            k + 1,
            g.own_gamma_plus,
            (k + 1) % view.cycle.arcs.len() + 1,
            g.next_gamma_plus
        );
    }
    crate::outln!(
        "  simulated cycle: back at the start within {:.2e} after {:.6} s",
        view.cycle.simulated_return_error,
        view.gait.period_s
    );
    let m: Vec<String> = view
        .multipliers
        .iter()
        .map(|m| format!("{:+.9}{:+.1e}i", m[0], m[1]))
        .collect();
    crate::outln!(
        "  closed-loop multipliers (central differences): {}",
        m.join(", ")
    );
    crate::outln!(
        "  zero dynamics prod(delta^2 Psi)              : {:+.9}",
        view.zero_dynamics_multiplier
    );
    Ok(())
}

/// `simulate planned-compass`: the walker the app shows — its live driver, under each arc's
/// computed torque — impact after impact from the cycle's start plus the perturbation; after
/// each full cycle, the distance of x(0+) to the cycle's start.
fn simulate(a: &SimulateArgs, name: &str, load: Loader) -> Result<()> {
    use crate::seam::System;
    use crate::systems::compass::model::CompassState;
    let mut sc = load_own(load, name, &super::SYSTEM)?;
    let mut config: PlannedConfig = sc.systems.get();
    if let Some(text) = &a.perturb {
        for (n, v) in
            crate::seam::parse_assignments("--perturb", text).map_err(anyhow::Error::msg)?
        {
            let k = ["q1", "dq1", "q2", "dq2"]
                .iter()
                .position(|x| *x == n)
                .ok_or_else(|| {
                    anyhow::anyhow!(
                        "--perturb: unknown name {n:?} (the walker's are q1, dq1, q2, dq2)"
                    )
                })?;
            config.perturbation[k] = v;
        }
    }
    sc.systems.set(config);
    // The app's live driver itself, stepped as the app's "step" steps it.
    let mut s = super::SYSTEM.start(sc.kind, &sc.systems);
    s.poll_jobs(true);
    s.reset();
    let frame = |s: &dyn crate::seam::LiveSystem| -> Result<super::PlannedFrame> {
        s.frame()
            .as_any()
            .downcast_ref::<super::PlannedFrame>()
            .cloned()
            .ok_or_else(|| anyhow::anyhow!("not a planned compass"))
    };
    let first = frame(s.as_ref())?;
    let Some(plan) = first.plan.clone() else {
        bail!("no planned cycle: {}", first.plan_error.unwrap_or_default());
    };
    let start = CompassState::from(plan.cycle.arcs[0].start_state);
    let mut rows = Vec::new();
    for _ in 0..a.steps {
        // To x(T−), then across the jump: exactly the app's "step" twice.
        s.step_to_event();
        s.step_to_event();
        let f = frame(s.as_ref())?;
        if f.walker.fallen || f.walker.step_index == 0 {
            bail!("{}", s.status().plain());
        }
        let x = CompassState::from(f.walker.state);
        rows.push(serde_json::json!({
            "impact": f.walker.step_index,
            "t_s": s.t_s(),
            "arc": f.arc + 1,
            "x_plus": f.walker.state,
            "distance_to_start": (f.arc == 0).then(|| (x - start).norm()),
        }));
    }
    if a.json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "period_s": plan.gait.period_s,
                "spectral_radius": plan.gait.spectral_radius,
                "perturbation": config.perturbation,
                "impacts": rows,
            }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Planned {}-jump cycle at ψ = {:.4}° (period {:.6} s), started at its x(0+) plus {:?}",
        first.jumps,
        config.params.slope_rad.to_degrees(),
        plan.gait.period_s,
        config.perturbation
    );
    crate::outln!("  impact  t (s)        now on arc  |x(0+) − x*(0+)| after a full cycle");
    for r in &rows {
        crate::outln!(
            "  {:<6}  {:<11.6}  {:<10}  {}",
            r["impact"].as_u64().unwrap_or(0),
            r["t_s"].as_f64().unwrap_or(f64::NAN),
            r["arc"].as_u64().unwrap_or(0),
            r["distance_to_start"]
                .as_f64()
                .map_or(String::new(), |d| format!("{d:.6e}"))
        );
    }
    let d: Vec<f64> = rows
        .iter()
        .filter_map(|r| r["distance_to_start"].as_f64())
        .collect();
    if let [.., a, b] = d[..] {
        crate::outln!(
            "  the last full cycle shrank the distance by {:.4}; the closed loop's spectral radius (return map, central differences) is {:.4}",
            b / a,
            plan.gait.spectral_radius
        );
    }
    Ok(())
}

/// Options of `simulate planned-compass`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    /// compass-planned (one jump, the default), compass-limping (two jumps) or a file of
    /// either kind.
    #[arg(long)]
    scenario: Option<String>,
    /// Impacts to walk (1–100 000).
    #[arg(long, value_parser = crate::verbs::count(1, 100_000))]
    steps: usize,
    /// Offset of the cycle's start, e.g. `dq1=0.05` (names q1, dq1, q2, dq2; rad, rad/s).
    #[arg(long, allow_hyphen_values = true)]
    perturb: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `analyze planned-compass`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// compass-planned (one jump, the default), compass-limping (two jumps) or a file of
    /// either kind.
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The planned compass's command line.
pub struct PlannedCli;

impl crate::verbs::SystemCli for PlannedCli {
    fn why_not(&self, verb: crate::verbs::Verb) -> &'static str {
        match verb {
            crate::verbs::Verb::Plan => {
                "`analyze` plans its cycle (and `plan --scenario compass` plans from a compass file)"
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
                "The actuated compass on a planned cycle (one jump, or two: the limping gait) under computed torque: the plan, F(γ−) against γ+ per arc, the multipliers by two routes.",
            )),
            crate::verbs::Verb::Simulate => Some(crate::verbs::command::<SimulateArgs>(
                super::ID,
                "Walk the planned cycle impact after impact under each arc's computed torque (the app's live walker), from its start plus a perturbation.",
            )),
            crate::verbs::Verb::Basin => Some(crate::verbs::command::<
                crate::verbs::basin::ReturnsBasinArgs,
            >(
                super::ID,
                "Classify starts on a slice of Γ+ through the planned cycle (default: the rates q̇1, q̇2 just after the strike), each walked once around the cycle at a time under computed torque: converged (in how many), another attractor, fell.",
            )),
            _ => None,
        }
    }

    fn run(&self, verb: crate::verbs::Verb, m: &clap::ArgMatches, load: Loader) -> Result<()> {
        match verb {
            crate::verbs::Verb::Analyze => {
                let a = crate::verbs::args::<AnalyzeArgs>(m)?;
                let name = a.scenario.as_deref().unwrap_or(super::ONE_JUMP.name());
                let sc = load_own(load, name, &super::SYSTEM)?;
                analyze(&sc.systems.get(), super::jumps_of(sc.kind), a.json)
            }
            crate::verbs::Verb::Simulate => {
                let a = crate::verbs::args::<SimulateArgs>(m)?;
                simulate(
                    &a,
                    a.scenario.as_deref().unwrap_or(super::ONE_JUMP.name()),
                    load,
                )
            }
            crate::verbs::Verb::Basin => {
                let a = crate::verbs::args::<crate::verbs::basin::ReturnsBasinArgs>(m)?;
                let name = a.scenario.as_deref().unwrap_or(super::ONE_JUMP.name());
                let sc = load_own(load, name, &super::SYSTEM)?;
                crate::verbs::basin::run_returns(&sc, &a)
            }
            _ => crate::verbs::unanswered(super::ID, verb),
        }
    }
}
