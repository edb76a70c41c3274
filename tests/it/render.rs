//! Offscreen rendering on the machine's adapter (lavapipe in CI): the pixels of a screenshot
//! are checked against where the kinematics and the scene geometry put things.

use std::process::Command;

use glam::Vec3;
use orbitscope::app::{OffscreenApp, UiModel, snapshot_at};
use orbitscope::render::draw::{Rgba, ViewportDraw, project_to_px};
use orbitscope::render::scene::palette;
use orbitscope::seam::SessionConfig;
use orbitscope::systems::SnapshotFrames;

const W: u32 = 1280;
const H: u32 = 720;

struct Image {
    rgba: Vec<u8>,
    w: u32,
    h: u32,
}

impl Image {
    fn px(&self, x: f32, y: f32) -> [u8; 3] {
        let (x, y) = (x.round() as i64, y.round() as i64);
        assert!(
            x >= 0 && y >= 0 && x < self.w as i64 && y < self.h as i64,
            "({x}, {y}) off image"
        );
        let i = 4 * (y as usize * self.w as usize + x as usize);
        [self.rgba[i], self.rgba[i + 1], self.rgba[i + 2]]
    }

    /// Pixels of `color` (±tol per channel) inside the rectangle.
    fn count(&self, r: &orbitscope::render::draw::RectPx, color: [u8; 3], tol: u8) -> usize {
        let mut n = 0;
        for y in r.y as u32..(r.y + r.h) as u32 {
            for x in r.x as u32..(r.x + r.w) as u32 {
                if close(self.px(x as f32, y as f32), color, tol) {
                    n += 1;
                }
            }
        }
        n
    }
}

/// The θ̇ at the vertical middle of a 2-D viewport.
fn red_mid(v: &ViewportDraw) -> f32 {
    let inv = v.view_proj.inverse();
    (inv * glam::Vec4::new(0.0, 0.0, 0.0, 1.0)).y
}

fn u8s(c: Rgba) -> [u8; 3] {
    [
        (c[0] * 255.0).round() as u8,
        (c[1] * 255.0).round() as u8,
        (c[2] * 255.0).round() as u8,
    ]
}

fn close(a: [u8; 3], b: [u8; 3], tol: u8) -> bool {
    a.iter().zip(b).all(|(x, y)| x.abs_diff(y) <= tol)
}

fn blend(top: Rgba, below: Rgba) -> [u8; 3] {
    u8s(palette::over(top, below))
}

fn render(time_s: f64) -> (Image, orbitscope::seam::Snapshot, Vec<ViewportDraw>) {
    let snap = snapshot_at(SessionConfig::default(), time_s).expect("snapshot");
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(Default::default(), 1.0);
    // The legends (in the corner of each view where they hide the least) are tested in
    // tests/it/axes.rs; here every curve is checked where it lies.
    model.scene.layers.legends = false;
    let (rgba, _layout) = app.render(&mut model, &snap, time_s).expect("render");
    let views = app.draw_list().viewports.clone();
    (Image { rgba, w: W, h: H }, snap, views)
}

#[test]
fn legs_and_hip_are_where_the_kinematics_put_them() {
    let (img, snap, views) = render(1.2);
    let mech = &views[0];
    let p = snap.walker().pose;
    let at = |a: [f64; 2], b: [f64; 2], t: f64| {
        Vec3::new(
            (a[0] + t * (b[0] - a[0])) as f32,
            (a[1] + t * (b[1] - a[1])) as f32,
            0.0,
        )
    };
    // A quarter of the way up the stance leg (between the foot and the leg mass).
    let (x, y) = project_to_px(mech, at(p.stance_foot, p.hip, 0.25)).unwrap();
    assert!(mech.rect.contains(x, y));
    assert_eq!(
        img.px(x, y),
        u8s(palette::STANCE_LEG),
        "stance leg at ({x}, {y})"
    );
    // Three quarters of the way down the swing leg.
    let (x, y) = project_to_px(mech, at(p.hip, p.swing_foot, 0.8)).unwrap();
    assert_eq!(
        img.px(x, y),
        u8s(palette::SWING_LEG),
        "swing leg at ({x}, {y})"
    );
    let (x, y) = project_to_px(mech, at(p.hip, p.hip, 0.0)).unwrap();
    assert_eq!(img.px(x, y), u8s(palette::HIP), "hip at ({x}, {y})");
    // Sky above the hip, ground well below the stance foot.
    let (x, y) = project_to_px(mech, at(p.hip, p.hip, 0.0) + Vec3::new(0.0, 0.3, 0.0)).unwrap();
    assert_eq!(img.px(x, y), u8s(palette::SKY));
    let (x, y) = project_to_px(
        mech,
        at(p.stance_foot, p.stance_foot, 0.0) - Vec3::new(0.0, 0.1, 0.0),
    )
    .unwrap();
    assert_eq!(img.px(x, y), u8s(palette::GROUND));
    // The legs' colours appear nowhere else on the image's scene part but in this view.
    let right = orbitscope::render::draw::RectPx::new(
        views[2].rect.x,
        0.0,
        W as f32 - views[2].rect.x,
        H as f32 - 30.0,
    );
    assert_eq!(img.count(&right, u8s(palette::STANCE_LEG), 0), 0);
}

#[test]
fn phase_portrait_draws_the_cycle_and_the_live_state() {
    let (img, snap, views) = render(1.2);
    let phase = &views[1];
    let g = snap.walker().gait.as_ref().expect("gait");
    let q1 = img.count(&phase.rect, u8s(palette::CYCLE_Q1), 2);
    let q2 = img.count(&phase.rect, u8s(palette::CYCLE_Q2), 2);
    // The live trail is translucent under the cycle.
    let trail = blend(palette::LIVE_TRAIL, palette::VIEW_BG);
    let live = img.count(&phase.rect, trail, 3);
    assert!(
        // (The 3 px trail lies under the 2 px cycle: on the cycle only its rims show.)
        q1 > 300 && q2 > 300 && live > 150,
        "cycle q1 {q1}, q2 {q2}, live {live} px"
    );
    // Near the projection of every 20th cycle sample there is a curve pixel.
    let curve = [u8s(palette::CYCLE_Q1), trail, u8s(palette::CYCLE_Q2)];
    for x in g.cycle.iter().step_by(20) {
        for (q, dq) in [(x[0], x[1]), (x[2], x[3])] {
            let (px, py) = project_to_px(phase, Vec3::new(q as f32, dq as f32, 0.0)).unwrap();
            let hit = (-2..=2).any(|dx| {
                (-2..=2).any(|dy| {
                    let c = img.px(px + dx as f32, py + dy as f32);
                    curve.iter().any(|k| close(c, *k, 2))
                })
            });
            assert!(hit, "no curve pixel near ({px}, {py}) for ({q}, {dq})");
        }
    }
    // The reduced-dynamics plane: the level set I = 0 (the cycle's arc) and the live state,
    // with γ+ at θ = θ*(0+).
    let red = &views[4];
    let arc = img.count(&red.rect, u8s(palette::CYCLE_Q1), 2)
        + img.count(&red.rect, u8s(palette::LIVE), 2);
    assert!(
        arc > 150,
        "reduced plane: {arc} px of the cycle's level set"
    );
    let r = g.reduced.as_ref().expect("constraint recovered");
    let (px, py) = project_to_px(red, Vec3::new(r.theta_plus as f32, red_mid(red), 0.0)).unwrap();
    assert_eq!(
        img.px(px, py),
        u8s(palette::NORMAL),
        "γ+ line at ({px}, {py})"
    );
    // The current-state marker.
    let s = snap.walker().state;
    let (px, py) = project_to_px(phase, Vec3::new(s[0] as f32, s[1] as f32, 0.0)).unwrap();
    assert_eq!(img.px(px, py), u8s(palette::CURRENT));
    // Multipliers: the dominant one is drawn where it lies on the complex plane.
    let m = g.multipliers[0];
    let mv = &views[3];
    let (px, py) = project_to_px(mv, Vec3::new(m[0] as f32, m[1] as f32, 0.0)).unwrap();
    assert_eq!(img.px(px, py), u8s(palette::MULTIPLIER));
}

#[test]
fn section_plane_is_blended_over_the_background() {
    let (img, _snap, views) = render(1.2);
    let view = &views[2];
    assert!(view.planes.len() >= 18, "Γ+, Γ− and S(τ) planes");
    // The first plane is Γ+; sample it at plane coordinates off its grid lines and rim.
    let v = &view.planes[0..6];
    let corner = |k: usize| Vec3::from(v[k].pos);
    let (c00, c10, c11) = (corner(0), corner(1), corner(2));
    let (du, dv) = ((c10 - c00) * 0.5, (c11 - c10) * 0.5);
    let centre = c00 + du + dv;
    let expect = blend(palette::PLANE_GAMMA_PLUS, palette::VIEW_BG);
    let mut blended = 0;
    let mut samples = 0;
    for (su, sv) in [
        (0.25, 0.25),
        (-0.25, 0.25),
        (0.25, -0.25),
        (-0.25, -0.25),
        (0.75, 0.25),
        (-0.75, -0.25),
        (0.25, 0.75),
    ] {
        let p = centre + du * su + dv * sv;
        let (x, y) = project_to_px(view, p).unwrap();
        if !view.rect.contains(x, y) {
            continue;
        }
        samples += 1;
        if close(img.px(x, y), expect, 3) {
            blended += 1;
        }
    }
    assert!(samples >= 4, "plane mostly off screen");
    // Some samples may lie behind a curve or the other plane; most see the plain blend.
    assert!(
        blended * 2 > samples,
        "{blended} of {samples} samples show the Γ+ blend {expect:?}"
    );
    // The blend differs from both the background and the plane's own colour.
    assert!(
        !close(expect, u8s(palette::VIEW_BG), 10)
            && !close(expect, u8s(palette::PLANE_GAMMA_PLUS), 10)
    );
}

#[test]
fn screenshot_command_writes_a_png_and_rejects_bad_paths() {
    let dir = std::env::temp_dir().join(format!("orbitscope-render-shot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("frame.png");
    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .args(args)
            .output()
            .unwrap();
        (
            o.status.code().unwrap_or(-1),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (code, err) = run(&[
        "screenshot",
        "--slope-deg",
        "3",
        "--time-s",
        "0.5",
        "--size",
        "640x360",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&out).unwrap()));
    let reader = decoder.read_info().unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (640, 360));

    let (code, err) = run(&["screenshot", "--out", "/nonexistent-dir/x.png"]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot write /nonexistent-dir/x.png"), "{err}");
    let (code, err) = run(&[
        "screenshot",
        "--size",
        "12x9000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("--size"), "{err}");
    let (code, err) = run(&[
        "screenshot",
        "--time-s",
        "-1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("--time-s"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_maximized_view_fills_the_frame_and_hides_the_others() {
    let frame = |maximize: Option<&str>| {
        let sc = orbitscope::scenario::load("compass").unwrap();
        orbitscope::app::render_frame(
            &orbitscope::app::FrameOptions {
                config: sc.session_config(true),
                time_s: 0.5,
                size: [640, 400],
                picture: None,
                maximize: maximize.map(String::from),
                render_profile: None,
            },
            None,
        )
        .unwrap()
    };
    let (all, whole, _) = frame(None);
    let (one, phase, _) = frame(Some("phase"));
    let views = phase.layout.views();
    let area = |r: &orbitscope::render::draw::RectPx| r.w * r.h;
    // The views' area beside the panels: the box around every view of the whole frame.
    let all_views = whole.layout.views();
    let x0 = all_views.iter().map(|r| r.x).fold(f32::MAX, f32::min);
    let y0 = all_views.iter().map(|r| r.y).fold(f32::MAX, f32::min);
    let x1 = all_views.iter().map(|r| r.x + r.w).fold(0.0, f32::max);
    let y1 = all_views.iter().map(|r| r.y + r.h).fold(0.0, f32::max);
    let views_area = (x1 - x0) * (y1 - y0);
    assert!(
        area(&views[1]) > 0.9 * views_area,
        "{:?} of {views_area}",
        views[1]
    );
    assert!(area(&all_views[1]) < 0.5 * views_area);
    for (k, v) in views.iter().enumerate() {
        if k != 1 {
            assert!(v.w < 2.0 || v.h < 2.0, "view {k} shown: {v:?}");
        }
    }
    assert_ne!(all, one);
}

#[test]
fn rendering_is_deterministic_for_a_given_time() {
    let (a, _, _) = render(0.9);
    let (b, _, _) = render(0.9);
    assert!(a.rgba == b.rgba, "two renders of t = 0.9 s differ");
}

#[test]
fn actuated_compass_shows_passive_and_closed_loop_multipliers() {
    let config = orbitscope::app::window::open_scenario("compass-lqr").unwrap();
    let snap = snapshot_at(config.clone(), 0.5).expect("snapshot");
    let c = snap.walker().controller.expect("controller designed");
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::from_config(&config);
    let (rgba, _) = app.render(&mut model, &snap, 0.5).expect("render");
    let img = Image { rgba, w: W, h: H };
    let mult = &app.draw_list().viewports[3];
    // Closed loop (red): the dominant transverse multiplier, inside ρ = 0.114.
    let m = c.closed_loop_multipliers[0];
    assert!((m[0].hypot(m[1]) - c.closed_loop_radius).abs() < 1e-12);
    let (x, y) = project_to_px(mult, Vec3::new(m[0] as f32, m[1] as f32, 0.0)).unwrap();
    // (Off the real axis line, which is drawn over the discs, when the multiplier is real.)
    let y = if m[1].abs() < 0.02 { y - 2.0 } else { y };
    assert_eq!(
        img.px(x, y),
        u8s(palette::MULTIPLIER),
        "closed-loop λ at ({x}, {y})"
    );
    // Open loop (blue): the passive gait's multiplier outside the unit circle (ρ = 1.2).
    let g = snap.walker().gait.as_ref().unwrap();
    let m = g.multipliers[0];
    assert!(m[0].hypot(m[1]) > 1.0);
    let (x, y) = project_to_px(mult, Vec3::new(m[0] as f32, m[1] as f32, 0.0)).unwrap();
    let y = if m[1].abs() < 0.02 { y - 3.0 } else { y };
    assert_eq!(img.px(x, y), u8s(palette::FIELD), "passive λ at ({x}, {y})");
}

#[test]
fn actuated_compass_settling_view_shows_the_predicted_decay() {
    use orbitscope::systems::compass::view::impact_distances;
    let mut config = orbitscope::app::window::open_scenario("compass-lqr").unwrap();
    config
        .systems
        .update(|c: &mut orbitscope::systems::compass::CompassConfig| {
            c.perturbation = [0.0, 0.02, 0.0, -0.05]
        });
    let snap = snapshot_at(config.clone(), 6.0).expect("snapshot");
    let c = snap.walker().controller.expect("controller");
    let d = impact_distances(snap.walker());
    assert!(d.len() >= 6, "{} impacts", d.len());
    // The live walker's per-step contraction (impacts 1..5, above the noise) against the
    // linear prediction ρ.
    let k = (d[5].1 / d[1].1).powf(1.0 / 4.0);
    assert!(
        (k - c.closed_loop_radius).abs() < 0.2 * c.closed_loop_radius,
        "{k} per step vs ρ = {}",
        c.closed_loop_radius
    );
    assert!(
        snap.walker()
            .history
            .iter()
            .any(|s| s.torque_nm.abs() > 0.01)
    );
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::from_config(&config);
    let (rgba, layout) = app.render(&mut model, &snap, 6.0).expect("render");
    let img = Image { rgba, w: W, h: H };
    let view = &app.draw_list().viewports[4];
    assert_eq!(view.frame, Some(layout.reduced));
    for &(t, dist) in &d[1..4] {
        let (x, y) = project_to_px(view, Vec3::new(t as f32, dist.log10() as f32, 0.0)).unwrap();
        assert_eq!(
            img.px(x, y),
            u8s(palette::LIVE),
            "impact at t = {t} ({x}, {y})"
        );
    }
    // The torque curve is drawn (orange) in the view.
    assert!(img.count(&view.rect, u8s(palette::SWING_LEG), 0) > 20);
}

/// A dashed line made of many short segments is dashed along its length (the dashes run on
/// across vertices), not drawn solid one segment per dash.
#[test]
fn dashes_run_across_the_vertices_of_a_polyline() {
    use orbitscope::render::draw::RectPx;
    let mut v = ViewportDraw::new(
        RectPx::new(0.0, 0.0, 100.0, 100.0),
        glam::Mat4::IDENTITY,
        None,
    );
    // 1000 segments of 0.001 along x (length 1), dashes of 0.1: five dashes.
    let pts = (0..=1000).map(|k| Vec3::new(k as f32 * 0.001, 0.0, 0.0));
    v.dashed_polyline(pts, 0.1, 1.0, [0.0, 0.0, 0.0, 1.0]);
    // Each dash covers 100 segments; the drawn length is half the line.
    let drawn: f32 = v
        .lines
        .iter()
        .map(|l| (Vec3::from(l.b) - Vec3::from(l.a)).length())
        .sum();
    assert!((drawn - 0.5).abs() < 1e-3, "drawn length {drawn}");
    // Pieces joined end to end make one dash.
    let mut dashes: Vec<f32> = Vec::new();
    let mut last_end: Option<Vec3> = None;
    for l in &v.lines {
        let (a, b) = (Vec3::from(l.a), Vec3::from(l.b));
        let len = (b - a).length();
        match (last_end, dashes.last_mut()) {
            (Some(e), Some(d)) if (a - e).length() < 1e-6 => *d += len,
            _ => dashes.push(len),
        }
        last_end = Some(b);
    }
    // Rounding may leave a sliver of a sixth dash at the very end.
    let long: Vec<f32> = dashes.iter().copied().filter(|d| *d > 1e-3).collect();
    assert_eq!(long.len(), 5, "{dashes:?}");
    assert!(long.iter().all(|d| (d - 0.1).abs() < 1e-3), "{dashes:?}");
}

/// The software profile draws egui's meshes with its own plain pipeline (`shaders/egui.wgsl`,
/// solid triangles without the sampler) and the region cache; the standard profile draws them
/// with egui-wgpu's renderer. Under one look (the flat one) the everything-on frame (windows,
/// text, plots, the tour's caption), the presenter theme and the devil stick come out the
/// same both ways, byte for byte.
#[test]
fn the_two_profiles_paint_the_same_frame_under_one_look() {
    use orbitscope::app::frame::snapshot_after;
    use orbitscope::render::RenderProfile;
    use orbitscope::seam::Command as Cmd;
    let lin = snapshot_after(SessionConfig::default(), &[Cmd::ComputeLinearization], 1.0)
        .expect("snapshot");
    let stick = snapshot_at(
        orbitscope::app::window::open_scenario("devil-stick").expect("built in"),
        0.7,
    )
    .expect("stick snapshot");
    let everything = |m: &mut UiModel| m.every_view_on().expect("the tour");
    let presenter = |m: &mut UiModel| m.presenter = true;
    let plain = |_: &mut UiModel| {};
    type Setup<'a> = (
        &'a str,
        &'a orbitscope::seam::Snapshot,
        &'a dyn Fn(&mut UiModel),
    );
    let cases: [Setup; 3] = [
        ("everything on", &lin, &everything),
        ("presenter", &lin, &presenter),
        ("devil stick", &stick, &plain),
    ];
    for (name, snap, setup) in cases {
        let mut frames = Vec::new();
        for profile in [RenderProfile::Standard, RenderProfile::Software] {
            let mut app = OffscreenApp::with_profile([W, H], Some(profile))
                .expect("a GPU adapter (lavapipe in CI)");
            app.set_look(Some(RenderProfile::Software));
            assert_eq!(app.profile(), profile);
            let mut m = UiModel::new(Default::default(), 1.0);
            setup(&mut m);
            frames.push(app.render(&mut m, snap, 1.0).expect("render").0);
        }
        let differing = differing_pixels(&frames[0], &frames[1]);
        assert_eq!(
            differing, 0,
            "{name}: {differing} pixels differ from egui-wgpu's"
        );
        // The frame is not blank: the UI's text is there.
        let distinct: std::collections::HashSet<&[u8]> = frames[1].chunks_exact(4).collect();
        assert!(
            distinct.len() > 200,
            "{name}: only {} colours",
            distinct.len()
        );
    }
}

/// Each profile has its own look: the standard one egui's (windows with drop shadows and
/// rounded corners, see-through legend boxes), the software one flat (opaque legends, which
/// its region cache keeps). With every view on, the two frames differ, and only at the open
/// windows (the linearization window; the tour's caption band is a panel, not a window) with
/// their shadows and in the legend boxes; everything else, byte for byte the same.
#[test]
fn the_standard_look_differs_only_at_the_windows() {
    use orbitscope::app::frame::snapshot_after;
    use orbitscope::render::RenderProfile;
    use orbitscope::seam::Command as Cmd;
    let snap = snapshot_after(SessionConfig::default(), &[Cmd::ComputeLinearization], 1.0)
        .expect("snapshot");
    let mut frames = Vec::new();
    let mut windows = Vec::new();
    let mut legends = Vec::new();
    for profile in [RenderProfile::Standard, RenderProfile::Software] {
        let mut app = OffscreenApp::with_profile([W, H], Some(profile)).expect("a GPU adapter");
        let mut m = UiModel::new(Default::default(), 1.0);
        m.every_view_on().expect("the tour");
        app.render(&mut m, &snap, 1.0).expect("render");
        let frame = app.compose(&mut m, &snap, 1.0);
        windows = frame.windows.clone();
        frames.push(app.render_composed(&frame).expect("render"));
        if let Ok(dir) = std::env::var("ORBITSCOPE_TEST_PNG_DIR") {
            let path = std::path::Path::new(&dir).join(format!("look-{}.png", profile.name()));
            orbitscope::render::offscreen::write_png(&path, [W, H], frames.last().unwrap())
                .unwrap();
        }
        assert_eq!(m.render_profile, profile, "the UI was told its look");
        // The opaque boxes the software look reports (the standard one's are see-through).
        legends = app.draw_list().legends.clone();
        assert_eq!(
            legends.is_empty(),
            profile == RenderProfile::Standard,
            "{profile:?}: {legends:?}"
        );
    }
    assert_eq!(windows.len(), 1, "the linearization window: {windows:?}");
    // egui's window shadow reaches its offset plus blur plus spread beyond the window.
    let shadow = egui::Visuals::dark().window_shadow;
    let reach = (shadow.offset[0].abs().max(shadow.offset[1].abs()) as f32
        + shadow.blur as f32
        + shadow.spread as f32)
        .max(1.0);
    let near_a_window = |x: f32, y: f32| {
        windows.iter().any(|w| {
            x >= w.x - reach && x <= w.x + w.w + reach && y >= w.y - reach && y <= w.y + w.h + reach
        })
    };
    let in_a_legend = |x: f32, y: f32| {
        legends
            .iter()
            .any(|r| x >= r.x && x <= r.x + r.w && y >= r.y && y <= r.y + r.h)
    };
    let (mut differing, mut elsewhere, mut at_legends) = (0, 0, 0);
    for (i, (a, b)) in frames[0]
        .chunks_exact(4)
        .zip(frames[1].chunks_exact(4))
        .enumerate()
    {
        if a != b {
            differing += 1;
            let (x, y) = ((i as u32 % W) as f32 + 0.5, (i as u32 / W) as f32 + 0.5);
            if in_a_legend(x, y) && !near_a_window(x, y) {
                at_legends += 1;
            } else if !near_a_window(x, y) {
                elsewhere += 1;
            }
        }
    }
    assert!(
        differing > 500,
        "the looks should differ (shadow, corners): {differing} pixels"
    );
    assert!(
        at_legends > 0,
        "the see-through legends show the curves under them"
    );
    assert_eq!(
        elsewhere, 0,
        "{elsewhere} of {differing} differing pixels away from the windows and the legends"
    );
}

/// RGBA pixels that differ between two images of one size.
fn differing_pixels(a: &[u8], b: &[u8]) -> usize {
    a.chunks_exact(4)
        .zip(b.chunks_exact(4))
        .filter(|(a, b)| a != b)
        .count()
}

/// The panels come from the renderer's region cache (`render::region_cache`), redrawn only in
/// the bands whose triangles changed: frame after frame of a walking session — the scrubber's
/// time moving, a layer switched on, the presenter theme (another clear colour), the tour's
/// window opening over the views, back to the dark theme — the pixels are those of the same
/// frames drawn in full, byte for byte, and the cache redraws a small part of the panel once
/// it is warm. The windows' insides and the views' legend boxes (over the moving views) come
/// from the cache as well.
#[test]
fn cached_regions_paint_what_a_direct_draw_paints() {
    use orbitscope::shell::Session;
    // The cache with its copies as transfers after the pass (the default), the cache with
    // its copies drawn in the pass, no cache.
    let mut apps = [(true, true), (true, false), (false, true)].map(|(cache, transfer)| {
        let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
        app.set_cache_regions(cache);
        app.set_transfer_copies(transfer);
        app
    });
    let mut models = [(), (), ()].map(|_| UiModel::new(Default::default(), 1.0));
    let mut session = Session::new(SessionConfig::default());
    let (mut copied, mut warm_rows, mut warm_frames, mut rows) = (0, 0, 0, 0);
    let mut late = 0;
    let mut legends_cached = 0;
    // The panels each frame offers: the side panel and the status bar, and the caption band
    // while the tour is on.
    let mut panels = 0;
    // Backgrounds the clear stood for: with the cache, and without it.
    let mut cleared = (0, 0);
    for f in 0..48 {
        session.advance(1.0 / 60.0);
        let snap = session.snapshot();
        for m in &mut models {
            match f {
                12 => m.scene.layers.z_surface = true,
                20 => m.presenter = true,
                30 => m.every_view_on().expect("the tour"),
                38 => m.presenter = false,
                _ => {}
            }
        }
        let mut frames = Vec::new();
        for (k, (app, m)) in apps.iter_mut().zip(&mut models).enumerate() {
            let frame = app.compose(m, &snap, snap.t_s);
            if k == 0 {
                panels += frame.layout.panels().len();
            }
            frames.push(app.render_composed(&frame).expect("render"));
        }
        for (k, other) in frames[..2].iter().enumerate() {
            let differing = differing_pixels(other, &frames[2]);
            assert_eq!(
                differing, 0,
                "frame {f}, route {k}: {differing} pixels differ"
            );
        }
        let stats = apps[0].cache_stats();
        assert_eq!(apps[2].cache_stats().regions, 0, "the direct route cached");
        let in_pass = apps[1].cache_stats();
        assert_eq!(in_pass.transfers, 0, "frame {f}: transfers asked off");
        assert_eq!(
            in_pass.regions, stats.regions,
            "frame {f}: the same regions"
        );
        // Every region copied after the pass (the panels' separators drawn over them).
        assert_eq!(
            stats.transfers, stats.regions,
            "frame {f}: regions transferred"
        );
        late += stats.late_draws;
        cleared.0 += apps[0].cleared_backgrounds();
        cleared.1 += apps[2].cleared_backgrounds();
        copied += stats.regions - stats.covered;
        let legends = apps[0].draw_list().legends.len();
        if f >= 32 {
            // The linearization window and the tour's caption from the cache too, and the
            // legends clear of them.
            assert!(
                stats.covered > 2 && stats.covered <= 2 + legends,
                "frame {f}: {} covered regions, 2 windows and {legends} legends",
                stats.covered
            );
        } else if f < 30 {
            // No window: every legend box from the cache.
            assert!(legends > 0, "frame {f}: no legend");
            assert_eq!(stats.covered, legends, "frame {f}: legends cached");
        }
        legends_cached += stats.covered;
        // Not the frames that change the panel's look (a theme settles over two).
        if ![0, 12, 20, 21, 30, 38, 39].contains(&f) {
            warm_rows += stats.rows_drawn;
            rows += stats.rows;
            warm_frames += 1;
        }
    }
    // Every panel taken from the cache in every frame, and once warm most rows kept.
    assert_eq!(panels, 2 * 30 + 3 * 18);
    assert_eq!(copied, panels, "regions copied");
    assert!(late > 0, "no triangle drawn over a transferred panel");
    assert!(legends_cached > 30, "covered regions: {legends_cached}");
    // With the panels copied after the pass the clear stands for the views' common
    // background; without the cache it would not pay (the panels' clear colour by quads).
    assert!(cleared.0 >= 48, "backgrounds by the clear: {cleared:?}");
    assert_eq!(cleared.1, 0, "backgrounds by the clear without the cache");
    assert!(
        warm_rows * 10 < rows,
        "{warm_rows} of {rows} rows drawn again over {warm_frames} warm frames"
    );
}

/// The tests draw on the driver the test script asks for (`WGPU_BACKEND=gl`: Mesa's llvmpipe
/// through EGL; `vulkan`: lavapipe) — wgpu does not fall back to another backend unseen — and a
/// CPU adapter gets the software profile unless one is asked for.
#[test]
fn the_adapter_is_the_backend_asked_for_and_picks_its_profile() {
    use orbitscope::render::RenderProfile;
    let app = OffscreenApp::new([64, 64]).expect("a GPU adapter (lavapipe in CI)");
    let info = app.gpu.adapter.get_info();
    match std::env::var("WGPU_BACKEND").as_deref() {
        Ok("gl") => assert_eq!(info.backend, wgpu::Backend::Gl, "{info:?}"),
        Ok("vulkan") => assert_eq!(info.backend, wgpu::Backend::Vulkan, "{info:?}"),
        _ => {}
    }
    let expected = if info.device_type == wgpu::DeviceType::Cpu {
        RenderProfile::Software
    } else {
        RenderProfile::Standard
    };
    assert_eq!(app.profile(), expected, "{info:?}");
    assert!(
        app.device_summary()
            .ends_with(&format!(", {} profile", expected.name())),
        "{}",
        app.device_summary()
    );
    for asked in [RenderProfile::Standard, RenderProfile::Software] {
        let app = OffscreenApp::with_profile([64, 64], Some(asked)).expect("a GPU adapter");
        assert_eq!(app.profile(), asked);
    }
    // Every kind of adapter: only a CPU one gets the software profile; a user's choice wins.
    for (kind, profile) in [
        (wgpu::DeviceType::DiscreteGpu, RenderProfile::Standard),
        (wgpu::DeviceType::IntegratedGpu, RenderProfile::Standard),
        (wgpu::DeviceType::VirtualGpu, RenderProfile::Standard),
        (wgpu::DeviceType::Other, RenderProfile::Standard),
        (wgpu::DeviceType::Cpu, RenderProfile::Software),
    ] {
        let adapter = wgpu::AdapterInfo {
            device_type: kind,
            ..info.clone()
        };
        assert_eq!(RenderProfile::for_adapter(&adapter), profile, "{kind:?}");
        assert_eq!(RenderProfile::choose(None, &adapter), profile, "{kind:?}");
        for asked in [RenderProfile::Standard, RenderProfile::Software] {
            assert_eq!(RenderProfile::choose(Some(asked), &adapter), asked);
        }
    }
}
