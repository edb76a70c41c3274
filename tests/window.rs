//! The windowed app under a virtual X server (Xvfb): it starts, renders frames, writes a
//! screenshot of the window's frame and exits 0. `scripts/test.sh` installs `xvfb`.

use std::process::Command;

/// Runs the app under Xvfb with `args`, returns how many pixels of the window's last frame
/// have the colour `rgba`.
fn window_pixels(name: &str, args: &[&str], rgba: [f32; 4]) -> usize {
    let have_xvfb = Command::new("sh")
        .args(["-c", "command -v xvfb-run"])
        .output()
        .is_ok_and(|o| o.status.success());
    assert!(
        have_xvfb,
        "xvfb-run not found: install Debian's xvfb and xauth (scripts/test.sh does)"
    );
    let dir = std::env::temp_dir().join(format!("orbitscope-window-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let shot = dir.join("window.png");
    let out = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 1400x900x24"])
        .arg(env!("CARGO_BIN_EXE_orbitscope"))
        .arg("app")
        .args(args)
        .arg("--screenshot-out")
        .arg(&shot)
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .expect("xvfb-run runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "app failed: {stderr}");
    let decoder = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&shot).expect("screenshot written"),
    ));
    let mut reader = decoder.read_info().unwrap();
    let (w, h) = (reader.info().width, reader.info().height);
    assert!(w >= 640 && h >= 400, "{w}x{h}");
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    let c = rgba.map(|c| (c * 255.0).round() as u8);
    let n = buf
        .chunks_exact(4)
        .filter(|p| p[0] == c[0] && p[1] == c[1] && p[2] == c[2])
        .count();
    std::fs::remove_dir_all(&dir).ok();
    n
}

#[test]
fn app_opens_a_window_renders_and_exits() {
    // The walker's stance leg is in the picture.
    let n = window_pixels(
        "compass",
        &["--exit-after-frames", "20"],
        orbitscope::render::scene::palette::STANCE_LEG,
    );
    assert!(n > 100, "only {n} stance-leg pixels");
}

#[test]
fn app_opens_the_devil_stick() {
    // The worker plans the cycle first (about half a second): enough frames for the stick to
    // arrive.
    let n = window_pixels(
        "stick",
        &["--scenario", "devil-stick", "--exit-after-frames", "150"],
        orbitscope::render::scene::palette::STICK,
    );
    assert!(n > 100, "only {n} stick pixels");
}

#[path = "common/xwindow.rs"]
mod xwindow;

use orbitscope::render::scene::palette;
use serde_json::Value;
use xwindow::{XApp, point};

fn u8s(c: [f32; 4]) -> [u8; 3] {
    [0, 1, 2].map(|i| (c[i] * 255.0).round() as u8)
}

fn snap_str<'a>(p: &'a Value, key: &str) -> &'a str {
    p["snapshot"][key].as_str().unwrap_or("")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Opens the scenario menu and picks `name`.
fn pick_scenario(app: &XApp, name: &str) {
    let menu = app.widget_where("the scenario menu", |w| {
        w["role"] == "ComboBox"
            && w["label"].is_null()
            && ["compass", "compass-lqr", "devil-stick"]
                .contains(&w["value"].as_str().unwrap_or(""))
    });
    app.click_widget(&menu);
    app.click("Button", name);
}

/// Pauses with the panel's button and returns a frame drawn paused (the screen then shows the
/// state the frame's snapshot has).
fn freeze(app: &XApp) -> Value {
    if app.probe()["snapshot"]["playing"] == true {
        app.click("Button", "pause");
    }
    let p = app.wait("paused", 20.0, |p| p["snapshot"]["playing"] == false);
    let seq = p["snapshot"]["seq"].clone();
    app.frames(2);
    let p = app.probe();
    assert_eq!(
        p["snapshot"]["seq"], seq,
        "a paused session publishes nothing new"
    );
    p
}

/// Plays again with the panel's button.
fn resume(app: &XApp) {
    app.click("Button", "play");
    app.wait("playing", 20.0, |p| p["snapshot"]["playing"] == true);
}

/// The walker is drawn where its kinematics put it (paused for the check), with no stick.
fn assert_walker_drawn(app: &XApp) {
    let p = freeze(app);
    assert_walker_on_screen(app);
    assert_eq!(
        app.screenshot()
            .count(view_rect(&p), u8s(palette::STICK), 8),
        0,
        "stick pixels in the walker's view"
    );
    resume(app);
}

/// The mechanism view's rectangle [x, y, w, h].
fn view_rect(p: &Value) -> [f64; 4] {
    let v = &p["snapshot"]["mechanism_px"]["view"];
    [num(&v[0]), num(&v[1]), num(&v[2]), num(&v[3])]
}

/// The devil stick is drawn where its kinematics put it (two thirds from the centre of mass
/// to each end), and no walker is drawn.
fn assert_stick_drawn(app: &XApp) {
    let p = &freeze(app);
    let m = &p["snapshot"]["mechanism_px"];
    let c = point(&m["centre_of_mass"]);
    let img = app.screenshot();
    for end in ["end_a", "end_b"] {
        let e = point(&m[end]);
        let (x, y) = (c.0 + 0.66 * (e.0 - c.0), c.1 + 0.66 * (e.1 - c.1));
        assert!(
            img.near(x, y, 2.0, u8s(palette::STICK), 8) > 0,
            "no stick at ({x}, {y}): {}",
            app.save_screenshot("no-stick").display()
        );
    }
    let r = view_rect(p);
    assert_eq!(
        img.count(r, u8s(palette::STANCE_LEG), 8),
        0,
        "a stance leg in the stick's view"
    );
    assert_eq!(
        img.count(r, u8s(palette::SWING_LEG), 8),
        0,
        "a swing leg in the stick's view"
    );
    resume(app);
}

/// Issue 13.1: the scenario menu switches the simulation, the views, the title, the status
/// and the numbers, not only the panels — in every direction.
#[test]
fn the_scenario_menu_switches_the_simulation_views_and_title() {
    let app = XApp::start("menu", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    assert_eq!(app.title(), "orbitscope — compass");
    assert_walker_drawn(&app);

    for (from_lqr, steps) in [(false, 0), (true, 1)] {
        if from_lqr {
            // compass-lqr → devil-stick as well.
            pick_scenario(&app, "compass-lqr");
            app.wait("the actuated compass", 30.0, |p| {
                snap_str(p, "scenario") == "compass-lqr"
                    && !p["snapshot"]["controller_on"].is_null()
            });
            assert_eq!(app.title(), "orbitscope — compass-lqr");
        }
        pick_scenario(&app, "devil-stick");
        let p = app.wait("the devil stick, planned and spinning", 60.0, |p| {
            snap_str(p, "scenario") == "devil-stick"
                && p["snapshot"]["stick"]["planning"] == false
                && num(&p["snapshot"]["t_s"]) > 0.3
        });
        assert_eq!(
            app.title(),
            "orbitscope — devil-stick",
            "after {steps} switches"
        );
        assert!(
            !snap_str(&p, "status").contains("compass")
                && !snap_str(&p, "status").contains("walker"),
            "status: {}",
            snap_str(&p, "status")
        );
        // The Numbers panel shows the stick's numbers.
        let labels: Vec<String> = p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(|w| w["value"].as_str().map(str::to_string))
            .collect();
        assert!(
            labels.iter().any(|l| l.starts_with("LQR: ρ open")),
            "{labels:?}"
        );
        assert!(
            !labels.iter().any(|l| l.starts_with("Te = ")),
            "walker numbers left: {labels:?}"
        );
        assert_stick_drawn(&app);

        // The stick's controller switch reaches the stick.
        app.click("CheckBox", "controller on");
        let p = app.wait("the stick's controller off", 20.0, |p| {
            p["snapshot"]["stick"]["controller_on"] == false
        });
        let cb = p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .find(|w| w["role"] == "CheckBox" && w["label"] == "controller on")
            .cloned()
            .unwrap();
        assert_eq!(cb["toggled"], false, "the box follows the stick");
        app.click("CheckBox", "controller on");
        app.wait("the stick's controller on", 20.0, |p| {
            p["snapshot"]["stick"]["controller_on"] == true
        });

        // And back to the walker.
        pick_scenario(&app, "compass");
        app.wait("the walker again", 30.0, |p| {
            snap_str(p, "scenario") == "compass" && num(&p["snapshot"]["t_s"]) > 0.2
        });
        assert_eq!(app.title(), "orbitscope — compass");
        assert_walker_drawn(&app);
    }
}

/// Types `value` into the slope field next to the slope slider and presses Enter.
fn type_slope(app: &XApp, value: &str) {
    let field = app.widget_where("the slope field", |w| {
        w["role"] == "SpinButton" && {
            let r = xwindow::rect(w);
            // The drag value on the slope slider's row (the first spin button from the top).
            r[1] > 90.0 && r[1] < 125.0
        }
    });
    app.click_widget(&field);
    app.frames(2);
    app.key("ctrl+a");
    app.type_text(value);
    app.key("Return");
}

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
}

fn state(p: &Value, key: &str) -> [f64; 4] {
    std::array::from_fn(|i| num(&p["snapshot"][key][i]))
}

fn max_diff(a: [f64; 4], b: [f64; 4]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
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
            snap_str(&p, "status").contains("before the jump"),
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
            snap_str(&p, "status").contains("the jump to x(0+)"),
            "{}",
            snap_str(&p, "status")
        );
        assert_walker_on_screen(&app);
    }
}

/// The paused walker is drawn where its kinematics put it: stance-leg colour 30 % of the way
/// from the stance foot to the hip, swing-leg colour 30 % from the hip to the swing foot.
fn assert_walker_on_screen(app: &XApp) {
    assert_eq!(app.probe()["snapshot"]["playing"], false);
    let p = app.frames(2);
    let m = &p["snapshot"]["mechanism_px"];
    let img = app.screenshot();
    for (a, b, c) in [
        ("stance_foot", "hip", palette::STANCE_LEG),
        ("hip", "swing_foot", palette::SWING_LEG),
    ] {
        let (a, b) = (point(&m[a]), point(&m[b]));
        let (x, y) = (a.0 + 0.3 * (b.0 - a.0), a.1 + 0.3 * (b.1 - a.1));
        assert!(
            img.near(x, y, 2.0, u8s(c), 8) > 0,
            "leg not at ({x}, {y}): {}",
            app.save_screenshot("leg").display()
        );
    }
}
