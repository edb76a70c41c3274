//! The systems orbitscope simulates, one folder each, and the registry that starts them.
//!
//! A system's folder holds its live part (a [`crate::live::LiveSystem`]) and its frame (the
//! plain data its views draw); [`start`] is the one place that maps a menu entry to the
//! system serving it.

pub mod compass;
pub mod devil_stick;
pub mod toy;

use crate::live::LiveSystem;

/// The menu's entries, one or more per registered system (the compass serves two): what a
/// scenario file's `kind` names and what the scenario menu lists.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Scenario {
    /// The passive compass biped on a slope.
    #[default]
    Compass,
    /// The compass biped with a hip torque, stabilized on its period-1 gait by the hybrid
    /// transverse LQR (switchable, with adjustable Q and R).
    ActuatedCompass,
    /// The devil stick's propeller motion under the hybrid transverse LQR (switchable, with
    /// adjustable Q and R).
    DevilStick,
    /// The lecture's toy system θ̈ + θ = 0 on θ > 0 with θ̇+ = θ̇− sin θ̇− at θ = 0, started
    /// next to one of its semi-stable cycles θ̇+ = 2πn + π/2.
    Toy,
}

impl Scenario {
    /// All scenarios, in menu order.
    pub const ALL: [Scenario; 4] = [
        Scenario::Compass,
        Scenario::ActuatedCompass,
        Scenario::DevilStick,
        Scenario::Toy,
    ];

    /// Name for menus and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Compass => "compass",
            Scenario::ActuatedCompass => "compass-lqr",
            Scenario::DevilStick => "devil-stick",
            Scenario::Toy => "toy",
        }
    }

    /// Parses a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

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
