//! Orbital stabilization by the hybrid transverse LQR: the periodic solution of the hybrid
//! Riccati equation along a cycle with one jump,
//!
//! −Ṗ = AᵀP + PA − P B R⁻¹ Bᵀ P + Q on the arc, P(Te−) = Lᵀ P(0+) L + Q_jump at the jump,
//!
//! its gains K(τ) = R⁻¹ B(τ)ᵀ P(τ), and the closed-loop linear monodromy. Written for any
//! transverse dimension N and input count M (const generics), so the compass (N = 3, M = 1) and
//! the devil stick (N = 5, M = 2) share it.
//!
//! The periodic solution is found by iterating the Riccati map over whole periods (backward
//! RK4 over the arc on the sample grid, then the jump), which converges when (A, B, L) is
//! stabilizable; divergence is reported as not stabilizable.

use nalgebra::{Complex, SMatrix};

/// The data of the problem on a uniform grid τ_k = k·h, k = 0..=2n (an odd number of samples:
/// RK4 with step 2h uses the exact midpoints).
#[derive(Clone, Debug)]
pub struct HybridLqrProblem<const N: usize, const M: usize> {
    /// Grid, s (uniform, odd length ≥ 3).
    pub tau_s: Vec<f64>,
    /// A(τ_k).
    pub a: Vec<SMatrix<f64, N, N>>,
    /// B(τ_k).
    pub b: Vec<SMatrix<f64, N, M>>,
    /// Jump x⊥(0+) = L x⊥(Te−).
    pub jump: SMatrix<f64, N, N>,
    /// State weight on the arc.
    pub q: SMatrix<f64, N, N>,
    /// Input weight.
    pub r: SMatrix<f64, M, M>,
    /// Weight added at the jump.
    pub q_jump: SMatrix<f64, N, N>,
}

/// Why the Riccati iteration failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// The grid is not uniform with an odd number of points, or R is not positive definite.
    #[error("invalid LQR problem: {0}")]
    Invalid(String),
    /// P grew without bound: the pair is not stabilizable (or Q, R are badly scaled).
    #[error(
        "the hybrid Riccati iteration diverged (|P| = {norm:.3e} after {periods} periods): the cycle is not stabilizable with this input, or the weights make the Riccati equation too stiff for the sample grid (try a larger R)"
    )]
    NotStabilizable {
        /// |P| reached.
        norm: f64,
        /// Periods iterated.
        periods: usize,
    },
    /// No convergence in the allowed periods.
    #[error(
        "the hybrid Riccati iteration did not converge in {periods} periods (relative change {change:.3e})"
    )]
    NoConvergence {
        /// Periods iterated.
        periods: usize,
        /// Last relative change of P(Te−).
        change: f64,
    },
}

/// The periodic solution and what follows from it.
#[derive(Clone, Debug)]
pub struct PeriodicRiccati<const N: usize, const M: usize> {
    /// P(τ_k).
    pub p: Vec<SMatrix<f64, N, N>>,
    /// K(τ_k) = R⁻¹ Bᵀ P.
    pub k: Vec<SMatrix<f64, M, N>>,
    /// Periods iterated.
    pub periods: usize,
    /// |P(Te−) − (Lᵀ P(0+) L + Q_jump)| / |P(Te−)| at the end.
    pub periodicity_residual: f64,
    /// Closed-loop linear monodromy L Φ_cl(Te) (on x⊥ just after the jump).
    pub closed_loop_monodromy: SMatrix<f64, N, N>,
    /// Its eigenvalues (by decreasing modulus).
    pub closed_loop_multipliers: Vec<Complex<f64>>,
    /// Open-loop monodromy L Φ(Te).
    pub open_loop_monodromy: SMatrix<f64, N, N>,
    /// Its eigenvalues.
    pub open_loop_multipliers: Vec<Complex<f64>>,
}

impl<const N: usize, const M: usize> PeriodicRiccati<N, M> {
    /// Largest closed-loop multiplier modulus.
    pub fn closed_loop_radius(&self) -> f64 {
        self.closed_loop_multipliers
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
    }
}

/// Geometric-mean contraction per period of a sequence of distances to a cycle, over the
/// prefix still above the integration noise (1e-8); `None` with fewer than 3 such values.
pub fn geometric_contraction(distances: impl Iterator<Item = f64>) -> Option<f64> {
    let d: Vec<f64> = distances.take_while(|d| *d > 1e-8).collect();
    if d.len() < 3 {
        return None;
    }
    Some((d[d.len() - 1] / d[0]).powf(1.0 / (d.len() - 1) as f64))
}

fn eig<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<Complex<f64>> {
    let d = nalgebra::DMatrix::from_column_slice(N, N, m.as_slice());
    let mut v: Vec<Complex<f64>> = d.complex_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    v
}

/// Solves the periodic hybrid Riccati equation.
pub fn solve_periodic_riccati<const N: usize, const M: usize>(
    prob: &HybridLqrProblem<N, M>,
    tol: f64,
    max_periods: usize,
) -> Result<PeriodicRiccati<N, M>, LqrError> {
    let n = prob.tau_s.len();
    if n < 3 || n.is_multiple_of(2) || prob.a.len() != n || prob.b.len() != n {
        return Err(LqrError::Invalid(format!(
            "need an odd number ≥ 3 of samples of A and B, got {n} (A {}, B {})",
            prob.a.len(),
            prob.b.len()
        )));
    }
    let h = prob.tau_s[1] - prob.tau_s[0];
    if h.is_nan()
        || h <= 0.0
        || prob
            .tau_s
            .windows(2)
            .any(|w| ((w[1] - w[0]) - h).abs() > 1e-9 * h.abs().max(1.0))
    {
        return Err(LqrError::Invalid(
            "the τ grid must be uniform and increasing".into(),
        ));
    }
    let rinv = prob
        .r
        .cholesky()
        .ok_or_else(|| LqrError::Invalid("R must be symmetric positive definite".into()))?
        .inverse();
    // dP/dτ = −(AᵀP + PA − P B R⁻¹ Bᵀ P + Q)
    let rhs = |k: usize, p: &SMatrix<f64, N, N>| -> SMatrix<f64, N, N> {
        let (a, b) = (&prob.a[k], &prob.b[k]);
        -(a.transpose() * p + p * a - p * b * rinv * b.transpose() * p + prob.q)
    };
    let mut p = vec![SMatrix::<f64, N, N>::zeros(); n];
    let mut p_end = prob.q;
    let mut periods = 0;
    let mut change = f64::INFINITY;
    while periods < max_periods {
        periods += 1;
        p[n - 1] = p_end;
        let mut k = n - 1;
        while k >= 2 {
            // Backward RK4 from τ_k to τ_{k−2}, step −2h, midpoint τ_{k−1}.
            let hh = -2.0 * h;
            let y = p[k];
            let k1 = rhs(k, &y);
            let k2 = rhs(k - 1, &(y + k1 * (0.5 * hh)));
            let k3 = rhs(k - 1, &(y + k2 * (0.5 * hh)));
            let k4 = rhs(k - 2, &(y + k3 * hh));
            let next = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hh / 6.0);
            let sym = (next + next.transpose()) * 0.5;
            // Intermediate point for the gains: average of the RK stages' midpoint estimate.
            p[k - 1] = (y + sym) * 0.5 + (k1 - k4) * (hh / 8.0);
            p[k - 2] = sym;
            k -= 2;
        }
        let new_end = prob.jump.transpose() * p[0] * prob.jump + prob.q_jump;
        let norm = new_end.norm();
        if !norm.is_finite() || norm > 1e12 {
            return Err(LqrError::NotStabilizable { norm, periods });
        }
        change = (new_end - p_end).norm() / norm.max(1e-300);
        p_end = new_end;
        if change <= tol {
            break;
        }
    }
    if change > tol {
        return Err(LqrError::NoConvergence { periods, change });
    }
    // One more backward sweep with the converged end value so that P is consistent.
    p[n - 1] = p_end;
    let gains: Vec<SMatrix<f64, M, N>> = (0..n)
        .map(|k| rinv * prob.b[k].transpose() * p[k])
        .collect();
    // Closed- and open-loop monodromies by forward RK4 on the same grid.
    let forward = |closed: bool| -> SMatrix<f64, N, N> {
        let f = |k: usize, phi: &SMatrix<f64, N, N>| -> SMatrix<f64, N, N> {
            let a = if closed {
                prob.a[k] - prob.b[k] * gains[k]
            } else {
                prob.a[k]
            };
            a * phi
        };
        let mut phi = SMatrix::<f64, N, N>::identity();
        let mut k = 0;
        while k + 2 < n {
            let hh = 2.0 * h;
            let k1 = f(k, &phi);
            let k2 = f(k + 1, &(phi + k1 * (0.5 * hh)));
            let k3 = f(k + 1, &(phi + k2 * (0.5 * hh)));
            let k4 = f(k + 2, &(phi + k3 * hh));
            phi += (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hh / 6.0);
            k += 2;
        }
        prob.jump * phi
    };
    let closed = forward(true);
    let open = forward(false);
    let residual = (p[n - 1] - (prob.jump.transpose() * p[0] * prob.jump + prob.q_jump)).norm()
        / p[n - 1].norm().max(1e-300);
    Ok(PeriodicRiccati {
        closed_loop_multipliers: eig(&closed),
        open_loop_multipliers: eig(&open),
        p,
        k: gains,
        periods,
        periodicity_residual: residual,
        closed_loop_monodromy: closed,
        open_loop_monodromy: open,
    })
}
