//! The planner on the lecture's toy system: its cycles against the analytic answer, and the
//! second-order stability verdict against direct simulation.

use orbitscope::systems::toy::model::ToySystem;
use orbitscope::systems::toy::planner::{plan_toy_cycle, simulate_toy_return};

#[test]
fn toy_cycles_are_found_at_the_analytic_velocities() {
    for n in 0..=5 {
        let exact = ToySystem::cycle_velocity(n);
        // Start 0.3 rad away.
        let c = plan_toy_cycle(n, exact + 0.3).expect("cycle");
        assert!(
            (c.theta_dot_plus - exact).abs() < 1e-7,
            "n = {n}: {} vs {exact}",
            c.theta_dot_plus
        );
        assert!((c.theta_dot_minus + exact).abs() < 1e-7);
        assert!(c.residual < 1e-12);
        // Degenerate: multiplier 1, second derivative −v*.
        assert!((c.multiplier - 1.0).abs() < 1e-5, "{}", c.multiplier);
        assert!(
            (c.second_derivative + exact).abs() < 1e-3 * exact.max(1.0),
            "{}",
            c.second_derivative
        );
    }
}

#[test]
fn toy_cycle_is_semi_stable_as_the_second_order_says() {
    let v = ToySystem::cycle_velocity(1);
    // From above: δ_{k+1} ≈ δ_k − (v/2) δ_k², shrinking; from below: growing.
    let (mut up, mut down) = (v + 0.01, v - 0.01);
    let (mut pred_up, mut pred_down) = (0.01f64, -0.01f64);
    for _ in 0..5 {
        up = simulate_toy_return(up);
        down = simulate_toy_return(down);
        pred_up -= 0.5 * v * pred_up * pred_up;
        pred_down -= 0.5 * v * pred_down * pred_down;
    }
    assert!(up - v > 0.0 && up - v < 0.01, "{}", up - v);
    assert!(down - v < -0.01, "{}", down - v);
    assert!(((up - v) - pred_up).abs() < 1e-3 * 0.01 + 0.05 * pred_up.abs());
    assert!(((down - v) - pred_down).abs() < 0.05 * pred_down.abs());
}

#[test]
fn planned_actuated_cycle_closes_in_simulation() {
    use orbitscope::systems::compass::model::CompassParams;
    use orbitscope::systems::compass::planner::{MID_SPEED, VhcBasis, plan_compass_cycle};
    for (basis, degree) in [(VhcBasis::Bezier, 6), (VhcBasis::Chebyshev, 8)] {
        let c = plan_compass_cycle(&CompassParams::default(), basis, degree, 1, 0.2).expect("plan");
        assert!(c.residual <= 1e-10, "{basis:?}: residual {:e}", c.residual);
        let arc = &c.arcs[0];
        // The design requirements hold.
        assert!((arc.boundary[0] - 0.2).abs() < 1e-10);
        assert!(arc.min_theta_dot_sq > 0.0 && arc.min_theta_dot_sq <= MID_SPEED * MID_SPEED + 1e-9);
        // Second route: the actuated walker under computed torque, simulated from the planned
        // start, strikes the ground and lands back on the start.
        assert!(
            c.simulated_return_error < 1e-8,
            "{basis:?}: {:e}",
            c.simulated_return_error
        );
        assert!(
            (c.simulated_period_s - arc.duration_s).abs() < 1e-6,
            "{} vs {}",
            c.simulated_period_s,
            arc.duration_s
        );
        assert!(arc.max_torque_nm.is_finite() && arc.max_torque_nm > 0.0);
    }
    // Two jumps: a limping cycle, the second step 0.02 rad longer.
    let c = plan_compass_cycle(&CompassParams::default(), VhcBasis::Bezier, 6, 2, 0.2).unwrap();
    assert_eq!(c.arcs.len(), 2);
    assert!(c.residual <= 1e-10);
    assert!((c.arcs[1].boundary[0] - c.arcs[0].boundary[0] - 0.02).abs() < 1e-10);
    // Arc 1 ends where arc 2 starts (legs swapped) and vice versa.
    assert!((c.arcs[0].boundary[1] + 0.22 + 2.0 * 0.05).abs() < 1e-10);
    assert!(
        c.simulated_return_error < 1e-8,
        "{:e}",
        c.simulated_return_error
    );
    let planned: f64 = c.arcs.iter().map(|a| a.duration_s).sum();
    assert!((c.simulated_period_s - planned).abs() < 1e-6);
    assert!(plan_compass_cycle(&CompassParams::default(), VhcBasis::Bezier, 6, 3, 0.2).is_err());
}

#[test]
fn hunting_finds_a_passive_gait_that_newton_shooting_confirms() {
    use orbitscope::systems::compass::gait::{GaitOptions, SectionPoint, find_gait};
    use orbitscope::systems::compass::model::CompassParams;
    use orbitscope::systems::compass::planner::hunt_passive_gait;
    let params = CompassParams::default();
    let h = hunt_passive_gait(&params, 40, 0.2).expect("hunt");
    assert!(h.cycle.residual <= 1e-10, "{:e}", h.cycle.residual);
    // The hip torque the constraint needs vanishes along the whole arc (not only at the
    // collocation points).
    assert!(
        h.cycle.arcs[0].max_torque_nm < 1e-3,
        "{}",
        h.cycle.arcs[0].max_torque_nm
    );
    let x = h.fixed_point;
    let g = find_gait(
        &params,
        &SectionPoint::new(x[0], x[1], x[3]),
        &GaitOptions::default(),
    )
    .expect("Newton shooting from the hunted point");
    let d = (0..4)
        .map(|i| (x[i] - g.fixed_point[i]).abs())
        .fold(0.0, f64::max);
    assert!(d <= 1e-6, "x*(0+) differs by {d:e}");
    assert!((h.cycle.arcs[0].duration_s - g.period_s).abs() < 1e-6);
    // It is the short-step gait of this slope (unstable), not the lecture's long-step one.
    assert!((g.period_s - 0.5838).abs() < 1e-3 && g.spectral_radius() > 1.0);
}
