//! The compass biped in the real window: the slope, step to the impact, the time scrubber, the linearization window.

use super::*;

/// Issue 13.2: a round trip through a steep slope comes back to the same gait (continuation
/// from the current gait, not a jump to the short-step family), and says where it is.
#[test]
fn a_slope_round_trip_through_10_degrees_stays_on_the_gait_family() {
    let app = XApp::start("slope", &[]);
    let p0 = app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let te0 = num(&p0["snapshot"]["period_s"]);
    let rho0 = num(&p0["snapshot"]["spectral_radius"]);
    // The app opens at the lecture's ψ = 0.05 rad (not the 3-decimal 2.865° of the field).
    assert!(
        (num(&p0["snapshot"]["slope_rad"]) - 0.05).abs() < 1e-15,
        "{}",
        p0["snapshot"]["slope_rad"]
    );
    assert!(
        (te0 - 0.7324).abs() < 1e-4 && (rho0 - 0.5821).abs() < 1e-4,
        "Te {te0}, ρ {rho0}"
    );

    type_slope(&app, "10");
    let p = app.wait("the gait at 10°", 60.0, |p| {
        (num(&p["snapshot"]["slope_rad"]).to_degrees() - 10.0).abs() < 1e-9
    });
    // The long-step family at 10° (Te 0.8256 s; the short-step gait there is far shorter).
    let te10 = num(&p["snapshot"]["period_s"]);
    assert!(
        (te10 - 0.8256).abs() < 1e-3,
        "Te at 10° = {te10}: {}",
        snap_str(&p, "status")
    );

    type_slope(&app, "2.865");
    let p = app.wait("the gait back at 2.865°", 60.0, |p| {
        (num(&p["snapshot"]["slope_rad"]).to_degrees() - 2.865).abs() < 1e-9
    });
    let te = num(&p["snapshot"]["period_s"]);
    let rho = num(&p["snapshot"]["spectral_radius"]);
    assert!(
        (te - 0.732418).abs() < 1e-5 && (rho - 0.5821).abs() < 1e-3,
        "back at 2.865°: Te = {te}, ρ = {rho} ({})",
        snap_str(&p, "status")
    );
    // The status line says which gait it is.
    let status = p["widgets"].as_array().unwrap().iter().any(|w| {
        w["value"]
            .as_str()
            .is_some_and(|v| v.contains("Te = 0.7324 s, ρ = 0.5821"))
    });
    assert!(status, "the status line shows the gait");

    // Radians typed into the same field: exactly 0.06 rad, shown as 3.438°.
    type_into_as(
        &app,
        orbitscope::systems::compass::panel::SLOPE_LABEL,
        "0.06 rad",
        0.06f64.to_degrees(),
    );
    let p = app.wait("the gait at 0.06 rad", 60.0, |p| {
        num(&p["snapshot"]["slope_rad"]) == 0.06
    });
    assert!(
        snap_str(&p, "status").contains("3.438°"),
        "{}",
        snap_str(&p, "status")
    );
    app.save_screenshot("slope-0.06-rad");
}

/// Issue 13.4: "step" stops exactly at the impact, at x*(Te−), and the next press shows the
/// jump to x*(0+) at the same instant; the window shows the walker in those poses.
#[test]
fn step_freezes_at_the_impact_and_then_shows_the_jump() {
    let app = XApp::start("step", &["--paused"]);
    let p = app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let te = num(&p["snapshot"]["period_s"]);
    let (pre, post) = (state(&p, "pre_impact"), state(&p, "fixed_point"));
    for k in 1..=2u64 {
        app.click("Button", "step");
        let p = app.wait("the stop before the impact", 20.0, |p| {
            (num(&p["snapshot"]["t_s"]) - k as f64 * te).abs() < 1e-8
        });
        assert_eq!(p["snapshot"]["step_index"].as_u64(), Some(k - 1));
        let d = max_diff(state(&p, "state"), pre);
        assert!(d < 1e-7, "impact {k}: x(Te−) off the cycle's by {d:e}");
        assert!(
            snap_str(&p, "status").contains("just before it"),
            "{}",
            snap_str(&p, "status")
        );
        // Both feet on the slope in the picture: the swing foot is where the kinematics put it.
        assert_walker_on_screen(&app);

        app.click("Button", "step");
        let p = app.wait("the jump", 20.0, |p| {
            p["snapshot"]["step_index"].as_u64() == Some(k)
        });
        assert!(
            (num(&p["snapshot"]["t_s"]) - k as f64 * te).abs() < 1e-8,
            "the jump takes no time"
        );
        let d = max_diff(state(&p, "state"), post);
        assert!(d < 1e-7, "impact {k}: x(0+) off the cycle's by {d:e}");
        assert!(
            snap_str(&p, "status").contains("): x(0+) = ["),
            "{}",
            snap_str(&p, "status")
        );
        assert_walker_on_screen(&app);
    }
}

/// The time scrubber through the real window: a click on its rail shows that instant (the
/// walker drawn where the motion was), "◀ x(T−)" stops just before the last jump, "x(0+) ▶"
/// just after it, and play goes on from there.
#[test]
fn the_time_scrubber_rewinds_the_walker_and_steps_to_the_jump() {
    let app = XApp::start("scrubber", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    app.wait("three seconds walked", 60.0, |p| {
        num(&p["snapshot"]["t_s"]) > 3.0
    });
    let p = freeze(&app);
    let tl = p["snapshot"]["timeline"].clone();
    let (start, end) = (num(&tl["start_s"]), num(&tl["end_s"]));
    assert!(end - start > 2.0, "{tl}");
    let steps_end = num(&p["snapshot"]["step_index"]);
    let before = app.screenshot();
    slide(&app, orbitscope::app::ui::SCRUB_LABEL, 0.3);
    let p = app.wait("scrubbed back", 10.0, |p| {
        num(&p["snapshot"]["t_s"]) < end - 0.5
    });
    let t = num(&p["snapshot"]["t_s"]);
    let want = start + 0.3 * (end - start);
    assert!(
        (t - want).abs() < 0.08 * (end - start),
        "t = {t} for 30 % of {start}..{end}"
    );
    assert_eq!(p["snapshot"]["playing"], false);
    // The walker is drawn as it was then: fewer steps, another pose.
    app.frames(2);
    let p = app.frames(1);
    assert!(num(&p["snapshot"]["step_index"]) < steps_end);
    let back = app.screenshot();
    let moved = changed(&before, &back, view(&p, 0));
    assert!(moved > 200, "the walker view changed by {moved} px");
    // Back to the last jump: x(Te−), held; then past it: x(0+), one step more.
    let steps = num(&p["snapshot"]["step_index"]);
    app.click("Button", orbitscope::app::ui::BEFORE_JUMP_LABEL);
    let p = app.wait("held at the jump", 10.0, |p| {
        p["snapshot"]["timeline"]["held"] == true
    });
    let e = num(&p["snapshot"]["t_s"]);
    let events: Vec<f64> = p["snapshot"]["timeline"]["events_s"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    assert!(
        events.iter().any(|x| (x - e).abs() < 1e-9) && e <= t,
        "held at {e}, events {events:?}"
    );
    assert!(
        p["snapshot"]["status"]
            .as_str()
            .unwrap()
            .contains("just before it"),
        "{}",
        p["snapshot"]["status"]
    );
    assert_eq!(num(&p["snapshot"]["step_index"]), steps - 1.0);
    app.click("Button", orbitscope::app::ui::AFTER_JUMP_LABEL);
    let p = app.wait("past the jump", 10.0, |p| {
        p["snapshot"]["timeline"]["held"] == false
    });
    assert!((num(&p["snapshot"]["t_s"]) - e).abs() < 1e-9);
    assert_eq!(num(&p["snapshot"]["step_index"]), steps);
    app.save_screenshot("scrubbed");
    // Play goes on from the instant shown.
    app.click("Button", "play");
    let p = app.wait("walking on", 10.0, |p| num(&p["snapshot"]["t_s"]) > e + 0.3);
    assert_eq!(p["snapshot"]["playing"], true);
}

/// The linearization window through the real window: the button opens it, the worker
/// computes what `analyze compass --transverse` prints, the window shows A0 and the lecture's
/// numbers, and its close button closes it.
#[test]
fn the_linearization_window_opens_with_a0_and_the_lecture_numbers() {
    use orbitscope::systems::compass::panel::{LINEARIZATION_LABEL, LINEARIZATION_TITLE};
    let app = XApp::start("linearization", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    freeze(&app);
    let b = app.widget_where("the linearization button", |w| {
        w["label"].as_str() == Some(LINEARIZATION_LABEL)
    });
    app.click_widget(&b);
    let p = app.wait("the linearization", 20.0, |p| {
        !p["snapshot"]["linearization"].is_null()
    });
    let a0 = &p["snapshot"]["linearization"]["a0"];
    let shown = |p: &Value, text: &str| {
        p["widgets"].as_array().unwrap().iter().any(|w| {
            w["label"].as_str().is_some_and(|l| l.contains(text))
                || w["value"].as_str().is_some_and(|l| l.contains(text))
        })
    };
    // A0's first entry as the window prints it, and the lecture's table.
    let first = format!("{:+.6}", num(&a0[0][0]));
    let p = app.wait("A0 in the window", 10.0, |p| {
        shown(p, &first) && shown(p, "A0 = L Φ⊥(Te)")
    });
    assert!(shown(&p, LINEARIZATION_TITLE));
    assert!(shown(&p, "The lecture's numbers"), "the lecture's table");
    assert!(shown(&p, "cos ∠(m+, f*(0))"));
    app.save_screenshot("linearization");
    // Closed with the button again.
    app.click_widget(&b);
    app.wait("closed", 10.0, |p| !shown(p, "A0 = L Φ⊥(Te)"));
}

/// The compass-lqr weights in the real window: typing R retunes the walking controller on its
/// gait (the status says so, the probe's R and closed-loop ρ follow, ρ moves as a dearer
/// torque makes it slower) and the walker keeps walking.
#[test]
fn typing_r_retunes_the_walking_controller_in_the_window() {
    let app = XApp::start("retune", &["--scenario", "compass-lqr"]);
    let p = app.wait("the controller", 30.0, |p| {
        !p["snapshot"]["controller"]["closed_loop_radius"].is_null()
    });
    let before = num(&p["snapshot"]["controller"]["closed_loop_radius"]);
    type_into_as(&app, "R on torque", "10", 10.0);
    let p = app.wait("retuned", 20.0, |p| {
        snap_str(p, "status").contains("retuned") && num(&p["snapshot"]["controller"]["r"]) == 10.0
    });
    let after = num(&p["snapshot"]["controller"]["closed_loop_radius"]);
    assert!(
        after > before + 1e-3,
        "ρ {before} → {after} with a dearer torque"
    );
    let steps = num(&p["snapshot"]["step_index"]);
    let p = app.wait("walking on", 20.0, |p| {
        num(&p["snapshot"]["step_index"]) >= steps + 3.0
    });
    assert!(p["snapshot"]["fallen"] == false);
    eprintln!(
        "retuned in the window: ρ {before:.4} → {after:.4}: {}",
        app.save_screenshot("compass-lqr-retuned").display()
    );
}
