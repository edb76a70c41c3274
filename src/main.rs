//! The `orbitscope` command line: the interactive app (the default), the offscreen
//! `screenshot`, scenario files, the soak run, and each registered system's analyses under
//! the verbs of [`orbitscope::cli`] (`orbitscope analyze compass`, `basin devil-stick`, …).

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{Context, Result, bail};
use clap::{CommandFactory, FromArgMatches, Parser, Subcommand};

use orbitscope::scenario;

#[derive(Parser, Debug)]
#[command(
    name = "orbitscope",
    version,
    about = "Orbital stability of hybrid cycles",
    after_help = "Analyses: orbitscope VERB SYSTEM [OPTIONS], e.g. `orbitscope analyze compass`, `orbitscope basin devil-stick --grid 64 --png b.png`; `orbitscope VERB --help` lists the systems that answer VERB; `orbitscope VERB --scenario NAME|FILE` runs VERB on a scenario; `orbitscope methods` says which verb runs on which scenario. The guides: README.md, docs/cli.md (every verb), docs/app.md, docs/scenarios.md, python/README.md."
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Put the parts of a sharded `basin` or `sweep` (each run with `--shard K/N --partial
    /// FILE`) together: checks each part (version, digest, items) and that they are the N
    /// shards of one computation, then writes the outputs named here (CSV, PNG, SVG) and the
    /// text exactly as one run on one machine would.
    Merge {
        /// The partial files, in any order.
        #[arg(required = true)]
        parts: Vec<PathBuf>,
        /// Write the merged computation's PNG figure here.
        #[arg(long, value_name = "FILE")]
        png: Option<PathBuf>,
        /// Write the merged computation's CSV table here.
        #[arg(long, value_name = "FILE")]
        csv: Option<PathBuf>,
        /// Write the merged computation's SVG figure here.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// The method × scenario table: which verb runs with `--scenario NAME` for every built-in
    /// scenario, and why the others do not.
    Methods,
    /// Scenario files: write a built-in one, or check a file.
    Scenario {
        #[command(subcommand)]
        action: ScenarioAction,
    },
    /// The app's commands: app, tour, screenshot, record, soak.
    #[command(flatten)]
    App(Box<orbitscope::app::commands::AppCommand>),
}

#[derive(Subcommand, Debug)]
enum ScenarioAction {
    /// Print a built-in scenario as a starting point.
    Dump {
        /// Built-in name (every registered scenario).
        #[arg(value_parser = clap::builder::PossibleValuesParser::new(
            orbitscope::registry::builtins().map(|b| b.scenario.name()),
        ))]
        name: String,
        /// Write it to this file instead of standard output.
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Validate a scenario file (or a built-in name) and print what it sets.
    Check {
        /// File or built-in name.
        file: String,
    },
}

fn run() -> Result<()> {
    run_args(std::env::args_os().collect())
}

/// `orbitscope merge PARTS… [--png F] [--csv F] [--svg F]`: the parts verified and merged,
/// the computation they identify run again on the merged items, with merge's own outputs.
fn merge(parts: &[PathBuf], outputs: [(&str, Option<PathBuf>); 3]) -> Result<()> {
    let identify =
        |command: &[String]| orbitscope::cli::parse_computation(command).map(|c| c.options);
    let command = orbitscope::shard::merge(parts, identify)?;
    let computation = orbitscope::cli::parse_computation(&command).map_err(anyhow::Error::msg)?;
    let mut args: Vec<std::ffi::OsString> = vec!["orbitscope".into()];
    args.extend(computation.args.iter().map(std::ffi::OsString::from));
    for (name, path) in outputs {
        let Some(path) = path else { continue };
        if !computation.outputs.contains(&name) {
            bail!(
                "`{}` writes no --{name} (it writes: {})",
                computation.name,
                computation
                    .outputs
                    .iter()
                    .map(|o| format!("--{o}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        args.push(format!("--{name}").into());
        args.push(path.into_os_string());
    }
    run_args(args)?;
    if orbitscope::shard::merged_pending() {
        bail!(
            "`orbitscope {}` took none of the merged items: it is not a command that shards",
            command.join(" ")
        );
    }
    Ok(())
}

fn run_args(args: Vec<std::ffi::OsString>) -> Result<()> {
    let args = orbitscope::cli::route_by_scenario(args).map_err(anyhow::Error::msg)?;
    let matches = orbitscope::cli::with_verbs(Cli::command()).get_matches_from(args);
    if let Some((name, args)) = matches.subcommand()
        && let Some(done) = orbitscope::cli::run_verb(name, args)
    {
        return done;
    }
    let cli = Cli::from_arg_matches(&matches)?;
    match cli.command {
        None => orbitscope::app::commands::run_default(),
        Some(Command::App(command)) => orbitscope::app::commands::run(*command),
        Some(Command::Methods) => {
            orbitscope::out!("{}", orbitscope::cli::methods_text());
            Ok(())
        }
        Some(Command::Merge {
            parts,
            png,
            csv,
            svg,
        }) => merge(&parts, [("png", png), ("csv", csv), ("svg", svg)]),
        Some(Command::Scenario {
            action: ScenarioAction::Dump { name, out },
        }) => {
            let text = scenario::builtin_text(&name).with_context(|| {
                format!(
                    "unknown built-in scenario {name:?} (built-in: {})",
                    scenario::builtin_names()
                )
            })?;
            match out {
                Some(path) => orbitscope::output::write_bytes(&path, text.as_bytes())?,
                None => orbitscope::out!("{text}"),
            }
            Ok(())
        }
        Some(Command::Scenario {
            action: ScenarioAction::Check { file },
        }) => {
            let sc = scenario::load(&file)?;
            orbitscope::outln!(
                "{}: valid {} scenario — {}",
                sc.source,
                sc.kind.name(),
                sc.description
            );
            for line in orbitscope::registry::system(sc.kind).describe(sc.kind, &sc.systems) {
                orbitscope::outln!("  {line}");
            }
            Ok(())
        }
    }
}

/// Mesa's device-select Vulkan layer asks the Wayland compositor for the default GPU; with no
/// XDG_RUNTIME_DIR there is no compositor to ask, and libwayland prints "error: XDG_RUNTIME_DIR
/// is invalid or not set in the environment." twice on every successful render. The layer is
/// then of no use (wgpu picks the adapter itself), so it is switched off for this process.
fn quiet_vulkan_device_select() {
    let runtime_dir_ok =
        std::env::var_os("XDG_RUNTIME_DIR").is_some_and(|d| std::path::Path::new(&d).is_dir());
    if !runtime_dir_ok && std::env::var_os("NODEVICE_SELECT").is_none() {
        // SAFETY: called first thing in main, before any other thread exists.
        unsafe { std::env::set_var("NODEVICE_SELECT", "1") };
    }
}

/// A closed standard output (`orbitscope analyze compass | head`) is an error of the write
/// (`EPIPE`, see [`orbitscope::output::StdoutError`]), not a signal that kills the process in
/// the middle of writing an output file: SIGPIPE is ignored, as the Rust runtime does by
/// default (set again here in case the parent left it at its default).
fn ignore_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called first thing in main, before any other thread exists; SIG_IGN is a valid
    // disposition for SIGPIPE.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_IGN);
    }
}

/// SIGINT, SIGTERM and SIGHUP remove the outputs not yet committed (their targets keep what
/// they held) and end the process as the signal would (status 130).
fn clean_exit_on_signals() {
    let _ = ctrlc::set_handler(|| {
        orbitscope::output::remove_pending();
        std::process::exit(130);
    });
}

fn main() -> ExitCode {
    ignore_sigpipe();
    quiet_vulkan_device_select();
    clean_exit_on_signals();
    let result = run().and_then(|()| Ok(orbitscope::output::flush_stdout()?));
    match result {
        Ok(()) => ExitCode::SUCCESS,
        // `orbitscope … | head`: the reader has what it wanted; end quietly, with the status
        // of a process ended by SIGPIPE (128 + 13) so that a pipeline can tell.
        Err(e)
            if e.chain().any(|c| {
                matches!(
                    c.downcast_ref::<orbitscope::output::StdoutError>(),
                    Some(orbitscope::output::StdoutError::Closed)
                )
            }) =>
        {
            ExitCode::from(141)
        }
        Err(e) => {
            eprintln!("error: {}", error_text(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error and its causes in one line, each cause once: many library errors already print
/// their source in their own message (`in step 1: fall …`), and `{:#}` would repeat it.
fn error_text(e: &anyhow::Error) -> String {
    let mut text = String::new();
    for cause in e.chain() {
        let part = cause.to_string();
        if !text.contains(&part) {
            if !text.is_empty() {
                text.push_str(": ");
            }
            text.push_str(&part);
        }
    }
    text
}
