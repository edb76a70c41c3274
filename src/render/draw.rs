//! Plain draw data: viewports and the primitives drawn in them. The scene builder fills a
//! [`DrawList`]; each render pass uploads its own kind of primitive. No GPU types here.

use glam::{Mat4, Vec3};

/// A colour, linear RGBA in 0..1 written to the target as is (the targets are non-sRGB, like
/// egui's, so a colour here is the byte value / 255 in the PNG).
pub type Rgba = [f32; 4];

/// An instanced thick line segment; its width is in pixels whatever the projection.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LineInstance {
    /// Start, world units of the viewport.
    pub a: [f32; 3],
    /// Width, px.
    pub width_px: f32,
    /// End.
    pub b: [f32; 3],
    /// Padding (keeps the layout 16-byte aligned).
    pub _pad: f32,
    /// Colour.
    pub color: Rgba,
}

/// A vertex of a filled triangle.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ShapeVertex {
    /// Position, world units of the viewport.
    pub pos: [f32; 3],
    /// Colour.
    pub color: Rgba,
}

/// A vertex of a translucent plane (two triangles per plane); `uv` ∈ [−1, 1]² across the plane
/// draws its rim and grid.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct PlaneVertex {
    /// Position, world units of the viewport.
    pub pos: [f32; 3],
    /// Colour (alpha = opacity of the fill).
    pub color: Rgba,
    /// Plane coordinates.
    pub uv: [f32; 2],
}

/// A rectangle of the target, px, origin top left.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RectPx {
    /// Left.
    pub x: f32,
    /// Top.
    pub y: f32,
    /// Width.
    pub w: f32,
    /// Height.
    pub h: f32,
}

impl RectPx {
    /// A rectangle.
    pub const fn new(x: f32, y: f32, w: f32, h: f32) -> Self {
        Self { x, y, w, h }
    }

    /// Width / height.
    pub fn aspect(&self) -> f32 {
        if self.h > 0.0 { self.w / self.h } else { 1.0 }
    }

    /// Shrunk by `m` px on every side.
    pub fn inset(&self, m: f32) -> Self {
        Self::new(
            self.x + m,
            self.y + m,
            (self.w - 2.0 * m).max(1.0),
            (self.h - 2.0 * m).max(1.0),
        )
    }

    /// True when (x, y) lies inside.
    pub fn contains(&self, x: f32, y: f32) -> bool {
        x >= self.x && x < self.x + self.w && y >= self.y && y < self.y + self.h
    }

    /// The same place as `other`: top-left corners within a pixel (a view's rectangle and
    /// the one its viewport or its title was drawn for).
    pub fn same_place(&self, other: &RectPx) -> bool {
        (self.x - other.x).abs() < 1.0 && (self.y - other.y).abs() < 1.0
    }
}

/// Everything drawn in one viewport.
#[derive(Clone, Debug, Default)]
pub struct ViewportDraw {
    /// Where on the target.
    pub rect: RectPx,
    /// World → clip of this viewport.
    pub view_proj: Mat4,
    /// Background fill.
    pub background: Option<Rgba>,
    /// Filled triangles (3 vertices each), drawn first, in order.
    pub shapes: Vec<ShapeVertex>,
    /// Line segments, drawn over the shapes.
    pub lines: Vec<LineInstance>,
    /// Translucent planes (6 vertices each), blended over the lines.
    pub planes: Vec<PlaneVertex>,
    /// The view's whole rectangle when `rect` is its plot area inside it (a 2-D view with
    /// axes): the background fills it, the margin holds the axes' labels.
    pub frame: Option<RectPx>,
    /// The axes of a 2-D view (their labels are painted by the app).
    pub axes: Option<Box<super::axes::PlotAxes>>,
    /// The axes of a 3-D view.
    pub axes3d: Option<Box<super::axes::Axes3d>>,
}

impl ViewportDraw {
    /// An empty viewport.
    pub fn new(rect: RectPx, view_proj: Mat4, background: Option<Rgba>) -> Self {
        Self {
            rect,
            view_proj,
            background,
            ..Default::default()
        }
    }

    /// Adds a segment.
    pub fn line(&mut self, a: Vec3, b: Vec3, width_px: f32, color: Rgba) {
        self.lines.push(LineInstance {
            a: a.into(),
            width_px,
            b: b.into(),
            _pad: 0.0,
            color,
        });
    }

    /// Adds a polyline.
    pub fn polyline(&mut self, pts: impl IntoIterator<Item = Vec3>, width_px: f32, color: Rgba) {
        let mut prev: Option<Vec3> = None;
        for p in pts {
            if let Some(q) = prev {
                self.line(q, p, width_px, color);
            }
            prev = Some(p);
        }
    }

    /// Adds a dashed segment (dash and gap of `dash` world units).
    pub fn dashed(&mut self, a: Vec3, b: Vec3, dash: f32, width_px: f32, color: Rgba) {
        let len = (b - a).length();
        if len <= 0.0 || dash <= 0.0 {
            return;
        }
        let n = ((len / dash).ceil() as usize).min(400);
        for k in (0..n).step_by(2) {
            let t0 = k as f32 / n as f32;
            let t1 = ((k + 1) as f32 / n as f32).min(1.0);
            self.line(a.lerp(b, t0), a.lerp(b, t1), width_px, color);
        }
    }

    /// A dashed polyline whose dashes run on across its vertices (dash and gap `dash` long,
    /// world units): a line of many short segments is dashed like one of a few long ones.
    pub fn dashed_polyline(
        &mut self,
        points: impl IntoIterator<Item = Vec3>,
        dash: f32,
        width_px: f32,
        color: Rgba,
    ) {
        if dash <= 0.0 {
            return;
        }
        // Distance left in the current dash or gap, and whether it is a dash.
        let (mut left, mut on) = (dash, true);
        let mut prev: Option<Vec3> = None;
        let mut drawn = 0usize;
        for p in points {
            let Some(mut a) = prev.replace(p) else {
                continue;
            };
            let mut len = (p - a).length();
            while len > 0.0 && drawn < 100_000 {
                let step = left.min(len);
                let b = a.lerp(p, step / len);
                if on {
                    self.line(a, b, width_px, color);
                    drawn += 1;
                }
                left -= step;
                len -= step;
                a = b;
                if left <= 0.0 {
                    on = !on;
                    left = dash;
                }
            }
        }
    }

    /// Adds a filled triangle.
    pub fn triangle(&mut self, a: Vec3, b: Vec3, c: Vec3, color: Rgba) {
        for p in [a, b, c] {
            self.shapes.push(ShapeVertex {
                pos: p.into(),
                color,
            });
        }
    }

    /// Adds a filled quad (a, b, c, d in order around it).
    pub fn quad(&mut self, a: Vec3, b: Vec3, c: Vec3, d: Vec3, color: Rgba) {
        self.triangle(a, b, c, color);
        self.triangle(a, c, d, color);
    }

    /// Adds a thick segment as a filled quad of world width `width`.
    pub fn bar(&mut self, a: Vec3, b: Vec3, width: f32, color: Rgba) {
        let d = (b - a).normalize_or_zero();
        let n = Vec3::new(-d.y, d.x, 0.0) * (0.5 * width);
        self.quad(a + n, b + n, b - n, a - n, color);
    }

    /// Adds a filled disc in the xy plane (world radius).
    pub fn disc(&mut self, centre: Vec3, radius: f32, color: Rgba) {
        const N: usize = 40;
        for k in 0..N {
            let a0 = k as f32 / N as f32 * std::f32::consts::TAU;
            let a1 = (k + 1) as f32 / N as f32 * std::f32::consts::TAU;
            self.triangle(
                centre,
                centre + Vec3::new(a0.cos(), a0.sin(), 0.0) * radius,
                centre + Vec3::new(a1.cos(), a1.sin(), 0.0) * radius,
                color,
            );
        }
    }

    /// A piece of a translucent surface: the quad `p` (in order round it) with its plane
    /// coordinates `uv` (grid lines at multiples of 0.5, a rim at ±1).
    pub fn surface_quad(&mut self, p: [Vec3; 4], uv: [[f32; 2]; 4], color: Rgba) {
        let corner = |k: usize| PlaneVertex {
            pos: p[k].into(),
            color,
            uv: uv[k],
        };
        let (a, b, c, d) = (corner(0), corner(1), corner(2), corner(3));
        self.planes.extend_from_slice(&[a, b, c, a, c, d]);
    }

    /// Adds a translucent plane through `centre` spanned by `u` and `v` (half extents).
    pub fn plane(&mut self, centre: Vec3, u: Vec3, v: Vec3, color: Rgba) {
        let corner = |su: f32, sv: f32| PlaneVertex {
            pos: (centre + u * su + v * sv).into(),
            color,
            uv: [su, sv],
        };
        let (a, b, c, d) = (
            corner(-1.0, -1.0),
            corner(1.0, -1.0),
            corner(1.0, 1.0),
            corner(-1.0, 1.0),
        );
        self.planes.extend_from_slice(&[a, b, c, a, c, d]);
    }
}

/// One frame's scene: the viewports in drawing order.
#[derive(Clone, Debug, Default)]
pub struct DrawList {
    /// Viewports.
    pub viewports: Vec<ViewportDraw>,
    /// Clear colour of the whole target.
    pub clear: Rgba,
    /// The views' titles as the app painted them (each view's rectangle and its text), for
    /// the vector figures.
    pub titles: Vec<(RectPx, String)>,
    /// The views' opaque legend boxes as the app painted them over the views, px (none where
    /// they are see-through: the standard render profile).
    pub legends: Vec<RectPx>,
}

impl DrawList {
    /// The viewport drawn for the view whose whole rectangle is `r` (its frame, or its
    /// rectangle when it has no margin), if any.
    pub fn viewport_at(&self, r: &RectPx) -> Option<&ViewportDraw> {
        self.viewports
            .iter()
            .find(|v| v.frame.unwrap_or(v.rect).same_place(r))
    }

    /// The title painted in the view whose whole rectangle is `r`, if any.
    pub fn title_of(&self, r: &RectPx) -> Option<&str> {
        self.titles
            .iter()
            .find(|(t, _)| t.same_place(r))
            .map(|(_, s)| s.as_str())
    }

    /// Total counts (viewports, triangles, line segments, planes), for benchmarks and tests.
    pub fn counts(&self) -> (usize, usize, usize, usize) {
        let (mut t, mut l, mut p) = (0, 0, 0);
        for v in &self.viewports {
            t += v.shapes.len() / 3;
            l += v.lines.len();
            p += v.planes.len() / 6;
        }
        (self.viewports.len(), t, l, p)
    }
}

/// Where world point `p` of a viewport lands on the target, px (None behind the camera).
pub fn project_to_px(view: &ViewportDraw, p: Vec3) -> Option<(f32, f32)> {
    let c = view.view_proj * p.extend(1.0);
    if c.w <= 1e-6 {
        return None;
    }
    let (x, y) = (c.x / c.w, c.y / c.w);
    Some((
        view.rect.x + 0.5 * (x + 1.0) * view.rect.w,
        view.rect.y + 0.5 * (1.0 - y) * view.rect.h,
    ))
}
