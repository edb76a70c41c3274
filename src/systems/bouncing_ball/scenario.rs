//! The ball's scenario section `[ball]` (gravity, restitution, the table's amplitude and
//! frequency, the start's offset from the bounce), read into [`BallConfig`], and its built-in
//! file.

use serde::Deserialize;

use super::config::{BallConfig, DESCRIPTOR};
use crate::seam::{Builtin, Descriptor, Header, ScenarioError, ScenarioFile, set_if};

/// The ball's built-in scenario.
pub const BUILTINS: [Builtin; 1] = [Builtin {
    scenario: super::SCENARIO,
    toml: include_str!("../../../assets/scenarios/bouncing-ball.toml"),
}];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: Header,
    ball: Option<RawBall>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawBall {
    gravity_m_s2: Option<f64>,
    restitution: Option<f64>,
    amplitude_m: Option<f64>,
    frequency_hz: Option<f64>,
    start_dv_m_s: Option<f64>,
    start_dphase_rad: Option<f64>,
}

/// Reads `[ball]`; what the file leaves out keeps its default.
pub fn read(file: &ScenarioFile<'_>) -> Result<BallConfig, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let mut c = BallConfig::default();
    let Some(b) = raw.ball else {
        return Ok(c);
    };
    let p = &mut c.params;
    set_if(&mut p.gravity_m_s2, b.gravity_m_s2);
    set_if(&mut p.restitution, b.restitution);
    set_if(&mut p.amplitude_m, b.amplitude_m);
    set_if(&mut p.frequency_hz, b.frequency_hz);
    if let Some((key, value, _, allowed)) = p.fields().into_iter().find(|f| !f.2) {
        return Err(file.range("ball", key, value, allowed));
    }
    let keys = ["start_dv_m_s", "start_dphase_rad"];
    for (k, v) in [b.start_dv_m_s, b.start_dphase_rad].into_iter().enumerate() {
        if let Some(v) = v {
            let axis = &DESCRIPTOR.perturbation[k];
            Descriptor::check(std::slice::from_ref(axis), &[v])
                .map_err(|e| file.range("ball", keys[k], v, e))?;
            c.perturbation[k] = v;
        }
    }
    Ok(c)
}
