//! Hybrid transverse LQR on the actuated compass past the period-doubling slope: the periodic
//! Riccati solution, the closed-loop linear monodromy, and the nonlinear walker contracting at
//! the predicted rate (open loop leaving the unstable gait).

use orbitscope::methods::lqr::{HybridLqrProblem, LqrError, solve_periodic_riccati};
use orbitscope::systems::compass::lqr::{LqrWeights, design, walk_controlled};
use orbitscope::systems::compass::model::{CompassParams, CompassState};

#[test]
fn lqr_stabilizes_the_unstable_gait_at_the_predicted_rate() {
    let p = CompassParams::default().with_slope_rad(4.6f64.to_radians());
    let d = design(&p, LqrWeights::default()).expect("design");
    // The open-loop monodromy of the transverse linearization has the gait's multipliers.
    for (a, b) in d
        .riccati
        .open_loop_multipliers
        .iter()
        .zip(&d.gait.multipliers)
    {
        assert!((a - b).norm() < 1e-6, "{a} vs {b}");
    }
    assert!(
        d.gait.spectral_radius() > 1.0,
        "unstable past the period doubling"
    );
    // The smooth gain series used on the nonlinear walker follows the sampled K(τ).
    let fb = orbitscope::systems::compass::lqr::TransverseFeedback::new(&d, true);
    let kmax = d
        .riccati
        .k
        .iter()
        .map(|k| k.abs().max())
        .fold(0.0, f64::max);
    for x in d.linearization.states.iter().step_by(37) {
        let sampled = fb.gain_sampled(x[0]);
        for j in 0..3 {
            let series = d.gain_series[j].eval(x[0]);
            assert!(
                (series - sampled[j]).abs() < 1e-4 * kmax,
                "K_{j} at θ = {}",
                x[0]
            );
        }
    }
    let rho = d.riccati.closed_loop_radius();
    assert!(rho < 0.5, "closed-loop ρ = {rho}");
    assert!(d.riccati.periodicity_residual < 1e-10);
    for dx in [
        CompassState::new(0.01, 0.0, -0.01, 0.0), // positions (on Γ+)
        CompassState::new(0.0, 0.02, 0.0, -0.05), // velocities
        CompassState::new(0.005, -0.02, -0.005, 0.04), // both
    ] {
        let x0 = d.gait.fixed_point + dx;
        let closed = walk_controlled(&d, &x0, 25, true);
        assert!(closed.failure.is_none(), "{:?}", closed.failure);
        let c = closed.contraction(2).expect("contraction measured");
        assert!(
            (c - rho).abs() < 0.1 * rho,
            "measured {c} vs predicted {rho}"
        );
        assert!(*closed.distances.last().unwrap() < 1e-9);
        assert!(closed.max_torque_nm[0] < d.weights.max_torque_nm);
        // Open loop from the same start: it does not return to the period-1 gait.
        let open = walk_controlled(&d, &x0, 25, false);
        let last = open.distances.last().copied().unwrap_or(f64::INFINITY);
        assert!(
            open.failure.is_some() || last > 1e-3,
            "open loop ended at {last:e}"
        );
    }
}

#[test]
fn riccati_reports_bad_problems() {
    use nalgebra::{Matrix1, Matrix3, SMatrix};
    // No input and an unstable jump: not stabilizable.
    let n = 101;
    let prob = HybridLqrProblem::<3, 1> {
        tau_s: (0..n).map(|k| k as f64 * 0.01).collect(),
        a: vec![Matrix3::zeros(); n],
        b: vec![SMatrix::<f64, 3, 1>::zeros(); n],
        jump: Matrix3::from_diagonal(&nalgebra::Vector3::new(1.5, 0.5, 0.5)),
        q: Matrix3::identity(),
        r: Matrix1::new(1.0),
        q_jump: Matrix3::identity(),
    };
    assert!(matches!(
        solve_periodic_riccati(&prob, 1e-12, 5000),
        Err(LqrError::NotStabilizable { .. })
    ));
    let mut bad = prob.clone();
    bad.tau_s.pop();
    assert!(matches!(
        solve_periodic_riccati(&bad, 1e-12, 10),
        Err(LqrError::Invalid(_))
    ));
    let mut bad_r = prob;
    bad_r.r = Matrix1::new(-1.0);
    assert!(matches!(
        solve_periodic_riccati(&bad_r, 1e-12, 10),
        Err(LqrError::Invalid(_))
    ));
}

/// The feedback's re-expanded functions (issue 18: the closed-loop walker evaluated its
/// degree-127 series ~250 times a step) agree with the series, and the closed loop walks the
/// same: torques to 1e-10 N·m along a perturbed walk, contraction to 1e-4.
#[test]
fn the_fast_feedback_is_the_series_feedback() {
    use orbitscope::systems::compass::lqr::{
        FAST_FEEDBACK_TOL, TransverseFeedback, design, walk_controlled, walk_with_feedback,
    };
    let p = orbitscope::systems::compass::model::CompassParams::default()
        .with_slope_rad(4.6f64.to_radians());
    let d = design(&p, Default::default()).unwrap();
    let f = &d.fast.functions;
    eprintln!("{} pieces, max deviations {:?}", f.pieces(), f.max_errors());
    assert!(f.pieces() < 4096, "the re-expansion needed the most pieces");
    let fb = TransverseFeedback::new(&d, true);
    let x0 = d.gait.fixed_point
        + orbitscope::systems::compass::model::CompassState::new(0.0, 0.02, 0.0, -0.05);
    // States along the cycle and off it (the walk from x0), and beyond the arc's ends.
    let mut worst: f64 = 0.0;
    for k in 0..=2000 {
        let s = k as f64 / 2000.0;
        let th = d.gait.fixed_point[0]
            + (d.gait.pre_impact[0] - d.gait.fixed_point[0]) * (1.2 * s - 0.1);
        let x = orbitscope::systems::compass::model::CompassState::new(
            th,
            x0[1] * (1.0 + 0.1 * s),
            -th - 0.1 * s,
            x0[3],
        );
        worst = worst.max((fb.torque(&x) - fb.torque_series(&x)).abs());
    }
    assert!(
        worst < 1e-10,
        "torque differs by {worst:e} N·m (tol {FAST_FEEDBACK_TOL:e} relative)"
    );
    // The nonlinear closed loop: the same contraction with either form (to 1e-4), and the
    // same distances to the gait after each step.
    let fast = walk_controlled(&d, &x0, 8, true);
    let slow = walk_with_feedback(&d, &TransverseFeedback::from_series(&d, true), &x0, 8);
    // Contraction over steps 1..5, where the distance (≥ 3e-7) is far above the integration
    // noise (~1e-9 at tolerance 1e-11: the last steps differ by that much either way).
    let rate = |d: &[f64]| (d[5] / d[1]).powf(0.25);
    let (rf, rs) = (rate(&fast.distances), rate(&slow.distances));
    eprintln!(
        "contraction fast {rf:.8}, series {rs:.8}, ρ = {:.6}",
        d.riccati.closed_loop_radius()
    );
    assert!((rf - rs).abs() < 1e-4, "{rf} vs {rs}");
    for (a, b) in fast.distances.iter().zip(&slow.distances) {
        assert!((a - b).abs() <= 1e-9 + 1e-6 * b, "{a} vs {b}");
    }
}

/// The Newton steps on P(Te−) (what every design uses) and the plain iteration of whole periods
/// (the second route) reach the same periodic solution: gains to 1e-10 relative, closed-loop
/// multipliers to 1e-10, both periodic to the tolerance — the Newton route in at most half the
/// sweeps. On the compass past the period doubling and on the devil stick.
#[test]
fn newton_steps_reach_the_plain_iterations_periodic_solution() {
    use nalgebra::SMatrix;
    use orbitscope::methods::lqr::{PeriodicRiccati, solve_periodic_riccati_by};
    fn compare<const N: usize, const M: usize>(
        what: &str,
        prob: &HybridLqrProblem<N, M>,
    ) -> (PeriodicRiccati<N, M>, PeriodicRiccati<N, M>) {
        let newton = solve_periodic_riccati_by(prob, 1e-12, 2000, None, true).expect(what);
        let plain = solve_periodic_riccati_by(prob, 1e-12, 2000, None, false).expect(what);
        let gain = newton
            .k
            .iter()
            .zip(&plain.k)
            .map(|(a, b)| (a - b).norm() / b.norm().max(1e-300))
            .fold(0.0, f64::max);
        assert!(gain < 1e-10, "{what}: gains differ by {gain:e}");
        for (a, b) in newton
            .closed_loop_multipliers
            .iter()
            .zip(&plain.closed_loop_multipliers)
        {
            assert!((a - b).norm() < 1e-10, "{what}: {a} vs {b}");
        }
        assert!(newton.periodicity_residual < 1e-11 && plain.periodicity_residual < 1e-11);
        assert!(
            2 * newton.periods <= plain.periods,
            "{what}: {} sweeps with Newton steps, {} plain",
            newton.periods,
            plain.periods
        );
        // A tighter tolerance takes the steps below the chord threshold too (the previous
        // sweep's closed-loop transition reused): the same solution, periodic to it.
        let tight = solve_periodic_riccati_by(prob, 1e-15, 2000, None, true).expect(what);
        let tight_gain = tight
            .k
            .iter()
            .zip(&plain.k)
            .map(|(a, b)| (a - b).norm() / b.norm().max(1e-300))
            .fold(0.0, f64::max);
        assert!(
            tight_gain < 1e-10,
            "{what}: tight gains differ by {tight_gain:e}"
        );
        assert!(tight.periodicity_residual < 1e-14, "{what}: {tight:?}");
        eprintln!(
            "{what}: {} sweeps with Newton steps ({} to 1e-15), {} plain; gains within {gain:.1e}",
            newton.periods, tight.periods, plain.periods
        );
        (newton, plain)
    }
    let p = CompassParams::default().with_slope_rad(4.6f64.to_radians());
    let d = design(&p, LqrWeights::default()).expect("design");
    let compass = orbitscope::systems::compass::lqr::lqr_problem(&d.linearization, &d.weights);
    compare("compass", &compass);

    use orbitscope::systems::devil_stick::control::{
        STICK_LQR_SAMPLES, StickLqrWeights, linearize,
    };
    use orbitscope::systems::devil_stick::model::StickParams;
    use orbitscope::systems::devil_stick::propeller::{PropellerSpec, plan_propeller};
    let plan = plan_propeller(&StickParams::default(), &PropellerSpec::default()).expect("plan");
    let lin = linearize(&plan, STICK_LQR_SAMPLES).expect("linearization");
    let w = StickLqrWeights::default();
    let stick = HybridLqrProblem::<5, 2> {
        tau_s: lin.tau_s.clone(),
        a: lin.a.clone(),
        b: lin.b.clone(),
        jump: lin.jump,
        q: SMatrix::<f64, 5, 5>::from_diagonal(&w.q.into()),
        r: SMatrix::<f64, 2, 2>::from_diagonal(&w.r.into()),
        q_jump: SMatrix::<f64, 5, 5>::from_diagonal(&w.q_jump.into()),
    };
    compare("devil stick", &stick);
}

/// One retune path for every transverse LQR (`methods::lqr::design_riccati`): new weights on a
/// design's own linearization, the Riccati sweeps started from its P(T), give the design from
/// scratch with those weights — the same periodic solution to the sweeps' 1e-12 (gains within
/// 1e-9, relative; the same closed-loop multipliers) in no more periods — for the compass's hip
/// torque, the torso biped's two motors, the devil stick's hands and a passive linkage gait's
/// hip motor.
#[test]
fn every_lqr_retunes_from_its_previous_solution_to_the_design_from_scratch() {
    use nalgebra::SMatrix;
    use orbitscope::methods::lqr::PeriodicRiccati;
    fn compare<const N: usize, const M: usize>(
        what: &str,
        warm: &PeriodicRiccati<N, M>,
        cold: &PeriodicRiccati<N, M>,
        before: &PeriodicRiccati<N, M>,
    ) {
        let rel = |a: &[SMatrix<f64, M, N>], b: &[SMatrix<f64, M, N>]| {
            a.iter()
                .zip(b)
                .map(|(x, y)| (x - y).norm() / y.norm().max(1e-300))
                .fold(0.0, f64::max)
        };
        let d = rel(&warm.k, &cold.k);
        assert!(d < 1e-9, "{what}: gains differ by {d:e} (relative)");
        for (a, b) in warm
            .closed_loop_multipliers
            .iter()
            .zip(&cold.closed_loop_multipliers)
        {
            assert!((a - b).norm() < 1e-9, "{what}: {a} vs {b}");
        }
        // The new weights changed the design.
        let moved = rel(&cold.k, &before.k);
        assert!(moved > 1e-3, "{what}: gains moved by {moved:e} only");
        // Never more periods (the Newton steps on P(T) take the compass's 4 from either start;
        // its retune saves the constraint and the linearization instead).
        assert!(
            warm.periods <= cold.periods,
            "{what}: {} periods warm, {} from Q",
            warm.periods,
            cold.periods
        );
        eprintln!(
            "{what}: retuned in {} periods from the previous P(T), {} from Q; gains within {d:.1e}",
            warm.periods, cold.periods
        );
    }
    // The compass past the period doubling, R halved.
    let p = CompassParams::default().with_slope_rad(4.6f64.to_radians());
    let d = design(&p, LqrWeights::default()).expect("design");
    let halved = LqrWeights {
        r: 0.5 * LqrWeights::default().r,
        ..LqrWeights::default()
    };
    let warm = orbitscope::systems::compass::lqr::retune(&d, halved).expect("retune");
    let cold = orbitscope::systems::compass::lqr::design_on(&d.gait, halved).expect("design");
    assert_eq!(warm.linearization.a, cold.linearization.a);
    compare("compass", &warm.riccati, &cold.riccati, &d.riccati);
    // The torso biped's planned cycle, Q on the transverse coordinates doubled.
    use orbitscope::systems::linkage::stabilize::{design as torso_design, design_on};
    let sc = orbitscope::systems::linkage::scenario::load("torso-biped").expect("built in");
    let sys = orbitscope::systems::linkage::gait::scenario_system::<3>(&sc).expect("valid");
    let gait = orbitscope::systems::linkage::vhc::plan(&sys, sc.plan.as_ref().unwrap()).unwrap();
    let weights = sc.lqr.clone().expect("an LQR");
    let d = torso_design(&sys, &gait, &weights).expect("design");
    let doubled = orbitscope::systems::linkage::scenario::LqrSpec {
        q: weights.q.iter().map(|q| 2.0 * q).collect(),
        ..weights.clone()
    };
    let on = |previous| {
        design_on(
            d.transverse.clone(),
            d.linearization.clone(),
            &gait,
            &doubled,
            previous,
        )
        .expect("design")
    };
    let (warm, cold) = (on(Some(&d.riccati)), on(None));
    compare("torso biped", &warm.riccati, &cold.riccati, &d.riccati);
    // The devil stick, R halved (its design from scratch plans the cycle again: the same).
    use orbitscope::systems::devil_stick::control::{
        StickLqrWeights, design as stick_design, retune,
    };
    let sc = orbitscope::systems::devil_stick::scenario::StickScenario::default();
    let c = stick_design(&sc.params, &sc.spec, sc.weights).expect("design");
    let halved = StickLqrWeights {
        r: sc.weights.r.map(|r| 0.5 * r),
        ..sc.weights
    };
    let warm = retune(&c, halved).expect("retune");
    let cold = stick_design(&sc.params, &sc.spec, halved).expect("design");
    compare("devil stick", &warm.riccati, &cold.riccati, &c.riccati);
    // A passive gait's LQR through its motor (the compass linkage's hip), R divided by 10.
    use orbitscope::systems::linkage::gait_lqr::{GaitLqr, GaitLqrDesign};
    let sc = orbitscope::systems::linkage::scenario::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/assets/examples/compass-linkage-hip-motor.toml"
    ))
    .expect("the example reads");
    let (g, sys, _) = orbitscope::systems::linkage::cycle::gait_of::<2, 4, 3>("hip", &sc).unwrap();
    let w = sc.lqr.clone().unwrap();
    let d = GaitLqr::<2, 3, 1>::design(&sys, &g.fixed_point, g.period_s, &w).expect("design");
    let tenth = orbitscope::systems::linkage::scenario::LqrSpec {
        r: w.r.iter().map(|r| 0.1 * r).collect(),
        ..w.clone()
    };
    let warm = d.retuned(&tenth).expect("retune");
    let cold =
        GaitLqr::<2, 3, 1>::design(&sys, &g.fixed_point, g.period_s, &tenth).expect("design");
    compare("hip-motor gait", &warm.riccati, &cold.riccati, &d.riccati);
}

/// The app's Q/R sliders on the compass-lqr entry retune its controller on the gait it walks:
/// the status says so, and the closed loop is the design from scratch with those weights.
#[test]
fn the_compass_lqr_sliders_retune_the_walking_controller() {
    use orbitscope::seam::{Command, SessionConfig, StatusLevel};
    use orbitscope::shell::Session;
    use orbitscope::systems::SnapshotFrames;
    let mut s = Session::new(SessionConfig {
        scenario: orbitscope::systems::compass::ACTUATED,
        playing: false,
        ..SessionConfig::default()
    });
    let before = s.snapshot().walker().controller.expect("a controller");
    s.apply(Command::SetGains {
        q: vec![2.0, 20.0, 2.0],
        r: vec![0.5],
    });
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    assert!(snap.status.text.contains("retuned"), "{}", snap.status.text);
    let after = snap.walker().controller.expect("a controller");
    assert_eq!((after.q, after.r), ([2.0, 20.0, 2.0], 0.5));
    let gait = orbitscope::systems::compass::gait::find_gait_cold(
        &snap.walker().params,
        &Default::default(),
    )
    .unwrap();
    let fresh = orbitscope::systems::compass::lqr::design_on(
        &gait,
        LqrWeights {
            q: [2.0, 20.0, 2.0],
            q_jump: [2.0, 20.0, 2.0],
            r: 0.5,
            ..LqrWeights::default()
        },
    )
    .unwrap();
    let rho = fresh.riccati.closed_loop_radius();
    assert!(
        (after.closed_loop_radius - rho).abs() < 1e-9
            && (rho - before.closed_loop_radius).abs() > 1e-4,
        "{} retuned, {rho} from scratch, {} before",
        after.closed_loop_radius,
        before.closed_loop_radius
    );
}
