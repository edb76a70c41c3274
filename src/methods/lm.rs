//! Levenberg–Marquardt for the planning equations of hybrid cycles (any number of unknowns
//! and residuals, central-difference Jacobian, [`solve`]) and minimum-norm Gauss–Newton for
//! underdetermined ones ([`solve_min_norm`]). The compass's, the toy's and the devil stick's
//! planners pose their equations; this solves them.

use nalgebra::{DMatrix, DVector};

/// Options of the solver.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Stop when max |r| ≤ this.
    pub tol: f64,
    /// Iteration limit.
    pub max_iterations: usize,
    /// Relative finite-difference step.
    pub fd_step: f64,
}

impl Default for SolveOptions {
    fn default() -> Self {
        Self {
            tol: 1e-12,
            max_iterations: 200,
            fd_step: 1e-6,
        }
    }
}

/// A solution of the planning equations.
#[derive(Clone, Debug, PartialEq)]
pub struct Solution {
    /// The unknowns.
    pub z: Vec<f64>,
    /// max |r| at z.
    pub residual: f64,
    /// Iterations used.
    pub iterations: usize,
    /// Singular values of the Jacobian at z, largest first (a tiny last one: degenerate).
    pub singular_values: Vec<f64>,
}

/// Why planning failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PlanError {
    /// The solver stalled above the tolerance.
    #[error("the planner stalled at residual {residual:.3e} after {iterations} iterations")]
    Stalled {
        /// max |r| reached.
        residual: f64,
        /// Iterations used.
        iterations: usize,
        /// Where it stopped.
        z: Vec<f64>,
    },
    /// The residual is not finite at the start or during the search.
    #[error("the planning equations are not defined at the start or along the search ({0})")]
    NotFinite(String),
    /// Bad options.
    #[error("invalid planner option: {0}")]
    Invalid(String),
}

/// Largest absolute value (0 for none).
pub fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Central-difference Jacobian of `residual` at z into `jac` (rp, rm: scratch).
fn fd_jacobian(
    residual: &mut dyn FnMut(&[f64], &mut [f64]),
    z: &[f64],
    rel_step: f64,
    jac: &mut DMatrix<f64>,
    rp: &mut [f64],
    rm: &mut [f64],
) {
    let mut zz = z.to_vec();
    for j in 0..z.len() {
        let h = rel_step * z[j].abs().max(1.0);
        zz[j] = z[j] + h;
        residual(&zz, rp);
        zz[j] = z[j] - h;
        residual(&zz, rm);
        zz[j] = z[j];
        for i in 0..rp.len() {
            jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
        }
    }
}

/// The singular values of the Jacobian at the solution; an error where a difference quotient
/// is not finite (the equations are not defined next to it), instead of the SVD's panic.
fn singular_values(jac: &DMatrix<f64>) -> Result<Vec<f64>, PlanError> {
    if jac.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite(
            "the Jacobian by central differences next to the last point".into(),
        ));
    }
    Ok(jac
        .clone()
        .svd(false, false)
        .singular_values
        .as_slice()
        .to_vec())
}

/// The guess and its residual, which must be finite.
fn start(
    residual: &mut dyn FnMut(&[f64], &mut [f64]),
    n_res: usize,
    z0: &[f64],
) -> Result<(Vec<f64>, Vec<f64>), PlanError> {
    let z = z0.to_vec();
    let mut r = vec![0.0; n_res];
    residual(&z, &mut r);
    if r.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite("initial guess".into()));
    }
    Ok((z, r))
}

/// Solves r(z) = 0 (n_res ≥ len(z) equations; least squares if overdetermined).
pub fn solve(
    mut residual: impl FnMut(&[f64], &mut [f64]),
    n_res: usize,
    z0: &[f64],
    opts: &SolveOptions,
) -> Result<Solution, PlanError> {
    let n = z0.len();
    let (mut z, mut r) = start(&mut residual, n_res, z0)?;
    let mut lambda = 1e-3;
    let mut jac = DMatrix::zeros(n_res, n);
    let (mut rp, mut rm, mut rt) = (vec![0.0; n_res], vec![0.0; n_res], vec![0.0; n_res]);
    let mut zt = z.clone();
    let mut it = 0;
    while it < opts.max_iterations {
        let norm = max_abs(&r);
        if norm <= opts.tol {
            break;
        }
        it += 1;
        fd_jacobian(&mut residual, &z, opts.fd_step, &mut jac, &mut rp, &mut rm);
        let jt = jac.transpose();
        let jtj = &jt * &jac;
        let g = &jt * DVector::from_column_slice(&r);
        let sq = |v: &[f64]| v.iter().map(|x| x * x).sum::<f64>();
        let current = sq(&r);
        let mut improved = false;
        for _ in 0..30 {
            let mut a = jtj.clone();
            for k in 0..n {
                a[(k, k)] += lambda * jtj[(k, k)].max(1e-12);
            }
            let Some(step) = a.lu().solve(&(-&g)) else {
                lambda *= 10.0;
                continue;
            };
            for k in 0..n {
                zt[k] = z[k] + step[k];
            }
            residual(&zt, &mut rt);
            if rt.iter().all(|v| v.is_finite()) && sq(&rt) < current {
                z.copy_from_slice(&zt);
                r.copy_from_slice(&rt);
                lambda = (lambda / 3.0).max(1e-15);
                improved = true;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    let residual_norm = max_abs(&r);
    fd_jacobian(&mut residual, &z, opts.fd_step, &mut jac, &mut rp, &mut rm);
    if residual_norm > opts.tol.max(1e-10) {
        return Err(PlanError::Stalled {
            residual: residual_norm,
            iterations: it,
            z,
        });
    }
    let singular_values = singular_values(&jac)?;
    Ok(Solution {
        z,
        residual: residual_norm,
        iterations: it,
        singular_values,
    })
}

/// Minimum-norm Gauss–Newton for an underdetermined system (fewer equations than unknowns):
/// δ = −Jᵀ(JJᵀ)⁻¹ r with step halving, so the solution stays as close to the guess as the
/// equations allow.
pub fn solve_min_norm(
    mut residual: impl FnMut(&[f64], &mut [f64]),
    n_res: usize,
    z0: &[f64],
    opts: &SolveOptions,
) -> Result<Solution, PlanError> {
    let n = z0.len();
    let (mut z, mut r) = start(&mut residual, n_res, z0)?;
    let (mut rp, mut rm, mut rt) = (vec![0.0; n_res], vec![0.0; n_res], vec![0.0; n_res]);
    let mut jac = DMatrix::zeros(n_res, n);
    let mut it = 0;
    let mut zt = z.clone();
    while it < opts.max_iterations && max_abs(&r) > opts.tol {
        it += 1;
        fd_jacobian(&mut residual, &z, opts.fd_step, &mut jac, &mut rp, &mut rm);
        let jjt = &jac * jac.transpose();
        let mu = 1e-14 * jjt.trace().max(1e-300);
        let a = jjt + DMatrix::identity(n_res, n_res) * mu;
        let Some(w) = a.lu().solve(&DVector::from_column_slice(&r)) else {
            break;
        };
        let step = jac.transpose() * w;
        let mut lambda = 1.0;
        let mut ok = false;
        for _ in 0..30 {
            for k in 0..n {
                zt[k] = z[k] - lambda * step[k];
            }
            residual(&zt, &mut rt);
            if rt.iter().all(|v| v.is_finite()) && max_abs(&rt) < max_abs(&r) {
                z.copy_from_slice(&zt);
                r.copy_from_slice(&rt);
                ok = true;
                break;
            }
            lambda *= 0.5;
        }
        if !ok {
            break;
        }
    }
    let res = max_abs(&r);
    if res > opts.tol.max(1e-10) {
        return Err(PlanError::Stalled {
            residual: res,
            iterations: it,
            z,
        });
    }
    fd_jacobian(&mut residual, &z, opts.fd_step, &mut jac, &mut rp, &mut rm);
    let singular_values = singular_values(&jac)?;
    Ok(Solution {
        z,
        residual: res,
        iterations: it,
        singular_values,
    })
}
