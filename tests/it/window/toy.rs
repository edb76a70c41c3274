//! The lecture's toy system in the real window.

use super::*;

/// Issue 14.4: the lecture's toy system is in the app — picked from the menu, its cycle chosen
/// and its start put above and below the cycle with the panel's buttons; the iterates the
/// window reports are the closed-form map v ↦ v sin v, creeping back from above and drifting
/// away from below; "step" stops at a reset; the views draw the toy, not a walker.
#[test]
fn the_toy_runs_in_the_window_and_shows_its_semi_stability() {
    let app = XApp::start("toy", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    pick_scenario(&app, "toy");
    let p = app.wait("the toy running", 30.0, |p| {
        snap_str(p, "scenario") == "toy" && num(&p["snapshot"]["toy"]["resets"]) >= 1.0
    });
    assert_eq!(app.title(), "orbitscope — toy");
    let labels = text_values(&p);
    assert!(
        labels.iter().any(|l| l.starts_with("v* (planner)")),
        "{labels:?}"
    );
    // The iterates against the closed form, and their side of the cycle.
    let side = |p: &Value| -> Vec<f64> {
        let t = &p["snapshot"]["toy"];
        let v_star = num(&t["v_star"]);
        let it: Vec<f64> = t["iterates"].as_array().unwrap().iter().map(num).collect();
        for w in it.windows(2) {
            let v = w[0];
            assert!((w[1] - v * v.sin()).abs() < 1e-7, "{it:?}");
        }
        it.iter().map(|v| v - v_star).collect()
    };
    // Four resets a second (an arc lasts π s).
    type_into(&app, "speed ×", "4");
    app.wait("speed 4", 10.0, |p| num(&p["snapshot"]["speed"]) == 4.0);
    app.click("Button", "n = 0");
    app.wait("the cycle n = 0", 10.0, |p| {
        p["snapshot"]["toy"]["cycle_n"] == 0
    });
    app.click("Button", "start below");
    // (The click sends the perturbation, a reset and play: a snapshot between them shows the
    // new perturbation over the old run, so the run is known new by its first iterate.)
    let restarted = |p: &Value, dv: f64| {
        let t = &p["snapshot"]["toy"];
        let first = t["iterates"].get(0).map_or(f64::NAN, num) - num(&t["v_star"]);
        num(&t["perturbation"]) == dv && (first - dv).abs() < 1e-9 && num(&t["resets"]) >= 3.0
    };
    let p = app.wait("three resets from below", 30.0, |p| restarted(p, -0.05));
    let e = side(&p);
    assert!(
        e.windows(2).all(|w| w[1] < w[0] && w[1] < 0.0),
        "below: away from the cycle {e:?}"
    );
    app.click("Button", "start above");
    let p = app.wait("three resets from above", 30.0, |p| restarted(p, 0.05));
    let e = side(&p);
    assert!(
        e.windows(2).all(|w| 0.0 < w[1] && w[1] < w[0]),
        "above: back to the cycle {e:?}"
    );
    // "step": just before the next reset, on θ = 0, at a multiple of π.
    freeze(&app);
    app.click("Button", "step");
    let p = app.wait("just before a reset", 10.0, |p| {
        snap_str(p, "status").contains("just before it")
    });
    let t = num(&p["snapshot"]["t_s"]);
    let k = (t / std::f64::consts::PI).round();
    assert!((t - k * std::f64::consts::PI).abs() < 1e-7, "t = {t}");
    assert!(num(&p["snapshot"]["toy"]["state"][0]).abs() < 1e-7);
    // The views: the current state's cross where the plane view puts it, the return map's
    // curve in blue, no walker.
    let c = point(&p["snapshot"]["mechanism_px"]["state"]);
    let img = app.screenshot();
    assert!(
        img.near(c.0, c.1, 3.0, u8s(palette::CURRENT), 30) > 0,
        "no cursor at {c:?}: {}",
        app.save_screenshot("toy-cursor").display()
    );
    let map = view(&p, 1);
    assert!(
        img.count(map, u8s(palette::CYCLE_Q1), 30) > 200,
        "no return map"
    );
    assert_eq!(img.count(all_views(&p), u8s(palette::STANCE_LEG), 8), 0);
    // The δv field sets the next start; "kick" adds it to θ̇ now.
    type_into(&app, "δv (rad/s) of the start", "0.02");
    app.wait("δv = 0.02", 10.0, |p| {
        num(&p["snapshot"]["toy"]["perturbation"]) == 0.02
    });
    let before = num(&app.frames(1)["snapshot"]["toy"]["state"][1]);
    app.click("Button", "kick");
    let p = app.wait("the kick", 10.0, |p| {
        snap_str(p, "status").starts_with("kicked")
    });
    // The held reset is applied first (θ̇− = −v → v sin v), then δv added.
    let after = num(&p["snapshot"]["toy"]["state"][1]);
    let v = -before;
    assert!(
        (after - (v * v.sin() + 0.02)).abs() < 1e-7,
        "{before} → {after}"
    );
    resume(&app);
    pick_scenario(&app, "compass");
    app.wait("the walker again", 30.0, |p| {
        snap_str(p, "scenario") == "compass" && num(&p["snapshot"]["t_s"]) > 0.2
    });
    assert_walker_drawn(&app);
}
