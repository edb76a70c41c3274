//! The generic methods (`orbitscope::methods`) on three systems, each checked by a second
//! route: the return-map Jacobian by variational equations + saltation against central
//! differences, against each system's own analysis (the walker's gait multipliers, the toy's
//! closed form), and the devil stick's closed loop — which has no return-map code of its own.

use nalgebra::Vector1;
use orbitscope::dynamics::SimOptions;
use orbitscope::methods::basin::{Fate, Slice};
use orbitscope::methods::poincare::{
    ReturnOptions, Section, multipliers, return_jacobian, return_jacobian_fd, return_map,
    spectrum_distance,
};
use orbitscope::systems::compass::gait::{GaitOptions, GammaPlus, find_gait_cold, section_coords};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};
use orbitscope::systems::devil_stick::control::{
    PhiZero, StickMode, closed_loop_basin, closed_loop_return, design, scaled_norm, simulate,
};
use orbitscope::systems::devil_stick::scenario::StickScenario;
use orbitscope::systems::toy::model::ToySystem;

fn opts(tol: f64, max_time_s: f64) -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(tol),
        max_time_s,
    }
}

#[test]
fn generic_return_map_of_the_walker_is_its_gait_analysis() {
    let params = CompassParams::default();
    let gait = find_gait_cold(&params, &GaitOptions::default()).unwrap();
    let model = CompassBiped::new(params).unwrap();
    let section = GammaPlus {
        slope_rad: params.slope_rad,
    };
    let z = section_coords(&gait.fixed_point);
    assert_eq!(section.coords(&section.lift(&z)), z);
    let o = opts(1e-12, 5.0);
    let (ret, j) = return_jacobian(&model, &section, &z, &o).unwrap();
    assert!(
        (ret.z - z).norm() < 1e-9,
        "fixed point: {}",
        (ret.z - z).norm()
    );
    assert!((ret.time_s - gait.period_s).abs() < 1e-9);
    let generic = multipliers(&j);
    let d = spectrum_distance(&generic, &gait.multipliers);
    assert!(
        d < 1e-8,
        "generic {generic:?} vs gait {:?}",
        gait.multipliers
    );
    let fd = multipliers(&return_jacobian_fd(&model, &section, &z, 1e-6, &o).unwrap());
    let d = spectrum_distance(&generic, &fd);
    assert!(
        d < 1e-6,
        "variational {generic:?} vs differences {fd:?}: {d:.1e}"
    );
}

/// θ = 0 with θ̇ > 0 as a section of the toy (coordinate θ̇).
struct ToyGammaPlus;

impl Section<2, 1> for ToyGammaPlus {
    fn lift(&self, z: &Vector1<f64>) -> nalgebra::Vector2<f64> {
        nalgebra::Vector2::new(0.0, z[0])
    }
    fn coords(&self, x: &nalgebra::Vector2<f64>) -> Vector1<f64> {
        Vector1::new(x[1])
    }
    fn lift_jacobian(&self, _z: &Vector1<f64>) -> nalgebra::Matrix2x1<f64> {
        nalgebra::Matrix2x1::new(0.0, 1.0)
    }
    fn coords_jacobian(&self, _x: &nalgebra::Vector2<f64>) -> nalgebra::Matrix1x2<f64> {
        nalgebra::Matrix1x2::new(0.0, 1.0)
    }
}

#[test]
fn generic_return_map_of_the_toy_is_its_closed_form() {
    let o = opts(1e-13, 10.0);
    for v in [0.7, 1.9, 7.0, 8.3] {
        let z = Vector1::new(v);
        let r = return_map(&ToySystem, &ToyGammaPlus, &z, &o).unwrap();
        assert!((r.z[0] - ToySystem::return_map(v)).abs() < 1e-10);
        assert!((r.time_s - std::f64::consts::PI).abs() < 1e-10);
        let (_, j) = return_jacobian(&ToySystem, &ToyGammaPlus, &z, &o).unwrap();
        // P′(v) = sin v + v cos v.
        let exact = v.sin() + v * v.cos();
        assert!(
            (j[(0, 0)] - exact).abs() < 1e-9,
            "v = {v}: {} vs {exact}",
            j[(0, 0)]
        );
    }
}

#[test]
fn the_devil_sticks_closed_loop_return_map_has_its_multipliers_by_two_routes() {
    let sc = StickScenario::default();
    let ctrl = design(&sc.params, &sc.spec, sc.weights).unwrap();
    let r = closed_loop_return(&ctrl).unwrap();
    assert!(
        r.return_residual < 1e-7,
        "P(z*) − z* = {:.1e}",
        r.return_residual
    );
    assert_eq!(r.variational.len(), 5);
    assert!(
        r.routes_distance < 1e-6,
        "routes differ by {:.1e}",
        r.routes_distance
    );
    let rho = r
        .variational
        .iter()
        .map(|(a, b)| a.hypot(*b))
        .fold(0.0, f64::max);
    assert!(rho < 0.5, "closed-loop ρ = {rho}");
    assert!(
        r.linear_distance < 1e-3,
        "linear prediction off by {:.1e}",
        r.linear_distance
    );
}

#[test]
fn the_devil_sticks_closed_loop_basin_catches_small_kicks_and_drops_large_ones() {
    let sc = StickScenario::default();
    let ctrl = design(&sc.params, &sc.spec, sc.weights).unwrap();
    // Kicks of φ̇ (coordinate 4) across and of θ (coordinate 1) down.
    let slice = Slice {
        axes: [4, 1],
        half_range: [1.5, 0.3],
        grid: 9,
    };
    let b = closed_loop_basin(&ctrl, &slice, 20, 1e-6);
    let [caught, periodic, dropped, undecided] = b.counts();
    assert_eq!(b.fates[4][4], Fate::Converged(0), "the centre is the cycle");
    assert!(caught > 5 && dropped > 20, "{:?}", b.counts());
    assert_eq!(periodic + undecided, 0, "{:?}", b.counts());
    // The kicks of ±1.5 rad/s in φ̇ alone are dropped; the nearest ones caught.
    assert!(matches!(b.fates[4][0], Fate::Fell(_)) && matches!(b.fates[4][8], Fate::Fell(_)));
    assert!(matches!(b.fates[4][5], Fate::Converged(k) if k > 0));
    // Second route: the analysis' own closed-loop run from the same starts agrees on the
    // fate (held or dropped) and, held, contracts to the cycle.
    let z_star = PhiZero.coords(&ctrl.start());
    for (row, col) in [(4, 5), (5, 4), (3, 3), (4, 0), (4, 8), (0, 0), (8, 7)] {
        let mut z = z_star;
        z[4] += b.x_offsets[col];
        z[1] += b.y_offsets[row];
        let run = simulate(&ctrl, &PhiZero.lift(&z), 12, StickMode::Controlled, None);
        match b.fates[row][col] {
            Fate::Converged(_) => {
                assert!(run.dropped.is_none(), "({row}, {col}): {:?}", run.dropped);
                let d: Vec<f64> = run.transverse_at_resets.iter().map(scaled_norm).collect();
                assert!(d[12] < 1e-4 * d[0], "({row}, {col}): {d:?}");
            }
            Fate::Fell(k) => {
                assert!(
                    run.dropped.is_some(),
                    "({row}, {col}) held by the direct run"
                );
                assert_eq!(
                    run.revolutions() + 1,
                    k,
                    "({row}, {col}): {:?}",
                    run.dropped
                );
            }
            other => panic!("({row}, {col}): {other:?}"),
        }
    }
}
