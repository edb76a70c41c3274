//! Basins of attraction on a 2-D slice of a section through a fixed point, for any hybrid
//! system: each start z* + a e_i + b e_j is returned to the section up to a budget of returns
//! and classified as converging to z* (and after how many returns), settling on another
//! periodic attractor, failing (a fall, a drop — and in which return), or undecided. Points are
//! independent, so rows are classified in parallel and the result does not depend on the
//! thread count.

use nalgebra::SVector;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::poincare::{ReturnOptions, Section, return_map};
use super::taylor_tail::TaylorTail;
use crate::dynamics::HybridSystem;

/// What became of one start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Fate {
    /// Within the tolerance of the fixed point after this many returns.
    Converged(usize),
    /// Settled on a period-p orbit other than the fixed point.
    Periodic(usize),
    /// Fell, dropped or failed during this return (1-based).
    Fell(usize),
    /// Came to rest after this many returns: the events piled up in no time (a rocking wheel
    /// settling on two spokes) — an equilibrium, another attractor.
    Rest(usize),
    /// None of the above within the budget.
    Undecided,
}

/// Periods tried for "another periodic attractor".
const OTHER_PERIODS: [usize; 4] = [2, 3, 4, 8];

/// Checks a row of fates read back (a shard's part): `cols` cells, each count within the
/// budget of `max_returns`, each period one that is tried.
pub fn check_fate_row(row: &[Fate], cols: usize, max_returns: usize) -> Result<(), String> {
    if row.len() != cols {
        return Err(format!("a row of {} cells, the grid has {cols}", row.len()));
    }
    for (j, f) in row.iter().enumerate() {
        let ok = match *f {
            Fate::Converged(k) | Fate::Rest(k) => k <= max_returns,
            Fate::Fell(k) => (1..=max_returns).contains(&k),
            Fate::Periodic(p) => OTHER_PERIODS.contains(&p),
            Fate::Undecided => true,
        };
        if !ok {
            return Err(format!(
                "cell {j}: {f:?} is impossible with a budget of {max_returns} returns"
            ));
        }
    }
    Ok(())
}
/// How close the tail's repeats must be to call it periodic (section coordinates).
const PERIODIC_TOL: f64 = 1e-5;

/// Returns one start until it converges to `z_star` (|z − z*| ≤ `tol`), fails, or the budget
/// of `max_returns` runs out. With a `tail`, a start whose remaining way in the fixed point's
/// second-order model decides ([`TaylorTail::decide`]) stops there with the same fate.
#[allow(clippy::too_many_arguments)]
pub fn classify<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z_star: &SVector<f64, M>,
    z0: &SVector<f64, M>,
    max_returns: usize,
    tol: f64,
    opts: &ReturnOptions,
    tail: Option<&TaylorTail<M>>,
) -> Fate
where
    H: HybridSystem<N> + ?Sized,
    S: Section<N, M> + ?Sized,
{
    classify_by(
        |z| return_map(sys, section, z, opts).ok().map(|r| r.z),
        z_star,
        z0,
        max_returns,
        tol,
        tail,
    )
}

/// [`classify`] with any return map `step` (`None`: the start failed — fell, or its return
/// could not be simulated): for a system whose return passes several events in a fixed order
/// (the kneed walker's knee strike, then its heel strike).
pub fn classify_by<const M: usize>(
    step: impl Fn(&SVector<f64, M>) -> Option<SVector<f64, M>>,
    z_star: &SVector<f64, M>,
    z0: &SVector<f64, M>,
    max_returns: usize,
    tol: f64,
    tail: Option<&TaylorTail<M>>,
) -> Fate {
    let mut history: Vec<SVector<f64, M>> = Vec::with_capacity(max_returns + 1);
    let mut z = *z0;
    history.push(z);
    if (z - z_star).norm() <= tol {
        return Fate::Converged(0);
    }
    for k in 0..max_returns {
        match step(&z) {
            Some(r) => z = r,
            None => return Fate::Fell(k + 1),
        }
        if !z.iter().all(|v| v.is_finite()) {
            return Fate::Fell(k + 1);
        }
        if (z - z_star).norm() <= tol {
            return Fate::Converged(k + 1);
        }
        if let Some(j) = tail.and_then(|t| t.decide(&(z - z_star), tol, max_returns - (k + 1))) {
            return Fate::Converged(k + 1 + j);
        }
        history.push(z);
    }
    periodic_tail(&history).map_or(Fate::Undecided, Fate::Periodic)
}

/// The period of a periodic tail of section points (one of 2, 3, 4, 8), if the last repeats
/// agree to 1e-5.
pub fn periodic_tail<const M: usize>(history: &[SVector<f64, M>]) -> Option<usize> {
    let n = history.len();
    OTHER_PERIODS.into_iter().find(|&p| {
        n > 2 * p
            && (0..p).all(|i| (history[n - 1 - i] - history[n - 1 - i - p]).norm() <= PERIODIC_TOL)
    })
}

/// A 2-D slice of a section through a point: offsets along two of its coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Slice {
    /// The two section coordinates varied (x axis, y axis).
    pub axes: [usize; 2],
    /// Half-ranges of the offsets along them.
    pub half_range: [f64; 2],
    /// Cells per side.
    pub grid: usize,
}

impl Slice {
    /// The offsets along axis `k` (0: x, 1: y): `grid` values evenly from −half to +half (0 for
    /// a one-cell grid).
    pub fn offsets(&self, k: usize) -> Vec<f64> {
        let n = self.grid.max(1);
        let half = self.half_range[k];
        (0..n)
            .map(|i| {
                if n == 1 {
                    0.0
                } else {
                    -half + 2.0 * half * i as f64 / (n - 1) as f64
                }
            })
            .collect()
    }
}

/// The fates on a slice: `fates[row][col]`, rows along the y offsets, columns along x.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SliceFates {
    /// Offsets of the columns.
    pub x_offsets: Vec<f64>,
    /// Offsets of the rows.
    pub y_offsets: Vec<f64>,
    /// The fates.
    pub fates: Vec<Vec<Fate>>,
}

/// A basin's classifier of rows, as [`SliceJob::rows`]: the rows' indices and a progress call
/// per finished row in, the rows' fates out.
pub type RowsFn<'a> = dyn Fn(&[usize], &(dyn Fn() + Sync)) -> Vec<Vec<Fate>> + 'a;

impl SliceFates {
    /// The fates of every row of `slice` (`fates[row]`) with the slice's offsets.
    pub fn of_rows(slice: &Slice, fates: Vec<Vec<Fate>>) -> Self {
        Self {
            x_offsets: slice.offsets(0),
            y_offsets: slice.offsets(1),
            fates,
        }
    }

    /// (converged, another attractor, fell, undecided) counts.
    pub fn counts(&self) -> [usize; 4] {
        count_fates(self.fates.iter().flatten())
    }
}

/// (converged, another attractor — periodic or at rest, fell, undecided) counts of some fates.
pub fn count_fates<'a>(fates: impl IntoIterator<Item = &'a Fate>) -> [usize; 4] {
    let mut c = [0; 4];
    for f in fates {
        c[match f {
            Fate::Converged(_) => 0,
            Fate::Periodic(_) | Fate::Rest(_) => 1,
            Fate::Fell(_) => 2,
            Fate::Undecided => 3,
        }] += 1;
    }
    c
}

/// Classifies every start of `slice` through `z_star` (rows in parallel).
pub fn basin_on_slice<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z_star: &SVector<f64, M>,
    slice: &Slice,
    max_returns: usize,
    tol: f64,
    opts: &ReturnOptions,
) -> SliceFates
where
    H: HybridSystem<N> + Sync + ?Sized,
    S: Section<N, M> + Sync + ?Sized,
{
    let all: Vec<usize> = (0..slice.grid.max(1)).collect();
    let job = SliceJob {
        sys,
        section,
        z_star,
        slice,
        max_returns,
        tol,
        opts,
        tail: None,
    };
    SliceFates::of_rows(slice, job.rows(&all, &|| {}))
}

/// A basin's work on a slice, row by row: what [`basin_on_slice`] does for every row, for the
/// rows of a shard (`--shard`, [`crate::shard`]) or with a progress bar.
pub struct SliceJob<'a, H: ?Sized, S: ?Sized, const M: usize> {
    /// The system.
    pub sys: &'a H,
    /// The section.
    pub section: &'a S,
    /// The fixed point on it.
    pub z_star: &'a SVector<f64, M>,
    /// The slice through it.
    pub slice: &'a Slice,
    /// Returns per start.
    pub max_returns: usize,
    /// Convergence radius.
    pub tol: f64,
    /// How a return is simulated.
    pub opts: &'a ReturnOptions,
    /// The exact early exit near the fixed point, if set up.
    pub tail: Option<&'a TaylorTail<M>>,
}

impl<H: ?Sized, S: ?Sized, const M: usize> SliceJob<'_, H, S, M> {
    /// The fates of the given rows (`fates[k]` of row `rows[k]`; rows in parallel, each
    /// row's result independent of the others and of the thread count); `progress` is called
    /// once per finished row.
    pub fn rows<const N: usize>(
        &self,
        rows: &[usize],
        progress: &(dyn Fn() + Sync),
    ) -> Vec<Vec<Fate>>
    where
        H: HybridSystem<N> + Sync,
        S: Section<N, M> + Sync,
    {
        let axes = self.slice.axes;
        classify_rows(
            rows,
            &self.slice.offsets(0),
            &self.slice.offsets(1),
            progress,
            |a, b| {
                let mut z0 = *self.z_star;
                z0[axes[0]] += a;
                z0[axes[1]] += b;
                classify(
                    self.sys,
                    self.section,
                    self.z_star,
                    &z0,
                    self.max_returns,
                    self.tol,
                    self.opts,
                    self.tail,
                )
            },
        )
    }
}

/// `cell(x, y)` of every column's x offset and each given row's y offset (`fates[k]` of row
/// `rows[k]`; rows in parallel, `progress` once per finished row) — the loop of every basin.
pub fn classify_rows(
    rows: &[usize],
    x_offsets: &[f64],
    y_offsets: &[f64],
    progress: &(dyn Fn() + Sync),
    cell: impl Fn(f64, f64) -> Fate + Sync,
) -> Vec<Vec<Fate>> {
    rows.par_iter()
        .map(|&row| {
            let b = y_offsets[row];
            let fates = x_offsets.iter().map(|&a| cell(a, b)).collect();
            progress();
            fates
        })
        .collect()
}

/// A classified slice as a picture's data: one class per cell and the classes' names, read off
/// the fates (the counts the converged starts took in three equal ranges; failures early and
/// late; another periodic attractor; undecided). Plain data for the app's view and the PNG.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BasinPicture {
    /// What the columns vary, with its unit ("δq̇1 (rad/s)").
    pub x_label: String,
    /// What the rows vary.
    pub y_label: String,
    /// Offsets of the first and last column.
    pub x_range: [f64; 2],
    /// Offsets of the first and last row.
    pub y_range: [f64; 2],
    /// Where the fixed point is, in the axes' units (the origin of an offset slice).
    pub target: [f64; 2],
    /// `cells[row][col]`: an index into [`BASIN_CLASSES`] and `names`.
    pub cells: Vec<Vec<u8>>,
    /// The classes' names, in [`BASIN_CLASSES`] order.
    pub names: Vec<String>,
    /// (converged, periodic, fell, undecided) counts.
    pub counts: [usize; 4],
    /// Wall-clock time of the computation, s.
    pub seconds: f64,
}

/// The picture's classes, in order (their colours are the renderer's `palette::BASIN`).
pub const BASIN_CLASSES: [&str; 7] = [
    "converged fastest",
    "converged",
    "converged slowest",
    "another attractor",
    "failed early",
    "failed later",
    "undecided",
];

/// Words for a picture's legend: what converged starts count ("steps"), what a failure is
/// called ("fell"), its unit ("step").
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FateWords {
    /// "converged", "caught".
    pub caught: &'static str,
    /// "steps", "revolutions".
    pub count: &'static str,
    /// "fell", "dropped".
    pub fell: &'static str,
    /// "step", "revolution".
    pub unit: &'static str,
    /// What another attractor is: "other periodic attractor", "at rest".
    pub other: &'static str,
}

impl FateWords {
    /// The shares of the four fates in words: "converged 22.5%, other periodic attractor
    /// 0.0%, fell 77.5%, undecided 0.0%" (`counts` as from [`count_fates`]).
    pub fn shares(&self, counts: [usize; 4]) -> String {
        let total = counts.iter().sum::<usize>().max(1) as f64;
        let pct = |k: usize| 100.0 * counts[k] as f64 / total;
        format!(
            "{} {:.1}%, {} {:.1}%, {} {:.1}%, undecided {:.1}%",
            self.caught,
            pct(0),
            self.other,
            pct(1),
            self.fell,
            pct(2),
            pct(3)
        )
    }
}

impl BasinPicture {
    /// The picture of `fates` with axis labels and legend words.
    pub fn new(
        fates: &SliceFates,
        x_label: String,
        y_label: String,
        words: FateWords,
        seconds: f64,
    ) -> Self {
        let steps: Vec<usize> = fates
            .fates
            .iter()
            .flatten()
            .filter_map(|f| match f {
                Fate::Converged(k) => Some(*k),
                _ => None,
            })
            .collect();
        let (kmin, kmax) = (
            steps.iter().copied().min().unwrap_or(0),
            steps.iter().copied().max().unwrap_or(0),
        );
        let third = (kmax - kmin) / 3;
        let (b1, b2) = (kmin + third, kmin + 2 * third);
        let class = |f: &Fate| -> u8 {
            match f {
                Fate::Converged(k) if *k <= b1 => 0,
                Fate::Converged(k) if *k <= b2 => 1,
                Fate::Converged(_) => 2,
                Fate::Periodic(_) | Fate::Rest(_) => 3,
                Fate::Fell(k) if *k <= 2 => 4,
                Fate::Fell(_) => 5,
                Fate::Undecided => 6,
            }
        };
        let converged_in = |a: usize, b: usize| {
            if a == b {
                format!("converged in {a} {}", words.count)
            } else {
                format!("converged in {a}–{b} {}", words.count)
            }
        };
        let range = |v: &[f64]| {
            [
                v.first().copied().unwrap_or(0.0),
                v.last().copied().unwrap_or(0.0),
            ]
        };
        Self {
            x_label,
            y_label,
            x_range: range(&fates.x_offsets),
            y_range: range(&fates.y_offsets),
            target: [0.0, 0.0],
            cells: fates
                .fates
                .iter()
                .map(|r| r.iter().map(class).collect())
                .collect(),
            names: vec![
                converged_in(kmin, b1),
                converged_in(b1 + 1, b2),
                converged_in(b2 + 1, kmax),
                words.other.into(),
                format!("{} in {} 1 or 2", words.fell, words.unit),
                format!("{} later", words.fell),
                "undecided".into(),
            ],
            counts: fates.counts(),
            seconds,
        }
    }

    /// This picture with the fixed point at `target` (a plane whose axes are values, not
    /// offsets).
    pub fn with_target(mut self, target: [f64; 2]) -> Self {
        self.target = target;
        self
    }

    /// Whether class `k` occurs.
    pub fn has(&self, k: u8) -> bool {
        self.cells.iter().flatten().any(|&c| c == k)
    }
}
