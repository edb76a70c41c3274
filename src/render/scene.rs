//! From a [`Snapshot`] to a [`DrawList`]: the walker on its slope, the combined phase portrait,
//! the 3-D view of the Poincaré sections and the multipliers on the unit circle.
//!
//! Pure CPU code (glam maths, no GPU): the tests call it to know where things must appear in a
//! rendered image.

use glam::{Mat4, Vec3};

use super::draw::{DrawList, RectPx, Rgba, ViewportDraw};
use crate::live::Snapshot;
use crate::systems::compass::sweep::SweepReport;
use crate::systems::compass::{CompassFrame, GaitView};
use crate::systems::devil_stick::StickFrame;

/// The colours of the scene (straight RGBA, 0..1). Public so that the tests can look for them.
pub mod palette {
    use super::Rgba;

    const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
        [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
    }

    /// Whole-target clear colour.
    pub const CLEAR: Rgba = rgb(24, 26, 31);
    /// Viewport background.
    pub const VIEW_BG: Rgba = rgb(250, 250, 247);
    /// Sky of the mechanism view.
    pub const SKY: Rgba = rgb(236, 242, 250);
    /// Ground.
    pub const GROUND: Rgba = rgb(120, 104, 84);
    /// Stance leg.
    pub const STANCE_LEG: Rgba = rgb(30, 90, 200);
    /// Swing leg.
    pub const SWING_LEG: Rgba = rgb(220, 100, 20);
    /// Hip mass.
    pub const HIP: Rgba = rgb(40, 40, 48);
    /// Leg masses.
    pub const LEG_MASS: Rgba = rgb(70, 70, 80);
    /// Footprints.
    pub const FOOTPRINT: Rgba = rgb(200, 60, 60);
    /// Axes and the unit circle.
    pub const AXIS: Rgba = rgb(150, 150, 150);
    /// Cycle, stance-leg coordinates (q1, q̇1).
    pub const CYCLE_Q1: Rgba = rgb(20, 110, 190);
    /// Cycle, swing-leg coordinates (q2, q̇2).
    pub const CYCLE_Q2: Rgba = rgb(200, 50, 120);
    /// Impact jumps.
    pub const JUMP: Rgba = rgb(110, 110, 110);
    /// Live trajectory.
    pub const LIVE: Rgba = rgb(30, 160, 70);
    /// Current state marker.
    pub const CURRENT: Rgba = rgb(10, 10, 10);
    /// Cycle in the 3-D view.
    pub const CYCLE_3D: Rgba = rgb(60, 60, 170);
    /// Tangent plane of Γ+ (post-impact section).
    pub const PLANE_GAMMA_PLUS: Rgba = [0.85, 0.25, 0.25, 0.35];
    /// Tangent plane of Γ−.
    pub const PLANE_GAMMA_MINUS: Rgba = [0.95, 0.6, 0.1, 0.3];
    /// Moving orthogonal section S(τ).
    pub const PLANE_MOVING: Rgba = [0.2, 0.6, 0.3, 0.3];
    /// Normal m+ arrow.
    pub const NORMAL: Rgba = rgb(200, 30, 30);
    /// Field f*(0) arrow.
    pub const FIELD: Rgba = rgb(40, 40, 200);
    /// Multipliers.
    pub const MULTIPLIER: Rgba = rgb(200, 30, 30);
    /// Branches of the bifurcation diagram: period 1, 2, 4, 8 and beyond.
    pub const BRANCHES: [Rgba; 4] = [
        rgb(25, 90, 205),
        rgb(25, 150, 65),
        rgb(205, 115, 15),
        rgb(150, 25, 150),
    ];
    /// The devil stick's centre stick.
    pub const STICK: Rgba = rgb(150, 40, 180);
    /// The hand stick (seen end-on).
    pub const HAND: Rgba = rgb(90, 60, 30);
    /// The contact point.
    pub const CONTACT: Rgba = rgb(250, 200, 0);
    /// The cycle's pose at the current φ, behind the stick.
    pub const GHOST: Rgba = rgb(200, 200, 214);
}

/// Height of the status bar at the bottom, px at 1 px per point.
pub const STATUS_BAR_PT: f32 = 26.0;
/// Width of the control panel on the left, points.
pub const SIDE_PANEL_PT: f32 = 300.0;

/// Where each view is, px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The whole target.
    pub full: RectPx,
    /// The walker.
    pub mechanism: RectPx,
    /// The combined phase portrait.
    pub phase: RectPx,
    /// The 3-D view of the sections.
    pub section3d: RectPx,
    /// The multipliers.
    pub multipliers: RectPx,
    /// The (θ, θ̇) plane of the reduced dynamics with γ±.
    pub reduced: RectPx,
}

impl Layout {
    /// The layout of a `width_px × height_px` target with `pixels_per_point`.
    pub fn new(width_px: u32, height_px: u32, pixels_per_point: f32) -> Self {
        let (w, h) = (width_px as f32, height_px as f32);
        let side = (SIDE_PANEL_PT * pixels_per_point).min(0.5 * w).round();
        let bar = (STATUS_BAR_PT * pixels_per_point).min(0.2 * h).round();
        let sx = side;
        let sw = (w - side).max(2.0);
        let sh = (h - bar).max(2.0);
        let left_w = (0.55 * sw).round();
        let top_h = (0.55 * sh).round();
        let right_top_h = (0.62 * sh).round();
        let gap = 4.0;
        let mult_w = (sh - right_top_h).min(0.45 * (sw - left_w)).round();
        Self {
            full: RectPx::new(0.0, 0.0, w, h),
            mechanism: RectPx::new(sx, 0.0, left_w, top_h).inset(gap),
            phase: RectPx::new(sx, top_h, left_w, sh - top_h).inset(gap),
            section3d: RectPx::new(sx + left_w, 0.0, sw - left_w, right_top_h).inset(gap),
            multipliers: RectPx::new(sx + left_w, right_top_h, mult_w, sh - right_top_h).inset(gap),
            reduced: RectPx::new(
                sx + left_w + mult_w,
                right_top_h,
                sw - left_w - mult_w,
                sh - right_top_h,
            )
            .inset(gap),
        }
    }
}

/// Which layers are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Layers {
    /// Recent trajectory in the phase portrait and the 3-D view.
    pub history: bool,
    /// The cycle.
    pub cycle: bool,
    /// Tangent planes of Γ±.
    pub sections: bool,
    /// The moving orthogonal section S(τ) at the time cursor.
    pub moving_section: bool,
    /// The normal m+ and the field f*(0).
    pub arrows: bool,
    /// Footprints.
    pub footprints: bool,
}

impl Default for Layers {
    fn default() -> Self {
        Self {
            history: true,
            cycle: true,
            sections: true,
            moving_section: true,
            arrows: true,
            footprints: true,
        }
    }
}

/// Orbit camera of the 3-D view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrbitCamera {
    /// Rotation about the vertical axis, rad.
    pub yaw_rad: f32,
    /// Elevation, rad (clamped to ±1.5).
    pub pitch_rad: f32,
    /// Distance from the centre of the unit cube.
    pub distance: f32,
}

impl Default for OrbitCamera {
    fn default() -> Self {
        Self {
            yaw_rad: 0.7,
            pitch_rad: 0.45,
            distance: 5.6,
        }
    }
}

impl OrbitCamera {
    /// View-projection for a viewport of the given aspect.
    pub fn view_proj(&self, aspect: f32) -> Mat4 {
        let pitch = self.pitch_rad.clamp(-1.5, 1.5);
        let d = self.distance.clamp(1.5, 50.0);
        let eye = Vec3::new(
            d * pitch.cos() * self.yaw_rad.sin(),
            d * pitch.sin(),
            d * pitch.cos() * self.yaw_rad.cos(),
        );
        let view = glam::camera::rh::view::look_at_mat4(eye, Vec3::ZERO, Vec3::Y);
        let proj = glam::camera::rh::proj::directx::perspective(0.6, aspect.max(0.05), 0.1, 100.0);
        proj * view
    }
}

/// Options of the scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneOptions {
    /// Layer toggles.
    pub layers: Layers,
    /// The 3-D view's camera.
    pub camera: OrbitCamera,
    /// State components shown on the 3-D view's x, y, z axes (indices into (q1, q̇1, q2, q̇2)).
    pub axes: [usize; 3],
    /// Visible width of the mechanism view, m.
    pub mechanism_width_m: f32,
    /// The devil stick's components on the 3-D view's axes (indices into (r, θ, φ, ṙ, θ̇, φ̇)).
    pub stick_axes: [usize; 3],
    /// The devil stick's bottom-right view shows the forces along the cycle instead of |x⊥|.
    pub stick_forces: bool,
    /// The walker's bottom-right view shows the bifurcation diagram (when computed) instead of
    /// the reduced dynamics.
    pub diagram: bool,
}

impl Default for SceneOptions {
    fn default() -> Self {
        Self {
            layers: Layers::default(),
            camera: OrbitCamera::default(),
            axes: [0, 2, 1],
            mechanism_width_m: 2.4,
            stick_axes: [2, 0, 5],
            stick_forces: false,
            diagram: false,
        }
    }
}

/// Names of the state components, for axis labels (ASCII "d" for the time derivative: egui's
/// default fonts do not draw the combining dot of q̇).
pub const STATE_LABELS: [&str; 4] = ["q1", "q̇1", "q2", "q̇2"];

/// Orthographic map of the world box [x0, x1] × [y0, y1] to clip space.
pub fn ortho(x0: f32, x1: f32, y0: f32, y1: f32) -> Mat4 {
    glam::camera::rh::proj::directx::orthographic(x0, x1, y0, y1, -10.0, 10.0)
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

/// A growing bounding box of plot points (x, y) that ignores non-finite points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlotBounds {
    lo: [f64; 2],
    hi: [f64; 2],
}

impl Default for PlotBounds {
    fn default() -> Self {
        Self {
            lo: [f64::INFINITY; 2],
            hi: [f64::NEG_INFINITY; 2],
        }
    }
}

impl PlotBounds {
    /// Includes (x, y) if both are finite.
    pub fn add(&mut self, x: f64, y: f64) {
        if x.is_finite() && y.is_finite() {
            for (k, v) in [x, y].into_iter().enumerate() {
                self.lo[k] = self.lo[k].min(v);
                self.hi[k] = self.hi[k].max(v);
            }
        }
    }

    /// (x0, x1, y0, y1): each range clamped to ±cap (a diverging trajectory cannot stretch
    /// the axes without limit) and padded by `margin` of its width; `empty` when no point was
    /// added.
    pub fn padded(&self, cap: [f64; 2], margin: f64, empty: [f32; 4]) -> [f32; 4] {
        if !self.lo[0].is_finite() {
            return empty;
        }
        let pad = |k: usize| {
            let (lo, hi) = (self.lo[k].max(-cap[k]), self.hi[k].min(cap[k]));
            let m = margin * (hi - lo).max(1e-3);
            ((lo - m) as f32, (hi + m) as f32)
        };
        let ((x0, x1), (y0, y1)) = (pad(0), pad(1));
        [x0, x1, y0, y1]
    }
}

/// Bounds of the phase portrait (q0, q1, dq0, dq1), from the cycle and the history.
pub fn phase_box(w: &CompassFrame) -> [f32; 4] {
    let mut b = PlotBounds::default();
    if let Some(g) = &w.gait {
        for x in &g.cycle {
            b.add(x[0], x[1]);
            b.add(x[2], x[3]);
        }
    }
    for s in &w.history {
        b.add(s.x[0], s.x[1]);
        b.add(s.x[2], s.x[3]);
    }
    b.add(w.state[0], w.state[1]);
    b.add(w.state[2], w.state[3]);
    b.padded([4.0, 20.0], 0.08, [-1.0, 1.0, -1.0, 1.0])
}

/// Normalization of the 3-D view: centre and per-axis scale that map the cycle's bounding box
/// onto [−1, 1]³. Works on states of any dimension (the walker's four, the stick's six).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CubeMap {
    /// Chosen components.
    pub axes: [usize; 3],
    /// Centre, state units.
    pub centre: [f64; 3],
    /// Scale, 1 / half-range.
    pub scale: [f64; 3],
}

impl CubeMap {
    /// From the gait's cycle (or the history when there is no gait).
    pub fn new(w: &CompassFrame, axes: [usize; 3]) -> Self {
        match &w.gait {
            Some(g) => Self::fit(g.cycle.iter(), axes),
            None => Self::fit(w.history.iter().map(|s| &s.x), axes),
        }
    }

    /// The map of the bounding box of `states` on the chosen components (clamped to the
    /// states' dimension).
    pub fn fit<'a, const N: usize>(
        states: impl Iterator<Item = &'a [f64; N]>,
        axes: [usize; 3],
    ) -> Self {
        let axes = axes.map(|a| a.min(N - 1));
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for x in states {
            for k in 0..3 {
                let v = x[axes[k]];
                if v.is_finite() {
                    lo[k] = lo[k].min(v);
                    hi[k] = hi[k].max(v);
                }
            }
        }
        let mut centre = [0.0; 3];
        let mut scale = [1.0; 3];
        for k in 0..3 {
            if lo[k].is_finite() {
                centre[k] = 0.5 * (lo[k] + hi[k]);
                scale[k] = 1.0 / (0.5 * (hi[k] - lo[k])).max(1e-3);
            }
        }
        Self {
            axes,
            centre,
            scale,
        }
    }

    /// A state mapped into the cube.
    pub fn point(&self, x: &[f64]) -> Vec3 {
        let c = |k: usize| ((x[self.axes[k]] - self.centre[k]) * self.scale[k]) as f32;
        Vec3::new(c(0), c(1), c(2))
    }

    /// A tangent vector mapped into the cube.
    pub fn vector(&self, v: &[f64]) -> Vec3 {
        let c = |k: usize| (v[self.axes[k]] * self.scale[k]) as f32;
        Vec3::new(c(0), c(1), c(2))
    }

    /// A covector (plane normal) mapped into the cube: components divided by the scale.
    pub fn normal(&self, n: &[f64]) -> Vec3 {
        let c = |k: usize| (n[self.axes[k]] / self.scale[k]) as f32;
        Vec3::new(c(0), c(1), c(2))
    }
}

/// Builds the whole scene: the running system's views.
pub fn build_scene(snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
    if let Some(frame) = snap.frame::<StickFrame>() {
        crate::systems::devil_stick::view::build_stick_scene(frame, opts, layout, out);
    } else if let Some(w) = snap.frame::<CompassFrame>() {
        build_compass_scene(w, opts, layout, out);
    } else if let Some(t) = snap.frame::<crate::systems::toy::ToyFrame>() {
        crate::systems::toy::view::build_toy_scene(t, layout, out);
    } else {
        out.viewports.clear();
        out.clear = palette::CLEAR;
    }
}

/// The compass's views: the walker, the phase portrait, the sections, the multipliers and the
/// reduced dynamics (or the settling of the actuated walker, or the bifurcation diagram).
fn build_compass_scene(w: &CompassFrame, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
    out.viewports.clear();
    out.clear = palette::CLEAR;
    out.viewports
        .push(mechanism_view(w, opts, &layout.mechanism));
    out.viewports.push(phase_view(w, opts, &layout.phase));
    out.viewports.push(section_view(w, opts, &layout.section3d));
    out.viewports.push(multiplier_view(w, &layout.multipliers));
    match (&w.diagram, opts.diagram, &w.controller) {
        (Some(d), true, _) => out.viewports.push(diagram_view(w, d, &layout.reduced)),
        (_, _, Some(_)) => out.viewports.push(settling_view(w, &layout.reduced)),
        _ => out.viewports.push(reduced_view(w, opts, &layout.reduced)),
    }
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
    let (t0, t1) = match (w.history.first(), w.history.last()) {
        (Some(a), Some(b)) if b.t_s > a.t_s => (a.t_s, b.t_s),
        (Some(a), _) => (a.t_s, a.t_s + 1.0),
        _ => (0.0, 1.0),
    };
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
fn settling_view(w: &CompassFrame, rect: &RectPx) -> ViewportDraw {
    let [t0, t1, l0, l1] = settling_box(w);
    let mut v = ViewportDraw::new(*rect, ortho(t0, t1, l0, l1), Some(palette::VIEW_BG));
    let pt = |t: f64, l: f64| Vec3::new(t as f32, l as f32, 0.0);
    let mut d = l0.ceil();
    while d <= l1 {
        let w = if d == 0.0 { 1.5 } else { 1.0 };
        v.line(
            pt(t0 as f64, d as f64),
            pt(t1 as f64, d as f64),
            w,
            palette::AXIS,
        );
        d += 1.0;
    }
    // Torque: its own scale, in the top quarter of the view.
    let peak = w
        .history
        .iter()
        .map(|s| s.torque_nm.abs())
        .fold(0.0, f64::max);
    if peak > 0.0 {
        // Below the view's title line.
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

/// The slope (degrees) under a pixel column of the diagram viewport.
pub fn diagram_slope_at(d: &SweepReport, rect: &RectPx, x_px: f32) -> f64 {
    let [x0, x1, _, _] = diagram_box(d);
    let u = ((x_px - rect.x) / rect.w.max(1.0)).clamp(0.0, 1.0);
    (x0 + u * (x1 - x0)) as f64
}

fn diagram_view(w: &CompassFrame, d: &SweepReport, rect: &RectPx) -> ViewportDraw {
    let [x0, x1, y0, y1] = diagram_box(d);
    let mut v = ViewportDraw::new(*rect, ortho(x0, x1, y0, y1), Some(palette::VIEW_BG));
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
    if let Some(r) = w.gait.as_ref().and_then(|g| g.reduced.as_ref()) {
        for (t, y) in r.theta.iter().zip(&r.theta_dot_sq) {
            b.add(*t, -y.max(0.0).sqrt());
        }
    }
    for s in &w.history {
        b.add(s.x[0], s.x[1]);
    }
    b.padded([3.0, 20.0], 0.12, [-1.0, 1.0, -2.0, 0.0])
}

fn reduced_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let [t0, t1, d0, d1] = reduced_box(w);
    let mut v = ViewportDraw::new(*rect, ortho(t0, t1, d0, d1), Some(palette::VIEW_BG));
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

fn v2(p: [f64; 2]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, 0.0)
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

/// The lecture's combined phase portrait: two (q, q̇) pairs of a state in one plane, the
/// cycle thin over the live trajectory, jumps dashed. At a jump, pair k before it continues
/// as pair k after it, or (`swap_at_jump`, the walker's legs trading roles) as the other pair.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CombinedPortrait {
    /// State indices (q, q̇) of the first (blue) and second (pink) pair.
    pub pairs: [[usize; 2]; 2],
    /// The pairs trade places at a jump.
    pub swap_at_jump: bool,
}

impl CombinedPortrait {
    fn pt(x: &[f64], p: [usize; 2]) -> Vec3 {
        Vec3::new(x[p[0]] as f32, x[p[1]] as f32, 0.0)
    }

    fn after_jump(&self, k: usize) -> [usize; 2] {
        self.pairs[if self.swap_at_jump { 1 - k } else { k }]
    }

    /// The axes q = 0 and q̇ = 0 where they are inside the box (q0, q1, dq0, dq1).
    pub fn axes(v: &mut ViewportDraw, b: [f32; 4]) {
        let [q0, q1, d0, d1] = b;
        if q0 < 0.0 && q1 > 0.0 {
            v.line(
                Vec3::new(0.0, d0, 0.0),
                Vec3::new(0.0, d1, 0.0),
                1.0,
                palette::AXIS,
            );
        }
        if d0 < 0.0 && d1 > 0.0 {
            v.line(
                Vec3::new(q0, 0.0, 0.0),
                Vec3::new(q1, 0.0, 0.0),
                1.0,
                palette::AXIS,
            );
        }
    }

    /// The live trajectory, wide (drawn first, so the cycle stays visible over it); `get` gives
    /// a sample's state and whether a jump led to it.
    pub fn history<T>(
        &self,
        v: &mut ViewportDraw,
        samples: &[T],
        get: impl Fn(&T) -> (&[f64], bool),
        dash: f32,
    ) {
        for w in samples.windows(2) {
            let ((a, _), (b, jumped)) = (get(&w[0]), get(&w[1]));
            for (k, p) in self.pairs.into_iter().enumerate() {
                if jumped {
                    let q = self.after_jump(k);
                    v.dashed(Self::pt(a, p), Self::pt(b, q), dash, 1.0, palette::JUMP);
                } else {
                    v.line(Self::pt(a, p), Self::pt(b, p), 4.0, palette::LIVE);
                }
            }
        }
    }

    /// The cycle (blue and pink) and its jump from `pre` to `post`, dashed.
    pub fn cycle<const N: usize>(
        &self,
        v: &mut ViewportDraw,
        cycle: &[[f64; N]],
        pre: &[f64; N],
        post: &[f64; N],
        dash: f32,
    ) {
        for (p, color) in self
            .pairs
            .into_iter()
            .zip([palette::CYCLE_Q1, palette::CYCLE_Q2])
        {
            v.polyline(cycle.iter().map(|x| Self::pt(x, p)), 1.5, color);
        }
        for (k, p) in self.pairs.into_iter().enumerate() {
            let q = self.after_jump(k);
            v.dashed(
                Self::pt(pre, p),
                Self::pt(post, q),
                dash,
                1.5,
                palette::JUMP,
            );
        }
    }

    /// The current state: a 9 px square per pair (a zero-length segment), over the curves.
    pub fn current(&self, v: &mut ViewportDraw, x: &[f64]) {
        for p in self.pairs {
            v.line(Self::pt(x, p), Self::pt(x, p), 9.0, palette::CURRENT);
        }
    }
}

/// The walker's portrait: (q1, q̇1) and (q2, q̇2), which trade places at an impact (the stance
/// leg becomes the swing leg: the angles swap, the velocities jump).
const WALKER_PORTRAIT: CombinedPortrait = CombinedPortrait {
    pairs: [[0, 1], [2, 3]],
    swap_at_jump: true,
};

fn phase_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let b = phase_box(w);
    let [q0, q1, d0, d1] = b;
    let mut v = ViewportDraw::new(*rect, ortho(q0, q1, d0, d1), Some(palette::VIEW_BG));
    CombinedPortrait::axes(&mut v, b);
    let dash = 0.02 * (d1 - d0);
    let p = WALKER_PORTRAIT;
    if opts.layers.history {
        p.history(&mut v, &w.history, |s| (&s.x, s.after_impact), dash);
    }
    if let (true, Some(g)) = (opts.layers.cycle, &w.gait) {
        p.cycle(&mut v, &g.cycle, &g.pre_impact, &g.fixed_point, dash);
    }
    p.current(&mut v, &w.state);
    v
}

/// An arrow from `a` along `d` (cube units) with a small head.
pub(crate) fn arrow(v: &mut ViewportDraw, a: Vec3, d: Vec3, width_px: f32, color: Rgba) {
    let b = a + d;
    v.line(a, b, width_px, color);
    let dir = d.normalize_or_zero();
    let side = dir
        .cross(Vec3::Y)
        .normalize_or(dir.cross(Vec3::X).normalize_or_zero());
    let head = 0.18 * d.length();
    v.line(b, b - dir * head + side * 0.5 * head, width_px, color);
    v.line(b, b - dir * head - side * 0.5 * head, width_px, color);
}

/// The edges of the cube [−1, 1]³ and its three axis directions (red x, green y, blue z).
pub(crate) fn cube_frame(v: &mut ViewportDraw) {
    let c = |i: u32| {
        Vec3::new(
            if i & 1 == 0 { -1.0 } else { 1.0 },
            if i & 2 == 0 { -1.0 } else { 1.0 },
            if i & 4 == 0 { -1.0 } else { 1.0 },
        )
    };
    for i in 0..8u32 {
        for bit in [1, 2, 4] {
            if i & bit == 0 {
                v.line(c(i), c(i | bit), 1.0, palette::AXIS);
            }
        }
    }
    let origin = Vec3::splat(-1.0);
    for (k, col) in [
        [0.8, 0.1, 0.1, 1.0],
        [0.1, 0.6, 0.1, 1.0],
        [0.1, 0.1, 0.8, 1.0],
    ]
    .into_iter()
    .enumerate()
    {
        let mut e = Vec3::ZERO;
        e[k] = 2.0;
        v.line(origin, origin + e, 2.0, col);
    }
}

/// A plane through `p` (cube units) with normal `n`, half size `h`.
pub(crate) fn section_plane(v: &mut ViewportDraw, p: Vec3, n: Vec3, h: f32, color: Rgba) {
    let n = n.normalize_or_zero();
    if n == Vec3::ZERO {
        return;
    }
    let helper = if n.x.abs() < 0.8 { Vec3::X } else { Vec3::Y };
    let u = n.cross(helper).normalize();
    let w = n.cross(u);
    v.plane(p, u * h, w * h, color);
}

fn section_view(w: &CompassFrame, opts: &SceneOptions, rect: &RectPx) -> ViewportDraw {
    let mut v = ViewportDraw::new(
        *rect,
        opts.camera.view_proj(rect.aspect()),
        Some(palette::VIEW_BG),
    );
    let map = CubeMap::new(w, opts.axes);
    cube_frame(&mut v);
    if opts.layers.history {
        let pts: Vec<Vec3> = w.history.iter().map(|s| map.point(&s.x)).collect();
        for (w, s) in pts.windows(2).zip(w.history.windows(2)) {
            if s[1].after_impact {
                v.line(w[0], w[1], 1.0, palette::JUMP);
            } else if w[0].abs().max_element() < 4.0 && w[1].abs().max_element() < 4.0 {
                v.line(w[0], w[1], 1.5, palette::LIVE);
            }
        }
    }
    let Some(g) = &w.gait else {
        return v;
    };
    if opts.layers.cycle {
        v.polyline(g.cycle.iter().map(|x| map.point(x)), 3.0, palette::CYCLE_3D);
        v.line(
            map.point(&g.pre_impact),
            map.point(&g.fixed_point),
            1.5,
            palette::JUMP,
        );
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
    if opts.layers.moving_section {
        // The orthogonal moving section at the cursor: normal f(x*(τ)) in the state metric,
        // sliced at the cycle's values of the component not shown.
        section_plane(&mut v, cursor, map.normal(&fc), 0.45, palette::PLANE_MOVING);
    }
    v
}

/// The complex plane with the unit circle, scaled to show moduli up to `rho` (at least 1);
/// returns the viewport and the half-height of its view (for marker sizes).
pub fn multiplier_plane(rect: &RectPx, rho: f32) -> (ViewportDraw, f32) {
    let rho = if rho.is_finite() { rho } else { 1.0 };
    let half = 1.25 * rho.clamp(1.0, 50.0);
    let a = rect.aspect();
    let (hx, hy) = if a >= 1.0 {
        (half * a, half)
    } else {
        (half, half / a)
    };
    let mut v = ViewportDraw::new(*rect, ortho(-hx, hx, -hy, hy), Some(palette::VIEW_BG));
    v.line(
        Vec3::new(-hx, 0.0, 0.0),
        Vec3::new(hx, 0.0, 0.0),
        1.0,
        palette::AXIS,
    );
    v.line(
        Vec3::new(0.0, -hy, 0.0),
        Vec3::new(0.0, hy, 0.0),
        1.0,
        palette::AXIS,
    );
    let circle = (0..=128).map(|k| {
        let t = k as f32 / 128.0 * std::f32::consts::TAU;
        Vec3::new(t.cos(), t.sin(), 0.0)
    });
    v.polyline(circle, 1.5, palette::AXIS);
    (v, half)
}

/// The phase cursor of the 3-D view: a small cross at `p` (cube units).
pub(crate) fn cursor_cross(v: &mut ViewportDraw, p: Vec3) {
    let r = 0.04;
    v.line(p - Vec3::X * r, p + Vec3::X * r, 4.0, palette::CURRENT);
    v.line(p - Vec3::Y * r, p + Vec3::Y * r, 4.0, palette::CURRENT);
}

fn multiplier_view(w: &CompassFrame, rect: &RectPx) -> ViewportDraw {
    let rho = w
        .gait
        .as_ref()
        .map_or(1.0, |g: &std::sync::Arc<GaitView>| g.spectral_radius as f32);
    let (mut v, half) = multiplier_plane(rect, rho);
    // With the hip-torque LQR: the passive gait's multipliers in blue (open loop), the closed
    // loop's transverse multipliers in red, as for the devil stick.
    let closed = w.controller.filter(|c| c.on);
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
