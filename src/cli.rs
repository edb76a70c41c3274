//! The command line's seam: the verbs every system may answer (`analyze`, `simulate`,
//! `sweep`, `basin`, `plan`), each system's subcommands under them (its `cli.rs`, a
//! [`SystemCli`]) and [`REGISTRY`], one line per system. `orbitscope VERB SYSTEM [OPTIONS]`
//! is built from it: `main.rs` names no system.

use anyhow::{Result, bail};
use clap::{ArgMatches, Command};

use crate::systems;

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
    /// Runs `verb` with the options parsed by [`SystemCli::command`].
    fn run(&self, verb: Verb, matches: &ArgMatches) -> Result<()>;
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

/// Whether `orbitscope VERB --scenario NAME` runs for a scenario of kind `kind` (a menu entry
/// or a file kind), and why not.
pub fn cell(kind: crate::seam::Scenario, verb: Verb) -> Cell {
    let id = crate::registry::system_of(kind);
    let Some(cli) = REGISTRY.iter().find(|s| s.id() == id) else {
        return Cell::No("the system has no command line".into());
    };
    match cli.command(verb) {
        None => Cell::No(cli.why_not(verb).to_string()),
        Some(cmd) if !cmd.get_arguments().any(|a| a.get_id() == "scenario") => Cell::No(format!(
            "takes no scenario file: run `orbitscope {} {id}`",
            verb.name()
        )),
        Some(_) => match cli.refuses(verb, kind) {
            Some(why) => Cell::No(why.to_string()),
            None => Cell::Runs,
        },
    }
}

/// One cell of the method × scenario table: the command line that runs it, or why there is
/// none.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Cell {
    /// `orbitscope VERB --scenario NAME` runs.
    Runs,
    /// It does not, for this reason.
    No(String),
}

/// The method × scenario table from the registries: every built-in scenario (rows, menu
/// order) by every verb (columns, [`Verb::ALL`] order), as `orbitscope VERB --scenario NAME`
/// routes it.
pub fn methods() -> Vec<(crate::seam::Scenario, Vec<Cell>)> {
    crate::registry::scenarios()
        .map(|scenario| {
            let cells = Verb::ALL
                .into_iter()
                .map(|verb| cell(scenario, verb))
                .collect();
            (scenario, cells)
        })
        .collect()
}

/// [`methods`] as a Markdown table with the reasons of the empty cells under it.
pub fn methods_text() -> String {
    let table = methods();
    let mut out = String::from("| scenario |");
    for verb in Verb::ALL {
        out.push_str(&format!(" {} |", verb.name()));
    }
    out.push_str("\n|---|");
    out.push_str(&"---|".repeat(Verb::ALL.len()));
    out.push('\n');
    let mut reasons: Vec<String> = Vec::new();
    for (scenario, cells) in &table {
        out.push_str(&format!("| {} |", scenario.name()));
        for cell in cells {
            match cell {
                Cell::Runs => out.push_str(" ✓ |"),
                Cell::No(why) => {
                    let k = match reasons.iter().position(|r| r == why) {
                        Some(k) => k,
                        None => {
                            reasons.push(why.clone());
                            reasons.len() - 1
                        }
                    };
                    out.push_str(&format!(" – ({}) |", k + 1));
                }
            }
        }
        out.push('\n');
    }
    out.push_str("\n✓: `orbitscope VERB --scenario NAME` runs (a file of the same kind too).\n");
    for (k, why) in reasons.iter().enumerate() {
        out.push_str(&format!("({}) {why}\n", k + 1));
    }
    out
}

/// Every system's command line, one line each.
pub static REGISTRY: [&dyn SystemCli; 6] = [
    &systems::compass::cli::CompassCli,
    &systems::planned::cli::PlannedCli,
    &systems::devil_stick::cli::StickCli,
    &systems::toy::cli::ToyCli,
    &systems::linkage::cli::LinkageCli,
    &systems::kneed::cli::KneedCli,
];

/// `cli` with the verbs added, each listing the systems that answer it.
pub fn with_verbs(mut cli: Command) -> Command {
    for verb in Verb::ALL {
        let mut sub = Command::new(verb.name())
            .about(verb.about())
            .subcommand_required(true)
            .arg_required_else_help(true)
            .subcommand_value_name("SYSTEM")
            .subcommand_help_heading("Systems")
            .after_help(format!(
                "Or: orbitscope {} --scenario NAME|FILE [OPTIONS] — the system is the scenario's kind.",
                verb.name()
            ));
        for system in REGISTRY {
            if let Some(c) = system.command(verb) {
                sub = sub.subcommand(c);
            }
        }
        cli = cli.subcommand(sub);
    }
    cli
}

/// Runs a verb's subcommand if `name` is a verb (`None` otherwise: a command of the shell).
pub fn run_verb(name: &str, matches: &ArgMatches) -> Option<Result<()>> {
    let verb = Verb::ALL.into_iter().find(|v| v.name() == name)?;
    let Some((system, args)) = matches.subcommand() else {
        return Some(Err(anyhow::anyhow!("{name} needs a system")));
    };
    Some(match REGISTRY.iter().find(|s| s.id() == system) {
        Some(s) => s.run(verb, args),
        None => Err(anyhow::anyhow!("{name}: no system {system}")),
    })
}

/// `orbitscope VERB --scenario NAME|FILE [OPTIONS]`: the system comes from the scenario (its
/// `kind`), so the command line is rewritten to `orbitscope VERB SYSTEM --scenario …`. Other
/// command lines are returned unchanged. The error says what is wrong: an unreadable
/// scenario, a system that does not answer the verb, or one whose subcommand takes no
/// scenario.
pub fn route_by_scenario(
    args: Vec<std::ffi::OsString>,
) -> std::result::Result<Vec<std::ffi::OsString>, String> {
    let text = |k: usize| args.get(k).and_then(|a| a.to_str());
    let Some(verb) = text(1).and_then(|v| Verb::ALL.into_iter().find(|x| x.name() == v)) else {
        return Ok(args);
    };
    let name = match text(2) {
        Some("--scenario") => match text(3) {
            Some(n) => n.to_string(),
            None => return Ok(args),
        },
        Some(a) if a.starts_with("--scenario=") => a["--scenario=".len()..].to_string(),
        _ => return Ok(args),
    };
    let sc = crate::scenario::load(&name).map_err(|e| e.to_string())?;
    let id = crate::registry::system_of(sc.kind);
    if let Cell::No(why) = cell(sc.kind, verb) {
        return Err(format!(
            "{name} is a {id} scenario, and `{} {id}` does not run on it: {why} (`orbitscope methods` lists what runs)",
            verb.name()
        ));
    }
    let mut out = args;
    out.insert(2, id.into());
    Ok(out)
}

/// The help of a `--scenario` option: `lead`, the built-in names from the registry, `tail`.
pub fn scenario_help(lead: &str, tail: &str) -> String {
    let names: Vec<&str> = crate::registry::builtins()
        .map(|b| b.scenario.name())
        .collect();
    format!("{lead} ({}){tail}", names.join(", "))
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

/// The options that name a command's output files: a part's stored command never writes them
/// (`orbitscope merge` takes its own).
pub const OUTPUT_OPTIONS: [&str; 3] = ["png", "csv", "svg"];

/// Options that do not change a computation's items (stdout's form, the shard's own options).
const NOT_THE_COMPUTATION: [&str; 3] = ["json", "shard", "partial"];

/// A sharded computation, from the command stored in a part.
#[derive(Clone, Debug, PartialEq)]
pub struct Computation {
    /// The stored command without its output options (`basin compass --grid 64 …`).
    pub args: Vec<String>,
    /// Every option that identifies the computation, defaults included, sorted by name
    /// (`--grid`, `64`): two parts agree when these agree.
    pub options: Vec<crate::shard::ParsedOption>,
    /// The output options the system's command takes (`png`, `csv`, `svg`).
    pub outputs: Vec<&'static str>,
    /// `VERB SYSTEM`.
    pub name: String,
}

/// The verbs a part's command may be: those whose items shard.
const SHARDED_VERBS: [Verb; 2] = [Verb::Basin, Verb::Sweep];

/// Parses a part's stored command (the arguments after the program name) with the command
/// line's own parser, restricted to the verbs that shard; its output options are dropped (and a
/// command that still names an output after that is refused).
pub fn parse_computation(command: &[String]) -> std::result::Result<Computation, String> {
    let parse = |args: &[String]| -> std::result::Result<(String, String, ArgMatches), String> {
        let mut argv: Vec<std::ffi::OsString> = vec!["orbitscope".into()];
        argv.extend(args.iter().map(std::ffi::OsString::from));
        let argv = route_by_scenario(argv)?;
        let verb = argv
            .get(1)
            .and_then(|v| v.to_str())
            .and_then(|v| SHARDED_VERBS.into_iter().find(|x| x.name() == v))
            .ok_or_else(|| "not a command that shards (basin, sweep)".to_string())?;
        let mut root = Command::new("orbitscope");
        let mut sub = Command::new(verb.name()).subcommand_required(true);
        for system in REGISTRY {
            if let Some(c) = system.command(verb) {
                sub = sub.subcommand(c);
            }
        }
        root = root.subcommand(sub);
        let m = root.try_get_matches_from(argv).map_err(|e| {
            e.render()
                .to_string()
                .lines()
                .next()
                .unwrap_or("")
                .trim_start_matches("error: ")
                .to_string()
        })?;
        let (_, vm) = m.subcommand().ok_or("no verb")?;
        let (system, sm) = vm.subcommand().ok_or("no system")?;
        Ok((verb.name().to_string(), system.to_string(), sm.clone()))
    };
    let (verb, system, _) = parse(command)?;
    // The output options and their values dropped (as `--png F` or `--png=F`).
    let mut args = Vec::new();
    let mut it = command.iter();
    while let Some(a) = it.next() {
        let is_output = |a: &str| OUTPUT_OPTIONS.iter().any(|o| a == format!("--{o}"));
        if is_output(a) {
            it.next();
        } else if !OUTPUT_OPTIONS
            .iter()
            .any(|o| a.starts_with(&format!("--{o}=")))
        {
            args.push(a.clone());
        }
    }
    let (_, _, m) = parse(&args)?;
    if let Some(o) = OUTPUT_OPTIONS.iter().find(|o| {
        m.try_contains_id(o).unwrap_or(false)
            && m.value_source(o) == Some(clap::parser::ValueSource::CommandLine)
    }) {
        return Err(format!(
            "it names an output (--{o}) in a form merge cannot take out"
        ));
    }
    let mut options: Vec<crate::shard::ParsedOption> = m
        .ids()
        .map(|id| id.as_str())
        .filter(|id| !OUTPUT_OPTIONS.contains(id) && !NOT_THE_COMPUTATION.contains(id))
        .map(|id| {
            let values = m
                .get_raw(id)
                .map(|v| {
                    v.map(|x| x.to_string_lossy().into_owned())
                        .collect::<Vec<_>>()
                        .join(",")
                })
                .unwrap_or_default();
            (format!("--{}", id.replace('_', "-")), values)
        })
        .collect();
    options.sort();
    let outputs = REGISTRY
        .iter()
        .find(|s| s.id() == system)
        .and_then(|s| {
            Verb::ALL
                .into_iter()
                .find(|v| v.name() == verb)
                .and_then(|v| s.command(v))
        })
        .map(|c| {
            OUTPUT_OPTIONS
                .into_iter()
                .filter(|o| c.get_arguments().any(|a| a.get_id() == *o))
                .collect()
        })
        .unwrap_or_default();
    Ok(Computation {
        args,
        options,
        outputs,
        name: format!("{verb} {system}"),
    })
}

/// The parser of a count option with its documented bounds, checked at parse time (clap's
/// usage error, status 2): `#[arg(long, value_parser = crate::cli::count(1, 1_000_000))]`.
pub fn count(min: u64, max: u64) -> clap::builder::RangedU64ValueParser<usize> {
    clap::builder::RangedU64ValueParser::<usize>::new().range(min..=max)
}

/// The most steps (strides, strikes) a `simulate` walks.
pub const MAX_STEPS: u64 = 1_000_000;
/// The most returns a basin's start is followed for.
pub const MAX_RETURNS: u64 = 10_000;
/// The most cells on a side of a basin's grid.
pub const MAX_GRID: u64 = 4096;
