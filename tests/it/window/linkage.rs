//! Linkages in the real window: a linkage file, the torso biped under its controller, the kneed walker.

use super::*;

/// A user's linkage file through the real window (issue 15.3): typed into the open field it
/// opens (title, status, the wheel drawn where its named points are); the slope field
/// re-solves the gait; the perturbation field and reset make the wheel too slow to roll, and
/// it comes to rest standing; the menu switches to the compass linkage (two links drawn).
#[test]
fn a_linkage_file_opens_in_the_window_and_its_controls_reach_it() {
    let dir = std::env::temp_dir().join(format!("orbitscope-xlinkage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("my-wheel.toml");
    let text = orbitscope::scenario::builtin_text("rimless-wheel")
        .unwrap()
        .replace("kind = \"rimless-wheel\"", "kind = \"linkage\"");
    std::fs::write(&file, text).unwrap();
    let app = XApp::start("linkage", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let mut t = Table { rows: Vec::new() };

    let field = app.widget_where("the open field", |w| w["role"] == "TextInput");
    app.click_widget(&field);
    app.type_text(file.to_str().unwrap());
    app.key("Return");
    let p = app.wait("the wheel", 30.0, |p| {
        snap_str(p, "scenario") == "linkage" && p["snapshot"]["linkage"]["dof"] == 1
    });
    assert_eq!(app.title(), "orbitscope — linkage");
    assert!(
        snap_str(&p, "status").contains("on the gait"),
        "{}",
        snap_str(&p, "status")
    );
    let period = num(&p["snapshot"]["linkage"]["period_s"]);
    assert!((period - 1.0345498).abs() < 1e-6, "{period}");
    t.row(
        "open field + Enter (a linkage file)",
        "the wheel opens",
        format!("linkage, step {period:.6} s, {}", snap_str(&p, "status")),
    );
    // The wheel drawn: the stance spoke between the contact and its tip (the hub).
    let p = freeze(&app);
    let m = &p["snapshot"]["mechanism_px"];
    let (foot, hub) = (point(&m["contact"]), point(&m["stance spoke tip"]));
    let img = app.screenshot();
    let (x, y) = (0.5 * (foot.0 + hub.0), 0.5 * (foot.1 + hub.1));
    let spoke = u8s(orbitscope::systems::linkage::view::LINK_COLORS[0]);
    assert!(
        img.near(x, y, 2.0, spoke, 10) > 0,
        "no spoke at ({x}, {y}): {}",
        app.save_screenshot("linkage-spoke").display()
    );
    assert!(
        img.near(hub.0, hub.1, 3.0, u8s(palette::HIP), 10) > 0,
        "no hub"
    );
    // No compass legs left in the view.
    assert_eq!(
        img.count(view_rect(&p), u8s(palette::SWING_LEG), 6),
        0,
        "swing-leg pixels in the wheel's view"
    );
    t.row(
        "mechanism view",
        "the spoke and the hub where the kinematics put them",
        format!(
            "spoke at ({x:.0}, {y:.0}), hub at ({:.0}, {:.0})",
            hub.0, hub.1
        ),
    );
    resume(&app);

    // The slope field.
    type_into(&app, "linkage slope ψ (deg)", "6");
    let p = app.wait("the gait at 6°", 30.0, |p| {
        (num(&p["snapshot"]["linkage"]["slope_rad"]) - 6f64.to_radians()).abs() < 1e-9
    });
    let w = orbitscope::systems::linkage::rimless::RimlessWheel {
        slope_rad: 6f64.to_radians(),
        ..Default::default()
    };
    let p2 = num(&p["snapshot"]["linkage"]["period_s"]);
    assert!(p2 < period, "steeper rolls faster: {p2} vs {period}");
    t.row(
        "linkage slope field",
        "re-solves the rolling gait",
        format!(
            "step {p2:.6} s at 6° (ω* closed form {:.6} rad/s)",
            w.rolling_rate_rad_s()
        ),
    );
    type_into(&app, "linkage slope ψ (deg)", "4.5837");
    app.wait("back at 0.08 rad", 30.0, |p| {
        (num(&p["snapshot"]["linkage"]["slope_rad"]) - 0.08).abs() < 1e-5
    });

    // The perturbation of the start: too slow to vault over the next spoke.
    type_into(&app, "δq̇0 (rad/s)", "0.3");
    app.wait("the perturbation", 10.0, |p| {
        num(&p["snapshot"]["linkage"]["perturbation"][1]) == 0.3
    });
    app.click("Button", "reset");
    if app.probe()["snapshot"]["playing"] == false {
        app.click("Button", "play");
    }
    let p = app.wait("the wheel at rest", 30.0, |p| {
        p["snapshot"]["linkage"]["at_rest"] == true
    });
    assert!(
        snap_str(&p, "status").contains("came to rest"),
        "{}",
        snap_str(&p, "status")
    );
    t.row(
        "δq̇0 field + reset",
        "a slow wheel rocks back and stands",
        format!(
            "{} strikes back, {}",
            p["snapshot"]["linkage"]["other_strikes"],
            snap_str(&p, "status")
        ),
    );
    app.click("Button", "zero");
    app.wait("no perturbation", 10.0, |p| {
        num(&p["snapshot"]["linkage"]["perturbation"][1]) == 0.0
    });
    t.row("zero", "clears the perturbation", "δq̇0 = 0".into());

    // The basin switch: rolling and standing, bottom right.
    app.click("CheckBox", orbitscope::app::ui::BASIN_LABEL);
    let p = app.wait("the wheel's basin", 60.0, |p| {
        !p["snapshot"]["basin"].is_null()
    });
    app.frames(2);
    let img = app.screenshot();
    let blue = img.count(view(&p, 4), u8s(palette::BASIN[0]), 6)
        + img.count(view(&p, 4), u8s(palette::BASIN[1]), 6)
        + img.count(view(&p, 4), u8s(palette::BASIN[2]), 6);
    let green = img.count(view(&p, 4), u8s(palette::BASIN[3]), 6);
    assert!(
        blue > 2000 && green > 2000,
        "basin view: {blue} rolling px, {green} standing px: {}",
        app.save_screenshot("linkage-basin").display()
    );
    t.row(
        "basin switch (the wheel)",
        "rolling and standing basins bottom right",
        format!(
            "{blue} px converged, {green} px at rest; {}",
            snap_str(&p, "status")
        ),
    );
    app.click("CheckBox", orbitscope::app::ui::BASIN_LABEL);

    // The menu: the compass linkage, two links drawn.
    pick_scenario(&app, "compass-linkage");
    app.wait("the compass linkage", 30.0, |p| {
        snap_str(p, "scenario") == "compass-linkage"
    });
    // (The wheel at rest had stopped the playback.)
    if app.probe()["snapshot"]["playing"] == false {
        app.click("Button", "play");
    }
    app.wait("the compass linkage walking", 30.0, |p| {
        snap_str(p, "scenario") == "compass-linkage"
            && p["snapshot"]["linkage"]["dof"] == 2
            && num(&p["snapshot"]["t_s"]) > 0.05
    });
    let p = freeze(&app);
    let m = &p["snapshot"]["mechanism_px"];
    let img = app.screenshot();
    let (foot, hip) = (point(&m["contact"]), point(&m["stance leg tip"]));
    let (x, y) = (0.7 * foot.0 + 0.3 * hip.0, 0.7 * foot.1 + 0.3 * hip.1);
    assert!(
        img.near(x, y, 2.0, spoke, 10) > 0,
        "no stance leg at ({x}, {y}): {}",
        app.save_screenshot("linkage-leg").display()
    );
    t.row(
        "scenario menu → compass-linkage",
        "the two-link walker",
        format!("stance leg at ({x:.0}, {y:.0})"),
    );
    app.save_screenshot("linkage-compass");
    std::fs::remove_dir_all(&dir).ok();
    assert_eq!(t.rows.len(), 7);
}

/// The torso biped through the real window (issue 15): picked from the menu it walks its
/// planned cycle under the transverse LQR, the hip motor's torque drawn as an arc at the hip;
/// the "push → 10 N·s" button, pressed just after a strike, knocks it off the cycle and the
/// distance to it falls back at the closed-loop rate; the LQR switch off (v = 0) lets it drift off the cycle until it fails,
/// on + reset walks again; the "Q on I" slider retunes (a new ρ).
#[test]
fn the_torso_biped_walks_in_the_window_and_its_controller_reaches_it() {
    use orbitscope::systems::linkage::panel::LQR_LABEL;
    let app = XApp::start("torso", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let mut t = Table { rows: Vec::new() };
    pick_scenario(&app, "torso-biped");
    let lk = |p: &Value| p["snapshot"]["linkage"].clone();
    let p = app.wait("the torso biped walking", 60.0, |p| {
        snap_str(p, "scenario") == "torso-biped"
            && p["snapshot"]["linkage"]["lqr_on"] == true
            && p["snapshot"]["linkage"]["strikes"].as_u64() >= Some(2)
    });
    let rho = num(&lk(&p)["spectral_radius"]);
    assert!(rho < 0.7, "{rho}");
    assert!(
        snap_str(&p, "status").contains("transverse LQR"),
        "{}",
        snap_str(&p, "status")
    );
    t.row(
        "scenario menu → torso-biped",
        "walks the planned cycle under the LQR",
        format!("ρ = {rho:.4}, {}", snap_str(&p, "status")),
    );
    // The torque arc at the hip (its colour within a torso's length of the hip point), with
    // the torques read from the same frame.
    // Paused where the hip torque is large: the screenshot and the torques are of the same
    // frozen frame (a pause that lands on a small torque plays on and tries again).
    let mut p = Value::Null;
    for _ in 0..10 {
        app.wait("a large hip torque", 30.0, |p| {
            p["snapshot"]["linkage"]["torques_nm"][0]
                .as_f64()
                .is_some_and(|u| u.abs() > 40.0)
        });
        p = freeze(&app);
        if num(&p["snapshot"]["linkage"]["torques_nm"][0]).abs() > 20.0 {
            break;
        }
        resume(&app);
    }
    let img = app.screenshot();
    let hip = point(&p["snapshot"]["mechanism_px"]["hip"]);
    let purple = u8s(orbitscope::systems::linkage::view::MOTOR_COLORS[0]);
    let arc = img.near(hip.0, hip.1, 45.0, purple, 12);
    assert!(
        arc > 20,
        "no torque arc near the hip {hip:?} ({arc} px, u = {}): {}",
        p["snapshot"]["linkage"]["torques_nm"],
        app.save_screenshot("torso-arc").display()
    );
    t.row(
        "mechanism view",
        "the hip motor's torque as an arc at the hip",
        format!(
            "{arc} arc px within 45 px of the hip, u = {}",
            p["snapshot"]["linkage"]["torques_nm"]
        ),
    );
    // A push just after a strike, recovered. (Paused since the arc's check: step to the next
    // strike, apply it, push — the phase tests/it/torso_biped.rs pushes at. The test used to press
    // "push → 25 N·s" at whatever phase the click hit; it fell now and then: 25 N·s just
    // after a strike is outside the closed loop's region with the motors' 300 N·m, as
    // `simulate --scenario torso-biped --push=25,0` says (20 N·s recovers).)
    app.click("Button", "step");
    app.wait("stopped before a strike", 20.0, |p| {
        snap_str(p, "status").contains("just before it")
    });
    app.click("Button", "step");
    app.wait("the strike applied", 20.0, |p| {
        snap_str(p, "status").contains("relabelling applied")
    });
    let before = lk(&app.probe())["strikes"].as_u64().unwrap();
    app.click("Button", "push → 10 N·s");
    let p = app.wait("pushed", 10.0, |p| {
        snap_str(p, "status").contains("pushed at the hip")
    });
    let pushed_at = lk(&p)["strikes"].as_u64().unwrap();
    assert_eq!(pushed_at, before, "pushed right after strike {before}");
    resume(&app);
    let p = app.wait("eight strikes after the push", 60.0, |p| {
        p["snapshot"]["linkage"]["strikes"].as_u64() >= Some(pushed_at + 9)
    });
    let d: Vec<f64> = lk(&p)["distances"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    // distances[k] is after strike k (the start first): the strike after the push on.
    let first = d[pushed_at as usize + 1];
    let last = *d.last().unwrap();
    assert!(first > 1e-2, "the push moved it off the cycle: {first}");
    let k = (d.len() - 1 - (pushed_at as usize + 1)) as f64;
    let rate = (last / first).powf(1.0 / k);
    assert!(rate < 0.8 && last < 0.1 * first, "rate {rate}: {d:?}");
    t.row(
        "push → 10 N·s just after a strike",
        "knocked off the cycle, recovered at the closed-loop rate",
        format!(
            "|z − z*| {first:.3e} → {last:.3e} in {k} strikes: {rate:.3} per strike (ρ = {rho:.3})"
        ),
    );
    // LQR off: v = 0 drifts off the unstable open loop.
    app.click("CheckBox", LQR_LABEL);
    let p = app.wait("the LQR off", 10.0, |p| {
        p["snapshot"]["linkage"]["lqr_on"] == false
    });
    let open_rho = num(&lk(&p)["spectral_radius"]);
    assert!(open_rho > 1.0, "{open_rho}");
    app.click("Button", "push → 10 N·s");
    let p = app.wait("it fails without the LQR", 60.0, |p| {
        p["snapshot"]["linkage"]["stopped"] == true
    });
    t.row(
        "transverse LQR on (unticked) + push",
        "v = 0: the open loop drifts off and fails",
        format!("open-loop ρ = {open_rho:.2}; {}", snap_str(&p, "status")),
    );
    app.click("CheckBox", LQR_LABEL);
    app.wait("the LQR on", 10.0, |p| {
        p["snapshot"]["linkage"]["lqr_on"] == true
    });
    app.click("Button", "reset");
    if app.probe()["snapshot"]["playing"] == false {
        app.click("Button", "play");
    }
    let p = app.wait("walking again", 30.0, |p| {
        p["snapshot"]["linkage"]["stopped"] == false
            && p["snapshot"]["linkage"]["strikes"].as_u64() >= Some(2)
    });
    t.row(
        "transverse LQR on (ticked) + reset",
        "walks again",
        format!("strike {}", lk(&p)["strikes"]),
    );
    // A weight slider retunes.
    let q0 = num(&lk(&app.probe())["lqr_q"][0]);
    slide(&app, "Q on I", 0.75);
    let p = app.wait("retuned", 30.0, |p| {
        (num(&p["snapshot"]["linkage"]["lqr_q"][0]) - q0).abs() > 1e-9
    });
    let rho2 = num(&lk(&p)["spectral_radius"]);
    assert!((rho2 - rho).abs() > 1e-4 && rho2 < 1.0, "{rho} → {rho2}");
    t.row(
        "Q on I slider",
        "re-solves the Riccati equation on the same cycle",
        format!(
            "Q_I {q0} → {:.1}, ρ {rho:.4} → {rho2:.4}",
            num(&lk(&p)["lqr_q"][0])
        ),
    );
    app.save_screenshot("torso");
    assert_eq!(t.rows.len(), 6);
}

/// The kneed walker through the real window (issue 15): picked from the menu it walks, its
/// three links drawn (the shank where the kinematics put it, bent at the knee during the
/// swing); "step" stops just before the knee strike, and again applies it (the knee locks).
#[test]
fn the_kneed_walker_walks_in_the_window_and_step_shows_its_knee_strike() {
    let app = XApp::start("kneed", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    pick_scenario(&app, "kneed-walker");
    let p = app.wait("the kneed walker walking", 60.0, |p| {
        snap_str(p, "scenario") == "kneed-walker"
            && p["snapshot"]["linkage"]["strikes"].as_u64() >= Some(2)
    });
    assert!(
        snap_str(&p, "status").contains("knee strike"),
        "{}",
        snap_str(&p, "status")
    );
    // Paused right after a reset, step to the knee strike.
    app.click("Button", "reset");
    let p = freeze(&app);
    assert_eq!(p["snapshot"]["linkage"]["strikes"], 0);
    app.click("Button", "step");
    let p = app.wait("stopped before the knee strike", 20.0, |p| {
        snap_str(p, "status").contains("at the knee strike")
    });
    let t_knee = num(&p["snapshot"]["t_s"]);
    assert!((0.2..0.5).contains(&t_knee), "{t_knee}");
    // The shank drawn between the knee and the swing foot.
    let p = app.frames(2);
    let m = &p["snapshot"]["mechanism_px"];
    let (knee, foot) = (point(&m["knee"]), point(&m["swing foot"]));
    let img = app.screenshot();
    let shank = u8s(orbitscope::systems::linkage::view::LINK_COLORS[2]);
    let (x, y) = (0.5 * (knee.0 + foot.0), 0.5 * (knee.1 + foot.1));
    assert!(
        img.near(x, y, 2.0, shank, 12) > 0,
        "no shank at ({x}, {y}): {}",
        app.save_screenshot("kneed-shank").display()
    );
    app.click("Button", "step");
    let p = app.wait("the knee locked", 20.0, |p| {
        snap_str(p, "status").contains("the knee locks")
    });
    let s = &p["snapshot"]["linkage"]["state"];
    assert!((num(&s[2]) - num(&s[4])).abs() < 1e-9, "knee straight: {s}");
    app.save_screenshot("kneed");
}
