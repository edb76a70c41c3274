//! The ball's views, built from its [`BallFrame`] into the app's five viewports: the ball over
//! its table, the heights y(t) and s(t) with the bounce's flight, the impact map's plane
//! (θ, v) with the live iterates and z* (Newton's and the closed form's), the multipliers by
//! both routes, and the distance to the bounce per impact.
//!
//! Pure CPU code on the renderer's toolkit, like the other systems' scenes.

use glam::Vec3;

use super::frame::BallFrame;
use crate::render::axes::{AxisScale, Mark, plot_view};
use crate::render::draw::{DrawList, RectPx, ViewportDraw};
use crate::render::scene::{Layout, PlotBounds, multiplier_plane, palette};

/// Builds the ball's scene.
pub fn build_ball_scene(frame: &BallFrame, layout: &Layout, out: &mut DrawList) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    let ppp = layout.ppp;
    out.viewports
        .push(table_view(frame, &layout.mechanism, ppp));
    out.viewports.push(heights_view(frame, &layout.phase, ppp));
    out.viewports.push(map_view(frame, &layout.section3d, ppp));
    out.viewports
        .push(multiplier_view(frame, &layout.multipliers, ppp));
    out.viewports
        .push(distance_view(frame, &layout.reduced, ppp));
}

/// The titles of the five views, with the rectangles they belong to.
pub fn view_titles(frame: &BallFrame, layout: &Layout) -> Vec<(RectPx, String)> {
    let p = &frame.params;
    let rho = frame.cycle.as_ref().map_or(f64::NAN, |c| {
        c.multipliers
            .iter()
            .map(|m| m[0].hypot(m[1]))
            .fold(0.0, f64::max)
    });
    vec![
        (
            layout.mechanism,
            format!(
                "ball on a table s = A sin 2πft: A = {:.1} mm, f = {} Hz, e = {}; impact {}",
                p.amplitude_m * 1e3,
                p.frequency_hz,
                p.restitution,
                frame.impacts
            ),
        ),
        (layout.phase, "heights against time: ball y, table s".into()),
        (
            layout.section3d,
            "impact map on {y = s(θ)}: (θ, v) after each impact".into(),
        ),
        (layout.multipliers, format!("multipliers, ρ = {rho:.4}")),
        (layout.reduced, "distance |z − z*| after each impact".into()),
    ]
}

/// The largest height the table view shows: the bounce's apex (or the history's), m.
fn apex_m(frame: &BallFrame) -> f64 {
    let from_cycle = frame
        .cycle
        .as_ref()
        .map_or(0.0, |c| c.flight.iter().map(|f| f[1]).fold(0.0, f64::max));
    frame
        .history
        .iter()
        .map(|s| s.x[0])
        .fold(from_cycle, f64::max)
        .clamp(0.01, 10.0)
}

fn table_view(frame: &BallFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let a = frame.params.amplitude_m as f32;
    let top = 1.15 * apex_m(frame) as f32;
    let bottom = -a - 0.15 * top;
    let half_w = 0.5 * (top - bottom) * crate::render::axes::plot_rect(rect, ppp).aspect();
    let mut v = plot_view(
        rect,
        ppp,
        [-half_w, half_w, bottom, top],
        AxisScale::linear("", -half_w, half_w),
        AxisScale::linear("height (m)", bottom, top),
        palette::SKY,
    );
    let s = frame.table_m as f32;
    let w = 0.6 * half_w;
    // The table: a slab whose top is at s(θ), and the rest position of its top.
    v.quad(
        Vec3::new(-w, s, 0.0),
        Vec3::new(w, s, 0.0),
        Vec3::new(w, bottom, 0.0),
        Vec3::new(-w, bottom, 0.0),
        palette::GROUND,
    );
    v.dashed(
        Vec3::new(-w, 0.0, 0.0),
        Vec3::new(w, 0.0, 0.0),
        0.02 * w,
        1.0,
        palette::AXIS,
    );
    let r = 0.03 * (top - bottom);
    let y = frame.state[0] as f32 + r;
    v.disc(Vec3::new(0.0, y, 0.0), r, palette::HIP);
    v
}

fn heights_view(frame: &BallFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let mut b = PlotBounds::default();
    for s in &frame.history {
        b.add(s.t_s, s.x[0]);
        b.add(s.t_s, s.table_m);
    }
    let [x0, x1, y0, y1] = b.padded([1e6, 10.0], 0.05, [0.0, 1.0, -0.1, 0.1]);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("t (s)", x0, x1),
        AxisScale::linear("height (m)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("ball y", palette::LIVE, Mark::Line);
    v.legend("table s", palette::GROUND, Mark::Line);
    let series = |f: fn(&super::BallSample) -> f64| {
        frame
            .history
            .iter()
            .map(move |s| Vec3::new(s.t_s as f32, f(s) as f32, 0.0))
    };
    v.polyline(series(|s| s.table_m), 2.0, palette::GROUND);
    v.polyline(series(|s| s.x[0]), 2.0, palette::LIVE);
    v
}

/// Bounds (θ0, θ1, v0, v1) of the impact map's plane: z* and the iterates.
pub fn map_box(frame: &BallFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    if let Some(c) = &frame.cycle {
        b.add(c.z_star[0] - 0.3, c.z_star[1] - 0.1);
        b.add(c.z_star[0] + 0.3, c.z_star[1] + 0.1);
    }
    for z in &frame.iterates {
        b.add(z[0], z[1]);
    }
    b.padded([10.0, 100.0], 0.08, [0.0, 6.3, 0.0, 2.0])
}

fn map_view(frame: &BallFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = map_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("phase θ (rad)", x0, x1),
        AxisScale::linear("v (m/s)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("live iterates", palette::LIVE, Mark::Dot);
    v.legend("z* (Newton)", palette::CYCLE_Q1, Mark::Dot);
    v.legend("z* (closed form)", palette::MULTIPLIER, Mark::Dot);
    let pt = |z: [f64; 2]| Vec3::new(z[0] as f32, z[1] as f32, 0.0);
    for w in frame.iterates.windows(2) {
        v.line(pt(w[0]), pt(w[1]), 1.0, palette::LIVE_TRAIL);
    }
    for z in &frame.iterates {
        v.line(pt(*z), pt(*z), 5.0, palette::LIVE);
    }
    if let Some(c) = &frame.cycle {
        v.line(pt(c.z_star), pt(c.z_star), 12.0, palette::CYCLE_Q1);
        if let Some(z) = c.closed_z {
            v.line(pt(z), pt(z), 6.0, palette::MULTIPLIER);
        }
    }
    if let Some(z) = frame.iterates.last() {
        v.line(pt(*z), pt(*z), 7.0, palette::CURRENT);
    }
    v
}

fn multiplier_view(frame: &BallFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let Some(c) = &frame.cycle else {
        return multiplier_plane(rect, ppp, 1.0).0;
    };
    let rho = c
        .multipliers
        .iter()
        .map(|m| m[0].hypot(m[1]))
        .fold(1.0, f64::max);
    let (mut v, half) = multiplier_plane(rect, ppp, rho as f32);
    v.legend("variational", palette::CYCLE_Q1, Mark::Dot);
    v.legend("closed form", palette::MULTIPLIER, Mark::Dot);
    for m in &c.closed_multipliers {
        v.disc(
            Vec3::new(m[0] as f32, m[1] as f32, 0.0),
            0.07 * half,
            palette::MULTIPLIER,
        );
    }
    for m in &c.multipliers {
        v.disc(
            Vec3::new(m[0] as f32, m[1] as f32, 0.0),
            0.04 * half,
            palette::CYCLE_Q1,
        );
    }
    v
}

fn distance_view(frame: &BallFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let floor = 1e-12_f64;
    let mut b = PlotBounds::default();
    b.add(0.0, 1e-6_f64.log10());
    b.add(10.0, 0.0);
    for (k, d) in frame.distances.iter().enumerate() {
        b.add(k as f64, d.max(floor).log10());
    }
    let [x0, x1, y0, y1] = b.padded([1e6, 12.0], 0.05, [0.0, 10.0, -6.0, 0.0]);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("impact k", x0, x1),
        AxisScale::log10("|z − z*|", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("|z_k − z*|", palette::LIVE, Mark::Dot);
    for (k, d) in frame.distances.iter().enumerate() {
        let p = Vec3::new(k as f32, d.max(floor).log10() as f32, 0.0);
        v.line(p, p, 5.0, palette::LIVE);
    }
    v
}
