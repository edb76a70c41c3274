//! What the window shows, in words and numbers: with `orbitscope app --probe FILE` the app
//! rewrites FILE (atomically) after every presented frame with a JSON account of that frame —
//! the window title, the status line, the text and bounds of every widget (egui's accessibility
//! tree, the same one a screen reader gets), the views' rectangles (mechanism, phase portrait,
//! 3-D sections, multipliers, bottom right), the snapshot's scenario, time, state and settings,
//! and where the mechanism view put the system's points on screen.
//!
//! The real-window tests (`tests/window.rs`) drive the app with synthetic X input (xdotool),
//! find the controls they click in this account, read the pixels back from the X server and
//! check them at the points listed here; the simulation's numbers come from the snapshot that
//! the frame drew. Nothing here feeds back into the app.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::live::Snapshot;
use crate::render::draw::{DrawList, project_to_px};

/// A widget as the accessibility tree describes it.
#[derive(Clone, Debug, PartialEq)]
pub struct Widget {
    /// accesskit role (`Button`, `Label`, `Slider`, `CheckBox`, `ComboBox`, …).
    pub role: String,
    /// Its label (or its text, for a label).
    pub label: Option<String>,
    /// Its value (text fields, combo boxes).
    pub value: Option<String>,
    /// Its numeric value (sliders, drag values).
    pub numeric: Option<f64>,
    /// Checked state of a check box.
    pub toggled: Option<bool>,
    /// Bounds in physical pixels of the window, [x0, y0, x1, y1].
    pub rect_px: [f64; 4],
}

/// The widgets of an egui accessibility update, in physical pixels.
pub fn widgets(update: &egui::accesskit::TreeUpdate, pixels_per_point: f32) -> Vec<Widget> {
    let s = f64::from(pixels_per_point);
    update
        .nodes
        .iter()
        .filter_map(|(_, node)| {
            let b = node.bounds()?;
            let label = node.label().map(str::to_string);
            let value = node.value().map(str::to_string);
            if label.is_none() && value.is_none() && node.numeric_value().is_none() {
                return None;
            }
            Some(Widget {
                role: format!("{:?}", node.role()),
                label,
                value,
                numeric: node.numeric_value(),
                toggled: node
                    .toggled()
                    .map(|t| matches!(t, egui::accesskit::Toggled::True)),
                rect_px: [b.x0 * s, b.y0 * s, b.x1 * s, b.y1 * s],
            })
        })
        .collect()
}

/// Where the mechanism view draws the system's points, px: the walker's stance foot, hip and
/// swing foot (and its two leg masses), or the stick's centre of mass, ends, contact point and
/// hand-stick centre.
fn mechanism_points_px(snap: &Snapshot, draw: &DrawList) -> Value {
    let Some(view) = draw.viewports.first() else {
        return Value::Null;
    };
    let px = |p: [f64; 2]| {
        project_to_px(view, glam::Vec3::new(p[0] as f32, p[1] as f32, 0.0))
            .map(|(x, y)| json!([x, y]))
            .unwrap_or(Value::Null)
    };
    match &snap.stick {
        Some(f) => json!({
            "view": [view.rect.x, view.rect.y, view.rect.w, view.rect.h],
            "centre_of_mass": px(f.points[0]),
            "end_a": px(f.points[1]),
            "end_b": px(f.points[2]),
            "contact": px(f.points[3]),
            "hand": px(f.points[4]),
        }),
        None => {
            let p = &snap.pose;
            json!({
                "view": [view.rect.x, view.rect.y, view.rect.w, view.rect.h],
                "stance_foot": px(p.stance_foot),
                "stance_mass": px(p.stance_mass),
                "hip": px(p.hip),
                "swing_mass": px(p.swing_mass),
                "swing_foot": px(p.swing_foot),
            })
        }
    }
}

/// The account of one frame.
pub fn frame_report(
    frame: u64,
    title: &str,
    ui_scenario: &str,
    notice: Option<&str>,
    snap: Option<&Snapshot>,
    draw: &DrawList,
    widgets: &[Widget],
) -> Value {
    let widgets: Vec<Value> = widgets
        .iter()
        .map(|w| {
            json!({
                "role": w.role,
                "label": w.label,
                "value": w.value,
                "numeric": w.numeric,
                "toggled": w.toggled,
                "rect_px": w.rect_px,
            })
        })
        .collect();
    let snapshot = snap.map(|s| {
        json!({
            "seq": s.seq,
            "scenario": s.scenario.name(),
            "t_s": s.t_s,
            "playing": s.playing,
            "fallen": s.fallen,
            "step_index": s.step_index,
            "step_phase_s": s.step_phase_s,
            "state": s.state,
            "slope_rad": s.params.slope_rad,
            "status": s.status.text,
            "period_s": s.gait.as_ref().map(|g| g.period_s),
            "spectral_radius": s.gait.as_ref().map(|g| g.spectral_radius),
            "fixed_point": s.gait.as_ref().map(|g| g.fixed_point),
            "pre_impact": s.gait.as_ref().map(|g| g.pre_impact),
            "controller_on": s.controller.map(|c| c.on),
            "controller": s.controller.map(|c| json!({
                "q": c.q,
                "r": c.r,
                "closed_loop_radius": c.closed_loop_radius,
            })),
            "speed": s.speed,
            "perturbation": s.perturbation,
            "history_len": s.history.len(),
            "diagram": s.diagram.is_some(),
            "diagram_pending": s.diagram_pending,
            "stick": s.stick.as_ref().map(|f| json!({
                "state": f.state,
                "revolution": f.revolution,
                "time_since_reset_s": f.time_since_reset_s,
                "dropped": f.dropped,
                "planning": f.planning,
                "controller_on": f.controller_on,
                "perturbation": f.perturbation,
                "history_len": f.history.len(),
                "controller": f.controller.as_ref().map(|c| json!({
                    "q": c.q,
                    "r": c.r,
                    "closed_loop_radius": c.closed_loop_radius,
                    "saturation_warning": c.saturation_warning,
                })),
            })),
            "mechanism_px": mechanism_points_px(s, draw),
        })
    });
    let views: Vec<[f32; 4]> = draw
        .viewports
        .iter()
        .map(|v| [v.rect.x, v.rect.y, v.rect.w, v.rect.h])
        .collect();
    json!({
        "frame": frame,
        "title": title,
        "views_px": views,
        "ui_scenario": ui_scenario,
        "notice": notice,
        "snapshot": snapshot,
        "widgets": widgets,
    })
}

/// Writes the reports to a file, replacing it atomically (a reader never sees half a report).
pub struct ProbeWriter {
    path: PathBuf,
    tmp: PathBuf,
}

impl ProbeWriter {
    /// A writer of `path`.
    pub fn new(path: &Path) -> Self {
        let mut tmp = path.as_os_str().to_owned();
        tmp.push(".tmp");
        Self {
            path: path.to_path_buf(),
            tmp: PathBuf::from(tmp),
        }
    }

    /// Replaces the file with `report`.
    pub fn write(&self, report: &Value) -> std::io::Result<()> {
        std::fs::write(&self.tmp, report.to_string())?;
        std::fs::rename(&self.tmp, &self.path)
    }
}
