//! The torso biped of Grizzle, Abba & Plestan (2001) (issue 15): a hybrid cycle planned on a
//! Bézier constraint for 3 links and 2 hip motors, stabilized by the hybrid transverse LQR on
//! x⊥ of dimension 5. Checked: the planned cycle closes by a second route (simulated under
//! computed torque), the open- and closed-loop multipliers agree by two routes, the zero
//! dynamics' δ²ψ is the open loop's multiplier along I, the walker recovers from a push at the
//! rate the closed-loop multipliers predict (and the constraint's PD torque alone at the zero
//! dynamics' rate), and bad plan/LQR sections are refused with their line.

use orbitscope::systems::linkage::gait::scenario_system;
use orbitscope::systems::linkage::scenario::load;
use orbitscope::systems::linkage::stabilize::{Stabilizer, design, multiplier_routes, push, walk};
use orbitscope::systems::linkage::vhc::{ConstraintTorque, plan};

use crate::common::orbitscope;

fn radius(v: &[[f64; 2]]) -> f64 {
    v.iter().map(|c| c[0].hypot(c[1])).fold(0.0, f64::max)
}

#[test]
fn the_torso_biped_recovers_from_a_push_at_the_closed_loop_rate() {
    let sc = load("torso-biped").unwrap();
    let sys = scenario_system::<3>(&sc).unwrap();
    let gait = plan(&sys, sc.plan.as_ref().unwrap()).unwrap();
    assert!(gait.residual < 1e-10, "{}", gait.residual);
    assert!(
        gait.simulated_return_error < 1e-8,
        "{}",
        gait.simulated_return_error
    );
    let d = design(&sys, &gait, sc.lqr.as_ref().unwrap()).unwrap();
    let (open, closed) = multiplier_routes(&d).unwrap();
    let rho = radius(&closed.transverse);
    assert!(rho < 0.7, "closed-loop ρ = {rho}");
    assert!(radius(&open.transverse) > 1.0, "the open loop is unstable");
    // A forward push of 15 N·s at the hip just after a strike.
    let hip = sys.model().base_chain(1);
    let x0 = push(&sys, &gait.start(), &hip, [15.0, 0.0]).unwrap();
    let lqr = Stabilizer::lqr(&d);
    let w = walk(&sys, &gait, &lqr, &x0, 25).unwrap();
    let d0 = w[0].distance;
    let last = w.last().unwrap().distance;
    assert!(d0 > 0.1, "the push moved the walker off the cycle: {d0}");
    assert!(
        last < 1e-4 * d0,
        "after 25 strikes |z − z*| = {last:e} from {d0:e}"
    );
    // The tail contracts at the largest closed-loop multiplier.
    let rate = (w[24].distance / w[14].distance).powf(0.1);
    assert!((rate - rho).abs() < 0.01 * rho, "rate {rate} vs ρ {rho}");
    // The torques stayed within the limit and settle on the planned ones.
    let limit = d.weights.max_torque_nm;
    assert!(
        w.iter()
            .all(|s| s.max_torque_nm.iter().all(|u| *u <= limit + 1e-9))
    );
    for (u, planned) in w[24].max_torque_nm.iter().zip(gait.max_torque_nm) {
        assert!((u - planned).abs() < 0.05 * planned, "{u} vs {planned}");
    }
    // The constraint's PD torque alone converges at the zero dynamics' rate (its fast
    // output dynamics die within a step), slower than the LQR.
    let pd = ConstraintTorque::new(&sys, &d.transverse.constraint).unwrap();
    let wp = walk(&sys, &gait, &pd, &x0, 25).unwrap();
    let rate_pd = (wp[24].distance / wp[14].distance).powf(0.1);
    let zd = gait.zero_dynamics_multiplier;
    assert!(
        (rate_pd - zd).abs() < 0.02 * zd,
        "PD rate {rate_pd} vs δ²ψ {zd}"
    );
    assert!(rate < rate_pd);
    // Without transverse feedback (v = 0) the same push is not recovered.
    let open_fb = Stabilizer::open_loop(&d.transverse);
    match walk(&sys, &gait, &open_fb, &x0, 25) {
        Err(_) => {}
        Ok(wo) => assert!(wo.last().unwrap().distance > d0, "open loop recovered?"),
    }
}

#[test]
fn analyze_reports_the_planned_cycle_and_both_loops_by_two_routes() {
    let (code, out, err) = orbitscope(&["analyze", "--scenario", "torso-biped", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let g = &v["planned_cycle"];
    assert!(g["residual"].as_f64().unwrap() < 1e-10);
    assert!(g["simulated_return_error"].as_f64().unwrap() < 1e-8);
    assert!(g["period_s"].as_f64().unwrap() > 0.1);
    let zd = v["zero_dynamics_multiplier"].as_f64().unwrap();
    assert!(zd > 0.0 && zd < 1.0, "{zd}");
    let pairs = |key: &str, route: &str| -> Vec<[f64; 2]> {
        serde_json::from_value(v[key][route].clone()).unwrap()
    };
    for key in ["open_loop_multipliers", "closed_loop_multipliers"] {
        let a = pairs(key, "transverse_monodromy");
        let b = pairs(key, "return_map_variational");
        assert_eq!(a.len(), 5, "x⊥ has dimension 5");
        assert_eq!(b.len(), 5);
        assert!(v[key]["routes_distance"].as_f64().unwrap() < 1e-5, "{key}");
    }
    let open = pairs("open_loop_multipliers", "transverse_monodromy");
    assert!(
        open.iter()
            .any(|c| (c[0] - zd).abs() < 1e-8 && c[1].abs() < 1e-12)
    );
    let closed = v["closed_loop_multipliers"]["spectral_radius"]
        .as_f64()
        .unwrap();
    assert!(closed < 1.0 && closed < zd, "{closed}");
    // The table says which is which.
    let (code, out, err) = orbitscope(&["analyze", "--scenario", "torso-biped"]);
    assert_eq!(code, 0, "{err}");
    for words in [
        "zero dynamics",
        "open loop",
        "closed loop",
        "orbitally stable",
    ] {
        assert!(out.contains(words), "{words} missing:\n{out}");
    }
    // The region of attraction of the closed loop: a small slice around z* converges.
    let (code, out, err) = orbitscope(&[
        "basin",
        "--scenario",
        "torso-biped",
        "--grid",
        "4",
        "--max-steps",
        "40",
        "--half-range",
        "0.5,0.5",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let b: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(b["counts"]["converged"], 16, "{}", b["counts"]);
    // simulate walks from a push; sweep says why not.
    let (code, out, err) = orbitscope(&[
        "simulate",
        "--scenario",
        "torso-biped",
        "--steps",
        "6",
        "--push",
        "10,0",
    ]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(
        out.lines()
            .filter(|l| l.trim_start().starts_with('6'))
            .count(),
        1,
        "{out}"
    );
    let (code, _, err) =
        orbitscope(&["sweep", "--scenario", "torso-biped", "--slope-deg", "0:1:3"]);
    assert_ne!(code, 0);
    assert!(err.contains("planned"), "{err}");
    let (code, _, err) = orbitscope(&[
        "simulate",
        "--scenario",
        "torso-biped",
        "--steps",
        "3",
        "--controller",
        "magic",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("lqr, pd or open"), "{err}");
}

#[test]
fn bad_plan_and_lqr_sections_are_refused_with_their_line() {
    let base = include_str!("../../assets/scenarios/torso-biped.toml");
    let dir = std::env::temp_dir().join(format!("orbitscope-torso-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let cases: [(&str, &str, &str); 5] = [
        ("degree = 5", "degree = 40", "linkage.plan.degree"),
        ("step_rad = 0.25", "step_rad = 2.0", "linkage.plan.step_rad"),
        (
            "guess = [[2.8916, 3.30, 3.3916], [-0.15, -0.15, -0.15]]",
            "guess = [[2.8916, 3.30, 3.3916]]",
            "linkage.plan.guess",
        ),
        ("r = [0.01, 0.01]", "r = [0.01, 0.0]", "linkage.lqr.r"),
        (
            "max_torque_nm = 300.0",
            "max_torque_nm = -1.0",
            "linkage.lqr.max_torque_nm",
        ),
    ];
    for (k, (from, to, field)) in cases.iter().enumerate() {
        assert!(base.contains(from), "{from}");
        let path = dir.join(format!("bad{k}.toml"));
        std::fs::write(&path, base.replace(from, to)).unwrap();
        let err = load(path.to_str().unwrap()).unwrap_err().to_string();
        assert!(err.contains(field), "{field}: {err}");
        let line = base
            .lines()
            .position(|l| l.starts_with(from))
            .map(|i| i + 1)
            .unwrap();
        assert!(
            err.contains(&format!(":{line}:")),
            "{field} line {line}: {err}"
        );
    }
    // A plan for a walker without motors: one degree of underactuation is required.
    let compass = include_str!("../../assets/scenarios/compass-linkage.toml");
    let path = dir.join("compass-plan.toml");
    std::fs::write(
        &path,
        format!(
            "{compass}\n[linkage.plan]\ndegree = 5\nstep_rad = 0.2\nmid_speed_rad_s = 1.0\nguess = [[3.0, 3.1, 3.2]]\n"
        ),
    )
    .unwrap();
    let err = load(path.to_str().unwrap()).unwrap_err().to_string();
    assert!(err.contains("one degree of underactuation"), "{err}");
    // An LQR without a plan.
    let path = dir.join("compass-lqr.toml");
    std::fs::write(
        &path,
        format!(
            "{compass}\n[linkage.lqr]\nq = [1.0, 1.0, 1.0]\nr = [1.0]\nq_jump = [1.0, 1.0, 1.0]\nmax_torque_nm = 10.0\n"
        ),
    )
    .unwrap();
    let err = load(path.to_str().unwrap()).unwrap_err().to_string();
    assert!(err.contains("[linkage.plan]"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
