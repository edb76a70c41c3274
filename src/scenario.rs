//! Scenario files: TOML descriptions of a system and its parameters. The built-in scenarios
//! are the files in `assets/scenarios/`, embedded in the binary and listed by the registered
//! systems ([`crate::seam::System::builtins`]); a user's file is read the same way. This
//! module reads the `[scenario]` header and hands the file to the system its `kind` names,
//! which reads its own sections through a [`ScenarioFile`]. Every error names the file, the
//! line, the field, the value and what is allowed; unknown fields are errors, with a
//! suggestion when a known field is close.

use serde::Deserialize;

use crate::registry;
use crate::seam::{Header, LoadedScenario, ScenarioError, ScenarioFile, SystemConfigs, SystemRef};

/// The built-in scenarios' names, comma-separated, in menu order.
pub fn builtin_names() -> String {
    registry::builtins()
        .map(|b| b.scenario.name())
        .collect::<Vec<_>>()
        .join(", ")
}

/// Parses and validates scenario text; `source` names it in errors.
pub fn parse(source: &str, text: &str) -> Result<LoadedScenario, ScenarioError> {
    let file = ScenarioFile { source, text };
    /// The header alone: the rest of the file is the system's to read.
    #[derive(Deserialize)]
    struct HeaderOnly {
        scenario: Header,
    }
    let head: HeaderOnly = file.sections()?;
    let Some(kind) = registry::scenario(&head.scenario.kind) else {
        return Err(file.range(
            "scenario",
            "kind",
            format!("{:?}", head.scenario.kind),
            format!(
                "one of {}",
                registry::kinds()
                    .map(|k| format!("{:?}", k.name()))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        ));
    };
    let mut configs = SystemConfigs::default();
    registry::system(kind)
        .read_scenario(kind, &file, &mut configs)
        .map_err(other_kind_hint)?;
    Ok(LoadedScenario {
        source: source.to_string(),
        kind,
        system: SystemRef(registry::system(kind)),
        description: head.scenario.description.unwrap_or_default(),
        systems: configs,
    })
}

/// The TOML text of a built-in scenario.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    registry::builtins()
        .find(|b| b.scenario.name() == name)
        .map(|b| b.toml)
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
            builtins: builtin_names(),
        });
    }
    let text = crate::input::read_text(path, crate::input::MAX_TEXT_BYTES)?;
    parse(name_or_path, &text)
}

/// An unknown section that belongs to another system's scenarios says which kind it belongs to.
fn other_kind_hint(e: ScenarioError) -> ScenarioError {
    match e {
        ScenarioError::Syntax {
            file,
            line,
            message,
            hint,
        } if hint.is_empty() => {
            let hint = message
                .split("unknown field `")
                .nth(1)
                .and_then(|rest| rest.split('`').next())
                .map(|name| {
                    let section = format!("[{name}]");
                    registry::builtins()
                        .find(|b| b.toml.lines().any(|l| l.trim() == section))
                        .map(|b| {
                            format!(
                                " ({section} belongs to scenarios of kind {:?})",
                                b.scenario.name()
                            )
                        })
                        .unwrap_or_default()
                })
                .unwrap_or_default();
            ScenarioError::Syntax {
                file,
                line,
                message,
                hint,
            }
        }
        e => e,
    }
}
