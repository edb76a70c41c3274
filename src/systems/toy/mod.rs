//! The lecture's toy hybrid system: θ̈ + θ = 0 on θ > 0, and at θ = 0 (reached with θ̇ < 0)
//! the reset θ̇+ = θ̇− sin θ̇−. Its cycles θ̇+ = 2πn + π/2 have the multiplier 1 and are
//! semi-stable: attracting from above, repelling below.

pub mod cli;
pub mod config;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod planner;
pub mod returns;
pub mod scenario;
pub mod view;

pub use config::{DESCRIPTOR, MAX_CYCLE, ToySettings};
pub use frame::{ToyCycleView, ToyFrame, ToySample};

/// The registry's name of this system.
pub const ID: &str = "toy";

use crate::seam::{Builtin, LiveSystem, Model, Scenario, ScenarioError, ScenarioFile};

/// The toy's menu entry.
pub const SCENARIO: Scenario = Scenario::new(ID);

/// The toy in the registry.
pub struct Toy;

/// The registry's entry.
pub static SYSTEM: Toy = Toy;

impl Model for Toy {
    type Config = ToySettings;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &scenario::BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        t: &mut ToySettings,
    ) -> Result<(), ScenarioError> {
        *t = scenario::read(file)?;
        Ok(())
    }

    fn describe(&self, _scenario: Scenario, t: &ToySettings) -> Vec<String> {
        vec![format!(
            "toy: next to the cycle n = {} (dθ/dt+ = 2πn + π/2), started {:+} rad/s from it",
            t.cycle_n, t.perturbation_rad_s
        )]
    }

    fn set_perturbation(&self, text: &str, t: &mut ToySettings) -> Result<(), String> {
        let d: f64 = text.trim().parse().map_err(|_| {
            format!("--perturb for the toy is one number δv in rad/s, got {text:?}")
        })?;
        let d = scenario::perturbation(d)
            .map_err(|allowed| format!("--perturb for the toy must be {allowed}, got {d}"))?;
        t.perturbation_rad_s = d;
        Ok(())
    }

    fn cycle(
        &self,
        _scenario: Scenario,
        t: &ToySettings,
    ) -> Option<Result<crate::seam::Cycle, String>> {
        Some(Ok(returns::cycle(t)))
    }

    fn returns(
        &self,
        _scenario: Scenario,
        t: &ToySettings,
    ) -> Option<Result<Box<dyn crate::seam::Returns>, String>> {
        Some(Ok(Box::new(returns::ToyReturns::new(t))))
    }

    fn start(&self, _scenario: Scenario, t: ToySettings) -> Box<dyn LiveSystem> {
        live::start(t)
    }
}
