//! The command line's output of basins: a CSV of the fates and a PNG raster with the classes
//! read off the data (how many steps or revolutions the converged starts took, in three equal
//! ranges; failures early and late; another attractor; undecided).

use std::io::Write;
use std::path::Path;

use anyhow::{Context, Result};
use orbitscope::app::plot::{PlotSpec, Raster, Series, Style, render_plot_png};
use orbitscope::methods::basin::Fate;

/// Writes `fates[row][col]` as CSV: the two offsets, the fate and its count.
pub fn write_csv(
    path: &Path,
    columns: [&str; 2],
    x_offsets: &[f64],
    y_offsets: &[f64],
    fates: &[Vec<Fate>],
) -> Result<()> {
    let file =
        std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut w = std::io::BufWriter::new(file);
    writeln!(w, "{},{},fate,steps", columns[0], columns[1])?;
    for (row, y) in fates.iter().zip(y_offsets) {
        for (f, x) in row.iter().zip(x_offsets) {
            let (name, k) = match f {
                Fate::Converged(k) => ("converged", *k),
                Fate::Periodic(p) => ("periodic", *p),
                Fate::Fell(k) => ("fell", *k),
                Fate::Undecided => ("undecided", 0),
            };
            writeln!(w, "{x:.9},{y:.9},{name},{k}")?;
        }
    }
    w.flush()?;
    Ok(())
}

/// What the basin picture says in words.
pub struct FatesPlot {
    /// Title.
    pub title: String,
    /// x axis with its unit.
    pub x_label: String,
    /// y axis with its unit.
    pub y_label: String,
    /// Offsets of the first and last column.
    pub x_range: [f64; 2],
    /// Offsets of the first and last row.
    pub y_range: [f64; 2],
    /// What the converged starts count ("steps", "revolutions").
    pub count: &'static str,
    /// What a failure is called ("fell", "dropped").
    pub fell: &'static str,
    /// The unit of "when" for a failure ("step", "revolution").
    pub fell_in: &'static str,
    /// The marker at the origin ("the gait", "the cycle").
    pub target: &'static str,
}

/// Renders the fates as a raster with a legend (1100×800 px).
pub fn write_png(plot: &FatesPlot, fates: &[Vec<Fate>], path: &Path) -> Result<()> {
    // Convergence classes from the data: the counts the converged starts took, split into three
    // equal ranges between the fewest and the most.
    let steps: Vec<usize> = fates
        .iter()
        .flatten()
        .filter_map(|f| match f {
            Fate::Converged(k) => Some(*k),
            _ => None,
        })
        .collect();
    let (kmin, kmax) = (
        steps.iter().copied().min().unwrap_or(0),
        steps.iter().copied().max().unwrap_or(0),
    );
    let third = (kmax - kmin) / 3;
    let (b1, b2) = (kmin + third, kmin + 2 * third);
    let class = |f: &Fate| match f {
        Fate::Converged(k) if *k <= b1 => 0,
        Fate::Converged(k) if *k <= b2 => 1,
        Fate::Converged(_) => 2,
        Fate::Periodic(_) => 3,
        Fate::Fell(k) if *k <= 2 => 4,
        Fate::Fell(_) => 5,
        Fate::Undecided => 6,
    };
    let (count, fell, unit) = (plot.count, plot.fell, plot.fell_in);
    let raster = Raster {
        cells: fates
            .iter()
            .map(|r| r.iter().map(class).collect())
            .collect(),
        colors: vec![
            [0.05, 0.35, 0.75, 1.0],
            [0.35, 0.6, 0.9, 1.0],
            [0.7, 0.85, 1.0, 1.0],
            [0.2, 0.7, 0.3, 1.0],
            [0.55, 0.1, 0.1, 1.0],
            [0.95, 0.55, 0.45, 1.0],
            [0.8, 0.8, 0.8, 1.0],
        ],
        names: vec![
            converged_in(kmin, b1, count),
            converged_in(b1 + 1, b2, count),
            converged_in(b2 + 1, kmax, count),
            "other periodic attractor".into(),
            format!("{fell} in {unit} 1 or 2"),
            format!("{fell} later"),
            "undecided".into(),
        ],
    };
    let spec = PlotSpec {
        title: plot.title.clone(),
        x_label: plot.x_label.clone(),
        y_label: plot.y_label.clone(),
        x_range: plot.x_range,
        y_range: plot.y_range,
        series: vec![Series {
            name: plot.target.into(),
            color: [0.0, 0.0, 0.0, 1.0],
            style: Style::Markers(9.0),
            parts: vec![vec![[0.0, 0.0]]],
        }],
        raster: Some(raster),
        legend_order: None,
    };
    render_plot_png(&spec, [1100, 800], path)
}

/// "converged in 3–5 steps", or "in 4 steps" when the range is one count.
fn converged_in(a: usize, b: usize, count: &str) -> String {
    if a == b {
        format!("converged in {a} {count}")
    } else {
        format!("converged in {a}–{b} {count}")
    }
}
