//! The transverse LQR of a passive linkage's gait through its motors: the compass linkage
//! with a hip motor past the period doubling (4.6°, where the passive gait is unstable). The
//! design's open-loop multipliers are the gait's (a second route), its closed loop is stable,
//! the nonlinear walker under u = −K(θ) x⊥ contracts at the linear prediction's rate while the
//! passive one leaves the gait, and the LQR's expensive-control limit mirrors the unstable
//! multiplier λ to 1/λ (a closed form).

use nalgebra::SVector;
use orbitscope::dynamics::control::ClosedLoop;
use orbitscope::dynamics::{HybridSim, HybridSystem, SimOptions};
use orbitscope::methods::lqr::geometric_contraction;
use orbitscope::systems::linkage::gait_lqr::{GaitLqr, GaitLqrDesign};
use orbitscope::systems::linkage::hybrid::{FOOT_STRIKE, LinkageSystem};
use orbitscope::systems::linkage::scenario::{LinkageScenario, LqrSpec};

/// The example file's scenario (the compass linkage at 4.6° with a hip motor, swing leg
/// against stance leg).
fn hip_motor_scenario() -> LinkageScenario {
    orbitscope::systems::linkage::scenario::load(HIP_MOTOR_FILE).expect("the example reads")
}

/// |x − x*| after each of `strikes` strikes from `x0` of `sys` (or its closed loop).
fn distances<H: HybridSystem<4>>(
    h: &H,
    x0: SVector<f64, 4>,
    x_star: &SVector<f64, 4>,
    strikes: usize,
) -> Vec<f64> {
    let mut sim = HybridSim::new(h, 0.0, x0, SimOptions::with_tol(1e-11)).unwrap();
    let mut out = Vec::new();
    while out.len() < strikes {
        match sim.advance(sim.t() + 5.0) {
            Ok(Some(ev)) if ev.guard == FOOT_STRIKE => out.push((ev.post - x_star).norm()),
            Ok(Some(_)) => {}
            _ => break,
        }
    }
    out
}

#[test]
fn a_hip_motor_lqr_stabilizes_the_compass_linkage_past_its_period_doubling() {
    let sc = hip_motor_scenario();
    let (g, sys, _) =
        orbitscope::systems::linkage::cycle::gait_of::<2, 4, 3>("hip motor", &sc).unwrap();
    let rho_passive = g.multipliers.first().unwrap().norm();
    assert!(
        rho_passive > 1.0,
        "the passive gait at 4.6° is unstable: ρ = {rho_passive}"
    );
    let with_r = |r: f64| {
        let w = LqrSpec {
            r: vec![r],
            ..sc.lqr.clone().unwrap()
        };
        GaitLqr::<2, 3, 1>::design(&sys, &g.fixed_point, g.period_s, &w).expect("design")
    };
    let d = with_r(100.0);
    // Second route to the open loop: the Riccati's open-loop monodromy has the gait's
    // (variational) multipliers.
    let open: Vec<f64> = d
        .riccati
        .open_loop_multipliers
        .iter()
        .map(|c| c.norm())
        .collect();
    for m in g.multipliers.iter().map(|c| c.norm()) {
        assert!(
            open.iter().any(|o| (o - m).abs() < 1e-5),
            "multiplier |{m}| among the open loop's {open:?}"
        );
    }
    let rho_cl = d.riccati.closed_loop_radius();
    assert!(rho_cl < 0.9, "closed-loop ρ = {rho_cl}");
    // The nonlinear walker, kicked off the gait (δq̇0, δq̇1 after the strike), contracts at the
    // linear prediction's rate (geometric mean per strike past two strikes, above the noise).
    let x_star = g.fixed_point;
    let x0 = x_star + SVector::<f64, 4>::new(0.0, 0.02, 0.0, -0.04);
    let cl = ClosedLoop::<LinkageSystem<2>, GaitLqr<2, 3, 1>, 1> {
        plant: &sys,
        feedback: &d,
    };
    let closed = distances(&cl, x0, &x_star, 40);
    assert_eq!(closed.len(), 40, "the closed loop walks: {closed:?}");
    let rate = geometric_contraction(closed.iter().copied().skip(2)).expect("a rate");
    assert!(
        (rate - rho_cl).abs() < 0.02 * rho_cl,
        "contraction {rate:.4} per strike, predicted ρ = {rho_cl:.4}: {closed:?}"
    );
    // The passive walker from the same start does not return to the period-1 gait (it settles
    // on the period-2 walk beside it, or falls).
    let passive = distances(&sys, x0, &x_star, 12);
    let last = passive.last().copied().unwrap_or(f64::INFINITY);
    assert!(
        passive.len() < 12 || last > 1e-3,
        "the passive walk {passive:?}"
    );
    // Closed forms of the LQR's limits: cheap control contracts hard; expensive control moves
    // the unstable multiplier λ to 1/λ (the least control that stabilizes), the others stay.
    let cheap = with_r(1.0).riccati.closed_loop_radius();
    assert!(cheap < 0.2, "R = 1: ρ = {cheap}");
    let dear = with_r(1e6).riccati.closed_loop_radius();
    assert!(
        (dear - 1.0 / rho_passive).abs() < 1e-2 / rho_passive,
        "R = 1e6: ρ = {dear}, 1/ρ_passive = {}",
        1.0 / rho_passive
    );
    eprintln!(
        "hip-motor LQR at 4.6°: passive ρ = {rho_passive:.4}; R = 100: predicted {rho_cl:.4}, nonlinear {rate:.4} per strike; R = 1: {cheap:.4}; R = 1e6: {dear:.4} (1/ρ = {:.4})",
        1.0 / rho_passive
    );
}

/// The example file: the compass linkage at 4.6° with a hip motor and its `[linkage.lqr]`.
const HIP_MOTOR_FILE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/assets/examples/compass-linkage-hip-motor.toml"
);

fn hip_motor_file() -> String {
    std::fs::read_to_string(HIP_MOTOR_FILE).unwrap()
}

/// Through the registry (what `s.lqr()` and `s.cycle().transverse()` call in Python): the
/// file's gait gets its motor's B and the LQR of the in-memory design above; an LQR section
/// in a file with neither motors nor a plan is refused with its line.
#[test]
fn a_linkage_file_with_a_motor_has_its_gaits_lqr_through_the_registry() {
    use orbitscope::seam::LqrAsk;
    let sc = orbitscope::scenario::parse("hip.toml", &hip_motor_file()).expect("the file reads");
    let tr = sc
        .system
        .transverse(sc.kind, &sc.systems)
        .expect("a linearization");
    let tr = tr.expect("built");
    assert_eq!(tr.inputs, ["u_hip (N·m)"]);
    assert_eq!(
        (tr.b.len(), tr.b[0].len(), tr.b[0][0].len()),
        (tr.tau_s.len(), 3, 1)
    );
    // The hip torque moves the transverse coordinates along the whole step.
    assert!(tr.b.iter().all(|b| b.iter().any(|row| row[0].abs() > 1e-3)));
    let l = sc
        .system
        .lqr(sc.kind, &sc.systems, &LqrAsk::default())
        .expect("an LQR")
        .expect("designed");
    assert_eq!(
        (l.q.clone(), l.r.clone()),
        (vec![1.0, 10.0, 1.0], vec![100.0])
    );
    // The same design as the library's (the nonlinear walker's rate is checked above).
    let sc2 = hip_motor_scenario();
    let (g, sys, _) = orbitscope::systems::linkage::cycle::gait_of::<2, 4, 3>("hip", &sc2).unwrap();
    let w = LqrSpec {
        r: vec![100.0],
        ..sc2.lqr.clone().unwrap()
    };
    let d = GaitLqr::<2, 3, 1>::design(&sys, &g.fixed_point, g.period_s, &w).unwrap();
    assert!((l.closed_loop_radius() - d.riccati.closed_loop_radius()).abs() < 1e-9);
    // Asked weights replace the file's.
    let dear = sc
        .system
        .lqr(
            sc.kind,
            &sc.systems,
            &LqrAsk {
                q: None,
                r: Some(vec![1e6]),
            },
        )
        .unwrap()
        .unwrap();
    assert!(dear.closed_loop_radius() > l.closed_loop_radius());
    // Refused: an LQR section without motors or a plan.
    let bad = hip_motor_file().replace(
        "[[linkage.motor]]\nname = \"hip\"\non = \"swing leg\"\nagainst = \"stance leg\"\n",
        "",
    );
    let e = orbitscope::scenario::parse("bad.toml", &bad)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("linkage.lqr") && e.contains("motor"), "{e}");
}

/// `analyze` on the example file reports the LQR's closed loop by two routes: the Riccati's
/// linear monodromy and central differences of the nonlinear closed loop's return map.
#[test]
fn analyze_reports_the_gaits_lqr_by_two_routes() {
    let (code, out, err) =
        crate::common::orbitscope(&["analyze", "--scenario", HIP_MOTOR_FILE, "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let l = &v["lqr"];
    assert!(l["routes_distance"].as_f64().unwrap() < 1e-4, "{l}");
    let rho = |key: &str| {
        l[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| p[0].as_f64().unwrap().hypot(p[1].as_f64().unwrap()))
            .fold(0.0, f64::max)
    };
    assert!(
        rho("open_loop") > 1.0 && rho("closed_loop_return_map") < 0.6,
        "{l}"
    );
    assert_eq!(l["inputs"][0], "u_hip (N·m)");
    let (code, out, err) = crate::common::orbitscope(&["analyze", "--scenario", HIP_MOTOR_FILE]);
    assert_eq!(code, 0, "{err}");
    assert!(
        out.contains("transverse LQR through u_hip (N·m)")
            && out.contains("closed loop (return map, u = −K(θ) x⊥)"),
        "{out}"
    );
}
