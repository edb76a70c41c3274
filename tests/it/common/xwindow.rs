//! The real window under a virtual X server, driven as a user drives it.
//!
//! [`XApp::start`] runs `orbitscope app … --probe FILE` under `xvfb-run`; the test then moves
//! the pointer, clicks and types with `xdotool` (XTEST: the X server delivers the events to the
//! window exactly as it delivers a mouse's and a keyboard's, through winit and egui-winit),
//! reads the window's title from the X server (`xdotool getwindowname`), the window's pixels
//! from the X server (`xwd`), and — to find where a control is and which snapshot a frame drew
//! — the probe file the app rewrites after every frame (egui's accessibility tree: each
//! widget's role, label, value and bounds; the snapshot's scenario, time, state, status, and
//! where the mechanism view put the system's points).
//!
//! `scripts/test.sh` installs `xvfb`, `xauth`, `xdotool` and `x11-apps` (xwd).

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use serde_json::Value;

/// An RGB image read back from the X server.
pub struct XImage {
    /// Width, px.
    pub w: u32,
    /// Height, px.
    pub h: u32,
    /// RGB bytes, row-major.
    pub rgb: Vec<u8>,
}

impl XImage {
    /// The pixel containing (x, y).
    pub fn px(&self, x: f64, y: f64) -> [u8; 3] {
        let (x, y) = (x.floor() as usize, y.floor() as usize);
        assert!(
            x < self.w as usize && y < self.h as usize,
            "({x}, {y}) off the window"
        );
        let i = 3 * (y * self.w as usize + x);
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Pixels of colour `c` (± `tol` per channel) in the rectangle [x, y, w, h].
    pub fn count(&self, r: [f64; 4], c: [u8; 3], tol: u8) -> usize {
        let mut n = 0;
        let (x0, y0) = (r[0].max(0.0) as u32, r[1].max(0.0) as u32);
        let (x1, y1) = (
            ((r[0] + r[2]) as u32).min(self.w),
            ((r[1] + r[3]) as u32).min(self.h),
        );
        for y in y0..y1 {
            for x in x0..x1 {
                let p = self.px(x as f64, y as f64);
                if p.iter().zip(c).all(|(a, b)| a.abs_diff(b) <= tol) {
                    n += 1;
                }
            }
        }
        n
    }

    /// Pixels of colour `c` (± `tol`) within `radius` px of (x, y).
    pub fn near(&self, x: f64, y: f64, radius: f64, c: [u8; 3], tol: u8) -> usize {
        self.count(
            [
                x - radius,
                y - radius,
                2.0 * radius + 1.0,
                2.0 * radius + 1.0,
            ],
            c,
            tol,
        )
    }

    /// Writes the image as a PNG (for looking at a failure).
    pub fn save_png(&self, path: &Path) {
        let f = std::fs::File::create(path).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(f), self.w, self.h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header()
            .unwrap()
            .write_image_data(&self.rgb)
            .unwrap();
    }
}

/// Parses an XWD dump (ZPixmap, 24/32 bits per pixel, true colour).
pub fn parse_xwd(data: &[u8]) -> XImage {
    let be = |i: usize| u32::from_be_bytes(data[4 * i..4 * i + 4].try_into().unwrap());
    let header_size = be(0) as usize;
    assert_eq!(be(1), 7, "XWD version");
    assert_eq!(be(2), 2, "ZPixmap");
    let (w, h) = (be(4), be(5));
    let byte_order = be(7); // 0 = LSB first
    let bits_per_pixel = be(11) as usize;
    let bytes_per_line = be(12) as usize;
    let masks = [be(14), be(15), be(16)];
    let ncolors = be(19) as usize;
    assert!(
        bits_per_pixel == 32 || bits_per_pixel == 24,
        "{bits_per_pixel} bits per pixel"
    );
    let start = header_size + 12 * ncolors;
    let bpp = bits_per_pixel / 8;
    let mut rgb = Vec::with_capacity((w * h * 3) as usize);
    for y in 0..h as usize {
        for x in 0..w as usize {
            let o = start + y * bytes_per_line + x * bpp;
            let b = &data[o..o + bpp];
            let v = if byte_order == 0 {
                b.iter().rev().fold(0u32, |a, &c| (a << 8) | c as u32)
            } else {
                b.iter().fold(0u32, |a, &c| (a << 8) | c as u32)
            };
            for m in masks {
                rgb.push(((v & m) >> m.trailing_zeros()) as u8);
            }
        }
    }
    XImage { w, h, rgb }
}

/// The app in a window of its own X server.
pub struct XApp {
    /// The `xvfb-run` process (the app runs inside it).
    runner: Child,
    /// DISPLAY and XAUTHORITY of its X server.
    env: [(String, String); 2],
    /// The app's pid.
    app_pid: String,
    /// The window's X id.
    pub wid: String,
    /// The probe file.
    pub probe_path: PathBuf,
    /// Scratch directory (screenshots of failures go here too).
    pub dir: PathBuf,
}

impl XApp {
    /// Starts `orbitscope app ARGS --probe …` and waits for its first frame with a snapshot.
    pub fn start(name: &str, args: &[&str]) -> XApp {
        let have = |tool: &str| {
            Command::new("sh")
                .args(["-c", &format!("command -v {tool}")])
                .output()
                .is_ok_and(|o| o.status.success())
        };
        for tool in ["xvfb-run", "xdotool", "xwd"] {
            assert!(
                have(tool),
                "{tool} not found: install Debian's xvfb, xauth, xdotool and x11-apps (scripts/test.sh does)"
            );
        }
        let dir =
            std::env::temp_dir().join(format!("orbitscope-xapp-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        // `xvfb-run -a` picks the first free display number; two tests starting at once could
        // pick the same one. Starts are taken one at a time, until the server is up.
        static STARTING: std::sync::Mutex<()> = std::sync::Mutex::new(());
        let starting = STARTING.lock().unwrap_or_else(|e| e.into_inner());
        let probe_path = dir.join("probe.json");
        let env_file = dir.join("x.env");
        let mut cmdline = format!(
            "echo \"$DISPLAY\" \"$XAUTHORITY\" $$ > '{}'; exec '{}' app",
            env_file.display(),
            env!("CARGO_BIN_EXE_orbitscope")
        );
        for a in args {
            cmdline.push_str(&format!(" '{a}'"));
        }
        cmdline.push_str(&format!(" --probe '{}'", probe_path.display()));
        // The app's working directory is the scratch directory: its screenshots and CSV
        // exports land there.
        let runner = Command::new("xvfb-run")
            .current_dir(&dir)
            .args(["-a", "-s", "-screen 0 1400x900x24"])
            .args(["sh", "-c", &cmdline])
            .env_remove("WAYLAND_DISPLAY")
            .stdout(Stdio::null())
            .stderr(Stdio::from(
                std::fs::File::create(dir.join("app.stderr")).unwrap(),
            ))
            .spawn()
            .expect("xvfb-run starts");
        let deadline = Instant::now() + Duration::from_secs(60);
        let text = loop {
            if let Ok(t) = std::fs::read_to_string(&env_file)
                && t.split_whitespace().count() == 3
            {
                break t;
            }
            assert!(Instant::now() < deadline, "the X server did not start");
            std::thread::sleep(Duration::from_millis(50));
        };
        drop(starting);
        let parts: Vec<&str> = text.split_whitespace().collect();
        let mut app = XApp {
            runner,
            env: [
                ("DISPLAY".into(), parts[0].into()),
                ("XAUTHORITY".into(), parts[1].into()),
            ],
            app_pid: parts[2].into(),
            wid: String::new(),
            probe_path,
            dir,
        };
        app.wait("the first frame with a snapshot", 90.0, |p| {
            !p["snapshot"].is_null()
        });
        let wid = app.xdotool(&["search", "--pid", &app.app_pid.clone()]);
        app.wid = wid
            .lines()
            .last()
            .expect("the app's window is on the X server")
            .trim()
            .to_string();
        // No window manager gives the window the keyboard focus: the test does, as a user's
        // click on the window would.
        let wid = app.wid.clone();
        app.xdotool(&["windowfocus", "--sync", &wid]);
        app.xdotool(&["mousemove", "--window", &wid, "640", "400"]);
        app
    }

    /// Runs an X client (`xdotool`, `xwd`) on this X server; returns its stdout.
    fn x_client(&self, tool: &str, args: &[&str]) -> Vec<u8> {
        let out = Command::new(tool)
            .args(args)
            .envs(self.env.iter().map(|(k, v)| (k.as_str(), v.as_str())))
            .output()
            .unwrap_or_else(|e| panic!("{tool} does not run: {e}"));
        assert!(
            out.status.success(),
            "{tool} {args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        out.stdout
    }

    /// Runs xdotool on this X server, returns its stdout.
    pub fn xdotool(&self, args: &[&str]) -> String {
        String::from_utf8_lossy(&self.x_client("xdotool", args)).into_owned()
    }

    /// The latest frame's account (`Value::Null` before the first one).
    pub fn probe(&self) -> Value {
        std::fs::read_to_string(&self.probe_path)
            .ok()
            .and_then(|t| serde_json::from_str(&t).ok())
            .unwrap_or(Value::Null)
    }

    /// Waits (at most `timeout_s`) for a frame whose account satisfies `pred`; on a timeout the
    /// test fails with the last account, the app's stderr and a screenshot.
    pub fn wait(&self, what: &str, timeout_s: f64, pred: impl Fn(&Value) -> bool) -> Value {
        let deadline = Instant::now() + Duration::from_secs_f64(timeout_s);
        loop {
            let p = self.probe();
            if !p.is_null() && pred(&p) {
                return p;
            }
            if Instant::now() > deadline {
                let stderr =
                    std::fs::read_to_string(self.dir.join("app.stderr")).unwrap_or_default();
                if !self.wid.is_empty() {
                    let shot = self.dir.join("timeout.png");
                    self.screenshot().save_png(&shot);
                    eprintln!("screenshot of the window: {}", shot.display());
                }
                let mut p = p;
                if let Some(o) = p.as_object_mut() {
                    o.remove("widgets");
                }
                panic!("timed out waiting for {what}; last frame: {p}\napp stderr: {stderr}");
            }
            std::thread::sleep(Duration::from_millis(30));
        }
    }

    /// Waits for `frames` more frames to be drawn. A paused app draws only when something
    /// happens, so the pointer is nudged by a pixel (and back) while waiting: an input event
    /// like any other, which makes egui draw a frame.
    pub fn frames(&self, frames: u64) -> Value {
        let target = self.probe()["frame"].as_u64().unwrap_or(0) + frames;
        let deadline = Instant::now() + Duration::from_secs(30);
        let mut right = true;
        loop {
            let p = self.probe();
            if p["frame"].as_u64().unwrap_or(0) >= target {
                return p;
            }
            assert!(
                Instant::now() < deadline,
                "no new frames for 30 s: {}",
                p["frame"]
            );
            let d = if right { "1" } else { "-1" };
            self.xdotool(&["mousemove_relative", "--", d, "0"]);
            right = !right;
            std::thread::sleep(Duration::from_millis(40));
        }
    }

    /// The first widget satisfying `pred`, waiting (20 s at most) for one to be shown.
    pub fn widget_where(&self, what: &str, pred: impl Fn(&Value) -> bool) -> Value {
        let p = self.wait(what, 20.0, |p| {
            p["widgets"]
                .as_array()
                .is_some_and(|ws| ws.iter().any(&pred))
        });
        p["widgets"]
            .as_array()
            .unwrap()
            .iter()
            .find(|w| pred(w))
            .cloned()
            .unwrap()
    }

    /// The widget with this role whose label is `label`, waiting for it to be shown.
    pub fn widget(&self, role: &str, label: &str) -> Value {
        self.widget_where(&format!("a {role} labelled {label:?}"), |w| {
            w["role"] == role && w["label"].as_str() == Some(label)
        })
    }

    /// The widget `w`, found again by its role and label (or value), scrolled into the visible
    /// part of the side panel with the mouse wheel as a user does (the panel scrolls when its
    /// controls do not fit the window); its fresh entry. Widgets outside the panel are left.
    pub fn reveal(&self, w: &Value) -> Value {
        let same = |x: &Value| {
            x["role"] == w["role"]
                && if w["label"].is_null() {
                    x["label"].is_null() && x["value"] == w["value"]
                } else {
                    x["label"] == w["label"]
                }
        };
        let find = |p: &Value| {
            p["widgets"]
                .as_array()
                .and_then(|ws| ws.iter().find(|x| same(x)))
                .cloned()
        };
        let mut cur = w.clone();
        let mut scrolled = false;
        for _ in 0..60 {
            let r = rect(&cur);
            let (top, bottom) = (0.0, PANEL_BOTTOM_PX);
            if r[0] > PANEL_RIGHT_PX || (r[1] >= top && r[3] <= bottom) {
                if !scrolled {
                    return cur;
                }
                // The wheel scrolls smoothly over a few frames: wait until it stands still
                // (three probes alike).
                let mut alike = 0;
                for _ in 0..40 {
                    let Some(next) = find(&self.frames(2)) else {
                        return cur;
                    };
                    alike = if rect(&next) == rect(&cur) {
                        alike + 1
                    } else {
                        0
                    };
                    cur = next;
                    if alike >= 3 {
                        break;
                    }
                }
                return cur;
            }
            scrolled = true;
            self.move_to(150.0, 400.0);
            self.xdotool(&["click", if r[3] > bottom { "5" } else { "4" }]);
            // Until the wheel has taken effect (the app may be slow to read it).
            let before = rect(&cur);
            for _ in 0..30 {
                match find(&self.frames(1)) {
                    Some(x) => cur = x,
                    None => return cur,
                }
                if rect(&cur) != before {
                    break;
                }
            }
        }
        cur
    }

    /// Clicks the middle of a widget (scrolled into view first).
    pub fn click_widget(&self, w: &Value) {
        let w = self.reveal(w);
        let r = rect(&w);
        self.click_at(0.5 * (r[0] + r[2]), 0.5 * (r[1] + r[3]));
    }

    /// Moves the pointer to (x, y) of the window (rounded to a pixel).
    pub fn move_to(&self, x: f64, y: f64) {
        let (x, y) = (format!("{}", x.round()), format!("{}", y.round()));
        self.xdotool(&["mousemove", "--window", &self.wid, &x, &y]);
    }

    /// Moves the pointer to (x, y) of the window and clicks the left button: pressed in one
    /// frame, released in a later one, as a hand does (a press and release delivered within
    /// one frame is a click to a button but not to a slider, which reads where it is held).
    pub fn click_at(&self, x: f64, y: f64) {
        self.move_to(x, y);
        // A frame with the pointer there (hover), then the press, a frame, the release.
        self.frames(1);
        self.xdotool(&["mousedown", "1"]);
        self.frames(1);
        self.xdotool(&["mouseup", "1"]);
    }

    /// Clicks the middle of the widget `role` labelled `label`.
    pub fn click(&self, role: &str, label: &str) {
        self.click_widget(&self.widget(role, label));
    }

    /// Types text with the keyboard (into the focused field).
    pub fn type_text(&self, text: &str) {
        self.xdotool(&["type", "--delay", "30", text]);
    }

    /// Presses keys (xdotool key names: Return, ctrl+a, space, …).
    pub fn key(&self, keys: &str) {
        self.xdotool(&["key", "--delay", "30", keys]);
    }

    /// The window's title as the X server has it.
    pub fn title(&self) -> String {
        self.xdotool(&["getwindowname", &self.wid])
            .trim()
            .to_string()
    }

    /// The window's pixels as the X server has them.
    pub fn screenshot(&self) -> XImage {
        parse_xwd(&self.x_client("xwd", &["-silent", "-id", &self.wid]))
    }

    /// Saves a screenshot under the scratch directory and returns its path.
    pub fn save_screenshot(&self, name: &str) -> PathBuf {
        let path = self.dir.join(format!("{name}.png"));
        self.screenshot().save_png(&path);
        path
    }
}

impl Drop for XApp {
    fn drop(&mut self) {
        // The app ends; xvfb-run then stops its X server.
        let _ = Command::new("kill").arg(&self.app_pid).status();
        let deadline = Instant::now() + Duration::from_secs(10);
        while Instant::now() < deadline {
            if matches!(self.runner.try_wait(), Ok(Some(_))) {
                return;
            }
            std::thread::sleep(Duration::from_millis(50));
        }
        let _ = self.runner.kill();
        let _ = self.runner.wait();
    }
}

/// The side panel's visible bottom in the 1280×800 window, px (above the status bar).
const PANEL_BOTTOM_PX: f64 = 765.0;
/// The side panel's right edge, px.
const PANEL_RIGHT_PX: f64 = 300.0;

/// A widget's bounds [x0, y0, x1, y1], px.
pub fn rect(w: &Value) -> [f64; 4] {
    let r = w["rect_px"].as_array().expect("bounds");
    std::array::from_fn(|i| r[i].as_f64().unwrap())
}

/// A point [x, y] of the probe.
pub fn point(v: &Value) -> (f64, f64) {
    (v[0].as_f64().unwrap(), v[1].as_f64().unwrap())
}
