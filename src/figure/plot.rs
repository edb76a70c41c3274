//! Plots as PNG files for the command line (`sweep --png`, `basin --png`), drawn by the app's
//! renderer offscreen: the data with the line and shape passes, axes, ticks, labels and the
//! legend with egui's text.

use std::path::Path;

use anyhow::bail;
use egui::{Align2, Color32, FontId, Pos2, Stroke};
use glam::Vec3;

use super::quiet_input;
use crate::render::axes::ticks_with_decimals;
use crate::render::draw::{DrawList, RectPx, Rgba, ViewportDraw};
use crate::render::offscreen::{Offscreen, write_png};
use crate::render::scene::ortho;
use crate::render::{EguiFrame, Gpu, OFFSCREEN_FORMAT, Renderer};

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    /// Small squares of this size, px.
    Points(f32),
    /// A polyline of this width, px.
    Line(f32),
    /// A dashed polyline of this width, px.
    Dashed(f32),
    /// Big markers (e.g. bifurcations), px.
    Markers(f32),
}

/// One series.
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Colour.
    pub color: Rgba,
    /// Style.
    pub style: Style,
    /// Polylines (each a list of points; points styles use all of them).
    pub parts: Vec<Vec<[f64; 2]>>,
}

/// A filled cell raster (for basins): `values[row][col]` indexes `colors`.
#[derive(Clone, Debug, PartialEq)]
pub struct Raster {
    /// Cells, row 0 at the bottom (y0).
    pub cells: Vec<Vec<usize>>,
    /// Colour of each class.
    pub colors: Vec<Rgba>,
    /// Legend text of each class.
    pub names: Vec<String>,
}

/// A plot.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotSpec {
    /// Title.
    pub title: String,
    /// x-axis label.
    pub x_label: String,
    /// y-axis label.
    pub y_label: String,
    /// x range.
    pub x_range: [f64; 2],
    /// y range.
    pub y_range: [f64; 2],
    /// Series, drawn in order.
    pub series: Vec<Series>,
    /// Optional raster under the series.
    pub raster: Option<Raster>,
    /// The order of the series in the legend (indices into `series`); `None`: drawing order.
    pub legend_order: Option<Vec<usize>>,
}

fn color32(c: Rgba) -> Color32 {
    Color32::from_rgba_unmultiplied(
        (c[0] * 255.0) as u8,
        (c[1] * 255.0) as u8,
        (c[2] * 255.0) as u8,
        (c[3] * 255.0) as u8,
    )
}

/// The legend's entries, top to bottom: the series in the legend's order (each drawn in its
/// style), then the raster's classes that occur (a box each; `None`).
fn legend_entries(spec: &PlotSpec) -> Vec<(&str, Rgba, Option<Style>)> {
    let order: Vec<usize> = spec
        .legend_order
        .clone()
        .unwrap_or_else(|| (0..spec.series.len()).collect());
    let mut entries: Vec<(&str, Rgba, Option<Style>)> = order
        .iter()
        .filter_map(|&i| spec.series.get(i))
        .map(|s| (s.name.as_str(), s.color, Some(s.style)))
        .collect();
    if let Some(r) = &spec.raster {
        // One pass over the cells for the classes that occur.
        let mut occurs = vec![false; r.names.len()];
        for &v in r.cells.iter().flatten() {
            if let Some(o) = occurs.get_mut(v) {
                *o = true;
            }
        }
        for ((name, c), _) in r
            .names
            .iter()
            .zip(&r.colors)
            .zip(&occurs)
            .filter(|(_, o)| **o)
        {
            entries.push((name.as_str(), *c, None));
        }
    }
    entries
}

/// A plot laid out for `size` px: its data, grid and legend column as the renderer draws them.
struct PlotLayout {
    /// The plot area's viewport: the raster, the grid lines and the series.
    viewport: ViewportDraw,
    /// The plot area, px.
    plot: RectPx,
    /// The x ticks and their decimals.
    x_ticks: (Vec<f64>, usize),
    /// The y ticks and their decimals.
    y_ticks: (Vec<f64>, usize),
    /// Centres of the title, the x-axis name and the left end of the y-axis name, px: one
    /// place for the PNG and the SVG, the title's line above the y name's, the y name's above
    /// the top tick label.
    labels: PlotLabels,
}

/// Where a plot's texts go, px: one place for the PNG and the SVG.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotLabels {
    /// The title's centre.
    pub title: (f32, f32),
    /// The x-axis name's centre.
    pub x_name: (f32, f32),
    /// The y-axis name's left end, vertically centred.
    pub y_name: (f32, f32),
}

/// Font sizes of a plot's title and of its other text, px.
pub const TITLE_FONT_PX: f32 = 18.0;
/// See [`TITLE_FONT_PX`].
pub const LABEL_FONT_PX: f32 = 14.0;

/// Lays the plot out for `size` px (shared by the PNG and the SVG).
fn layout_plot(spec: &PlotSpec, size: [u32; 2]) -> anyhow::Result<PlotLayout> {
    let [x0, x1] = spec.x_range;
    let [y0, y1] = spec.y_range;
    if !(x1 > x0 && y1 > y0 && x0.is_finite() && y1.is_finite()) {
        bail!("nothing to plot (empty or invalid ranges)");
    }
    let (w, h) = (size[0] as f32, size[1] as f32);
    // The legend's column fits its longest entry (about 7.8 px per character).
    let longest = spec
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .chain(
            spec.raster
                .iter()
                .flat_map(|r| r.names.iter().map(|n| n.chars().count())),
        )
        .max()
        .unwrap_or(0);
    let legend_w = (60.0 + 7.8 * longest as f32).clamp(230.0, 0.4 * w);
    // From the top: the title's line (centred at 18 px), the y-axis name's (at 48 px, 16 px
    // below the title's lowest glyphs), then the plot, whose top tick label is centred on its
    // top edge (70 px: 7 px below the y name's).
    let plot = RectPx::new(90.0, 70.0, w - 90.0 - legend_w, h - 70.0 - 70.0);
    let labels = PlotLabels {
        title: (plot.x + 0.5 * plot.w, 18.0),
        x_name: (plot.x + 0.5 * plot.w, plot.y + plot.h + 40.0),
        y_name: (12.0, plot.y - 22.0),
    };
    let mut v = ViewportDraw::new(
        plot,
        ortho(x0 as f32, x1 as f32, y0 as f32, y1 as f32),
        Some([1.0, 1.0, 1.0, 1.0]),
    );
    let p = |q: [f64; 2]| Vec3::new(q[0] as f32, q[1] as f32, 0.0);
    if let Some(r) = &spec.raster {
        // One quad per run of equal cells in a row: a 1000×1000 basin is a few ten thousand
        // quads instead of a million (192 bytes of vertices each).
        let rows = r.cells.len();
        for (i, row) in r.cells.iter().enumerate() {
            let cols = row.len();
            let ya = y0 + (y1 - y0) * i as f64 / rows as f64;
            let yb = y0 + (y1 - y0) * (i + 1) as f64 / rows as f64;
            let mut j = 0;
            while j < cols {
                let c = row[j];
                let end = row[j..]
                    .iter()
                    .position(|&v| v != c)
                    .map_or(cols, |n| j + n);
                let xa = x0 + (x1 - x0) * j as f64 / cols as f64;
                let xb = x0 + (x1 - x0) * end as f64 / cols as f64;
                let col = r.colors.get(c).copied().unwrap_or([0.5, 0.5, 0.5, 1.0]);
                v.quad(p([xa, ya]), p([xb, ya]), p([xb, yb]), p([xa, yb]), col);
                j = end;
            }
        }
    }
    let grid = [0.9, 0.9, 0.9, 1.0];
    let (xt, xd) = ticks_with_decimals(x0, x1, 8);
    let (yt, yd) = ticks_with_decimals(y0, y1, 6);
    for &t in &xt {
        v.line(p([t, y0]), p([t, y1]), 1.0, grid);
    }
    for &t in &yt {
        v.line(p([x0, t]), p([x1, t]), 1.0, grid);
    }
    for s in &spec.series {
        for part in &s.parts {
            match s.style {
                Style::Points(px) | Style::Markers(px) => {
                    for q in part {
                        v.line(p(*q), p(*q), px, s.color);
                    }
                }
                Style::Line(px) => v.polyline(part.iter().map(|q| p(*q)), px, s.color),
                Style::Dashed(px) => {
                    let dash = 0.01 * (x1 - x0) as f32;
                    v.dashed_polyline(part.iter().map(|q| p(*q)), dash, px, s.color);
                }
            }
        }
    }
    Ok(PlotLayout {
        viewport: v,
        plot,
        x_ticks: (xt, xd),
        y_ticks: (yt, yd),
        labels,
    })
}

/// Renders the plot to a `size` PNG at `path`.
pub fn render_plot_png(spec: &PlotSpec, size: [u32; 2], path: &Path) -> anyhow::Result<()> {
    crate::output::check_writable([path])?;
    let PlotLayout {
        viewport: v,
        plot,
        x_ticks: (xt, xd),
        y_ticks: (yt, yd),
        labels,
    } = layout_plot(spec, size)?;
    let ([x0, x1], [y0, y1]) = (spec.x_range, spec.y_range);
    let gpu = Gpu::headless()?;
    let target = Offscreen::new(&gpu, size)?;
    let profile = crate::render::RenderProfile::for_adapter(&gpu.adapter.get_info());
    let mut renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, profile);
    let mut draw = DrawList {
        viewports: vec![v],
        clear: [1.0, 1.0, 1.0, 1.0],
        titles: Vec::new(),
        legends: Vec::new(),
    };
    draw.viewports[0].background = Some([1.0, 1.0, 1.0, 1.0]);

    // Text and frame with egui.
    let ctx = egui::Context::default();
    super::fonts::install(&ctx);
    let to_px = |x: f64, y: f64| {
        Pos2::new(
            plot.x + ((x - x0) / (x1 - x0)) as f32 * plot.w,
            plot.y + (1.0 - ((y - y0) / (y1 - y0)) as f32) * plot.h,
        )
    };
    let mut textures = egui::TexturesDelta::default();
    let mut prims = Vec::new();
    for _ in 0..2 {
        let out = ctx.run_ui(quiet_input(size, 1.0, 0.0), |ui| {
            let painter = ui.ctx().layer_painter(egui::LayerId::background());
            let black = Color32::from_rgb(20, 20, 20);
            let font = FontId::proportional(14.0);
            let frame =
                egui::Rect::from_min_size(Pos2::new(plot.x, plot.y), egui::vec2(plot.w, plot.h));
            painter.rect_stroke(
                frame,
                0.0,
                Stroke::new(1.0, black),
                egui::StrokeKind::Outside,
            );
            for &t in &xt {
                let q = to_px(t, y0);
                painter.line_segment([q, q + egui::vec2(0.0, 5.0)], Stroke::new(1.0, black));
                painter.text(
                    q + egui::vec2(0.0, 7.0),
                    Align2::CENTER_TOP,
                    format!("{t:.xd$}"),
                    font.clone(),
                    black,
                );
            }
            for &t in &yt {
                let q = to_px(x0, t);
                painter.line_segment([q, q - egui::vec2(5.0, 0.0)], Stroke::new(1.0, black));
                painter.text(
                    q - egui::vec2(8.0, 0.0),
                    Align2::RIGHT_CENTER,
                    format!("{t:.yd$}"),
                    font.clone(),
                    black,
                );
            }
            painter.text(
                Pos2::new(labels.title.0, labels.title.1),
                Align2::CENTER_CENTER,
                &spec.title,
                FontId::proportional(TITLE_FONT_PX),
                black,
            );
            painter.text(
                Pos2::new(labels.x_name.0, labels.x_name.1),
                Align2::CENTER_CENTER,
                &spec.x_label,
                font.clone(),
                black,
            );
            painter.text(
                Pos2::new(labels.y_name.0, labels.y_name.1),
                Align2::LEFT_CENTER,
                &spec.y_label,
                font.clone(),
                black,
            );
            // Legend: each swatch drawn in its series' style (a dashed series gets dashes).
            let mut y = plot.y + 10.0;
            let lx = plot.x + plot.w + 20.0;
            let mut entry = |name: &str, c: Color32, style: Option<Style>| {
                let (a, b) = (Pos2::new(lx, y), Pos2::new(lx + 22.0, y));
                match style {
                    None => {
                        painter.rect_filled(
                            egui::Rect::from_min_size(
                                Pos2::new(lx, y - 6.0),
                                egui::vec2(22.0, 12.0),
                            ),
                            2.0,
                            c,
                        );
                    }
                    Some(Style::Line(w)) => {
                        painter.line_segment([a, b], Stroke::new(w, c));
                    }
                    Some(Style::Dashed(w)) => {
                        for k in 0..3 {
                            let x = lx + 9.0 * k as f32;
                            painter.line_segment(
                                [Pos2::new(x, y), Pos2::new(x + 5.0, y)],
                                Stroke::new(w, c),
                            );
                        }
                    }
                    Some(Style::Points(w)) => {
                        for k in 0..4 {
                            let q = Pos2::new(lx + 2.0 + 6.0 * k as f32, y);
                            painter.rect_filled(
                                egui::Rect::from_center_size(q, egui::vec2(w, w)),
                                0.0,
                                c,
                            );
                        }
                    }
                    Some(Style::Markers(w)) => {
                        painter.rect_filled(
                            egui::Rect::from_center_size(Pos2::new(lx + 11.0, y), egui::vec2(w, w)),
                            0.0,
                            c,
                        );
                    }
                }
                painter.text(
                    Pos2::new(lx + 30.0, y),
                    Align2::LEFT_CENTER,
                    name,
                    font.clone(),
                    black,
                );
                y += 22.0;
            };
            for (name, c, style) in legend_entries(spec) {
                entry(name, color32(c), style);
            }
        });
        textures.append(out.textures_delta);
        prims = ctx.tessellate(out.shapes, 1.0);
    }
    renderer.render(
        &gpu,
        target.view(),
        size,
        &draw,
        Some(EguiFrame {
            primitives: &prims,
            textures_delta: &textures,
            pixels_per_point: 1.0,
            cached_regions: &[],
            covered_regions: &[],
        }),
    );
    let rgba = target.read_rgba(&gpu)?;
    write_png(path, size, &rgba)?;
    Ok(())
}

/// Renders the plot to an SVG file of `size` px at `path`, laid out as [`render_plot_png`]
/// lays out the PNG: the same data, grid, frame, ticks, labels, title and legend, as vectors and
/// text.
pub fn render_plot_svg(spec: &PlotSpec, size: [u32; 2], path: &Path) -> anyhow::Result<()> {
    use svg::node::element::{ClipPath, Definitions, Line, Rectangle};
    let l = layout_plot(spec, size)?;
    let (w, h) = (size[0] as f32, size[1] as f32);
    let plot = l.plot;
    let [x0, x1] = spec.x_range;
    let [y0, y1] = spec.y_range;
    let to_px = |x: f64, y: f64| {
        (
            plot.x + ((x - x0) / (x1 - x0)) as f32 * plot.w,
            plot.y + (1.0 - ((y - y0) / (y1 - y0)) as f32) * plot.h,
        )
    };
    let black = "rgb(20,20,20)";
    let clip = "plot-area";
    let mut doc = svg::Document::new()
        .set("width", w)
        .set("height", h)
        .set("viewBox", (0, 0, w, h))
        .add(
            Definitions::new().add(
                ClipPath::new().set("id", clip).add(
                    Rectangle::new()
                        .set("x", plot.x)
                        .set("y", plot.y)
                        .set("width", plot.w)
                        .set("height", plot.h),
                ),
            ),
        )
        .add(
            Rectangle::new()
                .set("width", w)
                .set("height", h)
                .set("fill", "white"),
        );
    doc = doc.add(super::svg::data_group(&l.viewport, (0.0, 0.0), clip));
    doc = doc.add(
        Rectangle::new()
            .set("x", plot.x)
            .set("y", plot.y)
            .set("width", plot.w)
            .set("height", plot.h)
            .set("fill", "none")
            .set("stroke", black),
    );
    let tick = |doc: svg::Document, a: (f32, f32), b: (f32, f32)| {
        doc.add(
            Line::new()
                .set("x1", a.0)
                .set("y1", a.1)
                .set("x2", b.0)
                .set("y2", b.1)
                .set("stroke", black),
        )
    };
    let (xd, yd) = (l.x_ticks.1, l.y_ticks.1);
    for &t in &l.x_ticks.0 {
        let q = to_px(t, y0);
        doc = tick(doc, q, (q.0, q.1 + 5.0));
        doc = doc.add(
            super::svg::text(
                q.0,
                q.1 + 7.0,
                14.0,
                "middle",
                "hanging",
                &format!("{t:.xd$}"),
            )
            .set("fill", black),
        );
    }
    for &t in &l.y_ticks.0 {
        let q = to_px(x0, t);
        doc = tick(doc, q, (q.0 - 5.0, q.1));
        doc = doc.add(
            super::svg::text(q.0 - 8.0, q.1, 14.0, "end", "central", &format!("{t:.yd$}"))
                .set("fill", black),
        );
    }
    for (at, size, anchor, words) in [
        (l.labels.title, TITLE_FONT_PX, "middle", &spec.title),
        (l.labels.x_name, LABEL_FONT_PX, "middle", &spec.x_label),
        (l.labels.y_name, LABEL_FONT_PX, "start", &spec.y_label),
    ] {
        doc = doc
            .add(super::svg::text(at.0, at.1, size, anchor, "central", words).set("fill", black));
    }
    // The legend as the PNG's: each series' swatch in its style, then the raster's classes
    // that occur.
    let mut y = plot.y + 10.0;
    let lx = plot.x + plot.w + 20.0;
    for (name, color, style) in legend_entries(spec) {
        let (c, _) = super::svg::paint(color);
        let seg = |x0: f32, x1: f32, width: f32| {
            Line::new()
                .set("x1", x0)
                .set("y1", y)
                .set("x2", x1)
                .set("y2", y)
                .set("stroke", c.clone())
                .set("stroke-width", width)
        };
        let square = |cx: f32, side: f32| {
            Rectangle::new()
                .set("x", cx - 0.5 * side)
                .set("y", y - 0.5 * side)
                .set("width", side)
                .set("height", side)
                .set("fill", c.clone())
        };
        doc = match style {
            None => doc.add(
                Rectangle::new()
                    .set("x", lx)
                    .set("y", y - 6.0)
                    .set("width", 22)
                    .set("height", 12)
                    .set("rx", 2)
                    .set("fill", c.clone()),
            ),
            Some(Style::Line(px)) => doc.add(seg(lx, lx + 22.0, px)),
            Some(Style::Dashed(px)) => (0..3).fold(doc, |d, k| {
                let x = lx + 9.0 * k as f32;
                d.add(seg(x, x + 5.0, px))
            }),
            Some(Style::Points(px)) => {
                (0..4).fold(doc, |d, k| d.add(square(lx + 2.0 + 6.0 * k as f32, px)))
            }
            Some(Style::Markers(px)) => doc.add(square(lx + 11.0, px)),
        };
        doc = doc
            .add(super::svg::text(lx + 30.0, y, 14.0, "start", "central", name).set("fill", black));
        y += 22.0;
    }
    super::svg::write_svg(&doc, path)
}

/// Renders the plot to `path`: SVG for a `.svg` name, else PNG.
pub fn render_plot_file(spec: &PlotSpec, size: [u32; 2], path: &Path) -> anyhow::Result<()> {
    if path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"))
    {
        render_plot_svg(spec, size, path)
    } else {
        render_plot_png(spec, size, path)
    }
}
