//! The systems orbitscope simulates, one folder each, and the registry that starts them.
//!
//! A system's folder holds its live part (a [`crate::live::LiveSystem`]) and its frame (the
//! plain data its views draw); [`start`] is the one place that maps a menu entry to the
//! system serving it.

pub mod compass;
pub mod devil_stick;
pub mod toy;

use crate::live::{LiveSystem, Scenario};

/// Which system serves a menu entry: entries served by the same system share one live
/// instance (the compass with and without its hip-torque controller walk the same gait).
pub fn system_of(scenario: Scenario) -> &'static str {
    match scenario {
        Scenario::Compass | Scenario::ActuatedCompass => compass::ID,
        Scenario::DevilStick => devil_stick::ID,
        Scenario::Toy => toy::ID,
    }
}

/// What each registered system starts from: one field per system.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SystemConfigs {
    /// The compass (both menu entries).
    pub compass: compass::CompassConfig,
    /// The devil stick.
    pub devil_stick: devil_stick::StickConfig,
    /// The toy.
    pub toy: toy::ToySettings,
}

/// Starts the system serving `scenario`, configured from `config`, on that entry.
pub fn start(scenario: Scenario, config: &SystemConfigs) -> Box<dyn LiveSystem> {
    match scenario {
        Scenario::Compass | Scenario::ActuatedCompass => Box::new(compass::CompassLive::new(
            &config.compass,
            scenario == Scenario::ActuatedCompass,
        )),
        Scenario::DevilStick => Box::new(devil_stick::StickLive::new(
            config.devil_stick.scenario,
            config.devil_stick.perturbation,
        )),
        Scenario::Toy => Box::new(toy::ToyLive::new(config.toy)),
    }
}

/// Typed access to the frames of the registered systems, for tests and tools that know which
/// system they run (the app's views use [`crate::live::Snapshot::frame`]).
pub trait SnapshotFrames {
    /// The walker's frame.
    ///
    /// # Panics
    /// If the snapshot is not the compass's (a test's own mistake).
    fn walker(&self) -> &compass::CompassFrame;
    /// The devil stick's frame, if the snapshot is the stick's.
    fn stick(&self) -> Option<&devil_stick::StickFrame>;
}

impl SnapshotFrames for crate::live::Snapshot {
    fn walker(&self) -> &compass::CompassFrame {
        self.frame()
            .unwrap_or_else(|| panic!("the snapshot is {:?}, not the compass", self.scenario))
    }
    fn stick(&self) -> Option<&devil_stick::StickFrame> {
        self.frame()
    }
}
