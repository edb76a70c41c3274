//! The devil stick's scenario sections: `[stick]` (the centre stick and the drop limits),
//! `[propeller]` (what the planner is asked for) and `[controller]` (the transverse LQR's
//! switch, weights and friction-cone limits), read into a [`StickScenario`]; its built-in
//! file; and the command line's `--perturb` text.

use anyhow::Result;
use serde::Deserialize;

use super::control::{StickLqrWeights, StickPerturbation};
use super::model::StickParams;
use super::propeller::{PropellerShape, PropellerSpec};
use crate::seam::Builtin;
use crate::seam::{Header, NumOrList, ScenarioError, ScenarioFile, set_if};

/// The devil stick's built-in scenario.
pub const BUILTINS: [Builtin; 1] = [Builtin {
    scenario: super::SCENARIO,
    toml: include_str!("../../../assets/scenarios/devil-stick.toml"),
}];

/// The devil-stick part of a scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickScenario {
    /// The stick.
    pub params: StickParams,
    /// What the planner is asked for.
    pub spec: PropellerSpec,
    /// Controller weights and force limits.
    pub weights: StickLqrWeights,
    /// Start with the controller on.
    pub controller_on: bool,
}

impl Default for StickScenario {
    /// The values of `assets/scenarios/devil-stick.toml` (a test checks they agree).
    fn default() -> Self {
        Self {
            params: StickParams::default(),
            spec: PropellerSpec::default(),
            weights: StickLqrWeights::default(),
            controller_on: true,
        }
    }
}

/// What `[controller] q` and `r` take.
const Q_ALLOWED: &str = "five numbers ≥ 0 (on I, y1, y2, ẏ1, ẏ2)";
const R_ALLOWED: &str = "two numbers > 0 (on v1, v2)";

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    #[allow(dead_code)]
    scenario: Header,
    stick: Option<RawStick>,
    propeller: Option<RawPropeller>,
    controller: Option<RawController>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawStick {
    mass_kg: Option<f64>,
    length_m: Option<f64>,
    hand_radius_m: Option<f64>,
    friction_coeff: Option<f64>,
    gravity_m_s2: Option<f64>,
    reach_m: Option<f64>,
    min_radius_m: Option<f64>,
    min_spin_rad_s: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPropeller {
    period_s: Option<f64>,
    radius_m: Option<f64>,
    angle_deg: Option<f64>,
    contact_offset_guess_m: Option<f64>,
    search_harmonics: Option<usize>,
    search_evaluations: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawController {
    enabled: Option<bool>,
    q: Option<Vec<f64>>,
    r: Option<NumOrList>,
    min_normal_n: Option<f64>,
    max_normal_n: Option<f64>,
}

/// Reads `[stick]`, `[propeller]` and `[controller]`; what the file leaves out keeps its
/// default. The numbers are checked by [`check`] (the first bad one is the error, with its
/// line).
pub fn read(file: &ScenarioFile<'_>) -> Result<StickScenario, ScenarioError> {
    let raw: RawFile = file.sections()?;
    let mut out = StickScenario::default();
    if let Some(s) = &raw.stick {
        let p = &mut out.params;
        set_if(&mut p.mass_kg, s.mass_kg);
        set_if(&mut p.length_m, s.length_m);
        set_if(&mut p.hand_radius_m, s.hand_radius_m);
        set_if(&mut p.friction_coeff, s.friction_coeff);
        set_if(&mut p.gravity_m_s2, s.gravity_m_s2);
        set_if(&mut p.reach_m, s.reach_m);
        set_if(&mut p.min_radius_m, s.min_radius_m);
        set_if(&mut p.min_spin_rad_s, s.min_spin_rad_s);
    }
    let invalid = |e: Invalid| file.range(e.section, e.field, e.value, e.allowed);
    check_stick(&out).map_err(invalid)?;
    if let Some(pr) = &raw.propeller {
        let sp = &mut out.spec;
        set_if(&mut sp.period_s, pr.period_s);
        let mut shape = PropellerShape::centripetal(pr.radius_m.unwrap_or(sp.shape.radius_m));
        if let Some(a) = pr.angle_deg {
            if !(a.is_finite() && a.abs() <= 180.0) {
                return Err(file.range("propeller", "angle_deg", a.to_string(), "in [−180, 180]°"));
            }
            shape.angle_rad = a.to_radians();
        }
        sp.shape = shape;
        set_if(&mut sp.contact_offset_guess_m, pr.contact_offset_guess_m);
        if let Some(h) = pr.search_harmonics {
            if h > super::propeller::HARMONICS {
                return Err(file.range(
                    "propeller",
                    "search_harmonics",
                    h.to_string(),
                    "0, 1 or 2",
                ));
            }
            sp.search_harmonics = h;
        }
        if let Some(n) = pr.search_evaluations {
            if n > 20_000 {
                return Err(file.range(
                    "propeller",
                    "search_evaluations",
                    n.to_string(),
                    "at most 20000",
                ));
            }
            sp.search_evaluations = n;
        }
    }
    if let Some(c) = &raw.controller {
        if let Some(e) = c.enabled {
            out.controller_on = e;
        }
        let w = &mut out.weights;
        if let Some(q) = &c.q {
            w.q = file.numbers("controller", "q", q, false, Q_ALLOWED)?;
            w.q_jump = w.q;
        }
        match &c.r {
            Some(NumOrList::Many(r)) => {
                w.r = file.numbers("controller", "r", r, true, R_ALLOWED)?
            }
            Some(NumOrList::One(r)) => return Err(file.range("controller", "r", r, R_ALLOWED)),
            None => {}
        }
        set_if(&mut w.min_normal_n, c.min_normal_n);
        set_if(&mut w.max_normal_n, c.max_normal_n);
    }
    check(&out).map_err(invalid)?;
    Ok(out)
}

/// A number of a stick scenario out of its range: where it is and what is allowed.
#[derive(Clone, Debug, PartialEq)]
pub struct Invalid {
    /// Its section (`stick`, `propeller`, `controller`).
    pub section: &'static str,
    /// Its field.
    pub field: &'static str,
    /// The value, as written.
    pub value: String,
    /// What is allowed, in words.
    pub allowed: &'static str,
}

impl std::fmt::Display for Invalid {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}.{} = {} must be {}",
            self.section, self.field, self.value, self.allowed
        )
    }
}

/// The stick's own numbers ([`StickParams::validate`]).
fn check_stick(sc: &StickScenario) -> Result<(), Invalid> {
    sc.params.validate().map_err(|e| Invalid {
        section: "stick",
        field: e.field,
        value: e.value.to_string(),
        allowed: e.allowed,
    })
}

/// Every range a stick scenario's numbers must lie in: what the file reader and
/// [`crate::seam::System::set_params`] both check.
pub fn check(sc: &StickScenario) -> Result<(), Invalid> {
    check_stick(sc)?;
    let bad = |section, field, value: f64, allowed| {
        Err(Invalid {
            section,
            field,
            value: value.to_string(),
            allowed,
        })
    };
    let sp = &sc.spec;
    if !(sp.period_s.is_finite() && sp.period_s > 0.05 && sp.period_s < 10.0) {
        return bad("propeller", "period_s", sp.period_s, "in (0.05, 10) s");
    }
    let r = sp.shape.radius_m;
    if !(r.is_finite() && (0.02..=0.3).contains(&r)) {
        return bad("propeller", "radius_m", r, "in [0.02, 0.3] m");
    }
    let half = 0.5 * sc.params.length_m;
    if !(sp.contact_offset_guess_m.is_finite() && sp.contact_offset_guess_m.abs() < half) {
        return bad(
            "propeller",
            "contact_offset_guess_m",
            sp.contact_offset_guess_m,
            "on the stick (|d0| < length/2)",
        );
    }
    let w = &sc.weights;
    if !(w.min_normal_n.is_finite() && w.min_normal_n > 0.0) {
        return bad(
            "controller",
            "min_normal_n",
            w.min_normal_n,
            "> 0 N (the hand only pushes)",
        );
    }
    if !(w.max_normal_n.is_finite() && w.max_normal_n > w.min_normal_n) {
        return bad(
            "controller",
            "max_normal_n",
            w.max_normal_n,
            "a finite number > min_normal_n",
        );
    }
    Ok(())
}

/// The stick's named numbers, as its file names them.
impl crate::seam::Named for StickScenario {
    fn named(&mut self) -> Vec<(String, &mut f64)> {
        let p = &mut self.params;
        let sp = &mut self.spec;
        let w = &mut self.weights;
        vec![
            ("stick.mass_kg".into(), &mut p.mass_kg),
            ("stick.length_m".into(), &mut p.length_m),
            ("stick.hand_radius_m".into(), &mut p.hand_radius_m),
            ("stick.friction_coeff".into(), &mut p.friction_coeff),
            ("stick.gravity_m_s2".into(), &mut p.gravity_m_s2),
            ("stick.reach_m".into(), &mut p.reach_m),
            ("stick.min_radius_m".into(), &mut p.min_radius_m),
            ("stick.min_spin_rad_s".into(), &mut p.min_spin_rad_s),
            ("propeller.period_s".into(), &mut sp.period_s),
            ("propeller.radius_m".into(), &mut sp.shape.radius_m),
            (
                "propeller.contact_offset_guess_m".into(),
                &mut sp.contact_offset_guess_m,
            ),
            ("controller.min_normal_n".into(), &mut w.min_normal_n),
            ("controller.max_normal_n".into(), &mut w.max_normal_n),
        ]
    }

    fn check(&self) -> Result<(), String> {
        check(self).map_err(|e| e.to_string())
    }
}

/// Parses `--perturb` for the stick: `default` or `NAME=VALUE,…` (names r, theta, dr, dtheta,
/// dphi); none is zero.
pub fn perturbation(s: Option<&str>) -> Result<StickPerturbation> {
    let Some(s) = s else {
        return Ok(StickPerturbation::ZERO);
    };
    if s.trim() == "default" {
        return Ok(StickPerturbation::DEFAULT);
    }
    let mut p = StickPerturbation::ZERO;
    for (name, v) in crate::seam::parse_assignments("--perturb", s).map_err(anyhow::Error::msg)? {
        p.set(&name, v)
            .map_err(|e| anyhow::anyhow!("--perturb: {e}"))?;
    }
    Ok(p)
}
