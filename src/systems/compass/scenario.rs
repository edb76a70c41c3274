//! The compass's scenario sections: `[walker]` (masses, lengths, gravity, slope) and
//! `[controller]` (the hip-torque LQR's switch, weights and torque limit), read into a
//! [`CompassConfig`], and the two built-in files.

use anyhow::{Result, bail};
use serde::Deserialize;

use super::PASSIVE;
use super::config::CompassConfig;
use super::model::{CompassState, ParamError};
use crate::seam::Builtin;
use crate::seam::{Header, NumOrList, ScenarioError, ScenarioFile, set_if};

/// The compass's built-in scenarios: the passive walker at the lecture's slope and the
/// actuated one past the period doubling.
pub const BUILTINS: [Builtin; 2] = [
    Builtin {
        scenario: PASSIVE,
        toml: include_str!("../../../assets/scenarios/compass.toml"),
    },
    Builtin {
        scenario: super::ACTUATED,
        toml: include_str!("../../../assets/scenarios/compass-lqr.toml"),
    },
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: Header,
    walker: Option<RawWalker>,
    controller: Option<RawController>,
}

/// The `[walker]` section as written (shared with the planned compass's files).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawWalker {
    leg_mass_kg: Option<f64>,
    hip_mass_kg: Option<f64>,
    a_m: Option<f64>,
    b_m: Option<f64>,
    gravity_m_s2: Option<f64>,
    slope_rad: Option<f64>,
    slope_deg: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    enabled: Option<bool>,
    q: Option<Vec<f64>>,
    r: Option<NumOrList>,
    max_torque_nm: Option<f64>,
}

/// Reads `[walker]` and `[controller]`; what the file leaves out keeps its default.
pub fn read(file: &ScenarioFile<'_>) -> Result<CompassConfig, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let mut config = CompassConfig::default();
    read_walker(file, raw.walker.as_ref(), &mut config.params)?;
    if let Some(c) = &raw.controller {
        if let Some(e) = c.enabled {
            config.controller_on = e;
        }
        let w = &mut config.lqr_weights;
        if let Some(q) = &c.q {
            w.q = file.numbers("controller", "q", q, false, "three numbers ≥ 0")?;
            w.q_jump = w.q;
        }
        match &c.r {
            Some(NumOrList::One(r)) if r.is_finite() && *r > 0.0 => w.r = *r,
            Some(NumOrList::One(r)) => return Err(file.range("controller", "r", r, "> 0")),
            Some(NumOrList::Many(r)) => {
                return Err(file.range("controller", "r", format!("{r:?}"), "one number > 0"));
            }
            None => {}
        }
        if let Some(m) = c.max_torque_nm {
            if !(m.is_finite() && m > 0.0 && m <= 1e4) {
                return Err(file.range("controller", "max_torque_nm", m, "in (0, 10000] N·m"));
            }
            w.max_torque_nm = m;
        }
    }
    Ok(config)
}

/// Applies a `[walker]` section to `params` (what it leaves out keeps its value) and checks
/// the result.
pub(crate) fn read_walker(
    file: &ScenarioFile<'_>,
    walker: Option<&RawWalker>,
    params: &mut super::model::CompassParams,
) -> Result<(), ScenarioError> {
    if let Some(w) = walker {
        set_if(&mut params.leg_mass_kg, w.leg_mass_kg);
        set_if(&mut params.hip_mass_kg, w.hip_mass_kg);
        set_if(&mut params.a_m, w.a_m);
        set_if(&mut params.b_m, w.b_m);
        set_if(&mut params.gravity_m_s2, w.gravity_m_s2);
        match (w.slope_rad, w.slope_deg) {
            (Some(_), Some(_)) => {
                return Err(file.range(
                    "walker",
                    "slope_deg",
                    "given together with slope_rad",
                    "given alone (slope_rad or slope_deg)",
                ));
            }
            (Some(r), None) => params.slope_rad = r,
            (None, Some(d)) => {
                if !(d.is_finite() && d > -45.0 && d < 45.0) {
                    return Err(file.range("walker", "slope_deg", d, "in (−45, 45) degrees"));
                }
                params.slope_rad = d.to_radians();
            }
            (None, None) => {}
        }
    }
    params.validate().map_err(|e| match e {
        ParamError::NotFinite { field, value } => {
            file.range("walker", field, value, "a finite number")
        }
        ParamError::OutOfRange {
            field,
            value,
            allowed,
        } => file.range("walker", field, value, allowed),
    })?;
    Ok(())
}

/// Parses `q1=…,dq1=…,q2=…,dq2=…` (any subset; the rest 0).
pub fn parse_perturbation(s: &str) -> Result<CompassState> {
    let mut d = CompassState::zeros();
    for (name, v) in
        crate::seam::parse_assignments("perturbation", s).map_err(anyhow::Error::msg)?
    {
        let idx = match name.as_str() {
            "q1" => 0,
            "dq1" => 1,
            "q2" => 2,
            "dq2" => 3,
            other => bail!("unknown state component '{other}' (names: q1, dq1, q2, dq2)"),
        };
        d[idx] = v;
    }
    Ok(d)
}

/// The walker's named numbers, as a scenario file's `[walker]` section names them (the compass
/// and the planned compass share them).
impl crate::seam::Named for super::model::CompassParams {
    fn named(&mut self) -> Vec<(String, &mut f64)> {
        vec![
            ("walker.slope_rad".into(), &mut self.slope_rad),
            ("walker.leg_mass_kg".into(), &mut self.leg_mass_kg),
            ("walker.hip_mass_kg".into(), &mut self.hip_mass_kg),
            ("walker.a_m".into(), &mut self.a_m),
            ("walker.b_m".into(), &mut self.b_m),
            ("walker.gravity_m_s2".into(), &mut self.gravity_m_s2),
        ]
    }

    fn check(&self) -> Result<(), String> {
        self.validate()
            .map_err(|e| format!("invalid walker parameters: {e}"))
    }
}
