//! What the window shows, in words and numbers: with `orbitscope app --probe FILE` the app
//! rewrites FILE (atomically) after every presented frame with a JSON account of that frame —
//! the window title, the status line, the text and bounds of every widget (egui's accessibility
//! tree, the same one a screen reader gets), the views' rectangles (mechanism, phase portrait,
//! 3-D sections, multipliers, bottom right) and the ranges their axes show, the snapshot's scenario, time, state and settings,
//! and where the mechanism view put the system's points on screen.
//!
//! The real-window tests (`tests/it/window/`, a module per system) drive the app with synthetic X input (xdotool),
//! find the controls they click in this account, read the pixels back from the X server and
//! check them at the points listed here; the simulation's numbers come from the snapshot that
//! the frame drew. Nothing here feeds back into the app.

use std::path::{Path, PathBuf};

use serde_json::{Value, json};

use crate::render::draw::{DrawList, project_to_px};
use crate::seam::Snapshot;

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

/// Where the mechanism view draws the system's named points, px (the walker's stance foot,
/// hip, swing foot and leg masses; the stick's centre of mass, ends, contact point and
/// hand-stick centre).
fn mechanism_points_px(snap: &Snapshot, draw: &DrawList) -> Value {
    let Some(view) = draw.viewports.first() else {
        return Value::Null;
    };
    let mut out = serde_json::Map::new();
    out.insert(
        "view".into(),
        json!([view.rect.x, view.rect.y, view.rect.w, view.rect.h]),
    );
    for (name, p) in snap.system.named_points() {
        let px = project_to_px(view, glam::Vec3::new(p[0] as f32, p[1] as f32, 0.0))
            .map(|(x, y)| json!([x, y]))
            .unwrap_or(Value::Null);
        out.insert(name, px);
    }
    Value::Object(out)
}

/// What the UI itself shows in a frame (beside the snapshot and the scene).
pub struct UiFacts<'a> {
    /// The window's title.
    pub title: &'a str,
    /// The scenario the menu shows.
    pub ui_scenario: &'a str,
    /// The tour's step (index, title), while a tour is on.
    pub tour: Option<(usize, &'a str)>,
    /// The UI's own notice.
    pub notice: Option<&'a str>,
    /// How the frame was drawn: whether the surface is a copy destination, and the regions
    /// the renderer's region cache gave and how many of them by transfers after the pass.
    pub render: RenderFacts,
    /// The open windows' rectangles, pixels.
    pub windows_px: &'a [crate::render::draw::RectPx],
}

/// How a frame was drawn (see [`UiFacts::render`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct RenderFacts {
    /// The surface's textures accept copies.
    pub surface_copy_dst: bool,
    /// Regions taken from the region cache.
    pub cached_regions: usize,
    /// Those copied by transfers after the frame's pass.
    pub transferred: usize,
    /// The profile the frame was drawn by.
    pub profile: Option<crate::render::RenderProfile>,
}

/// The account of one frame.
pub fn frame_report(
    frame: u64,
    ui: &UiFacts<'_>,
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
        let mut o = serde_json::Map::new();
        o.insert("seq".into(), json!(s.seq));
        o.insert("scenario".into(), json!(s.scenario.name()));
        o.insert("t_s".into(), json!(s.t_s));
        o.insert("playing".into(), json!(s.playing));
        o.insert("speed".into(), json!(s.speed));
        o.insert("status".into(), json!(s.status.text));
        o.insert("fallen".into(), json!(s.stopped()));
        o.insert("step_index".into(), json!(s.events()));
        o.insert(
            "timeline".into(),
            json!(s.timeline.as_ref().map(|t| json!({
                "start_s": t.start_s,
                "end_s": t.end_s,
                "events_s": t.events_s,
                "held": t.held,
            }))),
        );
        // The basin's counts (converged, another attractor, failed, undecided), whatever the
        // system.
        o.insert("basin".into(), json!(s.basin.as_ref().map(|b| b.counts)));
        o.insert("basin_pending".into(), json!(s.basin_pending));
        if let Value::Object(system) = s.system.probe() {
            o.extend(system);
        }
        o.insert("mechanism_px".into(), mechanism_points_px(s, draw));
        Value::Object(o)
    });
    let views: Vec<[f32; 4]> = draw
        .viewports
        .iter()
        .map(|v| [v.rect.x, v.rect.y, v.rect.w, v.rect.h])
        .collect();
    // What each 2-D view's axes show (x0, x1, y0, y1), null for the others.
    let ranges: Vec<Value> = draw
        .viewports
        .iter()
        .map(|v| match v.axes.as_deref() {
            Some(a) => json!([a.x.range[0], a.x.range[1], a.y.range[0], a.y.range[1]]),
            None => Value::Null,
        })
        .collect();
    json!({
        "frame": frame,
        "title": ui.title,
        "views_px": views,
        "view_ranges": ranges,
        "ui_scenario": ui.ui_scenario,
        "tour": ui.tour.map(|(k, title)| json!({"step": k, "title": title})),
        "notice": ui.notice,
        "render": json!({
            "surface_copy_dst": ui.render.surface_copy_dst,
            "cached_regions": ui.render.cached_regions,
            "transferred": ui.render.transferred,
            "profile": ui.render.profile.map(|p| p.name()),
        }),
        "windows_px": ui
            .windows_px
            .iter()
            .map(|r| [r.x, r.y, r.w, r.h])
            .collect::<Vec<_>>(),
        "legends_px": draw
            .legends
            .iter()
            .map(|r| [r.x, r.y, r.w, r.h])
            .collect::<Vec<_>>(),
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
