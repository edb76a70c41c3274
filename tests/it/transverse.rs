//! Virtual holonomic constraint, reduced dynamics and the hybrid transverse linearization of the
//! passive gait, each checked by a second route.

use nalgebra::Matrix3;
use orbitscope::dynamics::{HybridSim, HybridSystem, SimOptions};
use orbitscope::systems::compass::gait::{GaitOptions, find_gait_cold};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams, CompassState};
use orbitscope::systems::compass::transverse::{
    CycleVhc, LECTURE_A0, SectionFamily, eigenvalues3, section_map, transverse_linearization,
};

fn setup() -> (
    CompassBiped,
    orbitscope::systems::compass::gait::Gait,
    CycleVhc,
) {
    let params = CompassParams::default();
    let model = CompassBiped::new(params).unwrap();
    let gait = find_gait_cold(&params, &GaitOptions::default()).unwrap();
    let vhc = CycleVhc::from_gait(&model, &gait).unwrap();
    (model, gait, vhc)
}

/// The cycle sampled in time by plain simulation (independent of the VHC fit).
fn cycle_samples(model: &CompassBiped, x0: &CompassState, te: f64, n: usize) -> Vec<CompassState> {
    let mut sim = HybridSim::new(model, 0.0, *x0, SimOptions::with_tol(1e-13)).unwrap();
    (1..n)
        .map(|k| {
            let t = te * k as f64 / n as f64;
            assert!(sim.advance(t).unwrap().is_none());
            *sim.state()
        })
        .collect()
}

#[test]
fn recovered_constraint_matches_the_cycle() {
    let (model, gait, vhc) = setup();
    assert!(vhc.phi_prime_mismatch < 1e-10, "{}", vhc.phi_prime_mismatch);
    let mut worst = [0.0f64; 4];
    for x in cycle_samples(&model, &gait.fixed_point, gait.period_s, 200) {
        let f = model.field(0.0, &x);
        let (th, dth, ddth) = (x[0], x[1], f[1]);
        worst[0] = worst[0].max((vhc.phi(0, th) - x[2]).abs());
        worst[1] = worst[1].max((vhc.phi(1, th) * dth - x[3]).abs());
        // q̈2 = φ″ θ̇² + φ′ θ̈
        worst[2] = worst[2].max((vhc.phi(2, th) * dth * dth + vhc.phi(1, th) * ddth - f[3]).abs());
        // The reduced equation holds on the cycle.
        worst[3] = worst[3].max(vhc.reduced_residual(th, dth, ddth).abs());
    }
    assert!(
        worst[0] < 1e-11 && worst[1] < 1e-10 && worst[2] < 1e-8 && worst[3] < 1e-8,
        "{worst:?}"
    );
}

#[test]
fn integral_vanishes_on_the_cycle_and_its_rate_matches_finite_differences() {
    let (model, gait, vhc) = setup();
    let (t0, td0) = (vhc.theta_start, vhc.theta_dot_start);
    let worst = cycle_samples(&model, &gait.fixed_point, gait.period_s, 300)
        .iter()
        .map(|x| vhc.integral(x[0], x[1], t0, td0).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 1e-9, "max |I| on the cycle = {worst:e}");
    // Off the cycle: d/dt I(x(t)) by central differences vs (2θ̇/α)(W − βI).
    let x0 = gait.fixed_point + CompassState::new(0.01, -0.03, -0.01, 0.05);
    let mut sim = HybridSim::new(&model, 0.0, x0, SimOptions::with_tol(1e-13)).unwrap();
    let h = 1e-4;
    for t in [0.1, 0.25, 0.4] {
        let mut at = |s: f64| {
            assert!(sim.advance(s).unwrap().is_none());
            *sim.state()
        };
        let (xm, xc, xp) = (at(t - h), at(t), at(t + h));
        let i = |x: &CompassState| vhc.integral(x[0], x[1], t0, td0);
        let fd = (i(&xp) - i(&xm)) / (2.0 * h);
        let formula = vhc.integral_rate(&xc);
        assert!(i(&xc).abs() > 1e-3, "really off the cycle");
        assert!(
            (fd - formula).abs() < 1e-6 * formula.abs().max(1.0),
            "t = {t}: fd {fd} vs {formula}"
        );
    }
}

#[test]
fn transverse_monodromy_has_the_poincare_multipliers() {
    let (model, gait, vhc) = setup();
    let tl = transverse_linearization(&model, &gait, &vhc, 1000).unwrap();
    assert_eq!(tl.a.len(), 1000);
    assert!(tl.max_integral_on_cycle < 1e-9);
    // Φ⊥(Te) two ways: integrating A(τ), and projecting the variational equations.
    let d = (tl.arc_transition - tl.arc_transition_variational)
        .abs()
        .max();
    assert!(d < 1e-8, "Φ⊥ routes differ by {d:e}");
    for (a, b) in tl.multipliers.iter().zip(&gait.multipliers) {
        assert!((a - b).norm() < 1e-8, "{a} vs {b}");
    }
    let pre = eigenvalues3(&tl.monodromy_pre);
    for (a, b) in pre.iter().zip(&gait.multipliers) {
        assert!((a - b).norm() < 1e-8, "{a} vs {b}");
    }
}

#[test]
fn moving_sections_agree_on_the_multipliers() {
    let (model, gait, _) = setup();
    let te = gait.period_s;
    for family in SectionFamily::ALL {
        for tau in [0.0, 0.2 * te, 0.5 * te, 0.9 * te] {
            let s = section_map(&model, &gait, family, tau).unwrap();
            // The basis spans the tangent plane.
            let nb = s.normal.transpose() * s.basis;
            assert!(nb.abs().max() < 1e-12);
            assert!(
                (s.basis.transpose() * s.basis - Matrix3::identity())
                    .abs()
                    .max()
                    < 1e-12
            );
            for (a, b) in s.eigenvalues.iter().zip(&gait.multipliers) {
                assert!((a - b).norm() < 1e-8, "{family:?} τ = {tau}: {a} vs {b}");
            }
        }
    }
}

#[test]
fn lecture_a0_comparison_is_computed_not_copied() {
    let (model, gait, vhc) = setup();
    let tl = transverse_linearization(&model, &gait, &vhc, 200).unwrap();
    let lecture = Matrix3::from_fn(|i, j| LECTURE_A0[i][j]);
    let ev = eigenvalues3(&lecture);
    // The lecture's matrix: trace 0.1015, eigenvalues 0.154 and −0.026 ± 0.544i.
    assert!((lecture.trace() - 0.1015017).abs() < 1e-6);
    assert!((ev[0].norm() - 0.5442081).abs() < 1e-6);
    // Ours differs from it (the multipliers of the gait are −0.158 ± 0.560i, 0.135).
    assert!((tl.monodromy_post.trace() - lecture.trace()).abs() > 0.1);
    // The determinants agree (volume change of the impact), the traces do not.
    assert!((tl.monodromy_post.determinant() / lecture.determinant() - 1.0).abs() < 0.01);
}

#[test]
fn jump_map_on_gamma_maps_the_cycle_onto_itself() {
    let (_, gait, vhc) = setup();
    let (delta, eps) = vhc.jump_map_gain();
    // θ̇*(0+) = δ θ̇*(Te−), and the recovered constraint is invariant under the impact.
    assert!((delta * gait.pre_impact[1] - gait.fixed_point[1]).abs() < 1e-9);
    assert!(eps.abs() < 1e-9, "{eps:e}");
    // The cycle's own reduced dynamics: θ̇*² at both ends of the arc.
    assert!((vhc.theta_dot_sq(0, vhc.theta_end) - gait.pre_impact[1].powi(2)).abs() < 1e-9);
}
