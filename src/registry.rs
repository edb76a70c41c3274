//! The one list of the systems orbitscope knows, at the top of the systems: every menu entry,
//! every scenario kind, the built-in scenario files and which system serves what come from
//! [`REGISTRY`]. Nothing below it (the seam, the live engine, the systems) names it; the shell
//! above it (the session, the scenario loader, the command line, the app) asks it and names no
//! system.
//!
//! Adding a system: its folder under `src/systems/` and one line in [`REGISTRY`].

use crate::panel::SystemViews;
use crate::seam::{Builtin, LiveSystem, Scenario, System, SystemConfigs};
use crate::systems::{bouncing_ball, compass, devil_stick, kneed, linkage, planned, toy};
use crate::verbs::SystemCli;

/// A registered system.
#[derive(Clone, Copy)]
pub struct Entry {
    /// Its core: menu entries, scenario sections, its live part.
    pub system: &'static dyn System,
    /// Its command line: its subcommand under each verb it answers.
    pub cli: &'static dyn SystemCli,
    /// Its views and panels in the app.
    pub views: &'static dyn SystemViews,
}

/// The registered systems, in menu order: one line each.
pub static REGISTRY: &[Entry] = &[
    Entry {
        system: &compass::SYSTEM,
        cli: &compass::cli::CompassCli,
        views: &compass::panel::CompassViews,
    },
    Entry {
        system: &planned::SYSTEM,
        cli: &planned::cli::PlannedCli,
        views: &planned::panel::PlannedViews,
    },
    Entry {
        system: &devil_stick::SYSTEM,
        cli: &devil_stick::cli::StickCli,
        views: &devil_stick::panel::StickViews,
    },
    Entry {
        system: &toy::SYSTEM,
        cli: &toy::cli::ToyCli,
        views: &toy::panel::ToyViews,
    },
    Entry {
        system: &linkage::SYSTEM,
        cli: &linkage::cli::LinkageCli,
        views: &linkage::panel::LinkageViews,
    },
    Entry {
        system: &kneed::SYSTEM,
        cli: &kneed::cli::KneedCli,
        views: &kneed::panel::KneedViews,
    },
    Entry {
        system: &bouncing_ball::SYSTEM,
        cli: &crate::verbs::generic::Generic(&bouncing_ball::SYSTEM),
        views: &bouncing_ball::panel::BallViews,
    },
];

/// Every registered built-in scenario, in menu order.
pub fn builtins() -> impl Iterator<Item = &'static Builtin> {
    REGISTRY.iter().flat_map(|e| e.system.builtins().iter())
}

/// Every registered menu entry, in menu order.
pub fn scenarios() -> impl Iterator<Item = Scenario> {
    builtins().map(|b| b.scenario)
}

/// Every kind a scenario file may name: the menu entries, then the systems' further file
/// kinds.
pub fn kinds() -> impl Iterator<Item = Scenario> {
    scenarios().chain(
        REGISTRY
            .iter()
            .flat_map(|e| e.system.file_kinds().iter().copied()),
    )
}

/// The entry (or file kind) of a name, if registered.
pub fn scenario(name: &str) -> Option<Scenario> {
    kinds().find(|s| s.name() == name)
}

/// The registry's entry of the system serving `scenario`.
pub fn entry(scenario: Scenario) -> &'static Entry {
    REGISTRY
        .iter()
        .find(|e| {
            e.system.builtins().iter().any(|b| b.scenario == scenario)
                || e.system.file_kinds().contains(&scenario)
        })
        .unwrap_or(&REGISTRY[0])
}

/// The system serving `scenario`.
pub fn system(scenario: Scenario) -> &'static dyn System {
    entry(scenario).system
}

/// Which system serves a menu entry (its registry name): entries served by the same system
/// share one live instance (the compass with and without its hip-torque controller walk the
/// same gait).
pub fn system_of(scenario: Scenario) -> &'static str {
    system(scenario).id()
}

/// Starts the system serving `scenario`, configured from `configs`, on that entry.
pub fn start(scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem> {
    system(scenario).start(scenario, configs)
}

impl Default for Scenario {
    /// The first entry of the first system (the passive compass: what the app opens).
    fn default() -> Self {
        REGISTRY[0].system.builtins()[0].scenario
    }
}
