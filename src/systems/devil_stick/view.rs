//! The devil-stick scene: the stick on the hand stick with the hand's forces, the combined
//! phase portrait with the level sets of I, the 3-D view of the reset sections, the open- and
//! closed-loop multipliers, and the transverse state |x⊥| on a log scale against the
//! closed-loop prediction.
//!
//! It fills the same five viewports as the walker's scene ([`crate::render::scene::Layout`]); pure CPU
//! code like the rest of the scene builder.

use std::f64::consts::TAU;

use glam::Vec3;

use super::frame::{StickCycleView, StickFrame};
use crate::render::axes::{AxisScale, Mark, plot_view};
use crate::render::draw::{DrawList, RectPx, Rgba, ViewportDraw};
use crate::render::scene::{
    CombinedPortrait, CubeMap, Layout, PlotBounds, SceneOptions, arrow, cube_axes, cursor_cross,
    multiplier_plane, ortho, palette, section_plane, v2,
};

/// The centre stick.
pub const STICK: Rgba = crate::render::scene::palette::rgb(150, 40, 180);
/// The hand stick (seen end-on).
pub const HAND: Rgba = crate::render::scene::palette::rgb(90, 60, 30);
/// The contact point.
pub const CONTACT: Rgba = crate::render::scene::palette::rgb(250, 200, 0);
/// The cycle's pose at the current φ, behind the stick.
pub const GHOST: Rgba = crate::render::scene::palette::rgb(200, 200, 214);

/// The 3-D view's axes at first: φ, r, φ̇ (indices into (r, θ, φ, ṙ, θ̇, φ̇)).
pub const DEFAULT_AXES: [usize; 3] = [2, 0, 5];
/// The bottom-right view's picture of the forces along the cycle (instead of |x⊥|).
pub const FORCES_PICTURE: &str = "forces";

/// Names of the stick's state components, for axis labels (ASCII, as for the walker).
pub const STICK_LABELS: [&str; 6] = ["r", "θ", "φ", "ṙ", "dθ", "φ̇"];
/// The state components with their units, for the 3-D view's axes.
pub const STICK_AXES: [&str; 6] = [
    "r (m)",
    "θ (rad)",
    "φ (rad)",
    "ṙ (m/s)",
    "dθ/dt (rad/s)",
    "φ̇ (rad/s)",
];

/// Scale of the force arrows in the mechanism view, m per N.
pub const FORCE_ARROW_M_PER_N: f32 = 0.04;

/// Smallest drawn radius of the hand stick, m (a 1 cm stick would be a few pixels wide).
pub const MIN_HAND_DRAW_M: f32 = 0.015;

/// The mechanism view's world box (x0, x1, y0, y1), m: the hand's reach, centred on the pole.
pub fn stick_box(frame: &StickFrame, rect: &RectPx) -> [f32; 4] {
    let half_h = 1.2 * frame.params.reach_m.max(0.5 * frame.params.length_m) as f32;
    let half_w = half_h * rect.aspect();
    [-half_w, half_w, -half_h, half_h]
}

/// Bounds (angle0, angle1, rate0, rate1) of the phase portrait, from the cycle and the history.
pub fn stick_phase_box(frame: &StickFrame) -> [f32; 4] {
    let pairs = &STICK_PORTRAIT.pairs;
    let mut b = PlotBounds::default();
    for x in frame.cycle.iter().flat_map(|c| c.cycle.iter()) {
        b.add_pairs(x, pairs);
    }
    for s in &frame.history {
        b.add_pairs(&s.x, pairs);
    }
    b.padded([10.0, 60.0], 0.08, [-1.0, 7.0, 0.0, 20.0])
}

/// Bounds (t0, t1, log0, log1) of the transverse-state plot.
pub fn transverse_box(frame: &StickFrame) -> [f32; 4] {
    let (t0, t1) = match (frame.history.first(), frame.history.last()) {
        (Some(a), Some(b)) if b.t_s > a.t_s => (a.t_s, b.t_s),
        (Some(a), _) => (a.t_s, a.t_s + 1.0),
        _ => (0.0, 1.0),
    };
    let logs = frame
        .history
        .iter()
        .map(|s| log_norm(s.transverse_norm))
        .chain(std::iter::once(log_norm(frame.transverse_norm)));
    let (lo, hi) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
        (lo.min(v), hi.max(v))
    });
    let lo = lo.min(-3.0).floor().max(LOG_FLOOR);
    let hi = hi.max(0.0).ceil().min(3.0);
    [t0 as f32, t1 as f32, lo as f32 - 0.3, hi as f32 + 0.3]
}

/// Lowest decade drawn (|x⊥| below it is integration noise).
const LOG_FLOOR: f64 = -10.0;

fn log_norm(v: f64) -> f64 {
    if v > 0.0 && v.is_finite() {
        v.log10().max(LOG_FLOOR)
    } else {
        LOG_FLOOR
    }
}

/// Builds the devil-stick scene.
pub fn build_stick_scene(
    frame: &StickFrame,
    basin: Option<&crate::methods::basin::BasinPicture>,
    opts: &SceneOptions,
    layout: &Layout,
    out: &mut DrawList,
) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    out.viewports
        .push(mechanism_view(frame, opts, &layout.mechanism));
    let ppp = layout.ppp;
    out.viewports
        .push(phase_view(frame, opts, &layout.phase, ppp));
    out.viewports
        .push(section_view(frame, opts, &layout.section3d));
    out.viewports
        .push(multiplier_view(frame, &layout.multipliers, ppp));
    out.viewports.push(match basin {
        Some(b) if opts.shows(crate::render::scene::BASIN_PICTURE) => {
            crate::render::scene::basin_view(b, &layout.reduced, ppp)
        }
        _ if opts.shows(FORCES_PICTURE) => forces_view(frame, &layout.reduced, ppp),
        _ => transverse_view(frame, &layout.reduced, ppp),
    });
}

/// Bounds (φ0, φ1, F0, F1 in N) of the forces view: φ over the revolution, the forces of the
/// cycle, its cone ±μFn* and the live forces (capped at the saturation's largest Fn).
pub fn forces_box(frame: &StickFrame) -> [f32; 4] {
    let mu = frame.params.friction_coeff;
    let mut b = PlotBounds::default();
    b.add(0.0, 0.0);
    if let Some(c) = &frame.cycle {
        for (x, f) in c.cycle.iter().zip(&c.forces_n) {
            b.add(x[2], f[1]);
            b.add(x[2], mu * f[1]);
            b.add(x[2], -mu * f[1]);
        }
    }
    for s in &frame.history {
        b.add(s.x[2], s.force_n[0]);
        b.add(s.x[2], s.force_n[1]);
    }
    let [_, _, y0, y1] = b.padded([10.0, 40.0], 0.08, [0.0, 1.0, -1.0, 1.0]);
    [-0.1, (TAU + 0.1) as f32, y0, y1]
}

/// The hand's forces along the cycle against φ: the nominal Fn* (red) and Ft* (blue), the
/// friction cone ±μFn* (grey dashed), the floor of Fn (grey), and the live applied forces
/// (green squares; darker where the feedback was clipped into the cone).
fn forces_view(frame: &StickFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = forces_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("φ (rad)", x0, x1),
        AxisScale::linear("force (N)", y0, y1),
        palette::VIEW_BG,
    );
    v.legend("Fn* (cycle)", palette::NORMAL, Mark::Line);
    v.legend("Ft* (cycle)", palette::FIELD, Mark::Line);
    v.legend("cone ±μFn*", palette::AXIS, Mark::Dashed);
    v.legend("applied", palette::LIVE, Mark::Dot);
    v.legend("applied, clipped", palette::CURRENT, Mark::Dot);
    let pt = |phi: f64, f: f64| Vec3::new(phi as f32, f as f32, 0.0);
    v.line(pt(x0 as f64, 0.0), pt(x1 as f64, 0.0), 1.0, palette::AXIS);
    let Some(c) = &frame.cycle else {
        return v;
    };
    let mu = frame.params.friction_coeff;
    let dash = 0.015 * (y1 - y0);
    for sign in [1.0, -1.0] {
        for w in c.cycle.windows(2).zip(c.forces_n.windows(2)) {
            let ((a, b), (fa, fb)) = ((&w.0[0], &w.0[1]), (&w.1[0], &w.1[1]));
            v.dashed(
                pt(a[2], sign * mu * fa[1]),
                pt(b[2], sign * mu * fb[1]),
                dash,
                1.0,
                palette::AXIS,
            );
        }
    }
    for s in &frame.history {
        let color = if s.clipped {
            palette::CURRENT
        } else {
            palette::LIVE
        };
        v.line(
            pt(s.x[2], s.force_n[0]),
            pt(s.x[2], s.force_n[0]),
            3.0,
            color,
        );
        v.line(
            pt(s.x[2], s.force_n[1]),
            pt(s.x[2], s.force_n[1]),
            3.0,
            color,
        );
    }
    let nominal = |k: usize| {
        c.cycle
            .iter()
            .zip(&c.forces_n)
            .map(move |(x, f)| pt(x[2], f[k]))
    };
    v.polyline(nominal(1), 2.0, palette::NORMAL);
    v.polyline(nominal(0), 2.0, palette::FIELD);
    v
}

fn circle(v: &mut ViewportDraw, c: Vec3, r: f32, width_px: f32, color: Rgba) {
    let pts = (0..=96).map(|k| {
        let t = k as f32 / 96.0 * std::f32::consts::TAU;
        c + Vec3::new(r * t.cos(), r * t.sin(), 0.0)
    });
    v.polyline(pts, width_px, color);
}

fn mechanism_view(frame: &StickFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let [x0, x1, y0, y1] = stick_box(frame, rect);
    let mut v = ViewportDraw::new(*rect, ortho(x0, x1, y0, y1), Some(palette::SKY));
    let p = &frame.params;
    // The hand's reach (a drop when the centre of mass leaves it) and the pole.
    circle(&mut v, Vec3::ZERO, p.reach_m as f32, 1.0, palette::AXIS);
    let s = 0.02;
    v.line(
        Vec3::new(-s, 0.0, 0.0),
        Vec3::new(s, 0.0, 0.0),
        1.0,
        palette::AXIS,
    );
    v.line(
        Vec3::new(0.0, -s, 0.0),
        Vec3::new(0.0, s, 0.0),
        1.0,
        palette::AXIS,
    );
    let Some(cycle) = &frame.cycle else {
        return v;
    };
    let stick_w = 0.022 * p.length_m as f32;
    // The cycle's pose at the current φ (ghost), then the path of the centre of mass.
    if opts.layers.cycle {
        let g = &frame.nominal_points;
        v.bar(v2(g[2]), v2(g[1]), stick_w, GHOST);
        v.polyline(
            cycle.points.iter().map(|q| v2(q[0])),
            1.5,
            palette::CYCLE_Q1,
        );
        v.polyline(
            cycle.points.iter().map(|q| v2(q[4])),
            1.0,
            palette::CYCLE_Q2,
        );
    }
    // Trail of the centre of mass: its own switch ("centre-of-mass trail", the walker's
    // "footprints" layer), so that unticking it hides it whatever the live-trajectory switch.
    if opts.layers.footprints {
        let n = frame.history.len();
        let from = n.saturating_sub(120);
        v.polyline(
            frame.history[from..].iter().map(|s| {
                let (r, th) = (s.x[0], s.x[1]);
                Vec3::new((r * th.cos()) as f32, (r * th.sin()) as f32, 0.0)
            }),
            2.0,
            palette::LIVE,
        );
    }
    let q = &frame.points;
    v.bar(v2(q[2]), v2(q[1]), stick_w, STICK);
    v.disc(v2(q[0]), 1.4 * stick_w, palette::HIP);
    v.disc(
        v2(q[4]),
        (p.hand_radius_m as f32).max(MIN_HAND_DRAW_M),
        HAND,
    );
    v.disc(v2(q[3]), 0.5 * stick_w, CONTACT);
    if opts.layers.arrows {
        let phi = frame.state[2] as f32;
        let t = Vec3::new(phi.cos(), phi.sin(), 0.0);
        let nrm = Vec3::new(-phi.sin(), phi.cos(), 0.0);
        let c = v2(q[3]);
        let [ft, fnn] = frame.force_n;
        let k = FORCE_ARROW_M_PER_N;
        if fnn.abs() > 1e-6 {
            arrow(&mut v, c, nrm * (k * fnn as f32), 2.5, palette::NORMAL);
        }
        if ft.abs() > 1e-6 {
            arrow(&mut v, c, t * (k * ft as f32), 2.5, palette::FIELD);
        }
    }
    v
}

/// The stick's portrait: (φ, φ̇) and (θ, θ̇); the contact reset shifts both angles by −2π and
/// keeps the velocities.
const STICK_PORTRAIT: CombinedPortrait = CombinedPortrait {
    pairs: [[2, 5], [1, 4]],
    swap_at_jump: false,
};

fn phase_view(frame: &StickFrame, opts: &SceneOptions, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let b = stick_phase_box(frame);
    let [_, _, d0, d1] = b;
    let mut v = plot_view(
        rect,
        ppp,
        b,
        AxisScale::linear("φ, θ (rad)", b[0], b[1]),
        AxisScale::linear("φ̇, dθ/dt (rad/s)", d0, d1),
        palette::VIEW_BG,
    );
    CombinedPortrait::axes(&mut v, b);
    STICK_PORTRAIT.legend(&mut v, ["(φ, φ̇)", "(θ, dθ/dt)"], opts);
    if opts.layers.cycle {
        v.legend("I = c", palette::AXIS, Mark::Line);
        v.legend("γ+ (φ = 0)", palette::NORMAL, Mark::Line);
        v.legend("γ− (φ = 2π)", palette::SWING_LEG, Mark::Line);
    }
    let dash = 0.02 * (d1 - d0);
    let p = STICK_PORTRAIT;
    let vertical = |x: f64| (Vec3::new(x as f32, d0, 0.0), Vec3::new(x as f32, d1, 0.0));
    if let (true, Some(c)) = (opts.layers.cycle, &frame.cycle) {
        level_sets(&mut v, c);
        // γ+ (φ = 0, after the reset) and γ− (φ = 2π, before it).
        let (a, e) = vertical(0.0);
        v.line(a, e, 2.0, palette::NORMAL);
        let (a, e) = vertical(TAU);
        v.line(a, e, 2.0, palette::SWING_LEG);
    }
    if opts.layers.history {
        p.history(&mut v, &frame.history, |s| (&s.x, s.after_reset), dash);
    }
    if let (true, Some(c)) = (opts.layers.cycle, &frame.cycle)
        && let (Some(first), Some(last)) = (c.cycle.first(), c.cycle.last())
    {
        p.cycle(&mut v, &c.cycle, last, first, dash);
    }
    p.current(&mut v, &frame.state);
    v
}

/// Level sets I = c of the reduced dynamics in (φ, φ̇): φ̇ = √(φ̇*(φ)² + c).
fn level_sets(v: &mut ViewportDraw, c: &StickCycleView) {
    let smax = c.cycle.iter().map(|x| x[5] * x[5]).fold(0.0, f64::max);
    for k in -3i32..=3 {
        if k == 0 {
            continue; // the cycle itself is drawn over the live trajectory
        }
        let level = 0.12 * smax * k as f64;
        let mut prev: Option<Vec3> = None;
        for x in &c.cycle {
            let s = x[5] * x[5] + level;
            let p = (s >= 0.0).then(|| Vec3::new(x[2] as f32, s.sqrt() as f32, 0.0));
            if let (Some(a), Some(b)) = (prev, p) {
                v.line(a, b, 1.0, palette::AXIS);
            }
            prev = p;
        }
    }
}

fn section_view(frame: &StickFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let mut v = ViewportDraw::new(
        *rect,
        opts.camera.view_proj(rect.aspect()),
        Some(palette::VIEW_BG),
    );
    let map = match &frame.cycle {
        Some(c) => CubeMap::fit(c.cycle.iter(), opts.axes.of(super::ID, DEFAULT_AXES)),
        None => CubeMap::fit(
            frame.history.iter().map(|s| &s.x),
            opts.axes.of(super::ID, DEFAULT_AXES),
        ),
    };
    crate::render::scene::cube_frame(&mut v);
    cube_axes(&mut v, &map, &STICK_AXES);
    crate::render::scene::section_legend(&mut v, opts);
    if opts.layers.history {
        let samples = frame.history.iter().map(|s| (&s.x[..], s.after_reset));
        crate::render::scene::history_3d(&mut v, &map, samples);
    }
    let Some(c) = &frame.cycle else {
        return v;
    };
    let (Some(first), Some(last)) = (c.cycle.first(), c.cycle.last()) else {
        return v;
    };
    if opts.layers.cycle {
        v.polyline(c.cycle.iter().map(|x| map.point(x)), 3.0, palette::CYCLE_3D);
        v.line(map.point(last), map.point(first), 1.5, palette::JUMP);
    }
    let post = map.point(first);
    let pre = map.point(last);
    // Γ is φ = 2π before the reset and φ = 0 after it: the normal is e_φ at both ends.
    let e_phi = [0.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    if opts.layers.arrows {
        arrow(
            &mut v,
            post,
            map.normal(&e_phi).normalize_or_zero() * 0.6,
            2.5,
            palette::NORMAL,
        );
        let f0 = c.cycle_field.first().copied().unwrap_or_default();
        arrow(
            &mut v,
            post,
            map.vector(&f0).normalize_or_zero() * 0.6,
            2.5,
            palette::FIELD,
        );
    }
    let phi = frame.state[2].clamp(0.0, TAU);
    let (xc, fc) = c.at_phi(phi);
    let cursor = map.point(&xc);
    cursor_cross(&mut v, cursor);
    if opts.layers.sections {
        let n = map.normal(&e_phi);
        section_plane(&mut v, post, n, 0.55, palette::PLANE_GAMMA_PLUS);
        section_plane(&mut v, pre, n, 0.55, palette::PLANE_GAMMA_MINUS);
    }
    if opts.layers.moving_section {
        section_plane(&mut v, cursor, map.normal(&fc), 0.45, palette::PLANE_MOVING);
    }
    v
}

fn multiplier_view(frame: &StickFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let (open, closed) = match &frame.controller {
        Some(c) => (
            c.open_loop_multipliers.as_slice(),
            c.closed_loop_multipliers.as_slice(),
        ),
        None => (&[][..], &[][..]),
    };
    let rho = open
        .iter()
        .chain(closed)
        .map(|m| (m[0] * m[0] + m[1] * m[1]).sqrt() as f32)
        .filter(|m| m.is_finite())
        .fold(1.0f32, f32::max);
    let (mut v, half) = multiplier_plane(rect, ppp, rho);
    v.legend("open loop", palette::FIELD, Mark::Dot);
    v.legend("closed loop (LQR)", palette::MULTIPLIER, Mark::Dot);
    for m in open {
        v.disc(
            Vec3::new(m[0] as f32, m[1] as f32, 0.0),
            0.06 * half,
            palette::FIELD,
        );
    }
    for m in closed {
        v.disc(
            Vec3::new(m[0] as f32, m[1] as f32, 0.0),
            0.045 * half,
            palette::MULTIPLIER,
        );
    }
    v
}

fn transverse_view(frame: &StickFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [t0, t1, l0, l1] = transverse_box(frame);
    let mut v = plot_view(
        rect,
        ppp,
        [t0, t1, l0, l1],
        AxisScale::linear("t (s)", t0, t1),
        AxisScale::log10("|x⊥|", l0, l1),
        palette::VIEW_BG,
    );
    let pt = |t: f64, l: f64| Vec3::new(t as f32, l as f32, 0.0);
    v.legend("|x⊥| live", palette::LIVE, Mark::Line);
    if frame.controller_on {
        v.legend("ρ^(t/T) (closed loop)", palette::NORMAL, Mark::Dashed);
    }
    v.legend("contact reset", palette::JUMP, Mark::Dashed);
    let dash = 0.02 * (l1 - l0);
    for s in frame.history.iter().filter(|s| s.after_reset) {
        v.dashed(
            pt(s.t_s, l0 as f64),
            pt(s.t_s, l1 as f64),
            dash,
            1.0,
            palette::JUMP,
        );
    }
    v.polyline(
        frame
            .history
            .iter()
            .map(|s| pt(s.t_s, log_norm(s.transverse_norm))),
        2.0,
        palette::LIVE,
    );
    // The linear closed-loop prediction from the largest deviation in the window:
    // |x⊥| ∝ ρ^(t/T).
    if let (true, Some(c), Some(cy)) = (frame.controller_on, &frame.controller, &frame.cycle)
        && let Some(peak) = frame
            .history
            .iter()
            .max_by(|a, b| a.transverse_norm.total_cmp(&b.transverse_norm))
        && c.closed_loop_radius > 0.0
        && peak.transverse_norm > 0.0
    {
        let slope = c.closed_loop_radius.log10() / cy.period_s;
        let l_peak = log_norm(peak.transverse_norm);
        let t_end = (peak.t_s + (l_peak - LOG_FLOOR) / -slope.min(-1e-9)).min(t1 as f64);
        v.dashed(
            pt(peak.t_s, l_peak),
            pt(t_end, l_peak + slope * (t_end - peak.t_s)),
            dash,
            2.0,
            palette::NORMAL,
        );
    }
    let l = log_norm(frame.transverse_norm);
    let t = frame.history.last().map_or(0.0, |s| s.t_s);
    v.line(pt(t, l), pt(t, l), 9.0, palette::CURRENT);
    v
}
