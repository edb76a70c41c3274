//! The views' toolkit, shared by every system's scene (`src/systems/<name>/view.rs`): the
//! [`Layout`] of the five viewports, the [`palette`], the scene options and layers, the orbit
//! camera, orthographic maps, plot bounds, the 3-D view's normalization ([`CubeMap`]), the
//! combined phase portrait, arrows, section planes and the multiplier plane, all drawing into
//! a [`super::draw::DrawList`]. The app's [`crate::app::views::build_scene`] picks the system.
//!
//! Pure CPU code (glam maths, no GPU): the tests call it to know where things must appear in a
//! rendered image.

use glam::{Mat4, Vec3};

use super::axes::{AxisScale, Mark, plot_view};
use super::draw::{RectPx, Rgba, ViewportDraw};

/// The views by the names files and commands use (a tour step's `maximize`, `screenshot
/// --svg-view`), in [`Layout::views`] order.
pub const VIEW_NAMES: [&str; 5] = ["mechanism", "phase", "3d", "multipliers", "bottom-right"];

/// The colours of the scene (straight RGBA, 0..1). Public so that the tests can look for them.
pub mod palette {
    use super::Rgba;

    /// An opaque colour from 8-bit channels (for the systems' own colours too).
    pub const fn rgb(r: u8, g: u8, b: u8) -> Rgba {
        [r as f32 / 255.0, g as f32 / 255.0, b as f32 / 255.0, 1.0]
    }

    /// Whole-target clear colour.
    pub const CLEAR: Rgba = rgb(24, 26, 31);
    /// The clear colour (the panels' background) of the presenter theme.
    pub const PRESENTER_CLEAR: Rgba = rgb(250, 250, 250);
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
    /// The live trajectory where the cycle is drawn over it: translucent, so that the cycle's
    /// colours are what a room sees.
    pub const LIVE_TRAIL: Rgba = [30.0 / 255.0, 160.0 / 255.0, 70.0 / 255.0, 0.5];

    /// `fg` blended over the opaque `bg` (what the renderer's alpha blending draws).
    pub fn over(fg: Rgba, bg: Rgba) -> Rgba {
        let a = fg[3];
        [
            fg[0] * a + bg[0] * (1.0 - a),
            fg[1] * a + bg[1] * (1.0 - a),
            fg[2] * a + bg[2] * (1.0 - a),
            1.0,
        ]
    }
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
    /// The constraint surface Z.
    pub const SURFACE_Z: Rgba = [0.55, 0.35, 0.8, 0.28];
    /// A second arc's constraint surface Z2 (a cycle with two jumps).
    pub const SURFACE_Z2: Rgba = [0.1, 0.6, 0.6, 0.28];
    /// A second arc's jump image F(γ2−).
    pub const JUMP_2: Rgba = rgb(20, 120, 120);
    /// Normal m+ arrow.
    pub const NORMAL: Rgba = rgb(200, 30, 30);
    /// Field f*(0) arrow.
    pub const FIELD: Rgba = rgb(40, 40, 200);
    /// Multipliers.
    pub const MULTIPLIER: Rgba = rgb(200, 30, 30);
    /// The basin picture's classes ([`crate::methods::basin::BASIN_CLASSES`]): converged
    /// fastest to slowest in blues, another attractor green, failures early dark red and later
    /// salmon, undecided grey.
    pub const BASIN: [Rgba; 7] = [
        [0.05, 0.35, 0.75, 1.0],
        [0.35, 0.6, 0.9, 1.0],
        [0.7, 0.85, 1.0, 1.0],
        [0.2, 0.7, 0.3, 1.0],
        [0.55, 0.1, 0.1, 1.0],
        [0.95, 0.55, 0.45, 1.0],
        [0.8, 0.8, 0.8, 1.0],
    ];
    /// Branches of the bifurcation diagram: period 1, 2, 4, 8 and beyond.
    pub const BRANCHES: [Rgba; 4] = [
        rgb(25, 90, 205),
        rgb(25, 150, 65),
        rgb(205, 115, 15),
        rgb(150, 25, 150),
    ];
}

/// Height of the status bar at the bottom, px at 1 px per point.
pub const STATUS_BAR_PT: f32 = 26.0;
/// Width of the control panel on the left, points.
pub const SIDE_PANEL_PT: f32 = 300.0;
/// Height of the tour's caption band below the views, points (at most a third of the
/// target's height).
pub const CAPTION_BAND_PT: f32 = 150.0;

/// Where each view is, px.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    /// The whole target.
    pub full: RectPx,
    /// The mechanism (the walker, the stick, …).
    pub mechanism: RectPx,
    /// The combined phase portrait.
    pub phase: RectPx,
    /// The 3-D view of the sections.
    pub section3d: RectPx,
    /// The multipliers.
    pub multipliers: RectPx,
    /// The (θ, θ̇) plane of the reduced dynamics with γ±.
    pub reduced: RectPx,
    /// Pixels per point (the views' margins, fonts and tick spacing are in points).
    pub ppp: f32,
    /// The band below the views that holds the tour's caption (empty without one): no view
    /// reaches into it.
    pub caption: RectPx,
}

impl Layout {
    /// The layout of a `width_px × height_px` target with `pixels_per_point`.
    pub fn new(width_px: u32, height_px: u32, pixels_per_point: f32) -> Self {
        Self::with_caption_band(width_px, height_px, pixels_per_point, 0.0)
    }

    /// The layout with a band of `band_pt` points between the views and the status bar (the
    /// tour's caption, [`CAPTION_BAND_PT`]); the views share what is left.
    pub fn with_caption_band(
        width_px: u32,
        height_px: u32,
        pixels_per_point: f32,
        band_pt: f32,
    ) -> Self {
        let (w, h) = (width_px as f32, height_px as f32);
        let side = (SIDE_PANEL_PT * pixels_per_point).min(0.5 * w).round();
        let bar = (STATUS_BAR_PT * pixels_per_point).min(0.2 * h).round();
        let band = (band_pt.max(0.0) * pixels_per_point).min(h / 3.0).round();
        let sx = side;
        let sw = (w - side).max(2.0);
        let sh = (h - bar - band).max(2.0);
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
            ppp: pixels_per_point,
            caption: if band > 0.0 {
                RectPx::new(sx, sh, sw, band)
            } else {
                RectPx::default()
            },
        }
    }

    /// The side panel, the caption band (with a tour) and the status bar, pixels `[x, y,
    /// width, height]`: the rectangles beside and below the views, which the UI's panels
    /// fill, each by its own meshes (offered to the renderer's region cache,
    /// `render::region_cache`).
    pub fn panels(&self) -> Vec<[u32; 4]> {
        let (w, h) = (self.full.w as u32, self.full.h as u32);
        let side = (self.mechanism.x - 4.0).max(0.0) as u32;
        let views_h = ((self.reduced.y + self.reduced.h + 4.0).max(0.0) as u32).min(h);
        let band = (self.caption.h.max(0.0) as u32).min(h - views_h);
        let bar_y = views_h + band;
        let mut panels = vec![[0, 0, side, bar_y]];
        if band > 0 {
            panels.push([side, views_h, w - side, band]);
        }
        panels.push([0, bar_y, w, h - bar_y]);
        panels
    }

    /// The five views in order: mechanism, phase portrait, 3-D view, multipliers, bottom
    /// right (the indices of [`Layout::maximize`]).
    pub fn views(&self) -> [RectPx; 5] {
        [
            self.mechanism,
            self.phase,
            self.section3d,
            self.multipliers,
            self.reduced,
        ]
    }

    /// The layout with view `view` (an index of [`Layout::views`]) over the whole views
    /// area and the others hidden (empty rectangles); `None` leaves it as it is.
    pub fn maximize(mut self, view: Option<usize>) -> Self {
        let Some(k) = view.filter(|k| *k < 5) else {
            return self;
        };
        let left = self.mechanism.x - 4.0;
        let area = RectPx::new(
            left,
            0.0,
            self.full.w - left,
            self.reduced.y + self.reduced.h + 4.0,
        )
        .inset(4.0);
        for (i, r) in [
            &mut self.mechanism,
            &mut self.phase,
            &mut self.section3d,
            &mut self.multipliers,
            &mut self.reduced,
        ]
        .into_iter()
        .enumerate()
        {
            *r = if i == k { area } else { RectPx::default() };
        }
        self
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
    /// The views' legends.
    pub legends: bool,
    /// Which family the moving section S(τ) is drawn from.
    pub section_family: SectionKind,
    /// The 3-D view's axes on one scale (a plane orthogonal in the state metric then looks
    /// orthogonal), instead of each axis fitted to the cycle's range.
    pub equal_scales: bool,
    /// The constraint surface Z with γ± = Z ∩ Γ± and the impact's image of γ− (the walker's 3-D
    /// view).
    pub z_surface: bool,
}

/// The family of the moving Poincaré section S(τ) drawn at the time cursor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SectionKind {
    /// Orthogonal to the cycle's field f*(τ) (the lecture's "special Poincaré surfaces").
    #[default]
    Orthogonal,
    /// θ = q1 = θ*(τ): the generator constant on the section.
    ThetaConst,
}

impl SectionKind {
    /// Both, for the switch.
    pub const ALL: [SectionKind; 2] = [SectionKind::Orthogonal, SectionKind::ThetaConst];

    /// How the switch and the legend name it.
    pub fn label(self) -> &'static str {
        match self {
            SectionKind::Orthogonal => "S(τ) orthogonal to f*(τ)",
            SectionKind::ThetaConst => "S(τ): θ = q1 = θ*(τ)",
        }
    }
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
            legends: true,
            section_family: SectionKind::Orthogonal,
            equal_scales: false,
            z_surface: false,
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
    /// The state components each system shows on the 3-D view's x, y, z axes.
    pub axes: ViewAxes,
    /// Visible width of the mechanism view, m.
    pub mechanism_width_m: f32,
    /// What the bottom-right view shows instead of the system's default picture, by name
    /// ([`BASIN_PICTURE`], or one of the system's own, such as the walker's bifurcation
    /// diagram); one at a time.
    pub picture: Option<&'static str>,
    /// The box a 2-D view shows instead of its own, per view of [`Layout::views`] (the mouse's
    /// pan and zoom), while that view shows the same axes.
    pub zoom: [Option<ViewZoom>; 5],
}

/// A 2-D view's box set with the mouse.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViewZoom {
    /// The axes it was set on ([`super::axes::axes_key`]).
    pub key: u64,
    /// (x0, x1, y0, y1), data units.
    pub b: [f32; 4],
}

/// The bottom-right view's picture of the basin of the cycle (every system that computes one).
pub const BASIN_PICTURE: &str = "basin";

impl SceneOptions {
    /// Whether the bottom-right view shows `picture`.
    pub fn shows(&self, picture: &str) -> bool {
        self.picture == Some(picture)
    }
}

/// Most systems whose 3-D axes a session remembers.
const MAX_VIEW_AXES: usize = 8;

/// The state components each system shows on the 3-D view's x, y, z axes, by registry name:
/// a system not set yet shows its default.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ViewAxes {
    entries: [Option<(&'static str, [usize; 3])>; MAX_VIEW_AXES],
}

impl ViewAxes {
    /// The axes of `system` (`default` if not set).
    pub fn of(&self, system: &str, default: [usize; 3]) -> [usize; 3] {
        self.entries
            .iter()
            .flatten()
            .find(|(id, _)| *id == system)
            .map_or(default, |(_, a)| *a)
    }

    /// The axes of `system`, to change (set to `default` first if not set).
    pub fn of_mut(&mut self, system: &'static str, default: [usize; 3]) -> &mut [usize; 3] {
        let k = match self
            .entries
            .iter()
            .position(|e| e.is_some_and(|(id, _)| id == system))
        {
            Some(k) => k,
            None => {
                let free = self.entries.iter().position(Option::is_none);
                // More systems than slots: the last slot is shared (never in practice).
                let k = free.unwrap_or(MAX_VIEW_AXES - 1);
                self.entries[k] = None;
                k
            }
        };
        &mut self.entries[k].get_or_insert((system, default)).1
    }
}

impl Default for SceneOptions {
    fn default() -> Self {
        Self {
            layers: Layers::default(),
            camera: OrbitCamera::default(),
            axes: ViewAxes::default(),
            mechanism_width_m: 2.4,
            picture: None,
            zoom: [None; 5],
        }
    }
}

/// Orthographic map of the world box [x0, x1] × [y0, y1] to clip space.
pub fn ortho(x0: f32, x1: f32, y0: f32, y1: f32) -> Mat4 {
    glam::camera::rh::proj::directx::orthographic(x0, x1, y0, y1, -10.0, 10.0)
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

    /// Includes the (angle, rate) pairs of a combined phase portrait from state `x`.
    pub fn add_pairs(&mut self, x: &[f64], pairs: &[[usize; 2]]) {
        for &[a, b] in pairs {
            self.add(x[a], x[b]);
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

/// Normalization of the 3-D view: centre and per-axis scale that map the cycle's bounding box
/// onto [−1, 1]³. Works on states of any dimension.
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

    /// The same centre, one scale for all three axes (the largest range fills the cube).
    pub fn equalized(mut self) -> Self {
        let s = self.scale.iter().copied().fold(f64::INFINITY, f64::min);
        self.scale = [s; 3];
        self
    }

    /// A covector (plane normal) mapped into the cube: components divided by the scale.
    pub fn normal(&self, n: &[f64]) -> Vec3 {
        let c = |k: usize| (n[self.axes[k]] / self.scale[k]) as f32;
        Vec3::new(c(0), c(1), c(2))
    }
}

/// A world point (x, y) of the mechanism views as a vertex (z = 0).
pub fn v2(p: [f64; 2]) -> Vec3 {
    Vec3::new(p[0] as f32, p[1] as f32, 0.0)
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

    /// The legend of the portrait: the cycle's two pairs (named `names`), the live trajectory,
    /// the jump and the current state, as far as their layers are on.
    pub fn legend(&self, v: &mut ViewportDraw, names: [&str; 2], opts: &SceneOptions) {
        if opts.layers.cycle {
            v.legend(format!("cycle {}", names[0]), palette::CYCLE_Q1, Mark::Line);
            v.legend(format!("cycle {}", names[1]), palette::CYCLE_Q2, Mark::Line);
            v.legend("reset (jump)", palette::JUMP, Mark::Dashed);
        }
        if opts.layers.history {
            v.legend("live", palette::LIVE, Mark::Line);
        }
        v.legend("now", palette::CURRENT, Mark::Dot);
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

    /// The live trajectory, wide and translucent (drawn first, so the cycle stays visible over
    /// it); `get` gives a sample's state and whether a jump led to it.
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
                    v.line(Self::pt(a, p), Self::pt(b, p), 3.0, palette::LIVE_TRAIL);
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
            v.polyline(cycle.iter().map(|x| Self::pt(x, p)), 2.0, color);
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

/// An arrow from `a` along `d` (cube units) with a small head.
pub fn arrow(v: &mut ViewportDraw, a: Vec3, d: Vec3, width_px: f32, color: Rgba) {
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

/// The edges of the cube [−1, 1]³ and its three axes from the corner (−1, −1, −1), dark
/// grey (the planes and arrows own the colours); their names are labels
/// ([`cube_axes`]).
pub fn cube_frame(v: &mut ViewportDraw) {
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
    for k in 0..3 {
        let mut e = Vec3::ZERO;
        e[k] = 2.0;
        v.line(origin, origin + e, 2.0, super::axes::AXIS_3D);
        // Ticks at the quarter points.
        let mut side = Vec3::ZERO;
        side[(k + 1) % 3] = 0.04;
        for q in 1..4 {
            let p = origin + e * (q as f32 / 4.0);
            v.line(p - side, p + side, 1.5, super::axes::AXIS_3D);
        }
    }
}

/// The 3-D view's axes' labels: the components' names (`names` by state index) and the state
/// values at the cube's faces, from the normalization `map`.
pub fn cube_axes(v: &mut ViewportDraw, map: &CubeMap, names: &[&str]) {
    let name = |k: usize| names.get(map.axes[k]).copied().unwrap_or("?").to_string();
    let range = |k: usize| {
        let h = 1.0 / map.scale[k];
        [map.centre[k] - h, map.centre[k] + h]
    };
    v.axes3d = Some(Box::new(super::axes::Axes3d {
        names: [name(0), name(1), name(2)],
        ranges: [range(0), range(1), range(2)],
        legend: Vec::new(),
    }));
}

/// The 3-D view's legend: the cycle, the planes and the arrows whose layers are on.
pub fn section_legend(v: &mut ViewportDraw, opts: &SceneOptions) {
    let l = &opts.layers;
    if l.cycle {
        v.legend("cycle", palette::CYCLE_3D, Mark::Line);
    }
    if l.sections {
        v.legend("T Γ+ (after impact)", palette::PLANE_GAMMA_PLUS, Mark::Box);
        v.legend("T Γ− (before)", palette::PLANE_GAMMA_MINUS, Mark::Box);
    }
    if l.moving_section {
        v.legend(l.section_family.label(), palette::PLANE_MOVING, Mark::Box);
    }
    if l.arrows {
        v.legend("normal m+", palette::NORMAL, Mark::Line);
        v.legend("field f*(0)", palette::FIELD, Mark::Line);
    }
}

/// A plane through `p` (cube units) with normal `n`, half size `h`.
pub fn section_plane(v: &mut ViewportDraw, p: Vec3, n: Vec3, h: f32, color: Rgba) {
    let n = n.normalize_or_zero();
    if n == Vec3::ZERO {
        return;
    }
    let helper = if n.x.abs() < 0.8 { Vec3::X } else { Vec3::Y };
    let u = n.cross(helper).normalize();
    let w = n.cross(u);
    v.plane(p, u * h, w * h, color);
}

/// The complex plane with the unit circle (equal scales on both axes), scaled to show moduli
/// up to `rho` (at least 1), with its axes Re λ and Im λ; returns the viewport and the
/// half-height of its view (for marker sizes).
pub fn multiplier_plane(rect: &RectPx, ppp: f32, rho: f32) -> (ViewportDraw, f32) {
    let rho = if rho.is_finite() { rho } else { 1.0 };
    let half = 1.25 * rho.clamp(1.0, 50.0);
    let a = super::axes::plot_rect(rect, ppp).aspect();
    let (hx, hy) = if a >= 1.0 {
        (half * a, half)
    } else {
        (half, half / a)
    };
    let mut v = plot_view(
        rect,
        ppp,
        [-hx, hx, -hy, hy],
        AxisScale::linear("Re λ", -hx, hx),
        AxisScale::linear("Im λ", -hy, hy),
        palette::VIEW_BG,
    );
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

/// The live history in the 3-D view: green segments, grey ones where the history jumps (an
/// event between the two samples), none that leave the cube far behind (a diverging start).
pub fn history_3d<'a>(
    v: &mut ViewportDraw,
    map: &CubeMap,
    samples: impl IntoIterator<Item = (&'a [f64], bool)>,
) {
    let mut prev: Option<Vec3> = None;
    for (x, jumped) in samples {
        let p = map.point(x);
        if let Some(a) = prev {
            if jumped {
                v.line(a, p, 1.0, palette::JUMP);
            } else if a.abs().max_element() < 4.0 && p.abs().max_element() < 4.0 {
                v.line(a, p, 1.5, palette::LIVE);
            }
        }
        prev = Some(p);
    }
}

/// Bounds (x0, x1, y0, y1) of a basin view: the slice's offsets and half a cell around them.
pub fn basin_box(p: &crate::methods::basin::BasinPicture) -> [f32; 4] {
    let cols = p.cells.first().map_or(1, Vec::len).max(1);
    let rows = p.cells.len().max(1);
    let half = |r: [f64; 2], n: usize| 0.5 * (r[1] - r[0]).abs().max(1e-9) / (n.max(2) - 1) as f64;
    let (hx, hy) = (half(p.x_range, cols), half(p.y_range, rows));
    [
        (p.x_range[0] - hx) as f32,
        (p.x_range[1] + hx) as f32,
        (p.y_range[0] - hy) as f32,
        (p.y_range[1] + hy) as f32,
    ]
}

/// A basin picture: one quad per run of equal cells in a row, coloured by class
/// ([`palette::BASIN`]), the cycle's point as a black cross at the origin, the slice's axes
/// and a legend of the classes that occur.
pub fn basin_view(
    p: &crate::methods::basin::BasinPicture,
    rect: &RectPx,
    ppp: f32,
) -> ViewportDraw {
    let [x0, x1, y0, y1] = basin_box(p);
    let mut v = plot_view(
        rect,
        ppp,
        [x0, x1, y0, y1],
        AxisScale::linear(p.x_label.clone(), x0, x1),
        AxisScale::linear(p.y_label.clone(), y0, y1),
        palette::VIEW_BG,
    );
    let rows = p.cells.len();
    for (r, row) in p.cells.iter().enumerate() {
        let cols = row.len();
        let cw = (x1 - x0) / cols.max(1) as f32;
        let ch = (y1 - y0) / rows.max(1) as f32;
        let (ya, yb) = (y0 + r as f32 * ch, y0 + (r + 1) as f32 * ch);
        let mut c = 0;
        while c < cols {
            let class = row[c];
            let start = c;
            while c < cols && row[c] == class {
                c += 1;
            }
            let (xa, xb) = (x0 + start as f32 * cw, x0 + c as f32 * cw);
            let color = palette::BASIN[(class as usize).min(palette::BASIN.len() - 1)];
            v.quad(
                Vec3::new(xa, ya, 0.0),
                Vec3::new(xb, ya, 0.0),
                Vec3::new(xb, yb, 0.0),
                Vec3::new(xa, yb, 0.0),
                color,
            );
        }
    }
    for (k, name) in p.names.iter().enumerate() {
        if p.cells.iter().flatten().any(|&c| c as usize == k) {
            let color = palette::BASIN[k.min(palette::BASIN.len() - 1)];
            v.legend(name.clone(), color, Mark::Box);
        }
    }
    let (sx, sy) = (0.03 * (x1 - x0), 0.03 * (y1 - y0));
    let (tx, ty) = (p.target[0] as f32, p.target[1] as f32);
    v.line(
        Vec3::new(tx - sx, ty, 0.0),
        Vec3::new(tx + sx, ty, 0.0),
        3.0,
        palette::CURRENT,
    );
    v.line(
        Vec3::new(tx, ty - sy, 0.0),
        Vec3::new(tx, ty + sy, 0.0),
        3.0,
        palette::CURRENT,
    );
    v
}

/// The phase cursor of the 3-D view: a small cross at `p` (cube units).
pub fn cursor_cross(v: &mut ViewportDraw, p: Vec3) {
    let r = 0.04;
    v.line(p - Vec3::X * r, p + Vec3::X * r, 4.0, palette::CURRENT);
    v.line(p - Vec3::Y * r, p + Vec3::Y * r, 4.0, palette::CURRENT);
}
