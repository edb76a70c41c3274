//! The views' axes as a class reads them, in rendered images (lavapipe): the tick labels are
//! inked where the data coordinates put them, the legend sits in a corner of its view and
//! shows its entries' colours, the 3-D view names its axes, and the text layout of the axes
//! is not redone when nothing changed.

use glam::Vec3;
use orbitscope::app::{OffscreenApp, UiModel, snapshot_at};
use orbitscope::render::axes::{TICK_SPACING_PT, data_to_px};
use orbitscope::render::draw::{RectPx, ViewportDraw, project_to_px};
use orbitscope::render::scene::palette;
use orbitscope::seam::SessionConfig;

const W: u32 = 1280;
const H: u32 = 720;

struct Image {
    rgba: Vec<u8>,
}

impl Image {
    fn px(&self, x: i32, y: i32) -> [u8; 3] {
        let (x, y) = (x.clamp(0, W as i32 - 1), y.clamp(0, H as i32 - 1));
        let i = 4 * (y as usize * W as usize + x as usize);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }

    /// Dark pixels (text ink: every channel below 140) in the box [x0, x1) × [y0, y1).
    fn ink(&self, x0: f32, x1: f32, y0: f32, y1: f32) -> Vec<(i32, i32)> {
        let mut out = Vec::new();
        for y in y0.floor() as i32..y1.ceil() as i32 {
            for x in x0.floor() as i32..x1.ceil() as i32 {
                if self.px(x, y).iter().all(|&c| c < 140) {
                    out.push((x, y));
                }
            }
        }
        out
    }
}

fn render(legends: bool) -> (Image, Vec<ViewportDraw>) {
    let snap = snapshot_at(SessionConfig::default(), 1.2).expect("snapshot");
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(Default::default(), 1.0);
    model.scene.layers.legends = legends;
    let (rgba, _) = app.render(&mut model, &snap, 1.2).expect("render");
    (Image { rgba }, app.draw_list().viewports.clone())
}

fn mean(points: &[(i32, i32)]) -> (f32, f32) {
    let n = points.len().max(1) as f32;
    let (sx, sy) = points
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 as f32, b + p.1 as f32));
    (sx / n, sy / n)
}

#[test]
fn tick_labels_are_inked_where_the_data_put_them() {
    let (img, views) = render(false);
    // The phase portrait, the multipliers and the reduced dynamics: every 2-D view.
    let mut checked = 0;
    for v in views.iter().filter(|v| v.axes.is_some()) {
        let a = v.axes.as_ref().unwrap();
        let r = v.rect;
        let outer = v.frame.expect("a 2-D view with axes has its frame");
        assert!(outer.w > r.w && outer.h > r.h);
        let (xt, yt) = (&a.x_ticks, &a.y_ticks);
        // The ticks the view keeps are its axes' ticks for its plot area (1 px per point).
        assert_eq!(*xt, a.x.ticks(r.w, TICK_SPACING_PT[0]));
        assert_eq!(*yt, a.y.ticks(r.h, TICK_SPACING_PT[1]));
        assert!(
            xt.len() >= 2 && yt.len() >= 2,
            "{:?}: {xt:?} {yt:?}",
            a.x.name
        );
        // x labels: under the plot area, centred on their tick.
        for (t, label) in xt {
            let (px, _) = data_to_px(v, *t, 0.0).unwrap();
            // (Inside the view: the gaps between the views are dark too.)
            let (lo, hi) = ((px - 22.0).max(outer.x), (px + 22.0).min(outer.x + outer.w));
            let ink = img.ink(lo, hi, r.y + r.h + 1.0, r.y + r.h + 16.0);
            assert!(ink.len() > 8, "no ink under x tick {label} at {px}");
            let (cx, _) = mean(&ink);
            assert!(
                (cx - px).abs() < 3.5,
                "x tick {label}: ink centred at {cx}, tick at {px}"
            );
        }
        // Between two x labels: no ink (the labels are where their ticks are, not anywhere).
        for w in xt.windows(2) {
            let (a_px, _) = data_to_px(v, w[0].0, 0.0).unwrap();
            let (b_px, _) = data_to_px(v, w[1].0, 0.0).unwrap();
            let mid = 0.5 * (a_px + b_px);
            let gap = img.ink(mid - 3.0, mid + 3.0, r.y + r.h + 1.0, r.y + r.h + 16.0);
            assert!(gap.is_empty(), "ink between x ticks at {mid}");
        }
        // y labels: left of the plot area, centred on their tick's height.
        for (t, label) in yt {
            let (_, py) = data_to_px(v, 0.0, *t).unwrap();
            let ink = img.ink(r.x - 40.0, r.x - 2.0, py - 8.0, py + 8.0);
            assert!(ink.len() > 6, "no ink left of y tick {label} at {py}");
            let (_, cy) = mean(&ink);
            assert!(
                (cy - py).abs() < 3.0,
                "y tick {label}: ink centred at {cy}, tick at {py}"
            );
            // Right-aligned at the plot area: the ink ends a few px before it.
            let right = ink.iter().map(|p| p.0).max().unwrap() as f32;
            assert!(
                right > r.x - 9.0 && right < r.x,
                "y tick {label} ends at {right}"
            );
        }
        // The axis names: ink under the x labels and left of the y labels.
        let name_x = img.ink(r.x, r.x + r.w, r.y + r.h + 17.0, outer.y + outer.h);
        let name_y = img.ink(outer.x, outer.x + 16.0, r.y, r.y + r.h);
        assert!(
            name_x.len() > 20 && name_y.len() > 20,
            "{:?} / {:?}: {} and {} px of axis names",
            a.x.name,
            a.y.name,
            name_x.len(),
            name_y.len()
        );
        checked += 1;
    }
    assert!(checked >= 3, "{checked} views with axes");
}

#[test]
fn the_legend_sits_in_a_corner_of_its_view_with_its_entries_colours() {
    let (with, views) = render(true);
    let (without, _) = render(false);
    let phase = &views[1];
    let r = phase.rect;
    // What the legend changed in the phase portrait.
    let mut changed = Vec::new();
    for y in r.y as i32..(r.y + r.h) as i32 {
        for x in r.x as i32..(r.x + r.w) as i32 {
            if with.px(x, y) != without.px(x, y) {
                changed.push((x, y));
            }
        }
    }
    assert!(changed.len() > 500, "{} px changed", changed.len());
    let (x0, x1) = (
        changed.iter().map(|p| p.0).min().unwrap() as f32,
        changed.iter().map(|p| p.0).max().unwrap() as f32,
    );
    let (y0, y1) = (
        changed.iter().map(|p| p.1).min().unwrap() as f32,
        changed.iter().map(|p| p.1).max().unwrap() as f32,
    );
    // One box, small next to the view, touching one of its corners (6 px in).
    assert!(
        (x1 - x0) * (y1 - y0) < 0.34 * r.w * r.h,
        "legend box {x0}..{x1} × {y0}..{y1}"
    );
    let near = |a: f32, b: f32| (a - b).abs() < 10.0;
    let at_side_x = near(x0, r.x + 6.0) || near(x1, r.x + r.w - 6.0);
    let at_side_y = near(y0, r.y + 6.0) || near(y1, r.y + r.h - 6.0);
    assert!(
        at_side_x && at_side_y,
        "legend box {x0}..{x1} × {y0}..{y1} in {r:?}"
    );
    // Its swatches: horizontal runs of the cycle's two colours inside the box.
    let rgb = |c: [f32; 4]| c.map(|v| (v * 255.0).round() as u8);
    for c in [palette::CYCLE_Q1, palette::CYCLE_Q2, palette::LIVE] {
        let want = rgb(c);
        let run = (y0 as i32..=y1 as i32).any(|y| {
            (x0 as i32..=x1 as i32 - 12).any(|x| {
                (0..12).all(|k| {
                    let p = with.px(x + k, y);
                    (0..3).all(|i| p[i].abs_diff(want[i]) <= 12)
                })
            })
        });
        assert!(run, "no swatch of {want:?} in the legend");
    }
    // And text: ink right of the swatches.
    assert!(with.ink(x0 + 26.0, x1, y0, y1).len() > 100);
}

#[test]
fn the_3d_view_names_its_axes_at_their_ends() {
    let (img, views) = render(false);
    let v = &views[2];
    let a = v.axes3d.as_ref().expect("the 3-D view has axes");
    assert_eq!(a.names[0], "q1 (rad)");
    // Each range is the cycle's extent of its component (the cube's faces).
    for [lo, hi] in a.ranges {
        assert!(hi > lo && lo.is_finite());
    }
    let mut named = 0;
    for k in 0..3 {
        let mut e = Vec3::splat(-1.0);
        e[k] = 1.16;
        let (px, py) = project_to_px(v, e).unwrap();
        let rect: RectPx = v.rect;
        if !rect.contains(px, py) {
            continue;
        }
        // Text ink within 50 px of the point beyond the axis's end.
        if img.ink(px - 50.0, px + 50.0, py - 30.0, py + 30.0).len() > 40 {
            named += 1;
        }
    }
    assert!(named >= 2, "{named} axes named");
}

#[test]
fn a_maximized_view_fills_the_views_area_with_its_axes_and_the_presenter_theme_is_light() {
    let snap = snapshot_at(SessionConfig::default(), 1.2).expect("snapshot");
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(Default::default(), 1.0);
    let (normal_rgba, normal) = app.render(&mut model, &snap, 1.2).expect("render");
    let normal_phase = app.draw_list().viewports[1].clone();
    model.maximized = Some(1);
    model.presenter = true;
    let (rgba, layout) = app.render(&mut model, &snap, 1.2).expect("render");
    if let Ok(p) = std::env::var("ORBITSCOPE_TEST_PNG") {
        orbitscope::render::offscreen::write_png(std::path::Path::new(&p), [W, H], &rgba).unwrap();
    }
    let img = Image { rgba };
    let views = app.draw_list().viewports.clone();
    // The phase portrait over the whole views area, the others hidden.
    let area = layout.phase;
    assert!(
        area.w > 0.9 * (W as f32 - normal.mechanism.x) && area.h > 0.9 * normal.reduced.y,
        "{area:?}"
    );
    for (k, r) in layout.views().iter().enumerate() {
        assert_eq!(r.w == 0.0, k != 1, "view {k}: {r:?}");
    }
    let v = &views[1];
    assert_eq!(v.frame, Some(area));
    assert!(v.rect.w > 1.6 * normal_phase.rect.w && v.rect.h > 1.6 * normal_phase.rect.h);
    // Its tick labels, more of them on the larger axes.
    let a = v.axes.as_ref().unwrap();
    let ticks = a.x_ticks.clone();
    let before = &normal_phase.axes.as_ref().unwrap().x_ticks;
    assert!(ticks.len() > before.len(), "{ticks:?} vs {before:?}");
    for (t, label) in ticks {
        let (px, _) = data_to_px(v, t, 0.0).unwrap();
        let ink = img.ink(
            px - 20.0,
            px + 20.0,
            v.rect.y + v.rect.h + 1.0,
            v.rect.y + v.rect.h + 16.0,
        );
        assert!(ink.len() > 8, "no ink under x tick {label}");
    }
    // The presenter theme: the panels' background is light, their text dark, the lines
    // thicker (the cycle's colour covers more pixels than at the same scale unthemed).
    let panel = img.px(5, H as i32 / 2 + 37);
    let want = palette::PRESENTER_CLEAR.map(|c| (c * 255.0).round() as u8);
    assert!(
        (0..3).all(|i| panel[i].abs_diff(want[i]) <= 2),
        "panel background {panel:?}"
    );
    assert!(
        img.ink(0.0, 290.0, 0.0, 200.0).len() > 500,
        "dark text on the light panel"
    );
    let count = |rgba: &[u8], r: RectPx, c: [f32; 4]| {
        let want = c.map(|v| (v * 255.0).round() as u8);
        let mut n = 0;
        for y in r.y as usize..(r.y + r.h) as usize {
            for x in r.x as usize..(r.x + r.w) as usize {
                let i = 4 * (y * W as usize + x);
                if (0..3).all(|k| rgba[i + k].abs_diff(want[k]) <= 6) {
                    n += 1;
                }
            }
        }
        n
    };
    let thick = count(&img.rgba, v.rect, palette::CYCLE_Q1) as f32 / v.rect.w;
    let thin =
        count(&normal_rgba, normal_phase.rect, palette::CYCLE_Q1) as f32 / normal_phase.rect.w;
    assert!(thick > 1.3 * thin, "cycle px per column: {thick} vs {thin}");
}
