//! Vector figures (SVG) for papers: a 2-D view of the app, and the command line's plots
//! (`sweep`, `basin`), written through the `svg` crate from the same draw lists the renderer
//! rasterizes — the data's lines and filled shapes, the grid, the frame — with the axes' tick
//! labels and names, the legend and the title as text where the PNG has them.

use std::path::Path;

use anyhow::Context as _;
use glam::Vec3;
use svg::Document;
use svg::node::element::{ClipPath, Definitions, Group, Line, Polygon, Polyline, Rectangle, Text};

use crate::render::axes::{LegendEntry, Mark, NAME_FONT_PT, PlotAxes, TICK_FONT_PT, data_to_px};
use crate::render::draw::{RectPx, Rgba, ViewportDraw, project_to_px};

/// Colour of the figures' text.
const TEXT: &str = "rgb(45,45,45)";

/// An SVG colour and its opacity.
pub(crate) fn paint(c: Rgba) -> (String, f32) {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    (
        format!("rgb({},{},{})", b(c[0]), b(c[1]), b(c[2])),
        c[3].clamp(0.0, 1.0),
    )
}

/// An SVG colour of an opaque egui colour.
fn rgb(c: egui::Color32) -> String {
    format!("rgb({},{},{})", c.r(), c.g(), c.b())
}

/// Rounded to 1/100 px (the files stay small, the positions exact to well under a pixel).
fn r2(v: f32) -> f32 {
    (v * 100.0).round() / 100.0
}

/// A text of `size` px at (x, y), aligned horizontally by `anchor` (SVG's text-anchor) and
/// vertically by `baseline` — which of its lines lies at y: `hanging` (the top of its capitals),
/// `central` (their middle), `text-after-edge` (the bottom of its descenders), else the
/// alphabetic baseline. The line is placed by an explicit offset of the baseline, not by SVG's
/// `dominant-baseline`, which rsvg-convert (and ImageMagick through it) ignores.
pub(crate) fn text(x: f32, y: f32, size: f32, anchor: &str, baseline: &str, s: &str) -> Text {
    Text::new(s)
        .set("x", r2(x))
        .set("y", r2(y + baseline_offset(baseline) * size))
        .set("font-size", size)
        .set("font-family", "DejaVu Sans, sans-serif")
        .set("text-anchor", anchor)
        .set("fill", TEXT)
}

/// Where the alphabetic baseline lies below a text's `baseline` line, in ems (DejaVu Sans:
/// capitals 0.73 em high, descenders 0.24 em deep).
pub(crate) fn baseline_offset(baseline: &str) -> f32 {
    match baseline {
        "hanging" | "text-before-edge" => 0.73,
        "central" | "middle" => 0.365,
        "text-after-edge" | "ideographic" => -0.24,
        _ => 0.0,
    }
}

/// The data of a viewport: filled shapes (each triangle a polygon), then lines — runs of
/// segments of one colour and width that join end to start become one polyline; a segment of
/// zero length is the renderer's square of its width — in px relative to `origin`, clipped to
/// the viewport's rectangle.
pub(crate) fn data_group(v: &ViewportDraw, origin: (f32, f32), clip_id: &str) -> Group {
    let mut g = Group::new().set("clip-path", format!("url(#{clip_id})"));
    let px = |p: [f32; 3]| {
        project_to_px(v, Vec3::from(p)).map(|(x, y)| (r2(x - origin.0), r2(y - origin.1)))
    };
    // Fans of triangles that share their first vertex and continue from the last one (a
    // quad's two halves, a disc's sectors) become one polygon: no seams along the diagonals.
    let polygon = |pts: &[(f32, f32)], color: Rgba| {
        let (fill, opacity) = paint(color);
        let points: Vec<String> = pts.iter().map(|(x, y)| format!("{x},{y}")).collect();
        let poly = Polygon::new()
            .set("points", points.join(" "))
            .set("fill", fill);
        if opacity < 1.0 {
            poly.set("fill-opacity", opacity)
        } else {
            // An outline of the fill's colour hides the hairline seams viewers leave between
            // neighbouring polygons (a basin's rows); it grows a shape by 0.4 px.
            poly.set("stroke", paint(color).0).set("stroke-width", 0.8)
        }
    };
    let mut fan: Vec<(f32, f32)> = Vec::new();
    let mut fan_key: Option<([f32; 3], [f32; 3], Rgba)> = None;
    for tri in v.shapes.chunks_exact(3) {
        let pts: Option<Vec<(f32, f32)>> = tri.iter().map(|s| px(s.pos)).collect();
        let Some(pts) = pts else { continue };
        let continues = fan_key.is_some_and(|(first, last, c)| {
            first == tri[0].pos && last == tri[1].pos && c == tri[0].color
        });
        if continues {
            fan.push(pts[2]);
        } else {
            if let Some((_, _, c)) = fan_key {
                g = g.add(polygon(&fan, c));
            }
            fan = pts;
        }
        fan_key = Some((tri[0].pos, tri[2].pos, tri[0].color));
    }
    if let Some((_, _, c)) = fan_key {
        g = g.add(polygon(&fan, c));
    }
    let mut run: Vec<(f32, f32)> = Vec::new();
    let mut style: Option<(Rgba, f32)> = None;
    let flush = |g: Group, run: &mut Vec<(f32, f32)>, style: Option<(Rgba, f32)>| -> Group {
        let Some((c, w)) = style else {
            run.clear();
            return g;
        };
        if run.len() < 2 {
            run.clear();
            return g;
        }
        let (stroke, opacity) = paint(c);
        let points: Vec<String> = run.iter().map(|(x, y)| format!("{x},{y}")).collect();
        run.clear();
        let mut line = Polyline::new()
            .set("points", points.join(" "))
            .set("fill", "none")
            .set("stroke", stroke)
            .set("stroke-width", w)
            .set("stroke-linejoin", "round");
        if opacity < 1.0 {
            line = line.set("stroke-opacity", opacity);
        }
        g.add(line)
    };
    for l in &v.lines {
        let (Some(a), Some(b)) = (px(l.a), px(l.b)) else {
            continue;
        };
        if a == b {
            g = flush(g, &mut run, style.take());
            let (fill, opacity) = paint(l.color);
            let w = l.width_px;
            g = g.add(
                Rectangle::new()
                    .set("x", r2(a.0 - 0.5 * w))
                    .set("y", r2(a.1 - 0.5 * w))
                    .set("width", w)
                    .set("height", w)
                    .set("fill", fill)
                    .set("fill-opacity", opacity),
            );
            continue;
        }
        let same = style == Some((l.color, l.width_px))
            && run
                .last()
                .is_some_and(|p| (p.0 - a.0).abs() < 0.02 && (p.1 - a.1).abs() < 0.02);
        if !same {
            g = flush(g, &mut run, style.take());
            style = Some((l.color, l.width_px));
            run.push(a);
        }
        run.push(b);
    }
    flush(g, &mut run, style)
}

/// The tick labels and the axis names of a 2-D view, where the app paints them.
fn axes_text(v: &ViewportDraw, a: &PlotAxes, outer: &RectPx, origin: (f32, f32)) -> Group {
    let r = v.rect;
    let (ox, oy) = origin;
    let mut g = Group::new();
    for (t, label) in &a.x_ticks {
        if let Some((x, _)) = data_to_px(v, *t, a.y.range[0]) {
            g = g.add(text(
                x - ox,
                r.y + r.h + 2.0 - oy,
                TICK_FONT_PT,
                "middle",
                "hanging",
                label,
            ));
        }
    }
    for (t, label) in &a.y_ticks {
        if let Some((_, y)) = data_to_px(v, a.x.range[0], *t) {
            g = g.add(text(
                r.x - 4.0 - ox,
                y - oy,
                TICK_FONT_PT,
                "end",
                "central",
                label,
            ));
        }
    }
    g = g.add(text(
        r.x + 0.5 * r.w - ox,
        outer.y + outer.h - 2.0 - oy,
        NAME_FONT_PT,
        "middle",
        "text-after-edge",
        &a.x.name,
    ));
    let (yx, yy) = (outer.x + 3.0 - ox, r.y + 0.5 * r.h - oy);
    g.add(
        text(yx, yy, NAME_FONT_PT, "middle", "hanging", &a.y.name)
            .set("transform", format!("rotate(-90 {} {})", r2(yx), r2(yy))),
    )
}

/// A legend box's size, px: the swatch and the longest name (about 0.6 em a character), a
/// row per entry.
fn legend_size(entries: &[LegendEntry]) -> [f32; 2] {
    let longest = entries
        .iter()
        .map(|e| e.name.chars().count())
        .max()
        .unwrap_or(0);
    [
        38.0 + 0.6 * NAME_FONT_PT * longest as f32,
        NAME_FONT_PT * 1.45 * entries.len() as f32 + 6.0,
    ]
}

/// A legend box with its top-left corner at (x, y): each entry's swatch in its mark, then
/// its name.
fn legend_box(entries: &[LegendEntry], x: f32, y: f32) -> Group {
    let row = NAME_FONT_PT * 1.45;
    let [width, _] = legend_size(entries);
    let mut g = Group::new().add(
        Rectangle::new()
            .set("x", r2(x))
            .set("y", r2(y))
            .set("width", r2(width))
            .set("height", r2(row * entries.len() as f32 + 6.0))
            .set("fill", rgb(super::axes::LEGEND_FILL))
            .set("stroke", rgb(super::axes::LEGEND_STROKE)),
    );
    for (k, e) in entries.iter().enumerate() {
        let cy = y + 3.0 + row * (k as f32 + 0.5);
        let (c, opacity) = paint(e.color);
        let sx = x + 6.0;
        g = match e.mark {
            Mark::Line | Mark::Dashed => {
                let mut l = Line::new()
                    .set("x1", r2(sx))
                    .set("y1", r2(cy))
                    .set("x2", r2(sx + 22.0))
                    .set("y2", r2(cy))
                    .set("stroke", c)
                    .set("stroke-width", 2.5)
                    .set("stroke-opacity", opacity.max(0.5));
                if e.mark == Mark::Dashed {
                    l = l.set("stroke-dasharray", "5 4");
                }
                g.add(l)
            }
            Mark::Dot => g.add(
                Rectangle::new()
                    .set("x", r2(sx + 7.0))
                    .set("y", r2(cy - 4.0))
                    .set("width", 8)
                    .set("height", 8)
                    .set("fill", c),
            ),
            Mark::Box => g.add(
                Rectangle::new()
                    .set("x", r2(sx))
                    .set("y", r2(cy - 6.0))
                    .set("width", 22)
                    .set("height", 12)
                    .set("fill", c)
                    .set("fill-opacity", opacity.max(0.35)),
            ),
        };
        g = g.add(text(
            sx + 30.0,
            cy,
            NAME_FONT_PT,
            "start",
            "central",
            &e.name,
        ));
    }
    g
}

/// A 2-D view of the app (a viewport with axes) as an SVG of its whole rectangle: the
/// background, the data clipped to the plot area, the tick labels and axis names in the
/// margin, the legend in the corner the app puts it, the title at the top left.
pub fn view_svg(v: &ViewportDraw, title: &str) -> anyhow::Result<Document> {
    let a = v
        .axes
        .as_ref()
        .context("this view has no 2-D axes (the mechanism and the 3-D view are not plots)")?;
    let outer = v.frame.unwrap_or(v.rect);
    let origin = (outer.x, outer.y);
    let clip = "plot-area";
    let r = v.rect;
    let mut doc = Document::new()
        .set("width", outer.w)
        .set("height", outer.h)
        .set("viewBox", (0, 0, outer.w, outer.h))
        .add(
            Definitions::new().add(
                ClipPath::new().set("id", clip).add(
                    Rectangle::new()
                        .set("x", r2(r.x - origin.0))
                        .set("y", r2(r.y - origin.1))
                        .set("width", r2(r.w))
                        .set("height", r2(r.h)),
                ),
            ),
        );
    if let Some(bg) = v.background {
        let (fill, _) = paint(bg);
        doc = doc.add(
            Rectangle::new()
                .set("width", outer.w)
                .set("height", outer.h)
                .set("fill", fill),
        );
    }
    doc = doc.add(data_group(v, origin, clip));
    doc = doc.add(axes_text(v, a, &outer, origin));
    if !a.legend.is_empty() {
        let (_, [x, y]) = super::axes::legend_corner(v, legend_size(&a.legend), 0.0);
        doc = doc.add(legend_box(&a.legend, x - origin.0, y - origin.1));
    }
    if !title.is_empty() {
        doc = doc.add(text(6.0, 4.0, 13.0, "start", "hanging", title).set("font-weight", "bold"));
    }
    Ok(doc)
}

/// Writes `doc` to `path`.
pub fn write_svg(doc: &Document, path: &Path) -> anyhow::Result<()> {
    Ok(crate::output::write_bytes(
        path,
        doc.to_string().as_bytes(),
    )?)
}

/// The view `name` of a drawn frame (one of [`crate::render::scene::VIEW_NAMES`]: `phase`,
/// `multipliers`, `bottom-right`; the mechanism and the 3-D view are not plots) as SVG, with
/// the title the app painted on it.
pub fn frame_view_svg(
    draw: &crate::render::draw::DrawList,
    layout: &crate::render::scene::Layout,
    name: &str,
) -> anyhow::Result<Document> {
    let names = crate::render::scene::VIEW_NAMES;
    let k = names
        .iter()
        .position(|n| *n == name)
        .with_context(|| format!("no view {name:?}: one of {}", names.join(", ")))?;
    let rect = layout.views()[k];
    if rect.w < 2.0 || rect.h < 2.0 {
        anyhow::bail!("the view {name:?} is hidden (another view is maximized)");
    }
    let v = draw
        .viewport_at(&rect)
        .with_context(|| format!("the frame draws no view {name:?}"))?;
    if v.axes.is_none() {
        anyhow::bail!(
            "the view {name:?} is not a 2-D plot (SVG is for the plots: phase, multipliers, bottom-right)"
        );
    }
    view_svg(v, draw.title_of(&rect).unwrap_or(""))
}

/// The 2-D views of a drawn frame that can be written as SVG, by name.
pub fn plot_view_names(
    draw: &crate::render::draw::DrawList,
    layout: &crate::render::scene::Layout,
) -> Vec<&'static str> {
    crate::render::scene::VIEW_NAMES
        .iter()
        .zip(layout.views())
        .filter(|(_, r)| r.w >= 2.0 && draw.viewport_at(r).is_some_and(|v| v.axes.is_some()))
        .map(|(n, _)| *n)
        .collect()
}
