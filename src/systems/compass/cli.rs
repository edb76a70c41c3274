//! The compass's commands: `analyze compass`, `simulate compass`, `plan compass`, `sweep
//! compass` and `basin compass` (the command line's side of the system's folder, like its panels).

use crate::table::CsvTable;
use crate::verbs::Loader;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use super::basin::{BasinOptions, BasinSetup};
use super::gait::{GaitOptions, find_gait, find_gait_cold, walk};
use super::model::{CompassBiped, CompassParams, CompassState};
use super::planner::{VhcBasis, hunt_passive_gait, plan_compass_cycle};
use super::report::{CompassReport, analyze_compass};
use super::sweep::{SweepBranches, SweepOptions};
use super::transverse_report::analyze_transverse;

/// A CSV file of the walk's table, put in place when the walk succeeds.
fn csv_file(path: &std::path::Path) -> Result<crate::output::OutFile> {
    Ok(crate::output::OutFile::create(path)?)
}

/// `sweep compass`: the period-1 branch, the cascade and the brute-force walks over the
/// slopes FROM:TO:N, as text, JSON, CSV and PNG.
#[allow(clippy::too_many_arguments)]
pub fn sweep(
    range: &str,
    params: CompassParams,
    max_period: usize,
    transient: usize,
    keep: usize,
    csv: Option<&PathBuf>,
    figures: &[&std::path::Path],
    json: bool,
    shard: &crate::shard::ShardOptions,
) -> Result<()> {
    let slopes = crate::verbs::parse_slope_range_deg(range)?;
    params.validate().context("invalid walker parameters")?;
    if keep == 0 {
        bail!("--keep must be at least 1");
    }
    // Fail on unwritable outputs before the work.
    if !shard.is_shard() {
        crate::output::check_writable(
            csv.map(|p| p.as_path())
                .into_iter()
                .chain(figures.iter().copied()),
        )?;
    }
    let started = std::time::Instant::now();
    let n = slopes.len();
    let branches = SweepBranches::new(
        &params,
        &SweepOptions {
            slopes_rad: slopes,
            transient_steps: transient,
            kept_steps: keep,
            max_period: max_period.max(1),
        },
    )?;
    let bar = crate::output::progress_bar(n, "slopes (brute force)");
    let brute = shard.items(
        n,
        |mine| branches.brute_force(mine, &|| bar.inc(1)),
        |angles: &Vec<f64>| {
            if angles.len() > keep || !angles.iter().all(|a| a.is_finite() && a.abs() < 3.2) {
                return Err(format!(
                    "{} inter-leg angles (at most --keep {keep}, each finite and below π rad)",
                    angles.len()
                ));
            }
            Ok(())
        },
    )?;
    bar.finish_and_clear();
    let Some(brute) = brute else {
        crate::verbs::report_shard(shard, n, "brute-force slopes")?;
        return Ok(());
    };
    let report = branches.report(brute);
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(path) = csv {
        let mut t = CsvTable::new(
            crate::output::OutFile::create(path)?,
            &[
                "kind",
                "period",
                "slope_deg",
                "inter_leg_rad",
                "cycle_period_s",
                "spectral_radius",
                "stable",
            ],
        )?;
        for b in &report.branches {
            for p in &b.points {
                for a in &p.inter_leg_rad {
                    t.row((
                        "branch",
                        Some(b.period),
                        p.slope_deg,
                        a,
                        Some(p.cycle_period_s),
                        Some(p.spectral_radius),
                        Some(p.stable),
                    ))?;
                }
            }
        }
        for (s, v) in &report.brute_force {
            for a in v {
                t.row((
                    "brute_force",
                    None::<usize>,
                    s,
                    a,
                    None::<f64>,
                    None::<f64>,
                    None::<bool>,
                ))?;
            }
        }
        t.finish()?.commit()?;
    }
    for path in figures {
        plot_sweep(&report, path)?;
    }
    if json {
        crate::outln!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    crate::outln!(
        "Sweep of the compass gait over {} slopes ({:.1} s)",
        report.brute_force.len(),
        elapsed
    );
    for b in &report.branches {
        let stable: Vec<&crate::systems::compass::sweep::BranchPointReport> =
            b.points.iter().filter(|p| p.stable).collect();
        let range = |v: &[&crate::systems::compass::sweep::BranchPointReport]| match (
            v.first(),
            v.last(),
        ) {
            (Some(a), Some(z)) => format!("{:.4}° … {:.4}°", a.slope_deg, z.slope_deg),
            _ => "none".to_string(),
        };
        let all: Vec<&_> = b.points.iter().collect();
        crate::outln!(
            "  period-{} branch: {} points over {}, stable over {}{}",
            b.period,
            b.points.len(),
            range(&all),
            range(&stable),
            b.ended.as_ref().map_or(String::new(), |e| format!("; {e}"))
        );
    }
    crate::outln!("Bifurcations:");
    for b in &report.bifurcations {
        crate::outln!(
            "  {} at ψ = {:.7}° ({:.9} rad) on the period-{} branch",
            b.kind,
            b.slope_deg,
            b.slope_rad,
            b.period
        );
    }
    crate::outln!("Physical limits (the checks of `analyze compass`, located by bisection):");
    if report.physical_limits.is_empty() {
        crate::outln!(
            "  none: every branch point is {}",
            if report
                .branches
                .iter()
                .flat_map(|b| &b.points)
                .all(|p| p.physical)
            {
                "physical"
            } else {
                "not physical"
            }
        );
    }
    for l in &report.physical_limits {
        crate::outln!(
            "  the period-{} branch {} physical {} ψ = {:.7}° ({:.9} rad): above it {}",
            l.period,
            if l.physical_below {
                "stops being"
            } else {
                "becomes"
            },
            if l.physical_below { "past" } else { "at" },
            l.slope_deg,
            l.slope_rad,
            if l.physical_below {
                l.reason.clone()
            } else {
                "every check passes".into()
            }
        );
    }
    for n in &report.notes {
        crate::outln!("  note: {n}");
    }
    let falls = report
        .brute_force
        .iter()
        .filter(|(_, v)| v.is_empty())
        .count();
    crate::outln!(
        "Brute force: {} slopes, {} steps after {} transient steps each; the walker fell at {} of them",
        report.brute_force.len(),
        keep,
        transient,
        falls
    );
    Ok(())
}

fn plot_sweep(
    report: &crate::systems::compass::sweep::SweepReport,
    path: &std::path::Path,
) -> Result<()> {
    use crate::figure::plot::{PlotSpec, Series, Style, render_plot_file};
    let mut series = Vec::new();
    let brute: Vec<[f64; 2]> = report
        .brute_force
        .iter()
        .flat_map(|(s, v)| v.iter().map(move |a| [*s, *a]))
        .collect();
    let colors = [
        [0.1, 0.35, 0.8, 1.0],
        [0.1, 0.6, 0.25, 1.0],
        [0.8, 0.45, 0.05, 1.0],
        [0.6, 0.1, 0.6, 1.0],
    ];
    // Longer periods are drawn first, so that a period-2n branch near its birth (where it is
    // close to the period-n one) does not hide the period-n curve; the legend lists period 1
    // first.
    for (bi, b) in report.branches.iter().enumerate().rev() {
        let color = colors[bi.min(colors.len() - 1)];
        let n = b.period;
        for stable in [true, false] {
            // One polyline per impact index and per run of equal stability.
            let mut parts: Vec<Vec<[f64; 2]>> = Vec::new();
            for k in 0..n {
                let mut cur: Vec<[f64; 2]> = Vec::new();
                for p in &b.points {
                    if p.stable == stable {
                        cur.push([p.slope_deg, p.inter_leg_rad[k]]);
                    } else if !cur.is_empty() {
                        parts.push(std::mem::take(&mut cur));
                    }
                }
                if !cur.is_empty() {
                    parts.push(cur);
                }
            }
            series.push(Series {
                name: format!(
                    "period {n}, {}",
                    if stable {
                        "stable"
                    } else {
                        "unstable (dashed)"
                    }
                ),
                color,
                style: if stable {
                    Style::Line(2.5)
                } else {
                    Style::Dashed(1.5)
                },
                parts,
            });
        }
    }
    let marks: Vec<[f64; 2]> = report
        .bifurcations
        .iter()
        .filter(|b| b.kind == "period doubling")
        .filter_map(|b| {
            report
                .branches
                .iter()
                .find(|br| br.period == b.period)
                .and_then(|br| {
                    br.points.iter().min_by(|x, y| {
                        (x.slope_deg - b.slope_deg)
                            .abs()
                            .total_cmp(&(y.slope_deg - b.slope_deg).abs())
                    })
                })
                .map(|p| [b.slope_deg, p.inter_leg_rad[0]])
        })
        .collect();
    // Legend: the branches in period order (they were pushed in reverse), then the rest.
    let n_branch_series = series.len();
    let mut legend_order: Vec<usize> = (0..n_branch_series)
        .rev()
        .collect::<Vec<_>>()
        .chunks(2)
        .flat_map(|c| c.iter().rev().copied().collect::<Vec<_>>())
        .collect();
    legend_order.extend(n_branch_series..n_branch_series + 2);
    series.push(Series {
        name: "brute force (walked)".into(),
        color: [0.15, 0.15, 0.15, 0.55],
        style: Style::Points(2.0),
        parts: vec![brute],
    });
    series.push(Series {
        name: "period doubling".into(),
        color: [0.85, 0.1, 0.1, 1.0],
        style: Style::Markers(9.0),
        parts: vec![marks],
    });
    let xs: Vec<f64> = report.brute_force.iter().map(|(s, _)| *s).collect();
    let ys: Vec<f64> = series
        .iter()
        .flat_map(|s| s.parts.iter().flatten().map(|p| p[1]))
        .filter(|v| v.is_finite())
        .collect();
    let (x0, x1) = (
        xs.first().copied().unwrap_or(0.0),
        xs.last().copied().unwrap_or(1.0),
    );
    let (y0, y1) = ys
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(*v), b.max(*v))
        });
    let pad = 0.05 * (y1 - y0).max(1e-3);
    let spec = PlotSpec {
        title: "Compass gait: bifurcation diagram in the slope".into(),
        x_label: "slope ψ (degrees)".into(),
        y_label: "post-impact inter-leg angle q1 − q2 (rad)".into(),
        x_range: [x0, x1],
        y_range: [y0 - pad, y1 + pad],
        legend_order: Some(legend_order),
        series,
        raster: None,
    };
    render_plot_file(&spec, [1200, 760], path)
}

/// `basin compass`: the gait's basin on a slice of Γ+ (text, CSV, PNG and SVG figures; or a
/// shard's rows to a partial file).
pub fn basin(
    params: CompassParams,
    opts: BasinOptions,
    figures: &[&std::path::Path],
    csv: Option<&std::path::Path>,
    shard: &crate::shard::ShardOptions,
    json: bool,
) -> Result<()> {
    if !(1..=4096).contains(&opts.grid) {
        bail!("--grid must lie in 1..=4096, got {}", opts.grid);
    }
    if opts.max_steps == 0 {
        bail!("--max-steps must be at least 1");
    }
    for (name, v) in [
        ("--range-dq1", opts.range_dq1),
        ("--range-dq2", opts.range_dq2),
    ] {
        if !(v.is_finite() && v > 0.0 && v <= 20.0) {
            bail!("{name} must lie in (0, 20] rad/s, got {v}");
        }
    }
    if !shard.is_shard() {
        crate::output::check_writable(csv.into_iter().chain(figures.iter().copied()))?;
    }
    let started = std::time::Instant::now();
    let setup = BasinSetup::new(&params, &opts)?;
    eprintln!("{}", setup.early_exit_note());
    let rows = setup.row_count();
    let bar = crate::output::progress_bar(rows, "rows");
    let Some(fates) = shard.items(
        rows,
        |mine| setup.rows(mine, &|| bar.inc(1)),
        |row| crate::methods::basin::check_fate_row(row, opts.grid, opts.max_steps),
    )?
    else {
        bar.finish_and_clear();
        crate::verbs::report_shard(shard, rows, "rows")?;
        return Ok(());
    };
    bar.finish_and_clear();
    let b = setup.finish(fates);
    let elapsed = started.elapsed().as_secs_f64();
    let validity = setup.validity();
    if json {
        let slice = crate::methods::basin::SliceFates {
            x_offsets: b.dq1.clone(),
            y_offsets: b.dq2.clone(),
            fates: b.fates.clone(),
        };
        let plane = format!(
            "Γ+ through z* = (q1, dq1, dq2) = ({}, {}, {}): δdq1 ± {} rad/s and δdq2 ± {} rad/s",
            b.fixed_point[0], b.fixed_point[1], b.fixed_point[2], opts.range_dq1, opts.range_dq2
        );
        let mut v = crate::verbs::basin::fates_json("compass", &plane, &slice, elapsed);
        v["slope_rad"] = params.slope_rad.into();
        v["physical"] = validity.physical.into();
        v["unphysical"] = serde_json::json!(validity.reasons);
        crate::outln!("{v}");
    } else {
        crate::outln!(
            "Basin of the gait at ψ = {:.4}° on Γ+ through z* = (q1, dq1, dq2) = ({:.6}, {:.6}, {:.6})",
            params.slope_rad.to_degrees(),
            b.fixed_point[0],
            b.fixed_point[1],
            b.fixed_point[2]
        );
        crate::outln!(
            "  grid {g}x{g}, dq1 ± {:.3} rad/s, dq2 ± {:.3} rad/s, up to {} steps; {:.1} s on {} threads",
            opts.range_dq1,
            opts.range_dq2,
            opts.max_steps,
            elapsed,
            rayon::current_num_threads(),
            g = opts.grid
        );
        crate::outln!("  {}", super::basin::FATE_WORDS.shares(b.counts()));
        if !validity.physical {
            crate::outln!(
                "  NOT PHYSICAL: the cycle at the basin's centre is not a gait: {}",
                validity.reasons.join("; ")
            );
        }
    }
    if let Some(path) = csv {
        crate::figure::fates::write_csv(
            path,
            ["dq1_offset_rad_s", "dq2_offset_rad_s"],
            &b.dq1,
            &b.dq2,
            &b.fates,
        )?;
    }
    if figures.is_empty() {
        return Ok(());
    }
    let fates = crate::methods::basin::SliceFates {
        x_offsets: b.dq1,
        y_offsets: b.dq2,
        fates: b.fates,
    };
    let picture = crate::methods::basin::BasinPicture::new(
        &fates,
        "δq̇1 offset (rad/s)".into(),
        "δq̇2 offset (rad/s)".into(),
        crate::systems::compass::basin::FATE_WORDS,
        elapsed,
    );
    drop(fates);
    let title = format!(
        "Basin of the compass gait at ψ = {:.3}° (slice of Γ+ through x*(0+))",
        params.slope_rad.to_degrees()
    );
    for path in figures {
        crate::figure::fates::write_plot(title.clone(), &picture, "the gait", path)?;
    }
    Ok(())
}

pub use super::scenario::parse_perturbation;

fn fmt_c(c: &[f64; 2]) -> String {
    if c[1] == 0.0 {
        format!("{:+.10}", c[0])
    } else {
        format!(
            "{:+.10} {:+.10}i  (|.| = {:.10})",
            c[0],
            c[1],
            c[0].hypot(c[1])
        )
    }
}

/// The physical checks of a cycle, and the verdict.
fn print_validity(v: &crate::methods::contact::Validity) -> Result<()> {
    for line in v.lines() {
        crate::outln!("  {line}");
    }
    Ok(())
}

fn print_report(r: &CompassReport) -> Result<()> {
    let v4 = |v: &[f64; 4]| format!("[{:+.8}, {:+.8}, {:+.8}, {:+.8}]", v[0], v[1], v[2], v[3]);
    crate::outln!("Passive compass biped, period-1 gait");
    crate::outln!(
        "  slope                 {:.6} rad = {:.4} deg",
        r.slope_rad,
        r.slope_deg
    );
    crate::outln!("  period Te             {:.10} s", r.period_s);
    crate::outln!("  x*(0+) [q1 dq1 q2 dq2] {}", v4(&r.fixed_point));
    crate::outln!("  x*(Te-)               {}", v4(&r.pre_impact));
    crate::outln!("  f*(0)                 {}", v4(&r.field_at_start));
    crate::outln!("  m+                    {}", v4(&r.guard_normal));
    crate::outln!("  cos(m+, f*(0))        {:.6}", r.cos_normal_field);
    crate::outln!(
        "  Newton                {} iterations, residual {:.2e}",
        r.newton_iterations,
        r.newton_residual
    );
    crate::outln!("  Poincare map on T Gamma+ (basis e1=(1,0,-1,0), e2=(0,1,0,0), e3=(0,0,0,1)):");
    for row in &r.poincare_jacobian {
        crate::outln!("    [{:+.10} {:+.10} {:+.10}]", row[0], row[1], row[2]);
    }
    crate::outln!("  multipliers (exact: variational equations + saltation)");
    for c in &r.multipliers {
        crate::outln!("    {}", fmt_c(c));
    }
    crate::outln!("  multipliers (central differences of the return map)");
    for c in &r.multipliers_fd {
        crate::outln!("    {}", fmt_c(c));
    }
    crate::outln!("  max |J_exact - J_fd|  {:.2e}", r.jacobian_fd_max_diff);
    crate::outln!("  spectral radius       {:.10}", r.spectral_radius);
    crate::outln!(
        "  contraction per step  {}  (simulated walkers, steps {}..{} of {}, {})",
        r.contraction_per_step
            .map_or("undetermined".to_string(), |c| format!("{c:.10}")),
        r.contraction.window[0],
        r.contraction.window[1],
        r.contraction.steps,
        r.contraction.dominant
    );
    print_validity(&r.validity)?;
    crate::outln!(
        "  {} is {}",
        if r.physical {
            "gait"
        } else {
            "cycle (not a gait)"
        },
        if r.spectral_radius < 1.0 {
            "STABLE"
        } else {
            "UNSTABLE"
        }
    );
    if let Some(note) = &r.lecture_comparison_note {
        crate::outln!("Lecture comparison: {note}");
    } else {
        crate::outln!("Lecture comparison");
    }
    for item in &r.lecture_comparison {
        crate::outln!(
            "  {:<18} lecture {:<22} ours {:<26} {}",
            item.quantity,
            item.lecture,
            item.ours,
            if item.agrees { "ok" } else { "DIFFERS" }
        );
        crate::outln!("      {}", item.explanation);
    }
    Ok(())
}

/// `analyze compass`: the gait, its multipliers three ways, the lecture comparison (and with
/// `transverse` the recovered constraint, the transverse linearization and the sections).
pub fn analyze(params: CompassParams, json: bool, transverse: bool) -> Result<()> {
    let report = analyze_compass(&params)?;
    let extra = if transverse {
        let gait = find_gait_cold(&params, &GaitOptions::default())?;
        Some(analyze_transverse(&gait).context("transverse analysis failed")?)
    } else {
        None
    };
    if json {
        let mut v = serde_json::to_value(&report)?;
        if let (Some(t), Some(obj)) = (&extra, v.as_object_mut()) {
            obj.insert("vhc".into(), serde_json::to_value(&t.vhc)?);
            obj.insert("transverse".into(), serde_json::to_value(&t.transverse)?);
            obj.insert("sections".into(), serde_json::to_value(&t.sections)?);
        }
        crate::outln!("{}", serde_json::to_string(&v)?);
    } else {
        print_report(&report)?;
        if let Some(t) = &extra {
            print_transverse(t, report.lecture_comparison_note.as_deref())?;
        }
    }
    Ok(())
}

fn print_matrix(name: &str, m: &[[f64; 3]; 3]) -> Result<()> {
    for (i, row) in m.iter().enumerate() {
        let label = if i == 0 { name } else { "" };
        crate::outln!(
            "  {label:<22}[{:+.9} {:+.9} {:+.9}]",
            row[0],
            row[1],
            row[2]
        );
    }
    Ok(())
}

fn print_eigs(name: &str, v: &[[f64; 2]]) -> Result<()> {
    let parts: Vec<String> = v
        .iter()
        .map(|c| format!("{:+.9}{:+.9}i (|.| = {:.9})", c[0], c[1], c[0].hypot(c[1])))
        .collect();
    crate::outln!("  {name:<22}{}", parts.join(", "));
    Ok(())
}

/// The transverse report; the comparison with the lecture's A0 only where the lecture's
/// numbers apply (`not_compared` says why not).
fn print_transverse(
    t: &crate::systems::compass::transverse_report::TransverseReport,
    not_compared: Option<&str>,
) -> Result<()> {
    let tr = &t.transverse;
    crate::outln!("Virtual holonomic constraint and hybrid transverse linearization");
    crate::outln!("  constraint            {}", t.vhc.generator);
    crate::outln!(
        "  annihilator B⊥        [{}, {}]  (of the hip-torque input)",
        t.vhc.annihilator[0],
        t.vhc.annihilator[1]
    );
    crate::outln!("  |phi' − dq2/dq1|      {:.2e}", t.vhc.phi_prime_mismatch);
    crate::outln!("  max |I| on the cycle  {:.2e}", tr.max_integral_on_cycle);
    crate::outln!(
        "  gamma+/gamma-         theta = {:+.6} / {:+.6} rad; jump dtheta+ = {:.6} dtheta- (leaves Z by {:.1e})",
        t.vhc.gamma_plus_theta,
        t.vhc.gamma_minus_theta,
        t.vhc.jump_gain,
        t.vhc.jump_leaves_z
    );
    crate::outln!("  x_perp                [I, y, dy], y = q2 − phi(q1)");
    print_matrix("A0 = L Phi_perp(Te)", &tr.a0)?;
    print_matrix("L", &tr.jump)?;
    print_matrix("Phi_perp(Te)", &tr.arc_transition)?;
    crate::outln!(
        "  Phi_perp two routes   {:.2e} (integrating A(tau) vs projected variational equations)",
        tr.arc_transition_route_difference
    );
    print_eigs("eig(A0)", &tr.eigenvalues)?;
    crate::outln!("  vs Poincare map       {:.2e}", tr.eigenvalues_vs_poincare);
    let c = &tr.lecture_a0_comparison;
    if let Some(why) = not_compared {
        crate::outln!("  lecture A0            {why}");
    } else {
        print_lecture_a0(c)?;
    }
    crate::outln!("Moving Poincare sections (eigenvalues of the linearized return map)");
    for s in &t.sections {
        crate::outln!(
            "  {:<22}{} phases, max |eig − multipliers| = {:.2e}",
            s.family,
            s.tau_s.len(),
            s.max_difference
        );
    }
    Ok(())
}

fn print_lecture_a0(
    c: &crate::systems::compass::transverse_report::LectureA0Comparison,
) -> Result<()> {
    print_matrix("lecture A0", &c.lecture_a0)?;
    print_eigs("eig(lecture A0)", &c.lecture_eigenvalues)?;
    print_eigs("eig(A0), no proj.", &c.without_projection_eigenvalues)?;
    crate::outln!(
        "  trace lecture / ours  {:+.6} / {:+.6}",
        c.trace[0],
        c.trace[1]
    );
    crate::outln!(
        "  det lecture / ours    {:+.6} / {:+.6}",
        c.determinant[0],
        c.determinant[1]
    );
    crate::outln!("  comparison            {}", c.explanation);
    Ok(())
}

/// `simulate compass-lqr`: the actuated walker under the hybrid transverse LQR (or without it).
#[allow(clippy::too_many_arguments)]
pub fn simulate_controlled(
    params: CompassParams,
    n_steps: usize,
    perturb: Option<&str>,
    csv: Option<&PathBuf>,
    on: bool,
    q: &str,
    r: f64,
) -> Result<()> {
    use crate::systems::compass::lqr::{LqrWeights, design, walk_controlled};
    let qv: Vec<f64> = q
        .split(',')
        .map(|v| v.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("--q must be three numbers like 1,10,1, got {q:?}"))?;
    if qv.len() != 3 || qv.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
        bail!("--q must be three non-negative numbers like 1,10,1, got {q:?}");
    }
    if !(r.is_finite() && r > 0.0) {
        bail!("--r must be a positive number, got {r}");
    }
    let weights = LqrWeights {
        q: [qv[0], qv[1], qv[2]],
        q_jump: [qv[0], qv[1], qv[2]],
        r,
        ..LqrWeights::default()
    };
    let delta = match perturb {
        Some(s) => parse_perturbation(s)?,
        None => CompassState::new(0.0, 0.02, 0.0, -0.05),
    };
    let mut out = match csv {
        Some(path) => Some(CsvTable::new(
            csv_file(path)?,
            &["step", "distance_to_gait", "max_hip_torque_nm"],
        )?),
        None => None,
    };
    let d = design(&params, weights).context("controller design failed")?;
    let rho_cl = d.riccati.closed_loop_radius();
    crate::outln!(
        "actuated compass at {:.4} deg: period-1 gait Te = {:.6} s, open-loop rho = {:.6} ({}); hybrid transverse LQR (Q = diag({q}), R = {r}): closed-loop rho = {:.6}, Riccati periodic after {} periods",
        params.slope_rad.to_degrees(),
        d.gait.period_s,
        d.gait.spectral_radius(),
        if d.gait.spectral_radius() < 1.0 {
            "stable"
        } else {
            "unstable"
        },
        rho_cl,
        d.riccati.periods
    );
    crate::outln!(
        "controller {}; start x0 = x*(0+) + [{}, {}, {}, {}]",
        if on { "ON" } else { "OFF (u = 0)" },
        delta[0],
        delta[1],
        delta[2],
        delta[3]
    );
    let w = walk_controlled(&d, &(d.gait.fixed_point + delta), n_steps, on);
    crate::outln!("  step  |z - z*| on Gamma+   max |u| (N m)");
    for (k, (dist, u)) in w.distances.iter().zip(&w.max_torque_nm).enumerate() {
        crate::outln!("  {:>4}  {dist:<20.6e} {u:.3e}", k + 1);
        if let Some(o) = out.as_mut() {
            o.row((k + 1, dist, u))?;
        }
    }
    let out = out.map(|o| o.finish()).transpose()?;
    if on {
        if let Some(c) = w.contraction(2) {
            crate::outln!("  measured contraction per step {c:.6} (predicted {rho_cl:.6})");
        }
    } else if let Some(last) = w.distances.last() {
        crate::outln!(
            "  open loop: |z - z*| = {last:.3e} after {} steps (the unstable gait is left)",
            w.distances.len()
        );
    }
    if let Some(f) = w.failure {
        bail!("the walk of {n_steps} steps failed: {f}");
    }
    if let Some(o) = out {
        o.commit()?;
    }
    Ok(())
}

/// `simulate compass`: walk `n_steps` from the gait plus a perturbation, report the distances.
pub fn simulate(
    params: CompassParams,
    n_steps: usize,
    perturb: Option<&str>,
    csv: Option<&PathBuf>,
    tol: f64,
    json: bool,
) -> Result<()> {
    if !(1e-14..=1e-4).contains(&tol) {
        bail!("--tol must lie in [1e-14, 1e-4], got {tol}");
    }
    let delta = match perturb {
        Some(s) => parse_perturbation(s)?,
        None => CompassState::zeros(),
    };
    let opts = GaitOptions::default();
    let model = CompassBiped::new(params)?;
    let gait = find_gait_cold(&params, &opts)?;
    let walk_opts = GaitOptions {
        sim: crate::dynamics::SimOptions::with_tol(tol),
        ..opts
    };
    let mut out = match csv {
        Some(path) => Some(CsvTable::new(
            csv_file(path)?,
            &[
                "step",
                "t_s",
                "period_s",
                "q1_rad",
                "dq1_rad_s",
                "q2_rad",
                "dq2_rad_s",
                "distance_to_gait",
            ],
        )?),
        None => None,
    };
    let x0 = gait.fixed_point + delta;
    let result = walk(&model, &x0, n_steps, &walk_opts);
    let validity = super::validity::check(&model, &gait.fixed_point, gait.period_s, None);
    let mut t = 0.0;
    let rows: Vec<[f64; 7]> = result
        .steps
        .iter()
        .map(|s| {
            t += s.duration_s;
            let x = s.post;
            let dist = (x - gait.fixed_point).norm();
            [t, s.duration_s, x[0], x[1], x[2], x[3], dist]
        })
        .collect();
    if json {
        let v = serde_json::json!({
            "slope_rad": params.slope_rad,
            "period_s": gait.period_s,
            "fixed_point": gait.fixed_point.as_slice(),
            "perturbation": delta.as_slice(),
            "physical": validity.physical,
            "unphysical": validity.reasons,
            "steps": rows.iter().enumerate().map(|(k, r)| serde_json::json!({
                "step": k + 1,
                "t_s": r[0],
                "duration_s": r[1],
                "x_plus": &r[2..6],
                "distance_to_gait": r[6],
            })).collect::<Vec<_>>(),
            "failure": result.failure.as_ref().map(|e| e.to_string()),
        });
        crate::outln!("{v}");
    } else {
        crate::outln!(
            "{} at {:.4} deg: Te = {:.8} s; start x0 = x*(0+) + [{}, {}, {}, {}]",
            if validity.physical { "gait" } else { "cycle" },
            params.slope_rad.to_degrees(),
            gait.period_s,
            delta[0],
            delta[1],
            delta[2],
            delta[3]
        );
        if !validity.physical {
            crate::outln!(
                "NOT PHYSICAL (the walk below follows the equations, not a walker): {}",
                validity.reasons.join("; ")
            );
        }
        crate::outln!(
            "{:>5} {:>12} {:>12} {:>13} {:>13} {:>13} {:>13} {:>11}",
            "step",
            "t_s",
            "period_s",
            "q1",
            "dq1",
            "q2",
            "dq2",
            "|x-x*|"
        );
        for (k, row) in rows.iter().enumerate() {
            crate::outln!(
                "{:>5} {:>12.6} {:>12.8} {:>+13.8} {:>+13.8} {:>+13.8} {:>+13.8} {:>11.3e}",
                k + 1,
                row[0],
                row[1],
                row[2],
                row[3],
                row[4],
                row[5],
                row[6]
            );
        }
    }
    if let Some(w) = out.as_mut() {
        for (k, row) in rows.iter().enumerate() {
            w.row((k + 1, *row))?;
        }
    }
    let out = out.map(|w| w.finish()).transpose()?;
    if let Some(e) = result.failure {
        bail!("the walk of {n_steps} steps failed {e}");
    }
    if let Some(w) = out {
        w.commit()?;
    }
    Ok(())
}

/// The figures asked for: the PNG and the SVG, if given.
fn figures<'a>(png: &'a Option<PathBuf>, svg: &'a Option<PathBuf>) -> Vec<&'a std::path::Path> {
    [png, svg]
        .into_iter()
        .flatten()
        .map(|p| p.as_path())
        .collect()
}

/// `plan compass`: a hybrid cycle of the actuated compass on a parametric constraint
/// q2 = φ(q1, P) (`vhc` bezier:K or cheb:K, one or two jumps), or with `hunt` a passive gait
/// hunted on a Chebyshev constraint; reported as text or JSON and checked by simulation.
pub fn plan(
    params: CompassParams,
    vhc: &str,
    jumps: usize,
    step_rad: f64,
    hunt: bool,
    json: bool,
) -> Result<()> {
    if hunt {
        let degree = if vhc == "bezier:6" {
            40
        } else {
            match VhcBasis::parse(vhc)? {
                (VhcBasis::Chebyshev, d) => d,
                (VhcBasis::Bezier, _) => {
                    bail!("--hunt uses a Chebyshev constraint (--vhc cheb:K)")
                }
            }
        };
        let h = hunt_passive_gait(&params, degree, step_rad)?;
        let x = h.fixed_point;
        let check = find_gait(
            &params,
            &nalgebra::Vector3::new(x[0], x[1], x[3]),
            &GaitOptions::default(),
        );
        if json {
            crate::outln!(
                "{}",
                serde_json::to_string(&serde_json::json!({
                    "hunted": h,
                    "newton_from_hunted": check.as_ref().ok().map(|g| serde_json::json!({
                        "fixed_point": [g.fixed_point[0], g.fixed_point[1], g.fixed_point[2], g.fixed_point[3]],
                        "period_s": g.period_s,
                        "spectral_radius": g.spectral_radius(),
                    })),
                }))?
            );
            return Ok(());
        }
        let a = &h.cycle.arcs[0];
        crate::outln!(
            "Passive gait hunted with a Chebyshev constraint of degree {} ({} homotopy/degree stages)",
            h.cycle.degree,
            h.stages
        );
        crate::outln!("  residual              {:.2e}", h.cycle.residual);
        crate::outln!(
            "  x*(0+)                [{:+.9}, {:+.9}, {:+.9}, {:+.9}]",
            x[0],
            x[1],
            x[2],
            x[3]
        );
        crate::outln!("  period                {:.9} s", a.duration_s);
        crate::outln!("  max |hip torque| on the arc {:.2e} N·m", a.max_torque_nm);
        match check {
            Ok(g) => {
                let d = (0..4)
                    .map(|i| (x[i] - g.fixed_point[i]).abs())
                    .fold(0.0, f64::max);
                crate::outln!(
                    "  Newton shooting from it: |Δx*(0+)| = {d:.2e}, Te = {:.9} s, ρ = {:.4} ({})",
                    g.period_s,
                    g.spectral_radius(),
                    if g.spectral_radius() < 1.0 {
                        "stable"
                    } else {
                        "unstable"
                    }
                );
            }
            Err(e) => crate::outln!("  Newton shooting from it failed: {e}"),
        }
        return Ok(());
    }
    let (basis, degree) = VhcBasis::parse(vhc)?;
    let c = plan_compass_cycle(&params, basis, degree, jumps, step_rad)?;
    if json {
        crate::outln!("{}", serde_json::to_string(&c)?);
        return Ok(());
    }
    crate::outln!(
        "Planned cycle of the actuated compass at ψ = {:.4}° with φ = {vhc} on [{:.3}, {:.3}] rad",
        params.slope_rad.to_degrees(),
        c.domain[0],
        c.domain[1]
    );
    crate::outln!(
        "  residual              {:.2e} ({} iterations)",
        c.residual,
        c.iterations
    );
    for (k, a) in c.arcs.iter().enumerate() {
        let b = a.boundary;
        crate::outln!(
            "  arc {}: theta+ {:+.6}, theta- {:+.6}, dtheta+ {:+.6}, dtheta- {:+.6}",
            k + 1,
            b[0],
            b[1],
            b[2],
            b[3]
        );
        crate::outln!(
            "         duration {:.6} s, max |hip torque| {:.3} N·m, min dtheta² {:.4}",
            a.duration_s,
            a.max_torque_nm,
            a.min_theta_dot_sq
        );
        let coeffs: Vec<String> = a.coeffs.iter().map(|v| format!("{v:+.6}")).collect();
        crate::outln!("         P = [{}]", coeffs.join(", "));
    }
    crate::outln!(
        "  check: computed-torque closed loop from the planned start returns to it within {:.2e} after {:.6} s",
        c.simulated_return_error,
        c.simulated_period_s
    );
    Ok(())
}

/// The scenario and the walker's overrides, shared by the compass's commands and the app.
#[derive(clap::Args, Debug, Clone, Default)]
pub struct WalkerArgs {
    /// Scenario: a built-in name or a TOML file (the help lists the names from the registry).
    #[arg(
        long,
        help = "Scenario: a built-in name ({builtins}) or a TOML file; the options below override its walker. `orbitscope scenario dump NAME` writes a starting point."
    )]
    pub scenario: Option<String>,
    /// Slope ψ in degrees (default: the lecture's 0.05 rad).
    #[arg(long, conflicts_with = "slope_rad", allow_hyphen_values = true)]
    pub slope_deg: Option<f64>,
    /// Slope ψ in radians.
    #[arg(long, allow_hyphen_values = true)]
    pub slope_rad: Option<f64>,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub body: BodyArgs,
}

/// The walker's masses and lengths (everything but the slope).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct BodyArgs {
    /// Leg mass m, kg.
    #[arg(long, allow_hyphen_values = true)]
    pub leg_mass_kg: Option<f64>,
    /// Hip mass m_H, kg.
    #[arg(long, allow_hyphen_values = true)]
    pub hip_mass_kg: Option<f64>,
    /// Foot → leg centre of mass distance a, m.
    #[arg(long, allow_hyphen_values = true)]
    pub a_m: Option<f64>,
    /// Leg centre of mass → hip distance b, m.
    #[arg(long, allow_hyphen_values = true)]
    pub b_m: Option<f64>,
    /// Gravity g, m/s².
    #[arg(long, allow_hyphen_values = true)]
    pub gravity_m_s2: Option<f64>,
}

impl BodyArgs {
    /// The walker `p` with the given values set.
    pub fn apply(&self, p: &mut CompassParams) {
        use crate::seam::set_if;
        set_if(&mut p.leg_mass_kg, self.leg_mass_kg);
        set_if(&mut p.hip_mass_kg, self.hip_mass_kg);
        set_if(&mut p.a_m, self.a_m);
        set_if(&mut p.b_m, self.b_m);
        set_if(&mut p.gravity_m_s2, self.gravity_m_s2);
    }
}

impl WalkerArgs {
    /// The scenario (built-in "compass" by default) with the walker's overrides applied to
    /// its compass configuration.
    ///
    /// Every scenario whose system has the walker's named numbers (`walker.slope_rad`, …: the
    /// compass and the planned compass) takes the same overrides, through its system; another
    /// system's scenario takes none (given one, it is an error rather than silently ignored).
    pub fn loaded(&self, load: Loader) -> Result<crate::seam::LoadedScenario> {
        let mut sc = load(self.scenario.as_deref().unwrap_or("compass"))?;
        let mut values: Vec<(&str, f64)> = Vec::new();
        let slope = self.slope_rad.or(self.slope_deg.map(f64::to_radians));
        let given = [
            ("walker.slope_rad", slope),
            ("walker.leg_mass_kg", self.body.leg_mass_kg),
            ("walker.hip_mass_kg", self.body.hip_mass_kg),
            ("walker.a_m", self.body.a_m),
            ("walker.b_m", self.body.b_m),
            ("walker.gravity_m_s2", self.body.gravity_m_s2),
        ];
        for (name, v) in given {
            if let Some(v) = v {
                values.push((name, v));
            }
        }
        if values.is_empty() {
            return Ok(sc);
        }
        let has_walker = sc
            .system
            .params(sc.kind, &sc.systems)
            .iter()
            .any(|(n, _)| n.starts_with("walker."));
        if !has_walker {
            bail!(
                "scenario {} is a {} scenario: the walker's options (--slope-deg, --slope-rad, --leg-mass-kg, --hip-mass-kg, --a-m, --b-m, --gravity-m-s2) are for compass scenarios; set its parameters in its scenario file (`orbitscope scenario dump {}`)",
                sc.source,
                sc.kind.name(),
                sc.kind.name()
            );
        }
        let system = sc.system;
        system
            .set_params(sc.kind, &values, &mut sc.systems)
            .map_err(anyhow::Error::msg)?;
        Ok(sc)
    }

    /// The walker of a compass scenario (an error for another system's).
    pub fn params(&self, load: Loader) -> Result<CompassParams> {
        let sc = self.loaded(load)?;
        if sc.system.id() != super::ID {
            bail!(
                "scenario {} is a {} scenario, which has no walker (try `orbitscope analyze {}`)",
                sc.source,
                sc.kind.name(),
                sc.system.id()
            );
        }
        Ok(sc.config::<super::CompassConfig>().params)
    }
}

/// `analyze compass`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    #[command(flatten)]
    walker: WalkerArgs,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Add the virtual holonomic constraint, the hybrid transverse linearization (A0, L,
    /// Φ⊥(Te), the comparison with the lecture's A0) and the moving Poincaré sections.
    #[arg(long)]
    transverse: bool,
}

/// `simulate compass`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    #[command(flatten)]
    walker: WalkerArgs,
    /// Number of steps (1–1 000 000).
    #[arg(long, value_parser = crate::verbs::count(1, crate::verbs::MAX_STEPS))]
    steps: usize,
    /// Perturbation added to the start x*(0+), e.g. `q1=0.01,dq2=-0.05` (rad, rad/s; names
    /// q1, dq1, q2, dq2).
    #[arg(long)]
    perturb: Option<String>,
    /// Write the per-step table as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print one JSON object instead of the table (the gait, the start, each step's x(0+)
    /// and distance to the gait, the failure if the walk fell).
    #[arg(long)]
    json: bool,
    /// Hip-torque controller (the actuated compass): `on` = hybrid transverse LQR on the
    /// period-1 gait, `off` = the same walker with u = 0. Without this option: the passive
    /// walker's step table.
    #[arg(long, value_parser = ["on", "off"])]
    controller: Option<String>,
    /// LQR state weights diag(Q) on x⊥ = [I, y, dy] (also used at the jump).
    #[arg(long, default_value = "1,10,1")]
    q: String,
    /// LQR input weight R on the hip torque.
    #[arg(long, default_value = "0.1")]
    r: String,
    /// The passive walk's integration tolerance (rtol = atol), in [1e-14, 1e-4] (the gait
    /// itself is always found at the default 1e-12).
    #[arg(long, default_value_t = 1e-12)]
    tol: f64,
}

/// `sweep compass`.
#[derive(clap::Args, Debug)]
struct SweepArgs {
    /// The walker: a compass scenario (built-in or a file); the options below override its
    /// masses and lengths. Default: the lecture's walker.
    #[arg(long)]
    scenario: Option<String>,
    /// Slopes, degrees: FROM:TO:N (N ≥ 2 points, FROM < TO). Default with --scenario: 9
    /// slopes from the file's slope ψ to 1.25 ψ.
    #[arg(long, allow_hyphen_values = true)]
    slope_deg: Option<String>,
    #[command(flatten)]
    body: BodyArgs,
    /// Follow the cascade up to this period (1–64).
    #[arg(long, default_value_t = 8, value_parser = crate::verbs::count(1, 64))]
    max_period: usize,
    /// Transient steps of the brute-force walks (0–100 000).
    #[arg(long, default_value_t = 150, value_parser = crate::verbs::count(0, 100_000))]
    transient: usize,
    /// Steps recorded after the transient (1–10 000).
    #[arg(long, default_value_t = 24, value_parser = crate::verbs::count(1, 10_000))]
    keep: usize,
    /// Write the branch points and the brute-force diagram as CSV.
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Plot the bifurcation diagram as PNG.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Plot the bifurcation diagram as SVG (vector: the same axes, labels and legend).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    #[command(flatten)]
    shard: crate::verbs::ShardArgs,
}

/// `basin compass`.
#[derive(clap::Args, Debug)]
struct BasinArgs {
    #[command(flatten)]
    walker: WalkerArgs,
    /// Cells per side (1–4096).
    #[arg(long, default_value_t = 256, value_parser = crate::verbs::count(1, crate::verbs::MAX_GRID))]
    grid: usize,
    /// Steps walked per point (1–10 000).
    #[arg(long, default_value_t = 50, value_parser = crate::verbs::count(1, crate::verbs::MAX_RETURNS))]
    max_steps: usize,
    /// Half-range of the δq̇1 offsets, rad/s.
    #[arg(long, default_value_t = 0.4, allow_hyphen_values = true)]
    range_dq1: f64,
    /// Half-range of the δq̇2 offsets, rad/s.
    #[arg(long, default_value_t = 1.5, allow_hyphen_values = true)]
    range_dq2: f64,
    /// Plot the basin as PNG.
    #[arg(long)]
    png: Option<PathBuf>,
    /// Plot the basin as SVG (vector: the same axes, labels and legend).
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Write the grid as CSV (dq1, dq2, fate, steps).
    #[arg(long)]
    csv: Option<PathBuf>,
    /// Print one JSON object instead of the table (the same keys as every basin's, with the
    /// slope and the cycle's physics).
    #[arg(long)]
    json: bool,
    /// Walk every start to its end, without the early exit near the gait (the same fates:
    /// the exit stops only where the gait's second-order model decides the step count).
    #[arg(long)]
    no_early_exit: bool,
    #[command(flatten)]
    shard: crate::verbs::ShardArgs,
}

/// `plan compass`.
#[derive(clap::Args, Debug)]
struct PlanArgs {
    #[command(flatten)]
    walker: WalkerArgs,
    /// Basis and degree of φ: bezier:K or cheb:K.
    #[arg(long, default_value = "bezier:6")]
    vhc: String,
    /// Impacts per cycle: 1 (a symmetric gait) or 2 (a limping gait, the second step 0.02 rad
    /// longer).
    #[arg(long, default_value_t = 1)]
    jumps: usize,
    /// Design step angle θ+ (stance-leg angle just after the impact), rad.
    #[arg(long, default_value_t = 0.2, allow_hyphen_values = true)]
    step_rad: f64,
    /// Hunt for a passive gait instead: homotopy from the planned actuated cycle to zero hip
    /// torque, then raise the degree (uses a Chebyshev φ; --vhc cheb:K sets the final degree,
    /// default 40).
    #[arg(long)]
    hunt: bool,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The compass's command line.
pub struct CompassCli;

impl crate::verbs::SystemCli for CompassCli {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn command(&self, verb: crate::verbs::Verb) -> Option<clap::Command> {
        use crate::verbs::{Verb, command};
        Some(match verb {
            Verb::Analyze => command::<AnalyzeArgs>(
                super::ID,
                "The compass biped's period-1 gait: Te, x*(0+), the multipliers by two routes.",
            ),
            Verb::Simulate => command::<SimulateArgs>(
                super::ID,
                "Walk from the gait (or a perturbed start), passive or under the hip-torque LQR.",
            ),
            Verb::Sweep => command::<SweepArgs>(
                super::ID,
                "Follow the gait over a slope range: branches, period doubling, fold, complex pair turning real, the cascade and the brute-force diagram.",
            ),
            Verb::Basin => command::<BasinArgs>(
                super::ID,
                "Γ+ through the gait, δq̇1 and δq̇2 offsets: converge (in how many steps), another periodic attractor, fall (when).",
            ),
            Verb::Plan => command::<PlanArgs>(
                super::ID,
                "A hybrid cycle of the actuated compass (hip torque) on q2 = φ(q1, P): solve for P and the boundary values, report the torque, check by simulating the closed loop.",
            ),
        })
    }

    fn run(&self, verb: crate::verbs::Verb, m: &clap::ArgMatches, load: Loader) -> Result<()> {
        use crate::verbs::{Verb, args};
        match verb {
            Verb::Analyze => {
                let a: AnalyzeArgs = args(m)?;
                analyze(a.walker.params(load)?, a.json, a.transverse)
            }
            Verb::Simulate => {
                let a: SimulateArgs = args(m)?;
                let params = a.walker.params(load)?;
                match a.controller {
                    Some(_) if a.json => bail!(
                        "--json is for the passive walk's steps; with --controller, write the table with --csv"
                    ),
                    Some(mode) => {
                        let r = a.r.trim().parse::<f64>().map_err(|_| {
                            anyhow::anyhow!("--r must be a positive number, got {:?}", a.r)
                        })?;
                        simulate_controlled(
                            params,
                            a.steps,
                            a.perturb.as_deref(),
                            a.csv.as_ref(),
                            mode == "on",
                            &a.q,
                            r,
                        )
                    }
                    None => simulate(
                        params,
                        a.steps,
                        a.perturb.as_deref(),
                        a.csv.as_ref(),
                        a.tol,
                        a.json,
                    ),
                }
            }
            Verb::Sweep => {
                let a: SweepArgs = args(m)?;
                let walker = WalkerArgs {
                    scenario: a.scenario.clone(),
                    slope_deg: None,
                    slope_rad: None,
                    body: a.body.clone(),
                };
                let params = if a.scenario.is_some() {
                    walker.params(load)?
                } else {
                    let mut p = CompassParams::default();
                    a.body.apply(&mut p);
                    p
                };
                let range = match (&a.slope_deg, &a.scenario) {
                    (Some(r), _) => r.clone(),
                    (None, Some(_)) if params.slope_rad > 0.0 => {
                        let d = params.slope_rad.to_degrees();
                        format!("{d}:{}:9", 1.25 * d)
                    }
                    _ => bail!(
                        "sweep compass needs the slopes to follow: --slope-deg FROM:TO:N (e.g. 0.5:6:111)"
                    ),
                };
                sweep(
                    &range,
                    params,
                    a.max_period,
                    a.transient,
                    a.keep,
                    a.csv.as_ref(),
                    &figures(&a.png, &a.svg),
                    a.json,
                    &a.shard.options()?,
                )
            }
            Verb::Basin => {
                let a: BasinArgs = args(m)?;
                basin(
                    a.walker.params(load)?,
                    BasinOptions {
                        grid: a.grid,
                        max_steps: a.max_steps,
                        range_dq1: a.range_dq1,
                        range_dq2: a.range_dq2,
                        early_exit: !a.no_early_exit,
                        ..BasinOptions::default()
                    },
                    &figures(&a.png, &a.svg),
                    a.csv.as_deref(),
                    &a.shard.options()?,
                    a.json,
                )
            }
            Verb::Plan => {
                let a: PlanArgs = args(m)?;
                plan(
                    a.walker.params(load)?,
                    &a.vhc,
                    a.jumps,
                    a.step_rad,
                    a.hunt,
                    a.json,
                )
            }
        }
    }
}
