//! Reading a scenario file's sections: a system reads its own through a [`ScenarioFile`]
//! (TOML into its types, each `#[serde(deny_unknown_fields)]`), and every error names the file,
//! the line, the field, the value and what is allowed ([`ScenarioError`]); unknown fields are
//! errors, with a suggestion when a known field is close. The loader that finds the system a
//! file's `kind` names is `crate::scenario`, above the registry.

use serde::Deserialize;
use serde::de::DeserializeOwned;

use super::command::SessionConfig;
use super::system::{Config, Scenario, SystemConfigs, SystemRef};

/// A validated scenario.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedScenario {
    /// Where it came from (a built-in name or a path).
    pub source: String,
    /// The menu entry the file's `kind` names.
    pub kind: Scenario,
    /// The system serving it.
    pub system: SystemRef,
    /// Free text.
    pub description: String,
    /// What the file sets, as its system's configuration (the other systems start from
    /// their defaults).
    pub systems: SystemConfigs,
}

impl LoadedScenario {
    /// The configuration of type `C` the file sets (its default if the file is of another
    /// system).
    pub fn config<C: Config>(&self) -> C {
        self.systems.get::<C>()
    }

    /// The session that runs this scenario (no perturbations; `playing` or paused).
    pub fn session_config(&self, playing: bool) -> SessionConfig {
        SessionConfig {
            scenario: self.kind,
            playing,
            speed: 1.0,
            systems: self.systems.clone(),
        }
    }
}

/// Why a scenario could not be used.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    /// The file could not be read (or is larger than [`crate::input::MAX_TEXT_BYTES`]).
    #[error("scenario file: {0}")]
    Read(#[from] crate::input::InputError),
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
    #[error("unknown scenario {name:?}: not a built-in ({builtins}) and no such file")]
    Unknown {
        /// What was asked for.
        name: String,
        /// The built-in scenarios' names, comma-separated.
        builtins: String,
    },
}

/// The `[scenario]` header every file starts with (a system's own file type has it as its
/// `scenario` field).
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Header {
    /// The menu entry: a built-in scenario's name.
    pub kind: String,
    /// Free text.
    pub description: Option<String>,
}

/// One number or a list of them (`r = 0.1` or `r = [1, 1]`).
#[derive(Debug, Deserialize)]
#[serde(untagged)]
pub enum NumOrList {
    /// `r = 0.1`.
    One(f64),
    /// `r = [1, 1]`.
    Many(Vec<f64>),
}

/// A scenario file being read: its name and text, for the systems' section readers.
#[derive(Clone, Copy, Debug)]
pub struct ScenarioFile<'a> {
    /// Where it came from (a built-in name or a path).
    pub source: &'a str,
    /// The TOML text.
    pub text: &'a str,
}

impl ScenarioFile<'_> {
    /// The whole file as a system's own type (with `scenario: Header` and its sections, each
    /// `#[serde(deny_unknown_fields)]`): a TOML error, a wrong type or an unknown field comes
    /// back with its line and a suggestion.
    pub fn sections<T: DeserializeOwned>(&self) -> Result<T, ScenarioError> {
        toml::from_str(self.text).map_err(|e| self.syntax_error(&e))
    }

    fn syntax_error(&self, e: &toml::de::Error) -> ScenarioError {
        let message = e.message().trim().to_string();
        ScenarioError::Syntax {
            file: self.source.to_string(),
            line: e.span().map_or(0, |s| line_of(self.text, s.start)),
            hint: hint_for(&message),
            message,
        }
    }

    /// The error "`field` = `value` … must be `allowed`" at the byte offset `at` of the file
    /// (a value's span from a `toml::Spanned` field: for entries of arrays of tables, which
    /// [`Self::range`] cannot place).
    pub fn range_at(
        &self,
        at: usize,
        field: &str,
        value: impl ToString,
        allowed: impl AsRef<str>,
    ) -> ScenarioError {
        ScenarioError::Range {
            file: self.source.to_string(),
            line: line_of(self.text, at),
            field: field.to_string(),
            value: compact_number(&value.to_string()),
            allowed: allowed.as_ref().to_string(),
        }
    }

    /// `section.key = value` is out of range: it must be `allowed` (with the line where the
    /// file sets it).
    pub fn range(
        &self,
        section: &str,
        key: &str,
        value: impl ToString,
        allowed: impl AsRef<str>,
    ) -> ScenarioError {
        ScenarioError::Range {
            file: self.source.to_string(),
            line: line_of_key(self.text, section, key),
            field: format!("{section}.{key}"),
            value: compact_number(&value.to_string()),
            allowed: allowed.as_ref().to_string(),
        }
    }
}

impl ScenarioFile<'_> {
    /// `section.key`'s list as exactly `N` finite numbers, each ≥ 0 (`positive`: > 0), else
    /// the range error saying `allowed`.
    pub fn numbers<const N: usize>(
        &self,
        section: &str,
        key: &str,
        values: &[f64],
        positive: bool,
        allowed: &str,
    ) -> Result<[f64; N], ScenarioError> {
        let ok = |v: &f64| v.is_finite() && (*v > 0.0 || (!positive && *v == 0.0));
        match <[f64; N]>::try_from(values) {
            Ok(a) if a.iter().all(ok) => Ok(a),
            _ => Err(self.range(section, key, format!("{values:?}"), allowed)),
        }
    }
}

/// Sets `dst` to `v` when the file gives it.
pub fn set_if(dst: &mut f64, v: Option<f64>) {
    if let Some(v) = v {
        *dst = v;
    }
}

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

/// ", did you mean `x`?" for an unknown field close to one the message says is expected (the
/// loader adds which scenario kind a section of another system belongs to).
fn hint_for(message: &str) -> String {
    let Some(rest) = message.split("unknown field `").nth(1) else {
        return String::new();
    };
    let Some(name) = rest.split('`').next() else {
        return String::new();
    };
    let expected: Vec<&str> = rest
        .split_once("expected")
        .map(|(_, list)| list.split('`').skip(1).step_by(2).collect())
        .unwrap_or_default();
    if let Some((_, k)) = expected
        .iter()
        .map(|k| (edit_distance(name, k), k))
        .filter(|(d, _)| *d <= 3)
        .min()
    {
        return format!(" (did you mean `{k}`?)");
    }
    String::new()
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

/// `NAME=VALUE,…` (a perturbation: `q1=0.01,dq2=-0.05`) as (name, value) pairs in order: each
/// value a finite number, each name once (`q1=0.01,q1=0.02` is refused, not summed). `what`
/// names the option in messages.
pub fn parse_assignments(what: &str, s: &str) -> Result<Vec<(String, f64)>, String> {
    let mut out: Vec<(String, f64)> = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let Some((name, value)) = part.split_once('=') else {
            return Err(format!("{what}: '{part}' is not NAME=VALUE"));
        };
        let name = name.trim();
        let v: f64 = value
            .trim()
            .parse()
            .map_err(|_| format!("{what}: {name} = {:?} is not a number", value.trim()))?;
        if !v.is_finite() {
            return Err(format!("{what}: {name} = {} is not finite", value.trim()));
        }
        if out.iter().any(|(n, _)| n == name) {
            return Err(format!(
                "{what}: {name} is given twice (each name at most once)"
            ));
        }
        out.push((name.to_string(), v));
    }
    Ok(out)
}

/// A number as a message shows it: as typed, unless its plain decimal form runs long (Rust
/// prints 1e-300 with 300 digits), then in exponent form (`1e-300`). Other text is returned
/// as it is.
pub fn compact_number(text: &str) -> String {
    match text.parse::<f64>() {
        Ok(v) if text.len() > 20 && v.is_finite() => format!("{v:e}"),
        _ => text.to_string(),
    }
}

/// [`compact_number`] of a value.
pub fn compact(v: f64) -> String {
    compact_number(&v.to_string())
}
