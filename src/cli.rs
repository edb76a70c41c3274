//! The command line's verbs over the registry: `orbitscope VERB SYSTEM [OPTIONS]` with every
//! registered system's subcommand under each verb (its `cli.rs`, a [`SystemCli`](crate::verbs::SystemCli)),
//! `orbitscope VERB --scenario NAME|FILE` routed to the system of the scenario's kind, the
//! method table (`orbitscope methods`) and a shard's stored command parsed back. `main.rs`
//! names no system; the systems' commands name neither this nor the registry
//! ([`crate::verbs`] is what they build on).

use anyhow::Result;
use clap::{ArgMatches, Command};

use crate::registry::{self, Entry, REGISTRY};
use crate::verbs::{BUILTINS, Verb};

/// Whether a system's scenarios name numbers that a sweep can follow its cycle in (one of its
/// built-ins names some).
fn sweeps_params(entry: &Entry) -> bool {
    // Read once per process: the built-in files do not change (the help, the method table and
    // the routing all ask).
    static NAMES: std::sync::OnceLock<Vec<&'static str>> = std::sync::OnceLock::new();
    NAMES
        .get_or_init(|| {
            REGISTRY
                .iter()
                .filter(|e| {
                    e.system.builtins().iter().any(|b| {
                        crate::scenario::load(b.scenario.name())
                            .is_ok_and(|sc| !sc.system.params(sc.kind, &sc.systems).is_empty())
                    })
                })
                .map(|e| e.cli.id())
                .collect()
        })
        .contains(&entry.cli.id())
}

/// The subcommand of `entry` under `verb`: the system's own, and under `sweep` the sweep over a
/// named number ([`crate::param_sweep`]) for every system whose scenarios name their numbers
/// (`--param` added to the system's own sweep, or the whole subcommand where it has none).
fn subcommand(entry: &Entry, verb: Verb) -> Option<Command> {
    let own = entry.cli.command(verb);
    if verb != Verb::Sweep || !sweeps_params(entry) {
        return own;
    }
    let generic = crate::verbs::command::<crate::param_sweep::ParamSweepArgs>(
        entry.cli.id(),
        "Follow the cycle over a named number of the scenario (--param NAME=FROM:TO:N): its multipliers at each value, the located stability changes and lost cycles.",
    );
    Some(match own {
        None => generic.mut_arg("param", |a| a.required(true)),
        Some(mut cmd) => {
            for arg in generic.get_arguments() {
                if !cmd.get_arguments().any(|a| a.get_id() == arg.get_id()) {
                    cmd = cmd.arg(arg.clone());
                }
            }
            cmd
        }
    })
}

/// The registry's entry of the system `id`.
fn entry_of(id: &str) -> Option<&'static Entry> {
    REGISTRY.iter().find(|e| e.cli.id() == id)
}

/// Runs `sweep SYSTEM --param …`: the options other than the generic sweep's are refused, the
/// scenario (default: the system's first built-in) must be the system's.
fn run_param_sweep(entry: &Entry, m: &ArgMatches) -> Result<()> {
    use crate::param_sweep::{OPTIONS, ParamSweepArgs};
    // Options typed on the command line (clap's derive also reports the groups of flattened
    // structs, by their CamelCase type names: not options).
    let typed = |id: &&str| {
        !id.starts_with(|c: char| c.is_ascii_uppercase())
            && m.value_source(id) == Some(clap::parser::ValueSource::CommandLine)
    };
    if let Some(other) = m
        .ids()
        .map(|id| id.as_str())
        .filter(typed)
        .find(|id| !OPTIONS.contains(id))
    {
        anyhow::bail!(
            "--{} is not an option of a sweep over a named number (--param takes --scenario, --json and --csv)",
            other.replace('_', "-")
        );
    }
    let a: ParamSweepArgs = crate::verbs::args(m)?;
    let name = a
        .scenario
        .clone()
        .unwrap_or_else(|| entry.system.builtins()[0].scenario.name().to_string());
    let sc = crate::verbs::load_own(crate::scenario::load, &name, entry.system)?;
    crate::param_sweep::run(&sc, &a)
}

/// Whether `orbitscope VERB --scenario NAME` runs for a scenario of kind `kind` (a menu entry
/// or a file kind), and why not.
pub fn cell(kind: crate::seam::Scenario, verb: Verb) -> Cell {
    let id = crate::registry::system_of(kind);
    let Some(entry) = entry_of(id) else {
        return Cell::No("the system has no command line".into());
    };
    let cli = entry.cli;
    if verb == Verb::Sweep && sweeps_params(entry) {
        return match cli.command(verb) {
            Some(_) if cli.refuses(verb, kind).is_none() => Cell::Runs,
            _ => Cell::RunsWith(PARAM_NOTE.into()),
        };
    }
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
    /// It runs with this option (and only so).
    RunsWith(String),
    /// It does not, for this reason.
    No(String),
}

/// What a sweep needs where the system follows its cycle only in a named number.
const PARAM_NOTE: &str = "with --param NAME=FROM:TO:N, a number the scenario names (an unknown name lists them): the cycle solved again at each value";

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
            let mut note = |why: &String| match reasons.iter().position(|r| r == why) {
                Some(k) => k + 1,
                None => {
                    reasons.push(why.clone());
                    reasons.len()
                }
            };
            match cell {
                Cell::Runs => out.push_str(" ✓ |"),
                Cell::RunsWith(how) => out.push_str(&format!(" ✓ ({}) |", note(how))),
                Cell::No(why) => out.push_str(&format!(" – ({}) |", note(why))),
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
        for entry in REGISTRY {
            if let Some(c) = subcommand(entry, verb) {
                sub = sub.subcommand(c);
            }
        }
        cli = cli.subcommand(sub);
    }
    fill_builtins(cli)
}

/// Runs a verb's subcommand if `name` is a verb (`None` otherwise: a command of the shell).
pub fn run_verb(name: &str, matches: &ArgMatches) -> Option<Result<()>> {
    let verb = Verb::ALL.into_iter().find(|v| v.name() == name)?;
    let Some((system, args)) = matches.subcommand() else {
        return Some(Err(anyhow::anyhow!("{name} needs a system")));
    };
    Some(match entry_of(system) {
        Some(e)
            if verb == Verb::Sweep
                && args.try_get_one::<String>("param").ok().flatten().is_some() =>
        {
            run_param_sweep(e, args)
        }
        Some(e) => e.cli.run(verb, args, crate::scenario::load),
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
        // A built-in scenario's name where a system's goes (`analyze rimless-wheel`).
        Some(a) if !registry::REGISTRY.iter().any(|e| e.cli.id() == a) => {
            match registry::builtins().find(|b| b.scenario.name() == a) {
                Some(b) => {
                    return Err(format!(
                        "{a} is a scenario (of the {} system), not a system: `orbitscope {} --scenario {a}`",
                        registry::system_of(b.scenario),
                        verb.name()
                    ));
                }
                None => return Ok(args),
            }
        }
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

/// `cmd` and its subcommands with the built-in scenarios' names, from the registry, where an
/// option's help marks them ([`BUILTINS`]).
fn fill_builtins(mut cmd: Command) -> Command {
    let names = registry::builtins()
        .map(|b| b.scenario.name())
        .collect::<Vec<_>>()
        .join(", ");
    cmd = cmd.mut_args(|a| match a.get_help().map(|h| h.to_string()) {
        Some(h) if h.contains(BUILTINS) => a.help(h.replace(BUILTINS, &names)),
        _ => a,
    });
    let subs: Vec<String> = cmd
        .get_subcommands()
        .map(|c| c.get_name().to_string())
        .collect();
    for name in subs {
        cmd = cmd.mut_subcommand(name, fill_builtins);
    }
    cmd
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
        for entry in REGISTRY {
            if let Some(c) = subcommand(entry, verb) {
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
    let outputs = entry_of(&system)
        .and_then(|e| {
            Verb::ALL
                .into_iter()
                .find(|v| v.name() == verb)
                .and_then(|v| subcommand(e, v))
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
