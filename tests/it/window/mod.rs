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

mod ball;
mod compass;
mod linkage;
mod planned;
mod toy;

use orbitscope::render::scene::palette;
use serde_json::Value;
use xwindow::{XApp, point, rect};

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
    let counts = basin_counts(&p);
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
        !p["snapshot"]["basin"].is_null()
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
    // The same switch in the systems whose basin is their return map's (one job for every
    // system): the planned compass (32², walked under the computed torque) and the kneed
    // walker (64², the linkage's panel).
    let planned = |p: &Value| !p["snapshot"]["plan"].is_null();
    let walking = |p: &Value| !p["snapshot"]["linkage"]["period_s"].is_null();
    for (scenario, ready, grid, what) in [
        (
            "compass-planned",
            &planned as &dyn Fn(&Value) -> bool,
            32,
            "the planned cycle of 1 arc",
        ),
        ("kneed-walker", &walking, 64, "the kneed walker's gait"),
    ] {
        pick_scenario(&app, scenario);
        app.wait(&format!("{scenario} ready"), 60.0, |p| {
            snap_str(p, "scenario") == scenario && ready(p)
        });
        let before = class_px(&app.frames(2));
        app.click("CheckBox", orbitscope::app::ui::BASIN_LABEL);
        let p = app.wait(&format!("the {scenario} basin"), 120.0, |p| {
            snap_str(p, "scenario") == scenario && !p["snapshot"]["basin"].is_null()
        });
        let counts = basin_counts(&p);
        assert_eq!(counts.iter().sum::<u64>(), grid * grid, "{counts:?}");
        assert!(counts[0] > 0 && counts[2] > 0, "{scenario}: {counts:?}");
        assert!(
            snap_str(&p, "status").contains(&format!("basin of {what}")),
            "{}",
            snap_str(&p, "status")
        );
        let p = app.frames(3);
        let shot = app.save_screenshot(&format!("{scenario}-basin"));
        let after = class_px(&p);
        assert!(
            after > 5000 && after > 10 * before.max(1),
            "{scenario}: basin pixels {before} → {after}: {}",
            shot.display()
        );
        eprintln!("the {scenario} basin in the window: {}", shot.display());
    }
}

/// The basin's counts in the probe (converged, another attractor, failed, undecided).
fn basin_counts(p: &Value) -> Vec<u64> {
    p["snapshot"]["basin"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v.as_u64().unwrap())
        .collect()
}

/// Types `value` into the slope field next to the slope slider and presses Enter.
fn type_slope(app: &XApp, value: &str) {
    type_into(app, orbitscope::systems::compass::panel::SLOPE_LABEL, value);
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
    type_into_as(
        app,
        row_label,
        text,
        text.parse().expect("a number to type"),
    );
}

/// Types `text` into the value field on the row of `row_label` until it shows `wanted`.
fn type_into_as(app: &XApp, row_label: &str, text: &str, wanted: f64) {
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
    let rows = ["δr (m)", "δθ (rad)", "δṙ (m/s)", "δθ̇ (rad/s)", "δφ̇ (rad/s)"];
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
    shows_what_a_full_redraw_paints("software");
}

/// The same in the standard profile (egui-wgpu's renderer, egui's look; nothing cached).
#[test]
fn the_standard_profile_window_shows_what_a_full_redraw_paints() {
    shows_what_a_full_redraw_paints("standard");
}

/// Opens the tour and the linearization window, pauses, and returns the app once its frames
/// are quiet (the pointer off every widget).
fn quiet_linearization_window(name: &str, args: &[&str]) -> XApp {
    use orbitscope::systems::compass::panel::LINEARIZATION_LABEL;
    let app = XApp::start(name, args);
    app.wait("the walker", 30.0, |p| !p["snapshot"]["period_s"].is_null());
    let b = app.widget_where("the linearization button", |w| {
        w["label"].as_str() == Some(LINEARIZATION_LABEL)
    });
    app.click_widget(&b);
    app.wait("the linearization", 20.0, |p| {
        !p["snapshot"]["linearization"].is_null()
    });
    freeze(&app);
    quiet(&app);
    app
}

/// The pointer off every widget (no hover), then a few quiet frames.
fn quiet(app: &XApp) {
    app.move_to(1275.0, 5.0);
    app.frames(5);
    std::thread::sleep(std::time::Duration::from_secs(2));
    app.frames(5);
}

fn shows_what_a_full_redraw_paints(profile: &str) {
    let app = quiet_linearization_window(
        &format!("full-redraw-{profile}"),
        &["--tour", "--render-profile", profile],
    );
    if profile == "standard" {
        let p = app.wait("the standard profile", 20.0, |p| {
            p["render"]["profile"] == "standard"
        });
        assert_eq!(p["render"]["cached_regions"], 0, "{}", p["render"]);
    } else {
        check_cached_regions(&app);
    }
    compare_with_full_redraw(&app);
}

/// The three panels (the side panel, the tour's caption band, the status bar), the
/// linearization window and the legends clear of it (two here) from the cache, by transfers
/// where the surface takes copies (lavapipe's does), by draws in the pass where it does not.
fn check_cached_regions(app: &XApp) -> Value {
    let p = app.wait("the cached regions", 20.0, |p| {
        p["render"]["cached_regions"].as_u64() == Some(6)
    });
    assert_eq!(p["render"]["profile"], "software");
    let render = &p["render"];
    let expected = if render["surface_copy_dst"].as_bool() == Some(true) {
        6
    } else {
        0
    };
    assert_eq!(
        render["transferred"].as_u64(),
        Some(expected),
        "regions copied after the pass: {render}"
    );
    eprintln!("the window's frame: {render}");
    p
}

/// The X server's pixels equal those of the S key's screenshot (a frame drawn in full).
fn compare_with_full_redraw(app: &XApp) {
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

/// The settings' "renderer" menu switches the profile of the running window: from the
/// adapter's (software on lavapipe) to standard the region cache stops and the UI takes egui's
/// look (the open window's drop shadow and rounded corners, see-through legend boxes) — the
/// screen changes only at that window with its shadow, in the legend boxes and at the menu
/// itself — and back to automatic the screen is again what it was, byte for byte.
#[test]
fn the_renderer_menu_switches_the_profile_of_the_running_window() {
    let app = quiet_linearization_window("renderer-menu", &["--tour"]);
    // The menu scrolled into view first: the side panel then stays put.
    app.reveal(&app.widget("ComboBox", "renderer"));
    quiet(&app);
    let p = check_cached_regions(&app);
    let legends: Vec<[f64; 4]> = p["legends_px"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| std::array::from_fn(|i| r[i].as_f64().unwrap()))
        .collect();
    assert!(!legends.is_empty(), "the software look's opaque legends");
    let before = app.screenshot();
    let pick = |entry: &str| {
        app.click("ComboBox", "renderer");
        app.click("Button", entry);
        quiet(&app);
    };
    pick("standard");
    let p = app.wait("the standard profile", 20.0, |p| {
        p["render"]["profile"] == "standard" && p["render"]["cached_regions"] == 0
    });
    assert!(
        p["notice"]
            .as_str()
            .is_some_and(|n| n.ends_with("standard profile")),
        "{}",
        p["notice"]
    );
    let windows = p["windows_px"].as_array().unwrap().clone();
    assert_eq!(windows.len(), 1, "the linearization window: {windows:?}");
    // The menu's row of the side panel (its label moves with the chosen entry's width).
    let m = rect(&app.widget("ComboBox", "renderer"));
    let menu = [
        0.0,
        m[1],
        f64::from(orbitscope::render::scene::SIDE_PANEL_PT),
        m[3] - m[1],
    ];
    let standard = app.screenshot();
    standard.save_png(&app.dir.join("renderer-standard.png"));
    let shadow = egui::Visuals::dark().window_shadow;
    let reach = f64::from(shadow.offset[0].abs().max(shadow.offset[1].abs()))
        + f64::from(shadow.blur)
        + f64::from(shadow.spread);
    let inside = |r: [f64; 4], m: f64, x: f64, y: f64| {
        x >= r[0] - m && x <= r[0] + r[2] + m && y >= r[1] - m && y <= r[1] + r[3] + m
    };
    let win: [f64; 4] = std::array::from_fn(|i| windows[0][i].as_f64().unwrap());
    // The status bar says which profile draws (its notice); the rest must not change.
    let status_top = f64::from(before.h) - f64::from(orbitscope::render::scene::STATUS_BAR_PT);
    let (mut at_window, mut at_legends, mut elsewhere) = (0, 0, 0);
    for y in 0..before.h {
        for x in 0..before.w {
            let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
            if before.px(fx, fy) != standard.px(fx, fy) {
                if inside(win, reach, fx, fy) {
                    at_window += 1;
                } else if legends.iter().any(|r| inside(*r, 0.0, fx, fy)) {
                    at_legends += 1;
                } else if !inside(menu, 2.0, fx, fy) && fy < status_top {
                    elsewhere += 1;
                }
            }
        }
    }
    assert!(
        at_window > 500,
        "egui's look at the window: {at_window} pixels changed"
    );
    assert!(at_legends > 0, "the see-through legends");
    assert_eq!(
        elsewhere, 0,
        "{elsewhere} pixels changed away from the window, the legends and the menu"
    );
    pick("automatic (software)");
    app.wait("the software profile again", 20.0, |p| {
        p["render"]["profile"] == "software"
    });
    check_cached_regions(&app);
    let again = app.screenshot();
    let mut differing = 0;
    for y in 0..before.h {
        for x in 0..before.w {
            let (fx, fy) = (x as f64 + 0.5, y as f64 + 0.5);
            if fy < status_top && before.px(fx, fy) != again.px(fx, fy) {
                differing += 1;
            }
        }
    }
    assert_eq!(
        differing, 0,
        "back to automatic: {differing} pixels differ above the status bar"
    );
}
