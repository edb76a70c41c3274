//! The devil stick's published state: plain data for its views (the stick, its planned cycle,
//! the controller, the forces, the history).

use crate::table::CsvTable;
use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use crate::seam::SystemFrame;
use crate::seam::interpolate;
use crate::systems::devil_stick::model::StickParams;

/// The first columns of the stick's CSV tables: time, state (r, θ, φ, ṙ, θ̇, φ̇) and the hand's
/// forces (Ft, Fn), with units.
pub const SAMPLE_COLUMNS: [&str; 9] = [
    "t_s",
    "r_m",
    "theta_rad",
    "phi_rad",
    "dr_m_s",
    "dtheta_rad_s",
    "dphi_rad_s",
    "ft_n",
    "fn_n",
];

/// One point of the devil stick's history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickSample {
    /// Simulation time, s.
    pub t_s: f64,
    /// State (r, θ, φ, ṙ, θ̇, φ̇), m, rad, rad, m/s, rad/s, rad/s.
    pub x: [f64; 6],
    /// Applied hand force (Ft, Fn), N.
    pub force_n: [f64; 2],
    /// The controller wanted a force outside the friction cone (it was clipped).
    pub clipped: bool,
    /// |x⊥| with I scaled (see `propeller_control::scaled_norm`).
    pub transverse_norm: f64,
    /// True for the first sample after a contact reset (φ jumped from 2π to 0).
    pub after_reset: bool,
}

/// The planned propeller cycle, sampled uniformly in φ ∈ [0, 2π].
#[derive(Clone, Debug, PartialEq)]
pub struct StickCycleView {
    /// Revolution period T, s.
    pub period_s: f64,
    /// φ̇*(0), rad/s.
    pub spin0_rad_s: f64,
    /// Contact point at φ = 0, m.
    pub contact_offset_m: f64,
    /// Largest residual of the cycle conditions.
    pub residual: f64,
    /// Smallest friction-cone margin along the cycle, rad.
    pub min_margin_rad: f64,
    /// Cone half-angle atan μ, rad.
    pub cone_half_angle_rad: f64,
    /// Smallest and largest nominal normal force, N.
    pub normal_range_n: [f64; 2],
    /// Nominal (Ft, Fn) at the samples, N.
    pub forces_n: Vec<[f64; 2]>,
    /// x*(φ) at the samples.
    pub cycle: Vec<[f64; 6]>,
    /// The nominal closed-loop field at the samples.
    pub cycle_field: Vec<[f64; 6]>,
    /// The stick's points (centre of mass, ends, contact, hand) at the samples, m.
    pub points: Vec<[[f64; 2]; 5]>,
}

impl StickCycleView {
    /// The cycle and its field interpolated at φ (clamped to [0, 2π]).
    pub fn at_phi(&self, phi_rad: f64) -> ([f64; 6], [f64; 6]) {
        interpolate(
            &self.cycle,
            &self.cycle_field,
            phi_rad / std::f64::consts::TAU,
        )
    }
}

/// The devil stick's hybrid transverse LQR, as shown in the panels.
#[derive(Clone, Debug, PartialEq)]
pub struct StickControllerView {
    /// diag(Q) on x⊥ = [I, y1, y2, ẏ1, ẏ2].
    pub q: [f64; 5],
    /// diag(R) on v = (ÿ1, ÿ2).
    pub r: [f64; 2],
    /// Open-loop transverse multipliers (re, im).
    pub open_loop_multipliers: Vec<[f64; 2]>,
    /// Closed-loop transverse multipliers (re, im), linear prediction.
    pub closed_loop_multipliers: Vec<[f64; 2]>,
    /// Largest closed-loop modulus.
    pub closed_loop_radius: f64,
    /// Periods the Riccati sweep took to become periodic.
    pub riccati_periods: usize,
    /// Wall-clock time of the design, ms.
    pub design_ms: f64,
    /// The closed loop from the default perturbation: the fraction of its samples clipped
    /// into the friction cone.
    pub saturated_fraction: f64,
    /// Set when that run saturates or drops the stick (the linear ρ then misleads).
    pub saturation_warning: Option<String>,
}

/// Everything the devil-stick views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct StickFrame {
    /// The stick.
    pub params: StickParams,
    /// The planned cycle (None when planning failed).
    pub cycle: Option<Arc<StickCycleView>>,
    /// The controller (None when the design failed).
    pub controller: Option<Arc<StickControllerView>>,
    /// Whether the feedback is applied (else the nominal forces are replayed).
    pub controller_on: bool,
    /// Current state (r, θ, φ, ṙ, θ̇, φ̇).
    pub state: [f64; 6],
    /// Centre of mass, end at +L/2, end at −L/2, contact point, hand-stick centre, m.
    pub points: [[f64; 2]; 5],
    /// The same points of the cycle's state at the current φ (the "ghost").
    pub nominal_points: [[f64; 2]; 5],
    /// Applied hand force (Ft, Fn), N.
    pub force_n: [f64; 2],
    /// Force the controller wanted before the friction-cone clipping, N.
    pub wanted_force_n: [f64; 2],
    /// x⊥ = [I, y1, y2, ẏ1, ẏ2] now.
    pub transverse: [f64; 5],
    /// Its scaled norm.
    pub transverse_norm: f64,
    /// Revolutions since the last reset.
    pub revolution: usize,
    /// Time since the last contact reset, s.
    pub time_since_reset_s: f64,
    /// Recent samples, oldest first.
    pub history: Vec<StickSample>,
    /// The perturbation (δr, δθ, δṙ, δθ̇, δφ̇) added to x*(0) at every reset.
    pub perturbation: [f64; 5],
    /// True after a drop.
    pub dropped: bool,
    /// The cycle is still being planned (on its own thread).
    pub planning: bool,
}

impl SystemFrame for StickFrame {
    fn events(&self) -> usize {
        self.revolution
    }
    fn stopped(&self) -> bool {
        self.dropped
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        let p = &self.points;
        vec![
            ("centre_of_mass", p[0]),
            ("end_a", p[1]),
            ("end_b", p[2]),
            ("contact", p[3]),
            ("hand", p[4]),
        ]
        .into_iter()
        .map(|(name, p)| (name.to_string(), p))
        .collect()
    }
    /// [`SAMPLE_COLUMNS`], then `transverse_norm,clipped,after_reset`.
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let header = [
            &SAMPLE_COLUMNS[..],
            &["transverse_norm", "clipped", "after_reset"],
        ]
        .concat();
        let mut t = CsvTable::new(w, &header)?;
        for s in &self.history {
            t.row((
                s.t_s,
                s.x,
                s.force_n,
                s.transverse_norm,
                u8::from(s.clipped),
                u8::from(s.after_reset),
            ))?;
        }
        t.finish().map(|_| ())
    }
    fn probe(&self) -> serde_json::Value {
        serde_json::json!({ "stick": {
            "state": self.state,
            "revolution": self.revolution,
            "time_since_reset_s": self.time_since_reset_s,
            "dropped": self.dropped,
            "planning": self.planning,
            "controller_on": self.controller_on,
            "perturbation": self.perturbation,
            "history_len": self.history.len(),
            "controller": self.controller.as_ref().map(|c| serde_json::json!({
                "q": c.q,
                "r": c.r,
                "closed_loop_radius": c.closed_loop_radius,
                "saturation_warning": c.saturation_warning,
            })),
        }})
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}
