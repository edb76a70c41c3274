//! The toy's cycle and return map in the terms every system shares: the cycle n of the
//! scenario (θ̇+ = 2πn + π/2, half a swing of the oscillator, T = π s) with its multiplier
//! P′(v*) = sin v* + v* cos v* = 1 in closed form ([`cycle`]), and the return map on
//! Γ+ = {θ = 0, θ̇ > 0} simulated reset after reset ([`ToyReturns`]) — what `simulate`,
//! scripts and the differences route walk (its one coordinate has no slice for a basin).

use nalgebra::Vector2;

use super::ToySettings;
use super::model::ToySystem;
use crate::dynamics::{HybridSim, HybridSystem, SimOptions};
use crate::seam::cycle::Trace;
use crate::seam::{Cycle, Returns, Route};

/// The integration tolerance of a return (as `simulate toy` by default).
const TOL: f64 = 1e-12;
/// A reset at or below this θ̇+ ends the motion (it dies out at θ = 0, or leaves θ ≥ 0).
const DIED_RAD_S: f64 = 1e-9;

/// The scenario's cycle: v* = 2πn + π/2, T = π, the multiplier 1 (semi-stable: P″ decides).
pub fn cycle(t: &ToySettings) -> Cycle {
    let v = ToySystem::cycle_velocity(t.cycle_n);
    Cycle {
        period_s: std::f64::consts::PI,
        start: vec![("theta_rad".into(), 0.0), ("dtheta_rad_s".into(), v)],
        multipliers: vec![[v.sin() + v * v.cos(), 0.0]],
        map: "the reset after each half swing, v ↦ v sin v".into(),
        route: Route::ClosedForm,
        unphysical: None,
    }
}

/// The toy's return map on Γ+, simulated.
pub struct ToyReturns {
    v_star: f64,
    tol: f64,
}

impl ToyReturns {
    /// About the scenario's cycle.
    pub fn new(t: &ToySettings) -> Self {
        Self {
            v_star: ToySystem::cycle_velocity(t.cycle_n),
            tol: TOL,
        }
    }

    /// The start (0, v) if it is one (v > 0).
    fn start(z: &[f64]) -> Option<Vector2<f64>> {
        z.first()
            .filter(|v| **v > 0.0 && v.is_finite())
            .map(|v| Vector2::new(0.0, *v))
    }
}

impl Returns for ToyReturns {
    fn coords(&self) -> Vec<String> {
        vec!["dv (rad/s)".into()]
    }
    fn fixed_point(&self) -> Vec<f64> {
        vec![self.v_star]
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        ([0, 0], [0.1, 0.1])
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let mut sim = HybridSim::new(
            &ToySystem,
            0.0,
            Self::start(z)?,
            SimOptions::with_tol(self.tol),
        )
        .ok()?;
        let ev = sim.advance(2.0 * std::f64::consts::PI).ok()??;
        (ev.post[1] > DIED_RAD_S).then(|| vec![ev.post[1]])
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn words(&self) -> crate::methods::basin::FateWords {
        crate::methods::basin::FateWords {
            caught: "converged",
            count: "resets",
            fell: "died out at θ = 0",
            unit: "reset",
            other: "another cycle",
        }
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (std::f64::consts::PI, 1.0)
    }
    fn what(&self) -> &'static str {
        "cycle"
    }
    fn state_names(&self) -> Vec<String> {
        vec!["theta_rad".into(), "dtheta_rad_s".into()]
    }
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<Trace> {
        let x0 = Self::start(z)?;
        let sim = SimOptions::with_tol(self.tol);
        let traced = crate::methods::poincare::trace(
            &ToySystem,
            x0,
            sim,
            2.0 * std::f64::consts::PI,
            1,
            dt,
            |_, _| Some(true),
        );
        let next = traced.end.filter(|x| x[1] > DIED_RAD_S).map(|x| vec![x[1]]);
        Some(Trace::of(traced, ToySystem.guards(), next))
    }
}
