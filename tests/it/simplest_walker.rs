//! Garcia, Chatterjee, Ruina & Coleman's simplest walker (1998) as a linkage (issue 15): the
//! γ → 0 mass-ratio limit of the compass, approached with feet of β = 1e-6 of the hip mass.
//!
//! Compared with what nobody here wrote: the fixed points at γ = 0.009 in the MATLAB code
//! Garcia published with the paper ("long step" θ = 0.20031090049483, θ̇ = −0.19983247291764;
//! "short step" θ = 0.19393736960624, θ̇ = −0.20386692731962, eigenvalues "4.000, 0.459"), and
//! the paper's stability range 0 < γ < 0.0151 with period doublings past it and no walking
//! above γ ≈ 0.019. In the paper's angles θ = q0 + γ (stance leg from the slope normal) and
//! φ = q0 − q1 + π (swing leg from the stance leg).

use nalgebra::SVector;
use orbitscope::dynamics::SimOptions;
use orbitscope::methods::poincare::ReturnOptions;
use orbitscope::systems::linkage::gait::scenario_gait;
use orbitscope::systems::linkage::scenario::{LinkageScenario, load};
use std::process::Command;

const GAMMA: f64 = 0.009;

fn opts() -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(1e-13),
        max_time_s: 20.0,
    }
}

/// The walker with feet of `beta` times the hip mass.
fn walker(beta: f64) -> LinkageScenario {
    let mut sc = load("simplest-walker").unwrap();
    assert_eq!(sc.slope_rad, GAMMA);
    for link in &mut sc.linkage.links {
        for pm in &mut link.point_masses {
            if pm.1 < 1e-3 {
                pm.1 = beta;
            }
        }
    }
    sc
}

/// (θ, θ̇, φ, φ̇) of a post-heelstrike linkage state.
fn garcia(x: &SVector<f64, 4>) -> [f64; 4] {
    [
        x[0] + GAMMA,
        x[1],
        x[0] - x[2] + std::f64::consts::PI,
        x[1] - x[3],
    ]
}

#[test]
fn the_long_period_gait_is_garcias_and_stable() {
    let (g6, _, _) = scenario_gait::<2, 4, 3>(&walker(1e-6), None, &opts()).unwrap();
    let (g7, _, _) = scenario_gait::<2, 4, 3>(&walker(1e-7), None, &opts()).unwrap();
    let (a6, a7) = (garcia(&g6.fixed_point), garcia(&g7.fixed_point));
    // The heelstrike geometry: φ = 2θ just after it.
    assert!((a6[2] - 2.0 * a6[0]).abs() < 1e-10, "{a6:?}");
    // O(β) from the limit: within 1e-6 at β = 1e-6, and the two masses extrapolated linearly
    // to β = 0 meet Garcia's code's fixed point to its round-off in β.
    let (theta, theta_dot) = (0.200_310_900_494_83, -0.199_832_472_917_64);
    assert!((a6[0] - theta).abs() < 1e-6 && (a6[1] - theta_dot).abs() < 1e-6);
    let limit = |k: usize| a7[k] + (a7[k] - a6[k]) / 9.0;
    assert!((limit(0) - theta).abs() < 1e-8, "θ {} vs {theta}", limit(0));
    assert!(
        (limit(1) - theta_dot).abs() < 1e-8,
        "θ̇ {} vs {theta_dot}",
        limit(1)
    );
    // Stable, a complex pair (and a multiplier → 0: the infinitesimal swing foot forgets
    // its state at every heelstrike). Two routes: variational + saltation, differences.
    let m = &g6.multipliers;
    assert!(m[0].im.abs() > 0.5 && m[0].norm() < 0.6, "{m:?}");
    assert!(m[2].norm() < 1e-5, "{m:?}");
    assert!(g6.routes_distance < 1e-5, "{}", g6.routes_distance);
}

#[test]
fn the_short_period_gait_is_garcias_and_unstable() {
    // From the other side of the long gait's guess (θ̇ ≈ −1.05 θ): Newton finds the short
    // step.
    let guess = SVector::<f64, 4>::from([0.193, -0.211, 2.9306, -0.194]);
    let (g, _, _) = scenario_gait::<2, 4, 3>(&walker(1e-7), Some(&guess), &opts()).unwrap();
    let a = garcia(&g.fixed_point);
    assert!((a[0] - 0.193_937_369_606_24).abs() < 1e-7, "{a:?}");
    assert!((a[1] + 0.203_866_927_319_62).abs() < 1e-7, "{a:?}");
    // "loc = 4.000, 0.459" (three decimals as printed).
    let m = &g.multipliers;
    assert!((m[0].re - 4.000).abs() < 5e-3 && m[0].im == 0.0, "{m:?}");
    assert!((m[1].re - 0.459).abs() < 1e-3, "{m:?}");
}

#[test]
fn the_gait_loses_stability_at_0_0151_and_doubles_on_to_chaos_below_0_019() {
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args([
            "sweep",
            "--scenario",
            "simplest-walker",
            "--slope-deg",
            "0.5157:1.09:150",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let doublings: Vec<(u64, f64)> = v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|b| b["bifurcations"].as_array().unwrap().iter())
        .filter(|x| x["kind"] == "period doubling")
        .map(|x| {
            (
                x["period"].as_u64().unwrap(),
                x["slope_rad"].as_f64().unwrap(),
            )
        })
        .collect();
    // Period 1 → 2 where the paper's stable range ends (0.0151 rad).
    let pd1 = doublings
        .iter()
        .find(|d| d.0 == 1)
        .expect("a doubling of period 1");
    assert!((pd1.1 - 0.0151).abs() < 1e-4, "{doublings:?}");
    // Then 2 → 4 and 4 → 8, each closer to the last (a Feigenbaum cascade), all below the
    // paper's 0.019 where walking disappears.
    let pd2 = doublings
        .iter()
        .find(|d| d.0 == 2)
        .expect("a doubling of period 2");
    let pd4 = doublings
        .iter()
        .find(|d| d.0 == 4)
        .expect("a doubling of period 4");
    assert!(
        pd1.1 < pd2.1 && pd2.1 < pd4.1 && pd4.1 < 0.019,
        "{doublings:?}"
    );
    let ratio = (pd2.1 - pd1.1) / (pd4.1 - pd2.1);
    assert!((3.0..8.0).contains(&ratio), "gap ratio {ratio}");
}
