//! Scenario files: TOML descriptions of a system and its parameters. The built-in scenarios
//! are the files in `assets/scenarios/`, embedded in the binary; a user's file is read the
//! same way. Every error names the file, the line, the field, the value and what is allowed;
//! unknown fields are errors, with a suggestion when a known field is close.

use crate::systems::toy::{MAX_CYCLE as TOY_MAX_CYCLE, ToySettings};
use serde::Deserialize;

use crate::systems::compass::lqr::LqrWeights;
use crate::systems::compass::model::{CompassParams, ParamError};
use crate::systems::devil_stick::control::StickLqrWeights;
use crate::systems::devil_stick::model::StickParams;
use crate::systems::devil_stick::propeller::{PropellerShape, PropellerSpec};

/// The built-in scenarios: (name, TOML text).
pub const BUILTIN: [(&str, &str); 4] = [
    ("compass", include_str!("../assets/scenarios/compass.toml")),
    (
        "compass-lqr",
        include_str!("../assets/scenarios/compass-lqr.toml"),
    ),
    ("toy", include_str!("../assets/scenarios/toy.toml")),
    (
        "devil-stick",
        include_str!("../assets/scenarios/devil-stick.toml"),
    ),
];

/// Which system a scenario describes: the menu's entry ([`crate::systems::Scenario`]).
pub type ScenarioKind = crate::systems::Scenario;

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

/// Controller settings of the actuated scenario.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerSettings {
    /// Start with the torque applied.
    pub enabled: bool,
    /// Weights and torque limit.
    pub weights: LqrWeights,
}

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedScenario {
    /// Where it came from (a built-in name or a path).
    pub source: String,
    /// The system.
    pub kind: ScenarioKind,
    /// Free text.
    pub description: String,
    /// The walker (defaults where the file is silent; unused by the toy).
    pub params: CompassParams,
    /// The controller (defaults where the file is silent).
    pub controller: ControllerSettings,
    /// The devil stick (defaults where the file is silent; used by `devil-stick`).
    pub stick: StickScenario,
    /// The toy's start (defaults where the file is silent; used by `toy`).
    pub toy: ToySettings,
}

impl LoadedScenario {
    /// The session that runs this scenario (no perturbations; `playing` or paused).
    pub fn session_config(&self, playing: bool) -> crate::live::SessionConfig {
        use crate::systems::{SystemConfigs, compass::CompassConfig, devil_stick::StickConfig};
        crate::live::SessionConfig {
            // The file's kind is the menu's entry.
            scenario: self.kind,
            playing,
            speed: 1.0,
            systems: SystemConfigs {
                compass: CompassConfig {
                    params: self.params,
                    lqr_weights: self.controller.weights,
                    controller_on: self.controller.enabled,
                    perturbation: [0.0; 4],
                },
                devil_stick: StickConfig {
                    scenario: self.stick,
                    perturbation: [0.0; 5],
                },
                toy: self.toy,
            },
        }
    }
}

/// Why a scenario could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read.
    #[error("cannot read scenario file {file}: {source}")]
    Io {
        /// The path.
        file: String,
        /// The cause.
        source: std::io::Error,
    },
    /// Not valid TOML, a wrong type, a missing or unknown field.
    #[error("{file}:{line}: {message}{hint}")]
    Syntax {
        /// The file.
        file: String,
        /// 1-based line.
        line: usize,
        /// The parser's message.
        message: String,
        /// ", did you mean …?" or empty.
        hint: String,
    },
    /// A value outside its range.
    #[error("{file}:{line}: {field} = {value} is out of range: it must be {allowed}")]
    Range {
        /// The file.
        file: String,
        /// 1-based line (0 when the field is not in the file).
        line: usize,
        /// The field (section.key).
        field: String,
        /// The value given.
        value: String,
        /// The allowed range, in words.
        allowed: String,
    },
    /// Neither a built-in name nor a readable file.
    #[error(
        "unknown scenario {name:?}: not a built-in ({}) and no such file",
        builtin_names()
    )]
    Unknown {
        /// What was asked for.
        name: String,
    },
}

fn builtin_names() -> String {
    BUILTIN.map(|b| b.0).join(", ")
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    scenario: RawHeader,
    walker: Option<RawWalker>,
    controller: Option<RawController>,
    stick: Option<RawStick>,
    propeller: Option<RawPropeller>,
    toy: Option<RawToy>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawToy {
    cycle: Option<i64>,
    perturbation_rad_s: Option<f64>,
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
#[serde(untagged)]
enum NumOrList {
    One(f64),
    Many(Vec<f64>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeader {
    kind: String,
    description: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWalker {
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
    min_normal_n: Option<f64>,
    max_normal_n: Option<f64>,
}

const KNOWN_FIELDS: [&str; 33] = [
    "max_normal_n",
    "stick",
    "propeller",
    "mass_kg",
    "length_m",
    "hand_radius_m",
    "friction_coeff",
    "reach_m",
    "min_radius_m",
    "min_spin_rad_s",
    "period_s",
    "radius_m",
    "angle_deg",
    "contact_offset_guess_m",
    "search_harmonics",
    "search_evaluations",
    "min_normal_n",
    "scenario",
    "walker",
    "controller",
    "kind",
    "description",
    "leg_mass_kg",
    "hip_mass_kg",
    "a_m",
    "b_m",
    "gravity_m_s2",
    "slope_rad",
    "slope_deg",
    "enabled",
    "q",
    "r",
    "max_torque_nm",
];

fn edit_distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut prev: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.iter().enumerate() {
        let mut cur = vec![i + 1; b.len() + 1];
        for (j, cb) in b.iter().enumerate() {
            cur[j + 1] = (prev[j] + usize::from(ca != cb))
                .min(prev[j + 1] + 1)
                .min(cur[j] + 1);
        }
        prev = cur;
    }
    prev[b.len()]
}

/// ", did you mean `x`?" for an unknown field close to a known one.
fn hint_for(message: &str) -> String {
    let Some(rest) = message.split("unknown field `").nth(1) else {
        return String::new();
    };
    let Some(name) = rest.split('`').next() else {
        return String::new();
    };
    KNOWN_FIELDS
        .iter()
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d <= 3)
        .min()
        .map(|(_, k)| format!(" (did you mean `{k}`?)"))
        .unwrap_or_default()
}

/// 1-based line of byte offset `at`.
fn line_of(text: &str, at: usize) -> usize {
    text[..at.min(text.len())].matches('\n').count() + 1
}

/// 1-based line where `key = …` is set inside `[section]` (0 if absent).
fn line_of_key(text: &str, section: &str, key: &str) -> usize {
    let mut in_section = false;
    for (i, line) in text.lines().enumerate() {
        let t = line.trim();
        if t.starts_with('[') {
            in_section = t.trim_start_matches('[').trim_end_matches(']').trim() == section;
            continue;
        }
        if in_section
            && let Some((k, _)) = t.split_once('=')
            && k.trim() == key
        {
            return i + 1;
        }
    }
    0
}

/// Parses and validates scenario text; `source` names it in errors.
pub fn parse(source: &str, text: &str) -> Result<LoadedScenario, ScenarioError> {
    let raw: RawFile = toml::from_str(text).map_err(|e| {
        let message = e.message().trim().to_string();
        ScenarioError::Syntax {
            file: source.to_string(),
            line: e.span().map_or(0, |s| line_of(text, s.start)),
            hint: hint_for(&message),
            message,
        }
    })?;
    let range = |section: &str, key: &str, value: String, allowed: &str| ScenarioError::Range {
        file: source.to_string(),
        line: line_of_key(text, section, key),
        field: format!("{section}.{key}"),
        value,
        allowed: allowed.to_string(),
    };
    let kind = match ScenarioKind::from_name(raw.scenario.kind.as_str()) {
        Some(k) => k,
        None => {
            let other = raw.scenario.kind.as_str();
            return Err(range(
                "scenario",
                "kind",
                format!("{other:?}"),
                &format!(
                    "one of {}",
                    ScenarioKind::ALL
                        .iter()
                        .map(|k| format!("{:?}", k.name()))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            ));
        }
    };
    let mut params = CompassParams::default();
    if let Some(w) = &raw.walker {
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut params.leg_mass_kg, w.leg_mass_kg);
        set(&mut params.hip_mass_kg, w.hip_mass_kg);
        set(&mut params.a_m, w.a_m);
        set(&mut params.b_m, w.b_m);
        set(&mut params.gravity_m_s2, w.gravity_m_s2);
        match (w.slope_rad, w.slope_deg) {
            (Some(_), Some(_)) => {
                return Err(range(
                    "walker",
                    "slope_deg",
                    "given together with slope_rad".into(),
                    "given alone (slope_rad or slope_deg)",
                ));
            }
            (Some(r), None) => params.slope_rad = r,
            (None, Some(d)) => {
                if !(d.is_finite() && d > -45.0 && d < 45.0) {
                    return Err(range(
                        "walker",
                        "slope_deg",
                        d.to_string(),
                        "in (−45, 45) degrees",
                    ));
                }
                params.slope_rad = d.to_radians();
            }
            (None, None) => {}
        }
    }
    params.validate().map_err(|e| match e {
        ParamError::NotFinite { field, value } => {
            range("walker", field, value.to_string(), "a finite number")
        }
        ParamError::OutOfRange {
            field,
            value,
            allowed,
        } => range("walker", field, value.to_string(), allowed),
    })?;
    let mut controller = ControllerSettings {
        enabled: true,
        weights: LqrWeights::default(),
    };
    if let Some(c) = &raw.controller {
        if let Some(e) = c.enabled {
            controller.enabled = e;
        }
        if kind != ScenarioKind::DevilStick {
            if let Some(q) = &c.q {
                let q3: Option<[f64; 3]> = q.as_slice().try_into().ok();
                match q3 {
                    Some(q3) if q3.iter().all(|v| v.is_finite() && *v >= 0.0) => {
                        controller.weights.q = q3;
                        controller.weights.q_jump = q3;
                    }
                    _ => {
                        return Err(range(
                            "controller",
                            "q",
                            format!("{q:?}"),
                            "three numbers ≥ 0",
                        ));
                    }
                }
            }
            match &c.r {
                Some(NumOrList::One(r)) if r.is_finite() && *r > 0.0 => controller.weights.r = *r,
                Some(NumOrList::One(r)) => {
                    return Err(range("controller", "r", r.to_string(), "> 0"));
                }
                Some(NumOrList::Many(r)) => {
                    return Err(range("controller", "r", format!("{r:?}"), "one number > 0"));
                }
                None => {}
            }
        }
        if let Some(m) = c.max_torque_nm
            && kind != ScenarioKind::DevilStick
        {
            if !(m.is_finite() && m > 0.0 && m <= 1e4) {
                return Err(range(
                    "controller",
                    "max_torque_nm",
                    m.to_string(),
                    "in (0, 10000] N·m",
                ));
            }
            controller.weights.max_torque_nm = m;
        }
    }
    let stick = parse_stick(&raw, kind, &range)?;
    let mut toy = ToySettings::default();
    if let Some(t) = &raw.toy {
        if kind != ScenarioKind::Toy {
            return Err(range(
                "toy",
                "(section)",
                format!("{kind:?}"),
                "only in a scenario of kind \"toy\"",
            ));
        }
        if let Some(n) = t.cycle {
            if !(0..=TOY_MAX_CYCLE as i64).contains(&n) {
                return Err(range(
                    "toy",
                    "cycle",
                    n.to_string(),
                    &format!("an integer in 0..={TOY_MAX_CYCLE}"),
                ));
            }
            toy.cycle_n = n as usize;
        }
        if let Some(d) = t.perturbation_rad_s {
            if !(d.is_finite() && d.abs() <= 1.0) {
                return Err(range(
                    "toy",
                    "perturbation_rad_s",
                    d.to_string(),
                    "in [−1, 1] rad/s",
                ));
            }
            toy.perturbation_rad_s = d;
        }
    }
    Ok(LoadedScenario {
        source: source.to_string(),
        kind,
        description: raw.scenario.description.unwrap_or_default(),
        params,
        controller,
        stick,
        toy,
    })
}

/// The devil-stick sections ([stick], [propeller], and [controller] for kind "devil-stick").
fn parse_stick(
    raw: &RawFile,
    kind: ScenarioKind,
    range: &dyn Fn(&str, &str, String, &str) -> ScenarioError,
) -> Result<StickScenario, ScenarioError> {
    let mut out = StickScenario {
        params: StickParams::default(),
        spec: PropellerSpec::default(),
        weights: StickLqrWeights::default(),
        controller_on: true,
    };
    let set = |dst: &mut f64, v: Option<f64>| {
        if let Some(v) = v {
            *dst = v;
        }
    };
    if let Some(s) = &raw.stick {
        let p = &mut out.params;
        set(&mut p.mass_kg, s.mass_kg);
        set(&mut p.length_m, s.length_m);
        set(&mut p.hand_radius_m, s.hand_radius_m);
        set(&mut p.friction_coeff, s.friction_coeff);
        set(&mut p.gravity_m_s2, s.gravity_m_s2);
        set(&mut p.reach_m, s.reach_m);
        set(&mut p.min_radius_m, s.min_radius_m);
        set(&mut p.min_spin_rad_s, s.min_spin_rad_s);
    }
    out.params
        .validate()
        .map_err(|e| range("stick", e.field, e.value.to_string(), e.allowed))?;
    if let Some(pr) = &raw.propeller {
        let sp = &mut out.spec;
        set(&mut sp.period_s, pr.period_s);
        if !(sp.period_s.is_finite() && sp.period_s > 0.05 && sp.period_s < 10.0) {
            return Err(range(
                "propeller",
                "period_s",
                sp.period_s.to_string(),
                "in (0.05, 10) s",
            ));
        }
        let mut shape = PropellerShape::centripetal(pr.radius_m.unwrap_or(sp.shape.radius_m));
        if !(shape.radius_m.is_finite() && shape.radius_m >= 0.02 && shape.radius_m <= 0.3) {
            return Err(range(
                "propeller",
                "radius_m",
                shape.radius_m.to_string(),
                "in [0.02, 0.3] m",
            ));
        }
        if let Some(a) = pr.angle_deg {
            if !(a.is_finite() && a.abs() <= 180.0) {
                return Err(range(
                    "propeller",
                    "angle_deg",
                    a.to_string(),
                    "in [−180, 180]°",
                ));
            }
            shape.angle_rad = a.to_radians();
        }
        sp.shape = shape;
        set(&mut sp.contact_offset_guess_m, pr.contact_offset_guess_m);
        let half = 0.5 * out.params.length_m;
        if !(sp.contact_offset_guess_m.is_finite() && sp.contact_offset_guess_m.abs() < half) {
            return Err(range(
                "propeller",
                "contact_offset_guess_m",
                sp.contact_offset_guess_m.to_string(),
                "on the stick (|d0| < length/2)",
            ));
        }
        if let Some(h) = pr.search_harmonics {
            if h > crate::systems::devil_stick::propeller::HARMONICS {
                return Err(range(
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
                return Err(range(
                    "propeller",
                    "search_evaluations",
                    n.to_string(),
                    "at most 20000",
                ));
            }
            sp.search_evaluations = n;
        }
    }
    if kind == ScenarioKind::DevilStick
        && let Some(c) = &raw.controller
    {
        if let Some(e) = c.enabled {
            out.controller_on = e;
        }
        let w = &mut out.weights;
        if let Some(q) = &c.q {
            let q5: Option<[f64; 5]> = q.as_slice().try_into().ok();
            match q5 {
                Some(q5) if q5.iter().all(|v| v.is_finite() && *v >= 0.0) => {
                    w.q = q5;
                    w.q_jump = q5;
                }
                _ => {
                    return Err(range(
                        "controller",
                        "q",
                        format!("{q:?}"),
                        "five numbers ≥ 0 (on I, y1, y2, ẏ1, ẏ2)",
                    ));
                }
            }
        }
        match &c.r {
            Some(NumOrList::Many(r)) => match <[f64; 2]>::try_from(r.as_slice()) {
                Ok(r2) if r2.iter().all(|v| v.is_finite() && *v > 0.0) => w.r = r2,
                _ => {
                    return Err(range(
                        "controller",
                        "r",
                        format!("{r:?}"),
                        "two numbers > 0 (on v1, v2)",
                    ));
                }
            },
            Some(NumOrList::One(r)) => {
                return Err(range(
                    "controller",
                    "r",
                    r.to_string(),
                    "two numbers > 0 (on v1, v2)",
                ));
            }
            None => {}
        }
        set(&mut w.min_normal_n, c.min_normal_n);
        set(&mut w.max_normal_n, c.max_normal_n);
        if !(w.min_normal_n.is_finite() && w.min_normal_n > 0.0) {
            return Err(range(
                "controller",
                "min_normal_n",
                w.min_normal_n.to_string(),
                "> 0 N (the hand only pushes)",
            ));
        }
        if !(w.max_normal_n.is_finite() && w.max_normal_n > w.min_normal_n) {
            return Err(range(
                "controller",
                "max_normal_n",
                w.max_normal_n.to_string(),
                "a finite number > min_normal_n",
            ));
        }
    }
    Ok(out)
}

/// The TOML text of a built-in scenario.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|b| b.0 == name).map(|b| b.1)
}

/// A built-in scenario by name, or a file by path.
pub fn load(name_or_path: &str) -> Result<LoadedScenario, ScenarioError> {
    if let Some(text) = builtin_text(name_or_path) {
        return parse(name_or_path, text);
    }
    let path = std::path::Path::new(name_or_path);
    if !path.exists() {
        return Err(ScenarioError::Unknown {
            name: name_or_path.to_string(),
        });
    }
    let text = std::fs::read_to_string(path).map_err(|source| ScenarioError::Io {
        file: name_or_path.to_string(),
        source,
    })?;
    parse(name_or_path, &text)
}
