//! A walking linkage's side panel and view overlays, generated from its description: the
//! slope, the perturbation of x*(0+) and the kick (one value per state component of however
//! many links the file has), the Numbers panel (the gait, the multipliers by two routes, the
//! distance to the gait), the views' titles and the 3-D camera.
//!
//! The controls read their values from the latest frame and send commands; they keep no state
//! of their own (the panel values are keyed by system, and two linkage files may have
//! different numbers of links).

use crate::panel::Panel;
use crate::render::draw::DrawList;
use crate::render::scene::SceneOptions;
use egui::RichText;

use super::frame::{LinkageFrame, MAX_LINKS};
use super::view::STATE_LABELS;
use crate::panel::{Picture, SystemViews, TitleFn};
use crate::panel::{
    UiAction, UiModel, axis_grid, basin_picture, basin_ready, basin_title, help_entries,
    orbit_camera, picture_switches, weight_sliders,
};
use crate::render::scene::{BASIN_PICTURE, Layout};
use crate::seam::{Command, Snapshot};

/// Starts per side of the app's basin (64²: about 0.3 s for the wheel on 2 cores).
pub const APP_BASIN_GRID: usize = 64;

/// The linkage's bottom-right pictures: the basin.
static PICTURES: [Picture; 1] = [basin_picture(APP_BASIN_GRID)];

/// Label of the slope field (the UI tests find it by this).
pub const SLOPE_LABEL: &str = "linkage slope ψ (deg)";
/// Range of the slope field, degrees (the linkage accepts |ψ| < 45°).
pub const SLOPE_RANGE_DEG: std::ops::RangeInclusive<f64> = -20.0..=20.0;

/// The pushes the panel offers a planned linkage: (button, impulse at the hip, N·s).
pub const PUSHES: [(&str, [f64; 2]); 3] = [
    ("push ← 10 N·s", [-10.0, 0.0]),
    ("push → 10 N·s", [10.0, 0.0]),
    ("push → 25 N·s", [25.0, 0.0]),
];

/// Label of the controller switch of a planned linkage (the window tests find it by this).
pub const LQR_LABEL: &str = "transverse LQR on";

/// The linkages' views.
pub struct LinkageViews;

fn linkage(snap: Option<&Snapshot>) -> Option<&LinkageFrame> {
    snap.and_then(|s| s.frame::<LinkageFrame>())
}

impl SystemViews for LinkageViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn settings(&self, p: Panel<'_>) {
        let (ui, snap, actions) = (p.ui, p.snap, p.actions);
        let Some(f) = linkage(snap) else {
            return;
        };
        let shown = f.slope_rad.to_degrees();
        let mut deg = shown;
        let changed = ui
            .horizontal(|ui| {
                let name = ui.label(SLOPE_LABEL);
                let r = ui
                    .add(
                        egui::DragValue::new(&mut deg)
                            .speed(0.01)
                            .range(SLOPE_RANGE_DEG)
                            .max_decimals(4)
                            .update_while_editing(false),
                    )
                    .labelled_by(name.id);
                // Each change re-solves the gait: on release of a drag or at the end of typing
                // (Enter, or the field left), not at every keystroke.
                (r.drag_stopped() || (r.changed() && !r.dragged())) && (deg - shown).abs() > 1e-12
            })
            .inner;
        if changed {
            actions.push(UiAction::Command(Command::SetSlope {
                slope_rad: deg.to_radians(),
            }));
        }
    }

    fn controls(&self, p: Panel<'_>) {
        let (ui, snap, actions) = (p.ui, p.snap, p.actions);
        let Some(f) = linkage(snap) else {
            return;
        };
        ui.separator();
        ui.label(RichText::new("Perturbation of x*(0+)").strong());
        let d = super::descriptor(f.dof);
        let mut v = f.perturbation.clone();
        v.resize(d.perturbation.len(), 0.0);
        if axis_grid(ui, "linkage perturbation", d.perturbation, &mut v) {
            actions.push(UiAction::Command(Command::SetPerturbation {
                dx: v.clone(),
            }));
        }
        ui.label(
            RichText::new("(at reset, lifted onto the post-strike section: the solved angle puts the trailing foot on the slope)")
                .small(),
        );
        ui.horizontal(|ui| {
            if ui
                .button("kick")
                .on_hover_text("add the perturbation to the current state now")
                .clicked()
            {
                actions.push(UiAction::Command(Command::Kick { dx: v.clone() }));
            }
            if ui.button("zero").clicked() {
                actions.push(UiAction::Command(Command::SetPerturbation {
                    dx: vec![0.0; v.len()],
                }));
            }
        });
        if let Some(c) = &f.control {
            controller(ui, c, actions);
        }
    }

    fn layer_switches(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        ui.checkbox(&mut model.scene.layers.footprints, "footprints");
        let ready = |_: &str| basin_ready(snap);
        picture_switches(ui, model, &PICTURES, ready, actions);
    }

    fn pictures(&self) -> &'static [Picture] {
        &PICTURES
    }

    fn axes<'a>(
        &self,
        model: &'a mut UiModel,
        snap: Option<&Snapshot>,
    ) -> Option<(&'static [&'static str], &'a mut [usize; 3])> {
        // The state's own components, 2 per link, and the choice kept for that many links.
        let dof = linkage(snap).map_or(MAX_LINKS, |f| f.dof);
        let (key, first) = super::view::axes_key(dof);
        let n = 2 * dof.clamp(1, MAX_LINKS);
        let axes = model.scene.axes.of_mut(key, first);
        Some((&STATE_LABELS[..n], axes))
    }

    fn numbers(&self, ui: &mut egui::Ui, _model: &UiModel, snap: Option<&Snapshot>) {
        crate::panel::numbers_of(ui, snap, numbers);
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn) {
        let (ui, model, snap) = (p.ui, p.model, p.snap);
        if let Some(f) = linkage(snap) {
            for (rect, text) in super::view::view_titles(f, layout) {
                if rect == layout.reduced && model.scene.shows(BASIN_PICTURE) {
                    title(&rect, basin_title(snap, "fell"));
                } else {
                    title(&rect, text);
                }
            }
        }
        orbit_camera(ui, model, layout, ppp);
    }

    fn step_help(&self) -> &'static str {
        "advance to the next foot strike, stop just before it; again: apply the impact map"
    }

    fn reset_help(&self) -> &'static str {
        "R: back to the gait's x*(0+) (plus the perturbation)"
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the mechanism",
                    "a robot derived from a [linkage] scenario file: each link a bar (root blue, then orange, green), the mass points as dark discs sized by mass, the named points red, the stance contact and the footprints on the slope. A planned linkage (torso-biped) draws its motors' torques as arcs at their joints (purple, teal; the arc's length ∝ |u| up to the limit, its arrow the direction).",
                ),
                (
                    "Bottom left — combined phase portrait",
                    "(q − kπ, q̇) of every link (k chosen on the gait, so a leg hanging down reads as its angle from the downward vertical): the cycle thin (blue root, pink, green), the live motion wide green, strikes dashed grey.",
                ),
                (
                    "Top right — the state in 3-D",
                    "on the chosen axes: cycle blue, its strike jump grey, x*(0+) red, live green; the post-strike section and the moving section where drawn. Drag to orbit, scroll to zoom.",
                ),
                (
                    "Bottom middle — multipliers",
                    "red by the variational equations and the saltation matrix (for a planned linkage: from the transverse monodromy), blue by central differences of the simulated return map (the walker's own return map).",
                ),
                (
                    "Bottom right — distance per strike",
                    "log10 |z − z*| on the post-strike section after each strike (green) against ρᵏ (dashed red).",
                ),
                (
                    "basin of the cycle (bottom right)",
                    "starts on the plane `orbitscope basin linkage` classifies — a slice of the post-strike section through z* on its two rates (±0.5 rad/s), or for the one-link wheel the stance's (q0, q̇0) plane — 64 × 64, up to 30 strikes: blue converged within 1e-6 (darker: fewer strikes), green another attractor (the wheel standing: at rest), red fell; black cross: the gait.",
                ),
                (
                    "Panel",
                    "the slope (re-solves the gait from the current one), the perturbation of x*(0+) per state component and the kick; a planned linkage's LQR switch (off: v = 0, unstable), hip pushes and Q, R. Open your own robot by typing its file in the 'open' field (orbitscope scenario dump rimless-wheel gives a start).",
                ),
                (
                    "The kneed walker",
                    "two impacts per step: the knee locks (knee strike, the shank and thigh then move as one) before the heel strikes; 'step' stops before each.",
                ),
            ],
        );
    }

    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<LinkageFrame>() {
            super::view::build_linkage_scene(f, snap.basin.as_deref(), opts, layout, out);
        }
    }
}

/// A planned linkage's controller: the switch, the pushes, the weights.
fn controller(ui: &mut egui::Ui, c: &super::frame::ControlView, actions: &mut Vec<UiAction>) {
    ui.separator();
    ui.label(RichText::new("Controller (hybrid transverse LQR)").strong());
    let mut want = c.lqr_on;
    if ui
        .checkbox(&mut want, LQR_LABEL)
        .on_hover_text("off: v = 0 — the torques that keep the constraint, no transverse feedback (the open loop is unstable: it drifts off and falls)")
        .changed()
    {
        actions.push(UiAction::Command(Command::SetController(want)));
    }
    ui.horizontal_wrapped(|ui| {
        for (label, impulse_ns) in PUSHES {
            if ui
                .button(label)
                .on_hover_text("an impulse at the hip now: δq̇ = M⁻¹ Jᵀ P")
                .clicked()
            {
                actions.push(UiAction::Command(Command::Push { impulse_ns }));
            }
        }
    });
    let d = &super::config::PLANNED;
    let mut q = c.report.weights.q.clone();
    let mut r = c.report.weights.r.clone();
    q.resize(d.q.len(), 1.0);
    r.resize(d.r.len(), 1.0);
    if weight_sliders(ui, d.q, &mut q) | weight_sliders(ui, d.r, &mut r) {
        actions.push(UiAction::Command(Command::SetGains { q, r }));
    }
    ui.label(
        RichText::new(
            "(Q also at the impact; a change re-solves the Riccati equation on the same cycle)",
        )
        .small(),
    );
}

/// The linkage's numbers.
fn numbers(ui: &mut egui::Ui, t_s: f64, f: &LinkageFrame) {
    ui.label(RichText::new("Numbers").strong());
    ui.monospace(format!(
        "t = {t_s:.3} s, strike {}, {} link{}",
        f.strikes,
        f.dof,
        if f.dof == 1 { "" } else { "s" }
    ));
    let Some(g) = &f.gait else {
        ui.label("no gait (see the status line)");
        return;
    };
    ui.monospace(format!("step T = {:.9} s", g.period_s));
    let x: Vec<String> = g.fixed_point.iter().map(|v| format!("{v:+.5}")).collect();
    ui.monospace(format!("x*(0+) = [{}]", x.join(", ")));
    ui.monospace(format!(
        "{} residual {:.1e}",
        if f.control.is_some() {
            "planning"
        } else {
            "Newton"
        },
        g.residual
    ));
    let fmt = |m: &[f64; 2]| {
        if m[1].abs() < 1e-12 {
            format!("{:+.6}", m[0])
        } else {
            format!("{:+.6} {:+.6}i", m[0], m[1])
        }
    };
    if let Some(c) = &f.control {
        ui.monospace(format!(
            "{}: zero dynamics δ²ψ = {:.6}",
            if c.lqr_on {
                "LQR on"
            } else {
                "LQR off (v = 0)"
            },
            c.report.zero_dynamics
        ));
        let u: Vec<String> = c
            .motors
            .iter()
            .map(|m| format!("{} {:+.1}", m.name, m.torque_nm))
            .collect();
        ui.monospace(format!("u = {} N·m", u.join(", ")));
    }
    let [first, second] = g.route_names;
    ui.monospace(format!("multipliers ({first}):"));
    for m in &g.multipliers {
        ui.monospace(format!("  {}", fmt(m)));
    }
    ui.monospace(format!("{second} agrees to {:.1e}", g.routes_distance));
    ui.monospace(format!(
        "ρ = {:.6} ({})",
        g.spectral_radius,
        if g.spectral_radius < 1.0 {
            "stable"
        } else {
            "unstable"
        }
    ));
    if let Some(d) = f.distances.last() {
        ui.monospace(format!("|z − z*| = {d:.3e}"));
    }
}
