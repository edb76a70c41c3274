//! The text of the views' axes, painted with egui where the scene's axes data put it
//! ([`crate::render::axes`]): tick labels and axis names (with units) in each 2-D view's
//! margin, the legend in the plot area's top right corner, the 3-D view's axis names and end
//! values at the projected ends of its axes.
//!
//! egui keeps the laid-out text of the last frame (its galley cache), so labels that do not
//! change are not laid out again.

use egui::{Align2, Color32, FontId, Pos2, Rect, Stroke, Vec2};
use glam::Vec3;

use crate::render::axes::{
    Axes3d, LegendEntry, Mark, NAME_FONT_PT, PlotAxes, TICK_FONT_PT, data_to_px, format_tick,
};
use crate::render::draw::{DrawList, Rgba, ViewportDraw, project_to_px};

/// The colour of axis text.
pub const TEXT: Color32 = Color32::from_rgb(45, 45, 45);

/// An egui colour of a scene colour.
pub fn color32(c: Rgba) -> Color32 {
    let b = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    Color32::from_rgba_unmultiplied(b(c[0]), b(c[1]), b(c[2]), b(c[3]))
}

/// How the legend boxes are filled.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LegendFill {
    /// [`LEGEND_FILL`], opaque: the software render profile's region cache keeps their pixels.
    Opaque,
    /// [`LEGEND_FILL_SEE_THROUGH`]: the curves under a box show through (the standard profile).
    SeeThrough,
}

/// Paints the axes' text of every view of `draw` (px) at `ppp` px per point, and their
/// legends if `legends` is given, filled so; returns the opaque legends' boxes, points (the
/// renderer may keep their pixels, see [`crate::render::region_cache`]).
pub fn paint(
    painter: &egui::Painter,
    draw: &DrawList,
    ppp: f32,
    legends: Option<LegendFill>,
) -> Vec<Rect> {
    let mut boxes = Vec::new();
    for v in &draw.viewports {
        // A hidden view (another one maximized) has no text.
        let whole = v.frame.unwrap_or(v.rect);
        if whole.w < 2.0 || whole.h < 2.0 {
            continue;
        }
        if let Some(a) = &v.axes {
            paint_2d(painter, v, a, ppp);
            if let Some(fill) = legends {
                boxes.extend(legend(painter, v, &a.legend, ppp, fill));
            }
        }
        if let Some(a) = &v.axes3d {
            paint_3d(painter, v, a, ppp);
            if let Some(fill) = legends {
                boxes.extend(legend(painter, v, &a.legend, ppp, fill));
            }
        }
    }
    boxes
}

fn pt(x_px: f32, y_px: f32, ppp: f32) -> Pos2 {
    Pos2::new(x_px / ppp, y_px / ppp)
}

fn paint_2d(painter: &egui::Painter, v: &ViewportDraw, a: &PlotAxes, ppp: f32) {
    let r = v.rect;
    let outer = v.frame.unwrap_or(r);
    let tick = FontId::proportional(TICK_FONT_PT);
    let name = FontId::proportional(NAME_FONT_PT);
    for (t, label) in &a.x_ticks {
        let Some((px, _)) = data_to_px(v, *t, a.y.range[0]) else {
            continue;
        };
        painter.text(
            pt(px, r.y + r.h + 2.0 * ppp, ppp),
            Align2::CENTER_TOP,
            label,
            tick.clone(),
            TEXT,
        );
    }
    for (t, label) in &a.y_ticks {
        let Some((_, py)) = data_to_px(v, a.x.range[0], *t) else {
            continue;
        };
        painter.text(
            pt(r.x - 4.0 * ppp, py, ppp),
            Align2::RIGHT_CENTER,
            label,
            tick.clone(),
            TEXT,
        );
    }
    // The x name centred under the tick labels, the y name rotated along the left edge.
    painter.text(
        pt(r.x + 0.5 * r.w, outer.y + outer.h - 2.0 * ppp, ppp),
        Align2::CENTER_BOTTOM,
        &a.x.name,
        name.clone(),
        TEXT,
    );
    let galley = painter.layout_no_wrap(a.y.name.clone(), name, TEXT);
    let size = galley.size();
    let centre = pt(outer.x + 3.0 * ppp, r.y + 0.5 * r.h, ppp) + Vec2::new(0.0, size.x * 0.5);
    painter.add(
        egui::epaint::TextShape::new(centre, galley, TEXT).with_angle(-std::f32::consts::FRAC_PI_2),
    );
}

/// Where the 3-D view `v` names its axis `k`: just beyond the axis's far end, px.
fn axis_label_point(v: &ViewportDraw, k: usize) -> Option<(f32, f32)> {
    let mut p = Vec3::splat(-1.0);
    p[k] = 1.16;
    project_to_px(v, p)
}

fn paint_3d(painter: &egui::Painter, v: &ViewportDraw, a: &Axes3d, ppp: f32) {
    let name = FontId::proportional(NAME_FONT_PT);
    let tick = FontId::proportional(TICK_FONT_PT);
    let Some(centre) = project_to_px(v, Vec3::ZERO) else {
        return;
    };
    for k in 0..3 {
        // Beyond the axis's far end, away from the cube's centre on screen: the name, and under
        // it the values from the origin corner to the far end.
        let Some(end) = axis_label_point(v, k) else {
            continue;
        };
        let away = Vec2::new(end.0 - centre.0, end.1 - centre.1).normalized();
        let at = pt(end.0, end.1, ppp) + 6.0 * away;
        if !v.rect.contains(at.x * ppp, at.y * ppp) {
            continue;
        }
        // The anchor on the side facing the centre, so the text grows outward.
        let side = |d: f32| match d {
            d if d > 0.4 => egui::Align::Min,
            d if d < -0.4 => egui::Align::Max,
            _ => egui::Align::Center,
        };
        let anchor = Align2([side(away.x), side(away.y)]);
        let [lo, hi] = a.ranges[k];
        let digits = decimals_for(hi - lo);
        let range = format!("{} → {}", format_tick(lo, digits), format_tick(hi, digits));
        let mut job = egui::text::LayoutJob::default();
        job.append(
            &a.names[k],
            0.0,
            egui::TextFormat::simple(name.clone(), TEXT),
        );
        job.append(
            &format!("\n{range}"),
            0.0,
            egui::TextFormat::simple(tick.clone(), TEXT),
        );
        job.halign = anchor.x();
        let galley = painter.layout_job(job);
        let rect = anchor.anchor_size(at, galley.size());
        // Kept inside the view.
        let view = Rect::from_min_size(
            pt(v.rect.x, v.rect.y, ppp),
            Vec2::new(v.rect.w, v.rect.h) / ppp,
        )
        .shrink(2.0);
        let shift = Vec2::new(
            (view.left() - rect.left()).max(0.0) + (view.right() - rect.right()).min(0.0),
            (view.top() - rect.top()).max(0.0) + (view.bottom() - rect.bottom()).min(0.0),
        );
        let rect = rect.translate(shift);
        // A galley with halign draws around its position's x.
        let x = match anchor.x() {
            egui::Align::Min => rect.left(),
            egui::Align::Center => rect.center().x,
            egui::Align::Max => rect.right(),
        };
        painter.galley(Pos2::new(x, rect.top()), galley, TEXT);
    }
}

/// Decimals enough to tell values a `span` apart in about three digits.
fn decimals_for(span: f64) -> usize {
    if !(span.is_finite() && span > 0.0) {
        return 2;
    }
    ((2.0 - span.log10().floor()).max(0.0) as usize).min(6)
}

/// The corner of the view `v` (its anchor and the box's top-left corner, px; the top corners
/// `top_px` down) where a legend box of `size_px` covers the fewest drawn points: the ends and midpoints of its lines and
/// the vertices of its shapes (not the grid and the frame).
pub fn legend_corner(v: &ViewportDraw, size_px: [f32; 2], top_px: f32) -> (Align2, [f32; 2]) {
    let (r, m) = (v.rect, 6.0);
    let [w, h] = size_px;
    let corners = [
        (Align2::RIGHT_TOP, [r.x + r.w - m - w, r.y + m + top_px]),
        (Align2::LEFT_TOP, [r.x + m, r.y + m + top_px]),
        (Align2::RIGHT_BOTTOM, [r.x + r.w - m - w, r.y + r.h - m - h]),
        (Align2::LEFT_BOTTOM, [r.x + m, r.y + r.h - m - h]),
    ];
    let decoration = |c: &Rgba| *c == crate::render::axes::GRID || *c == crate::render::axes::FRAME;
    let points = v
        .lines
        .iter()
        .filter(|l| !decoration(&l.color))
        .flat_map(|l| {
            let (a, b) = (Vec3::from(l.a), Vec3::from(l.b));
            [a, b, 0.5 * (a + b)]
        })
        .chain(v.shapes.iter().map(|s| Vec3::from(s.pos)));
    let mut counts = [0usize; 4];
    for (x, y) in points.filter_map(|p| project_to_px(v, p)) {
        for (k, (_, [cx, cy])) in corners.iter().enumerate() {
            if x >= *cx && x <= cx + w && y >= *cy && y <= cy + h {
                counts[k] += 1;
            }
        }
    }
    // The 3-D view's axis labels beyond the axes' ends are never covered if a corner is free
    // of them (where the painter keeps them: pulled inside the view).
    if v.axes3d.is_some() {
        for k in 0..3 {
            if let Some((x, y)) = axis_label_point(v, k) {
                let x = x.clamp(r.x + 40.0, (r.x + r.w - 40.0).max(r.x + 40.0));
                let y = y.clamp(r.y + 15.0, (r.y + r.h - 15.0).max(r.y + 15.0));
                for (k, (_, [cx, cy])) in corners.iter().enumerate() {
                    if x >= *cx - 40.0
                        && x <= cx + w + 40.0
                        && y >= *cy - 15.0
                        && y <= cy + h + 15.0
                    {
                        counts[k] += 1 << 20;
                    }
                }
            }
        }
    }
    // The first corner of the fewest (top right on a tie).
    let best = (0..4).min_by_key(|&k| counts[k]).unwrap_or(0);
    corners[best]
}

/// The fill of a legend box: opaque, so that the renderer keeps the box's pixels from frame
/// to frame whatever moves under it (a see-through box's pixels change with the curves under
/// it and cost its ~500 triangles every frame: the everything-on frame's three legends were
/// ~8 M of its 67 M instructions on lavapipe).
pub const LEGEND_FILL: Color32 = Color32::WHITE;

/// The see-through fill of a legend box: white at 84 %, the curves under it faint.
pub const LEGEND_FILL_SEE_THROUGH: Color32 = Color32::from_rgba_premultiplied(214, 214, 214, 214);

/// The legend box's border.
pub const LEGEND_STROKE: Color32 = Color32::from_gray(190);

/// The legend box of the view `v`, in the corner where it hides the least: each entry's
/// swatch in its mark, then its name. Returns the box (points), if painted opaque.
fn legend(
    painter: &egui::Painter,
    v: &ViewportDraw,
    entries: &[LegendEntry],
    ppp: f32,
    fill: LegendFill,
) -> Option<Rect> {
    if entries.is_empty() {
        return None;
    }
    // Small views get a smaller legend; one that would still hide more than a third of the
    // plot is left out (maximize the view to see it).
    let small = v.rect.w / ppp < 320.0 || v.rect.h / ppp < 220.0;
    let font_pt = if small {
        TICK_FONT_PT - 1.0
    } else {
        NAME_FONT_PT
    };
    let font = FontId::proportional(font_pt);
    let galleys: Vec<_> = entries
        .iter()
        .map(|e| painter.layout_no_wrap(e.name.clone(), font.clone(), TEXT))
        .collect();
    let (swatch, gap, pad) = if small {
        (14.0, 4.0, 3.0)
    } else {
        (20.0, 6.0, 4.0)
    };
    let row_h =
        galleys.iter().map(|g| g.size().y).fold(font_pt, f32::max) + if small { 0.0 } else { 2.0 };
    let text_w = galleys.iter().map(|g| g.size().x).fold(0.0, f32::max);
    let size = Vec2::new(
        2.0 * pad + swatch + gap + text_w,
        2.0 * pad + row_h * entries.len() as f32,
    );
    if size.x * size.y * ppp * ppp > v.rect.w * v.rect.h / 3.0 {
        return None;
    }
    // The 3-D view has no margin: its title's line is kept free.
    let top = if v.axes3d.is_some() { 20.0 * ppp } else { 0.0 };
    let (_, [x, y]) = legend_corner(v, [size.x * ppp, size.y * ppp], top);
    // On whole pixels, square: the box's inside is one opaque rectangle.
    let rect = Rect::from_min_max(
        pt(x.round(), y.round(), ppp),
        pt((x + size.x * ppp).round(), (y + size.y * ppp).round(), ppp),
    );
    // The fill and a pixel-wide border as plain quads (not egui's anti-aliased shapes, whose
    // feathering fades across the box's edge): every pixel of the box opaque and its own.
    let mut mesh = egui::Mesh::default();
    mesh.add_colored_rect(
        rect,
        match fill {
            LegendFill::Opaque => LEGEND_FILL,
            LegendFill::SeeThrough => LEGEND_FILL_SEE_THROUGH,
        },
    );
    let px = 1.0 / ppp;
    for edge in [
        Rect::from_min_max(rect.min, Pos2::new(rect.max.x, rect.min.y + px)),
        Rect::from_min_max(Pos2::new(rect.min.x, rect.max.y - px), rect.max),
        Rect::from_min_max(rect.min, Pos2::new(rect.min.x + px, rect.max.y)),
        Rect::from_min_max(Pos2::new(rect.max.x - px, rect.min.y), rect.max),
    ] {
        mesh.add_colored_rect(edge, LEGEND_STROKE);
    }
    painter.add(egui::Shape::mesh(mesh));
    for (i, (e, g)) in entries.iter().zip(galleys).enumerate() {
        let y = rect.top() + pad + row_h * (i as f32 + 0.5);
        let x = rect.left() + pad;
        let c = color32(e.color);
        match e.mark {
            Mark::Line => {
                painter.line_segment(
                    [Pos2::new(x, y), Pos2::new(x + swatch, y)],
                    Stroke::new(2.5, c),
                );
            }
            Mark::Dashed => {
                for k in 0..3 {
                    let xa = x + 7.5 * k as f32;
                    painter.line_segment(
                        [Pos2::new(xa, y), Pos2::new(xa + 4.0, y)],
                        Stroke::new(2.0, c),
                    );
                }
            }
            Mark::Dot => {
                painter.circle_filled(Pos2::new(x + 0.5 * swatch, y), 4.0, c);
            }
            Mark::Box => {
                painter.rect_filled(
                    Rect::from_center_size(Pos2::new(x + 0.5 * swatch, y), Vec2::new(swatch, 10.0)),
                    2.0,
                    c,
                );
            }
        }
        painter.galley(Pos2::new(x + swatch + gap, y - 0.5 * g.size().y), g, TEXT);
    }
    (fill == LegendFill::Opaque).then_some(rect)
}
