//! Axes of the 2-D and 3-D views as plain data: where the plot area of a view lies inside its
//! rectangle (a margin for tick labels and axis names), the ticks of a range, the axis names
//! with their units and the legend. The scene builders fill them into the viewports
//! ([`super::draw::ViewportDraw::axes`]); the grid lines and the plot frame are GPU lines, the
//! text is painted by the app with egui ([`crate::figure::axes`]) where these data put it.
//!
//! No GPU types here: the tests use the same functions to know where a label must appear.

use glam::{Mat4, Vec3};

use super::draw::{RectPx, Rgba, ViewportDraw};
use super::scene::{ortho, palette};

/// Margins of a 2-D view's plot area inside its rectangle, points: room for the y tick labels
/// and the rotated y-axis name (left), the x tick labels and the x-axis name (bottom), the
/// view's title (top).
pub const MARGIN_PT: Margins = Margins {
    left: 54.0,
    right: 10.0,
    top: 22.0,
    bottom: 34.0,
};

/// Margins, points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// Left.
    pub left: f32,
    /// Right.
    pub right: f32,
    /// Top.
    pub top: f32,
    /// Bottom.
    pub bottom: f32,
}

/// Size of the tick labels, points.
pub const TICK_FONT_PT: f32 = 11.0;
/// Size of the axis names and legends, points.
pub const NAME_FONT_PT: f32 = 12.0;

/// One axis of a 2-D plot: its name with the unit, the range shown and how values are
/// printed.
#[derive(Clone, Debug, PartialEq)]
pub struct AxisScale {
    /// Name and unit, e.g. `q1 (rad)`.
    pub name: String,
    /// The range shown (data units; for a log axis, decades).
    pub range: [f64; 2],
    /// The values are log10 of the quantity: ticks at whole decades, printed as powers of ten.
    pub log10: bool,
}

impl AxisScale {
    /// A linear axis.
    pub fn linear(name: impl Into<String>, lo: f32, hi: f32) -> Self {
        Self {
            name: name.into(),
            range: [lo as f64, hi as f64],
            log10: false,
        }
    }

    /// An axis of log10 values.
    pub fn log10(name: impl Into<String>, lo: f32, hi: f32) -> Self {
        Self {
            log10: true,
            ..Self::linear(name, lo, hi)
        }
    }

    /// The ticks for an axis `length_px` long with about one label per `spacing_px`: their
    /// values and their labels.
    pub fn ticks(&self, length_px: f32, spacing_px: f32) -> Vec<(f64, String)> {
        let [lo, hi] = self.range;
        if !(lo.is_finite() && hi.is_finite() && hi > lo) {
            return Vec::new();
        }
        let n = ((length_px / spacing_px.max(1.0)).floor() as usize).clamp(2, 12);
        if self.log10 {
            // Whole decades, every k-th so that at most n are labelled.
            let (a, b) = (lo.ceil() as i64, hi.floor() as i64);
            let count = (b - a + 1).max(0) as usize;
            let every = count.div_ceil(n).max(1) as i64;
            return (a..=b)
                .filter(|d| d.rem_euclid(every) == 0)
                .map(|d| (d as f64, power_of_ten(d)))
                .collect();
        }
        // At least three labels where they still fit (a range of ±0.43 on a short axis would
        // otherwise get the one tick 0 at steps of 0.5).
        let (mut t, mut decimals) = ticks_with_decimals(lo, hi, n);
        for m in n + 1..=3 * n {
            if t.len() >= 3 {
                break;
            }
            let (u, d) = ticks_with_decimals(lo, hi, m);
            if length_px / (u.len().max(1) as f32) < 0.4 * spacing_px {
                break;
            }
            (t, decimals) = (u, d);
        }
        t.into_iter()
            .map(|v| (v, format_tick(v, decimals)))
            .collect()
    }
}

/// `10^d` as text: 1, 10, 0.1, 0.01, else `1e−3` (with a true minus sign).
fn power_of_ten(d: i64) -> String {
    match d {
        0 => "1".into(),
        1 => "10".into(),
        -1 => "0.1".into(),
        -2 => "0.01".into(),
        d if d < 0 => format!("1e−{}", -d),
        d => format!("1e{d}"),
    }
}

/// A tick value with `decimals` decimals and a true minus sign (U+2212).
pub fn format_tick(v: f64, decimals: usize) -> String {
    let s = format!("{:.*}", decimals, v);
    match s.strip_prefix('-') {
        // "-0.00" is zero.
        Some(rest) if rest.chars().all(|c| c == '0' || c == '.') => rest.to_string(),
        Some(rest) => format!("−{rest}"),
        None => s,
    }
}

/// Tick positions and the number of decimals that print them exactly.
pub fn ticks_with_decimals(lo: f64, hi: f64, n: usize) -> (Vec<f64>, usize) {
    let t = nice_ticks(lo, hi, n);
    let step = if t.len() > 1 {
        t[1] - t[0]
    } else {
        (hi - lo).abs().max(1e-12)
    };
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    (t, decimals.min(9))
}

/// At most `n` (about) ticks at 1, 2 or 5 × 10^k steps inside [lo, hi].
pub fn nice_ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let span = (hi - lo).abs().max(1e-12);
    let n = n.max(1);
    let raw = span / n as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= n as f64)
        .unwrap_or(10.0 * mag);
    let mut t = (lo / step).ceil() * step;
    let mut out = Vec::new();
    while t <= hi + 1e-9 * step && out.len() < 64 {
        out.push(if t.abs() < 1e-12 * step { 0.0 } else { t });
        t += step;
    }
    out
}

/// How a legend entry's swatch is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A line.
    Line,
    /// A dashed line.
    Dashed,
    /// A dot (markers, the current state).
    Dot,
    /// A filled box (planes, raster classes).
    Box,
}

/// One legend entry.
#[derive(Clone, Debug, PartialEq)]
pub struct LegendEntry {
    /// What it is.
    pub name: String,
    /// Its colour in the view.
    pub color: Rgba,
    /// Its swatch.
    pub mark: Mark,
}

/// The axes of a 2-D view: the x and y axes, their ticks and the legend.
#[derive(Clone, Debug, PartialEq)]
pub struct PlotAxes {
    /// Horizontal axis.
    pub x: AxisScale,
    /// Vertical axis.
    pub y: AxisScale,
    /// The x ticks (value, label) for the plot area's width: the grid lines and the labels.
    pub x_ticks: Vec<(f64, String)>,
    /// The y ticks.
    pub y_ticks: Vec<(f64, String)>,
    /// How many of the view's first lines are its grid, frame and tick marks.
    pub decor: usize,
    /// Legend entries, top to bottom.
    pub legend: Vec<LegendEntry>,
}

/// The axes of the 3-D view: each axis's name with its unit and the state values at the cube's
/// faces −1 and +1.
#[derive(Clone, Debug, PartialEq)]
pub struct Axes3d {
    /// Names of the x, y, z axes.
    pub names: [String; 3],
    /// The value at −1 and at +1 along each axis.
    pub ranges: [[f64; 2]; 3],
    /// Legend entries (the planes and arrows), top left below the title.
    pub legend: Vec<LegendEntry>,
}

/// Colour of the 3-D view's axes: dark grey, so that no axis looks like a plane or an arrow.
pub const AXIS_3D: Rgba = palette::rgb(70, 70, 70);
/// Colour of the grid lines at the ticks of a 2-D view.
pub const GRID: Rgba = palette::rgb(228, 228, 224);
/// Colour of a 2-D view's frame and tick marks.
pub const FRAME: Rgba = palette::rgb(120, 120, 120);

/// The plot area of a 2-D view whose rectangle is `outer`, at `ppp` px per point.
pub fn plot_rect(outer: &RectPx, ppp: f32) -> RectPx {
    // A hidden view (another one maximized) stays empty.
    if outer.w < 2.0 || outer.h < 2.0 {
        return RectPx::new(outer.x, outer.y, 0.0, 0.0);
    }
    let m = MARGIN_PT;
    let (l, r, t, b) = (m.left * ppp, m.right * ppp, m.top * ppp, m.bottom * ppp);
    RectPx::new(
        outer.x + l,
        outer.y + t,
        (outer.w - l - r).max(1.0),
        (outer.h - t - b).max(1.0),
    )
}

/// Spacing of the labelled ticks, points: x, y.
pub const TICK_SPACING_PT: [f32; 2] = [72.0, 36.0];

/// A 2-D view in `outer` showing the box `b` = (x0, x1, y0, y1) in its plot area, with the
/// background over all of `outer`, grid lines at the ticks, the frame and tick marks, and the
/// axes' data for the labels. Legend entries are added by [`ViewportDraw::legend`].
pub fn plot_view(
    outer: &RectPx,
    ppp: f32,
    b: [f32; 4],
    x: AxisScale,
    y: AxisScale,
    background: Rgba,
) -> ViewportDraw {
    let rect = plot_rect(outer, ppp);
    let mut v = ViewportDraw::new(rect, Mat4::IDENTITY, Some(background));
    v.frame = Some(*outer);
    v.axes = Some(Box::new(PlotAxes {
        x,
        y,
        x_ticks: Vec::new(),
        y_ticks: Vec::new(),
        legend: Vec::new(),
        decor: 0,
    }));
    set_box(&mut v, b, ppp);
    v
}

/// Shows the box `b` = (x0, x1, y0, y1) in the 2-D view `v`: its projection, its axes' ranges
/// and ticks, and its grid, frame and tick marks (the view's first lines, replaced); the
/// data drawn in it stay as they are (they are in data units). Nothing on a view without axes
/// or with an empty or non-finite box.
pub fn set_box(v: &mut ViewportDraw, b: [f32; 4], ppp: f32) {
    let [x0, x1, y0, y1] = b;
    let rect = v.rect;
    let Some(a) = v.axes.as_mut() else {
        return;
    };
    if !(b.iter().all(|c| c.is_finite()) && x1 > x0 && y1 > y0) {
        return;
    }
    v.view_proj = ortho(x0, x1, y0, y1);
    a.x.range = [x0 as f64, x1 as f64];
    a.y.range = [y0 as f64, y1 as f64];
    a.x_ticks = a.x.ticks(rect.w, TICK_SPACING_PT[0] * ppp);
    a.y_ticks = a.y.ticks(rect.h, TICK_SPACING_PT[1] * ppp);
    let mut d = ViewportDraw::default();
    let p = |a: f64, c: f64| Vec3::new(a as f32, c as f32, 0.0);
    let (x0d, x1d, y0d, y1d) = (x0 as f64, x1 as f64, y0 as f64, y1 as f64);
    // Tick marks 5 pt long inward, at the frame.
    let (tx, ty) = (
        5.0 * ppp / rect.h * (y1 - y0),
        5.0 * ppp / rect.w * (x1 - x0),
    );
    for &(t, _) in &a.x_ticks {
        d.line(p(t, y0d), p(t, y1d), 1.0, GRID);
        d.line(p(t, y0d), p(t, y0d + tx as f64), 1.0, FRAME);
    }
    for &(t, _) in &a.y_ticks {
        d.line(p(x0d, t), p(x1d, t), 1.0, GRID);
        d.line(p(x0d, t), p(x0d + ty as f64, t), 1.0, FRAME);
    }
    // The frame, inside the scissored area (a line on the boundary is half clipped).
    let (ex, ey) = (
        0.5 * ppp / rect.w * (x1 - x0),
        0.5 * ppp / rect.h * (y1 - y0),
    );
    let (lo, hi) = (
        Vec3::new(x0 + ex, y0 + ey, 0.0),
        Vec3::new(x1 - ex, y1 - ey, 0.0),
    );
    d.polyline(
        [
            lo,
            Vec3::new(hi.x, lo.y, 0.0),
            hi,
            Vec3::new(lo.x, hi.y, 0.0),
            lo,
        ],
        1.0,
        FRAME,
    );
    let old = a.decor.min(v.lines.len());
    a.decor = d.lines.len();
    v.lines.splice(0..old, d.lines);
}

/// A key of a 2-D view's axes (their names): a zoom set on a view applies while the view
/// shows the same axes (not after its picture or its system changed).
pub fn axes_key(a: &PlotAxes) -> u64 {
    // FNV-1a over the two names.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for byte in a.x.name.bytes().chain([0]).chain(a.y.name.bytes()) {
        h ^= u64::from(byte);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

impl ViewportDraw {
    /// Adds a legend entry to the view's axes (2-D) or to its 3-D axes; nothing on a view
    /// without axes.
    pub fn legend(&mut self, name: impl Into<String>, color: Rgba, mark: Mark) {
        let e = LegendEntry {
            name: name.into(),
            color,
            mark,
        };
        if let Some(a) = self.axes.as_mut() {
            a.legend.push(e);
        } else if let Some(a) = self.axes3d.as_mut() {
            a.legend.push(e);
        }
    }
}

/// Where the data point (x, y) of a 2-D view lands, px (the inverse of the view's box on its
/// plot area).
pub fn data_to_px(v: &ViewportDraw, x: f64, y: f64) -> Option<(f32, f32)> {
    let a = v.axes.as_ref()?;
    let ([x0, x1], [y0, y1]) = (a.x.range, a.y.range);
    let r = &v.rect;
    Some((
        r.x + ((x - x0) / (x1 - x0)) as f32 * r.w,
        r.y + (1.0 - ((y - y0) / (y1 - y0)) as f32) * r.h,
    ))
}

/// The data value (x, y) under the pixel (px, py) of a 2-D view.
pub fn px_to_data(v: &ViewportDraw, px: f32, py: f32) -> Option<(f64, f64)> {
    let a = v.axes.as_ref()?;
    let ([x0, x1], [y0, y1]) = (a.x.range, a.y.range);
    let r = &v.rect;
    let u = ((px - r.x) / r.w.max(1.0)) as f64;
    let w = 1.0 - ((py - r.y) / r.h.max(1.0)) as f64;
    Some((x0 + u * (x1 - x0), y0 + w * (y1 - y0)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_are_round_numbers_inside_the_range_with_true_minus_signs() {
        let a = AxisScale::linear("q1 (rad)", -0.37, 0.41);
        let t = a.ticks(400.0, 72.0);
        let labels: Vec<&str> = t.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(labels, ["−0.2", "0.0", "0.2", "0.4"]);
        for (v, _) in &t {
            assert!((-0.37..=0.41).contains(v));
        }
        let l = AxisScale::log10("|x − x*|", -6.3, 0.3);
        let t = l.ticks(300.0, 36.0);
        let labels: Vec<&str> = t.iter().map(|(_, s)| s.as_str()).collect();
        assert_eq!(labels, ["1e−6", "1e−5", "1e−4", "1e−3", "0.01", "0.1", "1"]);
        // A short axis labels every other decade.
        let t = l.ticks(100.0, 36.0);
        assert!(t.len() <= 3 && t.len() >= 2, "{t:?}");
        assert!(
            AxisScale::linear("x", 1.0, 1.0)
                .ticks(300.0, 30.0)
                .is_empty()
        );
    }

    #[test]
    fn a_new_box_replaces_the_grid_and_keeps_the_data() {
        let outer = RectPx::new(0.0, 0.0, 500.0, 400.0);
        let mut v = plot_view(
            &outer,
            1.0,
            [0.0, 10.0, 0.0, 5.0],
            AxisScale::linear("x", 0.0, 10.0),
            AxisScale::linear("y", 0.0, 5.0),
            palette::VIEW_BG,
        );
        let decor = v.axes.as_ref().unwrap().decor;
        assert_eq!(decor, v.lines.len());
        v.line(
            Vec3::new(1.0, 1.0, 0.0),
            Vec3::new(2.0, 2.0, 0.0),
            3.0,
            palette::LIVE,
        );
        set_box(&mut v, [1.0, 2.0, 1.0, 2.0], 1.0);
        let a = v.axes.as_ref().unwrap();
        assert_eq!((a.x.range, a.y.range), ([1.0, 2.0], [1.0, 2.0]));
        assert!(a.x_ticks.iter().all(|(t, _)| (1.0..=2.0).contains(t)));
        assert_eq!(
            v.lines.len(),
            a.decor + 1,
            "one data line after the new grid"
        );
        assert_eq!(v.lines.last().unwrap().color, palette::LIVE);
        // The data line now spans the plot area's diagonal.
        let (x, y) = data_to_px(&v, 2.0, 2.0).unwrap();
        let q = super::super::draw::project_to_px(&v, Vec3::new(2.0, 2.0, 0.0)).unwrap();
        assert!((q.0 - x).abs() < 1e-3 && (q.1 - y).abs() < 1e-3);
        assert_eq!((x, y), (v.rect.x + v.rect.w, v.rect.y));
        // An empty box is refused.
        set_box(&mut v, [3.0, 3.0, 0.0, 1.0], 1.0);
        assert_eq!(v.axes.as_ref().unwrap().x.range, [1.0, 2.0]);
    }

    #[test]
    fn the_plot_area_maps_data_to_pixels_and_back() {
        let outer = RectPx::new(100.0, 50.0, 400.0, 300.0);
        let v = plot_view(
            &outer,
            1.0,
            [-1.0, 3.0, -2.0, 2.0],
            AxisScale::linear("x", -1.0, 3.0),
            AxisScale::linear("y", -2.0, 2.0),
            palette::VIEW_BG,
        );
        let r = v.rect;
        assert_eq!(r, plot_rect(&outer, 1.0));
        assert_eq!(v.frame, Some(outer));
        let (px, py) = data_to_px(&v, -1.0, 2.0).unwrap();
        assert_eq!((px, py), (r.x, r.y));
        let (x, y) = px_to_data(&v, r.x + 0.5 * r.w, r.y + 0.25 * r.h).unwrap();
        assert!((x - 1.0).abs() < 1e-6 && (y - 1.0).abs() < 1e-6);
        // The projection of the viewport agrees with the axes' map.
        let q = super::super::draw::project_to_px(&v, Vec3::new(2.0, -1.0, 0.0)).unwrap();
        let (qx, qy) = data_to_px(&v, 2.0, -1.0).unwrap();
        assert!((q.0 - qx).abs() < 1e-3 && (q.1 - qy).abs() < 1e-3);
    }
}
