//! The command line's output of basins: a CSV of the fates and a PNG raster of the
//! [`BasinPicture`] (its classes read off the data) with a legend.

use crate::table::CsvTable;
use std::path::Path;

use crate::figure::plot::{PlotSpec, Raster, Series, Style, render_plot_file};
use crate::methods::basin::{BasinPicture, Fate};
use crate::render::scene::palette;
use anyhow::Result;

/// Writes `fates[row][col]` as CSV: the two offsets, the fate and its count.
pub fn write_csv(
    path: &Path,
    columns: [&str; 2],
    x_offsets: &[f64],
    y_offsets: &[f64],
    fates: &[Vec<Fate>],
) -> Result<()> {
    let mut t = CsvTable::new(
        crate::output::OutFile::create(path)?,
        &[columns[0], columns[1], "fate", "steps"],
    )?;
    for (row, y) in fates.iter().zip(y_offsets) {
        for (f, x) in row.iter().zip(x_offsets) {
            let (name, k) = match f {
                Fate::Converged(k) => ("converged", *k),
                Fate::Periodic(p) => ("periodic", *p),
                Fate::Fell(k) => ("fell", *k),
                Fate::Rest(k) => ("rest", *k),
                Fate::Undecided => ("undecided", 0),
            };
            t.row((x, y, name, k))?;
        }
    }
    t.finish()?.commit()?;
    Ok(())
}

/// Renders the picture as a raster with a legend (1100×800 px), a marker named `target` at the
/// picture's fixed point: SVG for a `.svg` path, else PNG.
pub fn write_plot(title: String, picture: &BasinPicture, target: &str, path: &Path) -> Result<()> {
    let raster = Raster {
        cells: picture
            .cells
            .iter()
            .map(|r| r.iter().map(|&c| c as usize).collect())
            .collect(),
        colors: palette::BASIN.to_vec(),
        names: picture.names.clone(),
    };
    let spec = PlotSpec {
        title,
        x_label: picture.x_label.clone(),
        y_label: picture.y_label.clone(),
        x_range: picture.x_range,
        y_range: picture.y_range,
        series: vec![Series {
            name: target.into(),
            color: [0.0, 0.0, 0.0, 1.0],
            style: Style::Markers(9.0),
            parts: vec![vec![picture.target]],
        }],
        raster: Some(raster),
        legend_order: None,
    };
    render_plot_file(&spec, [1100, 800], path)
}
