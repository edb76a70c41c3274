//! Planning hybrid cycles with a parametric virtual holonomic constraint φ(θ, P): unknowns are
//! the coefficients P and the boundary values (a, b, x, y) = (θ+, θ−, θ̇+, θ̇−) of one
//! continuous arc; the conditions are the lecture's
//!
//! - the reduced dynamics connects (a, x) to (b, y): I([a, b], [x, y], P) = 0,
//! - the end point lies on Γ− and the reset maps it onto the start (positions and velocities),
//! - for a passive system ("hunting for gaits"): the input that would keep the constraint
//!   invariant vanishes at collocation points.
//!
//! The equations are solved by Levenberg–Marquardt with a central-difference Jacobian
//! ([`solve`]). The lecture's toy system is planned with it ([`plan_toy_cycle`]); the compass
//! gait hunt is not here yet (see the project's issue notes: a parametric-constraint search
//! from a rough guess falls into the trivial solutions — zero step, zero speed — that satisfy
//! every planning equation).

use nalgebra::{DMatrix, DVector, Vector2};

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

fn max_abs(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m, x| m.max(x.abs()))
}

/// Solves r(z) = 0 (n_res ≥ len(z) equations; least squares if overdetermined).
pub fn solve(
    mut residual: impl FnMut(&[f64], &mut [f64]),
    n_res: usize,
    z0: &[f64],
    opts: &SolveOptions,
) -> Result<Solution, PlanError> {
    let n = z0.len();
    let mut z = z0.to_vec();
    let mut r = vec![0.0; n_res];
    residual(&z, &mut r);
    if r.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite("initial guess".into()));
    }
    let mut lambda = 1e-3;
    let mut jac = DMatrix::zeros(n_res, n);
    let (mut rp, mut rm, mut rt) = (vec![0.0; n_res], vec![0.0; n_res], vec![0.0; n_res]);
    let mut zt = z.clone();
    let jacobian = |z: &[f64],
                    jac: &mut DMatrix<f64>,
                    residual: &mut dyn FnMut(&[f64], &mut [f64]),
                    rp: &mut [f64],
                    rm: &mut [f64]| {
        let mut zz = z.to_vec();
        for j in 0..n {
            let h = opts.fd_step * z[j].abs().max(1.0);
            zz[j] = z[j] + h;
            residual(&zz, rp);
            zz[j] = z[j] - h;
            residual(&zz, rm);
            zz[j] = z[j];
            for i in 0..n_res {
                jac[(i, j)] = (rp[i] - rm[i]) / (2.0 * h);
            }
        }
    };
    let mut it = 0;
    while it < opts.max_iterations {
        let norm = max_abs(&r);
        if norm <= opts.tol {
            break;
        }
        it += 1;
        jacobian(&z, &mut jac, &mut residual, &mut rp, &mut rm);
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
    jacobian(&z, &mut jac, &mut residual, &mut rp, &mut rm);
    let singular_values = jac
        .clone()
        .svd(false, false)
        .singular_values
        .as_slice()
        .to_vec();
    if residual_norm > opts.tol.max(1e-10) {
        return Err(PlanError::Stalled {
            residual: residual_norm,
            iterations: it,
            z,
        });
    }
    Ok(Solution {
        z,
        residual: residual_norm,
        iterations: it,
        singular_values,
    })
}

// ---------------------------------------------------------------------------------------------
// The toy system.

/// A cycle of the toy system found by the planner.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ToyCycle {
    /// n in θ̇+ = 2πn + π/2.
    pub n: usize,
    /// θ̇+ found by the planner.
    pub theta_dot_plus: f64,
    /// θ̇− found by the planner.
    pub theta_dot_minus: f64,
    /// The analytic value 2πn + π/2.
    pub analytic: f64,
    /// max |r| of the planning equations.
    pub residual: f64,
    /// Smallest singular value of the planning Jacobian (≈ 0: the root is degenerate).
    pub smallest_singular_value: f64,
    /// Period, s (π: half an oscillation).
    pub period_s: f64,
    /// P′(v*) of the return map v ↦ v sin v (central differences of the simulated map).
    pub multiplier: f64,
    /// P″(v*) (central differences of the simulated map).
    pub second_derivative: f64,
    /// What the second order says.
    pub verdict: String,
}

/// Plans the toy cycle near θ̇+ = `guess` and analyses its stability.
pub fn plan_toy_cycle(n: usize, guess: f64) -> Result<ToyCycle, PlanError> {
    // z = [a, b, x, y]: θ at the start and end of the arc, θ̇ there.
    // I for θ̈ + θ = 0 (α = 1, β = 0, γ = θ): I = y² − x² + b² − a².
    let res = |z: &[f64], r: &mut [f64]| {
        let (a, b, x, y) = (z[0], z[1], z[2], z[3]);
        r[0] = y * y - x * x + b * b - a * a;
        r[1] = a; // start on Γ+ (θ = 0)
        r[2] = b; // end on Γ− (θ = 0)
        r[3] = x - y * y.sin(); // the reset maps the end onto the start
    };
    // The root is double in x (the multiplier is 1), so the residual is quadratic in the error
    // and the solver converges linearly: ask for a residual that pins x to ~1e-9.
    let opts = SolveOptions {
        tol: 1e-18,
        max_iterations: 400,
        ..Default::default()
    };
    let sol = match solve(res, 4, &[0.0, 0.0, guess, -guess], &opts) {
        Ok(s) => s,
        Err(PlanError::Stalled {
            residual,
            z,
            iterations,
        }) if residual < 1e-14 => Solution {
            z,
            residual,
            iterations,
            singular_values: vec![],
        },
        Err(e) => return Err(e),
    };
    let (x, y) = (sol.z[2], sol.z[3]);
    if y >= 0.0 {
        return Err(PlanError::Stalled {
            residual: f64::NAN,
            iterations: sol.iterations,
            z: sol.z,
        });
    }
    // Second route: derivatives of the simulated return map.
    let p = |v: f64| simulate_toy_return(v);
    let h = 1e-3;
    let (pm, p0, pp) = (p(x - h), p(x), p(x + h));
    let multiplier = (pp - pm) / (2.0 * h);
    let second_derivative = (pp - 2.0 * p0 + pm) / (h * h);
    let verdict = format!(
        "P'(v*) = {multiplier:.6}: the linearization is degenerate (multiplier 1). Second order: \
         P(v*+d) - (v*+d) = {:.4} d^2 < 0, so a faster start (d > 0) returns to the cycle like \
         d_k ~ 2/({:.4} k), a slower one (d < 0) drifts away: the cycle is semi-stable \
         (attracting from above only), not asymptotically stable.",
        0.5 * second_derivative,
        -second_derivative
    );
    Ok(ToyCycle {
        n,
        theta_dot_plus: x,
        theta_dot_minus: y,
        analytic: crate::models::toy::ToySystem::cycle_velocity(n),
        residual: sol.residual,
        smallest_singular_value: sol.singular_values.last().copied().unwrap_or(f64::NAN),
        period_s: std::f64::consts::PI,
        multiplier,
        second_derivative,
        verdict,
    })
}

/// One turn of the toy system from (0, v) to just after the next reset, by simulation.
pub fn simulate_toy_return(v: f64) -> f64 {
    use crate::dynamics::{HybridSim, SimOptions};
    use crate::models::toy::ToySystem;
    let sys = ToySystem;
    let Ok(mut sim) = HybridSim::new(&sys, 0.0, Vector2::new(0.0, v), SimOptions::with_tol(1e-13))
    else {
        return f64::NAN;
    };
    match sim.advance(10.0) {
        Ok(Some(ev)) => ev.post[1],
        _ => f64::NAN,
    }
}
