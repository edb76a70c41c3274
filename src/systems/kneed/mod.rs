//! The kneed walker: its own registered system (`kneed`, menu entry `kneed-walker`, the
//! `[kneed]` scenario section) — a three-link linkage whose knee locks at the knee strike
//! ([`model`]), walked live (its `live` driver) and drawn by the linkage's views ([`panel`]).

pub mod cli;
pub mod cycle_view;
mod live;
pub mod model;
pub mod panel;

use std::sync::Arc;

use crate::seam::{Builtin, Cycle, Descriptor, LiveSystem, Model, Returns, Scenario};
use crate::seam::{ScenarioError, ScenarioFile};
use crate::systems::linkage::MAX_STATE;
use crate::systems::linkage::scenario::LinkageScenario;

/// The registry's name of the system.
pub const ID: &str = "kneed";
/// The menu entry.
pub const KNEED_WALKER: Scenario = Scenario::new("kneed-walker");

static BUILTINS: [Builtin; 1] = [Builtin {
    scenario: KNEED_WALKER,
    toml: include_str!("../../../assets/scenarios/kneed-walker.toml"),
}];

/// What the kneed walker starts from.
#[derive(Clone, Debug, PartialEq)]
pub struct KneedConfig {
    /// The walker read from a file: a linkage with `[linkage.lock]`; `None`: the built-in
    /// one ([`KneedConfig::description`]).
    pub file: Option<Arc<LinkageScenario>>,
    /// Newton's start z = (q0, q̇0, q̇1).
    pub guess: [f64; 3],
    /// Offset of x*(0+) at every reset (δq, δq̇ per link), re-projected on the section.
    pub perturbation: Vec<f64>,
}

impl Default for KneedConfig {
    /// The built-in walker (its file's guess is Hsu Chen's, [`model::GAIT_GUESS`]).
    fn default() -> Self {
        Self {
            file: None,
            guess: model::GAIT_GUESS,
            perturbation: Vec::new(),
        }
    }
}

impl KneedConfig {
    /// The walker: the file read, else the built-in file (an error only if that one were
    /// broken; a test reads it).
    pub fn description(&self) -> Result<Arc<LinkageScenario>, String> {
        if let Some(d) = &self.file {
            return Ok(d.clone());
        }
        let file = ScenarioFile {
            source: KNEED_WALKER.name(),
            text: BUILTINS[0].toml,
        };
        read(&file)
            .map_err(|e| e.to_string())?
            .file
            .ok_or_else(|| "the built-in kneed walker has no description".to_string())
    }
}

/// Reads a kneed walker: a `[linkage]` section with `[linkage.lock]` (validated like every
/// linkage file); the guess from `[linkage.gait]` (q0, q̇0 and the swing leg's rate) or Hsu
/// Chen's.
pub fn read(file: &ScenarioFile<'_>) -> Result<KneedConfig, ScenarioError> {
    let d = crate::systems::linkage::scenario::read(file)?;
    if d.lock.is_none() {
        return Err(file.range(
            "linkage",
            "lock",
            "none",
            "a [linkage.lock] table: a kneed walker's knee",
        ));
    }
    let guess = d
        .gait_guess
        .as_ref()
        .map_or(model::GAIT_GUESS, |g| [g[0], g[1], g[3]]);
    Ok(KneedConfig {
        file: Some(Arc::new(d)),
        guess,
        perturbation: vec![0.0; MAX_STATE],
    })
}

/// The kneed walker in the registry.
pub struct KneedSystem;

/// The registry's entry.
pub static SYSTEM: KneedSystem = KneedSystem;

impl Model for KneedSystem {
    type Config = KneedConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &ScenarioFile<'_>,
        k: &mut KneedConfig,
    ) -> Result<(), ScenarioError> {
        let c = read(file)?;
        k.file = c.file;
        k.guess = c.guess;
        Ok(())
    }

    fn describe(&self, _scenario: Scenario, c: &KneedConfig) -> Vec<String> {
        let d = match c.description() {
            Ok(d) => d,
            Err(e) => return vec![format!("kneed walker: {e}")],
        };
        let mut out = vec![format!(
            "kneed walker on slope {} rad, g = {} m/s²; the knee joins {:?} and {:?}",
            d.slope_rad, d.linkage.gravity_m_s2, d.linkage.links[1].name, d.linkage.links[2].name
        )];
        for l in &d.linkage.links {
            let extra: f64 = l.point_masses.iter().map(|p| p.1).sum();
            out.push(format!(
                "  {:?}: {} m, {} kg at {} m, point masses {} kg",
                l.name, l.length_m, l.mass_kg, l.com_m, extra
            ));
        }
        out.push(format!("  gait guess z = (q0, q̇0, q̇1) = {:?}", c.guess));
        out
    }

    fn set_perturbation(&self, text: &str, c: &mut KneedConfig) -> Result<(), String> {
        let v: Vec<f64> = text
            .split(',')
            .map(|x| x.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .map_err(|_| {
                format!(
                    "--perturb for the kneed walker is 6 numbers (δq, δq̇ per link), got {text:?}"
                )
            })?;
        Descriptor::check(crate::systems::linkage::descriptor(3).perturbation, &v)?;
        c.perturbation = v;
        Ok(())
    }

    fn params(&self, _scenario: Scenario, c: &KneedConfig) -> Vec<(String, f64)> {
        c.description()
            .map(|d| crate::seam::cycle::params_of(&*d))
            .unwrap_or_default()
    }

    fn set_params(
        &self,
        _scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut KneedConfig,
    ) -> Result<(), String> {
        let mut d = (*c.description()?).clone();
        crate::seam::cycle::set_params_of(ID, &mut d, values)?;
        model::KneedWalker::from_scenario(&d).map_err(|e| e.to_string())?;
        c.file = Some(Arc::new(d));
        Ok(())
    }

    fn cycle(&self, _scenario: Scenario, c: &KneedConfig) -> Option<Result<Cycle, String>> {
        Some(cycle(c))
    }

    fn returns(
        &self,
        _scenario: Scenario,
        c: &KneedConfig,
    ) -> Option<Result<Box<dyn Returns>, String>> {
        let r = c.description().and_then(|d| {
            let w = model::KneedWalker::from_scenario(&d).map_err(|e| e.to_string())?;
            KneedReturns::new(w, c.guess)
        });
        Some(r.map(|r| Box::new(r) as Box<dyn Returns>))
    }

    fn start(&self, _scenario: Scenario, c: KneedConfig) -> Box<dyn LiveSystem> {
        live::start(c)
    }
}

/// The kneed walker's gait as every method reads it: Newton shooting on the section after the
/// heel strike (knee straight), the multipliers of the stride (both impacts). Its contact
/// forces are not checked yet.
fn cycle(c: &KneedConfig) -> Result<Cycle, String> {
    let d = c.description()?;
    let w = model::KneedWalker::from_scenario(&d).map_err(|e| e.to_string())?;
    let g = model::find_gait(&w, &nalgebra::Vector3::from(c.guess), cli::KNEED_TOL)
        .map_err(|e| format!("kneed walker at slope {} rad: {e}", w.slope_rad()))?;
    let mut multipliers = g.multipliers.clone();
    multipliers.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    Ok(Cycle {
        period_s: g.stride.step_time_s,
        start: ["q0_rad", "dq0_rad_s", "dq1_rad_s"]
            .iter()
            .zip(g.z.iter())
            .map(|(n, v)| (n.to_string(), *v))
            .collect(),
        multipliers,
        map: "the passive walker's stride (knee strike, then heel strike)".into(),
        route: crate::seam::Route::Variational,
        unphysical: None,
    })
}

/// The default half-ranges of `basin kneed`'s slice, rad/s.
pub const BASIN_HALF_RANGE_RAD_S: [f64; 2] = [0.4, 0.8];
/// How `basin kneed` speaks of fates.
const FATE_WORDS: crate::methods::basin::FateWords = crate::methods::basin::FateWords {
    caught: "converged",
    count: "strides",
    fell: "fell",
    unit: "stride",
    other: "another attractor (a periodic walk)",
};
/// Integration tolerance of the basin's strides (each start's fate, not its digits).
const BASIN_TOL: f64 = 1e-10;

/// The kneed walker's return map, stride by stride (knee strike, then heel strike), on the
/// section after the heel strike with the knee straight, z = (q0, q̇0, q̇1): what its basin
/// walks.
pub struct KneedReturns {
    walker: model::KneedWalker,
    z_star: nalgebra::Vector3<f64>,
    period_s: f64,
    rho: f64,
    tol: f64,
}

impl KneedReturns {
    /// The gait of `walker` (Newton shooting from `guess`) and its return map.
    pub fn new(walker: model::KneedWalker, guess: [f64; 3]) -> Result<Self, String> {
        let g = model::find_gait(&walker, &nalgebra::Vector3::from(guess), cli::KNEED_TOL)
            .map_err(|e| format!("kneed walker at slope {} rad: {e}", walker.slope_rad()))?;
        Ok(Self::of(walker, &g))
    }

    /// The return map of `walker` through its gait `g`.
    pub fn of(walker: model::KneedWalker, g: &model::KneedGait) -> Self {
        Self {
            rho: g
                .multipliers
                .iter()
                .map(|c| c[0].hypot(c[1]))
                .fold(0.0, f64::max),
            period_s: g.stride.step_time_s,
            z_star: g.z,
            tol: BASIN_TOL,
            walker,
        }
    }
}

impl Returns for KneedReturns {
    fn coords(&self) -> Vec<String> {
        [
            "q0 after the heel strike (rad)",
            "q̇0 after the heel strike (rad/s)",
            "q̇1 after the heel strike (rad/s)",
        ]
        .map(String::from)
        .to_vec()
    }

    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }

    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        ([1, 2], BASIN_HALF_RANGE_RAD_S)
    }

    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let z = nalgebra::Vector3::from_column_slice(z);
        model::stride(&self.walker, &z, self.tol, false)
            .ok()
            .map(|(s, _)| s.z.as_slice().to_vec())
    }

    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }

    fn state_names(&self) -> Vec<String> {
        model::STATE_NAMES.map(String::from).to_vec()
    }

    /// The stride traced as [`Returns::step`] walks it: the knee strike within 10 s, then the
    /// heel strike within 10 s of it; any other event first fails.
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        use crate::dynamics::HybridSystem;
        let x0 = self
            .walker
            .lift(&nalgebra::Vector3::from_column_slice(z.get(..3)?));
        let opts = crate::dynamics::SimOptions::with_tol(self.tol);
        let rule = |k: usize, guard: usize| match (k, guard) {
            (0, model::KNEE_STRIKE) => None,
            (1, model::HEEL_STRIKE) => Some(true),
            _ => Some(false),
        };
        let traced = crate::methods::poincare::trace(&self.walker, x0, opts, 10.0, 2, dt, rule);
        let next = traced
            .end
            .map(|x| self.walker.coords(&x).as_slice().to_vec());
        Some(crate::seam::cycle::Trace::of(
            traced,
            self.walker.guards(),
            next,
        ))
    }

    fn words(&self) -> crate::methods::basin::FateWords {
        FATE_WORDS
    }

    fn period_and_radius(&self) -> (f64, f64) {
        (self.period_s, self.rho)
    }

    fn what(&self) -> &'static str {
        "gait"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_configuration_is_the_built_in_file() {
        let c = KneedConfig::default();
        let d = c.description().unwrap();
        assert!(d.lock.is_some());
        let file = ScenarioFile {
            source: KNEED_WALKER.name(),
            text: BUILTINS[0].toml,
        };
        // The default's guess is the built-in file's.
        assert_eq!(read(&file).unwrap().guess, c.guess);
    }
}
