//! The devil stick's propeller motion: a cycle planned in the friction cone, the contact
//! reset chosen by the controller, and the hybrid transverse LQR that stabilizes it.

pub mod cli;
pub mod config;
pub mod control;
pub mod cycle_view;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod propeller;
pub mod report;
pub mod returns;
pub mod scenario;
pub mod view;

pub use config::{DESCRIPTOR, StickConfig};
pub use frame::{StickControllerView, StickCycleView, StickFrame, StickSample};

/// The registry's name of this system.
pub const ID: &str = "devil-stick";

use crate::seam::cycle::{params_of, set_params_of};
use crate::seam::{Builtin, Cycle, LiveSystem, Model, Scenario, ScenarioError, ScenarioFile};

/// The devil stick's menu entry.
pub const SCENARIO: Scenario = Scenario::new(ID);

/// The devil stick in the registry.
pub struct DevilStick;

/// The registry's entry.
pub static SYSTEM: DevilStick = DevilStick;

impl Model for DevilStick {
    type Config = StickConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &scenario::BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        c: &mut StickConfig,
    ) -> Result<(), ScenarioError> {
        c.scenario = scenario::read(file)?;
        Ok(())
    }

    fn describe(&self, _scenario: Scenario, c: &StickConfig) -> Vec<String> {
        let s = c.scenario;
        let (p, sp, w) = (s.params, s.spec, s.weights);
        vec![
            format!(
                "stick: m = {} kg, L = {} m, ρ = {} m, μ = {}, g = {} m/s²",
                p.mass_kg, p.length_m, p.hand_radius_m, p.friction_coeff, p.gravity_m_s2
            ),
            format!(
                "propeller: T = {} s, radius {} m at {:.1}°, d0 guess {} m, {} harmonics, {} evaluations",
                sp.period_s,
                sp.shape.radius_m,
                sp.shape.angle_rad.to_degrees(),
                sp.contact_offset_guess_m,
                sp.search_harmonics,
                sp.search_evaluations
            ),
            format!(
                "controller: {}, Q = diag({:?}), R = diag({:?}), {} N ≤ Fn ≤ {} N",
                if s.controller_on { "on" } else { "off" },
                w.q,
                w.r,
                w.min_normal_n,
                w.max_normal_n
            ),
        ]
    }

    fn set_perturbation(&self, text: &str, c: &mut StickConfig) -> Result<(), String> {
        let d = scenario::perturbation(Some(text)).map_err(|e| format!("{e:#}"))?;
        c.perturbation = [d.r_m, d.theta_rad, d.dr_m_s, d.dtheta_rad_s, d.dphi_rad_s];
        Ok(())
    }

    fn params(&self, _scenario: Scenario, c: &StickConfig) -> Vec<(String, f64)> {
        params_of(&c.scenario)
    }

    fn set_params(
        &self,
        _scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut StickConfig,
    ) -> Result<(), String> {
        set_params_of(ID, &mut c.scenario, values)
    }

    fn cycle(&self, _scenario: Scenario, c: &StickConfig) -> Option<Result<Cycle, String>> {
        Some(report::cycle(&c.scenario))
    }

    fn returns(
        &self,
        _scenario: Scenario,
        c: &StickConfig,
    ) -> Option<Result<Box<dyn crate::seam::Returns>, String>> {
        Some(returns::StickReturns::new(&c.scenario).map(|r| Box::new(r) as _))
    }

    /// The propeller cycle's transverse linearization on the PFL inputs v = (ÿ1, ÿ2).
    fn transverse(
        &self,
        _scenario: Scenario,
        c: &StickConfig,
    ) -> Option<Result<crate::seam::Transverse, String>> {
        let ctrl = designed(&c.scenario, None);
        Some(ctrl.map(|(ctrl, w)| {
            crate::seam::Transverse::of(
                &control::lqr_problem(&ctrl.linearization, &w),
                &ctrl.riccati.open_loop_monodromy,
                &TRANSVERSE_COORDS,
                &INPUTS,
            )
        }))
    }

    /// The transverse LQR on the propeller cycle (Q also at the reset).
    fn lqr(
        &self,
        _scenario: Scenario,
        c: &StickConfig,
        ask: &crate::seam::LqrAsk,
    ) -> Option<Result<crate::seam::Lqr, String>> {
        Some(
            ask.check(5, 2)
                .and_then(|()| designed(&c.scenario, Some(ask)))
                .map(|(ctrl, w)| {
                    crate::seam::Lqr::of(
                        &control::lqr_problem(&ctrl.linearization, &w),
                        &ctrl.riccati,
                        &TRANSVERSE_COORDS,
                        &INPUTS,
                    )
                }),
        )
    }

    fn start(&self, _scenario: Scenario, c: StickConfig) -> Box<dyn LiveSystem> {
        live::start(&c)
    }
}

/// x⊥ = [I, y1, y2, ẏ1, ẏ2] of the stick's transverse linearization.
const TRANSVERSE_COORDS: [&str; 5] = [
    "I (rad²/s²)",
    "y1 (m)",
    "y2 (rad)",
    "dy1 (m/s)",
    "dy2 (rad/s)",
];
/// Its inputs after the partial feedback linearization.
const INPUTS: [&str; 2] = ["v1 = ÿ1 (m/s²)", "v2 = ÿ2 (rad/s²)"];

/// The scenario's cycle planned and its controller designed with the weights `ask` asks for
/// (Q also at the reset; the scenario's own without).
fn designed(
    sc: &scenario::StickScenario,
    ask: Option<&crate::seam::LqrAsk>,
) -> Result<(control::StickController, control::StickLqrWeights), String> {
    let mut w = sc.weights;
    if let Some(q) = ask.and_then(|a| a.q.as_ref()) {
        w.q = std::array::from_fn(|k| q[k]);
        w.q_jump = w.q;
    }
    if let Some(r) = ask.and_then(|a| a.r.as_ref()) {
        w.r = std::array::from_fn(|k| r[k]);
    }
    let plan = propeller::plan_propeller(&sc.params, &sc.spec).map_err(|e| e.to_string())?;
    let ctrl = control::design_for(plan, w).map_err(|e| e.to_string())?;
    Ok((ctrl, w))
}
