//! The devil stick's return map in plain numbers ([`StickReturns`]): revolution after
//! revolution onto φ = 0 just after the contact reset, under the scenario's controller (the
//! transverse LQR, or the nominal forces when it is off) — what a walk of returns and a basin
//! take from any caller (`System::returns`), the same map `basin devil-stick` classifies.

use nalgebra::SVector;

use super::control::{
    BASIN_TOL, FATE_WORDS, SECTION_COORDS, StickController, StickMode, design_for, return_from,
};
use super::scenario::StickScenario;

/// The units of the section's coordinates (r, θ, ṙ, θ̇, φ̇).
pub const SECTION_UNITS: [&str; 5] = ["m", "rad", "m/s", "rad/s", "rad/s"];

/// The slice a basin of the stick varies unless told otherwise: kicks of φ̇ across (±1.5
/// rad/s) and of θ down (±0.3 rad), as `basin devil-stick` and the app by default.
pub const DEFAULT_SLICE: ([usize; 2], [f64; 2]) = ([4, 1], [1.5, 0.3]);

/// The stick's return map on φ = 0 through its planned cycle.
pub struct StickReturns {
    ctrl: StickController,
    mode: StickMode,
    z_star: SVector<f64, 5>,
    radius: f64,
    tol: f64,
}

impl StickReturns {
    /// Plans the scenario's cycle and designs its controller; the map is the closed loop's
    /// when the scenario's controller is on, the open loop's (u*(t), no feedback) when off.
    pub fn new(sc: &StickScenario) -> Result<Self, String> {
        let plan =
            super::propeller::plan_propeller(&sc.params, &sc.spec).map_err(|e| e.to_string())?;
        let ctrl = design_for(plan, sc.weights).map_err(|e| e.to_string())?;
        Ok(Self::of(ctrl, sc.controller_on))
    }

    /// The return map of the cycle `ctrl` was designed on: the closed loop's with
    /// `controller_on`, the open loop's without.
    pub fn of(ctrl: StickController, controller_on: bool) -> Self {
        let (mode, radius) = if controller_on {
            (StickMode::Controlled, ctrl.closed_loop_radius())
        } else {
            (StickMode::OpenLoop, ctrl.riccati.open_loop_radius())
        };
        use crate::methods::poincare::Section;
        let z_star = super::control::PhiZero.coords(&ctrl.start());
        Self {
            ctrl,
            mode,
            z_star,
            radius,
            tol: BASIN_TOL,
        }
    }
}

impl crate::seam::Returns for StickReturns {
    fn coords(&self) -> Vec<String> {
        SECTION_COORDS
            .iter()
            .zip(SECTION_UNITS)
            .map(|(n, u)| format!("{n} ({u})"))
            .collect()
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        DEFAULT_SLICE
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        (z.len() == 5)
            .then(|| SVector::<f64, 5>::from_column_slice(z))
            .and_then(|z| return_from(&self.ctrl, self.mode, &z, self.tol))
            .map(|z| z.as_slice().to_vec())
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn state_names(&self) -> Vec<String> {
        super::frame::SAMPLE_COLUMNS[1..7]
            .iter()
            .map(|s| s.to_string())
            .collect()
    }
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        (z.len() == 5).then(|| {
            let z = SVector::<f64, 5>::from_column_slice(z);
            super::control::trace_from(&self.ctrl, self.mode, &z, self.tol, dt)
        })
    }
    fn words(&self) -> crate::methods::basin::FateWords {
        FATE_WORDS
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (self.ctrl.plan.period_s, self.radius)
    }
    fn what(&self) -> &'static str {
        match self.mode {
            StickMode::Controlled => "propeller cycle under the LQR",
            StickMode::OpenLoop => "propeller cycle in open loop",
        }
    }
}
