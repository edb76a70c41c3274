//! The planned compass's scenario sections: `[walker]` (as the compass's) and `[plan]` (the
//! constraint's basis and degree, the step angle), read into a [`PlannedConfig`], and the two
//! built-in files.

use serde::Deserialize;

use super::config::PlannedConfig;
use crate::seam::Builtin;
use crate::seam::{Header, ScenarioError, ScenarioFile};
use crate::systems::compass::planner::VhcBasis;
use crate::systems::compass::scenario::{RawWalker, read_walker};

/// The built-in scenarios: the one-jump planned cycle and the limping two-jump cycle.
pub const BUILTINS: [Builtin; 2] = [
    Builtin {
        scenario: super::ONE_JUMP,
        toml: include_str!("../../../assets/scenarios/compass-planned.toml"),
    },
    Builtin {
        scenario: super::TWO_JUMPS,
        toml: include_str!("../../../assets/scenarios/compass-limping.toml"),
    },
];

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: Header,
    walker: Option<RawWalker>,
    plan: Option<RawPlan>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPlan {
    vhc: Option<String>,
    step_rad: Option<f64>,
}

/// Reads `[walker]` and `[plan]`; what the file leaves out keeps its default.
pub fn read(file: &ScenarioFile<'_>) -> Result<PlannedConfig, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let mut config = PlannedConfig::default();
    read_walker(file, raw.walker.as_ref(), &mut config.params)?;
    if let Some(p) = &raw.plan {
        if let Some(v) = &p.vhc {
            let (basis, degree) = VhcBasis::parse(v)
                .map_err(|_| file.range("plan", "vhc", v, "bezier:K or cheb:K with K in 3..=80"))?;
            config.basis = basis;
            config.degree = degree;
        }
        if let Some(s) = p.step_rad {
            if !step_ok(s) {
                return Err(file.range("plan", "step_rad", s, STEP_ALLOWED));
            }
            config.step_rad = s;
        }
    }
    Ok(config)
}

/// What `[plan] step_rad` may be.
const STEP_ALLOWED: &str = "in (0.02, 0.6) rad";

fn step_ok(s: f64) -> bool {
    s.is_finite() && s > 0.02 && s < 0.6
}

/// The planned compass's named numbers: the walker's and `plan.step_rad`.
impl crate::seam::Named for PlannedConfig {
    fn named(&mut self) -> Vec<(String, &mut f64)> {
        let mut v = self.params.named();
        v.push(("plan.step_rad".into(), &mut self.step_rad));
        v
    }

    fn check(&self) -> Result<(), String> {
        self.params.check()?;
        if !step_ok(self.step_rad) {
            return Err(format!(
                "plan.step_rad = {} must be {STEP_ALLOWED}",
                self.step_rad
            ));
        }
        Ok(())
    }
}
