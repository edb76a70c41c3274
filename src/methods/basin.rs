//! Basins of attraction on a 2-D slice of a section through a fixed point, for any hybrid
//! system: each start z* + a e_i + b e_j is returned to the section up to a budget of returns
//! and classified as converging to z* (and after how many returns), settling on another
//! periodic attractor, failing (a fall, a drop — and in which return), or undecided. Points are
//! independent, so rows are classified in parallel and the result does not depend on the
//! thread count.

use nalgebra::SVector;
use rayon::prelude::*;
use serde::Serialize;

use super::poincare::{ReturnOptions, Section, return_map};
use crate::dynamics::HybridSystem;

/// What became of one start.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Fate {
    /// Within the tolerance of the fixed point after this many returns.
    Converged(usize),
    /// Settled on a period-p orbit other than the fixed point.
    Periodic(usize),
    /// Fell, dropped or failed during this return (1-based).
    Fell(usize),
    /// None of the above within the budget.
    Undecided,
}

/// Periods tried for "another periodic attractor".
const OTHER_PERIODS: [usize; 4] = [2, 3, 4, 8];
/// How close the tail's repeats must be to call it periodic (section coordinates).
const PERIODIC_TOL: f64 = 1e-5;

/// Returns one start until it converges to `z_star` (|z − z*| ≤ `tol`), fails, or the budget
/// of `max_returns` runs out.
pub fn classify<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z_star: &SVector<f64, M>,
    z0: &SVector<f64, M>,
    max_returns: usize,
    tol: f64,
    opts: &ReturnOptions,
) -> Fate
where
    H: HybridSystem<N> + ?Sized,
    S: Section<N, M> + ?Sized,
{
    let mut history: Vec<SVector<f64, M>> = Vec::with_capacity(max_returns + 1);
    let mut z = *z0;
    history.push(z);
    if (z - z_star).norm() <= tol {
        return Fate::Converged(0);
    }
    for k in 0..max_returns {
        match return_map(sys, section, &z, opts) {
            Ok(r) => z = r.z,
            Err(_) => return Fate::Fell(k + 1),
        }
        if !z.iter().all(|v| v.is_finite()) {
            return Fate::Fell(k + 1);
        }
        if (z - z_star).norm() <= tol {
            return Fate::Converged(k + 1);
        }
        history.push(z);
    }
    let n = history.len();
    for p in OTHER_PERIODS {
        if n > 2 * p
            && (0..p).all(|i| (history[n - 1 - i] - history[n - 1 - i - p]).norm() <= PERIODIC_TOL)
        {
            return Fate::Periodic(p);
        }
    }
    Fate::Undecided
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

impl SliceFates {
    /// (converged, periodic, fell, undecided) counts.
    pub fn counts(&self) -> [usize; 4] {
        count_fates(self.fates.iter().flatten())
    }
}

/// (converged, periodic, fell, undecided) counts of some fates.
pub fn count_fates<'a>(fates: impl IntoIterator<Item = &'a Fate>) -> [usize; 4] {
    let mut c = [0; 4];
    for f in fates {
        c[match f {
            Fate::Converged(_) => 0,
            Fate::Periodic(_) => 1,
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
    let x_offsets = slice.offsets(0);
    let y_offsets = slice.offsets(1);
    let fates = y_offsets
        .par_iter()
        .map(|&b| {
            x_offsets
                .iter()
                .map(|&a| {
                    let mut z0 = *z_star;
                    z0[slice.axes[0]] += a;
                    z0[slice.axes[1]] += b;
                    classify(sys, section, z_star, &z0, max_returns, tol, opts)
                })
                .collect()
        })
        .collect();
    SliceFates {
        x_offsets,
        y_offsets,
        fates,
    }
}
