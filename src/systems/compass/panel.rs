//! The compass's side panel and view overlays: the slope, the perturbation and kick, the
//! hip-torque controller of the actuated scenario, the layer switches (footprints, arrows, the
//! bifurcation diagram), the Numbers panel, the views' titles and the click in the diagram.

use crate::panel::Panel;
use crate::render::draw::DrawList;
use crate::render::scene::SceneOptions;
use egui::{RichText, Sense};

use super::DESCRIPTOR as COMPASS;
use super::frame::CompassFrame;
use super::view::{
    CONSTRAINT_PICTURE, DIAGRAM_PICTURE, STATE_LABELS, TRANSVERSE_PICTURE, diagram_slope_at,
};
use crate::panel::{
    PanelValues, UiAction, UiModel, axis_grid, basin_picture, basin_ready, basin_title,
    help_entries, orbit_camera, picture_switches, to_rect, weight_sliders,
};
use crate::panel::{Picture, SystemViews, TitleFn};
use crate::render::scene::{BASIN_PICTURE, Layout, SectionKind};
use crate::seam::{Command, Snapshot};

/// Range of the slope slider, degrees.
pub const SLOPE_RANGE_DEG: std::ops::RangeInclusive<f64> = 0.1..=10.0;
/// Label of the slope slider (the UI tests find it by this).
pub const SLOPE_LABEL: &str = "slope ψ (deg)";
/// Label of the bifurcation-diagram switch (the UI tests find it by this).
pub const DIAGRAM_LABEL: &str = "bifurcation diagram (bottom right)";
/// What the switch asks the worker for: ψ = 0.5°..6° in 0.05° steps.
pub const DIAGRAM_REQUEST: Command = Command::ComputeDiagram {
    from_deg: 0.5,
    to_deg: 6.0,
    slopes: 111,
};

/// Label of the button that opens the linearization window (the tests find it by this).
pub const LINEARIZATION_LABEL: &str = "linearization & lecture numbers…";
/// Label of the 3-D view's constraint-surface switch.
pub const Z_SURFACE_LABEL: &str = "surface Z and γ± (3-D view)";
/// Label of the 3-D view's equal-scales switch.
pub const EQUAL_SCALES_LABEL: &str = "equal scales (3-D view)";
/// Title of the linearization window.
pub const LINEARIZATION_TITLE: &str = "Linearization of the gait";

/// Starts per side of the app's basin (64²: about 0.2 s for the passive walker on 2 cores).
pub const APP_BASIN_GRID: usize = 64;

/// The walker's bottom-right pictures: the constraint, x⊥(t), the bifurcation diagram and the
/// basin.
static PICTURES: [Picture; 4] = [
    Picture {
        name: CONSTRAINT_PICTURE,
        label: "constraint q2 = φ(q1) (bottom right)",
        hover: "the configuration plane: the virtual holonomic constraint recovered from the cycle, γ± where it meets Γ±, the impact's jump (the legs swap), and the live motion — its height above the curve is y",
        request: None,
    },
    Picture {
        name: TRANSVERSE_PICTURE,
        label: "x⊥ = [I, y, ẏ] against t (bottom right)",
        hover: "the transverse coordinates of the live motion: zero on the cycle; kick the walker and watch them return (or not)",
        request: None,
    },
    Picture {
        name: DIAGRAM_PICTURE,
        label: DIAGRAM_LABEL,
        hover: "the period-1 branch, the period-doubling cascade and the walks over ψ = 0.5°..6° (orbitscope sweep); click in it to walk at that slope",
        request: Some(DIAGRAM_REQUEST),
    },
    basin_picture(APP_BASIN_GRID),
];

/// The walker's frame, when the snapshot is the compass's.
fn walker(snap: Option<&Snapshot>) -> Option<&CompassFrame> {
    snap.and_then(|s| s.frame::<CompassFrame>())
}

/// The compass's views.
pub struct CompassViews;

impl SystemViews for CompassViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn settings(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        slope_slider(ui, model, snap, actions);
    }

    fn controls(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        compass_controls(ui, model, snap, actions);
    }

    fn layer_switches(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        let l = &mut model.scene.layers;
        ui.checkbox(&mut l.arrows, "normal m+ and field f*(0)");
        ui.checkbox(&mut l.footprints, "footprints");
        egui::ComboBox::from_id_salt("section family")
            .selected_text(l.section_family.label())
            .show_ui(ui, |ui| {
                for k in SectionKind::ALL {
                    ui.selectable_value(&mut l.section_family, k, k.label());
                }
            })
            .response
            .on_hover_text("the family of moving Poincaré sections drawn at the time cursor: every transversal family gives the same multipliers (analyze compass --transverse checks it)");
        ui.checkbox(&mut l.z_surface, Z_SURFACE_LABEL)
            .on_hover_text("the constraint surface Z = {q = φ(θ), q̇ = φ′(θ) θ̇} about the cycle, γ± = Z ∩ Γ± and the impact's image of γ− (on γ+ for the passive walker)");
        ui.checkbox(&mut l.equal_scales, EQUAL_SCALES_LABEL)
            .on_hover_text("one scale for the three axes, so that a section orthogonal to the cycle in the state metric looks orthogonal (where the hidden component of f*(τ) is small)");
        let w = walker(snap);
        let ready = |name: &str| match name {
            DIAGRAM_PICTURE => w.is_some_and(|w| w.diagram.is_some() || w.diagram_pending),
            BASIN_PICTURE => basin_ready(snap),
            _ => true,
        };
        picture_switches(ui, model, &PICTURES, ready, actions);
        let open = model.show_linearization;
        if ui
            .selectable_label(open, LINEARIZATION_LABEL)
            .on_hover_text("m+, f*(0), the Poincaré matrix on TΓ+, L, A0 and its eigenvalues, and the lecture's printed numbers next to ours (orbitscope analyze compass --transverse)")
            .clicked()
        {
            model.show_linearization = !open;
            if !open && w.is_none_or(|w| !w.linearization_pending) {
                actions.push(UiAction::Command(Command::ComputeLinearization));
            }
        }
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
            &STATE_LABELS,
            model
                .scene
                .axes
                .of_mut(super::ID, super::view::DEFAULT_AXES),
        ))
    }

    fn numbers(&self, ui: &mut egui::Ui, model: &UiModel, snap: Option<&Snapshot>) {
        numbers(ui, snap, model.show_timings);
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        overlays(ui, model, snap, layout, ppp, actions, title);
        orbit_camera(ui, model, layout, ppp);
        if model.show_linearization {
            let mut open = true;
            egui::Window::new(LINEARIZATION_TITLE)
                .open(&mut open)
                .default_pos(egui::pos2(340.0, 40.0))
                .default_width(560.0)
                .default_height(420.0)
                .vscroll(true)
                .show(ui.ctx(), |ui| {
                    linearization_window(ui, walker(snap), model.show_timings)
                });
            model.show_linearization &= open;
        }
    }

    fn step_help(&self) -> &'static str {
        "advance to the next impact, stop just before it; again: apply it"
    }

    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<CompassFrame>() {
            super::view::build_compass_scene(f, snap.basin.as_deref(), opts, layout, out);
        }
    }

    fn reset_help(&self) -> &'static str {
        "R: reset to the gait (plus the perturbation)"
    }

    fn panel_values(&self, configs: &crate::seam::SystemConfigs) -> PanelValues {
        let c: super::CompassConfig = configs.get();
        PanelValues {
            perturbation: c.perturbation.to_vec(),
            q: c.lqr_weights.q.to_vec(),
            r: vec![c.lqr_weights.r],
            settings: [(SLOPE_SETTING, c.params.slope_rad.to_degrees())].into(),
        }
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the walker",
                    "the compass biped on the slope ψ: stance leg blue, swing leg orange, hip and leg masses dark, footprints red; the view follows the hip. In compass-lqr the title shows the hip torque.",
                ),
                (
                    "Bottom left — combined phase portrait",
                    "the cycle's (q1, q̇1) blue and (q2, q̇2) pink over one step, the impacts' jumps dashed grey (the legs swap: q1 ↔ q2), the live walker's recent trail translucent green under the cycle, black marks: the state now.",
                ),
                (
                    "Top right — Γ±, S(τ) in 3-D",
                    "the cycle in three of (q1, q̇1, q2, q̇2) (choose them under '3-D view axes'; each axis is named with its range at its end): red plane = tangent plane T Γ+ at x*(0+), orange = T Γ− at x*(Te−), green = the moving section S(τ) at the time cursor — orthogonal to f*(τ) or θ = q1 = const (the family switch); red arrow = normal m+, blue arrow = f*(0) (their angle is in the linearization window); 'equal scales' puts the axes on one scale so that orthogonal looks orthogonal. Drag to orbit, scroll to zoom.",
                ),
                (
                    "Bottom middle — multipliers",
                    "the nontrivial multipliers of the gait (red) in the complex plane with the unit circle; inside: stable. In compass-lqr with the LQR on: the passive gait's blue, the closed loop's red.",
                ),
                (
                    "Bottom right — reduced dynamics",
                    "the (θ, dθ/dt) plane of the constraint manifold Z, θ = q1: the level sets I = c of the reduced dynamics α d²θ/dt² + β (dθ/dt)² + γ = 0 (grey), the cycle I = 0 (blue), γ+ and γ− where Z meets Γ± (red, orange lines), the impact (dashed), the live motion (green); the title shows I of the live state. In compass-lqr: the settling — log |x − x*| after each impact against ρᵏ (dashed), the hip torque on top.",
                ),
                (
                    "constraint q2 = φ(q1) (bottom right)",
                    "the configuration plane: the constraint recovered from the cycle (blue), γ+ red and γ− orange, the impact's leg swap (dashed), the live motion (green) — its height above the curve is y = q2 − φ(q1), shown in the title.",
                ),
                (
                    "x⊥ = [I, y, ẏ] against t (bottom right)",
                    "the transverse coordinates of the live motion: zero on the cycle; kick the walker and watch them return; dashed: their jumps at the impacts; a gap where q1 leaves the constraint's arc.",
                ),
                (
                    "bifurcation diagram (bottom right)",
                    "inter-leg angle q1 − q2 after each impact against ψ; blue period 1, green 2, orange 4, purple 8, solid stable, dashed unstable; grey: walks after a transient; red ticks: period doublings; black line and green squares: the walker now. Click in it to walk at that slope.",
                ),
                (
                    "basin of the cycle (bottom right)",
                    "starts x*(0+) + (0, δq̇1, δq̇2) on Γ+, δq̇1 ± 0.4 rad/s across, δq̇2 ± 1.5 rad/s up, 64 × 64, walked up to 50 steps (with the LQR on in compass-lqr): blue converged within 1e-6 (darker: fewer steps), green another periodic walk, red fell (darker: in step 1 or 2); black cross: the gait.",
                ),
                (
                    "linearization & lecture numbers…",
                    "a window with m+, f*(0) and their angle, the Poincaré matrix on TΓ+ and its multipliers by two routes, the recovered constraint, L, Φ⊥(Te), A0 = L Φ⊥(Te) and its eigenvalues (= the multipliers), and the lecture's printed numbers next to ours with why they differ — what `orbitscope analyze compass --transverse` prints.",
                ),
            ],
        );
    }
}

fn slope_slider(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    // A slope typed in radians ("0.05 rad") is sent exactly as typed, not through degrees.
    let typed_rad = std::cell::Cell::new(None);
    let slope = ui
        .add(
            egui::Slider::new(slope_deg(model), SLOPE_RANGE_DEG)
                .text(SLOPE_LABEL)
                // A slope from the command line or a file outside the slider's range is shown as
                // it is (the title and the panel say the same slope); dragging stays in the range.
                .clamping(egui::SliderClamping::Edits)
                .custom_formatter(|v, _| format!("{v:.3}"))
                .custom_parser(|text| {
                    let (value, rad) = parse_slope(text)?;
                    typed_rad.set(rad.then_some(value));
                    Some(if rad { value.to_degrees() } else { value })
                }),
        )
        .on_hover_text("degrees; type \"0.05 rad\" for radians (sent exactly as typed)");
    // A slope that was refused (no gait there): the slider follows the slope that was kept.
    if let Some(s) = snap
        && !slope.dragged()
        && !slope.changed()
        && s.status.text.contains("kept the gait")
        && let Some(w) = walker(snap)
    {
        *slope_deg(model) = w.params.slope_rad.to_degrees();
    }
    if slope.changed() {
        actions.push(UiAction::Command(Command::SetSlope {
            slope_rad: typed_rad.get().unwrap_or(slope_deg(model).to_radians()),
        }));
    }
}

/// A slope as typed in the slope field: a number of degrees ("2.865", "2.865°", "2.865 deg")
/// or of radians ("0.05 rad"); the value and whether it is in radians.
pub fn parse_slope(text: &str) -> Option<(f64, bool)> {
    let t = text.trim();
    let (number, rad) = if let Some(n) = t.strip_suffix("rad") {
        (n, true)
    } else {
        (t.trim_end_matches('°').trim_end_matches("deg"), false)
    };
    let v: f64 = number.trim().parse().ok()?;
    v.is_finite().then_some((v, rad))
}

/// The panel's setting of the slope slider (`slope_deg` of the compass's panel values).
pub const SLOPE_SETTING: &str = "slope_deg";

/// The slope slider's value, degrees.
pub fn slope_deg(model: &mut UiModel) -> &mut f64 {
    let lecture = super::model::CompassParams::default()
        .slope_rad
        .to_degrees();
    model.setting(&COMPASS, SLOPE_SETTING, lecture)
}

/// The perturbation grid of a walker's `descriptor` under `heading`, with "kick" (add it to
/// the state now) and "zero".
pub fn perturbation_controls(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    descriptor: &'static crate::seam::Descriptor,
    heading: &str,
    actions: &mut Vec<UiAction>,
) {
    ui.separator();
    ui.label(RichText::new(heading).strong());
    let v = model.values(descriptor);
    if axis_grid(
        ui,
        descriptor.id,
        descriptor.perturbation,
        &mut v.perturbation,
    ) {
        actions.push(UiAction::Command(Command::SetPerturbation {
            dx: v.perturbation.clone(),
        }));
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
        if ui.button("zero").clicked() {
            v.perturbation.fill(0.0);
            actions.push(UiAction::Command(Command::SetPerturbation {
                dx: vec![0.0; v.perturbation.len()],
            }));
        }
    });
}

fn compass_controls(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    actions: &mut Vec<UiAction>,
) {
    perturbation_controls(ui, model, &COMPASS, "Perturbation of x*(0+)", actions);

    if model.scenario == super::ACTUATED {
        ui.separator();
        ui.label(RichText::new("Hip-torque controller (transverse LQR)").strong());
        let on = walker(snap).and_then(|s| s.controller).is_none_or(|c| c.on);
        let mut want = on;
        if ui.checkbox(&mut want, "controller on").changed() {
            actions.push(UiAction::Command(Command::SetController(want)));
        }
        let v = model.values(&COMPASS);
        let changed =
            weight_sliders(ui, COMPASS.q, &mut v.q) | weight_sliders(ui, COMPASS.r, &mut v.r);
        if changed {
            actions.push(UiAction::Command(Command::SetGains {
                q: v.q.clone(),
                r: v.r.clone(),
            }));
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
            if let Some(v) = &g.validity {
                ui.monospace(format!(
                    "liftoff {}, min Fn {:.1} N",
                    v.liftoff_velocity_m_s
                        .map_or("–".into(), |l| format!("{l:+.3} m/s")),
                    v.min_normal_force_n
                ));
                if v.physical {
                    ui.monospace("physical: yes");
                } else {
                    ui.colored_label(
                        egui::Color32::from_rgb(230, 80, 60),
                        format!("NOT PHYSICAL: {}", v.reasons.join("; ")),
                    );
                }
            }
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

/// The views' titles, and the click in the bifurcation diagram that walks at that slope.
fn overlays(
    ui: &mut egui::Ui,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    layout: &Layout,
    ppp: f32,
    actions: &mut Vec<UiAction>,
    title: &TitleFn,
) {
    let slope = walker(snap).map_or(*slope_deg(model), |s| s.params.slope_rad.to_degrees());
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
    title(&layout.phase, "combined phase portrait".to_string());
    let a = model.scene.axes.of(super::ID, super::view::DEFAULT_AXES);
    title(
        &layout.section3d,
        format!(
            "Γ±, S(τ) in ({}, {}, {})",
            STATE_LABELS[a[0]], STATE_LABELS[a[1]], STATE_LABELS[a[2]]
        ),
    );
    let mult_title = if walker(snap)
        .and_then(|s| s.controller)
        .is_some_and(|c| c.on)
    {
        "multipliers, passive and LQR"
    } else {
        "multipliers"
    };
    title(&layout.multipliers, mult_title.to_string());
    if model.scene.shows(BASIN_PICTURE) {
        title(&layout.reduced, basin_title(snap, "fell"));
        return;
    }
    if model.scene.shows(CONSTRAINT_PICTURE) {
        let y = walker(snap)
            .and_then(|w| w.history.last())
            .and_then(|h| h.transverse)
            .map(|t| t[1])
            .map_or(String::new(), |y| format!(", y = {y:+.2e} rad"));
        title(&layout.reduced, format!("constraint q2 = φ(q1){y}"));
        return;
    }
    if model.scene.shows(TRANSVERSE_PICTURE) {
        title(&layout.reduced, "x⊥ = [I, y, ẏ] against t".to_string());
        return;
    }
    match walker(snap).and_then(|s| s.diagram.as_ref()) {
        Some(d) if model.scene.shows(DIAGRAM_PICTURE) => {
            title(
                &layout.reduced,
                "bifurcation diagram (click: go to ψ)".to_string(),
            );
            // A click picks the slope under the pointer.
            let rect = to_rect(&layout.reduced, ppp);
            let resp = ui.interact(rect, ui.scope_id().with("diagram"), Sense::click());
            if resp.clicked()
                && let Some(pos) = resp.interact_pointer_pos()
            {
                let deg = diagram_slope_at(d, &layout.reduced, ppp, pos.x * ppp);
                let deg = deg.clamp(*SLOPE_RANGE_DEG.start(), *SLOPE_RANGE_DEG.end());
                *slope_deg(model) = deg;
                actions.push(UiAction::Command(Command::SetSlope {
                    slope_rad: deg.to_radians(),
                }));
            }
        }
        _ if walker(snap).is_some_and(|s| s.controller.is_some())
            && !model.scene.shows(DIAGRAM_PICTURE) =>
        {
            let peak = walker(snap).map_or(0.0, |s| {
                s.history
                    .iter()
                    .map(|h| h.torque_nm.abs())
                    .fold(0.0, f64::max)
            });
            title(&layout.reduced, format!("settling, |u| ≤ {peak:.2} N·m"));
        }
        _ if model.scene.shows(DIAGRAM_PICTURE)
            && walker(snap).is_some_and(|s| s.diagram_pending) =>
        {
            title(
                &layout.reduced,
                "bifurcation diagram: computing… (reduced dynamics meanwhile)".to_string(),
            );
        }
        _ => {
            let integral = walker(snap)
                .and_then(|s| s.integral)
                .map_or(String::new(), |i| format!(", I = {i:+.4}"));
            title(&layout.reduced, format!("reduced dynamics{integral}"));
        }
    }
}

/// A 3×3 matrix as a grid of monospaced numbers.
fn matrix_grid(ui: &mut egui::Ui, id: &str, m: &[[f64; 3]; 3]) {
    egui::Grid::new(id).spacing([10.0, 2.0]).show(ui, |ui| {
        for row in m {
            for v in row {
                ui.label(RichText::new(format!("{:+.6}", v)).monospace());
            }
            ui.end_row();
        }
    });
}

/// Complex numbers as "a ± bi (|·| = r)".
fn complex_text(v: &[[f64; 2]]) -> String {
    v.iter()
        .map(|c| format!("{:+.6}{:+.6}i (|λ| = {:.6})", c[0], c[1], c[0].hypot(c[1])))
        .collect::<Vec<_>>()
        .join(",  ")
}

/// The linearization window: what `orbitscope analyze compass --transverse` prints, with the
/// lecture's numbers next to ours.
fn linearization_window(ui: &mut egui::Ui, w: Option<&CompassFrame>, show_timings: bool) {
    let Some(w) = w else {
        ui.label("no walker yet");
        return;
    };
    let Some(l) = &w.linearization else {
        ui.label(if w.linearization_pending {
            "computing… (about 0.1 s on a thread of its own)"
        } else {
            "not computed (no gait at this slope?)"
        });
        return;
    };
    let r = &l.report;
    let stale = (r.slope_rad - w.params.slope_rad).abs() > 1e-12;
    ui.label(format!(
        "ψ = {:.4}° ({:.6} rad), Te = {:.6} s{}{}",
        r.slope_deg,
        r.slope_rad,
        r.period_s,
        if show_timings {
            format!("; computed in {:.0} ms", l.compute_ms)
        } else {
            String::new()
        },
        if stale {
            " — for an earlier slope, recomputing…"
        } else {
            ""
        }
    ));
    if let Some(g) = &w.gait {
        let d = (0..4)
            .map(|k| (g.fixed_point[k] - r.fixed_point[k]).abs())
            .fold(0.0, f64::max);
        if !stale && d > 1e-6 {
            ui.colored_label(
                egui::Color32::from_rgb(230, 160, 40),
                format!("the cold solve behind these numbers found another gait than the walker's (x*(0+) differs by {d:.2e})"),
            );
        }
    }
    ui.separator();
    ui.label(RichText::new("The section Γ+ at x*(0+)").strong());
    let v4 = |v: &[f64; 4]| format!("[{:+.5}, {:+.5}, {:+.5}, {:+.5}]", v[0], v[1], v[2], v[3]);
    ui.label(RichText::new(format!("x*(0+) = {}", v4(&r.fixed_point))).monospace());
    ui.label(RichText::new(format!("f*(0)  = {}", v4(&r.field_at_start))).monospace());
    ui.label(RichText::new(format!("m+     = {}", v4(&r.guard_normal))).monospace());
    ui.label(format!(
        "cos ∠(m+, f*(0)) = {:.6}: the angle is {:.2}° — the flow crosses Γ+ {} (the lecture's reason to look at other sections)",
        r.cos_normal_field,
        r.cos_normal_field.clamp(-1.0, 1.0).acos().to_degrees(),
        if r.cos_normal_field.abs() < 0.3 {
            "at a grazing angle"
        } else {
            "steeply"
        }
    ));
    ui.label(
        RichText::new(
            "Poincaré map on TΓ+ (basis e1 = (1, 0, −1, 0), e2 = (0, 1, 0, 0), e3 = (0, 0, 0, 1))",
        )
        .strong(),
    );
    matrix_grid(ui, "poincare", &r.poincare_jacobian);
    ui.label(format!(
        "multipliers (variational equations + saltation): {}",
        complex_text(&r.multipliers)
    ));
    ui.label(format!(
        "multipliers (central differences of the return map): {}  — max |J − J_fd| = {:.1e}",
        complex_text(&r.multipliers_fd),
        r.jacobian_fd_max_diff
    ));
    ui.separator();
    ui.label(RichText::new("Hybrid transverse linearization, x⊥ = [I, y, ẏ]").strong());
    match &l.transverse {
        Err(e) => {
            ui.label(format!("not made: {e}"));
        }
        Ok(t) => {
            let tr = &t.transverse;
            ui.label(format!(
                "constraint {}; |φ′ − q̇2/q̇1| = {:.1e}; γ+ at θ = {:+.5}, γ− at θ = {:+.5} rad; the jump dθ/dt+ = {:.5} dθ/dt−",
                t.vhc.generator,
                t.vhc.phi_prime_mismatch,
                t.vhc.gamma_plus_theta,
                t.vhc.gamma_minus_theta,
                t.vhc.jump_gain
            ));
            ui.horizontal_top(|ui| {
                ui.vertical(|ui| {
                    ui.label("L (the jump)");
                    matrix_grid(ui, "jump", &tr.jump);
                });
                ui.vertical(|ui| {
                    ui.label("Φ⊥(Te) (the arc)");
                    matrix_grid(ui, "arc", &tr.arc_transition);
                });
            });
            ui.label("A0 = L Φ⊥(Te)");
            matrix_grid(ui, "a0", &tr.a0);
            ui.label(format!(
                "eig(A0) = {}  — vs the Poincaré multipliers: {:.1e}; Φ⊥ by two routes: {:.1e}",
                complex_text(&tr.eigenvalues),
                tr.eigenvalues_vs_poincare,
                tr.arc_transition_route_difference
            ));
            ui.separator();
            ui.label(RichText::new("The lecture's numbers").strong());
            if let Some(why) = &r.lecture_comparison_note {
                ui.label(why);
            } else {
                egui::Grid::new("lecture")
                    .striped(true)
                    .spacing([8.0, 2.0])
                    .show(ui, |ui| {
                        for h in ["quantity", "lecture", "ours", ""] {
                            ui.label(RichText::new(h).strong());
                        }
                        ui.end_row();
                        for it in &r.lecture_comparison {
                            ui.label(&it.quantity);
                            ui.label(&it.lecture);
                            ui.label(&it.ours);
                            ui.label(if it.agrees { "agrees" } else { "differs" })
                                .on_hover_text(&it.explanation);
                            ui.end_row();
                        }
                    });
                for it in r.lecture_comparison.iter().filter(|it| !it.agrees) {
                    ui.label(format!("{} differs: {}", it.quantity, it.explanation));
                }
                let c = &tr.lecture_a0_comparison;
                ui.label("the lecture's A0");
                matrix_grid(ui, "lecture_a0", &c.lecture_a0);
                ui.label(format!(
                    "its eigenvalues {}; trace {:+.4} (ours {:+.4}), det {:+.5} (ours {:+.5})",
                    complex_text(&c.lecture_eigenvalues),
                    c.trace[0],
                    c.trace[1],
                    c.determinant[0],
                    c.determinant[1]
                ));
                ui.label(&c.explanation);
            }
        }
    }
}
