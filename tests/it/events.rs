//! Event location, resets and typed failures of the hybrid core on systems with known answers.

use nalgebra::{Matrix1, Vector1, Vector2};
use orbitscope::dynamics::{
    CrossingDirection, GuardInfo, GuardKind, HybridSim, HybridSystem, SimError, SimOptions,
    StepError, Variational,
};
use orbitscope::models::test_models::{BouncingBall, Oscillator};

#[test]
fn oscillator_crossing_is_located_to_1e_12() {
    // x = cos t reaches 0.5 at t = π/3.
    let osc = Oscillator {
        omega_rad_s: 1.0,
        level_m: 0.5,
    };
    let mut sim = HybridSim::new(&osc, 0.0, Vector2::new(1.0, 0.0), SimOptions::default()).unwrap();
    let ev = sim.advance(10.0).unwrap().expect("the wall is hit");
    let t_exact = std::f64::consts::FRAC_PI_3;
    assert!(
        (ev.t_s - t_exact).abs() <= 1e-12,
        "t error {:e}",
        ev.t_s - t_exact
    );
    assert!(osc.guard(0, &ev.pre).abs() <= 1e-12);
    assert_eq!(ev.post[1], -ev.pre[1]);
    // After the elastic reflection x(t) = cos(t − 2π/3): it rises to 1 at t = 2π/3 and falls
    // back to 0.5 at t = π. The reset leaves the state on the wall; it must not fire again there.
    let ev2 = sim.advance(10.0).unwrap().expect("second hit");
    assert!(
        (ev2.t_s - std::f64::consts::PI).abs() <= 1e-11,
        "second hit at {}",
        ev2.t_s
    );
}

#[test]
fn a_run_continued_just_before_a_crossing_fires_it_at_once() {
    // A simulation cut within event_tol before a bounce (as the app's real-time ticks can be)
    // and continued from there: the bounce fires at the start, it is not taken for Zeno
    // behaviour of a reset that left the state on the guard.
    let ball = BouncingBall {
        gravity_m_s2: 9.81,
        restitution: 0.8,
    };
    for h0 in [1e-13, 0.0, -1e-13] {
        let mut sim =
            HybridSim::new(&ball, 2.0, Vector2::new(h0, -3.0), SimOptions::default()).unwrap();
        let ev = sim
            .advance(10.0)
            .unwrap_or_else(|e| panic!("h0 = {h0:e}: {e}"))
            .expect("the bounce");
        assert!(ev.t_s - 2.0 <= 1e-12, "h0 = {h0:e}: bounce at {}", ev.t_s);
        assert!((ev.post[1] - 2.4).abs() < 1e-9, "{:?}", ev.post);
        // The next bounce is a full flight later: 2 · 2.4 / g.
        let ev2 = sim.advance(10.0).unwrap().unwrap();
        assert!((ev2.t_s - ev.t_s - 4.8 / 9.81).abs() < 1e-10, "{}", ev2.t_s);
    }
}

#[test]
fn falling_ball_crossing_time_is_analytic_and_bounces_do_not_refire() {
    let ball = BouncingBall {
        gravity_m_s2: 9.81,
        restitution: 0.8,
    };
    let h0 = 1.3;
    let mut sim = HybridSim::new(&ball, 0.0, Vector2::new(h0, 0.0), SimOptions::default()).unwrap();
    let t1 = (2.0 * h0 / 9.81).sqrt();
    let ev = sim.advance(100.0).unwrap().unwrap();
    assert!((ev.t_s - t1).abs() <= 1e-12, "{:e}", ev.t_s - t1);
    // Next bounces: flight times 2 e^k v1 / g.
    let v1 = 9.81 * t1;
    let mut t_expect = t1;
    for k in 1..6 {
        t_expect += 2.0 * 0.8f64.powi(k) * v1 / 9.81;
        let ev = sim.advance(100.0).unwrap().unwrap();
        assert!(
            (ev.t_s - t_expect).abs() <= 1e-11,
            "bounce {k}: {} vs {}",
            ev.t_s,
            t_expect
        );
    }
}

#[test]
fn zeno_bouncing_is_a_typed_error() {
    let ball = BouncingBall {
        gravity_m_s2: 9.81,
        restitution: 0.5,
    };
    let mut sim =
        HybridSim::new(&ball, 0.0, Vector2::new(1.0, 0.0), SimOptions::default()).unwrap();
    let err = loop {
        match sim.advance(10.0) {
            Ok(Some(_)) => continue,
            Ok(None) => panic!("reached the end time: the Zeno point is at ~1.36 s"),
            Err(e) => break e,
        }
    };
    assert!(matches!(err, SimError::Zeno { .. }), "got {err}");
    // The accumulation time of the bounces is t1 (1 + 2e/(1−e)) = 3 t1.
    let t_zeno = 3.0 * (2.0f64 / 9.81).sqrt();
    let SimError::Zeno { t_s, .. } = err else {
        unreachable!()
    };
    assert!(
        (t_s - t_zeno).abs() < 1e-4,
        "stopped at {t_s}, Zeno point {t_zeno}"
    );
}

/// ẋ = x² blows up at t = 1/x0.
struct BlowUp;
const NO_GUARDS: [GuardInfo; 0] = [];
impl HybridSystem<1> for BlowUp {
    fn field(&self, _t: f64, x: &Vector1<f64>) -> Vector1<f64> {
        Vector1::new(x[0] * x[0])
    }
    fn field_jacobian(&self, _t: f64, x: &Vector1<f64>) -> Matrix1<f64> {
        Matrix1::new(2.0 * x[0])
    }
    fn guards(&self) -> &[GuardInfo] {
        &NO_GUARDS
    }
    fn guard(&self, _i: usize, _x: &Vector1<f64>) -> f64 {
        1.0
    }
    fn guard_gradient(&self, _i: usize, _x: &Vector1<f64>) -> Vector1<f64> {
        Vector1::zeros()
    }
    fn reset(&self, _i: usize, x: &Vector1<f64>) -> Vector1<f64> {
        *x
    }
    fn reset_jacobian(&self, _i: usize, _x: &Vector1<f64>) -> Matrix1<f64> {
        Matrix1::identity()
    }
}

#[test]
fn finite_time_blow_up_is_a_typed_error() {
    let mut sim = HybridSim::new(&BlowUp, 0.0, Vector1::new(1.0), SimOptions::default()).unwrap();
    let err = sim.advance(2.0).unwrap_err();
    assert!(
        matches!(
            err,
            SimError::Step(StepError::StepSizeCollapse { .. } | StepError::NonFinite { .. })
                | SimError::MaxSteps { .. }
        ),
        "got {err}"
    );
    // It stops at the blow-up time, to integrator accuracy.
    assert!((sim.t() - 1.0).abs() < 1e-9, "t = {}, err = {err}", sim.t());
}

/// Constant acceleration 2 with a terminal guard x + 0.25 that may fire either way.
struct Tangent;
const TANGENT_GUARD: [GuardInfo; 1] = [GuardInfo {
    name: "touch",
    direction: CrossingDirection::Either,
    kind: GuardKind::Terminal,
}];
impl HybridSystem<2> for Tangent {
    fn field(&self, _t: f64, x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(x[1], 2.0)
    }
    fn field_jacobian(&self, _t: f64, _x: &Vector2<f64>) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::new(0.0, 1.0, 0.0, 0.0)
    }
    fn guards(&self) -> &[GuardInfo] {
        &TANGENT_GUARD
    }
    fn guard(&self, _i: usize, x: &Vector2<f64>) -> f64 {
        x[0] + 0.25
    }
    fn guard_gradient(&self, _i: usize, _x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(1.0, 0.0)
    }
    fn reset(&self, _i: usize, x: &Vector2<f64>) -> Vector2<f64> {
        *x
    }
    fn reset_jacobian(&self, _i: usize, _x: &Vector2<f64>) -> nalgebra::Matrix2<f64> {
        nalgebra::Matrix2::identity()
    }
}

#[test]
fn terminal_guard_with_either_direction_stops_with_its_name() {
    // x(t) = 0.5 − 2t + t², so the guard x + 0.25 = (t − 1)² − 0.25 falls through 0 at t = 0.5.
    let mut sim = HybridSim::new(
        &Tangent,
        0.0,
        Vector2::new(0.5, -2.0),
        SimOptions::default(),
    )
    .unwrap();
    match sim.advance(3.0) {
        Err(SimError::Terminal { guard, t_s, .. }) => {
            assert_eq!(guard, "touch");
            assert!((t_s - 0.5).abs() <= 1e-12, "{t_s}");
        }
        other => panic!("expected a terminal event, got {other:?}"),
    }
}

#[test]
fn saltation_maps_the_transition_matrix_of_a_wall_bounce() {
    // Elastic ball from height h: after one bounce at t1 the flow is x(t) for t > t1 with
    // ∂x(t)/∂x0 known in closed form; compare with the variational integration at t = 1.5 t1.
    let ball = BouncingBall {
        gravity_m_s2: 9.81,
        restitution: 1.0,
    };
    let h0 = 1.0;
    let s0 = Variational::identity_at(Vector2::new(h0, 0.0));
    let t1 = (2.0 * h0 / 9.81).sqrt();
    let t_end = 1.5 * t1;
    let mut sim = HybridSim::new(&ball, 0.0, s0, SimOptions::default()).unwrap();
    assert!(sim.advance(t_end).unwrap().is_some());
    assert!(sim.advance(t_end).unwrap().is_none());
    let phi = sim.state().phi;
    // Finite differences of the whole hybrid flow.
    let flow = |x0: Vector2<f64>| {
        let mut s = HybridSim::new(&ball, 0.0, x0, SimOptions::default()).unwrap();
        while s.advance(t_end).unwrap().is_some() {}
        *s.state()
    };
    for j in 0..2 {
        let mut e = Vector2::zeros();
        e[j] = 1e-5;
        let col = (flow(Vector2::new(h0, 0.0) + e) - flow(Vector2::new(h0, 0.0) - e)) / 2e-5;
        for i in 0..2 {
            assert!(
                (phi[(i, j)] - col[i]).abs() < 1e-7,
                "Φ[{i},{j}] = {} vs fd {}",
                phi[(i, j)],
                col[i]
            );
        }
    }
}

/// Loose tolerances and a long first step: steps much longer than the dip below the wall.
fn loose() -> SimOptions {
    let mut o = SimOptions::with_tol(1e-5);
    o.integrator.first_step_s = Some(0.5);
    o
}

#[test]
fn a_dip_through_the_guard_inside_one_step_is_not_missed() {
    // x = cos t dips below −0.999 for |t − π| < acos(0.999) ≈ 0.0447 s: a step of the loose
    // integrator spans the whole dip, with x above the wall at both of its ends.
    let osc = Oscillator {
        omega_rad_s: 1.0,
        level_m: -0.999,
    };
    let mut sim = HybridSim::new(&osc, 0.0, Vector2::new(1.0, 0.0), loose()).unwrap();
    let ev = sim
        .advance(4.0)
        .unwrap()
        .expect("the wall is hit inside a step");
    // On the wall, first crossing. At this tolerance the trajectory's amplitude is off by
    // ~1e-5, which moves the entry into the shallow dip by ~1e-4 s.
    assert!(osc.guard(0, &ev.pre).abs() <= 1e-12);
    let t_exact = std::f64::consts::PI - 0.999f64.acos();
    assert!(
        (ev.t_s - t_exact).abs() < 1e-3,
        "hit at {} instead of {t_exact}",
        ev.t_s
    );
    assert!(ev.pre[1] < 0.0, "entering the wall, not leaving it");
}

#[test]
fn a_tangential_touch_is_a_grazing_error() {
    // The oscillator's lowest point lies 1e-10 above the wall, within event_tol = 1e-9, and
    // between two step ends (a long first step; tolerance 1e-12 keeps the amplitude exact).
    let osc = Oscillator {
        omega_rad_s: 1.0,
        level_m: -1.0 - 1e-10,
    };
    let opts = SimOptions {
        event_tol: 1e-9,
        ..SimOptions::default()
    };
    let mut sim = HybridSim::new(&osc, 0.0, Vector2::new(1.0, 0.0), opts).unwrap();
    match sim.advance(4.0) {
        Err(SimError::Grazing { guard, t_s, .. }) => {
            assert_eq!(guard, "wall");
            assert!((t_s - std::f64::consts::PI).abs() < 1e-4, "at {t_s}");
        }
        other => panic!("expected a grazing error, got {other:?}"),
    }
}
