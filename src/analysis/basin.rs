//! Basins of attraction of the gait on a 2-D slice of Γ+ through x*(0+): starting points
//! z* + (0, δq̇1, δq̇2) (section coordinates (q1, q̇1, q̇2)) are walked and classified as
//! converging to the gait (and in how many steps), settling on another periodic attractor,
//! falling (and after how many steps), or undecided. Points are independent, so the grid is
//! classified in parallel and the result does not depend on the thread count.

use rayon::prelude::*;
use serde::Serialize;

use super::compass_gait::{
    GaitError, GaitOptions, SectionPoint, find_gait_cold, section_coords, section_point, walk_step,
};
use crate::dynamics::SimOptions;
use crate::models::compass::{CompassBiped, CompassParams};

/// What became of one starting point.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Fate {
    /// Within `tol` of the gait after this many steps.
    Converged(usize),
    /// Settled on a period-p orbit other than the gait.
    Periodic(usize),
    /// Fell (or failed) during this step (1-based).
    Fell(usize),
    /// None of the above within the step budget.
    Undecided,
}

/// Options of a basin computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasinOptions {
    /// Cells per side.
    pub grid: usize,
    /// Half-range of δq̇1, rad/s.
    pub range_dq1: f64,
    /// Half-range of δq̇2, rad/s.
    pub range_dq2: f64,
    /// Steps per point.
    pub max_steps: usize,
    /// Convergence radius in section coordinates.
    pub tol: f64,
}

impl Default for BasinOptions {
    fn default() -> Self {
        Self {
            grid: 256,
            range_dq1: 0.4,
            range_dq2: 1.5,
            max_steps: 50,
            tol: 1e-6,
        }
    }
}

/// The classified grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Basin {
    /// Slope, rad.
    pub slope_rad: f64,
    /// The gait's point z* on Γ+.
    pub fixed_point: [f64; 3],
    /// δq̇1 of the columns, rad/s.
    pub dq1: Vec<f64>,
    /// δq̇2 of the rows, rad/s.
    pub dq2: Vec<f64>,
    /// `fates[row][col]`.
    pub fates: Vec<Vec<Fate>>,
}

impl Basin {
    /// (converged, periodic, fell, undecided) counts.
    pub fn counts(&self) -> [usize; 4] {
        let mut c = [0; 4];
        for f in self.fates.iter().flatten() {
            c[match f {
                Fate::Converged(_) => 0,
                Fate::Periodic(_) => 1,
                Fate::Fell(_) => 2,
                Fate::Undecided => 3,
            }] += 1;
        }
        c
    }
}

/// Walks one starting point.
pub fn classify(
    model: &CompassBiped,
    z_star: &SectionPoint,
    z0: &SectionPoint,
    opts: &BasinOptions,
) -> Fate {
    let gopts = GaitOptions {
        sim: SimOptions::with_tol(1e-10),
        max_step_duration_s: 3.0,
        ..GaitOptions::default()
    };
    let mut history: Vec<SectionPoint> = Vec::with_capacity(opts.max_steps + 1);
    let mut z = *z0;
    history.push(z);
    if (z - z_star).norm() <= opts.tol {
        return Fate::Converged(0);
    }
    for k in 0..opts.max_steps {
        match walk_step(model, &section_point(model, &z), &gopts, k) {
            Ok(s) => z = section_coords(&s.post),
            Err(_) => return Fate::Fell(k + 1),
        }
        if !z.iter().all(|v| v.is_finite()) {
            return Fate::Fell(k + 1);
        }
        if (z - z_star).norm() <= opts.tol {
            return Fate::Converged(k + 1);
        }
        history.push(z);
    }
    // Another attractor: the tail repeats with a short period.
    let n = history.len();
    for p in [2, 3, 4, 8] {
        if n > 2 * p && (0..p).all(|i| (history[n - 1 - i] - history[n - 1 - i - p]).norm() <= 1e-5)
        {
            return Fate::Periodic(p);
        }
    }
    Fate::Undecided
}

/// Classifies the grid at `params.slope_rad`.
pub fn basin(params: &CompassParams, opts: &BasinOptions) -> Result<Basin, GaitError> {
    let gait = find_gait_cold(params, &GaitOptions::default())?;
    let model = CompassBiped::new(*params)?;
    let z_star = section_coords(&gait.fixed_point);
    let n = opts.grid.max(1);
    let axis = |half: f64| -> Vec<f64> {
        (0..n)
            .map(|k| {
                if n == 1 {
                    0.0
                } else {
                    -half + 2.0 * half * k as f64 / (n - 1) as f64
                }
            })
            .collect()
    };
    let dq1 = axis(opts.range_dq1);
    let dq2 = axis(opts.range_dq2);
    let fates: Vec<Vec<Fate>> = dq2
        .par_iter()
        .map(|&d2| {
            dq1.iter()
                .map(|&d1| {
                    let z0 = z_star + SectionPoint::new(0.0, d1, d2);
                    classify(&model, &z_star, &z0, opts)
                })
                .collect()
        })
        .collect();
    Ok(Basin {
        slope_rad: params.slope_rad,
        fixed_point: [z_star[0], z_star[1], z_star[2]],
        dq1,
        dq2,
        fates,
    })
}
