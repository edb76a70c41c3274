//! The verbs every system gets from its seam alone, with no command-line code of its own:
//! `analyze` prints its [`crate::seam::Cycle`], `simulate` walks its return map
//! ([`crate::seam::Returns`]) from the cycle plus an offset, `basin` classifies a slice of its
//! section ([`super::basin::run_returns`]); `sweep --param` is the command line's for every
//! system. A system registers [`Generic`] as its command line and writes none.

use anyhow::{Result, anyhow, bail};
use clap::{ArgMatches, Command};
use serde::Serialize;

use super::{Loader, Verb, args, command, load_own, unanswered};
use std::sync::atomic::AtomicBool;

use crate::seam::cycle::{ReturnWalk, bare, offset_start, walk};
use crate::seam::{Cycle, LoadedScenario, System};

/// The generic command line of `system`.
pub struct Generic(pub &'static dyn System);

/// Options of the generic `analyze`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// Scenario: a built-in name or a TOML file (default: the system's first built-in).
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// Options of the generic `simulate`.
#[derive(clap::Args, Debug)]
struct SimulateArgs {
    /// Scenario: a built-in name or a TOML file (default: the system's first built-in).
    #[arg(long)]
    scenario: Option<String>,
    /// Returns to walk (1–1 000 000).
    #[arg(long, value_parser = super::count(1, super::MAX_STEPS))]
    steps: usize,
    /// The start's offset from the cycle on its section, `name=value,…` by the section's
    /// coordinates (their names as `simulate` prints them, without the unit; default: none,
    /// the cycle's own point — a scenario's start offset is the app's).
    #[arg(long, allow_hyphen_values = true)]
    perturb: Option<String>,
    /// Write every return as CSV.
    #[arg(long)]
    csv: Option<std::path::PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

impl Generic {
    fn load(&self, load: Loader, scenario: Option<&str>) -> Result<LoadedScenario> {
        let first = self.0.builtins().first().map(|b| b.scenario.name());
        let name = scenario.or(first).ok_or_else(|| anyhow!("no scenario"))?;
        load_own(load, name, self.0)
    }
}

impl super::SystemCli for Generic {
    fn id(&self) -> &'static str {
        self.0.id()
    }

    fn why_not(&self, verb: Verb) -> &'static str {
        match verb {
            Verb::Plan => "it plans no cycle: `analyze` finds its cycle by Newton shooting",
            _ => "not written yet",
        }
    }

    fn command(&self, verb: Verb) -> Option<Command> {
        let id = self.0.id();
        match verb {
            Verb::Analyze => Some(command::<AnalyzeArgs>(
                id,
                "Its periodic cycle by its own method: the period, the start on the section, the multipliers of the return map and whether the contact can carry it out.",
            )),
            Verb::Simulate => Some(command::<SimulateArgs>(
                id,
                "Walk the return map from the cycle plus an offset on its section: the state and the distance to the cycle after every return.",
            )),
            Verb::Basin => Some(command::<super::basin::ReturnsBasinArgs>(
                id,
                "Classify starts on a slice of the section through the cycle: converged (in how many returns), another attractor, failed.",
            )),
            _ => None,
        }
    }

    fn run(&self, verb: Verb, m: &ArgMatches, load: Loader) -> Result<()> {
        match verb {
            Verb::Analyze => {
                let a = args::<AnalyzeArgs>(m)?;
                analyze(&self.load(load, a.scenario.as_deref())?, a.json)
            }
            Verb::Simulate => {
                let a = args::<SimulateArgs>(m)?;
                simulate(&self.load(load, a.scenario.as_deref())?, &a)
            }
            Verb::Basin => {
                let a = args::<super::basin::ReturnsBasinArgs>(m)?;
                super::basin::run_returns(&self.load(load, a.scenario.as_deref())?, &a)
            }
            _ => unanswered(self.0.id(), verb),
        }
    }
}

/// The scenario's cycle, or why there is none.
fn cycle_of(sc: &LoadedScenario) -> Result<Cycle> {
    match sc.system.cycle(sc.kind, &sc.systems) {
        None => bail!("{} scenarios report no cycle", sc.kind.name()),
        Some(c) => c.map_err(|e| anyhow!("{}: {e}", sc.source)),
    }
}

fn analyze(sc: &LoadedScenario, json: bool) -> Result<()> {
    let c = cycle_of(sc)?;
    let params = sc.system.params(sc.kind, &sc.systems);
    if json {
        let params: serde_json::Map<String, serde_json::Value> =
            params.into_iter().map(|(n, v)| (n, v.into())).collect();
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "scenario": sc.source,
                "kind": sc.kind.name(),
                "params": params,
                "cycle": c,
                "spectral_radius": c.spectral_radius(),
                "physical": c.physical(),
            }))?
        );
        return Ok(());
    }
    crate::outln!("{} ({}): its cycle", sc.kind.name(), sc.source);
    for (n, v) in &params {
        crate::outln!("  {n} = {v}");
    }
    crate::outln!("  period {:.10} s", c.period_s);
    let start: Vec<String> = c
        .start
        .iter()
        .map(|(n, v)| format!("{n} = {v:.10}"))
        .collect();
    crate::outln!("  start on the section: {}", start.join(", "));
    crate::outln!("  multipliers of {}:", c.map);
    for m in &c.multipliers {
        crate::outln!(
            "    {:+.10} {:+.10}i  |λ| = {:.10}",
            m[0],
            m[1],
            m[0].hypot(m[1])
        );
    }
    let rho = c.spectral_radius();
    crate::outln!(
        "  spectral radius {rho:.10}: {}",
        if rho < 1.0 { "stable" } else { "unstable" }
    );
    crate::outln!(
        "  physical: {}",
        match &c.unphysical {
            None => "not checked".to_string(),
            Some(r) if r.is_empty() => "yes".to_string(),
            Some(r) => format!("NO — {}", r.join("; ")),
        }
    );
    Ok(())
}

/// One return of the generic `simulate`.
#[derive(Serialize)]
struct Step {
    /// The return's number (0: the start).
    step: usize,
    /// The section's coordinates after it.
    z: Vec<f64>,
    /// |z − z*|.
    distance: f64,
}

fn simulate(sc: &LoadedScenario, a: &SimulateArgs) -> Result<()> {
    let returns = match sc.system.returns(sc.kind, &sc.systems) {
        None => bail!("{} scenarios have no return map to walk", sc.kind.name()),
        Some(r) => r.map_err(|e| anyhow!("{}: {e}", sc.source))?,
    };
    let coords = returns.coords();
    let z_star = returns.fixed_point();
    let offsets = match &a.perturb {
        Some(text) => {
            crate::seam::parse_assignments("--perturb", text).map_err(anyhow::Error::msg)?
        }
        None => Vec::new(),
    };
    let z0 = offset_start(&*returns, "--perturb", &offsets).map_err(anyhow::Error::msg)?;
    if let Some(path) = &a.csv {
        crate::output::check_writable([path.as_path()])?;
    }
    let walked = walk(&*returns, z0, a.steps, &AtomicBool::new(false));
    let failed = walked.failed_at;
    let steps: Vec<Step> = walked
        .z
        .iter()
        .zip(&walked.distances)
        .enumerate()
        .map(|(step, (z, &distance))| Step {
            step,
            z: z.clone(),
            distance,
        })
        .collect();
    let words = returns.words();
    // A walk that failed writes no file (its table says where it failed).
    if let (Some(path), None) = (&a.csv, failed) {
        write_walk_csv(path, &coords, &walked)?;
    }
    if a.json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "scenario": sc.source,
                "coords": coords,
                "fixed_point": z_star,
                "steps": steps,
                "failed_at": failed,
            }))?
        );
    } else {
        crate::outln!(
            "{} ({}): {} from its {} plus the offset",
            sc.kind.name(),
            sc.source,
            words.count,
            returns.what()
        );
        crate::outln!("  {:<6} {}  |z − z*|", words.unit, coords.join("  "));
        for s in &steps {
            let z: Vec<String> = s.z.iter().map(|v| format!("{v:+.10}")).collect();
            crate::outln!("  {:<6} {}  {:.3e}", s.step, z.join("  "), s.distance);
        }
        if let Some(k) = failed {
            crate::outln!("  {} at {} {k}", words.fell, words.unit);
        }
    }
    if failed.is_some() {
        bail!(
            "{}: {} after {} {}",
            sc.source,
            words.fell,
            steps.len() - 1,
            words.count
        );
    }
    Ok(())
}

/// Writes a walk of a return map as CSV (step, the section's coordinates by their bare names,
/// distance), whole or not at all.
pub fn write_walk_csv(path: &std::path::Path, coords: &[String], w: &ReturnWalk) -> Result<()> {
    let mut cols = vec!["step".to_string()];
    cols.extend(coords.iter().map(|c| bare(c).to_string()));
    cols.push("distance".into());
    let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut t = crate::table::CsvTable::new(crate::output::OutFile::create(path)?, &cols)?;
    for (k, (z, d)) in w.z.iter().zip(&w.distances).enumerate() {
        let mut row = vec![k as f64];
        row.extend(z);
        row.push(*d);
        t.row(row)?;
    }
    t.finish()?.commit()?;
    Ok(())
}

/// Writes a traced walk's motion as CSV, whole or not at all: `t_s`, the state's columns, and
/// `event` (1 on the two samples of each event — before and after its reset — else 0).
pub fn write_motion_csv(path: &std::path::Path, w: &crate::seam::cycle::TracedWalk) -> Result<()> {
    let mut cols = vec!["t_s".to_string()];
    cols.extend(w.state_names.iter().cloned());
    cols.push("event".into());
    let cols: Vec<&str> = cols.iter().map(String::as_str).collect();
    let mut t = crate::table::CsvTable::new(crate::output::OutFile::create(path)?, &cols)?;
    let mut events = w.events.iter().map(|e| e.0).peekable();
    for (k, (t_s, x)) in w.t_s.iter().zip(&w.x).enumerate() {
        // An event's two samples share its time; the second is the last of its pair.
        let at_event = events.peek() == Some(t_s);
        if at_event && w.t_s.get(k + 1) != Some(t_s) {
            events.next();
        }
        let mut row = vec![*t_s];
        row.extend(x);
        row.push(f64::from(u8::from(at_event)));
        t.row(row)?;
    }
    t.finish()?.commit()?;
    Ok(())
}
