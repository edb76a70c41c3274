//! Hybrid transverse LQR on the actuated compass past the period-doubling slope: the periodic
//! Riccati solution, the closed-loop linear monodromy, and the nonlinear walker contracting at
//! the predicted rate (open loop leaving the unstable gait).

use orbitscope::analysis::compass_lqr::{LqrWeights, design, walk_controlled};
use orbitscope::analysis::lqr::{HybridLqrProblem, LqrError, solve_periodic_riccati};
use orbitscope::models::compass::{CompassParams, CompassState};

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
    let fb = orbitscope::analysis::compass_lqr::TransverseFeedback::new(&d, true);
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
