//! The lecture's toy hybrid system: θ̈ + θ = 0 on θ > 0, and at θ = 0 (reached with θ̇ < 0)
//! the reset θ̇+ = θ̇− sin θ̇−. Its cycles θ̇+ = 2πn + π/2 have the multiplier 1 and are
//! semi-stable: attracting from above, repelling below.

pub mod cli;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod planner;
pub mod scenario;
pub mod view;

pub use frame::{ToyCycleView, ToyFrame, ToySample};
pub use live::{DESCRIPTOR, MAX_CYCLE, ToySettings};

/// The registry's name of this system.
pub const ID: &str = "toy";

use crate::seam::LiveSystem;
use crate::seam::{Builtin, Scenario, System, SystemConfigs};
use crate::seam::{ScenarioError, ScenarioFile};

/// The toy's menu entry.
pub const SCENARIO: Scenario = Scenario::new(ID);

/// The toy in the registry.
pub struct Toy;

/// The registry's entry.
pub static SYSTEM: Toy = Toy;

impl System for Toy {
    fn id(&self) -> &'static str {
        ID
    }

    fn builtins(&self) -> &'static [Builtin] {
        &scenario::BUILTINS
    }

    fn read_scenario(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        configs: &mut SystemConfigs,
    ) -> Result<(), ScenarioError> {
        configs.set(scenario::read(file)?);
        Ok(())
    }

    fn describe(&self, _scenario: Scenario, configs: &SystemConfigs) -> Vec<String> {
        let t: ToySettings = configs.get();
        vec![format!(
            "toy: next to the cycle n = {} (dθ/dt+ = 2πn + π/2), started {:+} rad/s from it",
            t.cycle_n, t.perturbation_rad_s
        )]
    }

    fn set_perturbation(&self, text: &str, configs: &mut SystemConfigs) -> Result<(), String> {
        let d: f64 = text.trim().parse().map_err(|_| {
            format!("--perturb for the toy is one number δv in rad/s, got {text:?}")
        })?;
        let d = scenario::perturbation(d)
            .map_err(|allowed| format!("--perturb for the toy must be {allowed}, got {d}"))?;
        configs.update(|t: &mut ToySettings| t.perturbation_rad_s = d);
        Ok(())
    }

    fn start(&self, _scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem> {
        live::start(configs.get())
    }
}
