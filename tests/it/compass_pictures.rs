//! The walker's constraint and transverse pictures, its linearization window and its 3-D
//! section families: q2 = φ(q1) recovered from the cycle holds
//! along the cycle's own samples, x⊥ = [I, y, ẏ] of the live motion is zero on the cycle and
//! moves by what a kick puts in (δq2 → δy, δq̇1 → δI = 2 q̇1 δq̇1 + δq̇1²), and the views draw
//! the curve, γ± and the live y where the data put them.

use crate::common;

use glam::Vec3;
use orbitscope::app::OffscreenApp;
use orbitscope::app::ui::UiModel;
use orbitscope::render::draw::project_to_px;
use orbitscope::render::scene::palette;
use orbitscope::seam::{Command, SessionConfig, Snapshot};
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::view::{CONSTRAINT_PICTURE, TRANSVERSE_PICTURE};

fn walked(t_s: f64) -> Session {
    let mut s = Session::new(SessionConfig {
        playing: false,
        ..SessionConfig::default()
    });
    s.simulate(t_s);
    s
}

/// φ at `theta` by linear interpolation of the view's samples (a θ rounding puts an ulp or two
/// past an end of the arc — the cycle's first sample against the arc's θ+ — is that end).
fn phi_at(theta: &[f64], phi: &[f64], t: f64) -> f64 {
    let (lo, hi) = (theta[0], theta[theta.len() - 1]);
    let t = if (lo - 1e-14..lo).contains(&t) {
        lo
    } else if (hi..=hi + 1e-14).contains(&t) {
        hi
    } else {
        t
    };
    let k = theta
        .windows(2)
        .position(|w| (w[0]..=w[1]).contains(&t))
        .unwrap_or_else(|| panic!("θ = {t:e} off the arc [{lo:e}, {hi:e}]"));
    let u = (t - theta[k]) / (theta[k + 1] - theta[k]);
    phi[k] + u * (phi[k + 1] - phi[k])
}

#[test]
fn the_constraint_holds_on_the_cycle_and_a_kick_moves_x_perp_by_what_it_put_in() {
    let mut s = walked(2.0);
    let snap = s.snapshot();
    let w = snap.walker();
    let g = w.gait.as_ref().expect("the gait");
    let r = g.reduced.as_ref().expect("the constraint");
    // The drawn curve (121 straight segments of the fitted φ) passes through the cycle's own
    // integrated samples to well under a pixel (the view's scale is ~3e-3 rad/px); the
    // chords' sag h²φ″/8 is ~1e-4 rad.
    let worst = g
        .cycle
        .iter()
        .map(|x| (x[2] - phi_at(&r.theta, &r.phi, x[0])).abs())
        .fold(0.0, f64::max);
    assert!(worst < 5e-4, "cycle off the drawn φ by {worst:.2e} rad");
    // Exactly: along the integrated motion on the cycle, y = q2 − φ(q1) with the fitted φ
    // (and I, ẏ) stays at zero (the walker starts on it).
    let mut n = 0;
    for h in &w.history {
        if let Some(t) = h.transverse {
            n += 1;
            let m = t.iter().map(|v| v.abs()).fold(0.0, f64::max);
            assert!(m < 1e-6, "|x⊥| = {m:.2e} at t = {}", h.t_s);
        }
    }
    assert!(n > 20, "{n} samples with x⊥");
    // The CSV carries x⊥ in three columns (empty off the arc).
    let mut csv = Vec::new();
    snap.system.write_history_csv(&mut csv).unwrap();
    let csv = String::from_utf8(csv).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), 10, "{header:?}");
    assert_eq!(header[8], "transverse_y_rad");
    let on_arc = lines
        .filter(|l| l.split(',').count() == 10)
        .filter(|l| {
            l.split(',')
                .nth(8)
                .is_some_and(|v| v.parse::<f64>().is_ok())
        })
        .count();
    assert!(on_arc > 20, "{on_arc} rows with x⊥");
    // A kick of q2: y moves by it, I not at all; a kick of q̇1: I moves by 2 q̇1 δ + δ².
    let before = *w.history.last().unwrap();
    s.apply(Command::Kick {
        dx: vec![0.0, 0.0, 0.01, 0.0],
    });
    s.simulate(1e-9);
    let after = *s.snapshot().walker().history.last().unwrap();
    assert!(
        (after.transverse.unwrap()[1] - before.transverse.unwrap()[1] - 0.01).abs() < 1e-6,
        "δy = {:.6}",
        after.transverse.unwrap()[1] - before.transverse.unwrap()[1]
    );
    assert!((after.transverse.unwrap()[0] - before.transverse.unwrap()[0]).abs() < 1e-6);
    let dq1 = after.x[1];
    s.apply(Command::Kick {
        dx: vec![0.0, 0.02, 0.0, 0.0],
    });
    s.simulate(1e-9);
    let kicked = *s.snapshot().walker().history.last().unwrap();
    let want = 2.0 * dq1 * 0.02 + 0.02 * 0.02;
    assert!(
        (kicked.transverse.unwrap()[0] - after.transverse.unwrap()[0] - want).abs() < 1e-6,
        "δI = {:.6}, want {want:.6}",
        kicked.transverse.unwrap()[0] - after.transverse.unwrap()[0]
    );
}

fn render(
    snap: &Snapshot,
    picture: &'static str,
    history: bool,
) -> (Vec<u8>, orbitscope::render::draw::ViewportDraw) {
    let mut app = OffscreenApp::new([1280, 720]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(Default::default(), 1.0);
    model.scene.picture = Some(picture);
    model.scene.layers.legends = false;
    model.scene.layers.history = history;
    let (rgba, layout) = app.render(&mut model, snap, 1.0).expect("render");
    let view = app.draw_list().viewports[4].clone();
    assert_eq!(view.frame, Some(layout.reduced));
    (rgba, view)
}

/// Whether a pixel of colour `c` lies within `r` px of (x, y).
fn near(rgba: &[u8], x: f32, y: f32, r: i32, c: [u8; 3]) -> bool {
    (-r..=r)
        .any(|dy| (-r..=r).any(|dx| common::pixel(rgba, 1280, x + dx as f32, y + dy as f32) == c))
}

#[test]
fn the_constraint_view_draws_phi_and_gamma_where_the_data_put_them() {
    let snap = walked(1.0).snapshot();
    let w = snap.walker();
    let r = w.gait.as_ref().unwrap().reduced.as_ref().unwrap();
    let (rgba, view) = render(&snap, CONSTRAINT_PICTURE, false);
    let at = |x: f64, y: f64| project_to_px(&view, Vec3::new(x as f32, y as f32, 0.0)).unwrap();
    let k = r.theta.len() / 4;
    let (x, y) = at(r.theta[k], r.phi[k]);
    let c = common::rgb(palette::CYCLE_Q1);
    assert_eq!(common::pixel(&rgba, 1280, x, y), c, "φ at ({x}, {y})");
    // Above it by 10 px: the view's background (or a grid line), not the curve.
    assert_ne!(common::pixel(&rgba, 1280, x, y - 10.0), c);
    let (x, y) = at(r.theta_plus, phi_at(&r.theta, &r.phi, r.theta_plus));
    assert_eq!(
        common::pixel(&rgba, 1280, x, y),
        common::rgb(palette::NORMAL),
        "γ+ at ({x}, {y})"
    );
    let (x, y) = at(r.theta_minus, phi_at(&r.theta, &r.phi, r.theta_minus));
    assert_eq!(
        common::pixel(&rgba, 1280, x, y),
        common::rgb(palette::SWING_LEG),
        "γ− at ({x}, {y})"
    );
}

#[test]
fn the_transverse_view_draws_the_live_y_where_it_is() {
    let mut s = walked(0.3);
    s.apply(Command::Kick {
        dx: vec![0.0, 0.0, 0.03, 0.0],
    });
    s.simulate(0.25);
    let snap = s.snapshot();
    let w = snap.walker();
    let (rgba, view) = render(&snap, TRANSVERSE_PICTURE, true);
    let c = common::rgb(palette::CYCLE_Q2);
    let mut checked = 0;
    for h in w.history.iter().filter(|h| h.t_s > 0.35 && h.t_s < 0.5) {
        let y = h.transverse.expect("x⊥ on the arc")[1];
        assert!(y.abs() > 0.005, "y = {y} after the kick");
        let (px, py) = project_to_px(&view, Vec3::new(h.t_s as f32, y as f32, 0.0)).unwrap();
        assert!(
            near(&rgba, px, py, 2, c),
            "y = {y:.4} at t = {} not drawn at ({px}, {py})",
            h.t_s
        );
        checked += 1;
    }
    assert!(checked >= 2, "{checked} samples checked");
}

#[test]
fn the_linearization_is_the_analysis_and_follows_the_slope() {
    use orbitscope::systems::compass::model::CompassParams;
    use orbitscope::systems::compass::report::analyze_compass;
    let mut s = walked(0.1);
    s.apply(Command::ComputeLinearization);
    assert!(s.snapshot().walker().linearization_pending);
    s.finish_jobs();
    let snap = s.snapshot();
    let l = snap.walker().linearization.clone().expect("computed");
    // The same numbers as `orbitscope analyze compass`.
    assert_eq!(
        l.report,
        analyze_compass(&CompassParams::default()).unwrap()
    );
    let t = l.transverse.as_ref().expect("the transverse linearization");
    assert!(t.transverse.eigenvalues_vs_poincare < 1e-8);
    // And the window's multipliers are the live gait's.
    let g = snap.walker().gait.clone().unwrap();
    for (a, b) in l.report.multipliers.iter().zip(&g.multipliers) {
        assert!((a[0] - b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9);
    }
    assert!(l.report.lecture_comparison_note.is_none());
    // A new slope: recomputed there, and no lecture comparison (other numbers).
    s.apply(Command::SetSlope {
        slope_rad: 3f64.to_radians(),
    });
    s.finish_jobs();
    let l = s.snapshot().walker().linearization.clone().unwrap();
    assert!((l.report.slope_rad - 3f64.to_radians()).abs() < 1e-15);
    assert!(l.report.lecture_comparison_note.is_some());
}

/// The moving section S(τ)'s plane in the 3-D view (cube coordinates): its unit normal.
fn moving_plane_normal(snap: &Snapshot, layers: orbitscope::render::scene::Layers) -> Vec3 {
    use orbitscope::render::scene::SceneOptions;
    let opts = SceneOptions {
        layers,
        ..SceneOptions::default()
    };
    let mut draw = orbitscope::render::draw::DrawList::default();
    orbitscope::app::views::build_scene(Some(snap), &opts, &common::layout(), &mut draw);
    let v = &draw.viewports[2];
    let quad: Vec<Vec3> = v
        .planes
        .iter()
        .filter(|p| p.color == palette::PLANE_MOVING)
        .map(|p| Vec3::from(p.pos))
        .collect();
    assert_eq!(quad.len(), 6, "one moving plane (two triangles)");
    (quad[1] - quad[0]).cross(quad[2] - quad[0]).normalize()
}

#[test]
fn the_section_families_are_drawn_with_their_normals_and_equal_scales_show_orthogonality() {
    use orbitscope::render::scene::{CubeMap, Layers, SectionKind};
    use orbitscope::systems::compass::view::DEFAULT_AXES;
    let snap = walked(0.3).snapshot();
    let w = snap.walker();
    let g = w.gait.as_ref().unwrap();
    let (_, f) = g.at_phase(w.step_phase_s);
    // θ = const: the plane is q1 = const, i.e. normal to the cube's q1 axis (x by default).
    let n = moving_plane_normal(
        &snap,
        Layers {
            section_family: SectionKind::ThetaConst,
            ..Layers::default()
        },
    );
    assert_eq!(DEFAULT_AXES[0], 0);
    assert!(n.x.abs() > 1.0 - 1e-5, "θ = const plane normal {n}");
    // Orthogonal, on equal scales: the cube normal is the field's shown components.
    let shown = |f: &[f64; 4]| {
        Vec3::new(
            f[DEFAULT_AXES[0]] as f32,
            f[DEFAULT_AXES[1]] as f32,
            f[DEFAULT_AXES[2]] as f32,
        )
        .normalize()
    };
    let n = moving_plane_normal(
        &snap,
        Layers {
            equal_scales: true,
            ..Layers::default()
        },
    );
    assert!(n.dot(shown(&f)).abs() > 1.0 - 1e-4, "{n} vs f {f:?}");
    // On the fitted scales it is f divided by each axis' scale: not the same direction.
    let n_fit = moving_plane_normal(&snap, Layers::default());
    let map = CubeMap::fit(g.cycle.iter(), DEFAULT_AXES);
    let want = map.normal(&f).normalize();
    assert!(n_fit.dot(want).abs() > 1.0 - 1e-4);
    assert!(
        n_fit.dot(n).abs() < 0.999,
        "the fitted scales tilt the plane"
    );
}

#[test]
fn the_surface_z_and_gamma_lie_where_the_constraint_puts_them_and_the_jump_keeps_z() {
    use orbitscope::render::scene::{CubeMap, Layers, SceneOptions};
    use orbitscope::systems::compass::view::DEFAULT_AXES;
    let snap = walked(0.3).snapshot();
    let w = snap.walker();
    let g = w.gait.as_ref().unwrap();
    let r = g.reduced.as_ref().unwrap();
    // The impact's image of γ− lies on γ+: θ = θ+, q2 = φ(θ+), q̇2 = φ′(θ+) q̇1 (the passive
    // walker's jump keeps the recovered constraint; `analyze compass --transverse` reports the
    // cycle point leaving Z by ~1e-13).
    let n = r.theta.len();
    let plus = if (r.theta[0] - r.theta_plus).abs() < 1e-12 {
        0
    } else {
        n - 1
    };
    assert!((r.theta[plus] - r.theta_plus).abs() < 1e-12);
    for x in &r.gamma_minus_image {
        assert!((x[0] - r.theta_plus).abs() < 1e-9, "q1 {x:?}");
        assert!((x[2] - r.phi[plus]).abs() < 1e-9, "q2 {x:?}");
        assert!(
            (x[3] - r.dphi[plus] * x[1]).abs() < 1e-6 * x[3].abs().max(1.0),
            "q̇2 {} vs φ′ q̇1 {}",
            x[3],
            r.dphi[plus] * x[1]
        );
    }
    // The drawn surface: every vertex is a state on Z (q2 = φ(q1) on the shown axes).
    let opts = SceneOptions {
        layers: Layers {
            z_surface: true,
            ..Layers::default()
        },
        ..SceneOptions::default()
    };
    let mut draw = orbitscope::render::draw::DrawList::default();
    orbitscope::app::views::build_scene(Some(&snap), &opts, &common::layout(), &mut draw);
    let v = &draw.viewports[2];
    let map = CubeMap::fit(g.cycle.iter(), DEFAULT_AXES);
    assert_eq!(DEFAULT_AXES[..2], [0, 2]);
    let back = |k: usize, c: f32| c as f64 / map.scale[k] + map.centre[k];
    let z: Vec<_> = v
        .planes
        .iter()
        .filter(|p| p.color == palette::SURFACE_Z)
        .collect();
    assert!(z.len() >= 6 * 6 * 20, "{} surface vertices", z.len());
    for p in z {
        let (q1, q2) = (back(0, p.pos[0]), back(1, p.pos[1]));
        let want = phi_at(&r.theta, &r.phi, q1.clamp(r.theta[0], r.theta[n - 1]));
        assert!(
            (q2 - want).abs() < 1e-4,
            "vertex at q1 {q1}: q2 {q2} vs φ {want}"
        );
    }
}
