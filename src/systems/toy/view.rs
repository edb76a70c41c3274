//! The toy's views, built from its [`ToyFrame`] into the app's five viewports: the (θ, θ̇)
//! plane with the cycles and the live motion, the return map P(v) = v sin v on Γ+ with the
//! cobweb of the live iterates, the distance v_k − v* against the second-order prediction, the
//! multipliers (all 1), and θ(t), θ̇(t).
//!
//! Pure CPU code on the renderer's toolkit, like the other systems' scenes.

use glam::Vec3;

use super::frame::ToyFrame;
use crate::render::axes::{AxisScale, Mark, plot_rect, plot_view};
use crate::render::draw::{DrawList, RectPx, ViewportDraw};
use crate::render::scene::{Layout, PlotBounds, multiplier_plane, palette};

/// Largest v drawn, rad/s (the cycles offered end at n = 3, v* ≈ 20.4).
const V_CAP: f64 = 40.0;

/// Builds the toy's scene.
pub fn build_toy_scene(frame: &ToyFrame, layout: &Layout, out: &mut DrawList) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    let ppp = layout.ppp;
    out.viewports
        .push(plane_view(frame, &layout.mechanism, ppp));
    out.viewports
        .push(return_map_view(frame, &layout.phase, ppp));
    out.viewports
        .push(distance_view(frame, &layout.section3d, ppp));
    out.viewports
        .push(multiplier_view(frame, &layout.multipliers, ppp));
    out.viewports.push(time_view(frame, &layout.reduced, ppp));
}

/// The titles of the five views, with the rectangles they belong to.
pub fn view_titles(frame: &ToyFrame, layout: &Layout) -> Vec<(RectPx, String)> {
    let v_star = frame.cycle().map_or(f64::NAN, |c| c.v_star);
    let e = frame.iterates.last().map_or(f64::NAN, |v| v - v_star);
    vec![
        (
            layout.mechanism,
            format!("toy system: cycles dθ+ = 2πn + π/2, n = {}", frame.cycle_n),
        ),
        (layout.phase, "return map P(v) = v sin v on Γ+".into()),
        (
            layout.section3d,
            format!("distance to the cycle per reset, now {e:+.2e}"),
        ),
        (layout.multipliers, "multipliers P′(v*) = 1".into()),
        (layout.reduced, "θ and dθ/dt against time".into()),
    ]
}

/// The largest speed the plane must show: the chosen cycle plus a margin, and the history.
fn plane_speed(frame: &ToyFrame) -> f64 {
    let v_star = frame.cycle().map_or(2.0, |c| c.v_star);
    frame
        .history
        .iter()
        .map(|s| s.x[0].abs().max(s.x[1].abs()))
        .fold(v_star + 1.0, f64::max)
        .min(V_CAP)
}

/// Bounds (θ0, θ1, θ̇0, θ̇1) of the (θ, θ̇) plane in the view whose rectangle is `rect`, on an
/// equal scale (the cycles' arcs are half circles θ² + θ̇² = v*²).
pub fn plane_box(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> [f32; 4] {
    let v = plane_speed(frame) as f32 * 1.1;
    let width = 2.0 * v * plot_rect(rect, ppp).aspect();
    let x0 = -0.15 * v;
    [x0, x0 + width.max(1.3 * v), -v, v]
}

fn plane_view(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = plane_box(frame, rect, ppp);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("θ (rad)", x0, x1),
        AxisScale::linear("dθ/dt (rad/s)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend(
        format!("cycle n = {}", frame.cycle_n),
        palette::CYCLE_Q1,
        Mark::Line,
    );
    v.legend("other cycles", palette::AXIS, Mark::Line);
    v.legend("live", palette::LIVE, Mark::Line);
    v.legend("Γ (θ = 0), resets", palette::JUMP, Mark::Dashed);
    let pt = |a: f64, b: f64| Vec3::new(a as f32, b as f32, 0.0);
    // θ̇ = 0, and the guard θ = 0 (Γ).
    v.line(
        Vec3::new(x0, 0.0, 0.0),
        Vec3::new(x1, 0.0, 0.0),
        1.0,
        palette::AXIS,
    );
    v.line(
        Vec3::new(0.0, y0, 0.0),
        Vec3::new(0.0, y1, 0.0),
        2.0,
        palette::JUMP,
    );
    for c in frame.cycles.iter() {
        let chosen = c.n == frame.cycle_n;
        let r = c.v_star;
        if r > f64::from(y1) {
            continue;
        }
        // The arc from (0, v*) over θ > 0 to (0, −v*): θ = v* sin t, θ̇ = v* cos t.
        let arc = (0..=120).map(|k| {
            let t = std::f64::consts::PI * k as f64 / 120.0;
            pt(r * t.sin(), r * t.cos())
        });
        let (w, color) = if chosen {
            (2.5, palette::CYCLE_Q1)
        } else {
            (1.0, palette::AXIS)
        };
        v.polyline(arc, w, color);
    }
    // The live motion: arcs in green, the resets as dashed jumps along θ = 0.
    let dash = 0.02 * (y1 - y0);
    let mut prev: Option<[f64; 2]> = None;
    let mut run: Vec<Vec3> = Vec::new();
    for s in &frame.history {
        if s.after_reset {
            v.polyline(run.drain(..), 2.0, palette::LIVE);
            if let Some(p) = prev {
                v.dashed(pt(p[0], p[1]), pt(s.x[0], s.x[1]), dash, 1.5, palette::JUMP);
            }
        }
        run.push(pt(s.x[0], s.x[1]));
        prev = Some(s.x);
    }
    v.polyline(run, 2.0, palette::LIVE);
    let c = pt(frame.state[0], frame.state[1]);
    let r = 0.02 * (y1 - y0);
    v.line(c - Vec3::X * r, c + Vec3::X * r, 4.0, palette::CURRENT);
    v.line(c - Vec3::Y * r, c + Vec3::Y * r, 4.0, palette::CURRENT);
    v
}

/// Bounds (v0, v1, v0, v1) of the return map: the chosen cycle ± 1.2 rad/s and every iterate,
/// the same range on both axes.
pub fn return_map_box(frame: &ToyFrame) -> [f32; 4] {
    let v_star = frame.cycle().map_or(2.0, |c| c.v_star);
    let (mut lo, mut hi) = ((v_star - 1.2).max(0.0), v_star + 1.2);
    for &v in &frame.iterates {
        if v.is_finite() {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    let (lo, hi) = (lo.max(-V_CAP), hi.min(V_CAP));
    let m = 0.05 * (hi - lo);
    let (lo, hi) = ((lo - m) as f32, (hi + m) as f32);
    [lo, hi, lo, hi]
}

fn return_map_view(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = return_map_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("v = dθ/dt on Γ+ (rad/s)", x0, x1),
        AxisScale::linear("P(v) (rad/s)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("P(v) = v sin v", palette::CYCLE_Q1, Mark::Line);
    v.legend("diagonal", palette::AXIS, Mark::Line);
    v.legend("cycles v*", palette::MULTIPLIER, Mark::Dot);
    v.legend("live cobweb", palette::LIVE, Mark::Line);
    let pt = |a: f64, b: f64| Vec3::new(a as f32, b as f32, 0.0);
    v.line(
        pt(x0.into(), x0.into()),
        pt(x1.into(), x1.into()),
        1.0,
        palette::AXIS,
    );
    let map = (0..=400).map(|k| {
        let a = f64::from(x0) + f64::from(x1 - x0) * k as f64 / 400.0;
        pt(a, a * a.sin())
    });
    v.polyline(map, 2.0, palette::CYCLE_Q1);
    for c in frame.cycles.iter() {
        dot(&mut v, pt(c.v_star, c.v_star), 9.0, palette::MULTIPLIER);
    }
    // The cobweb: up (or down) to the map, across to the diagonal.
    for w in frame.iterates.windows(2) {
        let (a, b) = (w[0], w[1]);
        v.line(pt(a, a), pt(a, b), 1.5, palette::LIVE);
        v.line(pt(a, b), pt(b, b), 1.5, palette::LIVE);
    }
    if let Some(&last) = frame.iterates.last() {
        dot(&mut v, pt(last, last), 6.0, palette::CURRENT);
    }
    v
}

/// The second-order prediction of the distance to the cycle: e_{k+1} = e_k + ½ P″(v*) e_k²
/// from e_0, for `resets` resets.
pub fn predicted_distances(frame: &ToyFrame) -> Vec<f64> {
    let (Some(c), Some(&v0)) = (frame.cycle(), frame.iterates.first()) else {
        return Vec::new();
    };
    let mut e = v0 - c.v_star;
    let mut out = vec![e];
    for _ in 1..frame.iterates.len().max(2) {
        e += 0.5 * c.second_derivative * e * e;
        out.push(e);
    }
    out
}

/// Bounds (k0, k1, e0, e1) of the distance view.
pub fn distance_box(frame: &ToyFrame) -> [f32; 4] {
    let v_star = frame.cycle().map_or(f64::NAN, |c| c.v_star);
    let mut b = PlotBounds::default();
    b.add(0.0, 0.0);
    b.add(10.0, 0.0);
    for (k, v) in frame.iterates.iter().enumerate() {
        b.add(k as f64, v - v_star);
    }
    for (k, e) in predicted_distances(frame).into_iter().enumerate() {
        b.add(k as f64, e);
    }
    b.padded([1e4, V_CAP], 0.08, [0.0, 10.0, -1.0, 1.0])
}

fn distance_view(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = distance_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("reset k", x0, x1),
        AxisScale::linear("vₖ − v* (rad/s)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("vₖ − v*", palette::LIVE, Mark::Dot);
    v.legend("2nd-order prediction", palette::MULTIPLIER, Mark::Dashed);
    let pt = |k: usize, e: f64| Vec3::new(k as f32, e as f32, 0.0);
    v.line(
        Vec3::new(x0, 0.0, 0.0),
        Vec3::new(x1, 0.0, 0.0),
        1.0,
        palette::AXIS,
    );
    let Some(c) = frame.cycle() else {
        return v;
    };
    let predicted = predicted_distances(frame);
    let dash = 0.01 * (x1 - x0);
    v.dashed_polyline(
        predicted.iter().enumerate().map(|(k, &e)| pt(k, e)),
        dash,
        1.5,
        palette::MULTIPLIER,
    );
    for (k, &vk) in frame.iterates.iter().enumerate() {
        dot(&mut v, pt(k, vk - c.v_star), 6.0, palette::LIVE);
    }
    v
}

/// A square dot `size_px` wide (round enough at these sizes, and square whatever the view's
/// aspect).
fn dot(v: &mut ViewportDraw, p: Vec3, size_px: f32, color: crate::render::draw::Rgba) {
    v.line(p, p, size_px, color);
}

fn multiplier_view(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let (mut v, half) = multiplier_plane(rect, ppp, 1.0);
    for c in frame.cycles.iter() {
        let size = if c.n == frame.cycle_n { 0.07 } else { 0.045 };
        v.disc(
            Vec3::new(c.multiplier as f32, 0.0, 0.0),
            size * half,
            palette::MULTIPLIER,
        );
    }
    v
}

/// Bounds (t0, t1, y0, y1) of the time view.
pub fn time_box(frame: &ToyFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    for s in &frame.history {
        b.add(s.t_s, s.x[0]);
        b.add(s.t_s, s.x[1]);
    }
    b.padded([1e6, V_CAP], 0.05, [0.0, 1.0, -1.0, 1.0])
}

fn time_view(frame: &ToyFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = time_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("t (s)", x0, x1),
        AxisScale::linear("θ (rad), dθ/dt (rad/s)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("θ", palette::CYCLE_Q1, Mark::Line);
    v.legend("dθ/dt", palette::CYCLE_Q2, Mark::Line);
    v.line(
        Vec3::new(x0, 0.0, 0.0),
        Vec3::new(x1, 0.0, 0.0),
        1.0,
        palette::AXIS,
    );
    let series = |k: usize| {
        frame
            .history
            .iter()
            .map(move |s| Vec3::new(s.t_s as f32, s.x[k] as f32, 0.0))
    };
    v.polyline(series(0), 2.0, palette::CYCLE_Q1);
    v.polyline(series(1), 2.0, palette::CYCLE_Q2);
    v
}
