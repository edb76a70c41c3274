//! The ball's side panel: the start's offset (δv, δθ) from the bounce, a kick of the ball's
//! velocity, and its numbers (Newton's bounce against the closed form, the multipliers by both
//! routes, the amplitudes of the fold and of the period doubling, the live iterate).
//!
//! The controls read their values from the latest frame and send commands; they keep no state
//! of their own.

use egui::RichText;

use super::config::DESCRIPTOR;
use super::frame::BallFrame;
use crate::panel::{Panel, SystemViews, TitleFn, UiAction, UiModel, help_entries};
use crate::render::draw::DrawList;
use crate::render::scene::{Layout, SceneOptions};
use crate::seam::{Command, Snapshot};

/// Label of the kick button (the window tests find it by this).
pub const KICK_LABEL: &str = "kick the ball";

fn ball(snap: Option<&Snapshot>) -> Option<&BallFrame> {
    snap.and_then(|s| s.frame::<BallFrame>())
}

/// The start and kick controls.
pub fn controls(ui: &mut egui::Ui, frame: Option<&BallFrame>, actions: &mut Vec<UiAction>) {
    ui.separator();
    ui.label(RichText::new("Start after an impact, offset from the bounce").strong());
    let mut d = frame.map_or([0.0; 2], |f| f.perturbation);
    let mut changed = false;
    for (k, axis) in DESCRIPTOR.perturbation.iter().enumerate() {
        changed |= ui
            .horizontal(|ui| {
                let name = ui.label(axis.label());
                ui.add(
                    egui::DragValue::new(&mut d[k])
                        .speed(axis.step)
                        .range(axis.min..=axis.max)
                        .max_decimals(4),
                )
                .labelled_by(name.id)
                .changed()
            })
            .inner;
    }
    if changed {
        actions.push(UiAction::Command(Command::SetPerturbation {
            dx: d.to_vec(),
        }));
    }
    if ui
        .button(KICK_LABEL)
        .on_hover_text("add δv to the ball's velocity now")
        .clicked()
    {
        actions.push(UiAction::Command(Command::Kick {
            dx: vec![d[0], 0.0],
        }));
    }
}

/// The ball's numbers.
pub fn numbers(ui: &mut egui::Ui, t_s: f64, frame: &BallFrame) {
    ui.label(RichText::new("Numbers").strong());
    ui.monospace(format!("t = {t_s:.3} s, impact {}", frame.impacts));
    let Some(c) = &frame.cycle else {
        ui.label("no period-1 bounce at these numbers");
        return;
    };
    ui.monospace(format!(
        "θ* = {:.10} rad, v* = {:.10} m/s (Newton)",
        c.z_star[0], c.z_star[1]
    ));
    if let Some(z) = c.closed_z {
        ui.monospace(format!(
            "θ* = {:.10} rad, v* = {:.10} m/s (closed form), |Δ| = {:.1e}",
            z[0],
            z[1],
            (z[0] - c.z_star[0]).hypot(z[1] - c.z_star[1])
        ));
    }
    let fmt = |m: &[[f64; 2]]| {
        m.iter()
            .map(|m| format!("{:.6}{:+.6}i", m[0], m[1]))
            .collect::<Vec<_>>()
            .join(", ")
    };
    ui.monospace(format!("multipliers: {}", fmt(&c.multipliers)));
    ui.monospace(format!("closed form: {}", fmt(&c.closed_multipliers)));
    if let Some([fold, doubling]) = c.fold_and_doubling_m {
        ui.monospace(format!(
            "bounce from A = {:.3} mm, period doubling at {:.3} mm",
            fold * 1e3,
            doubling * 1e3
        ));
    }
    if !c.unphysical.is_empty() {
        ui.label(
            RichText::new(format!("NOT PHYSICAL: {}", c.unphysical.join("; ")))
                .color(crate::panel::WARN_COLOR),
        );
    }
    if let Some(dist) = frame.distances.last() {
        ui.monospace(format!("|z_k − z*| = {dist:.3e}"));
    }
}

/// The ball's views.
pub struct BallViews;

impl SystemViews for BallViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn controls(&self, p: Panel<'_>) {
        controls(p.ui, ball(p.snap), p.actions);
    }

    fn numbers(&self, ui: &mut egui::Ui, _model: &UiModel, snap: Option<&Snapshot>) {
        crate::panel::numbers_of(ui, snap, numbers);
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, _ppp: f32, title: &TitleFn) {
        if let Some(f) = ball(p.snap) {
            crate::panel::paint_titles(title, super::view::view_titles(f, layout));
        }
    }

    fn scene(&self, snap: &Snapshot, _opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<BallFrame>() {
            super::view::build_ball_scene(f, layout, out);
        }
    }

    fn step_help(&self) -> &'static str {
        "advance to the next impact, stop just before it; again: apply it"
    }

    fn reset_help(&self) -> &'static str {
        "R: restart just after an impact, the bounce's z* plus (δv, δθ)"
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the ball and its table",
                    "the table's top moves as s = A sin 2πft (dashed: its rest position); the ball flies on a parabola and, when it meets the table coming towards it, leaves with v+ = −e v− + (1 + e) ṡ.",
                ),
                (
                    "Bottom left — heights against time",
                    "the ball's height y(t) (green) and the table's s(t) (brown): each impact where they touch.",
                ),
                (
                    "Top right — the impact map",
                    "(θ, v) just after each impact: the live iterates (green) closing in on the bounce's z* (blue: Newton shooting; red: the closed form cos θ* = (1 − e) g T / (2 (1 + e) A ω), v* = gT/2).",
                ),
                (
                    "Bottom middle — multipliers",
                    "of the impact map at z*: by the variational equations with the saltation matrix (blue) and the closed-form Jacobian (red rings); their product is e².",
                ),
                (
                    "Bottom right — distance per impact",
                    "|z_k − z*| after each impact: on a straight line of slope log ρ once near the bounce.",
                ),
            ],
        );
    }
}
