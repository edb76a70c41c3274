//! What a system is to the rest of orbitscope: its [`System`] (the menu entries it serves, how
//! it reads its scenario sections, how it starts), its menu entries ([`Scenario`]: a name) and
//! its typed configuration, kept with every other system's in [`SystemConfigs`].

use std::any::Any;
use std::fmt;
use std::panic::{RefUnwindSafe, UnwindSafe};
use std::sync::Arc;

use super::cycle::Cycle;
use super::file::{ScenarioError, ScenarioFile};
use super::live::LiveSystem;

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
    /// The scenario's named numbers as its file names them (`walker.slope_rad`, …), with
    /// their values in `configs`: what the command line's overrides, `sweep --param` and
    /// scripts set. None by default.
    fn params(&self, scenario: Scenario, configs: &SystemConfigs) -> Vec<(String, f64)> {
        let _ = (scenario, configs);
        Vec::new()
    }
    /// Sets named numbers of [`System::params`] together, then checks the result (an error
    /// names the number and what is allowed; `configs` is unchanged then).
    fn set_params(
        &self,
        scenario: Scenario,
        values: &[(&str, f64)],
        configs: &mut SystemConfigs,
    ) -> Result<(), String> {
        match values.first() {
            None => Ok(()),
            Some((name, _)) => Err(unknown_param(self, scenario, name, configs)),
        }
    }
    /// The periodic cycle of the menu entry (or file kind) `scenario` configured by
    /// `configs`, found by the system's own method; `None` where the system has no cycle to
    /// report, an error (one line) where the method finds none.
    fn cycle(&self, scenario: Scenario, configs: &SystemConfigs) -> Option<Result<Cycle, String>> {
        let _ = (scenario, configs);
        None
    }
    /// The return map of the scenario's cycle on its section (what a basin walks); `None`
    /// where the system walks none this way.
    fn returns(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
    ) -> Option<Result<Box<dyn super::cycle::Returns>, String>> {
        let _ = (scenario, configs);
        None
    }
    /// The hybrid transverse linearization of the scenario's cycle (A(τ), B(τ), the jump L,
    /// the monodromy); `None` where the system has none.
    fn transverse(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
    ) -> Option<Result<super::Transverse, String>> {
        let _ = (scenario, configs);
        None
    }
    /// The hybrid transverse LQR designed on the scenario's cycle with the weights `ask` asks
    /// for (the scenario's own where it asks none); `None` where the system has no input to
    /// design it for.
    fn lqr(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
        ask: &super::LqrAsk,
    ) -> Option<Result<super::Lqr, String>> {
        let _ = (scenario, configs, ask);
        None
    }
    /// Starts the system on the menu entry `scenario`, configured from `configs`.
    fn start(&self, scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem>;
}

/// The error of a name that is not one of `system`'s [`System::params`].
pub fn unknown_param(
    system: &(impl System + ?Sized),
    scenario: Scenario,
    name: &str,
    configs: &SystemConfigs,
) -> String {
    let names = system.params(scenario, configs);
    let names: Vec<&str> = names.iter().map(|(n, _)| n.as_str()).collect();
    super::cycle::unknown(system.id(), name, &names)
}

/// A registered system, compared and printed by its registry name (what a loaded scenario
/// keeps of the system that read it).
#[derive(Clone, Copy)]
pub struct SystemRef(pub &'static dyn System);

impl std::ops::Deref for SystemRef {
    type Target = dyn System;
    fn deref(&self) -> &Self::Target {
        self.0
    }
}

impl PartialEq for SystemRef {
    fn eq(&self, other: &Self) -> bool {
        self.0.id() == other.0.id()
    }
}

impl fmt::Debug for SystemRef {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0.id())
    }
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
/// torque). Made by the systems' folders (and found by name with `crate::registry::scenario`).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
pub struct Scenario(&'static str);

impl Scenario {
    /// The entry named `name` (for a system's own constants; it must list it in
    /// [`System::builtins`]).
    pub const fn new(name: &'static str) -> Self {
        Self(name)
    }

    /// Name for menus, scenario files and the command line.
    pub fn name(self) -> &'static str {
        self.0
    }
}

impl fmt::Debug for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:?}", self.0)
    }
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
    /// Equal to the configuration of its type in `configs` (that type's default where none
    /// is set).
    fn same_in(&self, configs: &SystemConfigs) -> bool;
}

impl<C: Config> StoredConfig for C {
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn same(&self, other: &dyn StoredConfig) -> bool {
        other.as_any().downcast_ref::<C>() == Some(self)
    }
    fn same_in(&self, configs: &SystemConfigs) -> bool {
        *self == configs.get::<C>()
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

    /// Every configuration set here equals the one of its type in `other` (that type's
    /// default where `other` sets none): what these configure, `other` configures alike.
    pub fn agree_with(&self, other: &SystemConfigs) -> bool {
        self.entries.iter().all(|e| e.same_in(other))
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
