//! The devil stick in the app: the live session (real-time ticks) against the analysis' one-shot
//! run, the controller switch and gains, the worker's survival, the panels as a user drives
//! them, and the rendered stick where its kinematics put it.

use std::sync::Arc;
use std::time::Duration;

use egui_kittest::kittest::Queryable;
use glam::Vec3;
use orbitscope::app::ui::{UiAction, UiModel};
use orbitscope::app::{OffscreenApp, snapshot_at};
use orbitscope::methods::lqr::geometric_contraction;
use orbitscope::render::draw::{RectPx, project_to_px};
use orbitscope::render::scene::palette;
use orbitscope::seam::{Command, SessionConfig, StatusLevel};
use orbitscope::shell::{Session, WorkerHandle};
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::devil_stick::control::{
    StickMode, StickPerturbation, design, scaled_norm, simulate,
};
use orbitscope::systems::devil_stick::scenario::StickScenario;

fn stick_config() -> SessionConfig {
    SessionConfig {
        scenario: orbitscope::systems::devil_stick::SCENARIO,
        ..SessionConfig::default()
    }
}

/// A session on the stick with its plan made (it is made on a thread of its own).
fn stick_session() -> Session {
    let mut s = Session::new(stick_config());
    s.finish_jobs();
    s
}

fn default_dx() -> [f64; 5] {
    let d = StickPerturbation::DEFAULT;
    [d.r_m, d.theta_rad, d.dr_m_s, d.dtheta_rad_s, d.dphi_rad_s]
}

/// Runs a session in the app's 60 Hz ticks for `t_s` seconds.
fn run_ticks(s: &mut Session, t_s: f64) {
    let n = (t_s * 60.0).round() as usize;
    for _ in 0..n {
        s.advance(1.0 / 60.0);
    }
}

#[test]
fn live_stick_matches_the_one_shot_run_and_contracts_as_predicted() {
    let mut s = stick_session();
    let snap = s.snapshot();
    let f = snap.stick().expect("stick frame");
    let cycle = f.cycle.as_ref().expect("cycle planned");
    let ctrl_view = f.controller.as_ref().expect("controller designed");
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    // The stick's snapshot carries the stick's frame and no walker.
    assert!(
        snap.frame::<orbitscope::systems::compass::CompassFrame>()
            .is_none()
    );
    assert!(cycle.residual < 1e-10);
    let rho = ctrl_view.closed_loop_radius;
    assert!(rho < 0.5, "ρ = {rho}");

    s.apply(Command::SetPerturbation {
        dx: default_dx().to_vec(),
    });
    s.apply(Command::Reset);
    run_ticks(&mut s, 8.0 * cycle.period_s + 0.05);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    assert!(!f.dropped, "{:?}", snap.status);
    assert_eq!(f.revolution, 8);
    let live: Vec<(f64, f64)> = f
        .history
        .iter()
        .filter(|h| h.after_reset)
        .map(|h| (h.t_s, h.transverse_norm))
        .collect();
    assert_eq!(live.len(), 8);

    // Second route: the analysis' uninterrupted run from the same start.
    let ctrl = design(
        &StickScenario::default().params,
        &StickScenario::default().spec,
        StickScenario::default().weights,
    )
    .unwrap();
    let x0 = StickPerturbation::DEFAULT.apply(&ctrl.start());
    let run = simulate(&ctrl, &x0, 8, StickMode::Controlled, None);
    assert!(run.dropped.is_none());
    for (k, (t, n)) in live.iter().enumerate() {
        let n_ref = scaled_norm(&run.transverse_at_resets[k + 1]);
        assert!(
            (t - run.reset_times_s[k]).abs() < 1e-7,
            "reset {k}: {t} vs {}",
            run.reset_times_s[k]
        );
        // The ticks restart the integrator 60 times a second; |x⊥| agrees while it is above
        // the integration noise.
        if n_ref > 1e-7 {
            assert!(
                (n - n_ref).abs() <= 1e-3 * n_ref,
                "reset {k}: |x⊥| {n:e} vs {n_ref:e}"
            );
        }
    }
    // Contraction per revolution (the report's estimator: geometric mean from the start while
    // above the noise), live vs the one-shot run and vs the linear prediction ρ.
    let n0 = scaled_norm(&run.transverse_at_resets[0]);
    let live_k = geometric_contraction(std::iter::once(n0).chain(live.iter().map(|l| l.1)))
        .expect("enough resets above the noise");
    let run_k = run.contraction(0).unwrap();
    assert!(
        (live_k - run_k).abs() <= 1e-3 * run_k,
        "live {live_k} vs one-shot {run_k}"
    );
    assert!(
        (live_k - rho).abs() <= 0.3 * rho,
        "measured {live_k} per revolution vs ρ {rho} ({live:?})"
    );
}

#[test]
fn controller_switch_drops_the_stick_and_reset_recovers() {
    let mut s = stick_session();
    s.apply(Command::SetPerturbation {
        dx: default_dx().to_vec(),
    });
    s.apply(Command::SetController(false));
    s.apply(Command::Reset);
    run_ticks(&mut s, 5.0);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    assert!(f.dropped && snap.stopped(), "{:?}", snap.status);
    assert!(!snap.playing);
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(snap.status.text.contains("dropped"), "{}", snap.status.text);
    assert!(
        f.revolution <= 5,
        "dropped after {} revolutions",
        f.revolution
    );

    s.apply(Command::SetController(true));
    s.apply(Command::Reset);
    s.apply(Command::Play);
    let snap = s.snapshot();
    assert!(!snap.stopped() && snap.playing && snap.t_s == 0.0);
    // One revolution by the step button: it stops just before the reset, at T and φ = 2π…
    s.apply(Command::SetPerturbation { dx: vec![0.0; 5] });
    s.apply(Command::Reset);
    s.apply(Command::StepOnce);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    let period = f.cycle.as_ref().unwrap().period_s;
    assert_eq!(f.revolution, 0);
    assert!((snap.t_s - period).abs() < 1e-9, "stopped at {}", snap.t_s);
    assert!(
        (f.state[2] - std::f64::consts::TAU).abs() < 1e-9,
        "φ = {}",
        f.state[2]
    );
    assert!(
        snap.status.text.contains("just before it"),
        "{:?}",
        snap.status
    );
    // …and the next press applies it at the same instant: φ counted from 0 again.
    s.apply(Command::StepOnce);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    assert_eq!(f.revolution, 1);
    assert!((snap.t_s - period).abs() < 1e-9);
    assert!(f.time_since_reset_s.abs() < 1e-12);
    assert!(f.state[2].abs() < 1e-9, "φ = {}", f.state[2]);
    assert!(
        snap.status.text.contains("contact reset at t = ")
            && snap.status.text.contains("(event 1)"),
        "{:?}",
        snap.status
    );
}

#[test]
fn gains_redesign_on_the_same_cycle_and_bad_gains_are_refused() {
    let mut s = stick_session();
    let before = s.snapshot().stick().unwrap().controller.clone().unwrap();
    s.apply(Command::SetGains {
        q: vec![1.0, 1000.0, 100.0, 10.0, 1.0],
        r: vec![0.0, 1.0],
    });
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(
        snap.status.text.contains("gains ignored"),
        "{}",
        snap.status.text
    );
    assert_eq!(
        **snap.stick().unwrap().controller.as_ref().unwrap(),
        *before
    );

    s.apply(Command::SetGains {
        q: vec![1.0, 100.0, 10.0, 1.0, 1.0],
        r: vec![10.0, 10.0],
    });
    let snap = s.snapshot();
    let after = snap.stick().unwrap().controller.clone().unwrap();
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    assert_eq!(after.r, [10.0, 10.0]);
    // Cheaper control: slower contraction, still stable.
    assert!(
        after.closed_loop_radius > before.closed_loop_radius && after.closed_loop_radius < 1.0,
        "{} → {}",
        before.closed_loop_radius,
        after.closed_loop_radius
    );
    // The configuration that recreates the session keeps the gains.
    assert_eq!(
        s.config()
            .systems
            .get::<orbitscope::systems::devil_stick::StickConfig>()
            .scenario
            .weights
            .r,
        [10.0, 10.0]
    );

    // Compass settings are answered, not applied; a pick from the menu starts the stick
    // clean, from its own file's weights.
    s.apply(Command::SetSlope { slope_rad: 0.05 });
    assert_eq!(s.snapshot().status.level, StatusLevel::Warning);
    s.apply(Command::SetScenario(orbitscope::systems::compass::PASSIVE));
    let snap = s.snapshot();
    assert!(snap.stick().is_none() && snap.walker().gait.is_some());
    s.apply(Command::SetScenario(
        orbitscope::systems::devil_stick::SCENARIO,
    ));
    s.finish_jobs();
    let snap = s.snapshot();
    let own = orbitscope::scenario::load("devil-stick")
        .unwrap()
        .config::<orbitscope::systems::devil_stick::StickConfig>()
        .scenario
        .weights
        .r;
    assert_ne!(own, [10.0, 10.0]);
    assert_eq!(snap.stick().unwrap().controller.as_ref().unwrap().r, own);
}

#[test]
fn worker_survives_a_panic_in_the_stick_scenario() {
    let worker = WorkerHandle::spawn(stick_config(), Arc::new(|| {})).unwrap();
    let wait = Duration::from_secs(30);
    worker
        .wait_for(wait, |s| s.stick().is_some_and(|f| f.cycle.is_some()))
        .unwrap()
        .expect("the stick arrives");
    worker.send(Command::DebugPanic).unwrap();
    let s = worker
        .wait_for(wait, |s| s.status.text.contains("internal error"))
        .unwrap()
        .expect("the panic is reported");
    assert_eq!(s.scenario, orbitscope::systems::devil_stick::SCENARIO);
    assert!(worker.is_alive());
    // The fresh session plans again on its own thread; the panic stays in the status line.
    let s = worker
        .wait_for(wait, |s| s.stick().is_some_and(|f| f.cycle.is_some()))
        .unwrap()
        .expect("the stick is planned again");
    assert!(
        s.status.text.contains("internal error") && s.status.text.contains("planned"),
        "{}",
        s.status.text
    );
}

use crate::common;

#[test]
fn stick_panel_sends_gains_perturbation_kick_and_switch() {
    let snap = stick_session().snapshot();
    let mut h = common::harness(
        UiModel::new(orbitscope::systems::devil_stick::SCENARIO, 1.0),
        Some(snap),
    );
    h.run();
    h.state_mut().actions.clear();
    h.get_by_role_and_label(
        egui::accesskit::Role::Slider,
        orbitscope::systems::devil_stick::DESCRIPTOR.q[1].name,
    )
    .click();
    h.run();
    let q = h
        .state()
        .actions
        .iter()
        .find_map(|a| match a {
            UiAction::Command(Command::SetGains { q, .. }) => Some(q.clone()),
            _ => None,
        })
        .expect("SetGains sent");
    assert!(
        (q[1] - 1000.0).abs() > 1.0 && (0.01..=10_000.0).contains(&q[1]),
        "{q:?}"
    );
    assert_eq!(q[0], 1.0);

    h.state_mut().actions.clear();
    h.get_by_label("default").click();
    h.run();
    h.get_by_label("kick").click();
    h.run();
    h.get_by_label("controller on").click();
    h.run();
    let acts = &h.state().actions;
    assert!(
        acts.contains(&UiAction::Command(Command::SetPerturbation {
            dx: default_dx().to_vec()
        })),
        "{acts:?}"
    );
    assert!(
        acts.contains(&UiAction::Command(Command::Kick {
            dx: default_dx().to_vec()
        })),
        "{acts:?}"
    );
    assert!(
        acts.contains(&UiAction::Command(Command::SetController(false))),
        "{acts:?}"
    );
    // The compass' slope slider is not offered for the stick.
    assert!(
        h.query_by_label(orbitscope::systems::compass::panel::SLOPE_LABEL)
            .is_none()
    );
}

#[test]
fn rendered_stick_is_where_its_kinematics_put_it() {
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut s = stick_session();
    s.apply(Command::SetPerturbation {
        dx: default_dx().to_vec(),
    });
    s.apply(Command::Reset);
    // Just after the fourth contact reset: the contact point (and the hand) are d ≈ d0 from
    // the centre of mass, clear of its disc (mid-revolution they pass over it).
    run_ticks(&mut s, 2.0 + 1.0 / 60.0);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(orbitscope::systems::devil_stick::SCENARIO, 1.0);
    // The centre-of-mass trail, the cycle's paths and the force arrows (lines, drawn over the
    // shapes) would cross the disc checked below.
    model.scene.layers.footprints = false;
    model.scene.layers.history = false;
    model.scene.layers.arrows = false;
    model.scene.layers.cycle = false;
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    let px = |x: f32, y: f32| common::pixel(&rgba, W, x.round(), y.round());
    let rgb = common::rgb;
    let mech = &views[0];
    assert_eq!(mech.rect, layout.mechanism);
    let p = f.points;
    let along = |a: [f64; 2], b: [f64; 2], t: f64| {
        Vec3::new(
            (a[0] + t * (b[0] - a[0])) as f32,
            (a[1] + t * (b[1] - a[1])) as f32,
            0.0,
        )
    };
    // Two thirds of the way from the centre of mass to each end (clear of the discs).
    for end in [p[1], p[2]] {
        let (x, y) = project_to_px(mech, along(p[0], end, 0.66)).unwrap();
        assert!(mech.rect.contains(x, y));
        assert_eq!(
            px(x, y),
            rgb(orbitscope::systems::devil_stick::view::STICK),
            "stick at ({x}, {y})"
        );
    }
    // The stick's colour appears nowhere outside the mechanism view.
    let count = |r: &RectPx, c: [u8; 3]| {
        let mut n = 0;
        for y in r.y as u32..(r.y + r.h) as u32 {
            for x in r.x as u32..(r.x + r.w) as u32 {
                if px(x as f32, y as f32) == c {
                    n += 1;
                }
            }
        }
        n
    };
    // The centre-of-mass disc: its colour fills a square inside it (the hand disc, about d0
    // away, stays clear of the square).
    let (cx, cy) = project_to_px(mech, along(p[0], p[0], 0.0)).unwrap();
    let scale = mech.rect.h / (2.0 * 1.2 * 0.5); // px per m: the view is ±1.2 reach high
    let half = 0.7 * 1.4 * 0.022 * 0.7 * scale; // inside the disc of radius 1.4 stick widths
    let square = RectPx::new(cx - half, cy - half, 2.0 * half, 2.0 * half);
    let hip = count(&square, rgb(palette::HIP));

    assert!(
        hip as f32 > 0.8 * square.w * square.h,
        "{hip} centre-of-mass pixels in {square:?}"
    );
    let right = RectPx::new(
        views[2].rect.x,
        0.0,
        W as f32 - views[2].rect.x,
        H as f32 - 30.0,
    );
    assert_eq!(
        count(&right, rgb(orbitscope::systems::devil_stick::view::STICK)),
        0
    );
    // Closed-loop multipliers in red where they are, open-loop ones in blue.
    let c = f.controller.as_ref().unwrap();
    let mult = &views[3];
    let m = c.closed_loop_multipliers[0];
    let (x, y) = project_to_px(mult, Vec3::new(m[0] as f32, m[1] as f32, 0.0)).unwrap();
    assert_eq!(
        px(x, y),
        rgb(palette::MULTIPLIER),
        "closed-loop λ at ({x}, {y})"
    );
    // (The open-loop ones sit on the unit circle and the real axis, whose lines are drawn over
    // the discs: look inside the disc, off both lines.)
    let m = c.open_loop_multipliers[0];
    let (x, y) = project_to_px(
        mult,
        Vec3::new(m[0] as f32 - 0.035, m[1] as f32 + 0.035, 0.0),
    )
    .unwrap();
    assert_eq!(px(x, y), rgb(palette::FIELD), "open-loop λ at ({x}, {y})");
    // The transverse state is drawn (live colour) and decays: its last point is below the
    // first in the plot.
    let tv = &views[4];
    assert!(count(&tv.rect, rgb(palette::LIVE)) > 50);
    let first = f.history.first().unwrap();
    let last = f.history.last().unwrap();
    assert!(first.t_s == 0.0, "the history reaches back to the start");
    assert!(
        last.transverse_norm < 0.1 * first.transverse_norm,
        "{:e} → {:e}",
        first.transverse_norm,
        last.transverse_norm
    );
    // Rendering is a function of the snapshot: the same frame again is the same image.
    let (again, _) = app.render(&mut model, &snap, snap.t_s).unwrap();
    assert!(again == rgba);
}

#[test]
fn screenshot_of_the_stick_scenario_runs_from_a_config() {
    let config = orbitscope::app::window::open_scenario("devil-stick").unwrap();
    assert_eq!(config.scenario, orbitscope::systems::devil_stick::SCENARIO);
    // The file's values are the defaults (its guess of d0 is ρπ to 7 digits).
    let mut from_file = config
        .systems
        .get::<orbitscope::systems::devil_stick::StickConfig>()
        .scenario;
    assert!((from_file.spec.contact_offset_guess_m - 0.01 * std::f64::consts::PI).abs() < 1e-7);
    from_file.spec.contact_offset_guess_m = StickScenario::default().spec.contact_offset_guess_m;
    assert_eq!(from_file, StickScenario::default());
    let snap = snapshot_at(config, 1.1).unwrap();
    let f = snap.stick().expect("stick frame");
    assert!(!f.dropped, "{:?}", snap.status);
    assert_eq!(f.revolution, 2);
    // On the cycle (no perturbation), x⊥ stays at the integration noise.
    assert!(f.transverse_norm < 1e-6, "{:e}", f.transverse_norm);
}

#[test]
fn worker_keeps_answering_while_the_stick_is_planned_and_publishes_the_plan_paused() {
    let config = SessionConfig {
        playing: false,
        ..stick_config()
    };
    let worker = WorkerHandle::spawn(config, Arc::new(|| {})).unwrap();
    let wait = Duration::from_secs(60);
    let first = worker
        .wait_for(wait, |s| s.stick().is_some())
        .unwrap()
        .expect("a first snapshot");
    // The first snapshot comes at once, with the plan (a few tenths of a second) under way;
    // the answer to a command, milliseconds later, must come while it still is.
    assert!(first.stick().is_some_and(|f| f.planning));
    let (latency, answer) = common::speed_answer(&worker);
    assert!(
        latency < Duration::from_millis(1000) && answer.stick().is_some_and(|f| f.planning),
        "answered after {latency:?}, still planning: {:?}",
        answer.stick().map(|f| f.planning)
    );
    let done = worker
        .wait_for(wait, |s| s.stick().is_some_and(|f| f.cycle.is_some()))
        .unwrap()
        .expect("the plan is published while paused");
    assert!(!done.playing && !done.stick().unwrap().planning);
}

#[test]
fn rendered_phase_portrait_puts_the_cycle_where_its_states_are() {
    const W: u32 = 1280;
    const H: u32 = 720;
    // On the cycle (no perturbation), a quarter revolution in.
    let mut s = stick_session();
    run_ticks(&mut s, 0.125);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    let cycle = f.cycle.as_ref().unwrap();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(orbitscope::systems::devil_stick::SCENARIO, 1.0);
    // The live trajectory lies under the cycle here; without it the cycle's colours show.
    model.scene.layers.history = false;
    let (rgba, _) = app.render(&mut model, &snap, snap.t_s).expect("render");
    // The pixel that contains the point (the curves are 1.5 px wide).
    let px = |x: f32, y: f32| common::pixel(&rgba, W, x, y);
    let rgb = common::rgb;
    let phase = &app.draw_list().viewports[1];
    // Three quarters of the way round: (φ, φ̇) in blue, (θ, θ̇) in pink.
    let x = cycle.cycle[cycle.cycle.len() * 3 / 4];
    for (q, dq, color) in [
        (x[2], x[5], palette::CYCLE_Q1),
        (x[1], x[4], palette::CYCLE_Q2),
    ] {
        let (u, v) = project_to_px(phase, Vec3::new(q as f32, dq as f32, 0.0)).unwrap();
        assert!(phase.rect.contains(u, v));
        assert_eq!(px(u, v), rgb(color), "cycle at ({q}, {dq}) → ({u}, {v})");
    }
    // γ+ at φ = 0 (red) and γ− at φ = 2π (orange), away from the curves at the view's top.
    let top = phase.rect.y + 0.1 * phase.rect.h;
    for (phi, color) in [
        (0.0f32, palette::NORMAL),
        (std::f32::consts::TAU, palette::SWING_LEG),
    ] {
        let (u, _) = project_to_px(phase, Vec3::new(phi, 0.0, 0.0)).unwrap();
        assert_eq!(px(u, top), rgb(color), "γ line at φ = {phi}");
    }
}

#[test]
fn forces_view_draws_the_nominal_forces_and_the_cone() {
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut s = stick_session();
    s.apply(Command::SetPerturbation {
        dx: default_dx().to_vec(),
    });
    s.apply(Command::Reset);
    run_ticks(&mut s, 1.0);
    let snap = s.snapshot();
    let f = snap.stick().unwrap();
    let cycle = f.cycle.as_ref().unwrap();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(orbitscope::systems::devil_stick::SCENARIO, 1.0);
    model.scene.picture = Some(orbitscope::systems::devil_stick::view::FORCES_PICTURE);
    model.scene.layers.legends = false;
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    if let Ok(p) = std::env::var("ORBITSCOPE_TEST_PNG") {
        orbitscope::render::offscreen::write_png(std::path::Path::new(&p), [W, H], &rgba).unwrap();
    }
    let view = &app.draw_list().viewports[4];
    assert_eq!(view.frame, Some(layout.reduced));
    let px = |x: f32, y: f32| common::pixel(&rgba, W, x, y);
    let rgb = common::rgb;
    // The nominal Fn* (red) and Ft* (blue) where the cycle's samples put them (a third of the
    // way round, clear of φ = 0 where the live squares pile up after each reset).
    let k = cycle.cycle.len() / 3;
    let (phi, force) = (cycle.cycle[k][2], cycle.forces_n[k]);
    for (value, color) in [(force[1], palette::NORMAL), (force[0], palette::FIELD)] {
        let (u, v) = project_to_px(view, Vec3::new(phi as f32, value as f32, 0.0)).unwrap();
        assert!(view.rect.contains(u, v));
        assert_eq!(
            px(u, v),
            rgb(color),
            "force {value} N at φ = {phi} → ({u}, {v})"
        );
    }
    // The nominal forces lie inside the cone they are drawn against.
    let mu = f.params.friction_coeff;
    assert!(cycle.forces_n.iter().all(|f| f[0].abs() <= mu * f[1]));
}
