//! A walking linkage's views, built from its [`LinkageFrame`] into the app's five viewports:
//! the mechanism drawn from its description (each link a bar in its own colour, the mass
//! points as discs sized by their masses, the named points, the stance contact and the
//! footprints on the slope), the combined phase portrait of every link's angle, the 3-D view
//! of the state with the cycle and its strike, the multipliers by two routes, and log10 of the
//! distance to the gait after each strike against the spectral radius' prediction.
//!
//! Pure CPU code on the renderer's toolkit, like the other systems' scenes.

use glam::Vec3;

use super::frame::{LinkageFrame, MAX_LINKS};
use crate::render::axes::{AxisScale, Mark, plot_view};
use crate::render::draw::{DrawList, RectPx, Rgba, ViewportDraw};
use crate::render::scene::{
    BASIN_PICTURE, CubeMap, Layout, PlotBounds, SceneOptions, basin_view, cube_axes, cube_frame,
    cursor_cross, history_3d, multiplier_plane, ortho, palette, section_plane, v2,
};

/// Names of the state components, for the 3-D view's axis labels.
pub const STATE_LABELS: [&str; 2 * MAX_LINKS] = ["q0", "q̇0", "q1", "q̇1", "q2", "q̇2"];
/// The state components with their units, for the 3-D view's axes.
pub const STATE_AXES: [&str; 2 * MAX_LINKS] = [
    "q0 (rad)",
    "q̇0 (rad/s)",
    "q1 (rad)",
    "q̇1 (rad/s)",
    "q2 (rad)",
    "q̇2 (rad/s)",
];

/// The 3-D view's axes at first: q0, q1, q̇0 (the wheel's one link: q0, q̇0, q̇0).
pub const DEFAULT_AXES: [usize; 3] = [0, 2, 1];

/// Where the 3-D view's axis choice is kept: one choice per number of links (a choice for
/// the compass linkage's four components is kept when the wheel's two are shown).
pub const AXES_KEYS: [&str; MAX_LINKS] = ["linkage/1", "linkage/2", "linkage/3"];

/// The key of [`AXES_KEYS`] and the first choice of a linkage with `dof` links.
pub fn axes_key(dof: usize) -> (&'static str, [usize; 3]) {
    let k = dof.clamp(1, MAX_LINKS);
    (AXES_KEYS[k - 1], axes_of(k, DEFAULT_AXES))
}

/// Each link's colour, root first (the compass's stance and swing colours, then green).
pub const LINK_COLORS: [Rgba; MAX_LINKS] = [
    palette::STANCE_LEG,
    palette::SWING_LEG,
    palette::rgb(40, 150, 90),
];

/// Each link's colour in the phase portrait and on its cycle.
pub const PORTRAIT_COLORS: [Rgba; MAX_LINKS] = [
    palette::CYCLE_Q1,
    palette::CYCLE_Q2,
    palette::rgb(30, 140, 80),
];

/// The 3-D view's axes of a linkage with `dof` links (the state's own components).
pub fn axes_of(dof: usize, chosen: [usize; 3]) -> [usize; 3] {
    chosen.map(|a| a.min(2 * dof - 1))
}

/// Builds the linkage's scene.
pub fn build_linkage_scene(
    f: &LinkageFrame,
    basin: Option<&crate::methods::basin::BasinPicture>,
    opts: &SceneOptions,
    layout: &Layout,
    out: &mut DrawList,
) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    out.viewports
        .push(mechanism_view(f, opts, &layout.mechanism));
    let ppp = layout.ppp;
    out.viewports.push(phase_view(f, opts, &layout.phase, ppp));
    out.viewports.push(state_view(f, opts, &layout.section3d));
    out.viewports
        .push(multiplier_view(f, &layout.multipliers, ppp));
    match basin {
        Some(b) if opts.shows(BASIN_PICTURE) => {
            out.viewports.push(basin_view(b, &layout.reduced, ppp));
        }
        _ => out.viewports.push(distance_view(f, &layout.reduced, ppp)),
    }
}

/// The titles of the five views, with the rectangles they belong to.
pub fn view_titles(f: &LinkageFrame, layout: &Layout) -> Vec<(RectPx, String)> {
    let names: Vec<&str> = f.links.iter().map(|l| l.name.as_str()).collect();
    let rho = f.gait.as_ref().map_or(f64::NAN, |g| g.spectral_radius);
    let d = f.distances.last().copied().unwrap_or(f64::NAN);
    vec![
        (
            layout.mechanism,
            match &f.control {
                Some(c) => format!(
                    "{}: strike {}, LQR {}, u = [{}] N·m (arcs)",
                    f.source,
                    f.strikes,
                    if c.lqr_on { "on" } else { "off" },
                    c.motors
                        .iter()
                        .map(|m| format!("{:+.0}", m.torque_nm))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
                // (The links' names only while they fit the title at 1280 px.)
                None if f.dof <= 2 => format!(
                    "{}: {} on slope {:.3}°, strike {}{}",
                    f.source,
                    names.join(", "),
                    f.slope_rad.to_degrees(),
                    f.strikes,
                    if f.at_rest { ", at rest" } else { "" }
                ),
                None => format!(
                    "{} on slope {:.3}°, strike {}{}",
                    f.source,
                    f.slope_rad.to_degrees(),
                    f.strikes,
                    if f.at_rest { ", at rest" } else { "" }
                ),
            },
        ),
        (layout.phase, "combined phase portrait".into()),
        (layout.section3d, "state space: Γ±, S(τ)".into()),
        (layout.multipliers, format!("multipliers, ρ = {rho:.4}")),
        (
            layout.reduced,
            format!("distance to the gait per strike: {d:.1e}"),
        ),
    ]
}

/// The mechanism view's world box (x0, x1, y0, y1), m: centred on the root's tip, the ground
/// 42 % up from the bottom, `width_m` leg lengths wide — or taller where the mechanism reaches
/// higher (the wheel's upper spokes).
pub fn mechanism_box(f: &LinkageFrame, rect: &RectPx, width_m: f32) -> [f32; 4] {
    let mut width = width_m * f.scale_m.max(0.1) as f32;
    let cx = f.links.first().map_or(f.contact[0], |l| l.tip[0]) as f32;
    let slope = (f.slope_rad as f32).tan();
    let ground_y = f.contact[1] as f32 - (cx - f.contact[0] as f32) * slope;
    let top = f
        .links
        .iter()
        .flat_map(|l| [l.base, l.tip])
        .chain(f.shapes.iter().flat_map(|s| [s.1, s.2]))
        .map(|p| p[1] as f32 - ground_y)
        .fold(0.0, f32::max);
    // Room above the highest point: 58 % of the height is above the ground; keep 10 % spare.
    let h_needed = top / 0.5;
    if width / rect.aspect() < h_needed {
        width = h_needed * rect.aspect();
    }
    let h = width / rect.aspect();
    let cy = ground_y + 0.42 * h;
    [
        cx - 0.5 * width,
        cx + 0.5 * width,
        cy - 0.5 * h,
        cy + 0.5 * h,
    ]
}

fn mechanism_view(f: &LinkageFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let [x0, x1, y0, y1] = mechanism_box(f, rect, opts.mechanism_width_m);
    let mut v = ViewportDraw::new(*rect, ortho(x0, x1, y0, y1), Some(palette::SKY));
    let psi = f.slope_rad as f32;
    let c = f.contact;
    let ground = |x: f32| Vec3::new(x, c[1] as f32 - (x - c[0] as f32) * psi.tan(), 0.0);
    let (gl, gr) = (ground(x0 - 1.0), ground(x1 + 1.0));
    let depth = Vec3::new(0.0, -(y1 - y0) * 2.0, 0.0);
    let l = f.scale_m.max(0.1) as f32;
    // The shapes (the wheel's other spokes) thinner, under the links.
    for &(k, a, b) in &f.shapes {
        v.bar(v2(a), v2(b), 0.02 * l, LINK_COLORS[k % MAX_LINKS]);
    }
    // The swing links first, the root over them.
    for (k, link) in f.links.iter().enumerate().rev() {
        v.bar(
            v2(link.base),
            v2(link.tip),
            0.035 * l,
            LINK_COLORS[k % MAX_LINKS],
        );
    }
    let heaviest = f.masses.iter().map(|m| m.1).fold(0.0, f64::max);
    for &(p, m) in &f.masses {
        if m > 0.0 {
            let r = 0.075 * l * ((m / heaviest) as f32).cbrt().clamp(0.3, 1.0);
            v.disc(v2(p), r, palette::HIP);
        }
    }
    for (_, p) in &f.points {
        v.disc(v2(*p), 0.012 * l, palette::FOOTPRINT);
    }
    if let Some(c) = &f.control {
        torque_arcs(&mut v, c, l);
    }
    v.quad(gl, gr, gr + depth, gl + depth, palette::GROUND);
    if opts.layers.footprints {
        let dir = Vec3::new(psi.cos(), -psi.sin(), 0.0);
        for p in &f.footprints {
            let c = v2(*p);
            v.bar(
                c - dir * 0.04 * l,
                c + dir * 0.04 * l,
                0.02 * l,
                palette::FOOTPRINT,
            );
        }
    }
    v.disc(v2(c), 0.015 * l, palette::HIP);
    v
}

/// Colours of the motors' torque arcs, in input order.
pub const MOTOR_COLORS: [Rgba; 2] = [palette::rgb(130, 60, 170), palette::rgb(0, 140, 150)];

/// Each motor's torque as an arc around its joint: radius by motor, swept angle ∝ |u| (270°
/// at 1.2 × the planned cycle's peak torque), counter-clockwise for u > 0, an arrowhead at its
/// end.
fn torque_arcs(v: &mut ViewportDraw, c: &super::frame::ControlView, l: f32) {
    for (i, m) in c.motors.iter().enumerate() {
        let full = (1.2 * c.report.planned_peak_nm)
            .min(c.max_torque_nm)
            .max(1e-9);
        let frac = (m.torque_nm.abs() / full).clamp(0.0, 1.0) as f32;
        if frac < 1e-3 {
            continue;
        }
        let color = MOTOR_COLORS[i % MOTOR_COLORS.len()];
        let centre = v2(m.at);
        let r = (0.2 + 0.08 * i as f32) * l;
        let sweep = frac * 1.5 * std::f32::consts::PI * m.torque_nm.signum() as f32;
        // From straight down (the legs' side), the arc's start fixed so its length reads.
        let a0 = -0.5 * std::f32::consts::PI;
        let n = 48;
        let at = |a: f32| centre + Vec3::new(a.cos(), a.sin(), 0.0) * r;
        v.polyline(
            (0..=n).map(|k| at(a0 + sweep * k as f32 / n as f32)),
            4.0,
            color,
        );
        // Arrowhead along the tangent at the end.
        let a1 = a0 + sweep;
        let tip = at(a1);
        let tangent = Vec3::new(-a1.sin(), a1.cos(), 0.0) * sweep.signum();
        let normal = Vec3::new(a1.cos(), a1.sin(), 0.0);
        let h = 0.07 * l;
        v.triangle(
            tip + tangent * h,
            tip + normal * 0.5 * h,
            tip - normal * 0.5 * h,
            color,
        );
    }
}

/// A link's (q − kπ, q̇) in the portrait.
fn portrait_point(f: &LinkageFrame, x: &[f64], k: usize) -> Vec3 {
    let off = f.angle_offsets_rad.get(k).copied().unwrap_or(0.0);
    Vec3::new((x[2 * k] - off) as f32, x[2 * k + 1] as f32, 0.0)
}

/// Bounds of the phase portrait (q0, q1, dq0, dq1), from the cycle and the history.
pub fn phase_box(f: &LinkageFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    let mut add = |x: &[f64]| {
        for k in 0..f.dof {
            let p = portrait_point(f, x, k);
            b.add(f64::from(p.x), f64::from(p.y));
        }
    };
    for x in f.gait.iter().flat_map(|g| g.cycle.iter()) {
        add(x);
    }
    for s in &f.history {
        add(&s.x);
    }
    add(&f.state);
    b.padded([4.0, 20.0], 0.08, [-1.0, 1.0, -1.0, 1.0])
}

fn phase_view(f: &LinkageFrame, opts: &SceneOptions, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [q0, q1, d0, d1] = phase_box(f);
    let shifted = f.angle_offsets_rad.iter().any(|o| *o != 0.0);
    let mut v = plot_view(
        rect,
        ppp,
        [q0, q1, d0, d1],
        AxisScale::linear(
            if shifted {
                "qₖ − kπ (rad)"
            } else {
                "qₖ (rad)"
            },
            q0,
            q1,
        ),
        AxisScale::linear("q̇ₖ (rad/s)", d0, d1),
        palette::VIEW_BG,
    );
    crate::render::scene::CombinedPortrait::axes(&mut v, [q0, q1, d0, d1]);
    if opts.layers.cycle {
        for (k, l) in f.links.iter().enumerate().take(f.dof) {
            v.legend(
                format!("cycle q{k} ({})", l.name),
                PORTRAIT_COLORS[k % MAX_LINKS],
                Mark::Line,
            );
        }
        v.legend("strike (jump)", palette::JUMP, Mark::Dashed);
    }
    if opts.layers.history {
        v.legend("live", palette::LIVE, Mark::Line);
    }
    v.legend("now", palette::CURRENT, Mark::Dot);
    let dash = 0.02 * (d1 - d0);
    if opts.layers.history {
        for w in f.history.windows(2) {
            for k in 0..f.dof {
                let (a, b) = (portrait_point(f, &w[0].x, k), portrait_point(f, &w[1].x, k));
                if w[1].after_strike {
                    v.dashed(a, b, dash, 1.0, palette::JUMP);
                } else {
                    v.line(a, b, 3.0, palette::LIVE_TRAIL);
                }
            }
        }
    }
    if let (true, Some(g)) = (opts.layers.cycle, &f.gait) {
        for k in 0..f.dof {
            v.polyline(
                g.cycle.iter().map(|x| portrait_point(f, x, k)),
                2.0,
                PORTRAIT_COLORS[k % MAX_LINKS],
            );
            if !g.pre_strike.is_empty() {
                v.dashed(
                    portrait_point(f, &g.pre_strike, k),
                    portrait_point(f, &g.fixed_point, k),
                    dash,
                    1.5,
                    palette::JUMP,
                );
            }
        }
    }
    for k in 0..f.dof {
        let p = portrait_point(f, &f.state, k);
        v.line(p, p, 9.0, palette::CURRENT);
    }
    v
}

/// The 3-D view's normalization: the cycle's box (or the history's without a gait).
pub fn state_cube(f: &LinkageFrame, axes: [usize; 3]) -> CubeMap {
    let axes = axes_of(f.dof, axes);
    match &f.gait {
        Some(g) => CubeMap::fit(g.cycle.iter(), axes),
        None => CubeMap::fit(f.history.iter().map(|s| &s.x), axes),
    }
}

fn state_view(f: &LinkageFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let mut v = ViewportDraw::new(
        *rect,
        opts.camera.view_proj(rect.aspect()),
        Some(palette::VIEW_BG),
    );
    let (key, first) = axes_key(f.dof);
    let map = state_cube(f, opts.axes.of(key, first));
    cube_frame(&mut v);
    cube_axes(&mut v, &map, &STATE_AXES);
    crate::render::scene::section_legend(&mut v, opts);
    if opts.layers.history {
        history_3d(
            &mut v,
            &map,
            f.history.iter().map(|s| (&s.x[..], s.after_strike)),
        );
    }
    if let (true, Some(g)) = (opts.layers.cycle, &f.gait) {
        v.polyline(g.cycle.iter().map(|x| map.point(x)), 3.0, palette::CYCLE_3D);
        if !g.pre_strike.is_empty() {
            v.line(
                map.point(&g.pre_strike),
                map.point(&g.fixed_point),
                1.5,
                palette::JUMP,
            );
        }
        v.disc(map.point(&g.fixed_point), 0.04, palette::NORMAL);
    }
    if let (true, Some(g)) = (opts.layers.sections, &f.gait) {
        section_plane(
            &mut v,
            map.point(&g.fixed_point),
            map.normal(&g.normal_post),
            0.55,
            palette::PLANE_GAMMA_PLUS,
        );
        if !g.pre_strike.is_empty() && !g.normal_pre.is_empty() {
            section_plane(
                &mut v,
                map.point(&g.pre_strike),
                map.normal(&g.normal_pre),
                0.55,
                palette::PLANE_GAMMA_MINUS,
            );
        }
    }
    if let (true, Some(g)) = (opts.layers.moving_section, &f.gait) {
        // The orthogonal moving section at the cycle's point of the current phase: normal
        // f(x*(τ)), sliced at the cycle's values of the components not shown.
        let (xc, fc) = g.at_phase(f.step_phase_s.clamp(0.0, g.period_s));
        section_plane(
            &mut v,
            map.point(&xc),
            map.normal(&fc),
            0.45,
            palette::PLANE_MOVING,
        );
    }
    cursor_cross(&mut v, map.point(&f.state));
    v
}

fn multiplier_view(f: &LinkageFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let rho = f.gait.as_ref().map_or(1.0, |g| g.spectral_radius as f32);
    let (mut v, half) = multiplier_plane(rect, ppp, rho);
    v.legend("variational", palette::MULTIPLIER, Mark::Dot);
    v.legend("finite differences", palette::FIELD, Mark::Dot);
    if let Some(g) = &f.gait {
        for m in &g.multipliers {
            v.disc(
                Vec3::new(m[0] as f32, m[1] as f32, 0.0),
                0.06 * half,
                palette::MULTIPLIER,
            );
        }
        for m in &g.multipliers_fd {
            v.disc(
                Vec3::new(m[0] as f32, m[1] as f32, 0.0),
                0.03 * half,
                palette::FIELD,
            );
        }
    }
    v
}

/// Bounds (k0, k1, log0, log1) of the distance view.
pub fn distance_box(f: &LinkageFrame) -> [f32; 4] {
    let n = f.distances.len().max(10) as f32;
    let logs = f
        .distances
        .iter()
        .filter(|d| **d > 0.0)
        .map(|d| d.log10().max(-12.0));
    let (lo, hi) = logs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), l| {
        (a.min(l), b.max(l))
    });
    let (lo, hi) = if lo.is_finite() {
        (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
    } else {
        (-6.0, 0.0)
    };
    [-0.5, n - 0.5, lo as f32 - 0.3, hi as f32 + 0.3]
}

fn distance_view(f: &LinkageFrame, rect: &RectPx, ppp: f32) -> ViewportDraw {
    let [k0, k1, l0, l1] = distance_box(f);
    let mut v = plot_view(
        rect,
        ppp,
        [k0, k1, l0, l1],
        AxisScale::linear("strike k", k0, k1),
        AxisScale::log10("|z − z*|", l0, l1),
        palette::VIEW_BG,
    );
    let pt = |k: f32, l: f32| Vec3::new(k, l, 0.0);
    v.legend("|z − z*| after strike k", palette::LIVE, Mark::Line);
    v.legend("ρᵏ prediction", palette::NORMAL, Mark::Dashed);
    let log = |d: f64| d.max(1e-12).log10() as f32;
    let points: Vec<Vec3> = f
        .distances
        .iter()
        .enumerate()
        .filter(|(_, d)| **d > 0.0)
        .map(|(k, &d)| pt(k as f32, log(d)))
        .collect();
    v.polyline(points.iter().copied(), 2.0, palette::LIVE);
    for p in &points {
        v.line(*p, *p, 7.0, palette::LIVE);
    }
    if let (Some(g), Some(&d0)) = (&f.gait, f.distances.first())
        && d0 > 0.0
        && g.spectral_radius > 0.0
    {
        let slope = g.spectral_radius.log10() as f32;
        let a = pt(0.0, log(d0));
        v.dashed(
            a,
            pt(k1, log(d0) + slope * k1),
            0.02 * (l1 - l0),
            2.0,
            palette::NORMAL,
        );
    }
    v
}
