//! The linkage's command: `orbitscope analyze linkage --scenario NAME|FILE` — the robot of a
//! `[linkage]` scenario, its period-1 gait by Newton shooting on the post-strike section and
//! the multipliers by two routes (the other verbs and the app come with issue 15's next steps).

use anyhow::{Context, Result, bail};
use nalgebra::{Complex, SVector};

use super::cycle::{gait_of, return_options};
use super::gait::{LinkageGait, PostStrike};
use super::hybrid::LinkageSystem;
use super::scenario::LinkageScenario;

/// A linkage scenario for the linkage's commands (a kneed walker's file is refused: it has
/// its own, `analyze kneed`).
fn load(name: &str) -> Result<LinkageScenario> {
    let sc = super::scenario::load(name)?;
    if sc.lock.is_some() {
        bail!(
            "{name} has a [linkage.lock]: it is a kneed walker — run `orbitscope analyze kneed --scenario {name}`"
        );
    }
    Ok(sc)
}
use crate::dynamics::SimOptions;
use crate::methods::poincare::{ReturnOptions, Section};

/// Options of `analyze linkage`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// A built-in linkage scenario (`orbitscope methods` lists them) or a TOML file with a
    /// [linkage] section.
    #[arg(long, default_value = "compass-linkage")]
    scenario: String,
    /// Slope ψ in degrees (overrides the file's).
    #[arg(long, conflicts_with = "slope_rad", allow_hyphen_values = true)]
    slope_deg: Option<f64>,
    /// Slope ψ in radians (overrides the file's).
    #[arg(long, allow_hyphen_values = true)]
    slope_rad: Option<f64>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `sweep linkage`.
#[derive(clap::Args, Debug)]
struct SweepArgs {
    /// A built-in linkage scenario (`orbitscope methods` lists them) or a TOML file with a
    /// [linkage] section.
    #[arg(long, default_value = "compass-linkage")]
    scenario: String,
    #[command(flatten)]
    slopes: SlopeSweepArgs,
}

/// The options of a gait's sweep over the slopes (the linkage's and the kneed walker's).
#[derive(clap::Args, Debug)]
pub struct SlopeSweepArgs {
    /// Slopes, degrees: FROM:TO:N (N ≥ 2 points, FROM < TO); the gait is found at FROM from
    /// the file's guess. Default: 9 slopes from the file's slope ψ (where its guess is) to
    /// 1.25 ψ.
    #[arg(long, allow_hyphen_values = true)]
    pub slope_deg: Option<String>,
    /// Follow the period-doubling cascade up to this period (1: the period-1 branch only;
    /// at most 64).
    #[arg(long, default_value_t = 8, value_parser = crate::verbs::count(1, 64))]
    pub max_period: usize,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
}

impl SlopeSweepArgs {
    /// The slopes to follow, rad: `--slope-deg`, or by default 9 from `file_slope_rad` (the
    /// slope of `scenario`'s file) to 1.25 times it.
    pub fn slopes_rad(&self, scenario: &str, file_slope_rad: f64) -> Result<Vec<f64>> {
        let range = match &self.slope_deg {
            Some(r) => r.clone(),
            None if file_slope_rad > 0.0 => {
                let d = file_slope_rad.to_degrees();
                format!("{d}:{}:9", 1.25 * d)
            }
            None => bail!(
                "{scenario} lies on slope {file_slope_rad} rad: give the slopes to follow with --slope-deg FROM:TO:N"
            ),
        };
        crate::verbs::parse_slope_range_deg(&range)
    }
}

/// Options of `simulate linkage`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    /// A built-in linkage scenario (`orbitscope methods` lists them) or a TOML file with a
    /// [linkage] section.
    #[arg(long, default_value = "compass-linkage")]
    scenario: String,
    /// Number of steps (strikes; 1–1 000 000).
    #[arg(long, value_parser = crate::verbs::count(1, crate::verbs::MAX_STEPS))]
    steps: usize,
    /// Offsets added to the gait's post-strike section coordinates z* (the free angles, then
    /// every rate; comma-separated), e.g. `0.01,0.05,-0.05` for the compass linkage.
    #[arg(long, allow_hyphen_values = true)]
    perturb: Option<String>,
    /// A planned linkage only: an impulse P = (Px, Py), N·s, at the hip at the start
    /// (δq̇ = M⁻¹JᵀP), e.g. `15,0` pushes the torso biped forward.
    #[arg(long, allow_hyphen_values = true)]
    push: Option<String>,
    /// A planned linkage only: `lqr` (the hybrid transverse LQR), `pd` (computed torque
    /// ÿ = −kp y − kd ẏ on the constraint) or `open` (v = 0: the constraint's torque, no
    /// transverse feedback).
    #[arg(long, default_value = "lqr")]
    controller: String,
}

/// Options of `basin linkage`.
#[derive(clap::Args, Debug)]
pub(super) struct BasinArgs {
    /// A built-in linkage scenario (`orbitscope methods` lists them) or a TOML file
    /// with a [linkage] section.
    #[arg(long, default_value = "compass-linkage")]
    pub(super) scenario: String,
    #[command(flatten)]
    pub(super) slice: crate::verbs::basin::SliceBasinArgs,
    /// A planned linkage only: the controller whose region of attraction is computed (`lqr`,
    /// `pd` or `open`, as in `simulate`).
    #[arg(long, default_value = "lqr")]
    pub(super) controller: String,
}

/// The linkage's command line.
pub struct LinkageCli;

impl crate::verbs::SystemCli for LinkageCli {
    fn why_not(&self, verb: crate::verbs::Verb) -> &'static str {
        match verb {
            crate::verbs::Verb::Plan => {
                "a planned linkage (its `[linkage.plan]`: the torso biped) is planned by `analyze`"
            }
            _ => "not written yet",
        }
    }

    fn refuses(
        &self,
        verb: crate::verbs::Verb,
        scenario: crate::seam::Scenario,
    ) -> Option<&'static str> {
        let planned = super::LinkageConfig::default()
            .description(scenario)
            .is_ok_and(|d| d.plan.is_some());
        (verb == crate::verbs::Verb::Sweep && planned).then_some(
            "a planned cycle ([linkage.plan]) is not followed in the slope yet (sweep follows passive gaits)",
        )
    }

    fn id(&self) -> &'static str {
        "linkage"
    }

    fn command(&self, verb: crate::verbs::Verb) -> Option<clap::Command> {
        use crate::verbs::{Verb, command};
        match verb {
            Verb::Analyze => Some(command::<AnalyzeArgs>(
                "linkage",
                "A planar robot derived from a [linkage] scenario (a built-in one or a file): its period-1 gait and multipliers by two routes, or for a planned linkage ([linkage.plan]) its planned cycle with the open- and closed-loop multipliers.",
            )),
            Verb::Sweep => Some(command::<SweepArgs>(
                "linkage",
                "Follow a linkage's period-1 gait over a slope range with its multipliers and the located bifurcations (period doubling, fold, complex pair turning real).",
            )),
            Verb::Simulate => Some(command::<SimulateArgs>(
                "linkage",
                "Walk a linkage from its gait plus an offset on the post-strike section and report the distance to the gait after every strike, against the multipliers' prediction.",
            )),
            Verb::Basin => Some(command::<BasinArgs>(
                "linkage",
                "Classify starts on a plane through a linkage's gait (a slice of its post-strike section; the stance's (q0, q̇0) plane for one link): converged (in how many strikes), another attractor (periodic, or at rest), fell.",
            )),
            _ => None,
        }
    }

    fn run(
        &self,
        verb: crate::verbs::Verb,
        m: &clap::ArgMatches,
        _load: crate::verbs::Loader,
    ) -> Result<()> {
        use crate::verbs::Verb;
        if verb == Verb::Basin {
            let a: BasinArgs = crate::verbs::args(m)?;
            a.slice.check()?;
            let sc = load(&a.scenario)?;
            if sc.plan.is_some() {
                return super::planned_cli::basin(&a, &sc);
            }
            if a.controller != "lqr" {
                bail!(
                    "--controller is for planned linkages ([linkage.plan]); {} walks passively",
                    a.scenario
                );
            }
            return match sc.linkage.links.len() {
                1 => basin::<1, 2, 1>(&a, &sc),
                2 => basin::<2, 4, 3>(&a, &sc),
                3 => basin::<3, 6, 5>(&a, &sc),
                n => bail!(
                    "basin linkage handles 1 to 3 links for now; {} has {n}",
                    a.scenario
                ),
            };
        }
        if verb == Verb::Simulate {
            let a: SimulateArgs = crate::verbs::args(m)?;
            if !(1..=100_000).contains(&a.steps) {
                bail!("--steps must be in 1..=100000, got {}", a.steps);
            }
            let sc = load(&a.scenario)?;
            if sc.plan.is_some() {
                return super::planned_cli::simulate(
                    &a.scenario,
                    &sc,
                    a.steps,
                    a.perturb.as_deref(),
                    a.push.as_deref(),
                    &a.controller,
                );
            }
            if a.push.is_some() || a.controller != "lqr" {
                bail!(
                    "--push and --controller are for planned linkages ([linkage.plan]); {} walks passively",
                    a.scenario
                );
            }
            return match sc.linkage.links.len() {
                1 => simulate::<1, 2, 1>(&a, &sc),
                2 => simulate::<2, 4, 3>(&a, &sc),
                3 => simulate::<3, 6, 5>(&a, &sc),
                n => bail!(
                    "simulate linkage handles 1 to 3 links for now; {} has {n}",
                    a.scenario
                ),
            };
        }
        if verb == Verb::Sweep {
            let a: SweepArgs = crate::verbs::args(m)?;
            let mut sc = load(&a.scenario)?;
            if sc.plan.is_some() {
                bail!(
                    "sweep linkage follows a passive gait over the slope; {}'s cycle is planned ([linkage.plan]) for its ground: follow it with --param (e.g. --param linkage.slope_rad=0:0.04:5, the cycle planned again at each slope)",
                    a.scenario
                );
            }
            let slopes = a.slopes.slopes_rad(&a.scenario, sc.slope_rad)?;
            sc.slope_rad = slopes[0];
            return match sc.linkage.links.len() {
                1 => sweep::<1, 2, 1>(
                    &a.scenario,
                    &sc,
                    &slopes,
                    a.slopes.max_period,
                    a.slopes.json,
                ),
                2 => sweep::<2, 4, 3>(
                    &a.scenario,
                    &sc,
                    &slopes,
                    a.slopes.max_period,
                    a.slopes.json,
                ),
                3 => sweep::<3, 6, 5>(
                    &a.scenario,
                    &sc,
                    &slopes,
                    a.slopes.max_period,
                    a.slopes.json,
                ),
                n => bail!(
                    "sweep linkage handles 1 to 3 links for now; {} has {n}",
                    a.scenario
                ),
            };
        }
        if verb != Verb::Analyze {
            return crate::verbs::unanswered("linkage", verb);
        }
        let a: AnalyzeArgs = crate::verbs::args(m)?;
        let mut sc = load(&a.scenario)?;
        if let Some(d) = a.slope_deg {
            sc.slope_rad = d.to_radians();
        }
        if let Some(r) = a.slope_rad {
            sc.slope_rad = r;
        }
        if sc.plan.is_some() {
            return super::planned_cli::analyze(&a.scenario, &sc, a.json);
        }
        match sc.linkage.links.len() {
            1 => analyze::<1, 2, 1>(&a.scenario, &sc, a.json),
            2 => analyze::<2, 4, 3>(&a.scenario, &sc, a.json),
            3 => analyze::<3, 6, 5>(&a.scenario, &sc, a.json),
            n => bail!(
                "analyze linkage handles 1 to 3 links for now; {} has {n}",
                a.scenario
            ),
        }
    }
}

/// `sweep linkage`: the period-1 branch over the slopes with the located bifurcations.
fn sweep<const N: usize, const S: usize, const M: usize>(
    source: &str,
    sc: &LinkageScenario,
    slopes: &[f64],
    max_period: usize,
    json: bool,
) -> Result<()>
where
    LinkageSystem<N>: LinkageGait<N, S, M> + Sync,
    PostStrike<N>: Section<S, M>,
{
    use crate::methods::continuation::{NewtonOptions, find_periodic};
    let (g, sys, section) = gait_of::<N, S, M>(source, sc)?;
    let post: [f64; N] = core::array::from_fn(|k| g.fixed_point[2 * k]);
    let family = super::continuation::SlopeFamily::<N, S, M> {
        model: sys.model(),
        root_length_m: sc.linkage.links[0].length_m,
        strike: &sc.strike,
        other_strikes: &sc.other_strikes,
        reference_post: post,
        opts: return_options(),
    };
    let newton = NewtonOptions {
        tol: 1e-11,
        stall_tol: super::continuation::LINKAGE_STALL_TOL,
        max_iterations: 40,
    };
    let z0 = section.coords(&g.fixed_point);
    let start = find_periodic(&family, slopes[0], &z0, 1, &newton).map_err(anyhow::Error::msg)?;
    sweep_slopes(
        &format!("Linkage {source}"),
        source,
        &family,
        start,
        slopes,
        max_period,
        json,
        newton,
    )
}

/// Follows the period-1 orbit `start` of `family` over `slopes` (rad, increasing, `start`'s
/// first) and at each period doubling the doubled orbit, up to `max_period`; prints the
/// branches (a table headed `title`, or one JSON object): a linkage's gait and the kneed
/// walker's.
#[allow(clippy::too_many_arguments)]
pub fn sweep_slopes<F: crate::methods::continuation::ReturnFamily<M>, const M: usize>(
    title: &str,
    source: &str,
    family: &F,
    start: crate::methods::continuation::PeriodicOrbit<M>,
    slopes: &[f64],
    max_period: usize,
    json: bool,
    newton: crate::methods::continuation::NewtonOptions,
) -> Result<()> {
    use crate::methods::continuation::{ContinuationOptions, continue_branch};
    let opts = ContinuationOptions {
        newton,
        locate_tol: 1e-10,
        min_step: 1e-7,
        max_step: f64::INFINITY,
    };
    let started = std::time::Instant::now();
    let b = continue_branch(family, start, slopes, &opts);
    // The cascade: at each period doubling, the doubled branch onwards (up to max_period).
    let mut branches = vec![b];
    let mut notes = Vec::new();
    let mut k = 0;
    while k < branches.len() {
        let n = branches[k].period;
        let pds: Vec<_> = branches[k]
            .bifurcations
            .iter()
            .filter(|x| x.kind == crate::methods::continuation::BifurcationKind::PeriodDoubling)
            .cloned()
            .collect();
        for x in pds {
            if 2 * n > max_period {
                continue;
            }
            match crate::methods::continuation::switch_at_period_doubling(
                family,
                &x,
                &SWITCH_SLOPE_OFFSETS_RAD,
                &SWITCH_DISPLACEMENTS,
                &newton,
            ) {
                Some(o2) if o2.parameter > x.parameter => {
                    let mut grid = vec![o2.parameter];
                    grid.extend(slopes.iter().copied().filter(|s| *s > o2.parameter));
                    if grid.len() > 1 {
                        branches.push(continue_branch(family, o2, &grid, &opts));
                    }
                }
                Some(o2) => notes.push(format!(
                    "the period-{} orbit next to the period doubling at ψ = {:.7}° lies below it (at {:.7}°): a subcritical doubling, not followed",
                    2 * n,
                    x.parameter.to_degrees(),
                    o2.parameter.to_degrees()
                )),
                None => notes.push(format!(
                    "no period-{} orbit found next to the period doubling at ψ = {:.7}°",
                    2 * n,
                    x.parameter.to_degrees()
                )),
            }
        }
        k += 1;
    }
    let elapsed_s = started.elapsed().as_secs_f64();
    let point_json = |o: &crate::methods::continuation::PeriodicOrbit<M>| {
        serde_json::json!({
            "slope_deg": o.parameter.to_degrees(),
            "period_s": o.step_durations_s.iter().sum::<f64>(),
            "spectral_radius": o.spectral_radius(),
            "stable": o.spectral_radius() < 1.0,
            "multipliers": o.multipliers.iter().map(|c| [c.re, c.im]).collect::<Vec<_>>(),
        })
    };
    let bif_json = |x: &crate::methods::continuation::Bifurcation<M>| {
        serde_json::json!({
            "kind": x.kind.words(),
            "period": x.period,
            "slope_deg": x.parameter.to_degrees(),
            "slope_rad": x.parameter,
        })
    };
    if json {
        let b = &branches[0];
        let all: Vec<serde_json::Value> = branches
            .iter()
            .map(|br| {
                serde_json::json!({
                    "period": br.period,
                    "points": br.points.iter().map(point_json).collect::<Vec<_>>(),
                    "bifurcations": br.bifurcations.iter().map(bif_json).collect::<Vec<_>>(),
                    "ended": br.ended,
                })
            })
            .collect();
        crate::outln!(
            "{}",
            serde_json::json!({
                "scenario": source,
                "points": b.points.iter().map(point_json).collect::<Vec<_>>(),
                "bifurcations": b.bifurcations.iter().map(bif_json).collect::<Vec<_>>(),
                "ended": b.ended,
                "branches": all,
                "notes": notes,
            })
        );
        return Ok(());
    }
    crate::outln!(
        "{title}: the gait over {} slopes ({:.4}°..{:.4}°, {elapsed_s:.1} s), the period-doubling cascade up to period {max_period}",
        slopes.len(),
        slopes[0].to_degrees(),
        slopes[slopes.len() - 1].to_degrees()
    );
    for b in &branches {
        crate::outln!("  period-{} branch:", b.period);
        crate::outln!("  slope_deg   cycle_s        spectral radius");
        for o in &b.points {
            let rho = o.spectral_radius();
            crate::outln!(
                "  {:>9.4}   {:.10}  {:.10} {}",
                o.parameter.to_degrees(),
                o.step_durations_s.iter().sum::<f64>(),
                rho,
                if rho < 1.0 { "stable" } else { "unstable" }
            );
        }
        for x in &b.bifurcations {
            crate::outln!(
                "  {} at ψ = {:.7}° ({:.9} rad) on the period-{} branch",
                x.kind.words(),
                x.parameter.to_degrees(),
                x.parameter,
                x.period
            );
        }
        if let Some(e) = &b.ended {
            crate::outln!("  {e}");
        }
    }
    for n in &notes {
        crate::outln!("  {n}");
    }
    Ok(())
}

/// Slope offsets tried for the doubled orbit next to a period doubling, rad.
const SWITCH_SLOPE_OFFSETS_RAD: [f64; 6] = [1e-5, -1e-5, 1e-4, -1e-4, 1e-3, -1e-3];
/// Displacements along the multiplier −1's eigenvector tried at each offset.
const SWITCH_DISPLACEMENTS: [f64; 3] = [1e-2, 3e-3, 3e-2];

/// `basin linkage`.
fn basin<const N: usize, const S: usize, const M: usize>(
    a: &BasinArgs,
    sc: &LinkageScenario,
) -> Result<()>
where
    LinkageSystem<N>: LinkageGait<N, S, M> + Sync,
    PostStrike<N>: Section<S, M> + Sync,
{
    let (g, sys, section) = gait_of::<N, S, M>(&a.scenario, sc)?;
    // The cycle's samples (the state plane's ranges), as the app samples them.
    let (cycle, _, _) =
        super::gait::sample_cycle(&sys, &g.fixed_point, g.period_s, super::LIVE_TOL);
    let rho = g.multipliers.first().map_or(f64::NAN, |c| c.norm());
    run_basin::<N, S, M>(
        a,
        &sys,
        &section,
        &g.fixed_point,
        (g.period_s, rho),
        &cycle,
        "gait",
    )
}

/// Classifies the starts of `a`'s plane through `x_star` on `sys` (the passive walker or a
/// closed loop) and reports them (table, JSON, PNG); `what` names the cycle ("gait").
#[allow(clippy::too_many_arguments)]
pub(super) fn run_basin<const N: usize, const S: usize, const M: usize>(
    a: &BasinArgs,
    sys: &(impl crate::dynamics::HybridSystem<S> + Sync + ?Sized),
    section: &PostStrike<N>,
    x_star: &SVector<f64, S>,
    (period_s, rho): (f64, f64),
    cycle: &[[f64; super::MAX_STATE]],
    what_cycle: &str,
) -> Result<()>
where
    PostStrike<N>: Section<S, M> + Sync,
{
    let plane =
        super::basin::basin_plane(M, x_star.as_slice(), cycle, a.slice.half_range.as_deref());
    let opts = ReturnOptions {
        sim: SimOptions::with_tol(super::LIVE_TOL),
        max_time_s: 5.0 * period_s,
    };
    let started = std::time::Instant::now();
    let job = super::basin::PlaneJob {
        section,
        x_star,
        plane: &plane,
        grid: a.slice.grid,
        max_strikes: a.slice.max_steps,
        tol: 1e-6,
        opts: &opts,
    };
    let shard = a.slice.shard.options()?;
    let bar = crate::output::progress_bar(a.slice.grid, "rows");
    let rows = shard.items(
        a.slice.grid,
        |mine| job.rows::<M>(sys, mine, &|| bar.inc(1)),
        |row| crate::methods::basin::check_fate_row(row, a.slice.grid, a.slice.max_steps),
    )?;
    bar.finish_and_clear();
    let Some(rows) = rows else {
        crate::verbs::report_shard(&shard, a.slice.grid, "rows")?;
        return Ok(());
    };
    let fates = job.fates(rows);
    let elapsed = started.elapsed().as_secs_f64();
    let (labels, target, what) = super::basin::plane_words(&plane, x_star.as_slice());
    a.slice
        .report(
            &a.scenario,
            what_cycle,
            (period_s, rho),
            super::basin::FATE_WORDS,
        )
        .write(&fates, labels, target, &what, elapsed)
}

/// `simulate linkage`: steps from z* + δ, the distance to z* after each strike, the measured
/// contraction per step against the spectral radius (the multipliers' third route: direct
/// simulation).
fn simulate<const N: usize, const S: usize, const M: usize>(
    a: &SimulateArgs,
    sc: &LinkageScenario,
) -> Result<()>
where
    LinkageSystem<N>: LinkageGait<N, S, M>,
    PostStrike<N>: Section<S, M>,
{
    use crate::methods::poincare::return_map;
    let (g, sys, section) = gait_of::<N, S, M>(&a.scenario, sc)?;
    let z_star = section.coords(&g.fixed_point);
    let mut delta = SVector::<f64, M>::zeros();
    if let Some(p) = &a.perturb {
        let v: Vec<f64> = p
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                anyhow::anyhow!("--perturb must be {M} comma-separated numbers, got {p:?}")
            })?;
        if v.len() != M || v.iter().any(|x| !x.is_finite()) {
            bail!(
                "--perturb must be {M} finite numbers (the free angles, then every rate), got {p:?}"
            );
        }
        delta = SVector::<f64, M>::from_column_slice(&v);
    }
    let rho = g.multipliers.first().map_or(f64::NAN, |c| c.norm());
    crate::outln!(
        "Linkage {}: gait step {:.10} s, spectral radius {rho:.10}; from z* + {:?}",
        a.scenario,
        g.period_s,
        delta.as_slice()
    );
    crate::outln!("  step   t_s            |z - z*|        ratio");
    let (mut z, mut t, mut prev) = (z_star + delta, 0.0, delta.norm());
    for k in 1..=a.steps {
        let r = return_map(&sys, &section, &z, &return_options())
            .with_context(|| format!("step {k} of the walk"))?;
        t += r.time_s;
        z = r.z;
        let d = (z - z_star).norm();
        let ratio = if prev > 0.0 { d / prev } else { f64::NAN };
        crate::outln!("  {k:>4}   {t:<13.6} {d:<15.6e} {ratio:.6}");
        prev = d;
    }
    Ok(())
}

fn analyze<const N: usize, const S: usize, const M: usize>(
    source: &str,
    sc: &LinkageScenario,
    json: bool,
) -> Result<()>
where
    LinkageSystem<N>: LinkageGait<N, S, M> + super::transverse::GaitTransverse<S>,
    PostStrike<N>: Section<S, M>,
{
    use super::transverse::GaitTransverse;
    let (g, sys, _) = gait_of::<N, S, M>(source, sc)?;
    let pairs = |v: &[Complex<f64>]| -> Vec<[f64; 2]> { v.iter().map(|c| [c.re, c.im]).collect() };
    // Third route: the hybrid transverse linearization's monodromy A0.
    let transverse = sys.transverse_multipliers(&g.fixed_point, g.period_s);
    let transverse_distance = transverse
        .as_ref()
        .ok()
        .map(|(m, _)| crate::methods::poincare::spectrum_distance(m, &g.multipliers));
    let standing = standing_point::<N, S>(&sys, &g.fixed_point);
    let validity = super::validity::check(&sys, &g.fixed_point, g.period_s, None);
    // A passive gait with motors and weights: its transverse LQR, by two routes.
    let lqr = (sc.plan.is_none() && sc.lqr.is_some() && !sc.motors.is_empty())
        .then(|| super::gait_lqr::report(source, sc, &Default::default()));
    if json {
        let v = serde_json::json!({
            "scenario": source,
            "links": sc.linkage.links.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
            "slope_rad": sc.slope_rad,
            "fixed_point": g.fixed_point.as_slice(),
            "period_s": g.period_s,
            "residual": g.residual,
            "newton_iterations": g.iterations,
            "multipliers_variational": pairs(&g.multipliers),
            "multipliers_finite_differences": pairs(&g.multipliers_fd),
            "routes_distance": g.routes_distance,
            "multipliers_transverse": transverse.as_ref().ok().map(|(m, _)| pairs(m)),
            "transverse_routes_distance": transverse_distance,
            "transverse_error": transverse.as_ref().err().map(|e| e.to_string()),
            "standing": match &standing {
                Ok(r) => serde_json::json!({
                    "angles_rad": r.angles_rad,
                    "rest_time_s": r.rest_time_s,
                    "strikes": r.strikes,
                    "foot_heights_m": r.foot_heights_m,
                }),
                Err(why) => serde_json::json!({ "none": why }),
            },
            "spectral_radius": g.multipliers.first().map(|c| c.norm()),
            "lqr": match &lqr {
                None => serde_json::Value::Null,
                Some(Ok(r)) => serde_json::json!(r),
                Some(Err(e)) => serde_json::json!({ "error": e }),
            },
            "physical": validity.physical,
            "validity": validity,
        });
        crate::outln!("{v}");
        return Ok(());
    }
    let names: Vec<&str> = sc.linkage.links.iter().map(|l| l.name.as_str()).collect();
    crate::outln!(
        "Linkage {source}: {} link{} ({}), slope {:.6} rad ({:.4}°), derived M(q), C(q, q̇)q̇, G(q)",
        N,
        if N == 1 { "" } else { "s" },
        names.join(", "),
        sc.slope_rad,
        sc.slope_rad.to_degrees()
    );
    crate::outln!(
        "  period-1 gait: step {:.10} s, residual {:.1e} after {} Newton iterations",
        g.period_s,
        g.residual,
        g.iterations
    );
    let x: Vec<String> = g.fixed_point.iter().map(|v| format!("{v:+.8}")).collect();
    crate::outln!("  x*(0+) (q, q̇ per link) [{}]", x.join(", "));
    let fmt = |v: &[Complex<f64>]| -> String {
        v.iter()
            .map(|c| {
                if c.im.abs() < 1e-12 {
                    format!("{:+.10}", c.re)
                } else {
                    format!("{:+.10} {:+.10}i", c.re, c.im)
                }
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    crate::outln!(
        "  multipliers (variational + saltation)  {}",
        fmt(&g.multipliers)
    );
    crate::outln!(
        "  multipliers (central differences)      {}",
        fmt(&g.multipliers_fd)
    );
    crate::outln!(
        "  the two routes agree to {:.1e}; spectral radius {:.10} ({})",
        g.routes_distance,
        g.multipliers.first().map_or(f64::NAN, |c| c.norm()),
        if g.multipliers.first().is_some_and(|c| c.norm() < 1.0) {
            "stable"
        } else {
            "unstable"
        }
    );
    match &transverse {
        Ok((m, max_t)) => crate::outln!(
            "  multipliers (transverse monodromy A0)  {}  (agree to {:.1e}; the recovered constraint holds on the cycle to {max_t:.1e})",
            fmt(m),
            transverse_distance.unwrap_or(f64::NAN)
        ),
        Err(e) => crate::outln!("  transverse linearization: {e}"),
    }
    match &lqr {
        Some(Ok(r)) => {
            let fmt_pairs = |v: &[[f64; 2]]| {
                let c: Vec<Complex<f64>> = v.iter().map(|p| Complex::new(p[0], p[1])).collect();
                fmt(&c)
            };
            let rho = r
                .closed_loop_transverse
                .iter()
                .map(|p| p[0].hypot(p[1]))
                .fold(0.0, f64::max);
            crate::outln!(
                "  transverse LQR through {} (Q = {:?}, R = {:?}): closed-loop spectral radius {rho:.6} ({})",
                r.inputs.join(", "),
                r.q,
                r.r,
                if rho < 1.0 { "stable" } else { "unstable" }
            );
            crate::outln!(
                "    closed loop (transverse monodromy)   {}",
                fmt_pairs(&r.closed_loop_transverse)
            );
            crate::outln!(
                "    closed loop (return map, u = −K(θ) x⊥) {}  (agree to {:.1e})",
                fmt_pairs(&r.closed_loop_return_map),
                r.routes_distance
            );
        }
        Some(Err(e)) => crate::outln!("  transverse LQR: {e}"),
        None => {}
    }
    for line in validity.lines() {
        crate::outln!("  {line}");
    }
    match &standing {
        Ok(r) => crate::outln!(
            "  standing fixed point: released at rest from x*(0+)'s angles it stands after {} strikes ({:.4} s) at q = [{}], on the contact and a foot {:.1e} m above the slope",
            r.strikes,
            r.rest_time_s,
            r.angles_rad
                .iter()
                .map(|v| format!("{v:+.8}"))
                .collect::<Vec<_>>()
                .join(", "),
            r.foot_heights_m
                .iter()
                .copied()
                .fold(f64::INFINITY, f64::min)
        ),
        Err(why) => {
            crate::outln!("  standing fixed point: none from rest at x*(0+)'s angles ({why})")
        }
    }
    Ok(())
}

/// Where a linkage released at rest comes to rest.
#[derive(Clone, Debug, PartialEq)]
pub struct StandingPoint {
    /// The angles at rest, rad.
    pub angles_rad: Vec<f64>,
    /// When the strikes piled up, s.
    pub rest_time_s: f64,
    /// Strikes before.
    pub strikes: usize,
    /// Height above the slope of each strike's foot there, m (≈ 0: it stands on them).
    pub foot_heights_m: Vec<f64>,
}

/// The standing fixed point, if any: the linkage released at rest at the gait's post-strike
/// angles is simulated (up to 20 s) until its strikes pile up — it stands — or it falls.
pub fn standing_point<const N: usize, const S: usize>(
    sys: &LinkageSystem<N>,
    x_star: &SVector<f64, S>,
) -> std::result::Result<StandingPoint, String>
where
    LinkageSystem<N>: crate::dynamics::HybridSystem<S>,
{
    use crate::dynamics::{HybridSim, HybridSystem, SimError};
    let mut x0 = *x_star;
    for k in 0..N {
        x0[2 * k + 1] = 0.0;
    }
    let mut sim =
        HybridSim::new(sys, 0.0, x0, SimOptions::with_tol(1e-12)).map_err(|e| e.to_string())?;
    let mut strikes = 0;
    loop {
        match sim.advance(20.0) {
            Ok(Some(ev)) if ev.guard == super::hybrid::FALL => {
                return Err(format!("it falls at t = {:.4} s", ev.t_s));
            }
            Ok(Some(_)) => strikes += 1,
            Ok(None) => return Err("no strike within 20 s".into()),
            Err(SimError::Zeno { t_s, .. }) => {
                // The state where the strikes piled up (the step's start), not the step's end
                // past the guard.
                let x = sim.dense(t_s);
                let heights = (0..sys.guards().len())
                    .filter(|&i| i != super::hybrid::FALL)
                    .map(|i| sys.guard(i, &x))
                    .collect();
                return Ok(StandingPoint {
                    angles_rad: (0..N).map(|k| x[2 * k]).collect(),
                    rest_time_s: t_s,
                    strikes,
                    foot_heights_m: heights,
                });
            }
            Err(SimError::Terminal { t_s, .. }) => {
                return Err(format!("it falls at t = {t_s:.4} s"));
            }
            Err(e) => return Err(e.to_string()),
        }
    }
}
