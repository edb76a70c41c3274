//! The lecture's toy system in the app: the live run against the closed-form return map
//! v ↦ v sin v, the semi-stability a class can watch (a start above creeps back along the
//! second-order prediction, a start below drifts away), "step" at the resets, the descriptor's
//! checks, switching to and from the walker, and the rendered views where the data put them.

use crate::common;

use glam::Vec3;
use orbitscope::app::OffscreenApp;
use orbitscope::app::ui::UiModel;
use orbitscope::render::draw::project_to_px;
use orbitscope::render::scene::palette;
use orbitscope::seam::{Command, SessionConfig, StatusLevel};
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::toy::model::ToySystem;
use orbitscope::systems::toy::view::{predicted_distances, return_map_box};
use orbitscope::systems::toy::{ToyFrame, ToySettings};

fn toy_session(settings: ToySettings) -> Session {
    Session::new(SessionConfig {
        scenario: orbitscope::systems::toy::SCENARIO,
        systems: orbitscope::seam::SystemConfigs::default().with(settings),
        playing: true,
        ..SessionConfig::default()
    })
}

fn toy(s: &mut Session) -> ToyFrame {
    s.snapshot()
        .frame::<ToyFrame>()
        .expect("the toy's frame")
        .clone()
}

/// Runs in the app's 60 Hz ticks for `t_s` seconds.
fn run_ticks(s: &mut Session, t_s: f64) {
    for _ in 0..(t_s * 60.0).round() as usize {
        s.advance(1.0 / 60.0);
    }
}

#[test]
fn live_iterates_are_the_return_map_and_a_start_above_creeps_back() {
    let mut s = toy_session(ToySettings::default());
    let f = toy(&mut s);
    assert_eq!(f.cycles.len(), 4, "cycles n = 0..=3 planned");
    let c = f.cycle().unwrap().clone();
    // The planner's v* against the closed form (the root is double: ~1e-8 is its accuracy).
    assert!((c.v_star - ToySystem::cycle_velocity(1)).abs() < 1e-6);
    assert!(
        (c.multiplier - 1.0).abs() < 1e-5,
        "P′(v*) = {}",
        c.multiplier
    );
    // P″(v*) = 2 cos v* − v* sin v* = −v* at v* = 2πn + π/2.
    assert!((c.second_derivative + c.analytic).abs() < 1e-3);

    run_ticks(&mut s, 12.0 * std::f64::consts::PI + 0.1);
    let f = toy(&mut s);
    assert_eq!(f.resets, 12);
    assert!(!f.stopped);
    // Second route: the closed-form map from the same start.
    let mut v = c.v_star + 0.05;
    assert!((f.iterates[0] - v).abs() < 1e-15);
    for (k, &vk) in f.iterates.iter().enumerate().skip(1) {
        v = ToySystem::return_map(v);
        assert!((vk - v).abs() < 1e-7, "reset {k}: live {vk}, v sin v {v}");
    }
    // Above the cycle: the distance falls monotonically, stays positive, and follows the
    // second-order prediction e_{k+1} = e_k + ½P″e_k² to its third-order error.
    let e: Vec<f64> = f.iterates.iter().map(|v| v - c.v_star).collect();
    let pred = predicted_distances(&f);
    for k in 1..e.len() {
        assert!(0.0 < e[k] && e[k] < e[k - 1], "e = {e:?}");
        assert!(
            (e[k] - pred[k]).abs() < 0.05 * e[k],
            "reset {k}: {} vs predicted {}",
            e[k],
            pred[k]
        );
    }
    // Algebraic, not geometric: e_k ≈ 2/(v* k) once k e_0 v*/2 ≫ 1 — after 12 resets the
    // distance has fallen by only about 4, where a multiplier 0.9 would give 3.5 already and
    // 0.5 a factor 4096.
    let fall = e[0] / e[12];
    assert!((3.0..6.0).contains(&fall), "fell by {fall}");
}

#[test]
fn a_start_below_drifts_away_and_leaving_the_domain_is_said() {
    let mut s = toy_session(ToySettings {
        cycle_n: 1,
        perturbation_rad_s: -0.05,
    });
    let v_star = toy(&mut s).cycle().unwrap().v_star;
    run_ticks(&mut s, 40.0);
    let snap = s.snapshot();
    let f = snap.frame::<ToyFrame>().unwrap();
    let e: Vec<f64> = f.iterates.iter().map(|v| v - v_star).collect();
    // Down and away from the cycle, faster and faster, until the reset sends θ̇+ below zero.
    for k in 1..e.len() {
        assert!(e[k] < e[k - 1], "e = {e:?}");
    }
    assert!(f.stopped && snap.stopped() && !snap.playing);
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(
        snap.status.text.contains("≤ 0") && snap.status.text.contains("θ < 0"),
        "{}",
        snap.status.text
    );
    assert!(*f.iterates.last().unwrap() <= 0.0);
    // Reset recovers.
    s.apply(Command::Reset);
    s.apply(Command::Play);
    let snap = s.snapshot();
    assert!(!snap.stopped() && snap.playing && snap.t_s == 0.0);
}

#[test]
fn step_stops_at_each_reset_half_a_period_apart() {
    let mut s = toy_session(ToySettings::default());
    s.apply(Command::Pause);
    let v0 = toy(&mut s).iterates[0];
    for k in 1..=3 {
        s.apply(Command::StepOnce);
        let snap = s.snapshot();
        let f = snap.frame::<ToyFrame>().unwrap();
        // Each arc of θ̈ + θ = 0 from θ = 0 back to θ = 0 takes exactly π.
        assert!(
            (snap.t_s - k as f64 * std::f64::consts::PI).abs() < 1e-8,
            "t = {}",
            snap.t_s
        );
        assert!(f.state[0].abs() < 1e-8, "θ = {}", f.state[0]);
        assert_eq!(f.resets, k - 1, "held before the jump");
        assert!(
            snap.status.text.contains("just before"),
            "{}",
            snap.status.text
        );
        let v_before = *f.iterates.last().unwrap();
        assert!((f.state[1] + v_before).abs() < 1e-7, "θ̇− = −v");
        s.apply(Command::StepOnce);
        let f = toy(&mut s);
        assert_eq!(f.resets, k);
        assert!((f.state[1] - ToySystem::return_map(v_before)).abs() < 1e-7);
    }
    assert!(v0 > 0.0);
}

#[test]
fn the_descriptor_refuses_what_the_toy_does_not_take() {
    let mut s = toy_session(ToySettings::default());
    let before = toy(&mut s);
    for (cmd, says) in [
        (
            Command::Kick { dx: vec![0.1, 0.2] },
            "2 values given, 1 expected (δv)",
        ),
        (
            Command::SetPerturbation { dx: vec![f64::NAN] },
            "not a finite number",
        ),
        (Command::SetPerturbation { dx: vec![3.0] }, "outside -1..1"),
        (
            Command::SetParameter {
                name: "cycle",
                value: 7.0,
            },
            "outside 0..3",
        ),
        (
            Command::SetParameter {
                name: "slope",
                value: 0.1,
            },
            "toy has no parameter slope",
        ),
    ] {
        s.apply(cmd.clone());
        let snap = s.snapshot();
        assert_eq!(snap.status.level, StatusLevel::Error, "{cmd:?}");
        assert!(
            snap.status.text.contains(says),
            "{cmd:?}: {}",
            snap.status.text
        );
    }
    // The walker's commands are answered, not applied.
    s.apply(Command::SetGains {
        q: vec![1.0; 3],
        r: vec![1.0],
    });
    assert!(
        s.snapshot()
            .status
            .text
            .contains("belongs to another scenario")
    );
    let after = toy(&mut s);
    assert_eq!(after.perturbation, before.perturbation);
    assert_eq!(after.cycle_n, before.cycle_n);
    // A good one goes through: cycle n = 3 restarts next to it.
    s.apply(Command::SetParameter {
        name: "cycle",
        value: 3.0,
    });
    let f = toy(&mut s);
    assert_eq!(f.cycle_n, 3);
    assert!((f.iterates[0] - (ToySystem::cycle_velocity(3) + 0.05)).abs() < 1e-6);
}

#[test]
fn switching_to_the_toy_and_back_resumes_the_walker_and_starts_the_toy_clean() {
    let mut s = Session::new(SessionConfig::default());
    let te = s.snapshot().walker().gait.clone().unwrap().period_s;
    run_ticks(&mut s, 1.0);
    s.apply(Command::SetScenario(orbitscope::systems::toy::SCENARIO));
    let snap = s.snapshot();
    assert_eq!(snap.scenario, orbitscope::systems::toy::SCENARIO);
    assert!(snap.frame::<ToyFrame>().is_some() && snap.t_s == 0.0);
    run_ticks(&mut s, 4.0);
    assert_eq!(toy(&mut s).resets, 1);
    s.apply(Command::SetScenario(orbitscope::systems::compass::PASSIVE));
    let snap = s.snapshot();
    // The same gait, no new solve, restarted on it.
    assert_eq!(snap.walker().gait.as_ref().unwrap().period_s, te);
    assert_eq!(snap.walker().gait_solves, 1);
    assert_eq!(snap.t_s, 0.0);
    // A pick from the menu starts clean: the toy's own file's perturbation, not the one
    // left behind (issue 35: a leftover offset applied at the next reset).
    s.apply(Command::SetScenario(orbitscope::systems::toy::SCENARIO));
    s.apply(Command::SetPerturbation { dx: vec![-0.02] });
    let perturbation = |s: &Session| {
        s.config()
            .systems
            .get::<orbitscope::systems::toy::ToySettings>()
            .perturbation_rad_s
    };
    assert_eq!(perturbation(&s), -0.02);
    s.apply(Command::SetScenario(orbitscope::systems::compass::PASSIVE));
    s.apply(Command::SetScenario(orbitscope::systems::toy::SCENARIO));
    let own = orbitscope::scenario::load("toy")
        .unwrap()
        .config::<orbitscope::systems::toy::ToySettings>()
        .perturbation_rad_s;
    assert_ne!(own, -0.02);
    assert_eq!(perturbation(&s), own);
}

#[test]
fn rendered_toy_views_are_where_the_data_put_them() {
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut s = toy_session(ToySettings::default());
    run_ticks(&mut s, 10.0);
    let snap = s.snapshot();
    let f = snap.frame::<ToyFrame>().unwrap().clone();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(orbitscope::systems::toy::SCENARIO, 1.0);
    // (The legends have their own test, tests/it/axes.rs.)
    model.scene.layers.legends = false;
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    assert_eq!(views.len(), 5);
    assert_eq!(views[0].frame, Some(layout.mechanism));
    let px = |x: f32, y: f32| {
        assert!(
            (0.0..W as f32).contains(&x) && (0.0..H as f32).contains(&y),
            "({x}, {y}) off the image"
        );
        common::pixel(&rgba, W, x.round(), y.round())
    };
    let near = |x: f32, y: f32, c: [u8; 3], tol: i32| {
        (-2..=2).any(|dx| {
            (-2..=2).any(|dy| {
                let p = px(x + dx as f32, y + dy as f32);
                (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= tol)
            })
        })
    };
    // The (θ, θ̇) plane: the chosen cycle's arc passes (v*, 0) (under the live run, green) and
    // the other cycles' arcs are grey; the current state has its black cross.
    let v_star = f.cycle().unwrap().v_star as f32;
    let (x, y) = project_to_px(&views[0], Vec3::new(v_star, 0.0, 0.0)).unwrap();
    assert!(
        near(x, y, common::rgb(palette::LIVE), 40)
            || near(x, y, common::rgb(palette::CYCLE_Q1), 40),
        "no cycle at (v*, 0): {:?}",
        px(x, y)
    );
    let (x, y) = project_to_px(
        &views[0],
        Vec3::new(f.state[0] as f32, f.state[1] as f32, 0.0),
    )
    .unwrap();
    assert!(near(x, y, common::rgb(palette::CURRENT), 40), "no cursor");
    // The return map: its curve at v* − 0.3 (40 px below the diagonal) and the fixed point's red
    // dot on the diagonal at (v*, v*).
    assert_eq!(views[1].frame, Some(layout.phase));
    let [lo, hi, ..] = return_map_box(&f);
    assert!(lo < v_star && v_star < hi);
    let a = v_star - 0.3;
    let (x, y) = project_to_px(&views[1], Vec3::new(a, a * a.sin(), 0.0)).unwrap();
    assert!(
        near(x, y, common::rgb(palette::CYCLE_Q1), 40),
        "no map at {a}"
    );
    let (x, y) = project_to_px(&views[1], Vec3::new(v_star, v_star, 0.0)).unwrap();
    assert!(
        near(x, y, common::rgb(palette::MULTIPLIER), 40)
            || near(x, y, common::rgb(palette::CURRENT), 40),
        "no fixed point at (v*, v*): {:?}",
        px(x, y)
    );
    // The distance view: each iterate's green dot at (k, v_k − v*).
    for (k, v) in f.iterates.iter().enumerate() {
        let (x, y) = project_to_px(
            &views[2],
            Vec3::new(k as f32, (v - f64::from(v_star)) as f32, 0.0),
        )
        .unwrap();
        assert!(near(x, y, common::rgb(palette::LIVE), 40), "iterate {k}");
    }
    // No walker anywhere.
    let leg = common::rgb(palette::STANCE_LEG);
    let legs = rgba
        .chunks(4)
        .filter(|p| (0..3).all(|i| (p[i] as i32 - leg[i] as i32).abs() <= 8))
        .count();
    assert_eq!(legs, 0, "stance-leg pixels in the toy's views");
}
