//! A system's command-line side, below the systems: the verbs every system may answer
//! (`analyze`, `simulate`, `sweep`, `basin`, `plan`), the [`SystemCli`] a system's `cli.rs`
//! implements, and the options and parsers their subcommands share (counts with bounds,
//! `--slope-deg`, `--shard`). The command line that lists the systems and routes a verb to one
//! (`crate::cli`) is above the registry; it hands a system's commands the scenario
//! [`Loader`], so that nothing here or in a system names the registry.

pub mod basin;
pub mod generic;

use anyhow::{Result, bail};
use clap::{ArgMatches, Command};

use crate::seam::{LoadedScenario, ScenarioError, System};

/// Reads a built-in scenario by name or a file by path (the shell's loader,
/// `crate::scenario::load`, which knows every system).
pub type Loader = fn(&str) -> std::result::Result<LoadedScenario, ScenarioError>;

/// Marks where a `--scenario` option's help lists the built-in names; the command line
/// (`crate::cli`) fills it in from the registry.
pub const BUILTINS: &str = "{builtins}";

/// A verb of the command line that each system answers in its own way (or not at all).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Verb {
    /// Find the periodic cycle and analyse its stability.
    Analyze,
    /// Run from the cycle (or a perturbed start) and report every step.
    Simulate,
    /// Follow the cycle over a parameter range: branches, bifurcations, the diagram.
    Sweep,
    /// Classify starting points on a 2-D slice of a section through the cycle.
    Basin,
    /// Plan a hybrid cycle on a parametric virtual holonomic constraint.
    Plan,
}

impl Verb {
    /// Every verb, in the help's order.
    pub const ALL: [Verb; 5] = [
        Verb::Analyze,
        Verb::Simulate,
        Verb::Sweep,
        Verb::Basin,
        Verb::Plan,
    ];

    /// The word typed.
    pub fn name(self) -> &'static str {
        match self {
            Verb::Analyze => "analyze",
            Verb::Simulate => "simulate",
            Verb::Sweep => "sweep",
            Verb::Basin => "basin",
            Verb::Plan => "plan",
        }
    }

    /// One line of help.
    pub fn about(self) -> &'static str {
        match self {
            Verb::Analyze => "Find the periodic cycle of a system and analyse its stability.",
            Verb::Simulate => {
                "Run from the cycle (or a perturbed start) and report every step or revolution."
            }
            Verb::Sweep => {
                "Follow the cycle over a parameter range: branches with multipliers, located bifurcations and the brute-force diagram."
            }
            Verb::Basin => {
                "Classify starting points on a 2-D slice of a section through the cycle: caught (and when), another attractor, fall or drop."
            }
            Verb::Plan => {
                "Plan a hybrid cycle on a parametric virtual holonomic constraint and check it by simulating the closed loop."
            }
        }
    }
}

/// A system's command-line side.
pub trait SystemCli: Sync {
    /// The registry's name of the system (the subcommand typed after a verb).
    fn id(&self) -> &'static str;
    /// The system's subcommand under `verb` (named [`SystemCli::id`], with its options), if it
    /// answers that verb.
    fn command(&self, verb: Verb) -> Option<Command>;
    /// Runs `verb` with the options parsed by [`SystemCli::command`]; `load` reads the
    /// scenario its `--scenario` names.
    fn run(&self, verb: Verb, matches: &ArgMatches, load: Loader) -> Result<()>;
    /// Why the system does not answer `verb` (for `orbitscope methods`); by default that it is
    /// not written yet.
    fn why_not(&self, verb: Verb) -> &'static str {
        let _ = verb;
        "not written yet"
    }
    /// Why `verb`, which the system answers, does not run on its menu entry `scenario` (a
    /// linkage whose cycle is planned is not swept in the slope); none by default.
    fn refuses(&self, verb: Verb, scenario: crate::seam::Scenario) -> Option<&'static str> {
        let _ = (verb, scenario);
        None
    }
}

/// `--slope-deg FROM:TO:N` as N slopes in rad, FROM to TO evenly (the sweeps' grid).
pub fn parse_slope_range_deg(s: &str) -> Result<Vec<f64>> {
    let parts: Vec<&str> = s.split(':').collect();
    let bad =
        || anyhow::anyhow!("--slope-deg must look like FROM:TO:N (e.g. 0.5:6:111), got {s:?}");
    if parts.len() != 3 {
        return Err(bad());
    }
    let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
    if !(a.is_finite() && b.is_finite()) || a >= b {
        bail!("--slope-deg range must have FROM < TO, got {s:?}");
    }
    if n < 2 {
        bail!("--slope-deg needs N ≥ 2 points, got {n}");
    }
    if n > 100_000 {
        bail!("--slope-deg N = {n} is too many points (at most 100000)");
    }
    if a <= -45.0 || b >= 45.0 {
        bail!("--slope-deg range must lie in (-45, 45) degrees");
    }
    Ok((0..n)
        .map(|k| (a + (b - a) * k as f64 / (n - 1) as f64).to_radians())
        .collect())
}

/// Parses a system's clap-derived options back from the matches of its subcommand.
pub fn args<T: clap::FromArgMatches>(matches: &ArgMatches) -> Result<T> {
    Ok(T::from_arg_matches(matches)?)
}

/// The subcommand `name` with the options of `T` (a clap-derived `Args`).
pub fn command<T: clap::Args>(name: &'static str, about: &'static str) -> Command {
    T::augment_args(Command::new(name))
        .about(about)
        .long_about(None)
}

/// The error of a verb a system registered but cannot run (a programming mistake).
pub fn unanswered(system: &str, verb: Verb) -> Result<()> {
    bail!("{} {system} is not a command", verb.name())
}

/// `--shard K/N --partial FILE`: the options of the commands whose items (a basin's rows, a
/// sweep's brute-force slopes) can be spread over machines; `orbitscope merge` puts the parts
/// together ([`crate::shard`]).
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ShardArgs {
    /// Run only the K-th of N interleaved slices of the items (a basin's rows, a sweep's
    /// slopes) and write them to --partial; `orbitscope merge PARTS…` then writes this
    /// command's outputs exactly as one run would.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<crate::shard::Shard>,
    /// The shard's partial result (JSON), for `orbitscope merge`.
    #[arg(long, value_name = "FILE")]
    pub partial: Option<std::path::PathBuf>,
}

impl ShardArgs {
    /// The options as the numerical side takes them (checked: both or neither).
    pub fn options(&self) -> Result<crate::shard::ShardOptions> {
        let o = crate::shard::ShardOptions {
            shard: self.shard,
            partial: self.partial.clone(),
        };
        o.validate()?;
        // An unwritable part fails before the work.
        crate::output::check_writable(o.partial.as_deref())?;
        Ok(o)
    }
}

/// What a shard says when it has written its part.
pub fn report_shard(o: &crate::shard::ShardOptions, total: usize, what: &str) -> Result<()> {
    if let (Some(s), Some(p)) = (o.shard, o.partial.as_ref()) {
        crate::outln!(
            "shard {}/{}: {} of {total} {what} written to {} (orbitscope merge combines the parts)",
            s.index,
            s.count,
            s.items(total).len(),
            p.display()
        );
    }
    Ok(())
}

/// The parser of a count option with its documented bounds, checked at parse time (clap's
/// usage error, status 2): `#[arg(long, value_parser = crate::verbs::count(1, 1_000_000))]`.
pub fn count(min: u64, max: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(min..=max)
}

/// The most steps (strides, strikes) a `simulate` walks.
pub const MAX_STEPS: u64 = 1_000_000;
/// The most returns a basin's start is followed for.
pub const MAX_RETURNS: u64 = 10_000;
/// The most cells on a side of a basin's grid.
pub const MAX_GRID: u64 = 4096;

/// The scenario `name` read by `load`, which must be one of `system`'s: another system's is
/// an error that names its kind and this system's own scenarios.
pub fn load_own(load: Loader, name: &str, system: &dyn System) -> Result<LoadedScenario> {
    let sc = load(name)?;
    if sc.system.id() != system.id() {
        let own: Vec<&str> = system
            .builtins()
            .iter()
            .map(|b| b.scenario.name())
            .collect();
        bail!(
            "scenario {name} is a {} scenario, not a {} one (try --scenario {})",
            sc.kind.name(),
            system.id(),
            own.join(" or ")
        );
    }
    Ok(sc)
}
