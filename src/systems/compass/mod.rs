//! The compass biped on a slope ψ: the passive walker (impacts by physics) and, in the
//! actuated scenario, the same walker with a hip torque stabilizing its gait by the hybrid
//! transverse LQR.

pub mod basin;
pub mod cli;
pub mod config;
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

pub use config::{CompassConfig, DESCRIPTOR};
pub use frame::{
    CompassFrame, ControllerView, GaitView, InnerJump, ReducedView, Sample, WalkerPose,
};

/// The registry's name of this system.
pub const ID: &str = "compass";
pub mod scenario;

use crate::seam::cycle::{params_of, set_params_of};
use crate::seam::{Builtin, Cycle, LiveSystem, Model, Scenario, ScenarioError, ScenarioFile};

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

impl Model for Compass {
    type Config = CompassConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &scenario::BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        c: &mut CompassConfig,
    ) -> Result<(), ScenarioError> {
        *c = scenario::read(file)?;
        Ok(())
    }

    fn describe(&self, scenario: Scenario, c: &CompassConfig) -> Vec<String> {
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

    fn set_perturbation(&self, text: &str, c: &mut CompassConfig) -> Result<(), String> {
        let d = scenario::parse_perturbation(text).map_err(|e| format!("{e:#}"))?;
        c.perturbation = d.into();
        Ok(())
    }

    fn params(&self, _scenario: Scenario, c: &CompassConfig) -> Vec<(String, f64)> {
        params_of(&c.params)
    }

    fn set_params(
        &self,
        _scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut CompassConfig,
    ) -> Result<(), String> {
        set_params_of(ID, &mut c.params, values)
    }

    fn cycle(&self, scenario: Scenario, c: &CompassConfig) -> Option<Result<Cycle, String>> {
        Some(cycle(c, scenario == ACTUATED && c.controller_on))
    }

    /// The gait's hybrid transverse linearization with the hip torque as input (both entries:
    /// the passive walker has the motor, switched off).
    fn transverse(
        &self,
        _scenario: Scenario,
        c: &CompassConfig,
    ) -> Option<Result<crate::seam::Transverse, String>> {
        Some(transverse_of(c))
    }

    /// The hip-torque LQR designed on the gait (Q also at the impact, as the app's sliders).
    fn lqr(
        &self,
        _scenario: Scenario,
        c: &CompassConfig,
        ask: &crate::seam::LqrAsk,
    ) -> Option<Result<crate::seam::Lqr, String>> {
        Some(lqr_of(c, ask))
    }

    fn returns(
        &self,
        scenario: Scenario,
        c: &CompassConfig,
    ) -> Option<Result<Box<dyn crate::seam::Returns>, String>> {
        let controller = (scenario == ACTUATED && c.controller_on).then_some(c.lqr_weights);
        Some(
            basin::CompassReturns::new(&c.params, controller)
                .map(|r| Box::new(r) as Box<dyn crate::seam::Returns>),
        )
    }

    fn start(&self, scenario: Scenario, c: CompassConfig) -> Box<dyn LiveSystem> {
        live::start(&c, scenario == ACTUATED)
    }
}

/// x⊥ = [I, y, ẏ] of the compass's transverse linearization.
const TRANSVERSE_COORDS: [&str; 3] = ["I (rad²/s²)", "y (rad)", "dy (rad/s)"];
/// Its input.
const HIP_TORQUE: [&str; 1] = ["hip torque (N·m)"];

/// The gait's transverse linearization at the design's samples.
fn transverse_of(c: &CompassConfig) -> Result<crate::seam::Transverse, String> {
    let gait = gait::find_gait_cold(&c.params, &gait::GaitOptions::default())
        .map_err(|e| e.to_string())?;
    let model = model::CompassBiped::new(c.params).map_err(|e| e.to_string())?;
    let vhc = transverse::CycleVhc::from_gait(&model, &gait).map_err(|e| e.to_string())?;
    let tl = transverse::transverse_linearization(&model, &gait, &vhc, lqr::LQR_SAMPLES)
        .map_err(|e| e.to_string())?;
    let problem = lqr::lqr_problem(&tl, &c.lqr_weights);
    Ok(crate::seam::Transverse::of(
        &problem,
        &tl.monodromy_post,
        &TRANSVERSE_COORDS,
        &HIP_TORQUE,
    ))
}

/// The hip-torque LQR on the gait with the weights asked for (the scenario's without).
fn lqr_of(c: &CompassConfig, ask: &crate::seam::LqrAsk) -> Result<crate::seam::Lqr, String> {
    ask.check(3, 1)?;
    let mut w = c.lqr_weights;
    if let Some(q) = &ask.q {
        w.q = [q[0], q[1], q[2]];
        w.q_jump = w.q;
    }
    if let Some(r) = &ask.r {
        w.r = r[0];
    }
    let d = lqr::design(&c.params, w).map_err(|e| e.to_string())?;
    Ok(crate::seam::Lqr::of(
        &lqr::lqr_problem(&d.linearization, &w),
        &d.riccati,
        &TRANSVERSE_COORDS,
        &HIP_TORQUE,
    ))
}

/// The walker's period-1 gait (Newton shooting from cold) with its physics checked; with
/// `controlled`, the multipliers of the hip-torque LQR's closed loop (its transverse
/// linearization's), else the passive step's.
fn cycle(c: &CompassConfig, controlled: bool) -> Result<Cycle, String> {
    use crate::seam::cycle::pairs;
    let gait = gait::find_gait_cold(&c.params, &gait::GaitOptions::default())
        .map_err(|e| e.to_string())?;
    let model = model::CompassBiped::new(c.params).map_err(|e| e.to_string())?;
    let validity = validity::check(&model, &gait.fixed_point, gait.period_s, None);
    use crate::seam::Route;
    let (multipliers, map, route) = if controlled {
        let d = lqr::design_on(&gait, c.lqr_weights).map_err(|e| e.to_string())?;
        (
            pairs(&d.riccati.closed_loop_multipliers),
            "the hip-torque LQR's closed loop (transverse linearization), per step",
            Route::Transverse,
        )
    } else {
        (
            pairs(&gait.multipliers),
            "the passive walker's step",
            Route::Variational,
        )
    };
    let names = basin::STATE_NAMES;
    Ok(crate::seam::Cycle {
        period_s: gait.period_s,
        start: names
            .iter()
            .zip(gait.fixed_point.iter())
            .map(|(n, v)| (n.to_string(), *v))
            .collect(),
        multipliers,
        map: map.into(),
        route,
        unphysical: Some(validity.reasons),
    })
}
