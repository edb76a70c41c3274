//! The devil stick's side panel and view titles: the perturbation and kick, the hand
//! controller's switch and weights, the layer switches (forces, trail, the forces view), the
//! Numbers panel with the saturation warning.

use crate::panel::Panel;
use crate::render::draw::DrawList;
use crate::render::scene::SceneOptions;
use egui::RichText;

use super::DESCRIPTOR as STICK;
use super::control::StickPerturbation;
use super::frame::StickFrame;
use super::view::{DEFAULT_AXES, FORCES_PICTURE, STICK_LABELS};
use crate::panel::{
    PanelValues, UiAction, UiModel, WARN_COLOR, axis_grid, basin_picture, basin_ready, basin_title,
    help_entries, orbit_camera, picture_switches, weight_sliders,
};
use crate::panel::{Picture, SystemViews, TitleFn};
use crate::render::scene::{BASIN_PICTURE, Layout};
use crate::seam::{Command, Snapshot};

/// Label of the devil stick's forces-view switch.
pub const STICK_FORCES_LABEL: &str = "forces along the cycle (bottom right)";

/// Starts per side of the app's basin of the closed loop (32²: about 3.5 s on 2 cores).
pub const APP_BASIN_GRID: usize = 32;

/// The stick's bottom-right pictures: the forces along the cycle (plain data of the frame) and
/// the closed loop's basin.
static PICTURES: [Picture; 2] = [
    Picture {
        name: FORCES_PICTURE,
        label: STICK_FORCES_LABEL,
        hover: "the nominal Fn* and Ft* along φ with the friction cone ±μFn*, and the forces the hand applies now",
        request: None,
    },
    basin_picture(APP_BASIN_GRID),
];

/// The devil stick's views.
pub struct StickViews;

fn stick(snap: Option<&Snapshot>) -> Option<&StickFrame> {
    snap.and_then(|s| s.frame::<StickFrame>())
}

impl SystemViews for StickViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn controls(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        stick_controls(ui, model, stick(snap), actions);
    }

    fn layer_switches(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        let l = &mut model.scene.layers;
        ui.checkbox(&mut l.arrows, "hand forces, normal and field");
        ui.checkbox(&mut l.footprints, "centre-of-mass trail");
        let ready = |_: &str| basin_ready(snap);
        picture_switches(ui, model, &PICTURES, ready, actions);
    }

    fn pictures(&self) -> &'static [Picture] {
        &PICTURES
    }

    fn axes<'a>(
        &self,
        model: &'a mut UiModel,
        _snap: Option<&Snapshot>,
    ) -> Option<(&'static [&'static str], &'a mut [usize; 3])> {
        Some((
            &STICK_LABELS,
            model.scene.axes.of_mut(super::ID, DEFAULT_AXES),
        ))
    }

    fn numbers(&self, ui: &mut egui::Ui, model: &UiModel, snap: Option<&Snapshot>) {
        crate::panel::numbers_of(ui, snap, |ui, _, f| {
            stick_numbers(ui, snap, f, model.show_timings)
        });
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn) {
        let (ui, model, snap) = (p.ui, p.model, p.snap);
        if let Some(f) = stick(snap) {
            stick_titles(f, snap, model, layout, title);
        }
        orbit_camera(ui, model, layout, ppp);
    }

    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<StickFrame>() {
            super::view::build_stick_scene(f, snap.basin.as_deref(), opts, layout, out);
        }
    }

    fn reset_help(&self) -> &'static str {
        "R: reset to the cycle's start x*(0) (plus the perturbation)"
    }

    fn panel_values(&self, configs: &crate::seam::SystemConfigs) -> PanelValues {
        let st: super::StickConfig = configs.get();
        PanelValues {
            perturbation: st.perturbation.to_vec(),
            q: st.scenario.weights.q.to_vec(),
            r: st.scenario.weights.r.to_vec(),
            ..Default::default()
        }
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the stick",
                    "purple centre stick, brown hand stick (end-on, drawn at least 15 mm), yellow contact point; red arrow = normal force Fn, blue = tangential Ft (4 cm per N); grey ghost = the cycle's pose at the same φ; blue path = the cycle's centre of mass, pink = its hand-stick centre, green = the live one; grey circle = the hand's reach.",
                ),
                (
                    "Bottom left — phase portrait",
                    "(φ, φ̇) blue and (θ, dθ/dt) pink for the cycle, green live; grey: level sets I = c of the reduced dynamics; red/orange lines: γ+ (φ = 0) and γ− (φ = 2π); dashed: contact resets (the controller's choice of the new contact point, not a physical impact).",
                ),
                (
                    "Top right — sections in 3-D",
                    "red plane = Γ+ (φ = 0) at x*(0), orange = Γ− (φ = 2π) at x*(T), green = the moving orthogonal section at the cycle point of the current φ. Drag to orbit, scroll to zoom.",
                ),
                (
                    "Bottom middle — multipliers",
                    "blue = open loop (partial feedback linearization, v = 0), red = closed loop (transverse LQR), with the unit circle.",
                ),
                (
                    "Bottom right — transverse state",
                    "log10 |x⊥| of x⊥ = [I, y1, y2, ẏ1, ẏ2] (green) against the closed-loop prediction ρ^(t/T) (dashed red); dashed grey: contact resets.",
                ),
                (
                    "forces along the cycle (bottom right)",
                    "the normal and tangential contact forces of the planned cycle against φ, with the friction cone's limit: the plan must keep |Ft| ≤ μ Fn.",
                ),
                (
                    "basin of the cycle (bottom right)",
                    "the closed loop from x*(0) kicked by δφ̇ ± 1.5 rad/s (across) and δθ ± 0.3 rad (up), 32 × 32, up to 50 revolutions: blue caught within 1e-6 (darker: sooner), red dropped (darker: in revolution 1 or 2); black cross: the cycle.",
                ),
            ],
        );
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
    let v = model.values(&STICK);
    let changed = axis_grid(
        ui,
        "stick perturbation",
        STICK.perturbation,
        &mut v.perturbation,
    );
    let set = |v: &mut PanelValues, dx: Vec<f64>, actions: &mut Vec<UiAction>| {
        v.perturbation.clone_from(&dx);
        actions.push(UiAction::Command(Command::SetPerturbation { dx }));
    };
    if changed {
        let dx = v.perturbation.clone();
        set(v, dx, actions);
    }
    ui.horizontal(|ui| {
        if ui
            .button("kick")
            .on_hover_text("add the perturbation to the current state now")
            .clicked()
        {
            actions.push(UiAction::Command(Command::Kick {
                dx: v.perturbation.clone(),
            }));
        }
        if ui
            .button("default")
            .on_hover_text("the documented default perturbation (position and velocity)")
            .clicked()
        {
            let d = StickPerturbation::DEFAULT;
            let dx = vec![d.r_m, d.theta_rad, d.dr_m_s, d.dtheta_rad_s, d.dphi_rad_s];
            set(v, dx, actions);
        }
        if ui.button("zero").clicked() {
            set(v, vec![0.0; 5], actions);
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
    let v = model.values(&STICK);
    let changed = weight_sliders(ui, STICK.q, &mut v.q) | weight_sliders(ui, STICK.r, &mut v.r);
    if changed {
        actions.push(UiAction::Command(Command::SetGains {
            q: v.q.clone(),
            r: v.r.clone(),
        }));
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

fn stick_titles(
    f: &StickFrame,
    snap: Option<&Snapshot>,
    model: &UiModel,
    layout: &Layout,
    title: &TitleFn,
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
    title(&layout.phase, "combined phase portrait".to_string());
    let a = model.scene.axes.of(super::ID, DEFAULT_AXES);
    let lab = |k: usize| STICK_LABELS.get(a[k]).copied().unwrap_or("?");
    title(
        &layout.section3d,
        format!("φ = 0, 2π and S in ({}, {}, {})", lab(0), lab(1), lab(2)),
    );
    title(&layout.multipliers, "multipliers".to_string());
    if model.scene.shows(BASIN_PICTURE) {
        title(&layout.reduced, basin_title(snap, "dropped"));
        return;
    }
    if model.scene.shows(FORCES_PICTURE) {
        title(
            &layout.reduced,
            format!("forces along the cycle, Fn {:+.2} N now", f.force_n[1]),
        );
        return;
    }
    let rho = f.controller.as_ref().map_or(String::new(), |c| {
        format!(", ρ = {:.3}/rev", c.closed_loop_radius)
    });
    title(
        &layout.reduced,
        format!("|x⊥| = {:.1e}{rho}", f.transverse_norm),
    );
}
