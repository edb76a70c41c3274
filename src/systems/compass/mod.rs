//! The compass biped on a slope ψ: the passive walker (impacts by physics) and, in the
//! actuated scenario, the same walker with a hip torque stabilizing its gait by the hybrid
//! transverse LQR.

pub mod basin;
pub mod cli;
pub mod continuation;
mod cycle_view;
pub mod frame;
pub mod gait;
pub mod linearization;
mod live;
pub mod lqr;
pub mod model;
pub mod panel;
pub mod planner;
pub mod report;
pub mod sweep;
pub mod transverse;
pub mod transverse_report;
pub mod validity;
pub mod view;

pub use frame::{
    CompassFrame, ControllerView, GaitView, InnerJump, ReducedView, Sample, WalkerPose,
};
pub use live::{CompassConfig, CompassLive, DESCRIPTOR};

/// The registry's name of this system.
pub const ID: &str = "compass";
pub mod scenario;

use crate::seam::LiveSystem;
use crate::seam::{Builtin, Scenario, System, SystemConfigs};
use crate::seam::{ScenarioError, ScenarioFile};

/// The passive walker's menu entry.
pub const PASSIVE: Scenario = Scenario::new("compass");
/// The actuated walker's menu entry (the same system with its hip-torque controller).
pub const ACTUATED: Scenario = Scenario::new("compass-lqr");

/// The walker's masses, lengths, gravity and slope in one line (`orbitscope scenario check`).
pub fn describe_walker(p: &model::CompassParams) -> String {
    format!(
        "walker: m = {} kg, mH = {} kg, a = {} m, b = {} m, g = {} m/s², ψ = {} rad ({:.4}°)",
        p.leg_mass_kg,
        p.hip_mass_kg,
        p.a_m,
        p.b_m,
        p.gravity_m_s2,
        p.slope_rad,
        p.slope_rad.to_degrees()
    )
}

/// The compass in the registry.
pub struct Compass;

/// The registry's entry.
pub static SYSTEM: Compass = Compass;

impl System for Compass {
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

    fn describe(&self, scenario: Scenario, configs: &SystemConfigs) -> Vec<String> {
        let c: CompassConfig = configs.get();
        let mut lines = vec![describe_walker(&c.params)];
        if scenario == ACTUATED {
            let w = c.lqr_weights;
            lines.push(format!(
                "controller: {}, Q = diag({:?}), R = {}, |u| ≤ {} N·m",
                if c.controller_on { "on" } else { "off" },
                w.q,
                w.r,
                w.max_torque_nm
            ));
        }
        lines
    }

    fn set_perturbation(&self, text: &str, configs: &mut SystemConfigs) -> Result<(), String> {
        let d = scenario::parse_perturbation(text).map_err(|e| format!("{e:#}"))?;
        configs.update(|c: &mut CompassConfig| c.perturbation = d.into());
        Ok(())
    }

    fn params(&self, configs: &SystemConfigs) -> Vec<(&'static str, f64)> {
        scenario::walker_params(&configs.get::<CompassConfig>().params)
    }

    fn set_params(
        &self,
        values: &[(&str, f64)],
        configs: &mut SystemConfigs,
    ) -> Result<(), String> {
        scenario::set_walker_params_of(self, values, configs, |c: &mut CompassConfig| &mut c.params)
    }

    fn start(&self, scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem> {
        Box::new(CompassLive::new(&configs.get(), scenario == ACTUATED))
    }
}
