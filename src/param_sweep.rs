//! `orbitscope sweep --scenario NAME --param NAME=FROM:TO:N`: the scenario's cycle followed
//! over one of its named numbers, for any system that names its numbers and reports its cycle
//! ([`crate::seam::System::params`], [`crate::seam::System::cycle`]) — one mechanism, no
//! system named. Each value is solved by the system's own method (Newton shooting, or planning
//! and designing the controller again); where the spectral radius crosses 1 between two
//! values, or the cycle is lost, the crossing is located by bisection and named by the
//! multiplier that crosses (−1: a period doubling, +1: a fold or a branch point, a complex
//! pair: a Neimark–Sacker bifurcation).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use anyhow::{Result, bail};
use rayon::prelude::*;
use serde::Serialize;

use crate::seam::{Cycle, LoadedScenario, Scenario, System, SystemConfigs};

/// The options of a sweep over a named number.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ParamSweepArgs {
    /// Scenario: a built-in name ({builtins}) or a TOML file.
    #[arg(long)]
    pub scenario: Option<String>,
    /// Follow the cycle over a named number of the scenario, NAME=FROM:TO:N (N ≥ 2 values,
    /// FROM to TO evenly), e.g. walker.slope_rad=0.02:0.08:13 or stick.hand_radius_m=0.008:0.02:7;
    /// a name the scenario does not have lists those it has.
    #[arg(long, value_name = "NAME=FROM:TO:N", allow_hyphen_values = true)]
    pub param: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// Write the points as CSV (value, period, spectral radius, leading multiplier, physical).
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// The ids of [`ParamSweepArgs`]' options: what a sweep over a named number reads.
pub const OPTIONS: [&str; 4] = ["scenario", "param", "json", "csv"];

/// The most values of a `--param` range.
pub const MAX_VALUES: usize = 10_000;

/// A named number and the values it takes.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamRange {
    /// Its name (`walker.slope_rad`).
    pub name: String,
    /// The values, in order.
    pub values: Vec<f64>,
}

impl ParamRange {
    /// Parses `NAME=FROM:TO:N`.
    pub fn parse(s: &str) -> Result<Self> {
        let bad = || {
            anyhow::anyhow!(
                "--param must look like NAME=FROM:TO:N (e.g. walker.slope_rad=0.02:0.08:13), got {s:?}"
            )
        };
        let (name, range) = s.split_once('=').ok_or_else(bad)?;
        let parts: Vec<&str> = range.split(':').collect();
        if name.trim().is_empty() || parts.len() != 3 {
            return Err(bad());
        }
        let a: f64 = parts[0].trim().parse().map_err(|_| bad())?;
        let b: f64 = parts[1].trim().parse().map_err(|_| bad())?;
        let n: usize = parts[2].trim().parse().map_err(|_| bad())?;
        if !(a.is_finite() && b.is_finite()) || a == b {
            bail!("--param range must have two different finite ends, got {s:?}");
        }
        if !(2..=MAX_VALUES).contains(&n) {
            bail!("--param needs N in 2..={MAX_VALUES} values, got {n}");
        }
        Ok(Self {
            name: name.trim().to_string(),
            values: (0..n)
                .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
                .collect(),
        })
    }
}

/// One value of the sweep and what the system's method found there.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepPoint {
    /// The named number's value.
    pub value: f64,
    /// The cycle found (its multipliers, period and physics).
    pub cycle: Option<Cycle>,
    /// Why there is none (the method's one-line error).
    pub error: Option<String>,
}

/// Where the cycle changes (located by bisection between two values of the grid).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Crossing {
    /// "period doubling", "fold or branch point", "Neimark–Sacker" or "cycle lost".
    pub kind: String,
    /// The value it is located at (the middle of the final bracket).
    pub at: f64,
    /// The final bracket.
    pub bracket: [f64; 2],
    /// The grid's values between which it lies.
    pub between: [f64; 2],
    /// Whether the cycle is stable below `at` (in the sweep's direction: before it) and not
    /// after (`true`), or the reverse (`false`); for a lost cycle, whether it is found before.
    pub stable_before: bool,
    /// The leading multiplier on the bracket's end nearest the crossing where the cycle is
    /// found, `[re, im]`.
    pub leading: [f64; 2],
    /// Bisection steps taken.
    pub bisections: usize,
}

/// A sweep over a named number.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ParamSweep {
    /// The scenario swept.
    pub scenario: String,
    /// Its system.
    pub system: String,
    /// The named number and its values.
    pub param: ParamRange,
    /// Which return map the multipliers are of (the first cycle's words).
    pub map: Option<String>,
    /// Every value and its cycle.
    pub points: Vec<SweepPoint>,
    /// The located crossings, in the sweep's order.
    pub crossings: Vec<Crossing>,
    /// Wall time, s.
    pub seconds: f64,
}

/// The cycle of `kind` with `name` set to `value` in `configs`.
fn cycle_at(
    system: &dyn System,
    kind: Scenario,
    configs: &SystemConfigs,
    name: &str,
    value: f64,
) -> Result<Cycle, String> {
    let mut c = configs.clone();
    system.set_params(kind, &[(name, value)], &mut c)?;
    match system.cycle(kind, &c) {
        Some(r) => r,
        None => Err(NO_CYCLE.into()),
    }
}

/// The error of a sweep stopped before its end.
const STOPPED: &str = "the sweep was stopped";

/// The error of a value where the system reports no cycle at all (not one it failed to find).
const NO_CYCLE: &str = "the system reports no cycle";

/// Bisections of a stability change stop when the bracket is this fraction of the whole
/// range.
const BRACKET_FRACTION: f64 = 1e-8;

/// Bisections of a lost cycle stop when the bracket is this fraction of the whole range
/// (where a method stops finding a cycle is not a number to quote to many digits, and each
/// failed solve is the slowest).
const LOST_FRACTION: f64 = 1e-6;

/// The most bisection steps per crossing.
const MAX_BISECTIONS: usize = 60;

/// Which crossing `leading` (the unstable side's leading multiplier) makes.
fn crossing_kind(leading: [f64; 2]) -> &'static str {
    let [re, im] = leading;
    if im.abs() > 1e-9 * re.hypot(im).max(1.0) {
        "Neimark–Sacker"
    } else if re < 0.0 {
        "period doubling"
    } else {
        "fold or branch point"
    }
}

/// Locates the crossing between the grid's values `a` and `b` (cycles `ca`, `cb`, either
/// missing) by bisection.
fn locate(
    eval: &(dyn Fn(f64) -> Result<Cycle, String> + Sync),
    (a, ca): (f64, &Result<Cycle, String>),
    (b, cb): (f64, &Result<Cycle, String>),
    width: f64,
) -> Crossing {
    // The side a point is on: found and stable, found and unstable, not found.
    let side = |c: &Result<Cycle, String>| match c {
        Ok(c) => Some(c.spectral_radius() < 1.0),
        Err(_) => None,
    };
    let lost = ca.is_err() || cb.is_err();
    let (mut lo, mut hi) = (a, b);
    let (mut clo, mut chi) = (ca.clone(), cb.clone());
    let slo = side(ca);
    let mut steps = 0;
    while (hi - lo).abs() > width && steps < MAX_BISECTIONS {
        let mid = 0.5 * (lo + hi);
        let cm = eval(mid);
        let same = if lost {
            cm.is_ok() == clo.is_ok()
        } else {
            // A cycle lost inside a stability bracket: keep the found side.
            match side(&cm) {
                None => false,
                s => s == slo,
            }
        };
        if same {
            lo = mid;
            clo = cm;
        } else {
            hi = mid;
            chi = cm;
        }
        steps += 1;
    }
    let (kind, stable_before, leading) = if lost {
        let found = if clo.is_ok() { &clo } else { &chi };
        let leading = found
            .as_ref()
            .ok()
            .and_then(Cycle::leading)
            .unwrap_or([f64::NAN; 2]);
        ("cycle lost".to_string(), clo.is_ok(), leading)
    } else {
        // The bracket's end on the unstable side (the stable end keeps its cycle throughout).
        let found: Vec<&Cycle> = [&clo, &chi]
            .into_iter()
            .filter_map(|c| c.as_ref().ok())
            .collect();
        let leading = found
            .iter()
            .find(|c| c.spectral_radius() >= 1.0)
            .or(found.first())
            .and_then(|c| c.leading())
            .unwrap_or([f64::NAN; 2]);
        (
            crossing_kind(leading).to_string(),
            slo == Some(true),
            leading,
        )
    };
    Crossing {
        kind,
        at: 0.5 * (lo + hi),
        bracket: [lo.min(hi), lo.max(hi)],
        between: [a, b],
        stable_before,
        leading,
        bisections: steps,
    }
}

/// Follows the cycle of the loaded scenario over `range`.
pub fn sweep(sc: &LoadedScenario, range: &ParamRange) -> Result<ParamSweep> {
    sweep_until(sc, range, &AtomicBool::new(false))
}

/// [`sweep`], given up (an error) once `stop` is set: each value not yet solved then is not.
pub fn sweep_until(
    sc: &LoadedScenario,
    range: &ParamRange,
    stop: &AtomicBool,
) -> Result<ParamSweep> {
    if range.values.len() < 2 || range.values.len() > MAX_VALUES {
        bail!(
            "a sweep needs 2..={MAX_VALUES} values, got {}",
            range.values.len()
        );
    }
    if let Some(v) = range.values.iter().find(|v| !v.is_finite()) {
        bail!("a sweep's values must be finite numbers, got {v}");
    }
    let started = Instant::now();
    let system: &dyn System = &*sc.system;
    let kind = sc.kind;
    // A bad name or value is an error before any work.
    for v in [range.values[0], range.values[range.values.len() - 1]] {
        let mut c = sc.systems.clone();
        system
            .set_params(kind, &[(range.name.as_str(), v)], &mut c)
            .map_err(|e| anyhow::anyhow!("--param: {e}"))?;
    }
    let eval = |v: f64| {
        if stop.load(Ordering::Relaxed) {
            return Err(STOPPED.into());
        }
        cycle_at(system, kind, &sc.systems, &range.name, v)
    };
    let cycles: Vec<Result<Cycle, String>> = range.values.par_iter().map(|&v| eval(v)).collect();
    if cycles
        .iter()
        .any(|c| c.as_ref().err().is_some_and(|e| e == NO_CYCLE))
    {
        bail!(
            "{} is a {} scenario, which reports no cycle to follow",
            sc.source,
            kind.name()
        );
    }
    if stop.load(Ordering::Relaxed) {
        bail!("{STOPPED}");
    }
    let whole = (range.values[range.values.len() - 1] - range.values[0]).abs();

    let brackets: Vec<usize> = (0..cycles.len() - 1)
        .filter(|&k| match (&cycles[k], &cycles[k + 1]) {
            (Ok(a), Ok(b)) => (a.spectral_radius() < 1.0) != (b.spectral_radius() < 1.0),
            (Ok(_), Err(_)) | (Err(_), Ok(_)) => true,
            (Err(_), Err(_)) => false,
        })
        .collect();
    let crossings: Vec<Crossing> = brackets
        .par_iter()
        .map(|&k| {
            locate(
                &eval,
                (range.values[k], &cycles[k]),
                (range.values[k + 1], &cycles[k + 1]),
                whole
                    * if cycles[k].is_ok() && cycles[k + 1].is_ok() {
                        BRACKET_FRACTION
                    } else {
                        LOST_FRACTION
                    },
            )
        })
        .collect();
    if stop.load(Ordering::Relaxed) {
        bail!("{STOPPED}");
    }
    let map = cycles
        .iter()
        .find_map(|c| c.as_ref().ok().map(|c| c.map.clone()));
    let points = range
        .values
        .iter()
        .zip(cycles)
        .map(|(&value, c)| match c {
            Ok(c) => SweepPoint {
                value,
                cycle: Some(c),
                error: None,
            },
            Err(e) => SweepPoint {
                value,
                cycle: None,
                error: Some(e),
            },
        })
        .collect();
    Ok(ParamSweep {
        scenario: sc.source.clone(),
        system: system.id().to_string(),
        param: range.clone(),
        map,
        points,
        crossings,
        seconds: started.elapsed().as_secs_f64(),
    })
}

/// A multiplier as text.
fn fmt_multiplier(m: [f64; 2]) -> String {
    if m[1].abs() < 1e-12 {
        format!("{:+.10}", m[0])
    } else {
        format!("{:+.10}{:+.10}i", m[0], m[1])
    }
}

/// A value of the grid as the table shows it: 12 significant digits, without the rounding
/// noise of the grid's arithmetic (the JSON and the CSV keep every digit).
fn shown(v: f64) -> String {
    let s = format!("{v:.11e}");
    s.parse::<f64>().map_or(s, |r| r.to_string())
}

/// The physics column: yes, no (the first reason), or not checked.
fn physics(c: &Cycle) -> String {
    match &c.unphysical {
        None => "not checked".into(),
        Some(r) if r.is_empty() => "yes".into(),
        Some(r) => format!("no: {}", r[0]),
    }
}

/// Runs `sweep --param` on the loaded scenario: the table (or JSON) on stdout, the CSV whole
/// or not at all.
pub fn run(sc: &LoadedScenario, a: &ParamSweepArgs) -> Result<()> {
    let Some(text) = &a.param else {
        bail!(
            "sweep --scenario {} needs --param NAME=FROM:TO:N",
            sc.source
        );
    };
    let range = ParamRange::parse(text)?;
    crate::output::check_writable(a.csv.as_deref())?;
    let s = sweep(sc, &range)?;
    if let Some(path) = &a.csv {
        crate::output::write_with(path, |f| {
            let mut w = csv::Writer::from_writer(f);
            w.write_record([
                range.name.as_str(),
                "period_s",
                "spectral_radius",
                "leading_re",
                "leading_im",
                "physical",
                "error",
            ])?;
            for p in &s.points {
                let row = match &p.cycle {
                    Some(c) => {
                        let l = c.leading().unwrap_or([f64::NAN; 2]);
                        vec![
                            p.value.to_string(),
                            c.period_s.to_string(),
                            c.spectral_radius().to_string(),
                            l[0].to_string(),
                            l[1].to_string(),
                            physics(c),
                            String::new(),
                        ]
                    }
                    None => vec![
                        p.value.to_string(),
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        String::new(),
                        p.error.clone().unwrap_or_default(),
                    ],
                };
                w.write_record(&row)?;
            }
            w.flush()?;
            Ok(())
        })?;
    }
    if a.json {
        crate::outln!("{}", serde_json::to_string(&s)?);
        return Ok(());
    }
    let n = range.values.len();
    crate::outln!(
        "Sweep of {} ({}) over {}: {n} values from {} to {} — multipliers of {} ({:.1} s)",
        s.scenario,
        s.system,
        range.name,
        range.values[0],
        range.values[n - 1],
        s.map.as_deref().unwrap_or("its return map"),
        s.seconds
    );
    crate::outln!(
        "  {:<24} {:>14} {:>14}  {:<34} physical",
        range.name,
        "period_s",
        "ρ",
        "leading multiplier"
    );
    for p in &s.points {
        match (&p.cycle, &p.error) {
            (Some(c), _) => crate::outln!(
                "  {:<24} {:>14.10} {:>14.10}  {:<34} {}",
                shown(p.value),
                c.period_s,
                c.spectral_radius(),
                c.leading().map_or("-".into(), fmt_multiplier),
                physics(c)
            ),
            (None, e) => crate::outln!(
                "  {:<24} no cycle: {}",
                shown(p.value),
                e.as_deref().unwrap_or("?")
            ),
        }
    }
    if s.crossings.is_empty() {
        crate::outln!("  no stability change and no lost cycle between the values");
    }
    for c in &s.crossings {
        let what = if c.kind == "cycle lost" {
            if c.stable_before {
                "the cycle is found before and lost after"
            } else {
                "no cycle before, found after"
            }
        } else if c.stable_before {
            "stable before, unstable after"
        } else {
            "unstable before, stable after"
        };
        crate::outln!(
            "  {} at {} = {:.10} ({what}; bracket {:.3e} wide after {} bisections; leading multiplier there {})",
            c.kind,
            range.name,
            c.at,
            c.bracket[1] - c.bracket[0],
            c.bisections,
            fmt_multiplier(c.leading)
        );
    }
    Ok(())
}
