//! The compass's views, built from its [`CompassFrame`] into the app's five viewports: the
//! walker on its slope, the combined phase portrait, the 3-D view of the sections Γ± and S(τ),
//! the multipliers, and the reduced dynamics' (θ, θ̇) plane — or the actuated walker's
//! settling, or the bifurcation diagram.
//!
//! Pure CPU code on the renderer's toolkit ([`crate::render::scene`]).

use glam::Vec3;

use super::frame::{CompassFrame, GaitView, ReducedView};
use super::sweep::SweepReport;
use crate::render::axes::{AxisScale, Mark, plot_rect, plot_view};
use crate::render::draw::{DrawList, RectPx, ViewportDraw};
use crate::render::scene::{
    BASIN_PICTURE, CombinedPortrait, CubeMap, Layout, PlotBounds, SceneOptions, SectionKind, arrow,
    basin_view, cube_axes, cube_frame, cursor_cross, history_3d, multiplier_plane, ortho, palette,
    section_plane, v2,
};

/// Names of the walker's state components, for axis labels.
pub const STATE_LABELS: [&str; 4] = ["q1", "q̇1", "q2", "q̇2"];
/// The state components with their units, for the 3-D view's axes.
pub const STATE_AXES: [&str; 4] = ["q1 (rad)", "q̇1 (rad/s)", "q2 (rad)", "q̇2 (rad/s)"];

/// The 3-D view's axes at first: q1, q2, q̇1 (indices into (q1, q̇1, q2, q̇2)).
pub const DEFAULT_AXES: [usize; 3] = [0, 2, 1];
/// The bottom-right view's picture of the bifurcation diagram (instead of the reduced
/// dynamics or, under the LQR, the settling).
pub const DIAGRAM_PICTURE: &str = "diagram";
/// The bottom-right view's picture of the recovered constraint q2 = φ(q1) with the cycle and
/// the live motion on it.
pub const CONSTRAINT_PICTURE: &str = "constraint";
/// The bottom-right view's picture of the transverse coordinates x⊥ = [I, y, ẏ] against time.
pub const TRANSVERSE_PICTURE: &str = "transverse";

/// The 3-D view's normalization from the gait's cycle (or the history when there is no gait),
/// on one scale for all axes with `equal_scales`.
pub fn compass_cube(w: &CompassFrame, axes: [usize; 3], equal_scales: bool) -> CubeMap {
    let map = match &w.gait {
        Some(g) => CubeMap::fit(g.cycle.iter(), axes),
        None => CubeMap::fit(w.history.iter().map(|s| &s.x), axes),
    };
    if equal_scales { map.equalized() } else { map }
}

/// The states of the band of Z at grid index `i` and speed factor `s`:
/// (θ, s θ̇*(θ), φ(θ), φ′(θ) s θ̇*(θ)), with the walker's θ̇ < 0.
pub fn z_state(r: &ReducedView, i: usize, s: f64) -> [f64; 4] {
    let speed = -r.theta_dot_sq[i].max(0.0).sqrt() * s;
    [r.theta[i], speed, r.phi[i], r.dphi[i] * speed]
}

/// The constraint surface Z = {q = φ(θ), q̇ = φ′(θ) θ̇} over the arc and a band of speeds
/// about the cycle (translucent purple), γ+ and γ− where it meets Γ± (red, orange: the lines
/// θ = θ± on Z), and the impact's image F(γ−) (dashed grey) — on γ+ when the jump keeps the
/// constraint, as the passive walker's does.
/// With several arcs (a planned limping cycle) each arc `arc` of `arcs` has its own surface:
/// arc 1 purple with F(γ1−) grey, arc 2 teal with F(γ2−) teal, each named in the legend.
fn constraint_surface(
    v: &mut ViewportDraw,
    map: &CubeMap,
    r: &ReducedView,
    arc: usize,
    arcs: usize,
) {
    use crate::systems::compass::frame::Z_SPEEDS;
    let n = r.theta.len();
    if n < 2 || r.phi.len() != n || r.dphi.len() != n {
        return;
    }
    let (surface, jump) = if arc % 2 == 1 {
        (palette::SURFACE_Z2, palette::JUMP_2)
    } else {
        (palette::SURFACE_Z, palette::JUMP)
    };
    let cols = (n - 1).min(30);
    let col = |c: usize| c * (n - 1) / cols;
    for c in 0..cols {
        for w in Z_SPEEDS.windows(2) {
            let p = |i: usize, s: f64| map.point(&z_state(r, i, s));
            let (a, b) = (col(c), col(c + 1));
            // Plane coordinates over the whole surface (a grid line every quarter).
            let uv = |c: usize, s: f64| {
                [
                    -0.999 + 1.998 * c as f32 / cols as f32,
                    (-0.999 + 1.998 * (s - 0.6) / 0.8) as f32,
                ]
            };
            v.surface_quad(
                [p(a, w[0]), p(b, w[0]), p(b, w[1]), p(a, w[1])],
                [uv(c, w[0]), uv(c + 1, w[0]), uv(c + 1, w[1]), uv(c, w[1])],
                surface,
            );
        }
    }
    let edge = |i: usize| Z_SPEEDS.iter().map(move |&s| (i, s));
    let (plus, minus) = (r.plus_index(), r.minus_index());
    v.polyline(
        edge(plus).map(|(i, s)| map.point(&z_state(r, i, s))),
        3.0,
        palette::NORMAL,
    );
    v.polyline(
        edge(minus).map(|(i, s)| map.point(&z_state(r, i, s))),
        3.0,
        palette::SWING_LEG,
    );
    for w in r.gamma_minus_image.windows(2) {
        v.dashed(map.point(&w[0]), map.point(&w[1]), 0.04, 2.0, jump);
    }
    if arcs == 1 {
        v.legend("surface Z", surface, Mark::Box);
        v.legend("γ+ = Z ∩ Γ+", palette::NORMAL, Mark::Line);
        v.legend("γ− = Z ∩ Γ−", palette::SWING_LEG, Mark::Line);
        v.legend("F(γ−)", jump, Mark::Dashed);
    } else {
        let k = arc + 1;
        v.legend(format!("surface Z{k} (arc {k})"), surface, Mark::Box);
        if arc == 0 {
            v.legend("γk+ = Zk ∩ Γ+", palette::NORMAL, Mark::Line);
            v.legend("γk− = Zk ∩ Γ−", palette::SWING_LEG, Mark::Line);
        }
        v.legend(format!("F(γ{k}−)"), jump, Mark::Dashed);
    }
}

/// The normal of the moving section S(τ) of `family` through x*(τ), whose field is `f`.
pub fn moving_section_normal(family: SectionKind, f: &[f64; 4]) -> [f64; 4] {
    match family {
        SectionKind::Orthogonal => *f,
        SectionKind::ThetaConst => [1.0, 0.0, 0.0, 0.0],
    }
}

/// The mechanism view's world box (x0, x1, y0, y1), m: centred on the hip horizontally.
pub fn mechanism_box(w: &CompassFrame, rect: &RectPx, width_m: f32) -> [f32; 4] {
    let hip = w.pose.hip;
    let cx = hip[0] as f32;
    let ground_y = -(cx * (w.params.slope_rad as f32).tan());
    let h = width_m / rect.aspect();
    let cy = ground_y + 0.42 * h;
    [
        cx - 0.5 * width_m,
        cx + 0.5 * width_m,
        cy - 0.5 * h,
        cy + 0.5 * h,
    ]
}

/// Bounds of the phase portrait (q0, q1, dq0, dq1), from the cycle and the history.
pub fn phase_box(w: &CompassFrame) -> [f32; 4] {
    let pairs = &WALKER_PORTRAIT.pairs;
    let mut b = PlotBounds::default();
    for x in w.gait.iter().flat_map(|g| g.cycle.iter()) {
        b.add_pairs(x, pairs);
    }
    for s in &w.history {
        b.add_pairs(&s.x, pairs);
    }
    b.add_pairs(&w.state, pairs);
    b.padded([4.0, 20.0], 0.08, [-1.0, 1.0, -1.0, 1.0])
}

/// The compass's views: the walker, the phase portrait, the sections, the multipliers and the
/// reduced dynamics (or the settling of the actuated walker, or the bifurcation diagram).
pub fn build_compass_scene(
    w: &CompassFrame,
    basin: Option<&crate::methods::basin::BasinPicture>,
    opts: &SceneOptions,
    layout: &Layout,
    out: &mut DrawList,
) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    out.viewports
        .push(mechanism_view(w, opts, &layout.mechanism));
    let ppp = layout.ppp;
    out.viewports.push(phase_view(w, opts, &layout.phase, ppp));
    out.viewports.push(section_view(w, opts, &layout.section3d));
    out.viewports
        .push(multiplier_view(w, &layout.multipliers, ppp));
    match (&w.diagram, opts.shows(DIAGRAM_PICTURE), &w.controller) {
        _ if opts.shows(BASIN_PICTURE) && basin.is_some() => {
            if let Some(b) = basin {
                out.viewports.push(basin_view(b, &layout.reduced, ppp));
            }
        }
        (Some(d), true, _) => out.viewports.push(diagram_view(w, d, &layout.reduced, ppp)),
        _ if opts.shows(CONSTRAINT_PICTURE) => {
            out.viewports
                .push(constraint_view(w, opts, &layout.reduced, ppp))
        }
        _ if opts.shows(TRANSVERSE_PICTURE) => {
            out.viewports.push(transverse_view(w, &layout.reduced, ppp))
        }
        (_, _, Some(_)) => out.viewports.push(settling_view(w, &layout.reduced, ppp)),
        _ => out
            .viewports
            .push(reduced_view(w, opts, &layout.reduced, ppp)),
    }
}

/// Bounds (q1 0, q1 1, q2 0, q2 1) of the constraint view: the constraint's arc, the cycle and
/// the live motion's configurations.
pub fn constraint_box(w: &CompassFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    for r in w.gait.iter().flat_map(|g| g.arcs()) {
        for (t, p) in r.theta.iter().zip(&r.phi) {
            b.add(*t, *p);
        }
    }
    for s in &w.history {
        b.add(s.x[0], s.x[2]);
    }
    b.add(w.state[0], w.state[2]);
    b.padded([4.0, 4.0], 0.08, [-0.5, 0.5, -0.5, 0.5])
}

/// The configuration plane (q1, q2): the recovered constraint q2 = φ(q1) on the arc
/// [θ−, θ+] (the cycle lies on it by construction), γ± where the arc meets Γ±, the impact's
/// jump from γ− to γ+ (the legs swap: (θ−, φ(θ−)) ↦ (φ(θ−), θ−) = (θ+, φ(θ+))), and the live
/// motion, whose vertical distance to the curve is y = q2 − φ(q1).
fn constraint_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let b = constraint_box(w);
    let [x0, x1, y0, y1] = b;
    let mut v = plot_view(
        rect,
        ppp,
        b,
        AxisScale::linear("θ = q1 (rad)", x0, x1),
        AxisScale::linear("q2 (rad)", y0, y1),
        palette::VIEW_BG,
    );
    let pt = |x: f64, y: f64| Vec3::new(x as f32, y as f32, 0.0);
    let dash = 0.02 * (x1 - x0);
    let arcs = w.gait.iter().flat_map(|g| g.arcs());
    for (k, r) in arcs
        .filter(|r| !r.theta.is_empty() && r.phi.len() == r.theta.len())
        .enumerate()
    {
        if k == 0 {
            v.legend("q2 = φ(q1)", palette::CYCLE_Q1, Mark::Line);
            v.legend("γ+ (θ = θ+)", palette::NORMAL, Mark::Box);
            v.legend("γ− (θ = θ−)", palette::SWING_LEG, Mark::Box);
            v.legend("impact (legs swap)", palette::JUMP, Mark::Dashed);
        }
        v.polyline(
            r.theta.iter().zip(&r.phi).map(|(t, p)| pt(*t, *p)),
            4.0,
            palette::CYCLE_Q1,
        );
        let at = |k: usize| pt(r.theta[k], r.phi[k]);
        let (plus, minus) = (at(r.plus_index()), at(r.minus_index()));
        v.dashed(minus, plus, dash, 1.5, palette::JUMP);
        v.line(plus, plus, 9.0, palette::NORMAL);
        v.line(minus, minus, 9.0, palette::SWING_LEG);
    }
    if opts.layers.history {
        v.legend("live (q1, q2)", palette::LIVE, Mark::Line);
        for h in w.history.windows(2) {
            let (a, c) = (&h[0].x, &h[1].x);
            let (pa, pc) = (pt(a[0], a[2]), pt(c[0], c[2]));
            if h[1].after_impact {
                v.dashed(pa, pc, dash, 1.0, palette::JUMP);
            } else {
                v.line(pa, pc, 1.5, palette::LIVE);
            }
        }
    }
    v.legend("now", palette::CURRENT, Mark::Dot);
    let now = pt(w.state[0], w.state[2]);
    v.line(now, now, 7.0, palette::CURRENT);
    v
}

/// The history's time span, s (a second from its first sample when it has one instant).
fn history_span(w: &CompassFrame) -> (f64, f64) {
    match (w.history.first(), w.history.last()) {
        (Some(a), Some(b)) if b.t_s > a.t_s => (a.t_s, b.t_s),
        (Some(a), _) => (a.t_s, a.t_s + 1.0),
        _ => (0.0, 1.0),
    }
}

/// Bounds (t0, t1, −m, m) of the transverse view: the history's time span, symmetric about 0
/// over the largest |x⊥| component (at least 1e-3).
pub fn transverse_box(w: &CompassFrame) -> [f32; 4] {
    let (t0, t1) = history_span(w);
    let m = w
        .history
        .iter()
        .flat_map(|s| s.transverse.into_iter().flatten())
        .filter(|v| v.is_finite())
        .fold(1e-3f64, |m, v| m.max(v.abs()).min(1e3));
    [t0 as f32, t1 as f32, -1.1 * m as f32, 1.1 * m as f32]
}

/// The transverse coordinates x⊥ = [I, y, ẏ] of the live motion against time: zero on the
/// cycle; the jumps at the impacts dashed (x⊥ jumps by the linearized L applied to the
/// error); a gap where q1 leaves the constraint's arc.
fn transverse_view(w: &CompassFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let b = transverse_box(w);
    let [t0, t1, m0, m1] = b;
    let mut v = plot_view(
        rect,
        ppp,
        b,
        AxisScale::linear("t (s)", t0, t1),
        AxisScale::linear("x⊥ components", m0, m1),
        palette::VIEW_BG,
    );
    let pt = |t: f64, y: f64| Vec3::new(t as f32, y as f32, 0.0);
    v.line(pt(t0 as f64, 0.0), pt(t1 as f64, 0.0), 1.0, palette::AXIS);
    let names = ["I (rad²/s²)", "y = q2 − φ(q1) (rad)", "ẏ (rad/s)"];
    let colours = [palette::CYCLE_Q1, palette::CYCLE_Q2, palette::SWING_LEG];
    let dash = 0.02 * (m1 - m0);
    for k in 0..3 {
        v.legend(names[k], colours[k], Mark::Line);
        for h in w.history.windows(2) {
            let (Some(a), Some(c)) = (h[0].transverse, h[1].transverse) else {
                continue;
            };
            let (a, c) = (a[k], c[k]);
            let (pa, pc) = (pt(h[0].t_s, a), pt(h[1].t_s, c));
            if h[1].after_impact {
                v.dashed(pa, pc, dash, 1.0, colours[k]);
            } else {
                v.line(pa, pc, 2.0, colours[k]);
            }
        }
    }
    v
}

/// The distance to the gait just after each impact in the history, |x(k) − x*(0+)|, with its
/// time.
pub fn impact_distances(w: &CompassFrame) -> Vec<(f64, f64)> {
    let Some(g) = &w.gait else {
        return Vec::new();
    };
    let z = g.fixed_point;
    w.history
        .iter()
        .filter(|s| s.after_impact)
        .map(|s| {
            let d = (0..4).map(|k| (s.x[k] - z[k]).powi(2)).sum::<f64>().sqrt();
            (s.t_s, d)
        })
        .collect()
}

/// Bounds (t0, t1, log0, log1) of the settling view: the history's time span, the decades of
/// the impact distances (at least 1e-3..1, at most 1e-10..10).
pub fn settling_box(w: &CompassFrame) -> [f32; 4] {
    let (t0, t1) = history_span(w);
    let logs = impact_distances(w)
        .into_iter()
        .map(|(_, d)| d.max(1e-10).log10());
    let (lo, hi) = logs.fold((-3.0f64, 0.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let (lo, hi) = (lo.floor().max(-10.0), hi.ceil().min(1.0));
    [t0 as f32, t1 as f32, lo as f32 - 0.3, hi as f32 + 0.3]
}

/// The actuated walker settling: log10 of the distance to the gait after each impact (green)
/// against the closed-loop prediction ρ^k from the first one (dashed red), and the hip torque
/// (orange, scaled to the top band of the view; its peak is in the view's title).
fn settling_view(w: &CompassFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [t0, t1, l0, l1] = settling_box(w);
    let mut v = plot_view(
        rect,
        ppp,
        [t0, t1, l0, l1],
        AxisScale::linear("t (s)", t0, t1),
        AxisScale::log10("|x − x*|", l0, l1),
        palette::VIEW_BG,
    );
    let pt = |t: f64, l: f64| Vec3::new(t as f32, l as f32, 0.0);
    v.legend("|x − x*| after an impact", palette::LIVE, Mark::Line);
    // Torque: its own scale, in the top quarter of the view.
    let peak = w
        .history
        .iter()
        .map(|s| s.torque_nm.abs())
        .fold(0.0, f64::max);
    if peak > 0.0 {
        v.legend(
            format!("hip torque (±{peak:.2} N·m)"),
            palette::SWING_LEG,
            Mark::Line,
        );
        // Below the legend.
        let (mid, half) = (l1 as f64 - 0.2 * (l1 - l0) as f64, 0.08 * (l1 - l0) as f64);
        v.line(pt(t0 as f64, mid), pt(t1 as f64, mid), 1.0, palette::AXIS);
        v.polyline(
            w.history
                .iter()
                .map(|s| pt(s.t_s, mid + half * s.torque_nm / peak)),
            1.5,
            palette::SWING_LEG,
        );
    }
    let dist = impact_distances(w);
    let log = |d: f64| d.max(1e-10).log10();
    v.polyline(dist.iter().map(|&(t, d)| pt(t, log(d))), 2.0, palette::LIVE);
    for &(t, d) in &dist {
        v.line(pt(t, log(d)), pt(t, log(d)), 7.0, palette::LIVE);
    }
    if let (Some(c), Some(g), Some(&(ta, da))) = (w.controller, &w.gait, dist.first())
        && c.on
        && c.closed_loop_radius > 0.0
        && da > 0.0
    {
        v.legend("ρᵏ (closed loop)", palette::NORMAL, Mark::Dashed);
        // ρ per step: the line through the first impact with slope log10 ρ per period.
        let slope = c.closed_loop_radius.log10() / g.period_s;
        let tb = (ta + (log(da) + 10.0) / -slope.min(-1e-9)).min(t1 as f64);
        v.dashed(
            pt(ta, log(da)),
            pt(tb, log(da) + slope * (tb - ta)),
            0.02 * (l1 - l0),
            2.0,
            palette::NORMAL,
        );
    }
    v
}

/// Bounds (ψ0, ψ1 in degrees, angle0, angle1 in rad) of the bifurcation diagram: the swept
/// slopes, and the inter-leg angles of the branches and of the walks.
pub fn diagram_box(d: &SweepReport) -> [f32; 4] {
    let mut b = PlotBounds::default();
    for br in &d.branches {
        for p in &br.points {
            for a in &p.inter_leg_rad {
                b.add(p.slope_deg, *a);
            }
        }
    }
    for (s, v) in &d.brute_force {
        for a in v {
            b.add(*s, *a);
        }
    }
    let [_, _, y0, y1] = b.padded([90.0, 10.0], 0.08, [0.0, 1.0, 0.0, 1.0]);
    // The x range is exactly the swept slopes (a click maps to a slope of the sweep).
    match (d.brute_force.first(), d.brute_force.last()) {
        (Some(a), Some(z)) if z.0 > a.0 => [a.0 as f32, z.0 as f32, y0, y1],
        _ => b.padded([90.0, 10.0], 0.08, [0.0, 1.0, 0.0, 1.0]),
    }
}

/// The slope (degrees) under a pixel column of the diagram view whose rectangle is `rect` (its
/// plot area at `ppp` px per point).
pub fn diagram_slope_at(d: &SweepReport, rect: &RectPx, ppp: f32, x_px: f32) -> f64 {
    let [x0, x1, _, _] = diagram_box(d);
    let r = plot_rect(rect, ppp);
    let u = ((x_px - r.x) / r.w.max(1.0)).clamp(0.0, 1.0);
    (x0 + u * (x1 - x0)) as f64
}

fn diagram_view(w: &CompassFrame, d: &SweepReport, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [x0, x1, y0, y1] = diagram_box(d);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear("ψ (deg)", x0, x1),
        AxisScale::linear("q1 − q2 at impact (rad)", y0, y1),
        palette::VIEW_BG,
    );
    for (bi, br) in d.branches.iter().enumerate() {
        let color = palette::BRANCHES[bi.min(palette::BRANCHES.len() - 1)];
        v.legend(format!("period {}", br.period), color, Mark::Line);
    }
    v.legend("walks (last steps)", palette::AXIS, Mark::Dot);
    v.legend("ψ now", palette::CURRENT, Mark::Line);
    let pt = |s: f64, a: f64| Vec3::new(s as f32, a as f32, 0.0);
    // The walks: a small square per kept step.
    for (s, angles) in &d.brute_force {
        for a in angles {
            v.line(pt(*s, *a), pt(*s, *a), 2.5, palette::AXIS);
        }
    }
    // Branches by period: stable solid, unstable dashed; one polyline per impact index.
    let dash = 0.015 * (y1 - y0);
    for (bi, br) in d.branches.iter().enumerate() {
        let color = palette::BRANCHES[bi.min(palette::BRANCHES.len() - 1)];
        for k in 0..br.period {
            // Runs of segments: solid where both ends are stable, dashed (one dash pattern along
            // the run) elsewhere.
            let mut run: Vec<Vec3> = Vec::new();
            for w in br.points.windows(2) {
                let (a, b) = (&w[0], &w[1]);
                let (pa, pb) = (
                    pt(a.slope_deg, a.inter_leg_rad[k]),
                    pt(b.slope_deg, b.inter_leg_rad[k]),
                );
                if a.stable && b.stable {
                    v.dashed_polyline(run.drain(..), dash, 1.2, color);
                    v.line(pa, pb, 2.5, color);
                } else {
                    if run.is_empty() {
                        run.push(pa);
                    }
                    run.push(pb);
                }
            }
            v.dashed_polyline(run, dash, 1.2, color);
        }
    }
    for b in d
        .bifurcations
        .iter()
        .filter(|b| b.kind == "period doubling")
    {
        v.line(
            pt(b.slope_deg, y0 as f64),
            pt(b.slope_deg, y0 as f64 + 0.06 * (y1 - y0) as f64),
            3.0,
            palette::MULTIPLIER,
        );
    }
    // The walker now: its slope, and the inter-leg angles of its recent impacts.
    let psi = w.params.slope_rad.to_degrees();
    v.line(
        pt(psi, y0 as f64),
        pt(psi, y1 as f64),
        1.5,
        palette::CURRENT,
    );
    for s in w.history.iter().filter(|s| s.after_impact) {
        let a = s.x[0] - s.x[2];
        v.line(pt(psi, a), pt(psi, a), 7.0, palette::LIVE);
    }
    v
}

/// Bounds (θ0, θ1, θ̇0, θ̇1) of the reduced-dynamics plane.
pub fn reduced_box(w: &CompassFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    for r in w.gait.iter().flat_map(|g| g.arcs()) {
        for (t, y) in r.theta.iter().zip(&r.theta_dot_sq) {
            b.add(*t, -y.max(0.0).sqrt());
        }
    }
    for s in &w.history {
        b.add(s.x[0], s.x[1]);
    }
    b.padded([3.0, 20.0], 0.12, [-1.0, 1.0, -2.0, 0.0])
}

fn reduced_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [t0, t1, d0, d1] = reduced_box(w);
    let mut v = plot_view(
        rect,
        ppp,
        [t0, t1, d0, d1],
        AxisScale::linear("θ = q1 (rad)", t0, t1),
        AxisScale::linear("dθ/dt (rad/s)", d0, d1),
        palette::VIEW_BG,
    );
    let pt = |t: f64, td: f64| Vec3::new(t as f32, td as f32, 0.0);
    if t0 < 0.0 && t1 > 0.0 {
        v.line(pt(0.0, d0 as f64), pt(0.0, d1 as f64), 1.0, palette::AXIS);
    }
    let Some(g) = &w.gait else {
        return v;
    };
    let Some(r) = &g.reduced else {
        return v;
    };
    v.legend("I = 0 (the cycle)", palette::CYCLE_Q1, Mark::Line);
    v.legend("I = c", palette::AXIS, Mark::Line);
    v.legend("γ+ (θ = θ+)", palette::NORMAL, Mark::Line);
    v.legend("γ− (θ = θ−)", palette::SWING_LEG, Mark::Line);
    if opts.layers.history {
        v.legend("live", palette::LIVE, Mark::Line);
    }
    // Level sets I = c of the reduced dynamics: θ̇ = −√(θ̇*(θ)² + c) (the walker's θ̇ < 0).
    let ymax = r.theta_dot_sq.iter().copied().fold(0.0, f64::max).max(1e-6);
    for k in -3i32..=3 {
        let c = 0.25 * ymax * k as f64;
        let color = if k == 0 {
            palette::CYCLE_Q1
        } else {
            palette::AXIS
        };
        let width = if k == 0 { 2.5 } else { 1.0 };
        let mut prev: Option<Vec3> = None;
        for (t, y) in r.theta.iter().zip(&r.theta_dot_sq) {
            let s = y + c;
            let p = (s >= 0.0).then(|| pt(*t, -s.sqrt()));
            if let (Some(a), Some(b)) = (prev, p) {
                v.line(a, b, width, color);
            }
            prev = p;
        }
    }
    // γ+ and γ−: the lines θ = θ±, and the cycle's jump between them.
    v.line(
        pt(r.theta_plus, d0 as f64),
        pt(r.theta_plus, d1 as f64),
        2.0,
        palette::NORMAL,
    );
    v.line(
        pt(r.theta_minus, d0 as f64),
        pt(r.theta_minus, d1 as f64),
        2.0,
        palette::SWING_LEG,
    );
    let dash = 0.02 * (t1 - t0);
    // A cycle with several jumps: each further arc's own cycle curve and γ± (its level sets
    // are of another reduced dynamics, not drawn), and the jumps between the arcs.
    if !g.more_arcs.is_empty() {
        v.legend("arc 2… (own φ)", palette::CYCLE_Q2, Mark::Line);
    }
    for r2 in &g.more_arcs {
        v.polyline(
            r2.theta
                .iter()
                .zip(&r2.theta_dot_sq)
                .map(|(t, y)| pt(*t, -y.max(0.0).sqrt())),
            2.5,
            palette::CYCLE_Q2,
        );
        for (th, color) in [
            (r2.theta_plus, palette::NORMAL),
            (r2.theta_minus, palette::SWING_LEG),
        ] {
            v.dashed(pt(th, d0 as f64), pt(th, d1 as f64), dash, 1.5, color);
        }
    }
    for j in &g.inner_jumps {
        v.dashed(
            pt(j.pre[0], j.pre[1]),
            pt(j.post[0], j.post[1]),
            dash,
            1.5,
            palette::JUMP,
        );
    }
    let (pre, post) = (&g.pre_impact, &g.fixed_point);
    v.dashed(
        pt(pre[0], pre[1]),
        pt(post[0], post[1]),
        dash,
        1.5,
        palette::JUMP,
    );
    if opts.layers.history {
        for w in w.history.windows(2) {
            let (a, b) = (&w[0].x, &w[1].x);
            if w[1].after_impact {
                v.dashed(pt(a[0], a[1]), pt(b[0], b[1]), dash, 1.0, palette::JUMP);
            } else {
                v.line(pt(a[0], a[1]), pt(b[0], b[1]), 1.5, palette::LIVE);
            }
        }
    }
    let s = &w.state;
    v.line(pt(s[0], s[1]), pt(s[0], s[1]), 9.0, palette::CURRENT);
    v
}

fn mechanism_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let [x0, x1, y0, y1] = mechanism_box(w, rect, opts.mechanism_width_m);
    let mut v = ViewportDraw::new(*rect, ortho(x0, x1, y0, y1), Some(palette::SKY));
    let psi = w.params.slope_rad as f32;
    let ground = |x: f32| Vec3::new(x, -x * psi.tan(), 0.0);
    let (gl, gr) = (ground(x0 - 1.0), ground(x1 + 1.0));
    let depth = Vec3::new(0.0, -(y1 - y0) * 2.0, 0.0);
    let l = w.params.leg_length_m() as f32;
    let p = &w.pose;
    let leg_w = 0.035 * l;
    v.bar(v2(p.hip), v2(p.swing_foot), leg_w, palette::SWING_LEG);
    v.bar(v2(p.stance_foot), v2(p.hip), leg_w, palette::STANCE_LEG);
    let m = w.params.leg_mass_kg as f32;
    let mh = w.params.hip_mass_kg as f32;
    let r_leg = 0.045 * l * (m / 5.0).cbrt().clamp(0.5, 2.0);
    let r_hip = 0.07 * l * (mh.max(0.0) / 10.0).cbrt().clamp(0.3, 2.0);
    v.disc(v2(p.swing_mass), r_leg, palette::LEG_MASS);
    v.disc(v2(p.stance_mass), r_leg, palette::LEG_MASS);
    v.disc(v2(p.hip), r_hip, palette::HIP);
    // The ground over the walker: what the point-foot model puts below the slope (the swing
    // foot scuffing at mid-stance, the legs after a fall) is hidden, as it would be.
    v.quad(gl, gr, gr + depth, gl + depth, palette::GROUND);
    if opts.layers.footprints {
        let dir = Vec3::new(psi.cos(), -psi.sin(), 0.0);
        for f in &w.footprints {
            let c = v2(*f);
            v.bar(
                c - dir * 0.04 * l,
                c + dir * 0.04 * l,
                0.02 * l,
                palette::FOOTPRINT,
            );
        }
    }
    v.disc(v2(p.stance_foot), 0.015 * l, palette::HIP);
    v
}

fn phase_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let b = phase_box(w);
    let [q0, q1, d0, d1] = b;
    let mut v = plot_view(
        rect,
        ppp,
        b,
        AxisScale::linear("q1, q2 (rad)", q0, q1),
        AxisScale::linear("q̇1, q̇2 (rad/s)", d0, d1),
        palette::VIEW_BG,
    );
    CombinedPortrait::axes(&mut v, b);
    WALKER_PORTRAIT.legend(&mut v, ["(q1, q̇1)", "(q2, q̇2)"], opts);
    let dash = 0.02 * (d1 - d0);
    let p = WALKER_PORTRAIT;
    if opts.layers.history {
        p.history(&mut v, &w.history, |s| (&s.x, s.after_impact), dash);
    }
    if let (true, Some(g)) = (opts.layers.cycle, &w.gait) {
        for (arc, pre, post) in g.segments() {
            p.cycle(&mut v, arc, &pre, &post, dash);
        }
    }
    p.current(&mut v, &w.state);
    v
}

fn section_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let mut v = ViewportDraw::new(
        *rect,
        opts.camera.view_proj(rect.aspect()),
        Some(palette::VIEW_BG),
    );
    let map = compass_cube(
        w,
        opts.axes.of(super::ID, DEFAULT_AXES),
        opts.layers.equal_scales,
    );
    cube_frame(&mut v);
    cube_axes(&mut v, &map, &STATE_AXES);
    crate::render::scene::section_legend(&mut v, opts);
    if opts.layers.history {
        let samples = w.history.iter().map(|s| (&s.x[..], s.after_impact));
        history_3d(&mut v, &map, samples);
    }
    let Some(g) = &w.gait else {
        return v;
    };
    if opts.layers.cycle {
        for (arc, pre, post) in g.segments() {
            v.polyline(arc.iter().map(|x| map.point(x)), 3.0, palette::CYCLE_3D);
            v.line(map.point(&pre), map.point(&post), 1.5, palette::JUMP);
        }
    }
    let post = map.point(&g.fixed_point);
    let pre = map.point(&g.pre_impact);
    if opts.layers.arrows {
        let nrm = map.normal(&g.normal_post).normalize_or_zero() * 0.6;
        arrow(&mut v, post, nrm, 2.5, palette::NORMAL);
        let f0 = g.cycle_field.first().copied().unwrap_or_default();
        let fd = map.vector(&f0).normalize_or_zero() * 0.6;
        arrow(&mut v, post, fd, 2.5, palette::FIELD);
    }
    let tau = w.step_phase_s.clamp(0.0, g.period_s);
    let (xc, fc) = g.at_phase(tau);
    let cursor = map.point(&xc);
    cursor_cross(&mut v, cursor);
    if opts.layers.sections {
        section_plane(
            &mut v,
            post,
            map.normal(&g.normal_post),
            0.55,
            palette::PLANE_GAMMA_PLUS,
        );
        section_plane(
            &mut v,
            pre,
            map.normal(&g.normal_pre),
            0.55,
            palette::PLANE_GAMMA_MINUS,
        );
    }
    if opts.layers.z_surface {
        let arcs = g.arcs().count();
        for (k, r) in g.arcs().enumerate() {
            constraint_surface(&mut v, &map, r, k, arcs);
        }
    }
    if opts.layers.moving_section {
        // The moving section at the cursor: orthogonal to f(x*(τ)) in the state metric, or
        // q1 = θ*(τ); sliced at the cycle's values of the component not shown.
        let n = moving_section_normal(opts.layers.section_family, &fc);
        section_plane(&mut v, cursor, map.normal(&n), 0.45, palette::PLANE_MOVING);
    }
    v
}

fn multiplier_view(w: &CompassFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let rho = w
        .gait
        .as_ref()
        .map_or(1.0, |g: &std::sync::Arc<GaitView>| g.spectral_radius as f32);
    let (mut v, half) = multiplier_plane(rect, ppp, rho);
    // With the hip-torque LQR: the passive gait's multipliers in blue (open loop), the closed
    // loop's transverse multipliers in red, as for the devil stick.
    let closed = w.controller.filter(|c| c.on);
    if closed.is_some() {
        v.legend("passive", palette::FIELD, Mark::Dot);
        v.legend("LQR", palette::MULTIPLIER, Mark::Dot);
    }
    if let Some(g) = &w.gait {
        let color = if closed.is_some() {
            palette::FIELD
        } else {
            palette::MULTIPLIER
        };
        let r = if closed.is_some() { 0.06 } else { 0.045 };
        for m in &g.multipliers {
            let c = Vec3::new(m[0] as f32, m[1] as f32, 0.0);
            v.disc(c, r * half, color);
        }
    }
    if let Some(c) = closed {
        for m in c
            .closed_loop_multipliers
            .iter()
            .filter(|m| m[0].is_finite())
        {
            let z = Vec3::new(m[0] as f32, m[1] as f32, 0.0);
            v.disc(z, 0.045 * half, palette::MULTIPLIER);
        }
    }
    v
}

/// The walker's portrait: (q1, q̇1) and (q2, q̇2), which trade places at an impact (the stance
/// leg becomes the swing leg: the angles swap, the velocities jump).
const WALKER_PORTRAIT: CombinedPortrait = CombinedPortrait {
    pairs: [[0, 1], [2, 3]],
    swap_at_jump: true,
};
