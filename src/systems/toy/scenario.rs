//! The toy's scenario section `[toy]` (which cycle to start next to, and how far from it),
//! read into [`ToySettings`], its built-in file, and the command line's `--perturb` text.

use serde::Deserialize;

use super::config::{MAX_CYCLE, ToySettings};
use crate::seam::Builtin;
use crate::seam::{Header, ScenarioError, ScenarioFile};

/// The toy's built-in scenario.
pub const BUILTINS: [Builtin; 1] = [Builtin {
    scenario: super::SCENARIO,
    toml: include_str!("../../../assets/scenarios/toy.toml"),
}];

/// Largest |δv| of a start, rad/s (a start farther below cycle 0 leaves θ ≥ 0 at once).
pub const MAX_PERTURBATION_RAD_S: f64 = 1.0;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: Header,
    toy: Option<RawToy>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawToy {
    cycle: Option<i64>,
    perturbation_rad_s: Option<f64>,
}

/// Reads `[toy]`; what the file leaves out keeps its default.
pub fn read(file: &ScenarioFile<'_>) -> Result<ToySettings, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let mut toy = ToySettings::default();
    if let Some(t) = &raw.toy {
        if let Some(n) = t.cycle {
            if !(0..=MAX_CYCLE as i64).contains(&n) {
                return Err(file.range(
                    "toy",
                    "cycle",
                    n,
                    format!("an integer in 0..={MAX_CYCLE}"),
                ));
            }
            toy.cycle_n = n as usize;
        }
        if let Some(d) = t.perturbation_rad_s {
            toy.perturbation_rad_s = perturbation(d)
                .map_err(|allowed| file.range("toy", "perturbation_rad_s", d, allowed))?;
        }
    }
    Ok(toy)
}

/// δv of the start if it is allowed, else what is.
pub fn perturbation(d: f64) -> Result<f64, String> {
    if d.is_finite() && d.abs() <= MAX_PERTURBATION_RAD_S {
        Ok(d)
    } else {
        Err(format!(
            "in [−{MAX_PERTURBATION_RAD_S}, {MAX_PERTURBATION_RAD_S}] rad/s"
        ))
    }
}
