//! `orbitscope analyze kneed`, `simulate kneed`, `sweep kneed` and `basin kneed`: McGeer's walker with knees at Hsu Chen's
//! parameters ([`super::model`]) — its period-1 gait with two impacts per step (knee strike,
//! heel strike) on the post-heel-strike section, the multipliers by two routes, and walks from
//! an offset of the gait.

use crate::verbs::{Loader, load_own};
use anyhow::{Result, bail};
use nalgebra::Vector3;

use super::model::{KneedWalker, find_gait, stride};
use crate::methods::continuation::{NFold, ReturnFamily};
use crate::systems::linkage::scenario::LinkageScenario;

/// Integration tolerance of the kneed walker's commands.
pub(super) const KNEED_TOL: f64 = 1e-12;

/// Options of `analyze kneed`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// The scenario: kneed-walker or a file of that kind (a `[kneed]` section).
    #[arg(long, default_value = "kneed-walker")]
    scenario: String,
    /// Slope, rad (Hsu Chen's: 0.0504).
    #[arg(long, allow_hyphen_values = true)]
    slope_rad: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `simulate kneed`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    /// The scenario: kneed-walker or a file of that kind (a `[kneed]` section).
    #[arg(long, default_value = "kneed-walker")]
    scenario: String,
    /// Slope, rad.
    #[arg(long, allow_hyphen_values = true)]
    slope_rad: Option<f64>,
    /// Strides (each a knee strike and a heel strike; 1–1 000 000).
    #[arg(long, value_parser = crate::verbs::count(1, crate::verbs::MAX_STEPS))]
    steps: usize,
    /// Offset of z* = (q0, q̇0, q̇1) on the post-heel-strike section, e.g. `0.01,0.05,-0.1`.
    #[arg(long, allow_hyphen_values = true)]
    perturb: Option<String>,
}

/// Options of `sweep kneed`.
#[derive(clap::Args, Debug)]
struct SweepArgs {
    /// The scenario: kneed-walker or a file of that kind (a `[kneed]` section).
    #[arg(long, default_value = "kneed-walker")]
    scenario: String,
    #[command(flatten)]
    slopes: crate::systems::linkage::cli::SlopeSweepArgs,
}

/// The kneed walker's strides as a family in the slope: what `sweep kneed` follows.
struct SlopeFamily {
    /// The walker's file (its slope replaced at each point).
    file: LinkageScenario,
    /// The last walker made, by slope (made again only when the slope changes).
    last: std::sync::Mutex<Option<(f64, std::sync::Arc<KneedWalker>)>>,
}

impl SlopeFamily {
    /// The walker on slope `slope_rad`.
    fn at(&self, slope_rad: f64) -> Result<std::sync::Arc<KneedWalker>, String> {
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((s, w)) = last.as_ref()
            && *s == slope_rad
        {
            return Ok(w.clone());
        }
        let mut d = self.file.clone();
        d.slope_rad = slope_rad;
        let w = std::sync::Arc::new(KneedWalker::from_scenario(&d).map_err(|e| e.to_string())?);
        *last = Some((slope_rad, w.clone()));
        Ok(w)
    }
}

impl ReturnFamily<3> for SlopeFamily {
    type Error = String;

    fn n_fold(&self, slope_rad: f64, z0: &Vector3<f64>, n: usize) -> Result<NFold<3>, String> {
        let w = self.at(slope_rad)?;
        let (mut z, mut pts, mut durations) = (*z0, Vec::with_capacity(n), Vec::with_capacity(n));
        let mut jac = nalgebra::Matrix3::identity();
        for k in 0..n {
            pts.push(z);
            let (s, j) =
                stride(&w, &z, KNEED_TOL, true).map_err(|e| format!("stride {}: {e}", k + 1))?;
            jac = j.ok_or("the stride's Jacobian is missing")? * jac;
            durations.push(s.step_time_s);
            z = s.z;
        }
        Ok((pts, durations, z, jac))
    }

    fn no_orbit(&self, slope_rad: f64, near: &Vector3<f64>, reason: String) -> String {
        crate::systems::linkage::continuation::no_gait_at(slope_rad, near.as_slice(), &reason)
    }

    fn describe(&self, slope_rad: f64) -> String {
        crate::systems::linkage::continuation::describe_slope(slope_rad)
    }
}

/// `sweep kneed`: the kneed walker's gait followed over the slopes, with its multipliers, the
/// located bifurcations and the period-doubling cascade (the linkage's continuation, each
/// return a stride: knee strike, then heel strike).
fn sweep(a: &SweepArgs, load: Loader) -> Result<()> {
    use crate::methods::continuation::{NewtonOptions, find_periodic};
    let (_, guess, file) = walker_and_file(&a.scenario, None, load)?;
    let slopes = a.slopes.slopes_rad(&a.scenario, file.slope_rad)?;
    // The gait at the first slope, from the file's guess (at the file's slope).
    let (w0, _) = walker(&a.scenario, None, load)?;
    let g = find_gait(&w0, &Vector3::from(guess), KNEED_TOL)
        .map_err(|e| anyhow::anyhow!("kneed walker at slope {} rad: {e}", w0.slope_rad()))?;
    let family = SlopeFamily {
        file,
        last: std::sync::Mutex::new(None),
    };
    let newton = NewtonOptions {
        tol: 1e-11,
        stall_tol: 1e-10,
        max_iterations: 40,
    };
    let start = find_periodic(&family, slopes[0], &g.z, 1, &newton).map_err(anyhow::Error::msg)?;
    crate::systems::linkage::cli::sweep_slopes(
        &format!("Kneed walker {}", a.scenario),
        &a.scenario,
        &family,
        start,
        &slopes,
        a.slopes.max_period,
        a.slopes.json,
        newton,
    )
}

/// Options of `basin kneed`.
#[derive(clap::Args, Debug)]
struct BasinArgs {
    /// The scenario: kneed-walker or a file of that kind (a `[kneed]` section).
    #[arg(long, default_value = "kneed-walker")]
    scenario: String,
    /// Slope, rad.
    #[arg(long, allow_hyphen_values = true)]
    slope_rad: Option<f64>,
    /// The slice (its offsets: q̇0 and q̇1 just after the heel strike, ±0.4 and ±0.8 rad/s by
    /// default), the returns per start (strides), the outputs, the shard.
    #[command(flatten)]
    slice: crate::verbs::basin::SliceBasinArgs,
}

/// The kneed walker's command line.
pub struct KneedCli;

fn walker(scenario: &str, slope_rad: Option<f64>, load: Loader) -> Result<(KneedWalker, [f64; 3])> {
    let (w, guess, _) = walker_and_file(scenario, slope_rad, load)?;
    Ok((w, guess))
}

/// [`walker`] and the linkage file it was made from (the slope set).
fn walker_and_file(
    scenario: &str,
    slope_rad: Option<f64>,
    load: Loader,
) -> Result<(KneedWalker, [f64; 3], LinkageScenario)> {
    let sc = load_own(load, scenario, &super::SYSTEM)?;
    let c: super::KneedConfig = sc.config();
    let mut d = (*c.description().map_err(anyhow::Error::msg)?).clone();
    if let Some(s) = slope_rad {
        if !(s.is_finite() && s > 0.0 && s < 0.3) {
            bail!("--slope-rad must lie in (0, 0.3) rad, got {s}");
        }
        d.slope_rad = s;
    }
    let w = KneedWalker::from_scenario(&d).map_err(|e| anyhow::anyhow!("kneed walker: {e}"))?;
    Ok((w, c.guess, d))
}

impl crate::verbs::SystemCli for KneedCli {
    fn why_not(&self, verb: crate::verbs::Verb) -> &'static str {
        match verb {
            crate::verbs::Verb::Plan => {
                "a passive walker: there is no controller to plan a cycle for"
            }
            _ => "not written yet",
        }
    }

    fn id(&self) -> &'static str {
        "kneed"
    }

    fn command(&self, verb: crate::verbs::Verb) -> Option<clap::Command> {
        use crate::verbs::{Verb, command};
        match verb {
            Verb::Analyze => Some(command::<AnalyzeArgs>(
                "kneed",
                "McGeer's passive walker with knees (Hsu Chen's parameters): its gait through a knee strike (3 → 2 degrees of freedom) and a heel strike (2 → 3), multipliers by two routes.",
            )),
            Verb::Simulate => Some(command::<SimulateArgs>(
                "kneed",
                "Walk the kneed walker from its gait plus an offset on the post-heel-strike section; the distance after every stride.",
            )),
            Verb::Sweep => Some(command::<SweepArgs>(
                "kneed",
                "Follow the kneed walker's gait over a slope range with its multipliers, the located bifurcations and the period-doubling cascade.",
            )),
            Verb::Basin => Some(command::<BasinArgs>(
                "kneed",
                "Classify starts on a slice of the post-heel-strike section through the gait (the rates q̇0, q̇1): converged (in how many strides), another attractor, fell — each stride a knee strike, then a heel strike.",
            )),
            _ => None,
        }
    }

    fn run(&self, verb: crate::verbs::Verb, m: &clap::ArgMatches, load: Loader) -> Result<()> {
        use crate::verbs::Verb;
        match verb {
            Verb::Analyze => {
                let a: AnalyzeArgs = crate::verbs::args(m)?;
                analyze(&a, load)
            }
            Verb::Simulate => {
                let a: SimulateArgs = crate::verbs::args(m)?;
                simulate(&a, load)
            }
            Verb::Basin => {
                let a: BasinArgs = crate::verbs::args(m)?;
                basin(&a, load)
            }
            Verb::Sweep => {
                let a: SweepArgs = crate::verbs::args(m)?;
                sweep(&a, load)
            }
            v => crate::verbs::unanswered("kneed", v),
        }
    }
}

fn analyze(a: &AnalyzeArgs, load: Loader) -> Result<()> {
    let (w, guess) = walker(&a.scenario, a.slope_rad, load)?;
    let t0 = std::time::Instant::now();
    let g = find_gait(&w, &Vector3::from(guess), KNEED_TOL)
        .map_err(|e| anyhow::anyhow!("kneed walker at slope {} rad: {e}", w.slope_rad()))?;
    let ms = t0.elapsed().as_secs_f64() * 1e3;
    let rho = g.multipliers.first().map_or(f64::NAN, |c| c[0].hypot(c[1]));
    let s = &g.stride;
    if a.json {
        let v = serde_json::json!({
            "system": "kneed",
            "slope_rad": w.slope_rad(),
            "section": "after the heel strike, knee straight: z = (q0, q̇0, q̇1)",
            "fixed_point": g.z.as_slice(),
            "knee_strike_s": s.knee_time_s,
            "period_s": s.step_time_s,
            "pre_knee_strike": s.pre_knee.as_slice(),
            "pre_heel_strike": s.pre_heel.as_slice(),
            "residual": g.residual,
            "newton_iterations": g.iterations,
            "multipliers_variational": g.multipliers,
            "multipliers_finite_differences": g.multipliers_fd,
            "routes_distance": g.routes_distance,
            "spectral_radius": rho,
            "ms": ms,
        });
        crate::outln!("{v}");
        return Ok(());
    }
    let fmt = crate::systems::linkage::fmt_multipliers;
    crate::outln!(
        "Kneed walker (McGeer; Hsu Chen's parameters) on slope {:.4} rad: knee free (3 links) → knee strike → locked (2 links) → heel strike",
        w.slope_rad()
    );
    crate::outln!(
        "  gait: knee strike at {:.6} s, heel strike at {:.6} s; residual {:.1e} after {} Newton iterations ({ms:.1} ms)",
        s.knee_time_s,
        s.step_time_s,
        g.residual,
        g.iterations
    );
    crate::outln!(
        "  z* = (q0, q̇0, q̇1) just after the heel strike, knee straight: ({:+.8}, {:+.8}, {:+.8})",
        g.z[0],
        g.z[1],
        g.z[2]
    );
    crate::outln!(
        "  multipliers (variational + saltation at both impacts) {}",
        fmt(&g.multipliers)
    );
    crate::outln!(
        "  multipliers (central differences)                     {}",
        fmt(&g.multipliers_fd)
    );
    crate::outln!(
        "  the two routes agree to {:.1e}; spectral radius {rho:.8} ({})",
        g.routes_distance,
        if rho < 1.0 { "stable" } else { "unstable" }
    );
    Ok(())
}

fn simulate(a: &SimulateArgs, load: Loader) -> Result<()> {
    if !(1..=10_000).contains(&a.steps) {
        bail!("--steps must lie in 1..=10000, got {}", a.steps);
    }
    let (w, guess) = walker(&a.scenario, a.slope_rad, load)?;
    let g = find_gait(&w, &Vector3::from(guess), KNEED_TOL)
        .map_err(|e| anyhow::anyhow!("kneed walker: {e}"))?;
    let mut z = g.z;
    if let Some(p) = &a.perturb {
        let v: Vec<f64> = p
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                anyhow::anyhow!("--perturb must be 3 comma-separated numbers, got {p:?}")
            })?;
        if v.len() != 3 || v.iter().any(|x| !x.is_finite()) {
            bail!("--perturb must be 3 finite numbers (δq0, δq̇0, δq̇1), got {p:?}");
        }
        z += Vector3::new(v[0], v[1], v[2]);
    }
    let rho = g.multipliers.first().map_or(f64::NAN, |c| c[0].hypot(c[1]));
    crate::outln!(
        "Kneed walker: gait stride {:.8} s, spectral radius {rho:.8}; from z* + {:?}",
        g.stride.step_time_s,
        (z - g.z).as_slice()
    );
    crate::outln!("  stride   knee_s     step_s     |z - z*|        ratio");
    let mut prev = (z - g.z).norm();
    for k in 1..=a.steps {
        let (s, _) = stride(&w, &z, 1e-10, false)
            .map_err(|e| anyhow::anyhow!("stride {k} of the walk: {e}"))?;
        z = s.z;
        let d = (z - g.z).norm();
        let ratio = if prev > 0.0 { d / prev } else { f64::NAN };
        crate::outln!(
            "  {k:>6}   {:<10.6} {:<10.6} {d:<15.6e} {ratio:.6}",
            s.knee_time_s,
            s.step_time_s
        );
        prev = d;
    }
    Ok(())
}

/// `basin kneed`: every start of the slice walked stride by stride (knee strike, then heel
/// strike: the return map the gait is a fixed point of) until it comes within 1e-6 of z*,
/// falls (or its stride fails), repeats another cycle, or runs out of strides — the basin of
/// every system's return map ([`crate::verbs::basin::walk_slice`]).
fn basin(a: &BasinArgs, load: Loader) -> Result<()> {
    let shard = a.slice.check()?;
    let (w, guess) = walker(&a.scenario, a.slope_rad, load)?;
    let r = super::KneedReturns::new(w, guess).map_err(anyhow::Error::msg)?;
    crate::verbs::basin::walk_slice(&a.scenario, &r, None, &a.slice, shard)
}
