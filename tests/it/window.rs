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
        orbitscope::systems::devil_stick::view::STICK,
    );
    assert!(n > 100, "only {n} stick pixels");
}

use crate::common::xwindow;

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

/// The texts the window shows in its widgets (labels' values).
fn text_values(p: &Value) -> Vec<String> {
    p["widgets"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w["value"].as_str().map(str::to_string))
        .collect()
}

/// Opens the scenario menu and picks `name`.
fn pick_scenario(app: &XApp, name: &str) {
    let menu = app.widget_where("the scenario menu", |w| {
        w["role"] == "ComboBox"
            && w["label"].is_null()
            && orbitscope::registry::kinds().any(|k| Some(k.name()) == w["value"].as_str())
    });
    app.click_widget(&menu);
    app.click("Button", name);
}

/// Pauses with the panel's button and returns a frame drawn paused whose snapshot is the one
/// the screen shows (two frames in a row with the same snapshot).
fn freeze(app: &XApp) -> Value {
    if app.probe()["snapshot"]["playing"] == true {
        app.click("Button", "pause");
    }
    app.wait("paused", 20.0, |p| p["snapshot"]["playing"] == false);
    let mut last = app.frames(1);
    for _ in 0..50 {
        let p = app.frames(1);
        if p["snapshot"]["seq"] == last["snapshot"]["seq"] {
            return p;
        }
        last = p;
    }
    panic!("a paused session keeps publishing: {}", last["snapshot"]);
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
        app.screenshot().count(
            view_rect(&p),
            u8s(orbitscope::systems::devil_stick::view::STICK),
            8
        ),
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
    // Along each half of the stick, clear of the discs at the centre; the thin lines drawn
    // over it (trails, paths, force arrows) may cross one point or two, not most of them.
    for end in ["end_a", "end_b"] {
        let e = point(&m[end]);
        let pts = [0.45, 0.6, 0.75, 0.9].map(|t| (c.0 + t * (e.0 - c.0), c.1 + t * (e.1 - c.1)));
        let seen = pts
            .iter()
            .filter(|q| {
                img.near(
                    q.0,
                    q.1,
                    1.0,
                    u8s(orbitscope::systems::devil_stick::view::STICK),
                    8,
                ) > 0
            })
            .count();
        assert!(
            seen >= 3,
            "the stick at {seen} of {pts:?}: {}",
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
        let labels = text_values(&p);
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

/// The basin switch (issue 14.2, 16.4): the walker's basin on Γ+ and the devil stick's
/// closed-loop basin on φ = 0 are computed on their own thread and drawn bottom right.
#[test]
fn the_basin_switch_draws_the_basin_of_each_system() {
    let app = XApp::start("basin", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let class_px = |p: &Value| {
        let img = app.screenshot();
        palette::BASIN
            .iter()
            .map(|c| img.count(view(p, 4), u8s(*c), 6))
            .sum::<usize>()
    };
    let before = class_px(&app.frames(2));
    app.click("CheckBox", orbitscope::app::ui::BASIN_LABEL);
    let p = app.wait("the walker's basin", 60.0, |p| {
        !p["snapshot"]["basin"].is_null()
    });
    let counts: Vec<u64> = p["snapshot"]["basin"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect();
    assert_eq!(counts.iter().sum::<u64>(), 64 * 64, "{counts:?}");
    let p = app.frames(3);
    let after = class_px(&p);
    assert!(
        after > 5000 && after > 10 * before.max(1),
        "basin pixels {before} → {after}: {}",
        app.save_screenshot("basin").display()
    );
    pick_scenario(&app, "devil-stick");
    app.wait("the stick planned", 60.0, |p| {
        snap_str(p, "scenario") == "devil-stick" && p["snapshot"]["stick"]["planning"] == false
    });
    app.click("CheckBox", orbitscope::app::ui::BASIN_LABEL);
    let p = app.wait("the stick's basin", 120.0, |p| {
        !p["snapshot"]["stick"]["basin"].is_null()
    });
    assert!(
        snap_str(&p, "status").contains("basin of the propeller cycle"),
        "{}",
        snap_str(&p, "status")
    );
    let p = app.frames(3);
    let shot = app.save_screenshot("stick-basin");
    let with_basin = class_px(&p);
    assert!(with_basin > 5000, "{}", shot.display());
    eprintln!("the stick's basin in the window: {}", shot.display());
    // One bottom-right picture at a time: the forces switch replaces the basin.
    app.click(
        "CheckBox",
        orbitscope::systems::devil_stick::panel::STICK_FORCES_LABEL,
    );
    let p = app.frames(3);
    let shot = app.save_screenshot("stick-forces");
    let after = class_px(&p);
    assert!(
        after < with_basin / 10,
        "basin pixels {with_basin} → {after} with the forces on: {}",
        shot.display()
    );
    eprintln!("the stick's forces in the window: {}", shot.display());
}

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
    let p = app.wait("three resets from below", 30.0, |p| {
        num(&p["snapshot"]["toy"]["perturbation"]) == -0.05
            && num(&p["snapshot"]["toy"]["resets"]) >= 3.0
    });
    let e = side(&p);
    assert!(
        e.windows(2).all(|w| w[1] < w[0] && w[1] < 0.0),
        "below: away from the cycle {e:?}"
    );
    app.click("Button", "start above");
    let p = app.wait("three resets from above", 30.0, |p| {
        num(&p["snapshot"]["toy"]["perturbation"]) == 0.05
            && num(&p["snapshot"]["toy"]["resets"]) >= 3.0
    });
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

/// Types `value` into the slope field next to the slope slider and presses Enter.
fn type_slope(app: &XApp, value: &str) {
    type_into(app, orbitscope::systems::compass::panel::SLOPE_LABEL, value);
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

/// The paused walker is drawn where its kinematics put it: stance-leg colour 30 % of the way
/// from the stance foot to the hip, swing-leg colour 30 % from the hip to the swing foot.
fn assert_walker_on_screen(app: &XApp) {
    assert_eq!(app.probe()["snapshot"]["playing"], false);
    let p = app.frames(2);
    let m = &p["snapshot"]["mechanism_px"];
    let img = app.screenshot();
    let (foot, hip, swing) = (
        point(&m["stance_foot"]),
        point(&m["hip"]),
        point(&m["swing_foot"]),
    );
    let at = |a: (f64, f64), b: (f64, f64), t: f64| (a.0 + t * (b.0 - a.0), a.1 + t * (b.1 - a.1));
    // The stance leg is drawn over the swing leg: always visible (away from the leg mass at
    // the middle).
    let (x, y) = at(foot, hip, 0.3);
    assert!(
        img.near(x, y, 2.0, u8s(palette::STANCE_LEG), 8) > 0,
        "stance leg not at ({x}, {y}): {}",
        app.save_screenshot("leg").display()
    );
    // The swing leg where it is farthest from the stance leg; around mid-stance the two
    // overlap and the swing leg is hidden behind the stance leg (then it is not checked).
    let dist_to_stance = |q: (f64, f64)| {
        let (d, e) = (
            (hip.0 - foot.0, hip.1 - foot.1),
            (q.0 - foot.0, q.1 - foot.1),
        );
        let t = ((e.0 * d.0 + e.1 * d.1) / (d.0 * d.0 + d.1 * d.1)).clamp(0.0, 1.0);
        ((e.0 - t * d.0).powi(2) + (e.1 - t * d.1).powi(2)).sqrt()
    };
    let (q, d) = [0.25, 0.75, 0.9]
        .map(|t| at(hip, swing, t))
        .into_iter()
        .map(|q| (q, dist_to_stance(q)))
        .max_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    if d > 8.0 {
        assert!(
            img.near(q.0, q.1, 2.0, u8s(palette::SWING_LEG), 8) > 0,
            "swing leg not at {q:?}: {}",
            app.save_screenshot("leg").display()
        );
    }
}

/// What one control did: (control, expected, seen).
struct Table {
    rows: Vec<[String; 3]>,
}

impl Table {
    fn row(&mut self, control: &str, expected: &str, seen: String) {
        eprintln!("| {control} | {expected} | {seen} |");
        self.rows.push([control.into(), expected.into(), seen]);
    }
}

/// The view rectangle `k` of the frame [x, y, w, h] (0 mechanism, 1 phase portrait, 2 3-D,
/// 3 multipliers, 4 bottom right).
fn view(p: &Value, k: usize) -> [f64; 4] {
    let v = &p["views_px"][k];
    [num(&v[0]), num(&v[1]), num(&v[2]), num(&v[3])]
}

/// Pixels that differ between two images inside `r`.
fn changed(a: &xwindow::XImage, b: &xwindow::XImage, r: [f64; 4]) -> usize {
    let mut n = 0;
    for y in r[1] as u32..((r[1] + r[3]) as u32).min(a.h) {
        for x in r[0] as u32..((r[0] + r[2]) as u32).min(a.w) {
            if a.px(x as f64, y as f64) != b.px(x as f64, y as f64) {
                n += 1;
            }
        }
    }
    n
}

/// The union of the five views.
fn all_views(p: &Value) -> [f64; 4] {
    let (x0, y0) = (view(p, 0)[0], view(p, 0)[1]);
    let b = view(p, 4);
    [x0, y0, b[0] + b[2] - x0, b[1] + b[3] - y0]
}

/// The widget of `role` on the row of the label `row_label` (egui lays a slider or a drag
/// value and its label out on one line).
fn on_row(app: &XApp, role: &str, row_label: &str) -> Value {
    let label = app.widget_where(&format!("the label {row_label:?}"), |w| {
        w["role"] == "Label" && w["value"].as_str() == Some(row_label)
    });
    let label = app.reveal(&label);
    let r = xwindow::rect(&label);
    let yc = 0.5 * (r[1] + r[3]);
    app.widget_where(&format!("a {role} on the row of {row_label:?}"), |w| {
        let q = xwindow::rect(w);
        w["role"] == role && (0.5 * (q[1] + q[3]) - yc).abs() < 5.0
    })
}

/// Types `text` into the drag value on the row of `row_label`, as a user does: click it, wait
/// for its text field to open, select all, type, Enter — and looks at the value the field then
/// shows. Under load a keystroke can reach the window before the field has opened (CI once
/// committed 0.0205 for a typed 0.02: the select-all was lost), so a field that does not show
/// the typed number is typed into again (at most three times; the caller's own wait then says
/// what the app did).
fn type_into(app: &XApp, row_label: &str, text: &str) {
    let wanted: f64 = text.parse().expect("a number to type");
    for _ in 0..3 {
        let w = on_row(app, "SpinButton", row_label);
        app.click_widget(&w);
        app.widget_where("the open field", |w| w["role"] == "TextInput");
        app.frames(1);
        app.key("ctrl+a");
        app.type_text(text);
        app.key("Return");
        app.frames(2);
        let shown = on_row(app, "SpinButton", row_label)["numeric"].as_f64();
        if shown.is_some_and(|v| (v - wanted).abs() <= 1e-9 * wanted.abs().max(1.0)) {
            return;
        }
    }
}

/// Clicks the slider on the row of `row_label` at `fraction` of its rail.
fn slide(app: &XApp, row_label: &str, fraction: f64) {
    let w = on_row(app, "Slider", row_label);
    let r = xwindow::rect(&w);
    app.click_at(r[0] + fraction * (r[2] - r[0]), 0.5 * (r[1] + r[3]));
}

/// Toggles the check box twice (paused): the views change, and come back.
fn layer_toggles(app: &XApp, t: &mut Table, label: &str, k: Option<usize>) {
    let p = app.frames(2);
    let r = k.map_or_else(|| all_views(&p), |k| view(&p, k));
    let before = app.screenshot();
    app.click("CheckBox", label);
    app.wait("the box unticked", 10.0, |p| {
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["label"] == label && w["toggled"] == false)
    });
    app.frames(2);
    let off = app.screenshot();
    let n_off = changed(&before, &off, r);
    app.click("CheckBox", label);
    app.wait("the box ticked", 10.0, |p| {
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["label"] == label && w["toggled"] == true)
    });
    app.frames(2);
    let on = app.screenshot();
    let n_back = changed(&before, &on, r);
    assert!(n_off > 20, "layer {label:?}: only {n_off} pixels changed");
    assert_eq!(n_back, 0, "layer {label:?}: the view did not come back");
    t.row(
        &format!("layer \"{label}\""),
        "its drawing disappears, then returns",
        format!("{n_off} px changed off, 0 px different when back on"),
    );
}

/// Moves a gain slider (`row_label`) to `fraction` of its rail and waits for the redesign:
/// the weight read at `weight(p)` in the frames' account changes; the table gets a row with
/// it and the closed-loop ρ at `rho(p)`.
fn gain_slider(
    app: &XApp,
    t: &mut Table,
    row_label: &str,
    fraction: f64,
    control: &str,
    weight: impl Fn(&Value) -> f64,
    rho: impl Fn(&Value) -> f64,
) {
    let w0 = weight(&app.probe());
    slide(app, row_label, fraction);
    let p = app.wait(&format!("{row_label} changed"), 30.0, |p| {
        (weight(p) - w0).abs() > 1e-9
    });
    t.row(
        control,
        "redesign with the new weight",
        format!("{w0:.3} → {:.3}, ρ = {:.4}", weight(&p), rho(&p)),
    );
}

/// One pass over every control of every scenario through the real window: each one is used as
/// a user would, and its effect is read back (the snapshot the next frames draw, the window's
/// pixels, the files it writes). The table it prints is in the closing note of issue 13.
#[test]
fn every_control_of_every_scenario_does_what_it_says() {
    let app = XApp::start("controls", &["--paused"]);
    let mut t = Table { rows: Vec::new() };
    let p = app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let te = num(&p["snapshot"]["period_s"]);

    // Playback.
    app.click("Button", "play");
    let p = app.wait("playing", 10.0, |p| {
        p["snapshot"]["playing"] == true && num(&p["snapshot"]["t_s"]) > 0.2
    });
    t.row(
        "play",
        "the walker walks",
        format!("t = {:.2} s", num(&p["snapshot"]["t_s"])),
    );
    app.click("Button", "pause");
    let p = app.wait("paused", 10.0, |p| p["snapshot"]["playing"] == false);
    let t_paused = num(&p["snapshot"]["t_s"]);
    std::thread::sleep(std::time::Duration::from_millis(300));
    let p = app.frames(2);
    assert_eq!(num(&p["snapshot"]["t_s"]), t_paused);
    t.row("pause", "time stops", format!("t stays {t_paused:.3} s"));
    app.click("Button", "reset");
    let p = app.wait("reset", 10.0, |p| num(&p["snapshot"]["t_s"]) == 0.0);
    assert_eq!(p["snapshot"]["step_index"].as_u64(), Some(0));
    t.row("reset", "back to x*(0+) at t = 0", "t = 0, step 0".into());
    app.click("Button", "step");
    let p = app.wait("the impact", 10.0, |p| {
        (num(&p["snapshot"]["t_s"]) - te).abs() < 1e-8
    });
    t.row(
        "step",
        "stop at x*(Te−), then the jump",
        format!("t = {:.9} s = Te", num(&p["snapshot"]["t_s"])),
    );
    app.click("Button", "reset");
    app.wait("reset", 10.0, |p| num(&p["snapshot"]["t_s"]) == 0.0);
    type_into(&app, "speed ×", "2");
    let p = app.wait("speed 2", 10.0, |p| num(&p["snapshot"]["speed"]) == 2.0);
    t.row(
        "speed field",
        "speed × 2",
        format!("speed {}", p["snapshot"]["speed"]),
    );
    slide(&app, "speed ×", 0.1);
    let p = app.wait("a slow speed", 10.0, |p| num(&p["snapshot"]["speed"]) < 0.2);
    t.row(
        "speed slider",
        "slower at the left",
        format!("speed {:.3}", num(&p["snapshot"]["speed"])),
    );

    // Perturbation, kick, zero.
    for (k, row) in ["δq1 (rad)", "δq̇1 (rad/s)", "δq2 (rad)", "δq̇2 (rad/s)"]
        .iter()
        .enumerate()
    {
        type_into(&app, row, "0.01");
        app.wait(&format!("perturbation {k}"), 10.0, |p| {
            num(&p["snapshot"]["perturbation"][k]) == 0.01
        });
    }
    t.row(
        "δq1, δq̇1, δq2, δq̇2 fields",
        "the perturbation",
        "0.01 each in the session".into(),
    );
    app.click("Button", "reset");
    let p = app.wait("reset with the perturbation", 10.0, |p| {
        num(&p["snapshot"]["t_s"]) == 0.0
            && (num(&p["snapshot"]["state"][0]) - num(&p["snapshot"]["fixed_point"][0]) - 0.01)
                .abs()
                < 1e-12
    });
    t.row(
        "reset (perturbed)",
        "x*(0+) + δ",
        format!(
            "q1 − q1* = {:.4}",
            num(&p["snapshot"]["state"][0]) - num(&p["snapshot"]["fixed_point"][0])
        ),
    );
    let before = state(&p, "state");
    app.click("Button", "kick");
    let p = app.wait("the kick", 10.0, |p| {
        snap_str(p, "status").starts_with("kicked")
    });
    let after = state(&p, "state");
    let d = (0..4)
        .map(|i| (after[i] - before[i] - 0.01).abs())
        .fold(0.0, f64::max);
    assert!(d < 1e-12, "kick added {after:?} − {before:?}");
    t.row(
        "kick",
        "x += δ now",
        format!("every component +0.01 (to {d:.0e})"),
    );
    app.click("Button", "zero");
    app.wait("zero", 10.0, |p| {
        (0..4).all(|k| num(&p["snapshot"]["perturbation"][k]) == 0.0)
    });
    t.row("zero", "δ = 0", "δ = 0 in the session".into());
    app.click("Button", "reset");
    app.wait("reset", 10.0, |p| num(&p["snapshot"]["t_s"]) == 0.0);
    app.click("Button", "step");
    app.wait("the impact", 10.0, |p| {
        (num(&p["snapshot"]["t_s"]) - te).abs() < 1e-8
    });

    // Layers (paused mid-run, so that every layer has something to draw).
    for (label, k) in [
        ("cycle", None),
        ("live trajectory", None),
        ("tangent planes of Γ±", Some(2)),
        ("moving section S(τ)", Some(2)),
        ("normal m+ and field f*(0)", Some(2)),
        ("footprints", Some(0)),
    ] {
        layer_toggles(&app, &mut t, label, k);
    }

    // The 3-D view: axes, orbit by dragging, reset camera.
    let p = app.frames(2);
    let r3 = view(&p, 2);
    let before = app.screenshot();
    app.click("ComboBox", "3-D view x axis");
    app.click("Button", "q̇2");
    app.wait("x: q̇2", 10.0, |p| {
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["label"] == "3-D view x axis" && w["value"] == "x: q̇2")
    });
    app.frames(2);
    let n = changed(&before, &app.screenshot(), r3);
    assert!(n > 200, "axis change: {n} px");
    t.row(
        "3-D x axis → q̇2",
        "the 3-D view redrawn in (q̇2, q2, q̇1)",
        format!("{n} px changed"),
    );
    app.click("ComboBox", "3-D view x axis");
    app.click("Button", "q1");
    app.frames(3);
    assert_eq!(
        changed(&before, &app.screenshot(), r3),
        0,
        "axis back to q1"
    );
    let (cx, cy) = (r3[0] + 0.5 * r3[2], r3[1] + 0.5 * r3[3]);
    app.move_to(cx, cy);
    app.frames(1);
    app.xdotool(&["mousedown", "1"]);
    for dx in [20, 40, 60, 80] {
        app.move_to(cx + dx as f64, cy);
        app.frames(1);
    }
    app.xdotool(&["mouseup", "1"]);
    app.frames(2);
    let n = changed(&before, &app.screenshot(), r3);
    assert!(n > 200, "orbit: {n} px");
    t.row(
        "drag in the 3-D view",
        "the camera orbits",
        format!("{n} px changed"),
    );
    app.click("Button", "reset camera");
    app.frames(3);
    let n = changed(&before, &app.screenshot(), r3);
    assert_eq!(n, 0, "reset camera");
    t.row(
        "reset camera",
        "the first view again",
        "0 px different".into(),
    );

    // Screenshot, CSV, help, keys.
    app.click("Button", "screenshot (S)");
    let shot = app.dir.join("orbitscope-1.png");
    app.wait("the screenshot", 20.0, |_| shot.exists());
    t.row(
        "screenshot (S)",
        "a PNG of the window",
        format!("{} written", shot.file_name().unwrap().to_string_lossy()),
    );
    app.key("s");
    let shot2 = app.dir.join("orbitscope-2.png");
    app.wait("the screenshot by key", 20.0, |_| shot2.exists());
    t.row("key S", "another PNG", "orbitscope-2.png written".into());
    app.click("Button", "export CSV");
    let csv = app.wait("the CSV", 20.0, |p| {
        p["notice"]
            .as_str()
            .is_some_and(|n| n.starts_with("trajectory saved"))
    });
    let name = csv["notice"]
        .as_str()
        .unwrap()
        .trim_start_matches("trajectory saved to ")
        .to_string();
    let text = std::fs::read_to_string(app.dir.join(&name)).unwrap();
    assert!(
        text.starts_with("t_s,q1_rad,dq1_rad_s,q2_rad,dq2_rad_s"),
        "{text:.80}"
    );
    t.row(
        "export CSV",
        "the history as CSV",
        format!("{name}, {} rows", text.lines().count() - 1),
    );
    app.click("Button", orbitscope::app::ui::SVG_LABEL);
    let svg = app.wait("the SVG views", 20.0, |p| {
        p["notice"]
            .as_str()
            .is_some_and(|n| n.starts_with("views saved as SVG"))
    });
    let files: Vec<String> = svg["notice"]
        .as_str()
        .unwrap()
        .trim_start_matches("views saved as SVG: ")
        .split(", ")
        .map(str::to_string)
        .collect();
    assert_eq!(files.len(), 3, "{files:?}");
    for f in &files {
        let text = std::fs::read_to_string(app.dir.join(f)).unwrap();
        let mut polylines = 0;
        let mut texts = String::new();
        for e in svg::read(&text).unwrap() {
            match e {
                svg::parser::Event::Tag("polyline", _, _) => polylines += 1,
                svg::parser::Event::Text(t) => texts.push_str(t),
                _ => {}
            }
        }
        assert!(polylines > 3, "{f}: {polylines} polylines");
        // Its axes' names: (q1, q̇1), θ in rad; the multipliers' complex plane.
        assert!(
            texts.contains("(rad") || texts.contains("Re λ"),
            "{f}: its axes' names: {texts:.200}"
        );
    }
    assert!(files.iter().any(|f| f.ends_with("-phase.svg")), "{files:?}");
    t.row(
        orbitscope::app::ui::SVG_LABEL,
        "the 2-D views as SVG",
        files.join(", "),
    );
    let has_help = |p: &Value| {
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["value"] == "space: play / pause")
    };
    app.click("Button", "help (H)");
    app.wait("the help", 10.0, has_help);
    app.key("h");
    app.wait("no help", 10.0, |p| !has_help(p));
    t.row(
        "help (H), key H",
        "the help window opens, closes",
        "opened, closed".into(),
    );
    app.key("space");
    app.wait("playing by key", 10.0, |p| p["snapshot"]["playing"] == true);
    app.key("space");
    app.wait("paused by key", 10.0, |p| p["snapshot"]["playing"] == false);
    t.row("key space", "play / pause", "played, paused".into());
    app.key("r");
    app.wait("reset by key", 10.0, |p| num(&p["snapshot"]["t_s"]) == 0.0);
    t.row("key R", "reset", "t = 0".into());

    // The slope slider and the bifurcation diagram.
    slide(&app, "slope ψ (deg)", 0.3);
    let p = app.wait("a new slope", 30.0, |p| {
        (num(&p["snapshot"]["slope_rad"]) - 0.05).abs() > 1e-3
            && !p["snapshot"]["period_s"].is_null()
    });
    t.row(
        "slope slider",
        "the gait at the new ψ",
        format!(
            "ψ = {:.3}°, Te = {:.4} s",
            num(&p["snapshot"]["slope_rad"]).to_degrees(),
            num(&p["snapshot"]["period_s"])
        ),
    );
    type_slope(&app, "2.8647889756541");
    app.wait("back at 0.05 rad", 30.0, |p| {
        (num(&p["snapshot"]["slope_rad"]) - 0.05).abs() < 1e-12
    });
    let p = app.frames(2);
    let before = app.screenshot();
    app.click("CheckBox", "bifurcation diagram (bottom right)");
    let p2 = app.wait("the diagram", 60.0, |p| p["snapshot"]["diagram"] == true);
    app.frames(2);
    let n = changed(&before, &app.screenshot(), view(&p, 4));
    assert!(n > 500, "diagram: {n} px");
    t.row(
        "bifurcation diagram",
        "the sweep in the bottom-right view",
        format!("{}; {n} px changed", snap_str(&p2, "status")),
    );
    app.click("CheckBox", "bifurcation diagram (bottom right)");
    app.frames(2);

    // The open field.
    let field = app.widget_where("the open field", |w| w["role"] == "TextInput");
    app.click_widget(&field);
    app.type_text("compass-lqr");
    app.key("Return");
    app.wait("compass-lqr opened", 30.0, |p| {
        snap_str(p, "scenario") == "compass-lqr" && !p["snapshot"]["controller"].is_null()
    });
    assert_eq!(app.title(), "orbitscope — compass-lqr");
    t.row(
        "open field + Enter",
        "the scenario file opens",
        "compass-lqr, title follows".into(),
    );

    // compass-lqr: the controller switch and the gains.
    app.click("CheckBox", "controller on");
    app.wait("controller off", 10.0, |p| {
        p["snapshot"]["controller_on"] == false
    });
    app.click("CheckBox", "controller on");
    app.wait("controller on", 10.0, |p| {
        p["snapshot"]["controller_on"] == true
    });
    t.row(
        "controller on (compass-lqr)",
        "switches the hip torque",
        "off, on".into(),
    );
    let lqr = |p: &Value| num(&p["snapshot"]["controller"]["closed_loop_radius"]);
    for (k, row) in ["Q on I", "Q on y", "Q on ẏ"].iter().enumerate() {
        let q = |p: &Value| num(&p["snapshot"]["controller"]["q"][k]);
        gain_slider(&app, &mut t, row, 0.2, &format!("{row} slider"), q, lqr);
    }
    let r = |p: &Value| num(&p["snapshot"]["controller"]["r"]);
    gain_slider(
        &app,
        &mut t,
        "R on torque",
        0.7,
        "R on torque slider",
        r,
        lqr,
    );

    // The devil stick.
    pick_scenario(&app, "devil-stick");
    app.wait("the stick planned", 60.0, |p| {
        snap_str(p, "scenario") == "devil-stick"
            && p["snapshot"]["stick"]["planning"] == false
            && !p["snapshot"]["stick"]["controller"].is_null()
    });
    t.row(
        "scenario menu → devil-stick",
        "the stick's simulation, views, title",
        app.title(),
    );
    let rows = [
        "δr (m)",
        "δθ (rad)",
        "δṙ (m/s)",
        "δdθ (rad/s)",
        "δφ̇ (rad/s)",
    ];
    for (k, row) in rows.iter().enumerate() {
        type_into(&app, row, "0.002");
        app.wait(&format!("stick perturbation {k}"), 10.0, |p| {
            num(&p["snapshot"]["stick"]["perturbation"][k]) == 0.002
        });
    }
    t.row(
        "δr … δφ̇ fields",
        "the stick's perturbation",
        "0.002 each in the session".into(),
    );
    app.click("Button", "default");
    let p = app.wait("the default perturbation", 10.0, |p| {
        num(&p["snapshot"]["stick"]["perturbation"][0]) == 0.005
    });
    t.row(
        "default",
        "the documented perturbation",
        format!("{}", p["snapshot"]["stick"]["perturbation"]),
    );
    app.click("Button", "zero");
    app.wait("zero", 10.0, |p| {
        (0..5).all(|k| num(&p["snapshot"]["stick"]["perturbation"][k]) == 0.0)
    });
    t.row("zero (stick)", "δ = 0", "δ = 0 in the session".into());
    freeze(&app);
    app.click("Button", "reset");
    let p = app.wait("reset", 10.0, |p| num(&p["snapshot"]["t_s"]) == 0.0);
    let before: Vec<f64> = (0..6)
        .map(|i| num(&p["snapshot"]["stick"]["state"][i]))
        .collect();
    app.click("Button", "default");
    app.wait("the default perturbation", 10.0, |p| {
        num(&p["snapshot"]["stick"]["perturbation"][0]) == 0.005
    });
    app.click("Button", "kick");
    let p = app.wait("the kick", 10.0, |p| {
        snap_str(p, "status").starts_with("kicked")
    });
    let dr = num(&p["snapshot"]["stick"]["state"][0]) - before[0];
    assert!((dr - 0.005).abs() < 1e-12, "δr = {dr}");
    t.row("kick (stick)", "x += δ now", format!("δr = {dr:.4} m"));
    app.click("Button", "step");
    let p = app.wait("before the reset", 10.0, |p| {
        snap_str(p, "status").contains("just before it")
    });
    t.row(
        "step (stick)",
        "stop just before the contact reset",
        format!("t = {:.4} s", num(&p["snapshot"]["t_s"])),
    );
    app.click("Button", "step");
    app.wait("the reset", 10.0, |p| {
        p["snapshot"]["stick"]["revolution"] == 1
    });
    t.row("step again", "the contact reset", "revolution 1".into());
    app.click("CheckBox", "controller on");
    app.wait("stick controller off", 10.0, |p| {
        p["snapshot"]["stick"]["controller_on"] == false
    });
    app.click("CheckBox", "controller on");
    app.wait("stick controller on", 10.0, |p| {
        p["snapshot"]["stick"]["controller_on"] == true
    });
    t.row(
        "controller on (stick)",
        "switches the feedback",
        "off, on".into(),
    );
    let stick_rho = |p: &Value| num(&p["snapshot"]["stick"]["controller"]["closed_loop_radius"]);
    for (k, row) in ["Q on I", "Q on y1 (r)", "Q on y2 (θ)", "Q on ẏ1", "Q on ẏ2"]
        .iter()
        .enumerate()
    {
        let q = |p: &Value| num(&p["snapshot"]["stick"]["controller"]["q"][k]);
        let control = format!("{row} slider (stick)");
        gain_slider(&app, &mut t, row, 0.6, &control, q, stick_rho);
    }
    for (k, row) in ["R on v1 (r̈)", "R on v2 (ddθ)"].iter().enumerate() {
        let r = |p: &Value| num(&p["snapshot"]["stick"]["controller"]["r"][k]);
        let control = format!("{row} slider (stick)");
        gain_slider(&app, &mut t, row, 0.7, &control, r, stick_rho);
    }
    for (label, k) in [
        ("cycle", None),
        ("live trajectory", None),
        ("tangent planes of Γ±", Some(2)),
        ("moving section S(τ)", Some(2)),
        ("hand forces, normal and field", None),
        ("centre-of-mass trail", Some(0)),
    ] {
        layer_toggles(&app, &mut t, label, k);
    }
    let p = app.frames(2);
    let before = app.screenshot();
    app.click("CheckBox", "forces along the cycle (bottom right)");
    app.frames(3);
    let n = changed(&before, &app.screenshot(), view(&p, 4));
    assert!(n > 500, "forces view: {n} px");
    t.row(
        "forces along the cycle",
        "the forces view bottom right",
        format!("{n} px changed"),
    );

    let table: String = t
        .rows
        .iter()
        .map(|r| format!("| {} | {} | {} |\n", r[0], r[1], r[2]))
        .collect();
    std::fs::write(app.dir.join("controls.md"), &table).unwrap();
    eprintln!(
        "{} controls checked; table in {}",
        t.rows.len(),
        app.dir.join("controls.md").display()
    );
}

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
        p["snapshot"]["linkage"]["basin"] == true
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
    let p = app.wait("a large hip torque", 30.0, |p| {
        p["snapshot"]["linkage"]["torques_nm"][0]
            .as_f64()
            .is_some_and(|u| u.abs() > 40.0)
    });
    let p = {
        let f = freeze(&app);
        if num(&f["snapshot"]["linkage"]["torques_nm"][0]).abs() > 20.0 {
            f
        } else {
            p
        }
    };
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

/// Presenter mode through the real window: a double click maximizes the view under the
/// pointer (its axes' labels redrawn for the larger plot), Escape restores the five views;
/// M over a view does the same; the A+ button and Ctrl − scale the whole UI; the presenter
/// theme turns the panels light.
#[test]
fn a_view_maximizes_and_restores_and_the_ui_scales_in_the_window() {
    let app = XApp::start("presenter", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let p = app.frames(2);
    let phase = view(&p, 1);
    let n_views = p["views_px"].as_array().map_or(0, Vec::len);
    assert_eq!(n_views, 5);
    // Double click in the phase portrait.
    let (x, y) = (phase[0] + 0.5 * phase[2], phase[1] + 0.5 * phase[3]);
    app.move_to(x, y);
    app.frames(1);
    app.xdotool(&["click", "--repeat", "2", "--delay", "80", "1"]);
    let p = app.wait("the phase portrait maximized", 10.0, |p| {
        view(p, 1)[2] > 1.6 * phase[2] && view(p, 0)[2] == 0.0
    });
    let big = view(&p, 1);
    for k in [0, 2, 3, 4] {
        assert_eq!(view(&p, k)[2], 0.0, "view {k} hidden");
    }
    let shot = app.screenshot();
    let path = app.save_screenshot("maximized");
    // Tick-label ink under the large plot area (dark text on the light view background).
    let band = [big[0], big[1] + big[3] + 1.0, big[2], 14.0];
    let ink = shot.count(band, [45, 45, 45], 60);
    assert!(
        ink > 40,
        "{ink} px of tick labels under the plot: {}",
        path.display()
    );
    app.key("Escape");
    app.wait("five views again", 10.0, |p| {
        view(p, 0)[2] > 0.0 && view(p, 1) == phase
    });
    // M over the 3-D view, then M again.
    let p = app.frames(1);
    let cube = view(&p, 2);
    app.move_to(cube[0] + 0.5 * cube[2], cube[1] + 0.5 * cube[3]);
    app.frames(1);
    app.key("m");
    app.wait("the 3-D view maximized", 10.0, |p| {
        view(p, 2)[2] > 1.6 * cube[2] && view(p, 1)[2] == 0.0
    });
    app.key("m");
    app.wait("five views again", 10.0, |p| view(p, 1) == phase);
    // The UI scale: A+ makes every widget 10 % larger, Ctrl − takes it back.
    let pause = app.widget("Button", "pause");
    let w0 = xwindow::rect(&pause);
    app.click("Button", "A+");
    let p = app.wait("the UI at 110 %", 10.0, |p| {
        p["widgets"].as_array().is_some_and(|ws| {
            ws.iter().any(|w| {
                w["role"] == "Button" && w["label"].as_str() == Some("pause") && {
                    let r = xwindow::rect(w);
                    (r[2] - r[0]) > 1.05 * (w0[2] - w0[0])
                }
            })
        })
    });
    let _ = p;
    // (The views follow the new scale from the next frame.)
    let p = app.frames(2);
    assert!(
        view(&p, 1)[0] > phase[0] + 20.0,
        "the views move right with the wider panel: {:?} vs {phase:?}",
        view(&p, 1)
    );
    app.key("ctrl+minus");
    app.wait("the UI at 100 % again", 10.0, |p| view(p, 1) == phase);
    // The presenter theme: the panel's background turns light.
    let before = app.screenshot().px(4.0, 0.5 * phase[3]);
    app.click("CheckBox", "presenter theme");
    app.frames(3);
    let shot = app.screenshot();
    let after = shot.px(4.0, 0.5 * phase[3]);
    // (Kept for a look: the whole window in the presenter theme.)
    app.save_screenshot("presenter");
    assert!(
        before.iter().all(|&c| c < 60) && after.iter().all(|&c| c > 235),
        "panel background {before:?} → {after:?}: {}",
        app.save_screenshot("presenter").display()
    );
}

/// The range of the 2-D view `k` as the frame's axes show it (x0, x1, y0, y1).
fn view_range(p: &Value, k: usize) -> [f64; 4] {
    let r = &p["view_ranges"][k];
    [num(&r[0]), num(&r[1]), num(&r[2]), num(&r[3])]
}

/// The mouse on a 2-D view through the real window: the wheel zooms about the pointer (the
/// data point under it stays under it), a drag pans by the distance dragged, a right click
/// gives the view back its own range; the tick labels follow.
#[test]
fn the_wheel_zooms_a_drag_pans_and_a_right_click_resets_a_2d_view() {
    let app = XApp::start("panzoom", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    freeze(&app);
    let p = app.frames(2);
    let own = view_range(&p, 1);
    let r = view(&p, 1);
    // A point a third of the way into the plot area, its data coordinates.
    let (x, y) = (r[0] + r[2] / 3.0, r[1] + r[3] / 3.0);
    let data = |b: [f64; 4], x: f64, y: f64| {
        (
            b[0] + (x - r[0]) / r[2] * (b[1] - b[0]),
            b[3] - (y - r[1]) / r[3] * (b[3] - b[2]),
        )
    };
    let under = data(own, x, y);
    app.move_to(x, y);
    app.frames(1);
    // Wheel up, three notches.
    app.xdotool(&["click", "--repeat", "3", "--delay", "60", "4"]);
    let p = app.wait("zoomed in", 10.0, |p| {
        let b = view_range(p, 1);
        b[1] - b[0] < 0.9 * (own[1] - own[0])
    });
    // The wheel's smooth scrolling ends over a tenth of a second or so (egui spreads a notch
    // over wall time, not frames: a fast frame rate takes more frames): until the range stays
    // the same from one frame to the next.
    let mut zoomed = view_range(&p, 1);
    let settled = std::time::Instant::now();
    loop {
        let next = view_range(&app.frames(1), 1);
        if next == zoomed {
            break;
        }
        assert!(
            settled.elapsed().as_secs_f64() < 10.0,
            "the zoom never settled: {zoomed:?} → {next:?}"
        );
        zoomed = next;
    }
    assert!(
        zoomed[1] - zoomed[0] < 0.9 * (own[1] - own[0])
            && zoomed[3] - zoomed[2] < 0.9 * (own[3] - own[2]),
        "{zoomed:?} vs {own:?}"
    );
    // The data point under the pointer stayed there (to a pixel).
    let now = data(zoomed, x, y);
    let px = (own[1] - own[0]) / r[2];
    assert!(
        (now.0 - under.0).abs() < 1.5 * px
            && (now.1 - under.1).abs() < 1.5 * (own[3] - own[2]) / r[3],
        "{under:?} → {now:?}"
    );
    // (Kept for a look: the zoomed portrait with its re-ticked axes.)
    app.save_screenshot("zoomed");
    // A drag 60 px right and 40 px down: the range moves left and up by that much.
    app.xdotool(&["mousedown", "1"]);
    app.frames(1);
    for k in 1..=6 {
        app.move_to(x + 10.0 * k as f64, y + 40.0 / 6.0 * k as f64);
        app.frames(1);
    }
    app.xdotool(&["mouseup", "1"]);
    let p = app.frames(3);
    let panned = view_range(&p, 1);
    let (sx, sy) = (
        (zoomed[1] - zoomed[0]) / r[2],
        (zoomed[3] - zoomed[2]) / r[3],
    );
    // (The drag threshold of a few px is not panned.)
    let dx = (zoomed[0] - panned[0]) / sx;
    let dy = (panned[2] - zoomed[2]) / sy;
    assert!(
        (45.0..=61.0).contains(&dx) && (25.0..=41.0).contains(&dy),
        "panned by {dx:.1} px, {dy:.1} px: {zoomed:?} → {panned:?}"
    );
    // The same span (to the f32 the box is kept in).
    let span = zoomed[1] - zoomed[0];
    assert!(
        ((panned[1] - panned[0]) - span).abs() < 1e-5 * span,
        "{zoomed:?} → {panned:?}"
    );
    // A right click: the view's own range again.
    app.xdotool(&["click", "3"]);
    let p = app.wait("the own range", 10.0, |p| view_range(p, 1) == own);
    assert_eq!(view_range(&p, 1), own);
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

/// The lecture tour through the real window: → and PageDown go on, ← and PageUp back (what a
/// presentation clicker sends), each step restarting the session and showing its caption and
/// its large view; the caption's buttons do the same.
#[test]
fn the_tour_steps_on_and_back_with_the_clicker_keys() {
    let app = XApp::start("tour", &["--tour"]);
    let p = app.wait("the tour's first step", 30.0, |p| {
        p["tour"]["step"] == 0 && !p["snapshot"]["period_s"].is_null()
    });
    let first = p["tour"]["title"].as_str().unwrap().to_string();
    let shown = |p: &Value, text: &str| {
        p["widgets"].as_array().unwrap().iter().any(|w| {
            w["label"].as_str().is_some_and(|l| l.contains(text))
                || w["value"].as_str().is_some_and(|l| l.contains(text))
        })
    };
    app.wait("the caption with the step's title", 10.0, |p| {
        shown(p, &first)
    });
    app.frames(3);
    app.key("Right");
    let p = app.wait("step 2", 10.0, |p| p["tour"]["step"] == 1);
    let second = p["tour"]["title"].as_str().unwrap().to_string();
    assert_ne!(first, second);
    // Step 2 shows the phase portrait large: the others are empty.
    app.wait("the phase portrait maximized, the caption", 10.0, |p| {
        view(p, 0)[2] < 2.0 && view(p, 1)[2] > 600.0 && shown(p, &second)
    });
    app.key("Prior");
    app.wait("back to step 1", 10.0, |p| p["tour"]["step"] == 0);
    app.key("Next");
    app.wait("step 2 again", 10.0, |p| p["tour"]["step"] == 1);
    app.frames(3);
    app.click("Button", orbitscope::app::ui::TOUR_NEXT_LABEL);
    let p = app.wait("step 3", 10.0, |p| p["tour"]["step"] == 2);
    app.save_screenshot("tour-step-3");
    // The session restarted for the step: time from its start.
    assert!(num(&p["snapshot"]["t_s"]) < 5.0);
    app.key("Left");
    app.wait("step 2 by ←", 10.0, |p| p["tour"]["step"] == 1);
}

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

/// "record GIF" records the window as it runs: started, stopped by a second click after a
/// second and a half, the GIF has the window's size, about 10 frames a second, and the walker
/// moves between its frames; the status says how many frames went where.
#[test]
fn the_record_button_records_the_running_window_as_a_gif() {
    let app = XApp::start("record", &[]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    app.click("Button", orbitscope::app::ui::RECORD_LABEL);
    let is_stop = |w: &Value| {
        w["role"] == "Button"
            && w["label"]
                .as_str()
                .is_some_and(|l| l.starts_with(orbitscope::app::ui::STOP_RECORD_LABEL))
    };
    app.wait("recording for 1.5 s", 30.0, |p| {
        p["widgets"].as_array().unwrap().iter().any(|w| {
            is_stop(w)
                && w["label"]
                    .as_str()
                    .and_then(|l| l.split('(').nth(1))
                    .and_then(|l| l.trim_end_matches(" s)").parse::<f64>().ok())
                    .is_some_and(|t| t >= 1.5)
        })
    });
    let stop = app.widget_where("the stop button", is_stop);
    app.click_widget(&stop);
    let p = app.wait("the GIF", 30.0, |p| {
        p["notice"]
            .as_str()
            .is_some_and(|n| n.starts_with("recorded "))
    });
    let notice = p["notice"].as_str().unwrap().to_string();
    assert!(notice.contains("orbitscope-rec-1.gif"), "{notice}");
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts
        .read_info(std::fs::File::open(app.dir.join("orbitscope-rec-1.gif")).unwrap())
        .expect("a GIF");
    let shot = app.screenshot();
    assert_eq!(
        (u32::from(dec.width()), u32::from(dec.height())),
        (shot.w, shot.h)
    );
    let mut frames = Vec::new();
    let mut cs = 0u32;
    while let Some(f) = dec.read_next_frame().unwrap() {
        cs += u32::from(f.delay);
        frames.push(f.buffer.to_vec());
    }
    let n = frames.len();
    assert!(
        notice.starts_with(&format!("recorded {n} frames")),
        "{notice}: {n} in the file"
    );
    assert!((8..=40).contains(&n), "{n} frames in 1.5+ s at 10 frames/s");
    assert!(cs >= 100, "the frames last {cs} cs");
    let differ = |a: &[u8], b: &[u8]| a.iter().zip(b).filter(|(x, y)| x != y).count();
    assert!(
        differ(&frames[0], &frames[n - 1]) > 2000,
        "the walker moved"
    );
    // The button is back.
    app.wait("record again", 10.0, |p| {
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w["role"] == "Button" && w["label"] == orbitscope::app::ui::RECORD_LABEL)
    });
}

/// The window's frames take the side panel, the status bar and the windows' insides from the
/// renderer's region cache (`render::region_cache`); the key S screenshot draws the same frame
/// in full. With the tour's caption and the linearization window open over the views and the
/// session paused, the X server's pixels equal that screenshot's, byte for byte — what the
/// window shows is what a full redraw paints.
#[test]
fn the_window_shows_what_a_full_redraw_paints() {
    use orbitscope::systems::compass::panel::LINEARIZATION_LABEL;
    let app = XApp::start("region-cache", &["--tour"]);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let b = app.widget_where("the linearization button", |w| {
        w["label"].as_str() == Some(LINEARIZATION_LABEL)
    });
    app.click_widget(&b);
    app.wait("the linearization", 20.0, |p| {
        !p["snapshot"]["linearization"].is_null()
    });
    freeze(&app);
    // The pointer off every widget (no hover), then a few quiet frames.
    app.move_to(1275.0, 5.0);
    app.frames(5);
    std::thread::sleep(std::time::Duration::from_secs(2));
    app.frames(5);
    // The panels, both windows and the legends clear of them (the views' three here) from
    // the cache, by transfers where the surface takes copies (lavapipe's does), by draws in
    // the pass where it does not.
    let p = app.wait("the cached regions", 20.0, |p| {
        p["render"]["cached_regions"].as_u64() == Some(7)
    });
    let render = &p["render"];
    let expected = if render["surface_copy_dst"].as_bool() == Some(true) {
        7
    } else {
        0
    };
    assert_eq!(
        render["transferred"].as_u64(),
        Some(expected),
        "regions copied after the pass: {render}"
    );
    eprintln!("the window's frame: {render}");
    let shown = app.screenshot();
    app.key("s");
    let path = app.dir.join("orbitscope-1.png");
    app.wait("the screenshot", 20.0, |p| {
        p["notice"]
            .as_str()
            .is_some_and(|n| n.starts_with("screenshot saved"))
    });
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut rgba = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut rgba).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgba);
    let (w, h) = (info.width as usize, info.height as usize);
    let mut differing = 0;
    for y in 0..h {
        for x in 0..w {
            let i = 4 * (y * w + x);
            if shown.px(x as f64, y as f64) != [rgba[i], rgba[i + 1], rgba[i + 2]] {
                differing += 1;
            }
        }
    }
    // Kept in the scratch directory to look at.
    shown.save_png(&app.dir.join("region-cache-shown.png"));
    assert_eq!(
        differing,
        0,
        "{differing} of {w}x{h} pixels differ between the window and its full redraw ({})",
        app.dir.display()
    );
}
