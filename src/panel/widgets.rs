//! The egui widgets the app and the systems' panels share: geometry between egui's points
//! and the renderer's pixels, help entries, the 3-D view's orbit camera, descriptor-driven
//! value grids and weight sliders, and the pictures' layer switches (the basin's among them).

use egui::{Pos2, Rect, RichText, Sense, Vec2};

use super::Picture;
use super::model::{UiAction, UiModel};
use crate::render::draw::RectPx;
use crate::render::scene::{BASIN_PICTURE, Layout};
use crate::seam::{Axis, Command};
use egui::Color32;

/// The pixels of the egui rectangle `r` (points) at `ppp` px per point.
pub fn to_px(r: Rect, ppp: f32) -> RectPx {
    RectPx::new(
        r.min.x * ppp,
        r.min.y * ppp,
        r.width() * ppp,
        r.height() * ppp,
    )
}

/// The egui rectangle (points) of the pixels `r` at `ppp` px per point.
pub fn to_rect(r: &RectPx, ppp: f32) -> Rect {
    Rect::from_min_size(
        Pos2::new(r.x / ppp, r.y / ppp),
        Vec2::new(r.w / ppp, r.h / ppp),
    )
}

/// The help's entries, each a bold name (a view's place, a picture's switch, a window) and
/// what it shows.
pub fn help_entries(ui: &mut egui::Ui, entries: &[(&str, &str)]) {
    for (name, text) in entries {
        ui.horizontal_wrapped(|ui| {
            ui.label(RichText::new(format!("{name}:")).strong());
            ui.label(*text);
        });
    }
}

/// The 3-D view's orbit camera: drag to rotate, scroll to zoom.
pub fn orbit_camera(ui: &mut egui::Ui, model: &mut UiModel, layout: &Layout, ppp: f32) {
    // Orbit camera: drag to rotate, scroll to zoom.
    let rect = to_rect(&layout.section3d, ppp);
    let resp = ui.interact(rect, ui.scope_id().with("orbit"), Sense::drag());
    if resp.dragged() {
        let d = resp.drag_delta();
        let cam = &mut model.scene.camera;
        cam.yaw_rad -= 0.01 * d.x;
        cam.pitch_rad = (cam.pitch_rad + 0.01 * d.y).clamp(-1.5, 1.5);
    }
    if resp.hovered() {
        let scroll = ui.input(|i| i.smooth_scroll_delta.y);
        if scroll != 0.0 {
            let cam = &mut model.scene.camera;
            cam.distance = (cam.distance * (-0.002 * scroll).exp()).clamp(1.5, 50.0);
        }
    }
}

/// A grid of drag values, one per axis of a system's descriptor (label, unit, range, step);
/// true when one changed.
pub fn axis_grid(ui: &mut egui::Ui, id: &str, axes: &[Axis], values: &mut [f64]) -> bool {
    let mut changed = false;
    egui::Grid::new(id).num_columns(2).show(ui, |ui| {
        for (a, v) in axes.iter().zip(values.iter_mut()) {
            let name = ui.label(a.label());
            changed |= ui
                .add(
                    egui::DragValue::new(v)
                        .speed(a.step)
                        .range(a.min..=a.max)
                        .max_decimals(4),
                )
                .labelled_by(name.id)
                .changed();
            ui.end_row();
        }
    });
    changed
}

/// Logarithmic sliders for LQR weights, one per axis of a system's descriptor; true when one
/// changed.
pub fn weight_sliders(ui: &mut egui::Ui, axes: &[Axis], values: &mut [f64]) -> bool {
    let mut changed = false;
    for (a, v) in axes.iter().zip(values.iter_mut()) {
        changed |= ui
            .add(
                egui::Slider::new(v, a.min..=a.max)
                    .logarithmic(true)
                    .text(a.name),
            )
            .changed();
    }
    changed
}

/// The basin picture of a system whose app basin has `grid` starts per side.
pub const fn basin_picture(grid: usize) -> Picture {
    Picture {
        name: BASIN_PICTURE,
        label: BASIN_LABEL,
        hover: BASIN_HOVER,
        request: Some(Command::ComputeBasin { grid }),
    }
}

/// The layer switches of a system's pictures: on, the bottom-right view shows that picture (and
/// any other is off), asking for it unless `ready(name)` (computed or coming); off, the
/// system's default picture.
pub fn picture_switches(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    pictures: &[Picture],
    ready: impl Fn(&str) -> bool,
    actions: &mut Vec<UiAction>,
) {
    for p in pictures {
        let mut on = model.scene.shows(p.name);
        if ui
            .checkbox(&mut on, p.label)
            .on_hover_text(p.hover)
            .changed()
        {
            model.scene.picture = on.then_some(p.name);
            if on
                && !ready(p.name)
                && let Some(c) = &p.request
            {
                actions.push(UiAction::Command(c.clone()));
            }
        }
    }
}

/// The title of a basin view: the colours and the counts (the slice's axes are in the status
/// line's and the help's words).
pub fn basin_title(snap: Option<&crate::seam::Snapshot>, fell: &str) -> String {
    match snap.and_then(|s| s.basin.as_deref()) {
        _ if snap.is_some_and(|s| s.basin_pending) => "basin: computing on its own thread…".into(),
        Some(p) => {
            let [c, per, f, u] = p.counts;
            let n = (c + per + f + u).max(1) as f64;
            format!(
                "basin: blue converged {:.0} %, red {fell} {:.0} % (darker: sooner)",
                100.0 * c as f64 / n,
                100.0 * f as f64 / n
            )
        }
        None => "basin: not computed".into(),
    }
}

/// Whether the basin view has something to show: a basin computed or being computed.
pub fn basin_ready(snap: Option<&crate::seam::Snapshot>) -> bool {
    snap.is_some_and(|s| s.basin.is_some() || s.basin_pending)
}

/// Label of the basin switch (the window tests find it by this).
pub const BASIN_LABEL: &str = "basin of the cycle (bottom right)";

/// The tooltip of every system's basin switch.
pub const BASIN_HOVER: &str = "which starts on the section through the cycle return to it (blue: converged, darker sooner), and which fail (red, darker sooner) — what orbitscope basin computes, on a thread of its own";

/// Colour of warnings in the panels.
pub const WARN_COLOR: Color32 = Color32::from_rgb(240, 190, 60);
