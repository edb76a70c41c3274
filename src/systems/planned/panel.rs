//! The planned compass's side panel and view overlays: the perturbation and kick, the layer
//! switches, the plan's numbers (arcs, residual, where each jump lands against γ+, the
//! multipliers by two routes) and the views' titles. The views themselves are the compass's.

use crate::panel::Panel;
use crate::render::draw::DrawList;
use crate::render::scene::SceneOptions;
use egui::RichText;

use super::DESCRIPTOR;
use super::frame::PlannedFrame;
use crate::panel::{Picture, SystemViews, TitleFn};
use crate::panel::{
    UiModel, basin_picture, basin_ready, basin_title, help_entries, orbit_camera, picture_switches,
};
use crate::render::scene::BASIN_PICTURE;
use crate::render::scene::Layout;
use crate::seam::Snapshot;
use crate::systems::compass::panel::{EQUAL_SCALES_LABEL, Z_SURFACE_LABEL, perturbation_controls};
use crate::systems::compass::view::{
    CONSTRAINT_PICTURE, DEFAULT_AXES, STATE_LABELS, TRANSVERSE_PICTURE, build_compass_scene,
};

/// Starts per side of the app's basin of the planned cycle (32²: about 9 s on 2 cores, every
/// start walked under the computed torque).
pub const APP_BASIN_GRID: usize = 32;

/// The bottom-right pictures: every arc's constraint, x⊥ against t, and the basin.
static PICTURES: [Picture; 3] = [
    Picture {
        name: CONSTRAINT_PICTURE,
        label: "constraints q2 = φk(q1) (bottom right)",
        hover: "the configuration plane: each arc's planned constraint, γ± where it meets Γ±, the impacts' leg swaps, and the live motion",
        request: None,
    },
    Picture {
        name: TRANSVERSE_PICTURE,
        label: "x⊥ = [I, y, ẏ] against t (bottom right)",
        hover: "the transverse coordinates about the current arc's constraint: kick the walker and watch the computed torque pull y, ẏ back while I (the zero dynamics) settles by the cycle's own multiplier",
        request: None,
    },
    basin_picture(APP_BASIN_GRID),
];

/// Title prefix of the Numbers panel's line with the jumps' distances (the tests find it).
pub const GAP_LABEL: &str = "|F(γk−) − γk+|";

fn planned(snap: Option<&Snapshot>) -> Option<&PlannedFrame> {
    snap.and_then(|s| s.frame::<PlannedFrame>())
}

/// The planned compass's views.
pub struct PlannedViews;

impl SystemViews for PlannedViews {
    fn id(&self) -> &'static str {
        super::ID
    }

    fn controls(&self, p: Panel<'_>) {
        let (ui, model, actions) = (p.ui, p.model, p.actions);
        perturbation_controls(
            ui,
            model,
            &DESCRIPTOR,
            "Perturbation of the cycle's start",
            actions,
        );
    }

    fn layer_switches(&self, p: Panel<'_>) {
        let (ui, model, snap, actions) = (p.ui, p.model, p.snap, p.actions);
        let l = &mut model.scene.layers;
        ui.checkbox(&mut l.arrows, "normal m+ and field f*(0)");
        ui.checkbox(&mut l.footprints, "footprints");
        ui.checkbox(&mut l.z_surface, Z_SURFACE_LABEL)
            .on_hover_text("each arc's constraint surface Z_k about the cycle, γk± = Z_k ∩ Γ± and the impact's image F(γk−): on γk+ for one jump, on the next arc's γ+ (off its own) for the limping cycle");
        ui.checkbox(&mut l.equal_scales, EQUAL_SCALES_LABEL);
        let ready = |name: &str| name != BASIN_PICTURE || basin_ready(snap);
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
        // The compass's views read the compass's axes.
        Some((
            &STATE_LABELS,
            model
                .scene
                .axes
                .of_mut(crate::systems::compass::ID, DEFAULT_AXES),
        ))
    }

    fn numbers(&self, ui: &mut egui::Ui, model: &UiModel, snap: Option<&Snapshot>) {
        ui.label(RichText::new("Numbers").strong());
        let Some(f) = planned(snap) else {
            ui.label("no data yet");
            return;
        };
        if f.planning {
            ui.label("planning the cycle…");
        }
        if let Some(e) = &f.plan_error {
            ui.label(format!("no plan: {e}"));
        }
        let Some(p) = &f.plan else {
            return;
        };
        let t = snap.map_or(0.0, |s| s.t_s);
        ui.monospace(format!(
            "t = {t:.3} s, step {}, arc {} of {}",
            f.walker.step_index,
            f.arc + 1,
            f.jumps
        ));
        ui.monospace(format!(
            "plan: residual {:.1e} ({} iterations{})",
            p.cycle.residual,
            p.cycle.iterations,
            if model.show_timings {
                format!(", {:.0} ms", p.plan_ms)
            } else {
                String::new()
            }
        ));
        for (k, a) in p.cycle.arcs.iter().enumerate() {
            let b = a.boundary;
            ui.monospace(format!(
                "arc {}: θ+ {:+.4}, θ− {:+.4}, dθ+ {:+.4}, dθ− {:+.4}",
                k + 1,
                b[0],
                b[1],
                b[2],
                b[3]
            ));
            ui.monospace(format!(
                "       {:.4} s, max |u| {:.1} N·m",
                a.duration_s, a.max_torque_nm
            ));
        }
        let own: Vec<String> = p
            .gaps
            .iter()
            .map(|g| format!("{:.2e}", g.own_gamma_plus))
            .collect();
        let next: Vec<String> = p
            .gaps
            .iter()
            .map(|g| format!("{:.2e}", g.next_gamma_plus))
            .collect();
        ui.monospace(format!("{GAP_LABEL} = [{}]", own.join(", ")));
        ui.monospace(format!("|F(γk−) − γ(k+1)+| = [{}]", next.join(", ")));
        ui.monospace(format!(
            "return after the cycle: {:.1e} (T = {:.4} s)",
            p.cycle.simulated_return_error, p.gait.period_s
        ));
        let m: Vec<String> = p
            .multipliers
            .iter()
            .map(|m| {
                if m[1].abs() > 1e-9 {
                    format!("{:+.4}{:+.4}i", m[0], m[1])
                } else {
                    format!("{:+.4}", m[0])
                }
            })
            .collect();
        ui.monospace(format!("multipliers (closed loop): {}", m.join(", ")));
        ui.monospace(format!(
            "zero dynamics ∏ δ²Ψ = {:+.6}",
            p.zero_dynamics_multiplier
        ));
    }

    fn overlays(&self, p: Panel<'_>, layout: &Layout, ppp: f32, title: &TitleFn) {
        let (ui, model, snap) = (p.ui, p.model, p.snap);
        let f = planned(snap);
        let u = f
            .and_then(|f| f.walker.history.last())
            .map_or(0.0, |h| h.torque_nm);
        let (arc, jumps) = f.map_or((0, 1), |f| (f.arc, f.jumps));
        let slope = f.map_or(0.0, |f| f.walker.params.slope_rad.to_degrees());
        title(
            &layout.mechanism,
            format!(
                "planned compass on ψ = {slope:.3}°, arc {} of {jumps}, hip torque {u:+.1} N·m",
                arc + 1
            ),
        );
        title(&layout.phase, "combined phase portrait".to_string());
        let a = model
            .scene
            .axes
            .of(crate::systems::compass::ID, DEFAULT_AXES);
        title(
            &layout.section3d,
            format!(
                "Γ±, Z_k in ({}, {}, {})",
                STATE_LABELS[a[0]], STATE_LABELS[a[1]], STATE_LABELS[a[2]]
            ),
        );
        title(
            &layout.multipliers,
            "multipliers of the closed loop".to_string(),
        );
        let bottom = if model.scene.shows(BASIN_PICTURE) {
            basin_title(snap, "fell")
        } else if model.scene.shows(CONSTRAINT_PICTURE) {
            "constraints q2 = φk(q1)".to_string()
        } else if model.scene.shows(TRANSVERSE_PICTURE) {
            "x⊥ = [I, y, ẏ] against t".to_string()
        } else {
            let i = f
                .and_then(|f| f.walker.integral)
                .map_or(String::new(), |i| format!(", I = {i:+.4}"));
            format!("reduced dynamics of the arcs{i}")
        };
        title(&layout.reduced, bottom);
        orbit_camera(ui, model, layout, ppp);
    }

    fn scene(&self, snap: &Snapshot, opts: &SceneOptions, layout: &Layout, out: &mut DrawList) {
        if let Some(f) = snap.frame::<PlannedFrame>() {
            build_compass_scene(&f.walker, snap.basin.as_deref(), opts, layout, out);
        }
    }

    fn reset_help(&self) -> &'static str {
        "R: back to the planned cycle's start (plus the perturbation)"
    }

    fn panel_values(&self, configs: &crate::seam::SystemConfigs) -> crate::panel::PanelValues {
        let c: super::PlannedConfig = configs.get();
        crate::panel::PanelValues {
            perturbation: c.perturbation.to_vec(),
            ..Default::default()
        }
    }

    fn help(&self, ui: &mut egui::Ui) {
        help_entries(
            ui,
            &[
                (
                    "Top left — the walker",
                    "the actuated compass on its planned cycle: a hip torque computed to keep q2 = φk(q1) on arc k (ÿ = −400 y − 40 ẏ); the title shows the arc and the torque. compass-limping alternates two different steps.",
                ),
                (
                    "Bottom left — combined phase portrait",
                    "the planned cycle's (q1, q̇1) blue and (q2, q̇2) pink, every jump dashed grey (two for the limping cycle), the live trail green.",
                ),
                (
                    "Top right — Γ±, Z_k in 3-D",
                    "the cycle in three of (q1, q̇1, q2, q̇2); with 'surface Z and γ±': each arc's surface Z_k = {q = φk(θ), q̇ = φk′(θ) θ̇} (purple), γk+ red and γk− orange, and the jump's image F(γk−) dashed — on γk+ for one jump, on the other arc's γ+ for the limping cycle, off its own by |F(γk−) − γk+| (Numbers).",
                ),
                (
                    "Bottom middle — multipliers",
                    "the closed loop's multipliers on Γ+ (central differences of the simulated return map over the whole cycle): one is the zero dynamics' ∏ δk² Ψk (Numbers: the second route), the others belong to y, ẏ and are ≈ 0 under the stiff computed torque.",
                ),
                (
                    "Bottom right — reduced dynamics",
                    "the (θ, dθ/dt) plane: arc 1's level sets I = c, every arc's planned curve (arc 2 pink) and its γ± lines, the jumps dashed, the live motion green.",
                ),
                (
                    "constraints q2 = φk(q1) (bottom right)",
                    "each arc's planned constraint in the configuration plane with γ± and the leg swap at the impacts.",
                ),
                (
                    "x⊥ = [I, y, ẏ] against t (bottom right)",
                    "the transverse coordinates about the current arc's constraint.",
                ),
                (
                    "basin of the cycle (bottom right)",
                    "starts on the slice of Γ+ that `orbitscope basin --scenario compass-planned` classifies — the rates (q̇1 ± 0.5, q̇2 ± 2 rad/s) just after the strike — 32 × 32, each walked under the computed torque up to 50 steps: blue converged within 1e-6 (darker: fewer steps), red fell; black cross: the cycle.",
                ),
            ],
        );
    }
}
