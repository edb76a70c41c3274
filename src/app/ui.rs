//! The egui panels: controls on the left, the status bar, view titles and the numbers panel.
//!
//! [`draw_ui`] is a pure function of the UI model and the latest snapshot; it returns the
//! actions the user asked for, so the window, the offscreen capture and the UI tests all run
//! the same code.

use crate::panel::Panel;
use egui::{Align2, Color32, FontId, Pos2, Rect, RichText, Vec2};

use super::views::{build_scene, views_of};
pub use crate::panel::model::{PanelValues, UiAction, UiModel};
pub use crate::panel::widgets::{
    BASIN_LABEL, WARN_COLOR, axis_grid, basin_picture, basin_title, help_entries, orbit_camera,
    picture_switches, to_px, to_rect, weight_sliders,
};
use crate::render::draw::{DrawList, RectPx};
use crate::render::scene::{Layout, OrbitCamera, SIDE_PANEL_PT, STATUS_BAR_PT, SceneOptions};
use crate::seam::{Command, Scenario, Snapshot, Status, StatusLevel};
use std::collections::BTreeMap;

use crate::seam::SystemConfigs;

impl UiModel {
    /// The model of a session showing `scenario` at `speed`, every system's panels showing
    /// its default configuration.
    pub fn new(scenario: Scenario, speed: f64) -> Self {
        let mut m = Self {
            scenario,
            speed,
            scene: SceneOptions::default(),
            show_help: false,
            show_linearization: false,
            tour: None,
            notice: None,
            worker_gone: false,
            recording_s: None,
            show_timings: true,
            scenario_path: String::new(),
            values: BTreeMap::new(),
            maximized: None,
            presenter: false,
            render_profile: crate::render::RenderProfile::Software,
            render_profile_choice: None,
            adapter_profile: crate::render::RenderProfile::Software,
        };
        m.seed(&SystemConfigs::default());
        m
    }

    /// Every view of the compass on at once — the surface Z in 3-D, x⊥(t) bottom right, the
    /// linearization window and the tour's first caption: the frame budget's worst case
    /// (`soak --all-views`, the frame benches, `examples/frame_stats`).
    pub fn every_view_on(&mut self) -> anyhow::Result<()> {
        self.scene.layers.z_surface = true;
        self.scene.picture = Some(crate::systems::compass::view::TRANSVERSE_PICTURE);
        self.show_linearization = true;
        self.tour = Some(super::tour::TourState {
            tour: std::sync::Arc::new(super::tour::load(None)?),
            index: 0,
        });
        Ok(())
    }

    /// Every system's panel values from its configuration.
    fn seed(&mut self, configs: &SystemConfigs) {
        for e in crate::registry::REGISTRY {
            self.values
                .insert(e.views.id(), e.views.panel_values(configs));
        }
    }
}

impl UiModel {
    /// The model showing a session's configuration: scenario, slope, speed, gains and
    /// perturbations (so the panels show what a scenario file set).
    pub fn from_config(config: &crate::seam::SessionConfig) -> Self {
        let mut m = Self::new(config.scenario, config.speed);
        m.seed(&config.systems);
        m
    }
}

fn status_color(level: StatusLevel, presenter: bool) -> Color32 {
    match (level, presenter) {
        (StatusLevel::Info, false) => Color32::from_rgb(200, 210, 220),
        (StatusLevel::Warning, false) => WARN_COLOR,
        (StatusLevel::Error, false) => Color32::from_rgb(255, 110, 100),
        // Dark enough on the presenter theme's light background.
        (StatusLevel::Info, true) => Color32::from_rgb(30, 40, 55),
        (StatusLevel::Warning, true) => Color32::from_rgb(150, 95, 0),
        (StatusLevel::Error, true) => Color32::from_rgb(180, 20, 20),
    }
}

/// Draws the whole UI and returns the actions of this frame.
pub fn draw_ui(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    layout: &Layout,
    draw: &mut DrawList,
) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let ctx = ui.ctx().clone();
    let ppp = ctx.pixels_per_point();
    keyboard(&ctx, model, layout, &mut actions);
    // A double click in a view maximizes it, another restores the views.
    let double = ctx.input(|i| {
        i.pointer
            .button_double_clicked(egui::PointerButton::Primary)
            .then(|| i.pointer.interact_pos())
            .flatten()
    });
    if let Some(p) = double
        && let Some(k) = view_at(layout, p, ppp)
    {
        model.maximized = if model.maximized.is_some() {
            None
        } else {
            Some(k)
        };
    }
    set_look(&ctx, !model.presenter, model.render_profile.flat_look());

    // The panels are not filled by egui: the renderer's clear colour is their background (a
    // full-height egui fill costs more than the whole scene on a software rasterizer).
    let panel_frame = egui::Frame::side_top_panel(ui.style()).fill(Color32::TRANSPARENT);
    egui::Panel::bottom("status")
        .frame(panel_frame)
        .exact_size(STATUS_BAR_PT)
        .show(ui, |ui| {
            ui.horizontal_centered(|ui| {
                let status = model
                    .notice
                    .clone()
                    .or_else(|| snap.map(|s| s.status.clone()))
                    .unwrap_or_else(|| Status::info("starting the simulation…"));
                ui.label(
                    RichText::new(status.shown(model.show_timings))
                        .color(status_color(status.level, model.presenter)),
                );
                // The tour's plans still running in the background, counted at the right.
                if let Some(line) = snap.and_then(preparing_line) {
                    ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                        ui.label(
                            RichText::new(line)
                                .color(status_color(StatusLevel::Warning, model.presenter)),
                        );
                    });
                }
            });
        });

    egui::Panel::left("controls")
        .frame(panel_frame)
        .exact_size(SIDE_PANEL_PT)
        .resizable(false)
        .show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                controls(ui, model, snap, &mut actions);
            });
        });

    // The tour's caption in its band below the views (the layout left it free).
    tour_band(ui, model, layout, panel_frame, &mut actions);

    egui::CentralPanel::no_frame().show(ui, |ui| {
        view_overlays(ui, model, snap, layout, ppp, &mut actions, draw);
    });

    if model.show_help {
        let mut open = true;
        egui::Window::new("Help")
            .open(&mut open)
            .collapsible(false)
            .anchor(Align2::CENTER_CENTER, Vec2::ZERO)
            .show(&ctx, |ui| {
                let views = views_of(model.scenario);
                egui::ScrollArea::vertical().max_height(ctx.content_rect().height() * 0.75).show(ui, |ui| {
                    ui.label("space: play / pause");
                    ui.label(views.reset_help());
                    ui.label("S: screenshot (PNG in the working directory)");
                    ui.label("H or F1: this help");
                    ui.label("drag the 3-D view to orbit, scroll to zoom");
                    ui.label("2-D views: the wheel zooms about the pointer, a drag pans, a right click (or 'reset views') gives back the view's own range");
                    ui.label("double click a view (or M over it): maximize it; Esc or M again: back; Ctrl +/− or A−/A+: text and panels larger or smaller; F11: full screen; 'presenter theme': light, thick lines, for projectors");
                    ui.label("time scrubber (t (s), last steps): drag back to any instant of the last ten events — the motion is integrated there from the checkpoint before it; ◀ x(T−) stops just before the last jump, x(0+) ▶ just after the next; play goes on from the instant shown");
                    ui.separator();
                    views.help(ui);
                });
            });
        model.show_help &= open;
    }
    actions
}

/// The index (of [`Layout::views`]) of the view under the point `p` (points), if any.
pub fn view_at(layout: &Layout, p: Pos2, ppp: f32) -> Option<usize> {
    layout
        .views()
        .iter()
        .position(|r| r.w >= 2.0 && r.contains(p.x * ppp, p.y * ppp))
}

fn keyboard(
    ctx: &egui::Context,
    model: &mut UiModel,
    layout: &Layout,
    actions: &mut Vec<UiAction>,
) {
    if ctx.egui_wants_keyboard_input() {
        return;
    }
    // The tour: → / PageDown on, ← / PageUp back (what presentation clickers send).
    let by = ctx.input(|i| {
        let on = i.key_pressed(egui::Key::ArrowRight) || i.key_pressed(egui::Key::PageDown);
        let back = i.key_pressed(egui::Key::ArrowLeft) || i.key_pressed(egui::Key::PageUp);
        isize::from(on) - isize::from(back)
    });
    if by != 0 {
        actions.extend(crate::app::tour::go(model, by));
    }
    ctx.input(|i| {
        if i.key_pressed(egui::Key::Space) {
            actions.push(UiAction::Command(Command::TogglePlay));
        }
        if i.key_pressed(egui::Key::R) {
            actions.push(UiAction::Command(Command::Reset));
        }
        if i.key_pressed(egui::Key::S) {
            actions.push(UiAction::Screenshot);
        }
        if i.key_pressed(egui::Key::H) || i.key_pressed(egui::Key::F1) {
            model.show_help = !model.show_help;
        }
        if i.key_pressed(egui::Key::F11) {
            actions.push(UiAction::ToggleFullscreen);
        }
        if i.key_pressed(egui::Key::Escape) {
            model.maximized = None;
        }
        if i.key_pressed(egui::Key::M) {
            // The view under the pointer (or back from the maximized one).
            let ppp = i.pixels_per_point();
            model.maximized = match (model.maximized, i.pointer.hover_pos()) {
                (Some(_), _) => None,
                (None, Some(p)) => view_at(layout, p, ppp),
                (None, None) => None,
            };
        }
    });
}

fn controls(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    ui.heading("orbitscope");
    ui.label("Orbital stability of hybrid cycles");
    ui.separator();

    egui::ComboBox::from_label("scenario")
        .selected_text(model.scenario.name())
        // Every entry in view at once (egui's default height scrolls after about eight).
        .height(40.0 * crate::registry::scenarios().count() as f32)
        .show_ui(ui, |ui| {
            for s in crate::registry::scenarios() {
                if ui
                    .selectable_value(&mut model.scenario, s, s.name())
                    .changed()
                {
                    // A basin belongs to the system it was computed for.
                    model.scene.picture = None;
                    actions.push(UiAction::Command(Command::SetScenario(s)));
                }
            }
        });

    ui.horizontal(|ui| {
        let field = ui.add(
            egui::TextEdit::singleline(&mut model.scenario_path)
                .hint_text("scenario file or name")
                .desired_width(170.0),
        );
        let enter = field.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if (ui.button("open").clicked() || enter) && !model.scenario_path.trim().is_empty() {
            actions.push(UiAction::OpenScenario(
                model.scenario_path.trim().to_string(),
            ));
        }
    });
    let views = views_of(model.scenario);
    views.settings(Panel {
        ui,
        model,
        snap,
        actions,
    });
    playback(ui, model, snap, actions);
    views.controls(Panel {
        ui,
        model,
        snap,
        actions,
    });
    layers(ui, model, snap, actions);
    presenting(ui, model, actions);
    ui.separator();
    ui.horizontal(|ui| {
        if ui.button("screenshot (S)").clicked() {
            actions.push(UiAction::Screenshot);
        }
        if ui.button("export CSV").clicked() {
            actions.push(UiAction::ExportCsv);
        }
        if ui.button("help (H)").clicked() {
            model.show_help = !model.show_help;
        }
    });
    // On a row of their own: the panel is 300 px wide.
    ui.horizontal(|ui| {
        if ui
            .button(SVG_LABEL)
            .on_hover_text("write the 2-D views (phase portrait, multipliers, bottom right) as vector figures, orbitscope-N-VIEW.svg in the working directory")
            .clicked()
        {
            actions.push(UiAction::SaveSvg);
        }
        let label = match model.recording_s {
            Some(t) => format!("{STOP_RECORD_LABEL} ({t:.1} s)"),
            None => RECORD_LABEL.to_string(),
        };
        if ui
            .button(label)
            .on_hover_text(format!("record the window as it runs — what you do included — as an animated GIF (orbitscope-rec-N.gif in the working directory, {} frames/s, at most {} s); click again to stop", crate::app::record::LIVE_FPS, crate::app::record::LIVE_MAX_S))
            .clicked()
        {
            actions.push(UiAction::Record);
        }
    });
    if model.tour.is_none()
        && ui
            .button(TOUR_LABEL)
            .on_hover_text("the lecture's argument step by step: → / PageDown next, ← / PageUp back (orbitscope tour)")
            .clicked()
    {
        match crate::app::tour::load(None) {
            Ok(t) => {
                let state = crate::app::tour::TourState {
                    tour: std::sync::Arc::new(t),
                    index: 0,
                };
                actions.extend(crate::app::tour::start(state, model));
            }
            Err(e) => model.notice = Some(Status::error(format!("{e:#}"))),
        }
    }
    if model.worker_gone && ui.button("restart simulation worker").clicked() {
        actions.push(UiAction::RestartWorker);
    }

    ui.separator();
    views_of(snap.map_or(model.scenario, |s| s.scenario)).numbers(ui, model, snap);
}

fn playback(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    let views = views_of(model.scenario);
    ui.separator();
    ui.label(RichText::new("Playback").strong());
    ui.horizontal(|ui| {
        let playing = snap.is_some_and(|s| s.playing);
        if ui.button(if playing { "pause" } else { "play" }).clicked() {
            actions.push(UiAction::Command(Command::TogglePlay));
        }
        if ui.button("step").on_hover_text(views.step_help()).clicked() {
            actions.push(UiAction::Command(Command::StepOnce));
        }
        if ui.button("reset").clicked() {
            actions.push(UiAction::Command(Command::Reset));
        }
    });
    if ui
        .add(
            egui::Slider::new(&mut model.speed, 0.05..=4.0)
                .logarithmic(true)
                .text("speed ×"),
        )
        .changed()
    {
        actions.push(UiAction::Command(Command::SetSpeed(model.speed)));
    }
    if let Some(s) = snap {
        scrubber(ui, s, actions);
    }
}

/// Label of the button that starts the lecture tour.
pub const TOUR_LABEL: &str = "lecture tour";
/// Label of the tour window's "next" button.
pub const TOUR_NEXT_LABEL: &str = "next ▶";

/// The tour's caption band: the step's title, its formula large, what to say (scrolled when
/// longer than the band) and the way on. A panel of its own below the views, so that it hides
/// nothing it speaks of.
fn tour_band(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    layout: &Layout,
    frame: egui::Frame,
    actions: &mut Vec<UiAction>,
) {
    let Some(t) = &model.tour else {
        return;
    };
    let (k, n) = (t.index, t.tour.steps.len());
    let step = t.step().spec.clone();
    let mut by = 0isize;
    let mut end = false;
    egui::Panel::bottom("tour")
        .frame(frame.inner_margin(egui::Margin::symmetric(10, 6)))
        .exact_size(layout.caption.h / layout.ppp)
        .resizable(false)
        .show(ui, |ui| {
            // Clear of the panels' separator lines along its edges (the region cache takes
            // the band whole only when its meshes are clipped inside what those leave).
            let clip = ui.clip_rect().shrink(2.0);
            ui.shrink_clip_rect(clip);
            ui.horizontal(|ui| {
                ui.label(RichText::new(&step.title).strong().size(20.0));
                ui.with_layout(egui::Layout::right_to_left(egui::Align::Center), |ui| {
                    if ui.button("end tour").clicked() {
                        end = true;
                    }
                    if ui
                        .add_enabled(k + 1 < n, egui::Button::new(TOUR_NEXT_LABEL))
                        .clicked()
                    {
                        by = 1;
                    }
                    if ui.add_enabled(k > 0, egui::Button::new("◀ back")).clicked() {
                        by = -1;
                    }
                    ui.label(format!("Tour {}/{n} (→ / PageDown, ← / PageUp)", k + 1));
                });
            });
            if !step.formula.is_empty() {
                ui.label(
                    RichText::new(&step.formula)
                        .size(22.0)
                        .color(ui.visuals().strong_text_color()),
                );
            }
            egui::ScrollArea::vertical()
                .id_salt(("tour caption", k))
                .show(ui, |ui| {
                    ui.label(&step.caption);
                });
        });
    if by != 0 {
        actions.extend(crate::app::tour::go(model, by));
    }
    if end {
        model.tour = None;
    }
}

/// The five views' places, as the help names them (in [`Layout::views`] order).
pub const VIEW_PLACES: [&str; 5] = [
    "Top left",
    "Bottom left",
    "Top right",
    "Bottom middle",
    "Bottom right",
];

/// Label of the button that writes the 2-D views as SVG (the window tests find it by this).
pub const SVG_LABEL: &str = "views as SVG";

/// Label of the button that records the window as a GIF.
pub const RECORD_LABEL: &str = "record GIF";
/// The record button's label while recording (followed by the length so far).
pub const STOP_RECORD_LABEL: &str = "stop";

/// Label of the time scrubber's slider (the window tests find it by this).
pub const SCRUB_LABEL: &str = "t (s), last steps";
/// Label of the button back to the last jump's x(T−).
pub const BEFORE_JUMP_LABEL: &str = "◀ x(T−)";
/// Label of the button on past the next jump, to its x(0+).
pub const AFTER_JUMP_LABEL: &str = "x(0+) ▶";

/// The time scrubber over the recorded last few events: drag to any instant (the motion is
/// integrated there from the checkpoint before it), or step to an event's x(T−) or x(0+)
/// exactly. Play goes on from the instant shown.
fn scrubber(ui: &mut egui::Ui, snap: &Snapshot, actions: &mut Vec<UiAction>) {
    let Some(tl) = snap.timeline.as_ref().filter(|t| t.end_s > t.start_s) else {
        // Nothing recorded yet (just reset): the same rows, disabled, so that the panel below
        // does not jump at every reset.
        let (mut t, t0) = (snap.t_s, snap.t_s);
        ui.add_enabled(
            false,
            egui::Slider::new(&mut t, t0..=t0 + 1.0)
                .text(SCRUB_LABEL)
                .fixed_decimals(3),
        );
        ui.horizontal(|ui| {
            ui.add_enabled(false, egui::Button::new(BEFORE_JUMP_LABEL));
            ui.add_enabled(false, egui::Button::new(AFTER_JUMP_LABEL));
        });
        return;
    };
    let t_now = snap.t_s;
    let mut t = t_now.clamp(tl.start_s, tl.end_s);
    let r = ui
        .add(
            egui::Slider::new(&mut t, tl.start_s..=tl.end_s)
                .text(SCRUB_LABEL)
                .fixed_decimals(3),
        )
        .on_hover_text(
            "drag back to any instant of the last few events: the views show the motion there (integrated from the checkpoint before it); play goes on from there",
        );
    // (A slider also reports a change when it only rounds or clamps the value it shows: only
    // what the user did seeks.)
    let touched = r.dragged() || r.clicked() || r.has_focus();
    if r.changed() && touched && (t - t_now).abs() > 1e-9 {
        actions.push(UiAction::Command(Command::Seek { t_s: t }));
    }
    ui.horizontal(|ui| {
        let back = tl.previous_event(t_now);
        if ui
            .add_enabled(back.is_some(), egui::Button::new(BEFORE_JUMP_LABEL))
            .on_hover_text("back to the last jump, stopped just before it: x(T−) exactly")
            .clicked()
            && let Some(e) = back
        {
            actions.push(UiAction::Command(Command::SeekEvent {
                t_s: e,
                after: false,
            }));
        }
        let next = tl.next_event(t_now);
        if ui
            .add_enabled(next.is_some(), egui::Button::new(AFTER_JUMP_LABEL))
            .on_hover_text("on past the next recorded jump, stopped just after it: x(0+) exactly")
            .clicked()
            && let Some(e) = next
        {
            actions.push(UiAction::Command(Command::SeekEvent {
                t_s: e,
                after: true,
            }));
        }
        if t_now < tl.end_s - 1e-6
            && ui
                .button("latest")
                .on_hover_text("to the latest recorded instant")
                .clicked()
        {
            actions.push(UiAction::Command(Command::Seek { t_s: tl.end_s }));
        }
    });
}

fn layers(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    let views = views_of(model.scenario);
    if views.axes(model, snap).is_none() {
        return;
    }
    ui.separator();
    ui.label(RichText::new("Layers").strong());
    let l = &mut model.scene.layers;
    ui.checkbox(&mut l.cycle, "cycle");
    ui.checkbox(&mut l.history, "live trajectory");
    ui.checkbox(&mut l.sections, "tangent planes of Γ±");
    ui.checkbox(&mut l.moving_section, "moving section S(τ)");
    ui.checkbox(&mut l.legends, "legends")
        .on_hover_text("the views' legends (each in the corner where it hides the least)");
    views.layer_switches(Panel {
        ui,
        model,
        snap,
        actions,
    });

    ui.label(RichText::new("3-D view axes").strong());
    let Some((labels, axes)) = views.axes(model, snap) else {
        return;
    };
    ui.horizontal(|ui| {
        for (k, name) in ["x", "y", "z"].into_iter().enumerate() {
            let current = labels.get(axes[k]).copied().unwrap_or("?");
            egui::ComboBox::from_id_salt(("axis", k))
                .width(52.0)
                .selected_text(format!("{name}: {current}"))
                .show_ui(ui, |ui| {
                    for (j, lab) in labels.iter().enumerate() {
                        ui.selectable_value(&mut axes[k], j, *lab);
                    }
                })
                .response
                .accessible_name(format!("3-D view {name} axis"));
        }
    });
    if ui.button("reset camera").clicked() {
        model.scene.camera = OrbitCamera::default();
    }
}

fn view_overlays(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    layout: &Layout,
    ppp: f32,
    actions: &mut Vec<UiAction>,
    draw: &mut DrawList,
) {
    let painter = ui.painter().clone();
    let titles = std::cell::RefCell::new(Vec::new());
    let title = |r: &RectPx, text: String| {
        // A hidden view (another one maximized) has no title.
        if r.w < 2.0 || r.h < 2.0 {
            return;
        }
        let rect = to_rect(r, ppp);
        titles.borrow_mut().push((*r, text.clone()));
        paint_title(&painter, rect, text);
    };
    // The views drawn are the snapshot's system's (the menu may be a frame ahead).
    let views = views_of(snap.map_or(model.scenario, |s| s.scenario));
    match snap.filter(|s| s.preparing) {
        // Still planning: every view a card that says so (the scene leaves them empty).
        Some(s) => {
            for r in layout.views() {
                title(&r, "planning…".into());
                planning_card(&painter, to_rect(&r, ppp), &s.status.text);
            }
        }
        None => views.overlays(
            Panel {
                ui,
                model,
                snap,
                actions,
            },
            layout,
            ppp,
            &title,
        ),
    }
    draw.titles = titles.into_inner();
    // The mouse on the 2-D views as the last frame drew them: scroll zooms about the pointer,
    // a drag pans, a right click goes back to the view's own box.
    pan_zoom(ui, model, layout, draw, ppp);
    // The scene after every control of this pass has acted (the panels on the left, the
    // views' own clicks and camera drags), then its axes' text over it.
    build_scene(snap, &model.scene, layout, draw);
    let fill = if model.render_profile.flat_look() {
        crate::figure::axes::LegendFill::Opaque
    } else {
        crate::figure::axes::LegendFill::SeeThrough
    };
    draw.legends = crate::figure::axes::paint(
        &painter,
        draw,
        ppp,
        model.scene.layers.legends.then_some(fill),
    )
    .into_iter()
    .map(|r| to_px(r, ppp))
    .collect();
}

/// The tour's progress line (in the status bar) while the systems it prepared are still
/// planning: "planning the tour: 5 of 8 systems ready…" (none once every one is).
pub fn preparing_line(snap: &Snapshot) -> Option<String> {
    let [ready, total] = snap.prepared?;
    (ready < total).then(|| format!("planning the tour: {ready} of {total} systems ready…"))
}

/// egui's visuals: dark or light, and flat in the software profile.
fn set_look(ctx: &egui::Context, dark: bool, flat: bool) {
    let mut v = if dark {
        egui::Visuals::dark()
    } else {
        egui::Visuals::light()
    };
    if flat {
        // No drop shadows under windows and popups: on a software rasterizer a window's
        // blurred shadow cost more than the window (the linearization window's frame 62 →
        // 36 ms, the tour caption's 46 → 30 ms on lavapipe; `cargo bench --bench render --
        // frame_part`); the window keeps its border.
        v.window_shadow = egui::Shadow::NONE;
        v.popup_shadow = egui::Shadow::NONE;
        // Square windows: the region cache keeps a window's inside from frame to frame and
        // draws only the frame around it over the moving views; a rounded frame is a fan of
        // long slivers across the whole window, each of them set up again in every piece of
        // the ring around the kept inside (the linearization window's and the tour caption's
        // frames: 8 M of the everything-on frame's instructions on lavapipe with the corners
        // rounded).
        v.window_corner_radius = egui::CornerRadius::ZERO;
    }
    if ctx.global_style().visuals != v {
        ctx.set_visuals(v);
    }
}

/// The presenter's controls: the light theme, the UI scale (Ctrl +/− too), full screen and
/// how to maximize a view.
fn presenting(ui: &mut egui::Ui, model: &mut UiModel, actions: &mut Vec<UiAction>) {
    ui.separator();
    ui.label(RichText::new("Presenting").strong());
    ui.checkbox(&mut model.presenter, "presenter theme")
        .on_hover_text("light panels for a projector, lines 1.6 × as thick");
    render_profile_choice(ui, model, actions);
    ui.horizontal(|ui| {
        let zoom = ui.ctx().zoom_factor();
        if ui
            .button("A−")
            .on_hover_text("smaller text and panels (Ctrl −)")
            .clicked()
        {
            ui.ctx().set_zoom_factor((zoom / 1.1).max(0.5));
        }
        ui.label(format!("{:.0} %", 100.0 * zoom));
        if ui
            .button("A+")
            .on_hover_text("larger text and panels (Ctrl +)")
            .clicked()
        {
            ui.ctx().set_zoom_factor((zoom * 1.1).min(3.0));
        }
        if ui.button("full screen (F11)").clicked() {
            actions.push(UiAction::ToggleFullscreen);
        }
    });
    let hint = match model.maximized {
        Some(_) => "Esc, M or a double click: all views",
        None => "double click a view (or M over it): maximize",
    };
    ui.label(RichText::new(hint).small());
    ui.horizontal(|ui| {
        let zoomed = model.scene.zoom.iter().any(Option::is_some);
        if ui
            .add_enabled(zoomed, egui::Button::new("reset views"))
            .on_hover_text("every 2-D view back to its own range (right click: one view)")
            .clicked()
        {
            model.scene.zoom = [None; 5];
        }
        ui.label(RichText::new("2-D views: scroll zooms, drag pans").small());
    });
}

/// The renderer's profile: the adapter's (automatic), standard or software.
fn render_profile_choice(ui: &mut egui::Ui, model: &mut UiModel, actions: &mut Vec<UiAction>) {
    use crate::render::RenderProfile;
    let words = |c: Option<RenderProfile>| match c {
        None => format!("automatic ({})", model.adapter_profile.name()),
        Some(p) => p.name().to_string(),
    };
    let mut choice = model.render_profile_choice;
    egui::ComboBox::from_label("renderer")
        .selected_text(words(choice))
        .show_ui(ui, |ui| {
            for c in [
                None,
                Some(RenderProfile::Standard),
                Some(RenderProfile::Software),
            ] {
                ui.selectable_value(&mut choice, c, words(c));
            }
        })
        .response
        .accessible_name("renderer")
        .on_hover_text(
            "standard: egui-wgpu's renderer and egui's look, for a GPU; software: the region cache and a flat look, for a CPU rasterizer; automatic: by the adapter",
        );
    if choice != model.render_profile_choice {
        model.render_profile_choice = choice;
        actions.push(UiAction::SetRenderProfile(choice));
    }
}

/// Scroll, drag and right click on the 2-D view under the pointer (see [`view_overlays`]).
fn pan_zoom(ui: &egui::Ui, model: &mut UiModel, layout: &Layout, draw: &DrawList, ppp: f32) {
    use crate::render::axes::{axes_key, px_to_data};
    use crate::render::scene::ViewZoom;
    let (hover, origin, scroll, delta, dragging, right) = ui.input(|i| {
        (
            i.pointer.hover_pos(),
            i.pointer.press_origin(),
            i.smooth_scroll_delta.y,
            i.pointer.delta(),
            i.pointer.primary_down() && i.pointer.is_decidedly_dragging(),
            i.pointer.secondary_clicked(),
        )
    });
    let Some(p) = hover else {
        return;
    };
    let (px, py) = (p.x * ppp, p.y * ppp);
    for (k, r) in layout.views().iter().enumerate() {
        let Some(v) = draw
            .viewports
            .iter()
            .find(|v| v.frame == Some(*r) && v.rect.contains(px, py))
        else {
            continue;
        };
        let Some(a) = v.axes.as_deref() else {
            return;
        };
        if right {
            model.scene.zoom[k] = None;
            return;
        }
        let ([x0, x1], [y0, y1]) = (a.x.range, a.y.range);
        let mut b = [x0, x1, y0, y1];
        if scroll != 0.0
            && let Some((cx, cy)) = px_to_data(v, px, py)
        {
            let s = (-0.002 * scroll as f64).exp();
            b = [
                cx + (x0 - cx) * s,
                cx + (x1 - cx) * s,
                cy + (y0 - cy) * s,
                cy + (y1 - cy) * s,
            ];
        }
        let started_here = origin.is_some_and(|o| v.rect.contains(o.x * ppp, o.y * ppp));
        if dragging && started_here && delta != Vec2::ZERO {
            let dx = -(delta.x * ppp / v.rect.w) as f64 * (x1 - x0);
            let dy = (delta.y * ppp / v.rect.h) as f64 * (y1 - y0);
            b = [b[0] + dx, b[1] + dx, b[2] + dy, b[3] + dy];
        }
        let span_ok = |lo: f64, hi: f64| hi - lo > 1e-9 && (hi - lo) < 1e9 && lo.is_finite();
        if b != [x0, x1, y0, y1] && span_ok(b[0], b[1]) && span_ok(b[2], b[3]) {
            model.scene.zoom[k] = Some(ViewZoom {
                key: axes_key(a),
                b: b.map(|c| c as f32),
            });
        }
        return;
    }
}

/// Colour of the views' titles.
const TITLE_COLOR: Color32 = Color32::from_rgb(40, 40, 40);

/// A view's title at its top left, whole: in 13 pt, or smaller down to 9 pt where it would be
/// wider than the view, and wrapped onto a second line only where even that is too wide.
/// A view's card while its system plans: what it is doing, in the middle of the view.
fn planning_card(painter: &egui::Painter, rect: Rect, what: &str) {
    if rect.width() < 2.0 || rect.height() < 2.0 {
        return;
    }
    let galley = painter.layout(
        what.to_string(),
        FontId::proportional(16.0),
        TITLE_COLOR,
        (rect.width() - 24.0).max(40.0),
    );
    let at = rect.center() - galley.size() / 2.0;
    painter.galley(at, galley, TITLE_COLOR);
}

fn paint_title(painter: &egui::Painter, rect: Rect, text: String) {
    let room = (rect.width() - 12.0).max(10.0);
    let mut size = 13.0;
    let mut galley = painter.layout_no_wrap(text.clone(), FontId::proportional(size), TITLE_COLOR);
    while galley.size().x > room && size > 9.0 {
        size -= 1.0;
        galley = painter.layout_no_wrap(text.clone(), FontId::proportional(size), TITLE_COLOR);
    }
    if galley.size().x > room {
        galley = painter.layout(text, FontId::proportional(size), TITLE_COLOR, room);
    }
    painter.galley(rect.left_top() + Vec2::new(6.0, 4.0), galley, TITLE_COLOR);
}
