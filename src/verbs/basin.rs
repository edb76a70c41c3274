//! The basin every system's command shares: the options of a basin on a 2-D slice of a
//! section through a cycle ([`SliceBasinArgs`]), its report — a table or one JSON object, the
//! PNG and the SVG ([`BasinReport`]) — and the basin of any system's return map
//! ([`run_returns`] over [`crate::seam::Returns`]): each start of the slice returned to the
//! section until it converges, falls, repeats another cycle or runs out of returns.

use anyhow::{Result, bail};

use crate::methods::basin::{Fate, Slice, SliceFates, check_fate_row, classify_rows};
use crate::seam::basin::{classify_offset, slice_labels};
use crate::seam::{LoadedScenario, Returns};

/// The options of a basin on a slice of a section through a cycle.
#[derive(clap::Args, Debug)]
pub struct SliceBasinArgs {
    /// Starts per side (1–1024).
    #[arg(long, default_value_t = 64, value_parser = crate::verbs::count(1, 1024))]
    pub grid: usize,
    /// Returns per start: steps (strikes) of a walker, strides of the kneed walker (1–10 000).
    #[arg(long, default_value_t = 50, value_parser = crate::verbs::count(1, crate::verbs::MAX_RETURNS))]
    pub max_steps: usize,
    /// Half-ranges of the slice's two offsets, e.g. `0.4,1.5` (by default: a linkage's and the
    /// kneed walker's last two coordinates after the strike, the rates; a one-link linkage's
    /// basin is on the (q0, q̇0) plane of the stance, its ranges from the gait).
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub half_range: Option<Vec<f64>>,
    /// Write the picture as PNG.
    #[arg(long)]
    pub png: Option<std::path::PathBuf>,
    /// Write the picture as SVG (vector: the same axes, labels and legend).
    #[arg(long)]
    pub svg: Option<std::path::PathBuf>,
    /// Write the fates as CSV: the two offsets, the fate and its count of returns.
    #[arg(long)]
    pub csv: Option<std::path::PathBuf>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    pub json: bool,
    /// `--shard K/N --partial FILE`: this machine's rows only.
    #[command(flatten)]
    pub shard: crate::verbs::ShardArgs,
}

impl SliceBasinArgs {
    /// Checks the options before any work (the half-ranges; the outputs writable unless this is
    /// a shard, which writes its part only) and returns the shard.
    pub fn check(&self) -> Result<crate::shard::ShardOptions> {
        if let Some(h) = &self.half_range
            && (h.len() != 2 || !h.iter().all(|v| v.is_finite() && *v > 0.0 && *v <= 20.0))
        {
            bail!("--half-range must be two numbers in (0, 20], got {h:?}");
        }
        let shard = self.shard.options()?;
        if !shard.is_shard() {
            crate::output::check_writable(
                [&self.png, &self.svg, &self.csv]
                    .into_iter()
                    .flatten()
                    .map(|p| p.as_path()),
            )?;
        }
        Ok(shard)
    }

    /// The report of a basin of `scenario`'s cycle `what_cycle` (step `period_s`, spectral
    /// radius `rho`) with these options.
    pub fn report<'a>(
        &'a self,
        scenario: &'a str,
        what_cycle: &'a str,
        (period_s, rho): (f64, f64),
        words: crate::methods::basin::FateWords,
    ) -> BasinReport<'a> {
        BasinReport {
            scenario,
            what_cycle,
            period_s,
            rho,
            grid: self.grid,
            max_steps: self.max_steps,
            words,
            json: self.json,
            png: self.png.as_deref(),
            csv: self.csv.as_deref(),
            svg: self.svg.as_deref(),
        }
    }
}

/// How a basin is reported: a table or one JSON object, and its pictures.
pub struct BasinReport<'a> {
    /// The scenario (built-in name or file).
    pub scenario: &'a str,
    /// What the cycle is called ("gait").
    pub what_cycle: &'a str,
    /// The cycle's step, s.
    pub period_s: f64,
    /// Its spectral radius.
    pub rho: f64,
    /// Starts per side.
    pub grid: usize,
    /// Returns per start.
    pub max_steps: usize,
    /// How the report speaks of fates and returns (strikes, strides).
    pub words: crate::methods::basin::FateWords,
    /// One JSON object instead of a table.
    pub json: bool,
    /// Where to write the picture as PNG.
    pub png: Option<&'a std::path::Path>,
    /// And as SVG.
    pub svg: Option<&'a std::path::Path>,
    /// And the fates as CSV.
    pub csv: Option<&'a std::path::Path>,
}

impl BasinReport<'_> {
    /// Prints the fates on the plane `what` (axes `labels`, the cycle at `target`), computed in
    /// `elapsed` s, and writes the pictures.
    pub fn write(
        &self,
        fates: &crate::methods::basin::SliceFates,
        labels: [String; 2],
        target: [f64; 2],
        what: &str,
        elapsed: f64,
    ) -> anyhow::Result<()> {
        let counts = fates.counts();
        if self.json {
            crate::outln!("{}", fates_json(self.scenario, what, fates, elapsed));
        } else {
            crate::outln!(
                "Basin of {}'s {} (step {:.6} s, spectral radius {:.6}) on {what}",
                self.scenario,
                self.what_cycle,
                self.period_s,
                self.rho
            );
            crate::outln!(
                "  grid {g}x{g}, up to {} {}; {elapsed:.1} s on {} threads",
                self.max_steps,
                self.words.count,
                rayon::current_num_threads(),
                g = self.grid
            );
            crate::outln!("  {}", self.words.shares(counts));
        }
        if let Some(path) = self.csv {
            let [xl, yl] = &labels;
            crate::figure::fates::write_csv(
                path,
                [xl, yl],
                &fates.x_offsets,
                &fates.y_offsets,
                &fates.fates,
            )?;
        }
        for path in [self.png, self.svg].into_iter().flatten() {
            let [xl, yl] = labels.clone();
            let picture =
                crate::methods::basin::BasinPicture::new(fates, xl, yl, self.words, elapsed)
                    .with_target(target);
            let title = format!("Basin of the {} {}", self.scenario, self.what_cycle);
            crate::figure::fates::write_plot(
                title,
                &picture,
                &format!("the {}", self.what_cycle),
                path,
            )?;
        }
        Ok(())
    }
}

/// A basin as one JSON object, the same keys for every system's `basin … --json`: the
/// scenario, the plane in words, the offsets, each cell's fate as `[name, count]` (converged,
/// periodic, fell, rest, undecided), the counts and the wall time.
pub fn fates_json(
    scenario: &str,
    plane: &str,
    fates: &SliceFates,
    seconds: f64,
) -> serde_json::Value {
    let name = |f: &Fate| -> serde_json::Value {
        match f {
            Fate::Converged(k) => serde_json::json!(["converged", k]),
            Fate::Periodic(p) => serde_json::json!(["periodic", p]),
            Fate::Fell(k) => serde_json::json!(["fell", k]),
            Fate::Rest(k) => serde_json::json!(["rest", k]),
            Fate::Undecided => serde_json::json!(["undecided", 0]),
        }
    };
    let counts = fates.counts();
    serde_json::json!({
        "scenario": scenario,
        "plane": plane,
        "x_offsets": fates.x_offsets,
        "y_offsets": fates.y_offsets,
        "fates": fates.fates.iter().map(|r| r.iter().map(name).collect::<Vec<_>>()).collect::<Vec<_>>(),
        "counts": {"converged": counts[0], "other_attractor": counts[1], "fell": counts[2], "undecided": counts[3]},
        "seconds": seconds,
    })
}

/// Options of the basin of a system's return map.
#[derive(clap::Args, Debug)]
pub struct ReturnsBasinArgs {
    /// Scenario: a built-in name ({builtins}) or a TOML file (default: the system's first
    /// built-in).
    #[arg(long)]
    pub scenario: Option<String>,
    /// The two section coordinates the slice varies, by name, e.g. `dq1,dq2` (default: the
    /// system's choice, said in the report).
    #[arg(long, value_delimiter = ',')]
    pub axes: Option<Vec<String>>,
    /// The grid, the budget, the ranges and the outputs.
    #[command(flatten)]
    pub slice: SliceBasinArgs,
}

/// `basin SYSTEM --scenario …` over the scenario's return map ([`crate::seam::System::returns`]):
/// the slice through z* along two of the section's coordinates, every start classified.
pub fn run_returns(sc: &LoadedScenario, a: &ReturnsBasinArgs) -> Result<()> {
    let shard = a.slice.check()?;
    let returns = match sc.system.returns(sc.kind, &sc.systems) {
        None => bail!(
            "{} is a {} scenario, which has no return map to walk",
            sc.source,
            sc.kind.name()
        ),
        Some(r) => r.map_err(|e| anyhow::anyhow!("{}: {e}", sc.source))?,
    };
    walk_slice(&sc.source, &*returns, a.axes.as_deref(), &a.slice, shard)
}

/// The basin of `returns` on a slice through its z*: along the coordinates named `axes` (the
/// return map's default slice without), with the grid, budget, ranges and outputs of `o`
/// (already checked: `shard` is what [`SliceBasinArgs::check`] returned).
pub fn walk_slice(
    source: &str,
    returns: &dyn Returns,
    axes: Option<&[String]>,
    o: &SliceBasinArgs,
    shard: crate::shard::ShardOptions,
) -> Result<()> {
    let slice = returns_slice(
        returns,
        axes,
        o.half_range.as_ref().map(|h| [h[0], h[1]]),
        o.grid,
    )?;
    let (axes, half) = (slice.axes, slice.half_range);
    let z_star = returns.fixed_point();
    let (xs, ys) = (slice.offsets(0), slice.offsets(1));
    let started = std::time::Instant::now();
    let bar = crate::output::progress_bar(o.grid, "rows");
    let rows = shard.items(
        o.grid,
        |mine| {
            classify_rows(mine, &xs, &ys, &|| bar.inc(1), |dx, dy| {
                classify_offset(returns, &z_star, axes, [dx, dy], o.max_steps)
            })
        },
        |row| check_fate_row(row, o.grid, o.max_steps),
    )?;
    bar.finish_and_clear();
    let Some(rows) = rows else {
        crate::verbs::report_shard(&shard, o.grid, "rows")?;
        return Ok(());
    };
    let elapsed = started.elapsed().as_secs_f64();
    let fates = SliceFates::of_rows(&slice, rows);
    let labels = slice_labels(returns, &slice);
    let what = format!(
        "a slice of its section through z*: {} ± {} and {} ± {}",
        labels[0], half[0], labels[1], half[1]
    );
    o.report(
        source,
        returns.what(),
        returns.period_and_radius(),
        returns.words(),
    )
    .write(&fates, labels, [0.0, 0.0], &what, elapsed)
}

/// [`crate::seam::basin::slice_of`] with the command line's error type.
pub fn returns_slice(
    returns: &dyn Returns,
    axes: Option<&[String]>,
    half_range: Option<[f64; 2]>,
    grid: usize,
) -> Result<Slice> {
    crate::seam::basin::slice_of(returns, axes, half_range, grid).map_err(anyhow::Error::msg)
}
