//! A system written against its own configuration: [`Model`] is what [`System`] asks, typed —
//! each call gets the system's configuration, not the bag of every system's. Every `Model` is
//! a [`System`]: the one implementation below takes the configuration out of
//! [`SystemConfigs`] (its default when none is set) and puts a changed one back, whole or not
//! at all.

use super::cycle::{Cycle, Returns, unknown};
use super::file::{ScenarioError, ScenarioFile};
use super::live::LiveSystem;
use super::system::{Builtin, Config, Scenario, System, SystemConfigs};

/// A registered system, typed by its configuration.
pub trait Model: Sync {
    /// What a scenario of this system configures (kept in [`SystemConfigs`]).
    type Config: Config;
    /// The registry's name (the folder's, with dashes).
    const ID: &'static str;
    /// The menu entries it serves, each with its built-in scenario file, in menu order.
    const BUILTINS: &'static [Builtin];
    /// Further kinds a scenario file may name for this system (a user's linkage file).
    fn file_kinds(&self) -> &'static [Scenario] {
        &[]
    }
    /// Reads this system's sections of a file of kind `scenario` into `config` (errors name
    /// the file, the line, the field, the value and what is allowed).
    fn read(
        &self,
        scenario: Scenario,
        file: &ScenarioFile<'_>,
        config: &mut Self::Config,
    ) -> Result<(), ScenarioError>;
    /// What the scenario sets, one line each (`orbitscope scenario check`).
    fn describe(&self, scenario: Scenario, config: &Self::Config) -> Vec<String>;
    /// Sets the perturbation of the start from the command line's `--perturb` text.
    fn set_perturbation(&self, text: &str, config: &mut Self::Config) -> Result<(), String>;
    /// The scenario's named numbers as its file names them ([`System::params`]); none by
    /// default.
    fn params(&self, scenario: Scenario, config: &Self::Config) -> Vec<(String, f64)> {
        let _ = (scenario, config);
        Vec::new()
    }
    /// Sets named numbers of [`Self::params`] together and checks the result
    /// ([`System::set_params`]; `config` is dropped on an error). By default every name is
    /// unknown.
    fn set_params(
        &self,
        scenario: Scenario,
        values: &[(&str, f64)],
        config: &mut Self::Config,
    ) -> Result<(), String> {
        match values.first() {
            None => Ok(()),
            Some((name, _)) => {
                let known = self.params(scenario, config);
                let known: Vec<&str> = known.iter().map(|(n, _)| n.as_str()).collect();
                Err(unknown(Self::ID, name, &known))
            }
        }
    }
    /// The scenario's cycle ([`System::cycle`]); none by default.
    fn cycle(&self, scenario: Scenario, config: &Self::Config) -> Option<Result<Cycle, String>> {
        let _ = (scenario, config);
        None
    }
    /// The return map of the scenario's cycle ([`System::returns`]); none by default.
    fn returns(
        &self,
        scenario: Scenario,
        config: &Self::Config,
    ) -> Option<Result<Box<dyn Returns>, String>> {
        let _ = (scenario, config);
        None
    }
    /// The cycle's hybrid transverse linearization ([`System::transverse`]); none by default.
    fn transverse(
        &self,
        scenario: Scenario,
        config: &Self::Config,
    ) -> Option<Result<super::Transverse, String>> {
        let _ = (scenario, config);
        None
    }
    /// The transverse LQR designed on the cycle ([`System::lqr`]); none by default.
    fn lqr(
        &self,
        scenario: Scenario,
        config: &Self::Config,
        ask: &super::LqrAsk,
    ) -> Option<Result<super::Lqr, String>> {
        let _ = (scenario, config, ask);
        None
    }
    /// Starts the system on the menu entry `scenario` from `config`.
    fn start(&self, scenario: Scenario, config: Self::Config) -> Box<dyn LiveSystem>;
}

impl<M: Model> System for M {
    fn id(&self) -> &'static str {
        M::ID
    }

    fn builtins(&self) -> &'static [Builtin] {
        M::BUILTINS
    }

    fn file_kinds(&self) -> &'static [Scenario] {
        Model::file_kinds(self)
    }

    fn read_scenario(
        &self,
        scenario: Scenario,
        file: &ScenarioFile<'_>,
        configs: &mut SystemConfigs,
    ) -> Result<(), ScenarioError> {
        let mut c = configs.get::<M::Config>();
        self.read(scenario, file, &mut c)?;
        configs.set(c);
        Ok(())
    }

    fn describe(&self, scenario: Scenario, configs: &SystemConfigs) -> Vec<String> {
        Model::describe(self, scenario, &configs.get())
    }

    fn set_perturbation(&self, text: &str, configs: &mut SystemConfigs) -> Result<(), String> {
        let mut c = configs.get::<M::Config>();
        Model::set_perturbation(self, text, &mut c)?;
        configs.set(c);
        Ok(())
    }

    fn params(&self, scenario: Scenario, configs: &SystemConfigs) -> Vec<(String, f64)> {
        Model::params(self, scenario, &configs.get())
    }

    fn set_params(
        &self,
        scenario: Scenario,
        values: &[(&str, f64)],
        configs: &mut SystemConfigs,
    ) -> Result<(), String> {
        let mut c = configs.get::<M::Config>();
        Model::set_params(self, scenario, values, &mut c)?;
        configs.set(c);
        Ok(())
    }

    fn cycle(&self, scenario: Scenario, configs: &SystemConfigs) -> Option<Result<Cycle, String>> {
        Model::cycle(self, scenario, &configs.get())
    }

    fn returns(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
    ) -> Option<Result<Box<dyn Returns>, String>> {
        Model::returns(self, scenario, &configs.get())
    }

    fn transverse(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
    ) -> Option<Result<super::Transverse, String>> {
        Model::transverse(self, scenario, &configs.get())
    }

    fn lqr(
        &self,
        scenario: Scenario,
        configs: &SystemConfigs,
        ask: &super::LqrAsk,
    ) -> Option<Result<super::Lqr, String>> {
        Model::lqr(self, scenario, &configs.get(), ask)
    }

    fn start(&self, scenario: Scenario, configs: &SystemConfigs) -> Box<dyn LiveSystem> {
        Model::start(self, scenario, configs.get())
    }
}
