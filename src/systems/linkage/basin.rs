//! Basins of a walking linkage's gait: starts on a 2-D plane through the gait are walked strike
//! after strike (the gait's strike and the others, such as the rimless wheel's backward spoke)
//! and classified as converging to the gait (after how many strikes), settling on another
//! periodic walk, coming to rest (the strikes pile up in no time: the wheel standing on two
//! spokes), falling, or undecided.
//!
//! The plane is either a slice of the post-strike section through z* (two of its coordinates
//! offset) or, for a linkage whose section is one-dimensional (the wheel's), the state plane
//! of two state components around the middle of the stance (Tedrake's picture of the wheel's
//! rolling and standing basins). Rows are classified in parallel; the result does not depend
//! on the thread count.

use nalgebra::SVector;

use super::gait::PostStrike;
use super::hybrid::{FALL, FOOT_STRIKE};
use crate::dynamics::{HybridSim, HybridSystem, SimError};
use crate::methods::basin::{Fate, FateWords, SliceFates, classify_rows, periodic_tail};
use crate::methods::poincare::{ReturnOptions, Section};

/// How the linkage's basin pictures speak of fates.
pub const FATE_WORDS: FateWords = FateWords {
    caught: "converged",
    count: "strikes",
    fell: "fell",
    unit: "strike",
    other: "another attractor (a periodic walk, or at rest)",
};

/// The plane of starts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum BasinPlane {
    /// z* plus offsets along two post-strike section coordinates.
    Section {
        /// The coordinates (x, y).
        axes: [usize; 2],
        /// Half-ranges of the offsets.
        half_range: [f64; 2],
    },
    /// x*(0+) with two state components set to `centre` plus offsets (the other components
    /// as at x*(0+)).
    State {
        /// The components (x, y).
        axes: [usize; 2],
        /// The plane's centre in those components.
        centre: [f64; 2],
        /// Half-ranges of the offsets.
        half_range: [f64; 2],
    },
}

/// The plane of `basin linkage` for a gait: a slice of the section through z* on its last two
/// coordinates (`half_range`, default ±0.5 each), or for a one-dimensional section the
/// stance's (q0, q̇0) plane: q0 between the post- and pre-strike angles, q̇0 within twice the
/// cycle's fastest rate (or `half_range`).
pub fn basin_plane(
    m: usize,
    fixed_point: &[f64],
    cycle: &[[f64; super::MAX_STATE]],
    half_range: Option<&[f64]>,
) -> BasinPlane {
    if m >= 2 {
        let h = half_range.map_or([0.5, 0.5], |h| [h[0], h[1]]);
        return BasinPlane::Section {
            axes: [m - 2, m - 1],
            half_range: h,
        };
    }
    let q_post = fixed_point[0];
    let q_pre = cycle.last().map_or(q_post, |x| x[0]);
    let rate = cycle.iter().map(|x| x[1].abs()).fold(0.0, f64::max);
    let h = half_range.map_or([0.5 * (q_post - q_pre).abs(), 2.0 * rate], |h| [h[0], h[1]]);
    BasinPlane::State {
        axes: [0, 1],
        centre: [0.5 * (q_post + q_pre), 0.0],
        half_range: h,
    }
}

/// A plane's axis labels, where the fixed point `x_star` lies on it, and its description.
pub fn plane_words(plane: &BasinPlane, x_star: &[f64]) -> ([String; 2], [f64; 2], String) {
    match *plane {
        BasinPlane::Section { axes, half_range } => {
            // z = (the angles but the solved one, then every rate): with M = 2N − 1
            // coordinates, z_i for i ≥ N − 1 is the rate of link i − (N − 1).
            let n = (axes[1] + 2) / 2;
            let name = |a: usize| {
                if a + 1 >= n {
                    format!("δq̇{} after the strike (rad/s)", a + 1 - n)
                } else {
                    format!("δz{a} (section coordinate {a})")
                }
            };
            (
                [name(axes[0]), name(axes[1])],
                [0.0, 0.0],
                format!(
                    "a slice of the post-strike section through z*: {} ± {} and {} ± {}",
                    name(axes[0]),
                    half_range[0],
                    name(axes[1]),
                    half_range[1]
                ),
            )
        }
        BasinPlane::State {
            axes,
            centre,
            half_range,
        } => (
            [
                format!("q{} (rad)", axes[0] / 2),
                format!("q̇{} (rad/s)", axes[1] / 2),
            ],
            [x_star[axes[0]], x_star[axes[1]]],
            format!(
                "the stance's (q0, q̇0) plane, q0 = {:.4} ± {:.4} rad, q̇0 = {:.4} ± {:.4} rad/s",
                centre[0], half_range[0], centre[1], half_range[1]
            ),
        ),
    }
}

/// Below this rate of every link just after a strike the walk is at rest: the rocking that
/// is left dies out (each strike keeps a fixed share of the energy) and has too little
/// energy to carry the linkage over a foot, rad/s.
pub const REST_RATE_RAD_S: f64 = 1e-3;

/// Walks one start `x0` for up to `max_strikes` gait strikes (the other strikes, such as the
/// wheel's backward spoke, are not counted, up to ten times as many) and classifies it:
/// converged when a gait strike lands within `tol` of z* on the section, at rest when the
/// rates after a strike fall below [`REST_RATE_RAD_S`] or the strikes pile up (Zeno).
pub fn classify_state<const N: usize, const S: usize, const M: usize>(
    sys: &(impl HybridSystem<S> + ?Sized),
    section: &PostStrike<N>,
    z_star: &SVector<f64, M>,
    x0: &SVector<f64, S>,
    max_strikes: usize,
    tol: f64,
    opts: &ReturnOptions,
) -> Fate
where
    PostStrike<N>: Section<S, M>,
{
    if !x0.iter().all(|v| v.is_finite()) {
        return Fate::Fell(1);
    }
    let Ok(mut sim) = HybridSim::new(sys, 0.0, *x0, opts.sim) else {
        return Fate::Fell(1);
    };
    let mut history: Vec<SVector<f64, M>> = Vec::with_capacity(max_strikes + 1);
    let (mut t_last, mut gait_strikes) = (0.0, 0);
    for _ in 0..10 * max_strikes {
        let k = gait_strikes + 1;
        match sim.advance(t_last + opts.max_time_s) {
            Ok(Some(ev)) if ev.guard == FALL => return Fate::Fell(k),
            Ok(Some(ev)) => {
                t_last = ev.t_s;
                if (0..N).all(|j| ev.post[2 * j + 1].abs() < REST_RATE_RAD_S) {
                    return Fate::Rest(k);
                }
                if ev.guard == FOOT_STRIKE {
                    gait_strikes += 1;
                    let z = section.coords(&ev.post);
                    if !z.iter().all(|v| v.is_finite()) {
                        return Fate::Fell(k);
                    }
                    if (z - z_star).norm() <= tol {
                        return Fate::Converged(k);
                    }
                    history.push(z);
                    if gait_strikes == max_strikes {
                        break;
                    }
                }
            }
            // No strike for max_time_s: it stands still (or rocks without a strike).
            Ok(None) => return Fate::Undecided,
            Err(SimError::Zeno { .. }) => return Fate::Rest(k),
            Err(_) => return Fate::Fell(k),
        }
    }
    periodic_tail(&history).map_or(Fate::Undecided, Fate::Periodic)
}

/// The offsets along one axis: `grid` values evenly from −half to +half.
fn offsets(half: f64, grid: usize) -> Vec<f64> {
    crate::methods::basin::Slice {
        axes: [0, 1],
        half_range: [half, half],
        grid,
    }
    .offsets(0)
}

/// Classifies every start of `plane` (`grid` × `grid`, rows in parallel). On a section slice
/// the result's axes are the offsets; on the state plane, the components' values.
#[allow(clippy::too_many_arguments)]
pub fn basin<const N: usize, const S: usize, const M: usize>(
    sys: &(impl HybridSystem<S> + Sync + ?Sized),
    section: &PostStrike<N>,
    x_star: &SVector<f64, S>,
    plane: &BasinPlane,
    grid: usize,
    max_strikes: usize,
    tol: f64,
    opts: &ReturnOptions,
) -> SliceFates
where
    PostStrike<N>: Section<S, M> + Sync,
{
    let job = PlaneJob {
        section,
        x_star,
        plane,
        grid,
        max_strikes,
        tol,
        opts,
    };
    let all: Vec<usize> = (0..grid).collect();
    job.fates(job.rows::<M>(sys, &all, &|| {}))
}

/// A basin's work on a plane, row by row: [`basin`] for every row, or a shard's rows
/// ([`crate::shard`]) with a progress bar.
pub struct PlaneJob<'a, const N: usize, const S: usize> {
    /// The post-strike section.
    pub section: &'a PostStrike<N>,
    /// The cycle's point on it.
    pub x_star: &'a SVector<f64, S>,
    /// The plane of starts.
    pub plane: &'a BasinPlane,
    /// Cells per side.
    pub grid: usize,
    /// Strikes per start.
    pub max_strikes: usize,
    /// Convergence radius.
    pub tol: f64,
    /// How a return is simulated.
    pub opts: &'a ReturnOptions,
}

impl<const N: usize, const S: usize> PlaneJob<'_, N, S> {
    fn half(&self) -> [f64; 2] {
        match *self.plane {
            BasinPlane::Section { half_range, .. } | BasinPlane::State { half_range, .. } => {
                half_range
            }
        }
    }

    /// The fates of the given rows (`progress` once per finished row).
    pub fn rows<const M: usize>(
        &self,
        sys: &(impl HybridSystem<S> + Sync + ?Sized),
        rows: &[usize],
        progress: &(dyn Fn() + Sync),
    ) -> Vec<Vec<Fate>>
    where
        PostStrike<N>: Section<S, M> + Sync,
    {
        let section = self.section;
        let z_star = section.coords(self.x_star);
        let plane = *self.plane;
        let x_star = *self.x_star;
        let start = |a: f64, b: f64| -> SVector<f64, S> {
            match plane {
                BasinPlane::Section { axes, .. } => {
                    let mut z = z_star;
                    z[axes[0]] += a;
                    z[axes[1]] += b;
                    section.lift(&z)
                }
                BasinPlane::State { axes, centre, .. } => {
                    let mut x = x_star;
                    x[axes[0]] = centre[0] + a;
                    x[axes[1]] = centre[1] + b;
                    x
                }
            }
        };
        let half = self.half();
        let x_offsets = offsets(half[0], self.grid);
        let y_offsets = offsets(half[1], self.grid);
        classify_rows(rows, &x_offsets, &y_offsets, progress, |a, b| {
            classify_state(
                sys,
                section,
                &z_star,
                &start(a, b),
                self.max_strikes,
                self.tol,
                self.opts,
            )
        })
    }

    /// The plane's fates from every row's (`fates[row]`), with the axes' values.
    pub fn fates(&self, fates: Vec<Vec<Fate>>) -> SliceFates {
        let half = self.half();
        let x_offsets = offsets(half[0], self.grid);
        let y_offsets = offsets(half[1], self.grid);
        // On the state plane the axes read absolute values.
        let (x_offsets, y_offsets) = match *self.plane {
            BasinPlane::State { centre, .. } => (
                x_offsets.iter().map(|a| centre[0] + a).collect(),
                y_offsets.iter().map(|b| centre[1] + b).collect(),
            ),
            BasinPlane::Section { .. } => (x_offsets, y_offsets),
        };
        SliceFates {
            x_offsets,
            y_offsets,
            fates,
        }
    }
}
