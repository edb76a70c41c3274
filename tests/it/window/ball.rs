//! The bouncing ball (the system added through the recipe) in the real window.

use super::*;

/// Picked from the menu, the ball bounces onto its bounce; its numbers show Newton's z*
/// against the closed form; the δv field and "kick the ball" change the ball's velocity by δv
/// at once; "step" stops just before an impact, on the table; the views draw the table and the
/// ball, no walker.
#[test]
fn the_ball_bounces_in_the_window_and_takes_a_kick() {
    let app = XApp::start("ball", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    pick_scenario(&app, "bouncing-ball");
    let p = app.wait("the ball bouncing", 30.0, |p| {
        snap_str(p, "scenario") == "bouncing-ball" && num(&p["snapshot"]["ball"]["impacts"]) >= 3.0
    });
    assert_eq!(app.title(), "orbitscope — bouncing-ball");
    let labels = text_values(&p);
    assert!(
        labels.iter().any(|l| l.contains("(Newton)"))
            && labels.iter().any(|l| l.contains("(closed form)")),
        "{labels:?}"
    );
    // The impacts' iterates close in on z*.
    let p = app.wait("ten impacts", 30.0, |p| {
        num(&p["snapshot"]["ball"]["impacts"]) >= 10.0
    });
    let d: Vec<f64> = p["snapshot"]["ball"]["distances"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    assert!(d.last().unwrap() < &(0.1 * d[0]), "distances {d:?}");
    // "step": just before the next impact, the ball on the table.
    freeze(&app);
    app.click("Button", "step");
    let p = app.wait("just before an impact", 10.0, |p| {
        snap_str(p, "status").contains("just before it")
    });
    let s = &p["snapshot"]["ball"]["state"];
    let (y, phase) = (num(&s[0]), num(&s[2]));
    assert!(
        (y - 0.0125 * phase.sin()).abs() < 1e-9,
        "y = {y} at the phase {phase}"
    );
    // The views: the table's slab in the mechanism view, the height plot, no walker.
    let img = app.screenshot();
    assert!(
        img.count(view(&p, 0), u8s(palette::GROUND), 10) > 500,
        "no table: {}",
        app.save_screenshot("ball-table").display()
    );
    assert!(
        img.count(view(&p, 1), u8s(palette::LIVE), 30) > 50,
        "no heights"
    );
    assert_eq!(img.count(all_views(&p), u8s(palette::STANCE_LEG), 8), 0);
    app.click("Button", "step");
    app.wait("just after the impact", 10.0, |p| {
        snap_str(p, "status").ends_with("step again for the next one")
    });
    // δv = 0.1 m/s, then "kick the ball": the velocity now changes by exactly that.
    type_into(&app, "δv (m/s)", "0.1");
    app.wait("δv = 0.1", 10.0, |p| {
        num(&p["snapshot"]["ball"]["perturbation"][0]) == 0.1
    });
    let before = num(&app.frames(1)["snapshot"]["ball"]["state"][1]);
    app.click("Button", "kick the ball");
    let p = app.wait("the kick", 10.0, |p| {
        snap_str(p, "status").starts_with("kicked")
    });
    let after = num(&p["snapshot"]["ball"]["state"][1]);
    assert!((after - before - 0.1).abs() < 1e-9, "{before} → {after}");
    app.save_screenshot("ball");
    resume(&app);
    pick_scenario(&app, "compass");
    app.wait("the walker again", 30.0, |p| {
        snap_str(p, "scenario") == "compass" && num(&p["snapshot"]["t_s"]) > 0.2
    });
    assert_walker_drawn(&app);
}
