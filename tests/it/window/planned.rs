//! The planned compass in the real window: the limping cycle.

use super::*;

/// The limping cycle through the real window: picked from the scenario menu, planned on its
/// thread, walked (both arcs in turn); the Numbers panel shows where each jump lands against
/// its own γ+ as the frame computed it; the switch "surface Z and γ±" draws the two surfaces in
/// the 3-D view (pixels change there, paused).
#[test]
fn the_limping_cycle_walks_in_the_window_and_shows_both_surfaces() {
    let app = XApp::start("limping", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    pick_scenario(&app, "compass-limping");
    let p = app.wait("the limp planned and walking", 60.0, |p| {
        snap_str(p, "scenario") == "compass-limping"
            && !p["snapshot"]["plan"].is_null()
            && num(&p["snapshot"]["step_index"]) >= 3.0
    });
    assert_eq!(app.title(), "orbitscope — compass-limping");
    assert!(p["snapshot"]["fallen"] == false);
    let gap = num(&p["snapshot"]["plan"]["gaps"][0]["own_gamma_plus"]);
    assert!(gap > 0.05, "{}", p["snapshot"]["plan"]);
    let want = format!(
        "{} = [{:.2e}, ",
        orbitscope::systems::planned::panel::GAP_LABEL,
        gap
    );
    let labels = text_values(&p);
    assert!(
        labels.iter().any(|l| l.starts_with(&want)),
        "{want} in {labels:?}"
    );
    // Both arcs are walked: the arc index changes.
    let arc = num(&p["snapshot"]["arc"]);
    app.wait("the other arc", 10.0, |q| num(&q["snapshot"]["arc"]) != arc);
    // The surfaces, drawn when switched on (compared paused).
    let p = freeze(&app);
    let r3 = view(&p, 2);
    let before = app.screenshot();
    app.click(
        "CheckBox",
        orbitscope::systems::compass::panel::Z_SURFACE_LABEL,
    );
    app.wait("Z on", 10.0, |q| {
        q["widgets"].as_array().unwrap().iter().any(|w| {
            w["label"] == orbitscope::systems::compass::panel::Z_SURFACE_LABEL
                && w["toggled"] == true
        })
    });
    app.frames(2);
    let after = app.screenshot();
    let n = changed(&before, &after, r3);
    let area = r3[2] * r3[3];
    let shot = app.save_screenshot("limping-z");
    eprintln!("the limping walker with Z1, Z2: {}", shot.display());
    assert!(
        n as f64 > 0.05 * area,
        "{n} of {area} px changed in the 3-D view: {}",
        shot.display()
    );
}
