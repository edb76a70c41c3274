//! Scenario files: TOML descriptions of a system and its parameters. The built-in scenarios
//! are the files in `assets/scenarios/`, embedded in the binary; a user's file is read the
//! same way. Every error names the file, the line, the field, the value and what is allowed;
//! unknown fields are errors, with a suggestion when a known field is close.

use serde::Deserialize;

use crate::analysis::compass_lqr::LqrWeights;
use crate::models::compass::{CompassParams, ParamError};

/// The built-in scenarios: (name, TOML text).
pub const BUILTIN: [(&str, &str); 3] = [
    ("compass", include_str!("../assets/scenarios/compass.toml")),
    (
        "compass-lqr",
        include_str!("../assets/scenarios/compass-lqr.toml"),
    ),
    ("toy", include_str!("../assets/scenarios/toy.toml")),
];

/// Which system a scenario describes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ScenarioKind {
    /// The passive compass biped.
    Compass,
    /// The compass biped with a hip torque under the hybrid transverse LQR.
    ActuatedCompass,
    /// The lecture's toy system.
    Toy,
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
    q: Option<[f64; 3]>,
    r: Option<f64>,
    max_torque_nm: Option<f64>,
}

const KNOWN_FIELDS: [&str; 16] = [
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
    let kind = match raw.scenario.kind.as_str() {
        "compass" => ScenarioKind::Compass,
        "compass-lqr" => ScenarioKind::ActuatedCompass,
        "toy" => ScenarioKind::Toy,
        other => {
            return Err(range(
                "scenario",
                "kind",
                format!("{other:?}"),
                "one of \"compass\", \"compass-lqr\", \"toy\"",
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
        if let Some(q) = c.q {
            if q.iter().any(|v| !(v.is_finite() && *v >= 0.0)) {
                return Err(range(
                    "controller",
                    "q",
                    format!("{q:?}"),
                    "three numbers ≥ 0",
                ));
            }
            controller.weights.q = q;
            controller.weights.q_jump = q;
        }
        if let Some(r) = c.r {
            if !(r.is_finite() && r > 0.0) {
                return Err(range("controller", "r", r.to_string(), "> 0"));
            }
            controller.weights.r = r;
        }
        if let Some(m) = c.max_torque_nm {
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
    Ok(LoadedScenario {
        source: source.to_string(),
        kind,
        description: raw.scenario.description.unwrap_or_default(),
        params,
        controller,
    })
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
