//! The compass's commands moved out of `main.rs` so far: `sweep compass` and `basin compass`
//! (the command line's side of the system's folder, like its panels).

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};

use super::basin::{BasinOptions, basin as compute_basin};
use super::model::CompassParams;
use super::sweep::{SweepOptions, sweep as compute_sweep};

fn parse_range(s: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad =
        || anyhow::anyhow!("--slope-deg must look like FROM:TO:N (e.g. 0.5:6:111), got {s:?}");
    if parts.len() != 3 {
        return Err(bad());
    }
    let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite()) || a >= b {
        bail!("--slope-deg range must have FROM < TO, got {s:?}");
    }
    if n < 2 {
        bail!("--slope-deg needs N ≥ 2 points, got {n}");
    }
    if n > 100_000 {
        bail!("--slope-deg N = {n} is too many points (at most 100000)");
    }
    if a <= -45.0 || b >= 45.0 {
        bail!("--slope-deg range must lie in (-45, 45) degrees");
    }
    Ok((0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).to_radians())
        .collect())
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
    png: Option<&PathBuf>,
    json: bool,
) -> Result<()> {
    let slopes = parse_range(range)?;
    params.validate().context("invalid walker parameters")?;
    if keep == 0 {
        bail!("--keep must be at least 1");
    }
    // Fail on unwritable outputs before the work.
    for p in [csv, png].into_iter().flatten() {
        std::fs::File::create(p).with_context(|| format!("cannot write {}", p.display()))?;
    }
    let bar = indicatif::ProgressBar::new(slopes.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("brute force {bar:40} {pos}/{len} slopes ({eta})")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let started = std::time::Instant::now();
    let report = compute_sweep(
        &params,
        &SweepOptions {
            slopes_rad: slopes,
            transient_steps: transient,
            kept_steps: keep,
            max_period: max_period.max(1),
        },
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    let elapsed = started.elapsed().as_secs_f64();
    if let Some(path) = csv {
        let mut w = std::io::BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot write {}", path.display()))?,
        );
        writeln!(
            w,
            "kind,period,slope_deg,inter_leg_rad,cycle_period_s,spectral_radius,stable"
        )?;
        for b in &report.branches {
            for p in &b.points {
                for a in &p.inter_leg_rad {
                    writeln!(
                        w,
                        "branch,{},{:.9},{:.12},{:.12},{:.12},{}",
                        b.period, p.slope_deg, a, p.cycle_period_s, p.spectral_radius, p.stable
                    )?;
                }
            }
        }
        for (s, v) in &report.brute_force {
            for a in v {
                writeln!(w, "brute_force,,{s:.9},{a:.12},,,")?;
            }
        }
        w.flush()?;
    }
    if let Some(path) = png {
        plot_sweep(&report, path)?;
    }
    if json {
        println!("{}", serde_json::to_string(&report)?);
        return Ok(());
    }
    println!(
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
        println!(
            "  period-{} branch: {} points over {}, stable over {}{}",
            b.period,
            b.points.len(),
            range(&all),
            range(&stable),
            b.ended.as_ref().map_or(String::new(), |e| format!("; {e}"))
        );
    }
    println!("Bifurcations:");
    for b in &report.bifurcations {
        println!(
            "  {} at ψ = {:.7}° ({:.9} rad) on the period-{} branch",
            b.kind, b.slope_deg, b.slope_rad, b.period
        );
    }
    for n in &report.notes {
        println!("  note: {n}");
    }
    let falls = report
        .brute_force
        .iter()
        .filter(|(_, v)| v.is_empty())
        .count();
    println!(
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
    use crate::app::plot::{PlotSpec, Series, Style, render_plot_png};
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
    render_plot_png(&spec, [1200, 760], path)
}

/// `basin compass`: the gait's basin on a slice of Γ+ (text, CSV, PNG).
pub fn basin(
    params: CompassParams,
    opts: BasinOptions,
    png: Option<&std::path::Path>,
    csv: Option<&std::path::Path>,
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
    for p in [csv, png].into_iter().flatten() {
        std::fs::File::create(p).with_context(|| format!("cannot write {}", p.display()))?;
    }
    let started = std::time::Instant::now();
    let b = compute_basin(&params, &opts)?;
    let elapsed = started.elapsed().as_secs_f64();
    let [conv, per, fell, und] = b.counts();
    let total = (opts.grid * opts.grid) as f64;
    println!(
        "Basin of the gait at ψ = {:.4}° on Γ+ through z* = (q1, dq1, dq2) = ({:.6}, {:.6}, {:.6})",
        params.slope_rad.to_degrees(),
        b.fixed_point[0],
        b.fixed_point[1],
        b.fixed_point[2]
    );
    println!(
        "  grid {g}x{g}, dq1 ± {:.3} rad/s, dq2 ± {:.3} rad/s, up to {} steps; {:.1} s on {} threads",
        opts.range_dq1,
        opts.range_dq2,
        opts.max_steps,
        elapsed,
        rayon::current_num_threads(),
        g = opts.grid
    );
    println!(
        "  converged {:.1}%, other periodic {:.1}%, fell {:.1}%, undecided {:.1}%",
        100.0 * conv as f64 / total,
        100.0 * per as f64 / total,
        100.0 * fell as f64 / total,
        100.0 * und as f64 / total
    );
    if let Some(path) = csv {
        crate::app::fates::write_csv(
            path,
            ["dq1_offset_rad_s", "dq2_offset_rad_s"],
            &b.dq1,
            &b.dq2,
            &b.fates,
        )?;
    }
    if let Some(path) = png {
        let fates = crate::methods::basin::SliceFates {
            x_offsets: b.dq1.clone(),
            y_offsets: b.dq2.clone(),
            fates: b.fates.clone(),
        };
        let picture = crate::methods::basin::BasinPicture::new(
            &fates,
            "δq̇1 offset (rad/s)".into(),
            "δq̇2 offset (rad/s)".into(),
            crate::systems::compass::basin::FATE_WORDS,
            elapsed,
        );
        let title = format!(
            "Basin of the compass gait at ψ = {:.3}° (slice of Γ+ through x*(0+))",
            params.slope_rad.to_degrees()
        );
        crate::app::fates::write_png(title, &picture, "the gait", path)?;
    }
    Ok(())
}
