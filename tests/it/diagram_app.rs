//! The bifurcation diagram in the app: the session computes what `orbitscope sweep` computes,
//! the view draws it where the data put it, and a click in it walks the walker at that slope.

use std::sync::Arc;

use egui_kittest::kittest::Queryable;
use glam::Vec3;
use orbitscope::app::ui::{UiAction, UiModel};
use orbitscope::app::{OffscreenApp, snapshot_at};
use orbitscope::render::draw::project_to_px;
use orbitscope::render::scene::palette;
use orbitscope::seam::{Command, SessionConfig, Snapshot, StatusLevel};
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::model::CompassParams;
use orbitscope::systems::compass::panel::{DIAGRAM_LABEL, DIAGRAM_REQUEST};
use orbitscope::systems::compass::sweep::{SweepOptions, sweep};
use orbitscope::systems::compass::view::{diagram_box, diagram_slope_at};

fn with_diagram() -> Snapshot {
    let mut s = Session::new(SessionConfig::default());
    s.apply(DIAGRAM_REQUEST);
    // The diagram is computed on its own thread while the walker walks on.
    assert!(s.snapshot().walker().diagram_pending);
    s.finish_jobs();
    for _ in 0..60 {
        s.advance(1.0 / 60.0);
    }
    s.snapshot()
}

#[test]
fn session_diagram_is_the_sweep_and_bad_requests_are_refused() {
    let snap = with_diagram();
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    let d = snap.walker().diagram.as_ref().expect("diagram");
    // Second route: the analysis called directly with the same options.
    let slopes_rad = (0..111)
        .map(|k| (0.5 + 5.5 * k as f64 / 110.0f64).to_radians())
        .collect();
    let direct = sweep(
        &CompassParams::default(),
        &SweepOptions {
            slopes_rad,
            transient_steps: 150,
            kept_steps: 24,
            max_period: 8,
        },
        &|| {},
    )
    .unwrap();
    assert_eq!(**d, direct);
    assert!(d.branches[0].period == 1 && d.branches.len() >= 2);
    let pd = d
        .bifurcations
        .iter()
        .find(|b| b.kind == "period doubling")
        .expect("a period doubling");
    assert!(
        snap.status.text.contains(&format!("{:.4}°", pd.slope_deg)),
        "{}",
        snap.status.text
    );

    let mut s = Session::new(SessionConfig::default());
    s.apply(Command::ComputeDiagram {
        from_deg: 3.0,
        to_deg: 2.0,
        slopes: 10,
    });
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(snap.walker().diagram.is_none());
}

#[test]
fn diagram_view_draws_the_branches_and_the_walker_slope() {
    let snap = with_diagram();
    let d = snap.walker().diagram.clone().unwrap();
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(Default::default(), 1.0);
    model.scene.picture = Some(orbitscope::systems::compass::view::DIAGRAM_PICTURE);
    // (The legend, in a corner of the data, has its own test.)
    model.scene.layers.legends = false;
    let (rgba, layout) = app.render(&mut model, &snap, 1.0).expect("render");
    let view = app.draw_list().viewports[4].clone();
    assert_eq!(view.frame, Some(layout.reduced));
    let px = |x: f32, y: f32| -> [u8; 3] {
        // The pixel that contains the point (x, y).
        let i = 4 * (y.floor() as usize * W as usize + x.floor() as usize);
        [rgba[i], rgba[i + 1], rgba[i + 2]]
    };
    let rgb = |c: [f32; 4]| c.map(|v| (v * 255.0).round() as u8);
    // A stable period-1 point well inside the branch, drawn in the period-1 colour.
    let b1 = &d.branches[0];
    let p = b1
        .points
        .iter()
        .find(|p| p.stable && (2.0..2.2).contains(&p.slope_deg))
        .unwrap();
    let (x, y) = project_to_px(
        &view,
        Vec3::new(p.slope_deg as f32, p.inter_leg_rad[0] as f32, 0.0),
    )
    .unwrap();
    let c = rgb(palette::BRANCHES[0]);
    assert_eq!(
        px(x, y),
        [c[0], c[1], c[2]],
        "period-1 branch at ({x}, {y})"
    );
    // The walker's slope: a vertical line in the top margin (no data there).
    let [_, _, y0, y1] = diagram_box(&d);
    let psi = snap.walker().params.slope_rad.to_degrees() as f32;
    let (x, y) = project_to_px(&view, Vec3::new(psi, y1 - 0.02 * (y1 - y0), 0.0)).unwrap();
    let c = rgb(palette::CURRENT);
    assert_eq!(px(x, y), [c[0], c[1], c[2]], "slope line at ({x}, {y})");
    // The mapping back from a pixel column: the click picks the slope under it.
    let outer = view.frame.expect("the diagram has axes");
    assert!((diagram_slope_at(&d, &outer, 1.0, x) - psi as f64).abs() < 0.01);
}

use crate::common;

#[test]
fn switch_asks_for_the_diagram_and_a_click_sets_the_slope() {
    let layout = common::layout();
    let mut h = common::harness(
        UiModel::new(Default::default(), 1.0),
        Some(snapshot_at(SessionConfig::default(), 0.0).unwrap()),
    );
    h.run();
    h.get_by_label(DIAGRAM_LABEL).click();
    h.run();
    assert!(
        h.state()
            .actions
            .contains(&UiAction::Command(DIAGRAM_REQUEST)),
        "{:?}",
        h.state().actions
    );
    assert!(
        h.state()
            .model
            .scene
            .shows(orbitscope::systems::compass::view::DIAGRAM_PICTURE)
    );
    // The worker's answer arrives; a click at 70 % of the view's width picks that slope.
    let snap = with_diagram();
    let d = Arc::clone(snap.walker().diagram.as_ref().unwrap());
    h.state_mut().snap = Some(snap);
    h.run();
    h.state_mut().actions.clear();
    let r = layout.reduced;
    let (x, y) = (r.x + 0.7 * r.w, r.y + 0.5 * r.h);
    h.hover_at(egui::pos2(x, y));
    h.run();
    // A click: press and release at the same place.
    h.drag_at(egui::pos2(x, y));
    h.run();
    h.drop_at(egui::pos2(x, y));
    h.run();
    let want = diagram_slope_at(&d, &r, 1.0, x);
    let got = h
        .state()
        .actions
        .iter()
        .find_map(|a| match a {
            UiAction::Command(Command::SetSlope { slope_rad }) => Some(slope_rad.to_degrees()),
            _ => None,
        })
        .expect("SetSlope sent");
    assert!((got - want).abs() < 1e-3, "{got} vs {want}");
    assert!(
        (h.state()
            .model
            .setting_value("compass", "slope_deg")
            .unwrap()
            - want)
            .abs()
            < 1e-3
    );
}

#[test]
fn worker_keeps_answering_while_the_diagram_is_computed_and_publishes_it_paused() {
    use orbitscope::shell::WorkerHandle;
    use std::time::Duration;
    let worker = WorkerHandle::spawn(
        SessionConfig {
            playing: false,
            ..SessionConfig::default()
        },
        Arc::new(|| {}),
    )
    .unwrap();
    let wait = Duration::from_secs(30);
    worker
        .wait_for(wait, |s| s.walker().gait.is_some())
        .unwrap()
        .unwrap();
    // A long sweep (400 slopes); the answer to a command must come while it runs.
    worker
        .send(Command::ComputeDiagram {
            from_deg: 0.5,
            to_deg: 6.0,
            slopes: 400,
        })
        .unwrap();
    let pending = worker
        .wait_for(wait, |s| s.walker().diagram_pending)
        .unwrap()
        .expect("the request is acknowledged");
    assert!(pending.walker().diagram.is_none());
    // A command during the computation is answered at once (the sweep has its own thread).
    let (latency, answer) = common::speed_answer(&worker);
    assert!(
        answer.walker().diagram_pending && latency < Duration::from_millis(1000),
        "answered after {latency:?}, pending {}",
        answer.walker().diagram_pending
    );
    // Paused, the finished diagram is still published.
    let done = worker
        .wait_for(wait, |s| s.walker().diagram.is_some())
        .unwrap()
        .expect("the diagram arrives");
    assert!(!done.walker().diagram_pending && !done.playing);
}
