//! The systems orbitscope simulates, one folder each, and [`REGISTRY`], the one list that
//! names them.
//!
//! A system's folder holds everything about it: its model, its cycle, its controller, its
//! scenario sections and built-in scenario files, its live part (a
//! [`crate::live::LiveSystem`]), its frame (the plain data its views draw), its views and
//! panels and its command-line subcommands. What the rest of orbitscope needs from a folder
//! is its [`System`]: the menu entries it serves, how it reads its scenario sections and how
//! it starts. The shell, the scenario loader and the command line go through the registry
//! and name no system.

pub mod compass;
pub mod devil_stick;
pub mod kneed;
pub mod linkage;
pub mod planned;
pub mod toy;

use std::any::Any;
use std::fmt;
use std::panic::{RefUnwindSafe, UnwindSafe};
use std::sync::Arc;

use crate::live::LiveSystem;
use crate::scenario::{ScenarioError, ScenarioFile};

/// The registered systems, in menu order. Adding a system is one line here (and one in
/// `app::views::REGISTRY` for its views, which live on the UI side of the layering).
pub static REGISTRY: [&dyn System; 6] = [
    &compass::SYSTEM,
    &planned::SYSTEM,
    &devil_stick::SYSTEM,
    &toy::SYSTEM,
    &linkage::SYSTEM,
    &kneed::SYSTEM,
];

/// What a registered system gives the rest of orbitscope.
pub trait System: Sync {
    /// The registry's name (the folder's, with dashes).
    fn id(&self) -> &'static str;
    /// The menu entries it serves, each with its built-in scenario file, in menu order.
    fn builtins(&self) -> &'static [Builtin];
    /// Further kinds a scenario file may name for this system that are not menu entries of
    /// their own (a user's linkage file); none by default.
    fn file_kinds(&self) -> &'static [Scenario] {
        &[]
    }
    /// Reads this system's sections of a scenario file of kind `scenario` into `configs`
    /// (errors name the file, the line, the field, the value and what is allowed).
    fn read_scenario(
        &self,
        scenario: Scenario,
        file: &ScenarioFile<'_>,
        configs: &mut SystemConfigs,
    ) -> Result<(), ScenarioError>;
    /// What a scenario of this system sets, one line each (`orbitscope scenario check`).
    fn describe(&self, scenario: Scenario, configs: &SystemConfigs) -> Vec<String>;
    /// Sets the perturbation of the start from the command line's `--perturb` text.
    fn set_perturbation(&self, text: &str, configs: &mut SystemConfigs) -> Result<(), String>;
    /// Starts the system on the menu entry `scenario`, configured from `configs`.
    fn start(&self, scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem>;
}

/// A menu entry and its built-in scenario file.
#[derive(Clone, Copy, Debug)]
pub struct Builtin {
    /// The entry.
    pub scenario: Scenario,
    /// The TOML text (`assets/scenarios/<name>.toml`, embedded).
    pub toml: &'static str,
}

/// A menu entry: what a scenario file's `kind` names, what the scenario menu lists and what
/// `--scenario` picks. One system may serve several (the compass with and without its hip
/// torque). Made only by the systems' folders and [`Scenario::from_name`].
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Scenario(&'static str);

impl Scenario {
    /// The entry named `name` (for a system's own constants; it must list it in
    /// [`System::builtins`]).
    pub(crate) const fn new(name: &'static str) -> Self {
        Self(name)
    }

    /// Name for menus, scenario files and the command line.
    pub fn name(self) -> &'static str {
        self.0
    }

    /// Every registered entry, in menu order.
    pub fn all() -> impl Iterator<Item = Scenario> {
        builtins().map(|b| b.scenario)
    }

    /// Every kind a scenario file may name: the menu entries, then the systems' further file
    /// kinds.
    pub fn kinds() -> impl Iterator<Item = Scenario> {
        Self::all().chain(REGISTRY.iter().flat_map(|s| s.file_kinds().iter().copied()))
    }

    /// The entry (or file kind) of a name, if registered.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::kinds().find(|s| s.0 == name)
    }

    /// The system serving this entry.
    pub fn system(self) -> &'static dyn System {
        REGISTRY
            .iter()
            .copied()
            .find(|s| {
                s.builtins().iter().any(|b| b.scenario == self) || s.file_kinds().contains(&self)
            })
            .unwrap_or(REGISTRY[0])
    }
}

impl Default for Scenario {
    /// The first entry of the first system (the passive compass: what the app opens).
    fn default() -> Self {
        REGISTRY[0].builtins()[0].scenario
    }
}

impl fmt::Debug for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
}

/// Every registered built-in scenario, in menu order.
pub fn builtins() -> impl Iterator<Item = &'static Builtin> {
    REGISTRY.iter().flat_map(|s| s.builtins().iter())
}

/// Which system serves a menu entry (its registry name): entries served by the same system
/// share one live instance (the compass with and without its hip-torque controller walk the
/// same gait).
pub fn system_of(scenario: Scenario) -> &'static str {
    scenario.system().id()
}

/// Starts the system serving `scenario`, configured from `configs`, on that entry.
pub fn start(scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem> {
    scenario.system().start(scenario, configs)
}

/// A system's configuration, as kept in [`SystemConfigs`]: plain data with a default.
pub trait Config:
    Any + Clone + Default + PartialEq + fmt::Debug + Send + Sync + RefUnwindSafe + UnwindSafe
{
}

impl<C> Config for C where
    C: Any + Clone + Default + PartialEq + fmt::Debug + Send + Sync + RefUnwindSafe + UnwindSafe
{
}

/// A stored configuration, compared and printed through its concrete type.
trait StoredConfig: Send + Sync + RefUnwindSafe + UnwindSafe + fmt::Debug {
    fn as_any(&self) -> &dyn Any;
    fn same(&self, other: &dyn StoredConfig) -> bool;
}

impl<C: Config> StoredConfig for C {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn same(&self, other: &dyn StoredConfig) -> bool {
        other.as_any().downcast_ref::<C>() == Some(self)
    }
}

/// What each registered system starts from, one configuration per system, typed: a system
/// not configured starts from its configuration's default.
#[derive(Clone, Default)]
pub struct SystemConfigs {
    entries: Vec<Arc<dyn StoredConfig>>,
}

impl SystemConfigs {
    /// The configuration of type `C` (its default when none was set).
    pub fn get<C: Config>(&self) -> C {
        self.entries
            .iter()
            .find_map(|e| e.as_any().downcast_ref::<C>())
            .cloned()
            .unwrap_or_default()
    }

    /// Sets the configuration of type `C`.
    pub fn set<C: Config>(&mut self, config: C) {
        let entry: Arc<dyn StoredConfig> = Arc::new(config);
        match self.entries.iter().position(|e| e.as_any().is::<C>()) {
            Some(k) => self.entries[k] = entry,
            None => self.entries.push(entry),
        }
    }

    /// Changes the configuration of type `C` in place.
    pub fn update<C: Config>(&mut self, change: impl FnOnce(&mut C)) {
        let mut c = self.get::<C>();
        change(&mut c);
        self.set(c);
    }

    /// These configurations with `config` set.
    pub fn with<C: Config>(mut self, config: C) -> Self {
        self.set(config);
        self
    }
}

impl PartialEq for SystemConfigs {
    /// Equal when both set the same configurations to the same values.
    fn eq(&self, other: &Self) -> bool {
        self.entries.len() == other.entries.len()
            && self
                .entries
                .iter()
                .all(|e| other.entries.iter().any(|o| e.same(o.as_ref())))
    }
}

impl fmt::Debug for SystemConfigs {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.entries.iter()).finish()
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
