//! Following gaits in the slope ψ: the compass's gaits as a [`ReturnFamily`] in ψ on Γ+
//! (coordinates (q1, q̇1, q̇2), the n-fold return with its exact Jacobian from the variational
//! equations and the saltation matrix), handed to the generic continuation of
//! [`crate::methods::continuation`] — period-n orbits by Newton shooting, natural-parameter
//! continuation with a secant predictor and step control, location of bifurcations (a
//! multiplier through −1 or +1, a complex pair turning real), branch switching at period
//! doubling — and the brute-force bifurcation diagram.

use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

use crate::methods::continuation::{self as generic, NewtonOptions, ReturnFamily};
pub use crate::methods::continuation::{BifurcationKind, REPEAT_TOL, test_functions};
use crate::systems::compass::gait::{
    GaitError, GaitOptions, SectionPoint, eigenvalues_sorted, find_gait_cold, reduce_to_section,
    section_coords, section_point, walk, walk_step_variational,
};
use crate::systems::compass::model::{CompassBiped, CompassParams};

/// A period-n gait: n impacts per cycle, its post-impact points on Γ+ (q1, q̇1, q̇2) and the
/// slope ψ in rad as its `parameter`.
pub type PeriodicOrbit = generic::PeriodicOrbit<3>;
/// A located bifurcation of the gaits (its `parameter` is the slope ψ in rad).
pub type Bifurcation = generic::Bifurcation<3>;
/// A followed branch of gaits.
pub type Branch = generic::Branch<3>;

/// Post-impact inter-leg angle q1 − q2 of each step of a gait, rad.
pub fn inter_leg_angles(o: &PeriodicOrbit) -> Vec<f64> {
    o.points
        .iter()
        .map(|z| 2.0 * z[0] + 2.0 * o.parameter)
        .collect()
}

/// The points, step durations, end point and product Jacobian of an n-fold return.
type NFold = (Vec<SectionPoint>, Vec<f64>, SectionPoint, Matrix3<f64>);

/// One n-fold return.
fn n_fold(
    model: &CompassBiped,
    z0: &SectionPoint,
    n: usize,
    opts: &GaitOptions,
) -> Result<NFold, GaitError> {
    let mut z = *z0;
    let mut pts = Vec::with_capacity(n);
    let mut durations = Vec::with_capacity(n);
    let mut jac = Matrix3::identity();
    for k in 0..n {
        pts.push(z);
        let vs =
            walk_step_variational(model, &section_point(model, &z), opts).map_err(|e| match e {
                GaitError::Sim { source, .. } => GaitError::Sim { step: k, source },
                other => other,
            })?;
        jac = reduce_to_section(&vs.return_map_derivative) * jac;
        durations.push(vs.step.duration_s);
        z = section_coords(&vs.step.post);
    }
    Ok((pts, durations, z, jac))
}

/// The compass's gaits as a family in the slope ψ (rad), every other parameter fixed.
pub struct SlopeFamily<'a> {
    /// The walker (its slope is replaced by the family's parameter).
    pub params: &'a CompassParams,
    /// Integration and Newton options.
    pub opts: &'a GaitOptions,
}

impl ReturnFamily<3> for SlopeFamily<'_> {
    type Error = GaitError;

    fn n_fold(&self, slope_rad: f64, z0: &SectionPoint, n: usize) -> Result<NFold, GaitError> {
        let model = CompassBiped::new(self.params.with_slope_rad(slope_rad))?;
        n_fold(&model, z0, n, self.opts)
    }

    fn no_orbit(&self, slope_rad: f64, near: &SectionPoint, reason: String) -> GaitError {
        GaitError::NoGait {
            slope_deg: slope_rad.to_degrees(),
            near: [near[0], near[1], near[2]],
            reason,
        }
    }

    fn describe(&self, slope_rad: f64) -> String {
        format!("ψ = {:.6}°", slope_rad.to_degrees())
    }

    fn eigenvalues(&self, j: &Matrix3<f64>) -> Vec<nalgebra::Complex<f64>> {
        eigenvalues_sorted(j)
    }

    /// By the static 3 × 3 SVD (the diagram's period-8 branch is started from it, and its
    /// near-degenerate multiplier pairs move with the last bits of the start).
    fn null_direction(&self, m: &Matrix3<f64>) -> Option<Vector3<f64>> {
        let svd = m.svd(false, true);
        generic::smallest_singular_direction(svd.singular_values.as_slice(), svd.v_t?.as_slice())
    }
}

/// Newton's stopping rule of the gait options.
fn newton(opts: &GaitOptions) -> NewtonOptions {
    NewtonOptions {
        tol: opts.newton_tol,
        stall_tol: opts.newton_tol,
        max_iterations: opts.max_newton_iterations,
    }
}

/// Newton shooting for a period-n orbit from a guess on Γ+.
pub fn find_periodic(
    params: &CompassParams,
    guess: &SectionPoint,
    n: usize,
    opts: &GaitOptions,
) -> Result<PeriodicOrbit, GaitError> {
    let family = SlopeFamily { params, opts };
    generic::find_periodic(&family, params.slope_rad, guess, n, &newton(opts))
}

/// Options of the continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuationOptions {
    /// Gait options (tolerances).
    pub gait: GaitOptions,
    /// Bifurcation location tolerance in ψ, rad.
    pub locate_tol_rad: f64,
    /// Smallest sub-step between grid points before the branch is declared ended, rad.
    pub min_step_rad: f64,
    /// Largest step between the gaits whose multipliers are compared, rad (default 1e-4 rad
    /// = 0.0057°: the events of the cascade, the closest 0.011° apart, are found from any grid).
    pub max_step_rad: f64,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        Self {
            gait: GaitOptions::default(),
            locate_tol_rad: 1e-10,
            min_step_rad: 1e-7,
            max_step_rad: 1e-4,
        }
    }
}

/// Follows a period-n gait from `start` over the increasing or decreasing slopes `slopes`
/// (start's slope first); see [`generic::continue_branch`].
pub fn continue_branch(
    params: &CompassParams,
    start: PeriodicOrbit,
    slopes: &[f64],
    opts: &ContinuationOptions,
) -> Branch {
    let family = SlopeFamily {
        params,
        opts: &opts.gait,
    };
    let generic_opts = generic::ContinuationOptions {
        newton: newton(&opts.gait),
        locate_tol: opts.locate_tol_rad,
        min_step: opts.min_step_rad,
        max_step: opts.max_step_rad,
    };
    generic::continue_branch(&family, start, slopes, &generic_opts)
}

/// Slope offsets (rad) past a period doubling at which the doubled gait is sought, nearest
/// first, on either side (the doubled branch may open to either).
const SWITCH_SLOPE_OFFSETS_RAD: [f64; 6] = [1e-4, -1e-4, 1e-3, -1e-3, 4e-3, -4e-3];
/// Displacements along the multiplier −1's eigenvector on Γ+ tried at each offset.
const SWITCH_DISPLACEMENTS: [f64; 3] = [1e-2, 3e-3, 3e-2];

/// The period-2n gait born at a period doubling of a period-n gait; see
/// [`generic::switch_at_period_doubling`].
pub fn switch_at_period_doubling(
    params: &CompassParams,
    bif: &Bifurcation,
    opts: &GaitOptions,
) -> Option<PeriodicOrbit> {
    let family = SlopeFamily { params, opts };
    generic::switch_at_period_doubling(
        &family,
        bif,
        &SWITCH_SLOPE_OFFSETS_RAD,
        &SWITCH_DISPLACEMENTS,
        &newton(opts),
    )
}

/// The period-1 gait as a [`PeriodicOrbit`] (cold start).
pub fn period_one(params: &CompassParams, opts: &GaitOptions) -> Result<PeriodicOrbit, GaitError> {
    let g = find_gait_cold(params, opts)?;
    find_periodic(params, &section_coords(&g.fixed_point), 1, opts)
}

/// The brute-force diagram: for each slope, the post-impact inter-leg angles (rad) of `keep`
/// steps after `transient` steps, walking from `start(slope)`; empty where the walker falls.
pub fn brute_force(
    params: &CompassParams,
    slopes: &[f64],
    start: &(dyn Fn(f64) -> Option<SectionPoint> + Sync),
    transient: usize,
    keep: usize,
    progress: &(dyn Fn() + Sync),
) -> Vec<(f64, Vec<f64>)> {
    let opts = GaitOptions {
        sim: crate::dynamics::SimOptions::with_tol(super::gait::WALK_TOL),
        ..GaitOptions::default()
    };
    slopes
        .par_iter()
        .map(|&s| {
            let out = (|| {
                let p = params.with_slope_rad(s);
                let model = CompassBiped::new(p).ok()?;
                let z = start(s)?;
                // A small kick so that unstable orbits are left.
                let x0 = section_point(&model, &(z + Vector3::new(1e-4, 1e-4, -1e-4)));
                let w = walk(&model, &x0, transient + keep, &opts);
                if w.failure.is_some() {
                    return Some(vec![]);
                }
                Some(
                    w.steps[transient..]
                        .iter()
                        .map(|st| st.post[0] - st.post[2])
                        .collect(),
                )
            })()
            .unwrap_or_default();
            progress();
            (s, out)
        })
        .collect()
}
