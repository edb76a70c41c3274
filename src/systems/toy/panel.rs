//! The toy's side panel: which cycle to start next to, how far above or below it, a kick, and
//! its numbers (the planner's v* against the closed form, P′ and P″ of the simulated map, the
//! second order's verdict, the live iterate).
//!
//! The controls read their values from the latest frame and send commands; they keep no state
//! of their own.

use crate::panel::Panel;
use crate::render::draw::DrawList;
use crate::render::scene::SceneOptions;
use egui::RichText;

use super::config::{DESCRIPTOR, MAX_CYCLE};
use super::frame::ToyFrame;
use crate::panel::{SystemViews, TitleFn};
use crate::panel::{UiAction, UiModel, help_entries};
use crate::render::scene::Layout;
use crate::seam::{Command, Snapshot};

/// The start offset of the "above" and "below" buttons, rad/s: inside the one-sided basin of
/// every cycle offered (about 2/v*, 0.25 rad/s for n = 1 and 0.1 for n = 3).
pub const START_OFFSET_RAD_S: f64 = 0.05;

/// Label of the button that restarts above the cycle (the window tests find it by this).
pub const ABOVE_LABEL: &str = "start above";
/// Label of the button that restarts below the cycle.
pub const BELOW_LABEL: &str = "start below";

/// The cycle, start and kick controls.
pub fn controls(ui: &mut egui::Ui, frame: Option<&ToyFrame>, actions: &mut Vec<UiAction>) {
    ui.separator();
    ui.label(RichText::new("Start next to the cycle dθ+ = 2πn + π/2").strong());
    let chosen = frame.map_or(1, |f| f.cycle_n);
    ui.horizontal(|ui| {
        for n in 0..=MAX_CYCLE {
            if ui
                .selectable_label(n == chosen, format!("n = {n}"))
                .clicked()
                && n != chosen
            {
                actions.push(UiAction::Command(Command::SetParameter {
                    name: "cycle",
                    value: n as f64,
                }));
            }
        }
    });
    let axis = &DESCRIPTOR.perturbation[0];
    let mut d = frame.map_or(0.0, |f| f.perturbation);
    let changed = ui
        .horizontal(|ui| {
            let name = ui.label(format!("{} of the start", axis.label()));
            ui.add(
                egui::DragValue::new(&mut d)
                    .speed(axis.step)
                    .range(axis.min..=axis.max)
                    .max_decimals(4),
            )
            .labelled_by(name.id)
            .changed()
        })
        .inner;
    if changed {
        actions.push(UiAction::Command(Command::SetPerturbation { dx: vec![d] }));
    }
    ui.horizontal(|ui| {
        let mut restart = |dv: f64| {
            actions.push(UiAction::Command(Command::SetPerturbation { dx: vec![dv] }));
            actions.push(UiAction::Command(Command::Reset));
            actions.push(UiAction::Command(Command::Play));
        };
        if ui
            .button(ABOVE_LABEL)
            .on_hover_text("restart at v = v* + 0.05 rad/s: the iterates creep back to the cycle")
            .clicked()
        {
            restart(START_OFFSET_RAD_S);
        }
        if ui
            .button(BELOW_LABEL)
            .on_hover_text("restart at v = v* − 0.05 rad/s: the iterates drift away from the cycle")
            .clicked()
        {
            restart(-START_OFFSET_RAD_S);
        }
        if ui
            .button("kick")
            .on_hover_text("add δv to dθ/dt now")
            .clicked()
        {
            actions.push(UiAction::Command(Command::Kick { dx: vec![d] }));
        }
    });
}

/// The toy's numbers.
pub fn numbers(ui: &mut egui::Ui, t_s: f64, frame: &ToyFrame) {
    ui.label(RichText::new("Numbers").strong());
    ui.monospace(format!("t = {t_s:.3} s, reset {}", frame.resets));
    let Some(c) = frame.cycle() else {
        ui.label("the cycles could not be planned");
        return;
    };
    ui.monospace(format!("cycle n = {}", c.n));
    ui.monospace(format!("v* (planner) = {:.10}", c.v_star));
    ui.monospace(format!(
        "2πn + π/2   = {:.10} (|Δ| = {:.1e})",
        c.analytic,
        (c.v_star - c.analytic).abs()
    ));
    ui.monospace(format!("P′(v*) = {:.6}", c.multiplier));
    ui.monospace(format!(
        "P″(v*) = {:.4} (−v* = {:.4})",
        c.second_derivative, -c.analytic
    ));
    if let Some(&v) = frame.iterates.last() {
        ui.monospace(format!("v_k = {v:.8}, v_k − v* = {:+.3e}", v - c.v_star));
    }
    ui.label(egui::RichText::new(&c.verdict).small());
}

/// The toy's views.
pub struct ToyViews;

fn toy(snap: Option<&Snapshot>) -> Option<&ToyFrame> {
    snap.and_then(|s| s.frame::<ToyFrame>())
}

impl SystemViews for ToyViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn controls(&self, p: Panel<'_>) {
        let (ui, snap, actions) = (p.ui, p.snap, p.actions);
        controls(ui, toy(snap), actions);
    }

    fn numbers(&self, ui: &mut egui::Ui, _model: &UiModel, snap: Option<&Snapshot>) {
        crate::panel::numbers_of(ui, snap, numbers);
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, _ppp: f32, title: &TitleFn) {
        let snap = p.snap;
        if let Some(f) = toy(snap) {
            crate::panel::paint_titles(title, super::view::view_titles(f, layout));
        }
    }

    fn scene(&self, snap: &Snapshot, _opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<ToyFrame>() {
            super::view::build_toy_scene(f, layout, out);
        }
    }

    fn reset_help(&self) -> &'static str {
        "R: restart next to the chosen cycle (plus δv)"
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the (θ, dθ/dt) plane",
                    "d²θ/dt² + θ = 0 on θ > 0; at θ = 0 (moving down) the reset dθ/dt+ = dθ/dt− sin dθ/dt−. The cycles' half circles θ² + (dθ/dt)² = v*² (blue the chosen one, grey the others), the live motion green, the resets dashed along θ = 0.",
                ),
                (
                    "Bottom left — return map",
                    "the return map on Γ+, P(v) = v sin v (blue), touching the diagonal (grey) at the cycles v* = 2πn + π/2 (red dots); the live iterates as a cobweb (green).",
                ),
                (
                    "Top right — distance per reset",
                    "v_k − v* after each reset (green dots) against the second-order prediction e_(k+1) = e_k + ½P″(v*) e_k² (red dashed).",
                ),
                (
                    "Bottom middle — multipliers",
                    "P′(v*) = 1 for every cycle — the linearization cannot decide; the second order does: semi-stable, attracting from above only.",
                ),
                ("Bottom right — against time", "θ(t) blue, dθ/dt(t) pink."),
                (
                    "Panel",
                    "n picks the cycle; 'start above' / 'start below' restart 0.05 rad/s from it and play. Below, the iterates drift away and leave θ ≥ 0 once sin v < 0 (the toy is defined on θ ≥ 0 only).",
                ),
            ],
        );
    }
}
