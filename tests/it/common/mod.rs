//! Shared by the app tests: the panels in an egui_kittest harness of 1280×800 points, and the
//! worker's answer time.

// Each test crate includes this module and uses a part of it.
#![allow(dead_code)]

use std::time::{Duration, Instant};

use egui_kittest::Harness;
use orbitscope::app::ui::{UiAction, UiModel, draw_ui};
use orbitscope::render::scene::Layout;
use orbitscope::seam::{Command, Snapshot};
use orbitscope::shell::WorkerHandle;

/// What the harness keeps between frames.
pub struct UiState {
    /// The UI model.
    pub model: UiModel,
    /// The snapshot drawn.
    pub snap: Option<Snapshot>,
    /// Every action the UI produced so far.
    pub actions: Vec<UiAction>,
}

/// The layout the harness draws with.
pub fn layout() -> Layout {
    Layout::new(1280, 800, 1.0)
}

/// A harness drawing `model` and `snap` with [`draw_ui`].
pub fn harness(model: UiModel, snap: Option<Snapshot>) -> Harness<'static, UiState> {
    let layout = layout();
    let state = UiState {
        model,
        snap,
        actions: Vec::new(),
    };
    // The app's fonts (the panels use q̇, φ̇, x⊥), installed before the first frame.
    Harness::builder()
        .with_size(egui::vec2(1280.0, 800.0))
        .with_context_setup(orbitscope::figure::fonts::install)
        .build_ui_state(
            move |ui, st: &mut UiState| {
                let a = draw_ui(
                    ui,
                    &mut st.model,
                    st.snap.as_ref(),
                    &layout,
                    &mut Default::default(),
                );
                st.actions.extend(a);
            },
            state,
        )
}

/// Sends a speed change to the worker and returns how long it took to answer, with the answer.
pub fn speed_answer(worker: &WorkerHandle) -> (Duration, Snapshot) {
    let asked = Instant::now();
    worker.send(Command::SetSpeed(0.5)).unwrap();
    let answer = worker
        .wait_for(Duration::from_secs(30), |s| s.speed == 0.5)
        .unwrap()
        .expect("answered");
    (asked.elapsed(), answer)
}

/// An RGB colour of the scene's palette as bytes.
pub fn rgb(c: [f32; 4]) -> [u8; 3] {
    let a = c.map(|v| (v * 255.0).round() as u8);
    [a[0], a[1], a[2]]
}

/// The pixel of an RGBA image `width` pixels wide that contains the point (x, y).
pub fn pixel(rgba: &[u8], width: u32, x: f32, y: f32) -> [u8; 3] {
    let i = 4 * (y.floor() as usize * width as usize + x.floor() as usize);
    [rgba[i], rgba[i + 1], rgba[i + 2]]
}

/// Whether the pixel (px, py) of the 2-D view `v` is within 2 px of one of its grid lines (at
/// the ticks of its axes), where the grid runs over what the view fills.
#[allow(dead_code)]
pub fn on_grid_line(v: &orbitscope::render::draw::ViewportDraw, px: f32, py: f32) -> bool {
    use orbitscope::render::axes::data_to_px;
    let Some(axes) = v.axes.as_ref() else {
        return false;
    };
    let near_x = axes
        .x_ticks
        .iter()
        .filter_map(|(t, _)| data_to_px(v, *t, 0.0))
        .any(|(gx, _)| (gx - px).abs() < 2.0);
    let near_y = axes
        .y_ticks
        .iter()
        .filter_map(|(t, _)| data_to_px(v, 0.0, *t))
        .any(|(_, gy)| (gy - py).abs() < 2.0);
    near_x || near_y
}

/// The real window under Xvfb, driven with xdotool and read back with xwd.
pub mod xwindow;

/// Runs the release binary with `args`: (exit status, stdout, stderr).
pub fn orbitscope(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}
