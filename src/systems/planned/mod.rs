//! The actuated compass walking a *planned* hybrid cycle: the lecture's planning with a
//! parametric constraint φ(θ, P) ([`crate::systems::compass::planner`]) gives one arc per
//! impact — one for a one-jump cycle, two for the limping (two-jump) cycle — and the walker
//! follows it under the computed hip torque that keeps q2 = φ_k(q1) on arc k.
//!
//! It shows what the passive gait cannot: F(γ−) against γ+ for every arc's surface Z_k (the
//! limping cycle's jump takes γ1− onto γ2+, off γ1+, by a computed distance), and the walker
//! walking back to its start after two different steps. The views are the compass's, drawn
//! from a [`crate::systems::compass::CompassFrame`] inside this system's [`PlannedFrame`].

pub mod cli;
pub mod config;
pub mod frame;
mod live;
pub mod panel;
mod plan;
pub mod scenario;

pub use config::{DESCRIPTOR, PlannedConfig};
pub use frame::{ArcGap, PlanView, PlannedFrame};
pub use plan::plan_view;

/// The registry's name of this system.
pub const ID: &str = "planned-compass";

use crate::seam::cycle::{params_of, set_params_of};
use crate::seam::{
    Builtin, Cycle, LiveSystem, Model, Returns, Scenario, ScenarioError, ScenarioFile,
};

/// The one-jump planned cycle's menu entry.
pub const ONE_JUMP: Scenario = Scenario::new("compass-planned");
/// The two-jump (limping) planned cycle's menu entry.
pub const TWO_JUMPS: Scenario = Scenario::new("compass-limping");

/// The number of jumps (arcs) of a menu entry's cycle.
pub fn jumps_of(scenario: Scenario) -> usize {
    if scenario == TWO_JUMPS { 2 } else { 1 }
}

/// The planned compass in the registry.
pub struct PlannedCompass;

/// The registry's entry.
pub static SYSTEM: PlannedCompass = PlannedCompass;

impl Model for PlannedCompass {
    type Config = PlannedConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &scenario::BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        c: &mut PlannedConfig,
    ) -> Result<(), ScenarioError> {
        *c = scenario::read(file)?;
        Ok(())
    }

    fn describe(&self, scenario: Scenario, c: &PlannedConfig) -> Vec<String> {
        vec![
            crate::systems::compass::describe_walker(&c.params),
            format!(
                "plan: {} jump(s), φ = {:?} of degree {}, step angle θ+ = {} rad, computed hip torque (kp = {}, kd = {})",
                jumps_of(scenario),
                c.basis,
                c.degree,
                c.step_rad,
                crate::systems::compass::planner::ConstraintTorque::KP,
                crate::systems::compass::planner::ConstraintTorque::KD
            ),
        ]
    }

    fn set_perturbation(&self, text: &str, c: &mut PlannedConfig) -> Result<(), String> {
        let d = crate::systems::compass::scenario::parse_perturbation(text)
            .map_err(|e| format!("{e:#}"))?;
        c.perturbation = d.into();
        Ok(())
    }

    fn params(&self, _scenario: Scenario, c: &PlannedConfig) -> Vec<(String, f64)> {
        params_of(c)
    }

    fn set_params(
        &self,
        _scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut PlannedConfig,
    ) -> Result<(), String> {
        set_params_of(ID, c, values)
    }

    fn cycle(&self, scenario: Scenario, c: &PlannedConfig) -> Option<Result<Cycle, String>> {
        Some(plan::cycle(c, jumps_of(scenario)))
    }

    fn returns(
        &self,
        scenario: Scenario,
        c: &PlannedConfig,
    ) -> Option<Result<Box<dyn Returns>, String>> {
        let r = plan::returns(c, jumps_of(scenario));
        Some(r.map(|r| Box::new(r) as Box<dyn Returns>))
    }

    fn start(&self, scenario: Scenario, c: PlannedConfig) -> Box<dyn LiveSystem> {
        live::start(&c, jumps_of(scenario))
    }
}
