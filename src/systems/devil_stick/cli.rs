//! The devil stick's commands: `analyze devil-stick`, `simulate devil-stick` and
//! `basin devil-stick` (the command line's side of the system's folder, like its panels).

use crate::table::CsvTable;
use std::path::PathBuf;

use crate::seam::LoadedScenario;
use crate::systems::devil_stick::control::{
    StickLqrWeights, StickMode, design, scaled_norm, simulate as run_stick,
};
use crate::systems::devil_stick::report::{Cplx, analyze_stick};
use crate::verbs::{Loader, load_own};
use anyhow::{Context, Result, bail};

/// The stick's scenario `name` (the built-in by default).
fn stick(load: Loader, name: Option<&str>) -> Result<LoadedScenario> {
    load_own(load, name.unwrap_or("devil-stick"), &super::SYSTEM)
}

/// Multipliers as (re, im) pairs: "+0.039522+0.205072i, …".
fn fmt_pairs(v: &[(f64, f64)]) -> String {
    v.iter()
        .map(|(re, im)| format!("{re:+.6}{im:+.6}i"))
        .collect::<Vec<_>>()
        .join(", ")
}

fn fmt_c(v: &[Cplx]) -> String {
    v.iter()
        .map(|z| {
            if z.im.abs() < 1e-12 {
                format!("{:+.6}", z.re)
            } else {
                format!("{:+.6}{:+.6}i", z.re, z.im)
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

/// `analyze devil-stick [--json]`.
pub fn analyze(scenario: Option<&str>, json: bool, load: Loader) -> Result<()> {
    let sc = stick(load, scenario)?;
    let st = sc.config::<super::StickConfig>().scenario;
    let (r, _) =
        analyze_stick(&st.params, &st.spec, st.weights).context("devil stick analysis failed")?;
    if json {
        crate::outln!("{}", serde_json::to_string(&r)?);
        return Ok(());
    }
    let p = &r.params;
    crate::outln!(
        "Devil stick ({}): m = {} kg, L = {} m, J = mL²/12 = {:.4e} kg·m², ρ = {} m, μ = {}, g = {} m/s²",
        sc.source,
        p.mass_kg,
        p.length_m,
        r.inertia_kg_m2,
        p.hand_radius_m,
        p.friction_coeff,
        p.gravity_m_s2
    );
    let s = &r.shape;
    crate::outln!(
        "planned propeller cycle (searched {} shapes, {} rejected; {:.0} ms):",
        r.search.evaluations,
        r.search.rejected,
        r.plan_ms
    );
    crate::outln!(
        "  constraint r = {:.5} {:+.5} cos φ {:+.5} sin φ m,  θ = φ {:+.5} {:+.5} cos φ {:+.5} sin φ rad",
        s.radius_m,
        s.r_harmonics_m[0][0],
        s.r_harmonics_m[0][1],
        s.angle_rad,
        s.theta_harmonics_rad[0][0],
        s.theta_harmonics_rad[0][1]
    );
    crate::outln!(
        "  period T = {:.12} s (asked {} s), φ̇(0) = {:.6} rad/s, d0 = {:.6} m (contact from {:.4} to {:.4} m)",
        r.period_s,
        r.spec.period_s,
        r.spin0_rad_s,
        r.contact_offset_m,
        r.contact_range_m[1],
        r.contact_range_m[0]
    );
    let c = &r.residuals;
    crate::outln!(
        "  residuals: φ̇ continuity {:.1e} rad/s, period {:.1e} s, r {:.1e} m, θ {:.1e} rad, velocities {:.1e} (max {:.1e}); {} iterations, singular values {:?}",
        c.spin_continuity_rad_s,
        c.period_s,
        c.radius_m,
        c.theta_rad,
        c.velocities,
        r.residual_max,
        r.planner_iterations,
        r.planner_singular_values
            .iter()
            .map(|v| format!("{v:.3e}"))
            .collect::<Vec<_>>()
    );
    let m = &r.margin;
    crate::outln!(
        "  friction cone: margin ≥ {:.4} rad of atan μ = {:.4} rad (at φ = {:.3} rad; start shape {:.4} rad), Fn in [{:.3}, {:.3}] N, |Ft|/Fn ≤ {:.4} (μ = {})",
        m.min_margin_rad,
        m.cone_half_angle_rad,
        m.at_phi_rad,
        r.search.start_margin_rad,
        m.min_normal_n,
        m.max_normal_n,
        m.max_friction_ratio,
        p.friction_coeff
    );
    crate::outln!(
        "hybrid transverse linearization (x⊥ = [I, y1, y2, ẏ1, ẏ2], v = (ÿ1, ÿ2) after PFL; {:.0} ms with the Riccati solve):",
        r.design_ms
    );
    crate::outln!(
        "  phase closure |φ*(T) − 2π| = {:.1e} rad, max |Dh f*| = {:.1e}",
        r.phase_closure_rad,
        r.max_dh_f
    );
    let jump_dev = r
        .jump
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            row.iter()
                .enumerate()
                .map(move |(j, v)| (v - if i == j { 1.0 } else { 0.0 }).abs())
        })
        .fold(0.0, f64::max);
    crate::outln!(
        "  jump L at the contact reset: |L − I| = {jump_dev:.1e} (x⊥ is continuous across the reset; the field jumps only along φ)"
    );
    crate::outln!(
        "  open-loop multipliers (v = 0): {}",
        fmt_c(&r.open_loop_multipliers)
    );
    crate::outln!(
        "LQR: Q = diag({:?}), R = diag({:?}); Riccati periodic after {} periods (residual {:.1e})",
        r.weights.q,
        r.weights.r,
        r.riccati_periods,
        r.riccati_residual
    );
    crate::outln!(
        "  closed-loop multipliers (linear): {}  → ρ = {:.6}",
        fmt_c(&r.closed_loop_multipliers),
        r.closed_loop_radius
    );
    crate::outln!(
        "  nonlinear closed loop, variational monodromy: {}",
        fmt_c(&r.closed_loop_variational_multipliers)
    );
    let m = &r.return_map;
    crate::outln!(
        "  return map on φ = 0 (|P(z*) − z*| = {:.1e}): variational + saltation {}; central differences agree to {:.1e}",
        m.return_residual,
        fmt_pairs(&m.variational),
        m.routes_distance
    );
    crate::outln!("  K(0) = {:.3?}", r.gain_at_start);
    crate::outln!("  max |K| over the cycle = {:.3?}", r.gain_max_abs);
    crate::outln!(
        "evidence ({} revolutions):",
        crate::systems::devil_stick::report::EVIDENCE_REVOLUTIONS
    );
    for e in &r.evidence {
        crate::outln!(
            "  {:<9} controller on: contraction {} per revolution, max |Ft| {:.3} N, max Fn {:.3} N, clipped {:.1} % | open loop: growth {} per revolution, {}",
            e.name,
            e.closed_loop_contraction
                .map_or("n/a".into(), |v| format!("{v:.4}")),
            e.closed_loop_max_force_n[0],
            e.closed_loop_max_force_n[1],
            100.0 * e.closed_loop_saturated_fraction,
            e.open_loop_growth
                .map_or("n/a".into(), |v| format!("{v:.3}")),
            e.open_loop_dropped
                .as_deref()
                .map_or(format!("{} revolutions", e.open_loop_revolutions), |d| d
                    .to_string())
        );
    }
    if let Some(w) = &r.saturation_warning {
        crate::outln!("warning: {w}");
    }
    Ok(())
}

/// Options of `simulate devil-stick`.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct SimulateArgs {
    /// Scenario: a built-in name or a TOML file of kind "devil-stick" (default: the built-in
    /// devil-stick).
    #[arg(long)]
    pub scenario: Option<String>,
    /// Number of revolutions, the stick's returns (1–1 000 000; `--periods` is the same).
    #[arg(long = "steps", visible_alias = "periods", value_parser = crate::verbs::count(1, crate::verbs::MAX_STEPS))]
    pub periods: usize,
    /// Perturbation added to x*(0) on φ = 0: `default` or e.g. `r=0.005,dphi=0.3` (names r,
    /// theta, dr, dtheta, dphi in m, rad, m/s, rad/s).
    #[arg(long, allow_hyphen_values = true)]
    pub perturb: Option<String>,
    /// The transverse LQR: `on` or `off` (default: the scenario's).
    #[arg(long, value_parser = ["on", "off"])]
    pub controller: Option<String>,
    /// Write the time samples as CSV.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// LQR state weights diag(Q) on x⊥ = [I, y1, y2, dy1, dy2] (default: the scenario's).
    #[arg(long)]
    pub q: Option<String>,
    /// LQR input weights diag(R) on v, two numbers (default: the scenario's).
    #[arg(long)]
    pub r: Option<String>,
}

/// Options of `analyze devil-stick`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// Scenario: a built-in name or a TOML file of kind "devil-stick".
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of `basin devil-stick`.
#[derive(clap::Args, Debug)]
struct BasinCliArgs {
    /// Scenario: a built-in name or a TOML file of kind "devil-stick".
    #[arg(long)]
    scenario: Option<String>,
    /// Cells per side (1–1024).
    #[arg(long, default_value_t = 256, value_parser = crate::verbs::count(1, 1024))]
    grid: usize,
    /// Revolutions per point (1–500).
    #[arg(long, default_value_t = 50, value_parser = crate::verbs::count(1, 500))]
    max_steps: usize,
    /// The x axis, COORD:HALF_RANGE with COORD one of r, theta, dr, dtheta, dphi (m, rad,
    /// m/s, rad/s, rad/s).
    #[arg(long, default_value = "dphi:1.5")]
    x: String,
    /// The y axis, as --x.
    #[arg(long, default_value = "theta:0.3")]
    y: String,
    /// Plot the basin as PNG.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Plot the basin as SVG (vector: the same axes, labels and legend).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Write the grid as CSV (x, y, fate, revolutions).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print one JSON object instead of the text (the keys every basin's --json has, with the
    /// closed loop's multipliers by both routes).
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    shard: crate::verbs::ShardArgs,
}

/// The devil stick's command line.
pub struct StickCli;

impl crate::verbs::SystemCli for StickCli {
    fn why_not(&self, verb: crate::verbs::Verb) -> &'static str {
        match verb {
            crate::verbs::Verb::Plan => {
                "`analyze devil-stick` plans the propeller cycle itself (the friction-cone shape search)"
            }
            _ => "not written yet",
        }
    }

    fn id(&self) -> &'static str {
        super::ID
    }

    fn command(&self, verb: crate::verbs::Verb) -> Option<clap::Command> {
        use crate::verbs::{Verb, command};
        match verb {
            Verb::Analyze => Some(command::<AnalyzeArgs>(
                super::ID,
                "The devil stick's propeller cycle: planned in the friction cone, its open- and closed-loop multipliers, the closed-loop return map on φ = 0 by two routes.",
            )),
            Verb::Simulate => Some(command::<SimulateArgs>(
                super::ID,
                "Spin from the cycle (or a perturbed start) under the transverse LQR (or without it) and report every revolution.",
            )),
            Verb::Basin => Some(command::<BasinCliArgs>(
                super::ID,
                "φ = 0 through the planned cycle under its controller, offsets of two of (r, theta, dr, dtheta, dphi): which kicks does the LQR catch?",
            )),
            Verb::Sweep | Verb::Plan => None,
        }
    }

    fn run(&self, verb: crate::verbs::Verb, m: &clap::ArgMatches, load: Loader) -> Result<()> {
        use crate::verbs::{Verb, args};
        match verb {
            Verb::Analyze => {
                let a: AnalyzeArgs = args(m)?;
                analyze(a.scenario.as_deref(), a.json, load)
            }
            Verb::Simulate => simulate(&args(m)?, load),
            Verb::Basin => {
                let a: BasinCliArgs = args(m)?;
                basin(&BasinArgs {
                    scenario: a.scenario.as_deref(),
                    load,
                    grid: a.grid,
                    revolutions: a.max_steps,
                    x: &a.x,
                    y: &a.y,
                    png: a.png.as_deref(),
                    svg: a.svg.as_deref(),
                    csv: a.csv.as_deref(),
                    shard: &a.shard.options()?,
                    json: a.json,
                })
            }
            Verb::Sweep | Verb::Plan => crate::verbs::unanswered(super::ID, verb),
        }
    }
}

fn numbers<const K: usize>(s: &str, what: &str) -> Result<[f64; K]> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("{what} must be {K} comma-separated numbers, got {s:?}"))?;
    <[f64; K]>::try_from(v.as_slice())
        .map_err(|_| anyhow::anyhow!("{what} must be {K} comma-separated numbers, got {s:?}"))
}

pub use super::scenario::perturbation;

/// `simulate devil-stick --periods N …`; an error (exit ≠ 0) when the stick drops.
pub fn simulate(a: &SimulateArgs, load: Loader) -> Result<()> {
    if a.periods == 0 || a.periods > 100_000 {
        bail!("--periods must be in 1..=100000, got {}", a.periods);
    }
    let sc = stick(load, a.scenario.as_deref())?;
    let mut w: StickLqrWeights = sc.config::<super::StickConfig>().scenario.weights;
    if let Some(q) = &a.q {
        w.q = numbers::<5>(q, "--q")?;
        w.q_jump = w.q;
    }
    if let Some(r) = &a.r {
        w.r = numbers::<2>(r, "--r")?;
    }
    let on = match a.controller.as_deref() {
        None => sc.config::<super::StickConfig>().scenario.controller_on,
        Some(m) => m == "on",
    };
    let pert = perturbation(a.perturb.as_deref())?;
    let ctrl = design(
        &sc.config::<super::StickConfig>().scenario.params,
        &sc.config::<super::StickConfig>().scenario.spec,
        w,
    )
    .context("controller design failed")?;
    let x0 = pert.apply(&ctrl.start());
    let mode = if on {
        StickMode::Controlled
    } else {
        StickMode::OpenLoop
    };
    let dt = ctrl.plan.period_s / 100.0;
    let run = run_stick(&ctrl, &x0, a.periods, mode, a.csv.as_ref().map(|_| dt));
    crate::outln!(
        "devil stick, {} ({}); T = {:.6} s, closed-loop ρ = {:.4}; start x*(0) + δ with {}",
        if on {
            "controller on (PFL + hybrid transverse LQR, saturated into the friction cone)"
        } else {
            "open loop (nominal forces u*(t))"
        },
        sc.source,
        ctrl.plan.period_s,
        ctrl.closed_loop_radius(),
        pert
    );
    crate::outln!(
        "  rev   t_reset [s]    |x⊥|        I          y1 [m]       y2 [rad]     ẏ1 [m/s]     ẏ2 [rad/s]"
    );
    for (k, xp) in run.transverse_at_resets.iter().enumerate() {
        let t = if k == 0 {
            0.0
        } else {
            run.reset_times_s[k - 1]
        };
        crate::outln!(
            "  {k:>3}   {t:<12.6}  {:<10.3e}  {:<+10.3e} {:<+12.3e} {:<+12.3e} {:<+12.3e} {:<+12.3e}",
            scaled_norm(xp),
            xp[0],
            xp[1],
            xp[2],
            xp[3],
            xp[4]
        );
    }
    if let Some(c) = run.contraction(0) {
        crate::outln!("  contraction per revolution: {c:.4}");
    }
    crate::outln!(
        "  largest force applied: |Ft| {:.3} N, Fn {:.3} N; clipped into the cone in {:.1} % of the samples",
        run.max_force_n[0],
        run.max_force_n[1],
        100.0 * run.saturated_fraction
    );
    if on && run.saturated_fraction > crate::systems::devil_stick::control::SATURATION_WARN_FRACTION
    {
        crate::outln!(
            "warning: the feedback saturates: {:.0} % of the samples were clipped into the friction cone; the linear ρ = {:.4} does not describe this run",
            100.0 * run.saturated_fraction,
            ctrl.closed_loop_radius()
        );
    }
    if let Some(path) = &a.csv {
        let header = [
            &super::frame::SAMPLE_COLUMNS[..],
            &["i", "y1_m", "y2_rad", "dy1_m_s", "dy2_rad_s"],
        ]
        .concat();
        let mut t = CsvTable::new(crate::output::OutFile::create(path)?, &header)?;
        for s in &run.samples {
            let x: [f64; 6] = s.state.into();
            let f: [f64; 2] = s.force_n.into();
            t.row((s.t_s, x, f, s.transverse))?;
        }
        t.finish()?.commit()?;
        crate::outln!("  wrote {} ({} samples)", path.display(), run.samples.len());
    }
    if let Some(d) = &run.dropped {
        bail!("{d}");
    }
    Ok(())
}

/// Options of `basin devil-stick`.
pub struct BasinArgs<'a> {
    /// Scenario (built-in name or file).
    pub scenario: Option<&'a str>,
    /// Reads it.
    pub load: Loader,
    /// Cells per side.
    pub grid: usize,
    /// Revolutions per start.
    pub revolutions: usize,
    /// x axis, COORD:HALF_RANGE.
    pub x: &'a str,
    /// y axis, COORD:HALF_RANGE.
    pub y: &'a str,
    /// PNG output.
    pub png: Option<&'a std::path::Path>,
    /// SVG output.
    pub svg: Option<&'a std::path::Path>,
    /// CSV output.
    pub csv: Option<&'a std::path::Path>,
    /// All rows here, or a shard's.
    pub shard: &'a crate::shard::ShardOptions,
    /// One JSON object on stdout instead of the text.
    pub json: bool,
}

/// The section's coordinates as axis labels (θ̇ as dθ: the font's combining dot does not show
/// on θ).
const SECTION_LABELS: [&str; 5] = ["δr", "δθ", "δṙ", "δθ̇", "δφ̇"];
/// Units of the section's coordinates (r, θ, ṙ, θ̇, φ̇).
use super::returns::SECTION_UNITS;
/// Largest half-range accepted per coordinate (the hand's reach, a turn, …).
const SECTION_MAX_HALF: [f64; 5] = [0.5, 3.2, 5.0, 50.0, 50.0];
/// A start is caught once within this of the cycle on φ = 0 (section coordinates).
const CAUGHT_TOL: f64 = 1e-6;

/// Parses COORD:HALF_RANGE.
fn slice_axis(s: &str, which: &str) -> Result<(usize, f64)> {
    use crate::systems::devil_stick::control::SECTION_COORDS;
    let (name, half) = s.split_once(':').with_context(|| {
        format!("--{which} must look like dphi:1.5 (COORD:HALF_RANGE), got {s:?}")
    })?;
    let k = SECTION_COORDS
        .iter()
        .position(|c| *c == name.trim())
        .with_context(|| {
            format!(
                "--{which}: unknown coordinate {name:?}; one of {}",
                SECTION_COORDS.join(", ")
            )
        })?;
    let half: f64 = half
        .trim()
        .parse()
        .with_context(|| format!("--{which}: half-range {half:?} is not a number"))?;
    if !(half.is_finite() && half > 0.0 && half <= SECTION_MAX_HALF[k]) {
        bail!(
            "--{which}: the half-range of {name} must lie in (0, {}] {}, got {half}",
            SECTION_MAX_HALF[k],
            SECTION_UNITS[k]
        );
    }
    Ok((k, half))
}

/// `basin devil-stick`: the closed loop's basin on a 2-D slice of φ = 0, and its multipliers
/// by two routes.
pub fn basin(a: &BasinArgs) -> Result<()> {
    use crate::methods::basin::Slice;
    use crate::methods::basin::SliceFates;
    use crate::systems::devil_stick::control::{
        SECTION_COORDS, closed_loop_basin_rows, closed_loop_return,
    };
    // The parser bounds --grid (1..=1024) and --max-steps (1..=500); the library's callers too.
    if !(1..=1024).contains(&a.grid) || !(1..=500).contains(&a.revolutions) {
        bail!(
            "a devil-stick basin has 1..=1024 cells a side and 1..=500 revolutions, got {} and {}",
            a.grid,
            a.revolutions
        );
    }
    let (kx, hx) = slice_axis(a.x, "x")?;
    let (ky, hy) = slice_axis(a.y, "y")?;
    if kx == ky {
        bail!("--x and --y must be different coordinates");
    }
    if !a.shard.is_shard() {
        crate::output::check_writable([a.csv, a.png, a.svg].into_iter().flatten())?;
    }
    let sc = stick(a.load, a.scenario)?;
    let ctrl = design(
        &sc.config::<super::StickConfig>().scenario.params,
        &sc.config::<super::StickConfig>().scenario.spec,
        sc.config::<super::StickConfig>().scenario.weights,
    )?;
    let ret = closed_loop_return(&ctrl)?;
    if !a.json {
        crate::outln!(
            "Devil stick under its controller: return map on φ = 0 at the cycle, |P(z*) − z*| = {:.1e}",
            ret.return_residual
        );
        crate::outln!(
            "  multipliers, variational + saltation: {}",
            fmt_pairs(&ret.variational)
        );
        crate::outln!(
            "  multipliers, central differences:     {} (max difference {:.1e})",
            fmt_pairs(&ret.finite_differences),
            ret.routes_distance
        );
        crate::outln!(
            "  linear prediction (Riccati design):    {} (off by {:.1e})",
            fmt_pairs(&ret.linear),
            ret.linear_distance
        );
    }
    let slice = Slice {
        axes: [kx, ky],
        half_range: [hx, hy],
        grid: a.grid,
    };
    let started = std::time::Instant::now();
    let rows = slice.grid;
    let bar = crate::output::progress_bar(rows, "rows");
    let fates = closed_loop_basin_rows(&ctrl, &slice, a.revolutions, CAUGHT_TOL, |job| {
        a.shard.items(
            rows,
            |mine| job(mine, &|| bar.inc(1)),
            |row| crate::methods::basin::check_fate_row(row, rows, a.revolutions),
        )
    })?;
    bar.finish_and_clear();
    let Some(fates) = fates else {
        crate::verbs::report_shard(a.shard, rows, "rows")?;
        return Ok(());
    };
    let b = SliceFates::of_rows(&slice, fates);
    let elapsed = started.elapsed().as_secs_f64();
    // The section's coordinates skip φ (index 2 of the state).
    let (nx, ny) = (SECTION_COORDS[kx], SECTION_COORDS[ky]);
    if a.json {
        let plane = format!(
            "φ = 0 through x*(0): δ{nx} ± {hx} {} and δ{ny} ± {hy} {}",
            SECTION_UNITS[kx], SECTION_UNITS[ky]
        );
        let source = a.scenario.unwrap_or(super::SCENARIO.name());
        let mut v = crate::verbs::basin::fates_json(source, &plane, &b, elapsed);
        v["multipliers_variational"] = serde_json::json!(ret.variational);
        v["multipliers_finite_differences"] = serde_json::json!(ret.finite_differences);
        crate::outln!("{v}");
    } else {
        crate::outln!(
            "  basin: grid {g}x{g}, δ{nx} ± {hx} {}, δ{ny} ± {hy} {}, up to {} revolutions; {elapsed:.1} s on {} threads",
            SECTION_UNITS[kx],
            SECTION_UNITS[ky],
            a.revolutions,
            rayon::current_num_threads(),
            g = a.grid
        );
        crate::outln!("  {}", super::control::FATE_WORDS.shares(b.counts()));
    }
    let cx = format!("{nx}_offset_{}", SECTION_UNITS[kx].replace('/', "_"));
    let cy = format!("{ny}_offset_{}", SECTION_UNITS[ky].replace('/', "_"));
    if let Some(path) = a.csv {
        crate::figure::fates::write_csv(path, [&cx, &cy], &b.x_offsets, &b.y_offsets, &b.fates)?;
    }
    for path in [a.png, a.svg].into_iter().flatten() {
        let picture = crate::methods::basin::BasinPicture::new(
            &b,
            format!("{} ({})", SECTION_LABELS[kx], SECTION_UNITS[kx]),
            format!("{} ({})", SECTION_LABELS[ky], SECTION_UNITS[ky]),
            crate::systems::devil_stick::control::FATE_WORDS,
            elapsed,
        );
        let rho = ret
            .variational
            .iter()
            .map(|(re, im)| re.hypot(*im))
            .fold(0.0, f64::max);
        let title = format!(
            "Devil stick: kicks the transverse LQR catches (slice of φ = 0 through x*(0)), ρ = {rho:.3}"
        );
        crate::figure::fates::write_plot(title, &picture, "the cycle", path)?;
    }
    Ok(())
}
