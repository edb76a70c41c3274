//! The egui panels: controls on the left, the status bar, view titles and the numbers panel.
//!
//! [`draw_ui`] is a pure function of the UI model and the latest snapshot; it returns the
//! actions the user asked for, so the window, the offscreen capture and the UI tests all run
//! the same code.

use egui::{Align2, Color32, FontId, Pos2, Rect, RichText, Sense, Vec2};

use crate::analysis::propeller_control::{StickLqrWeights, StickPerturbation};
use crate::live::Axis;
use crate::live::{Command, Scenario, Snapshot, Status, StatusLevel};
use crate::render::draw::RectPx;
use crate::render::scene::{
    Layout, OrbitCamera, SIDE_PANEL_PT, STATE_LABELS, STATUS_BAR_PT, SceneOptions, diagram_slope_at,
};
use crate::render::stick_scene::STICK_LABELS;
use crate::systems::compass::{CompassFrame, DESCRIPTOR as COMPASS};
use crate::systems::devil_stick::{DESCRIPTOR as STICK, StickFrame};
use crate::systems::toy::{self, ToyFrame};

/// Range of the slope slider, degrees.
pub const SLOPE_RANGE_DEG: std::ops::RangeInclusive<f64> = 0.1..=10.0;
/// Label of the slope slider (the UI tests find it by this).
pub const SLOPE_LABEL: &str = "slope ψ (deg)";
/// Label of the devil stick's forces-view switch.
pub const STICK_FORCES_LABEL: &str = "forces along the cycle (bottom right)";
/// Label of the bifurcation-diagram switch (the UI tests find it by this).
pub const DIAGRAM_LABEL: &str = "bifurcation diagram (bottom right)";
/// What the switch asks the worker for: ψ = 0.5°..6° in 0.05° steps.
pub const DIAGRAM_REQUEST: Command = Command::ComputeDiagram {
    from_deg: 0.5,
    to_deg: 6.0,
    slopes: 111,
};

/// What the user asked for in a frame.
#[derive(Clone, Debug, PartialEq)]
pub enum UiAction {
    /// Send to the worker.
    Command(Command),
    /// Save a PNG of this frame.
    Screenshot,
    /// Save the current trajectory as CSV.
    ExportCsv,
    /// Start a fresh worker.
    RestartWorker,
    /// Load a scenario (built-in name or TOML file) and restart the session with it.
    OpenScenario(String),
}

/// State of the UI (what is not in the simulation).
#[derive(Clone, Debug, PartialEq)]
pub struct UiModel {
    /// Scenario chosen in the menu.
    pub scenario: Scenario,
    /// Slope slider, degrees.
    pub slope_deg: f64,
    /// Perturbation of x*(0+) applied at reset, and the kick.
    pub perturbation: [f64; 4],
    /// Speed factor.
    pub speed: f64,
    /// Scene options (layers, camera, 3-D axes).
    pub scene: SceneOptions,
    /// Help overlay shown.
    pub show_help: bool,
    /// A message of the UI itself (screenshot saved, worker gone), shown instead of the
    /// worker's status until the next worker message.
    pub notice: Option<Status>,
    /// The worker has stopped.
    pub worker_gone: bool,
    /// Show wall-clock timings (off in offscreen captures, which are deterministic).
    pub show_timings: bool,
    /// Scenario file (or built-in name) typed in the "open" field.
    pub scenario_path: String,
    /// LQR weights diag(Q) of the actuated scenario.
    pub gains_q: [f64; 3],
    /// LQR weight R.
    pub gains_r: f64,
    /// Devil stick: perturbation (δr, δθ, δṙ, δθ̇, δφ̇) of x*(0) applied at reset, and the kick.
    pub stick_perturbation: [f64; 5],
    /// Devil stick: diag(Q) on x⊥ = [I, y1, y2, ẏ1, ẏ2].
    pub stick_q: [f64; 5],
    /// Devil stick: diag(R) on v = (ÿ1, ÿ2).
    pub stick_r: [f64; 2],
}

impl UiModel {
    /// The model for a session at `slope_rad`.
    pub fn new(scenario: Scenario, slope_rad: f64, speed: f64) -> Self {
        Self {
            scenario,
            slope_deg: slope_rad.to_degrees(),
            perturbation: [0.0; 4],
            speed,
            scene: SceneOptions::default(),
            show_help: false,
            notice: None,
            worker_gone: false,
            show_timings: true,
            scenario_path: String::new(),
            gains_q: crate::analysis::compass_lqr::LqrWeights::default().q,
            gains_r: crate::analysis::compass_lqr::LqrWeights::default().r,
            stick_perturbation: [0.0; 5],
            stick_q: StickLqrWeights::default().q,
            stick_r: StickLqrWeights::default().r,
        }
    }
}

impl UiModel {
    /// The model showing a session's configuration: scenario, slope, speed, gains and
    /// perturbations (so the panels show what a scenario file set).
    pub fn from_config(config: &crate::live::SessionConfig) -> Self {
        let mut m = Self::new(config.scenario, config.params.slope_rad, config.speed);
        m.gains_q = config.lqr_weights.q;
        m.gains_r = config.lqr_weights.r;
        m.stick_q = config.stick.weights.q;
        m.stick_r = config.stick.weights.r;
        m.perturbation = config.perturbation;
        m.stick_perturbation = config.stick_perturbation;
        m
    }
}

/// Colour of warnings in the panels.
const WARN_COLOR: Color32 = Color32::from_rgb(240, 190, 60);

fn status_color(level: StatusLevel) -> Color32 {
    match level {
        StatusLevel::Info => Color32::from_rgb(200, 210, 220),
        StatusLevel::Warning => WARN_COLOR,
        StatusLevel::Error => Color32::from_rgb(255, 110, 100),
    }
}

fn to_rect(r: &RectPx, ppp: f32) -> Rect {
    Rect::from_min_size(
        Pos2::new(r.x / ppp, r.y / ppp),
        Vec2::new(r.w / ppp, r.h / ppp),
    )
}

/// Draws the whole UI and returns the actions of this frame.
pub fn draw_ui(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    layout: &Layout,
) -> Vec<UiAction> {
    let mut actions = Vec::new();
    let ctx = ui.ctx().clone();
    let ppp = ctx.pixels_per_point();
    keyboard(&ctx, model, &mut actions);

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
                ui.label(RichText::new(&status.text).color(status_color(status.level)));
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

    egui::CentralPanel::no_frame().show(ui, |ui| {
        view_overlays(ui, model, snap, layout, ppp, &mut actions);
    });

    if model.show_help {
        let mut open = true;
        egui::Window::new("Help")
            .open(&mut open)
            .collapsible(false)
            .anchor(Align2::CENTER_CENTER, Vec2::ZERO)
            .show(&ctx, |ui| {
                let stick = model.scenario == Scenario::DevilStick;
                ui.label("space: play / pause");
                ui.label(if stick {
                    "R: reset to the cycle's start x*(0) (plus the perturbation)"
                } else {
                    "R: reset to the gait (plus the perturbation)"
                });
                ui.label("S: screenshot (PNG in the working directory)");
                ui.label("H or F1: this help");
                ui.label("drag the 3-D view to orbit, scroll to zoom");
                ui.separator();
                if model.scenario == Scenario::Toy {
                    ui.label("Toy: θ̈ + θ = 0 on θ > 0; at θ = 0 (moving down) the reset θ̇+ = θ̇− sin θ̇−. Top left: the (θ, θ̇) plane, the cycles' half circles θ² + θ̇² = v*² (blue the chosen one, grey the others), the live motion green, the resets dashed along θ = 0.");
                    ui.label("Bottom left: the return map on Γ+, P(v) = v sin v (blue), touching the diagonal (grey) at the cycles v* = 2πn + π/2 (red dots); the live iterates as a cobweb (green). Top right: v_k − v* after each reset (green dots) against the second-order prediction e_(k+1) = e_k + ½P″(v*) e_k² (red dashed). Multipliers: P′(v*) = 1 for every cycle — the linearization cannot decide; the second order does: semi-stable, attracting from above only. Bottom right: θ(t) blue, θ̇(t) pink.");
                    ui.label("Panel: n picks the cycle; 'start above' / 'start below' restart 0.05 rad/s from it and play. Below, the iterates drift away and leave θ ≥ 0 once sin v < 0 (the toy is defined on θ ≥ 0 only).");
                } else if stick {
                    ui.label("Stick: purple centre stick, brown hand stick (end-on, drawn at least 15 mm), yellow contact point; red arrow = normal force Fn, blue = tangential Ft (4 cm per N); grey ghost = the cycle's pose at the same φ; blue path = the cycle's centre of mass, pink = its hand-stick centre, green = the live one; grey circle = the hand's reach.");
                    ui.label("Phase portrait: (φ, φ̇) blue and (θ, dθ) pink for the cycle, green live; grey: level sets I = c of the reduced dynamics; red/orange lines: γ+ (φ = 0) and γ− (φ = 2π); dashed: contact resets.");
                    ui.label("3-D view: red plane = Γ+ (φ = 0) at x*(0), orange = Γ− (φ = 2π) at x*(T), green = moving orthogonal section at the cycle point of the current φ.");
                    ui.label("Multipliers: blue = open loop (PFL, v = 0), red = closed loop (transverse LQR). Bottom right: log10 |x⊥| of the transverse state x⊥ = [I, y1, y2, ẏ1, ẏ2] (green) against the closed-loop prediction ρ^(t/T) (dashed red); dashed grey: contact resets.");
                } else {
                    ui.label("Phase portrait: (q1, q̇1) blue and (q2, q̇2) pink for the cycle, green for the live walker; dashed grey: impacts.");
                    ui.label("3-D view: red plane = tangent plane of Γ+ at x*(0+), orange = Γ− at x*(Te−), green = moving orthogonal section S(τ) at the cursor; red arrow = normal m+, blue arrow = f*(0).");
                    ui.label("compass-lqr: bottom right = log10 of the distance to the gait after each impact (green) against the closed-loop prediction (dashed red), hip torque on top (orange); multipliers: passive gait blue, LQR red.");
                    ui.label("Bifurcation diagram (layer switch): inter-leg angle q1 − q2 after each impact against ψ; blue period 1, green 2, orange 4, purple 8, solid stable, dashed unstable; grey: walks after a transient; red ticks: period doublings; black line and green squares: the walker now. Click in it to walk at that slope.");
                }
            });
        model.show_help &= open;
    }
    actions
}

fn keyboard(ctx: &egui::Context, model: &mut UiModel, actions: &mut Vec<UiAction>) {
    if ctx.egui_wants_keyboard_input() {
        return;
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
        .show_ui(ui, |ui| {
            for s in Scenario::ALL {
                if ui
                    .selectable_value(&mut model.scenario, s, s.name())
                    .changed()
                {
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
    let stick = model.scenario == Scenario::DevilStick;
    let toy = model.scenario == Scenario::Toy;
    if !stick && !toy {
        slope_slider(ui, model, snap, actions);
    }
    playback(ui, model, snap, actions);
    if stick {
        stick_controls(
            ui,
            model,
            snap.and_then(|s| s.frame::<StickFrame>()),
            actions,
        );
    } else if toy {
        toy::panel::controls(ui, snap.and_then(|s| s.frame::<ToyFrame>()), actions);
    } else {
        compass_controls(ui, model, snap, actions);
    }
    if !toy {
        layers(ui, model, snap, actions);
    }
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
    if model.worker_gone && ui.button("restart simulation worker").clicked() {
        actions.push(UiAction::RestartWorker);
    }

    ui.separator();
    match snap.and_then(|s| s.frame::<StickFrame>()) {
        Some(f) => stick_numbers(ui, snap, f, model.show_timings),
        None => match snap.and_then(|s| s.frame::<ToyFrame>().map(|f| (s.t_s, f))) {
            Some((t_s, f)) => toy::panel::numbers(ui, t_s, f),
            None => numbers(ui, snap, model.show_timings),
        },
    }
}

fn slope_slider(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    let slope = ui.add(
        egui::Slider::new(&mut model.slope_deg, SLOPE_RANGE_DEG)
            .text(SLOPE_LABEL)
            .custom_formatter(|v, _| format!("{v:.3}")),
    );
    // A slope that was refused (no gait there): the slider follows the slope that was kept.
    if let Some(s) = snap
        && !slope.dragged()
        && !slope.changed()
        && s.status.text.contains("kept the gait")
        && let Some(w) = walker(snap)
    {
        model.slope_deg = w.params.slope_rad.to_degrees();
    }
    if slope.changed() {
        actions.push(UiAction::Command(Command::SetSlope {
            slope_rad: model.slope_deg.to_radians(),
        }));
    }
}

fn playback(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    let stick = model.scenario == Scenario::DevilStick;
    ui.separator();
    ui.label(RichText::new("Playback").strong());
    ui.horizontal(|ui| {
        let playing = snap.is_some_and(|s| s.playing);
        if ui.button(if playing { "pause" } else { "play" }).clicked() {
            actions.push(UiAction::Command(Command::TogglePlay));
        }
        if ui
            .button("step")
            .on_hover_text(if stick || model.scenario == Scenario::Toy {
                "advance to the next reset, stop just before it; again: apply it"
            } else {
                "advance to the next impact, stop just before it; again: apply it"
            })
            .clicked()
        {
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
}

fn compass_controls(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    ui.separator();
    ui.label(RichText::new("Perturbation of x*(0+)").strong());
    let changed = axis_grid(
        ui,
        "perturbation",
        COMPASS.perturbation,
        &mut model.perturbation,
    );
    if changed {
        actions.push(UiAction::Command(Command::SetPerturbation {
            dx: model.perturbation.to_vec(),
        }));
    }
    ui.horizontal(|ui| {
        if ui
            .button("kick")
            .on_hover_text("add the perturbation to the current state now")
            .clicked()
        {
            actions.push(UiAction::Command(Command::Kick {
                dx: model.perturbation.to_vec(),
            }));
        }
        if ui.button("zero").clicked() {
            model.perturbation = [0.0; 4];
            actions.push(UiAction::Command(Command::SetPerturbation {
                dx: vec![0.0; 4],
            }));
        }
    });

    if model.scenario == Scenario::ActuatedCompass {
        ui.separator();
        ui.label(RichText::new("Hip-torque controller (transverse LQR)").strong());
        let on = walker(snap).and_then(|s| s.controller).is_none_or(|c| c.on);
        let mut want = on;
        if ui.checkbox(&mut want, "controller on").changed() {
            actions.push(UiAction::Command(Command::SetController(want)));
        }
        let changed = weight_sliders(ui, COMPASS.q, &mut model.gains_q)
            | weight_sliders(ui, COMPASS.r, std::slice::from_mut(&mut model.gains_r));
        if changed {
            actions.push(UiAction::Command(Command::SetGains {
                q: model.gains_q.to_vec(),
                r: vec![model.gains_r],
            }));
        }
    }
}

/// The devil stick's perturbation, kick and controller panel.
fn stick_controls(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    frame: Option<&StickFrame>,
    actions: &mut Vec<UiAction>,
) {
    ui.separator();
    ui.label(RichText::new("Perturbation of x*(0) on φ = 0").strong());
    let changed = axis_grid(
        ui,
        "stick perturbation",
        STICK.perturbation,
        &mut model.stick_perturbation,
    );
    let set = |model: &mut UiModel, dx: [f64; 5], actions: &mut Vec<UiAction>| {
        model.stick_perturbation = dx;
        actions.push(UiAction::Command(Command::SetPerturbation {
            dx: dx.to_vec(),
        }));
    };
    if changed {
        set(model, model.stick_perturbation, actions);
    }
    ui.horizontal(|ui| {
        if ui
            .button("kick")
            .on_hover_text("add the perturbation to the current state now")
            .clicked()
        {
            actions.push(UiAction::Command(Command::Kick {
                dx: model.stick_perturbation.to_vec(),
            }));
        }
        if ui
            .button("default")
            .on_hover_text("the documented default perturbation (position and velocity)")
            .clicked()
        {
            let d = StickPerturbation::DEFAULT;
            set(
                model,
                [d.r_m, d.theta_rad, d.dr_m_s, d.dtheta_rad_s, d.dphi_rad_s],
                actions,
            );
        }
        if ui.button("zero").clicked() {
            set(model, [0.0; 5], actions);
        }
    });

    ui.separator();
    ui.label(RichText::new("Hand controller (hybrid transverse LQR)").strong());
    let on = frame.is_none_or(|f| f.controller_on);
    let mut want = on;
    if ui
        .checkbox(&mut want, "controller on")
        .on_hover_text("off: the hand replays the nominal forces u*(t)")
        .changed()
    {
        actions.push(UiAction::Command(Command::SetController(want)));
    }
    let changed = weight_sliders(ui, STICK.q, &mut model.stick_q)
        | weight_sliders(ui, STICK.r, &mut model.stick_r);
    if changed {
        actions.push(UiAction::Command(Command::SetGains {
            q: model.stick_q.to_vec(),
            r: model.stick_r.to_vec(),
        }));
    }
}

fn layers(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    let stick = model.scenario == Scenario::DevilStick;
    ui.separator();
    ui.label(RichText::new("Layers").strong());
    let l = &mut model.scene.layers;
    ui.checkbox(&mut l.cycle, "cycle");
    ui.checkbox(&mut l.history, "live trajectory");
    ui.checkbox(&mut l.sections, "tangent planes of Γ±");
    ui.checkbox(&mut l.moving_section, "moving section S(τ)");
    if stick {
        ui.checkbox(&mut l.arrows, "hand forces, normal and field");
        ui.checkbox(&mut l.footprints, "centre-of-mass trail");
        ui.checkbox(&mut model.scene.stick_forces, STICK_FORCES_LABEL)
            .on_hover_text("the nominal Fn* and Ft* along φ with the friction cone ±μFn*, and the forces the hand applies now");
    } else {
        ui.checkbox(&mut l.arrows, "normal m+ and field f*(0)");
        ui.checkbox(&mut l.footprints, "footprints");
        let have = walker(snap).is_some_and(|s| s.diagram.is_some());
        if ui
            .checkbox(&mut model.scene.diagram, DIAGRAM_LABEL)
            .on_hover_text("the period-1 branch, the period-doubling cascade and the walks over ψ = 0.5°..6° (orbitscope sweep); click in it to walk at that slope")
            .changed()
            && model.scene.diagram
            && !have
        {
            actions.push(UiAction::Command(DIAGRAM_REQUEST));
        }
    }

    ui.label(RichText::new("3-D view axes").strong());
    let (labels, axes): (&[&str], &mut [usize; 3]) = if stick {
        (&STICK_LABELS, &mut model.scene.stick_axes)
    } else {
        (&STATE_LABELS, &mut model.scene.axes)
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

fn stick_numbers(ui: &mut egui::Ui, snap: Option<&Snapshot>, f: &StickFrame, show_timings: bool) {
    ui.label(RichText::new("Numbers").strong());
    let t = snap.map_or(0.0, |s| s.t_s);
    ui.monospace(format!("t = {t:.3} s, revolution {}", f.revolution));
    let Some(c) = &f.cycle else {
        ui.label(if f.planning {
            "planning the propeller cycle…"
        } else {
            "no propeller cycle (see the status line)"
        });
        return;
    };
    ui.monospace(format!(
        "T = {:.4} s, φ̇*(0) = {:.3} rad/s",
        c.period_s, c.spin0_rad_s
    ));
    ui.monospace(format!(
        "d0 = {:.5} m, residual {:.1e}",
        c.contact_offset_m, c.residual
    ));
    ui.monospace(format!(
        "cone margin {:.3} of {:.3} rad",
        c.min_margin_rad, c.cone_half_angle_rad
    ));
    ui.monospace(format!(
        "Fn* in [{:.2}, {:.2}] N",
        c.normal_range_n[0], c.normal_range_n[1]
    ));
    let x = f.state;
    ui.monospace(format!(
        "x = [{:.4}, {:.3}, {:.3},\n     {:.3}, {:.3}, {:.3}]",
        x[0], x[1], x[2], x[3], x[4], x[5]
    ));
    ui.monospace(format!(
        "Ft = {:+.3} N, Fn = {:+.3} N{}",
        f.force_n[0],
        f.force_n[1],
        if f.force_n != f.wanted_force_n {
            " (clipped)"
        } else {
            ""
        }
    ));
    ui.monospace(format!("|x⊥| = {:.2e}", f.transverse_norm));
    if let Some(k) = &f.controller {
        let rho = |v: &[[f64; 2]]| {
            v.iter()
                .map(|m| (m[0] * m[0] + m[1] * m[1]).sqrt())
                .fold(0.0, f64::max)
        };
        ui.monospace(format!(
            "LQR: ρ open {:.4} → closed {:.4}",
            rho(&k.open_loop_multipliers),
            k.closed_loop_radius
        ));
        let clipped = format!(
            "clipped into the cone: {:.0} % (default kick)",
            100.0 * k.saturated_fraction
        );
        match &k.saturation_warning {
            Some(w) => {
                ui.label(RichText::new(clipped).monospace().color(WARN_COLOR))
                    .on_hover_text(w);
                ui.label(
                    RichText::new("the feedback saturates: ρ is not the loop's rate")
                        .color(WARN_COLOR),
                );
            }
            None => {
                ui.monospace(clipped);
            }
        }
        ui.monospace("closed-loop multipliers:");
        for m in &k.closed_loop_multipliers {
            ui.monospace(format!(
                "  {:+.4} {:+.4}i  |λ| = {:.4}",
                m[0],
                m[1],
                (m[0] * m[0] + m[1] * m[1]).sqrt()
            ));
        }
        ui.monospace(format!(
            "Riccati periodic after {} periods",
            k.riccati_periods
        ));
        if show_timings {
            ui.monospace(format!("designed in {:.0} ms", k.design_ms));
        }
    }
}

fn numbers(ui: &mut egui::Ui, snap: Option<&Snapshot>, show_timings: bool) {
    ui.label(RichText::new("Numbers").strong());
    let Some(s) = snap else {
        ui.label("no data yet");
        return;
    };
    ui.monospace(format!("t = {:.3} s, step {}", s.t_s, s.events()));
    let Some(w) = s.frame::<CompassFrame>() else {
        return;
    };
    match &w.gait {
        Some(g) => {
            ui.monospace(format!(
                "ψ  = {:.4}° ({:.5} rad)",
                g.slope_rad.to_degrees(),
                g.slope_rad
            ));
            ui.monospace(format!("Te = {:.6} s", g.period_s));
            let x = g.fixed_point;
            ui.monospace(format!(
                "x*(0+) = [{:.4}, {:.4},\n          {:.4}, {:.4}]",
                x[0], x[1], x[2], x[3]
            ));
            ui.monospace("multipliers:");
            for m in &g.multipliers {
                let modulus = (m[0] * m[0] + m[1] * m[1]).sqrt();
                ui.monospace(format!(
                    "  {:+.5} {:+.5}i  |λ| = {:.5}",
                    m[0], m[1], modulus
                ));
            }
            let stable = g.spectral_radius < 1.0;
            ui.monospace(format!(
                "ρ = {:.5} ({})",
                g.spectral_radius,
                if stable { "stable" } else { "unstable" }
            ));
            ui.monospace(format!(
                "Newton: {} it, |P(z)−z| = {:.1e}",
                g.newton_iterations, g.newton_residual
            ));
            if show_timings {
                ui.monospace(format!("solved in {:.2} ms", g.solve_ms));
            }
        }
        None => {
            ui.label("no period-1 gait at this slope");
        }
    }
    if let Some(c) = &w.controller {
        ui.monospace(format!(
            "LQR: ρ open {:.4} → closed {:.4}",
            c.open_loop_radius, c.closed_loop_radius
        ));
        ui.monospace(format!(
            "hip torque {:+.3} N·m ({})",
            c.torque_nm,
            if c.on { "on" } else { "off" }
        ));
    }
}

fn view_overlays(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    layout: &Layout,
    ppp: f32,
    actions: &mut Vec<UiAction>,
) {
    let painter = ui.painter().clone();
    let title = |r: &RectPx, text: String| {
        let rect = to_rect(r, ppp);
        painter.text(
            rect.left_top() + Vec2::new(6.0, 4.0),
            Align2::LEFT_TOP,
            text,
            FontId::proportional(13.0),
            Color32::from_rgb(40, 40, 40),
        );
    };
    if let Some(f) = snap.and_then(|s| s.frame::<StickFrame>()) {
        stick_titles(f, model, layout, &title);
        orbit_camera(ui, model, layout, ppp);
        return;
    }
    if let Some(f) = snap.and_then(|s| s.frame::<ToyFrame>()) {
        for (rect, text) in toy::view::view_titles(f, layout) {
            title(&rect, text);
        }
        return;
    }
    let slope = walker(snap).map_or(model.slope_deg, |s| s.params.slope_rad.to_degrees());
    let torque = walker(snap)
        .and_then(|s| s.controller)
        .map_or(String::new(), |c| {
            format!(
                ", hip torque {:+.2} N·m ({})",
                c.torque_nm,
                if c.on { "LQR on" } else { "off" }
            )
        });
    title(
        &layout.mechanism,
        format!("compass biped on ψ = {slope:.3}°{torque}"),
    );
    title(
        &layout.phase,
        "phase portrait: (q1, q̇1) blue, (q2, q̇2) pink, live green".to_string(),
    );
    let a = model.scene.axes;
    title(
        &layout.section3d,
        format!(
            "sections Γ± and S(τ) in ({}, {}, {})",
            STATE_LABELS[a[0]], STATE_LABELS[a[1]], STATE_LABELS[a[2]]
        ),
    );
    let mult_title = if walker(snap)
        .and_then(|s| s.controller)
        .is_some_and(|c| c.on)
    {
        "passive (blue), LQR (red)"
    } else {
        "multipliers"
    };
    title(&layout.multipliers, mult_title.to_string());
    match walker(snap).and_then(|s| s.diagram.as_ref()) {
        Some(d) if model.scene.diagram => {
            title(
                &layout.reduced,
                "bifurcation: q1 − q2 at impact vs ψ (click: go)".to_string(),
            );
            // A click picks the slope under the pointer.
            let rect = to_rect(&layout.reduced, ppp);
            let resp = ui.interact(rect, ui.scope_id().with("diagram"), Sense::click());
            if resp.clicked()
                && let Some(pos) = resp.interact_pointer_pos()
            {
                let deg = diagram_slope_at(d, &layout.reduced, pos.x * ppp);
                let deg = deg.clamp(*SLOPE_RANGE_DEG.start(), *SLOPE_RANGE_DEG.end());
                model.slope_deg = deg;
                actions.push(UiAction::Command(Command::SetSlope {
                    slope_rad: deg.to_radians(),
                }));
            }
        }
        _ if walker(snap).is_some_and(|s| s.controller.is_some()) && !model.scene.diagram => {
            let peak = walker(snap).map_or(0.0, |s| {
                s.history
                    .iter()
                    .map(|h| h.torque_nm.abs())
                    .fold(0.0, f64::max)
            });
            title(
                &layout.reduced,
                format!("log10 |x − x*| per step, torque ≤ {peak:.2} N·m"),
            );
        }
        _ if model.scene.diagram && walker(snap).is_some_and(|s| s.diagram_pending) => {
            title(
                &layout.reduced,
                "bifurcation diagram: computing… (reduced dynamics meanwhile)".to_string(),
            );
        }
        _ => {
            let integral = walker(snap)
                .and_then(|s| s.integral)
                .map_or(String::new(), |i| format!(", I = {i:+.4}"));
            title(
                &layout.reduced,
                format!("reduced dynamics: I level sets, γ±{integral}"),
            );
        }
    }
    orbit_camera(ui, model, layout, ppp);
}

fn stick_titles(
    f: &StickFrame,
    model: &UiModel,
    layout: &Layout,
    title: &impl Fn(&RectPx, String),
) {
    let mode = if f.controller_on {
        "LQR on"
    } else {
        "controller off"
    };
    title(
        &layout.mechanism,
        format!(
            "devil stick ({mode}): Ft {:+.2} N, Fn {:+.2} N",
            f.force_n[0], f.force_n[1]
        ),
    );
    title(
        &layout.phase,
        "phase portrait: (φ, φ̇) blue, (θ, dθ) pink, live green; grey: I level sets".to_string(),
    );
    let a = model.scene.stick_axes;
    let lab = |k: usize| STICK_LABELS.get(a[k]).copied().unwrap_or("?");
    title(
        &layout.section3d,
        format!(
            "sections φ = 0, 2π and S in ({}, {}, {})",
            lab(0),
            lab(1),
            lab(2)
        ),
    );
    title(&layout.multipliers, "open (blue), closed (red)".to_string());
    if model.scene.stick_forces {
        title(
            &layout.reduced,
            format!("Fn* red, Ft* blue vs φ; Fn {:+.2} N now", f.force_n[1]),
        );
        return;
    }
    let rho = f.controller.as_ref().map_or(String::new(), |c| {
        format!(", ρ = {:.3}/rev", c.closed_loop_radius)
    });
    title(
        &layout.reduced,
        format!(
            "log10 |x⊥| {:.1}{rho}",
            f.transverse_norm.max(1e-300).log10()
        ),
    );
}

fn orbit_camera(ui: &mut egui::Ui, model: &mut UiModel, layout: &Layout, ppp: f32) {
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

/// The walker's frame, when the snapshot is the compass's.
fn walker(snap: Option<&Snapshot>) -> Option<&CompassFrame> {
    snap.and_then(|s| s.frame::<CompassFrame>())
}

/// A grid of drag values, one per axis of a system's descriptor (label, unit, range, step);
/// true when one changed.
fn axis_grid(ui: &mut egui::Ui, id: &str, axes: &[Axis], values: &mut [f64]) -> bool {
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
fn weight_sliders(ui: &mut egui::Ui, axes: &[Axis], values: &mut [f64]) -> bool {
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
