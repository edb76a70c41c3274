//! The exact early exit of a basin: once a start's returns come close enough to a stable fixed
//! point z* of the return map P, the rest of its way in — and so the return at which it first
//! comes within the convergence radius — follows from the linearization, with a bound on how
//! far the nonlinear map can be from it.
//!
//! In the real modal coordinates w = W⁻¹ (z − z*) of J = DP(z*) (the columns of W: the real
//! eigenvectors and the real and imaginary parts of the complex ones), J acts as the block
//! diagonal Λ of 2×2 rotation–scalings and reals, whose norm is the spectral radius ρ < 1. The
//! map in these coordinates is w ↦ Λ w + n(w) with |n(w)| ≤ c |w|² on the ball |w| ≤ R, c
//! measured at set-up by returns from points on that ball and inside it (and multiplied by a
//! safety factor). The prediction ŵⱼ = Λʲ w₀ then differs from the true wⱼ by at most eⱼ:
//!
//! e₀ = 0, eⱼ₊₁ = ρ eⱼ + c (|ŵⱼ| + eⱼ)² + ε (|ŵⱼ| + eⱼ) + η,
//!
//! with ε the slope error of J and η the integration's error of one return. A start exits
//! when the bound decides the count: |W ŵⱼ| − ‖W‖ eⱼ > tol for every j before some k and
//! |W ŵₖ| + ‖W‖ eₖ ≤ tol, all inside the ball. Where any return is too close to call, the start
//! is walked on as without the exit — the fates are the same either way, which a test checks on
//! a whole grid.

use nalgebra::{Complex, SMatrix, SVector};

use super::poincare::{ReturnOptions, Section, return_map};
use crate::dynamics::HybridSystem;

/// How much the measured quadratic constant is enlarged for the bound.
const SAFETY: f64 = 4.0;

/// The linearization of a stable fixed point with its error bound, for [`LinearTail::decide`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearTail<const M: usize> {
    /// The modal basis W (columns), section coordinates.
    w: SMatrix<f64, M, M>,
    /// W⁻¹.
    w_inv: SMatrix<f64, M, M>,
    /// ‖W‖₂.
    w_norm: f64,
    /// Λ = W⁻¹ J W, block diagonal.
    lambda: SMatrix<f64, M, M>,
    /// ‖Λ‖₂ = ρ(J).
    rho: f64,
    /// The ball's radius R in modal coordinates.
    radius: f64,
    /// The quadratic constant c (measured × safety).
    quadratic: f64,
    /// The slope error ε of J.
    slope_error: f64,
    /// One return's error η (modal coordinates).
    noise: f64,
}

/// Why no early exit could be set up (the basin then walks every start to its end).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TailError {
    /// The fixed point is not stable.
    #[error("the fixed point is not stable (spectral radius {0:.4})")]
    Unstable(f64),
    /// J has no well-conditioned real modal basis (repeated or defective eigenvalues).
    #[error("no well-conditioned modal basis of the return map's Jacobian ({0})")]
    Basis(String),
    /// A set-up return failed.
    #[error("a return from the ball around the fixed point failed: {0}")]
    Return(String),
}

impl<const M: usize> LinearTail<M> {
    /// Sets the exit up for the fixed point `z_star` of `sys`'s return map to `section`, with
    /// its Jacobian `jacobian` (ε: how far it may be from the true one, relative), the ball
    /// |w| ≤ `radius` and a return's error `noise` (absolute, section coordinates). The
    /// quadratic constant comes from 4M² returns from points on the ball and at a third of its
    /// radius.
    #[allow(clippy::too_many_arguments)]
    pub fn measure<H, S, const N: usize>(
        sys: &H,
        section: &S,
        z_star: &SVector<f64, M>,
        jacobian: &SMatrix<f64, M, M>,
        slope_error: f64,
        radius: f64,
        noise: f64,
        opts: &ReturnOptions,
    ) -> Result<Self, TailError>
    where
        H: HybridSystem<N> + ?Sized,
        S: Section<N, M> + ?Sized,
    {
        let (w, lambda) = modal_basis(jacobian)?;
        let w_inv = w
            .try_inverse()
            .ok_or_else(|| TailError::Basis("singular".into()))?;
        let rho = spectral_norm(&lambda);
        if rho.is_nan() || rho >= 1.0 {
            return Err(TailError::Unstable(rho));
        }
        let w_norm = spectral_norm(&w);
        let mut tail = Self {
            w,
            w_inv,
            w_norm,
            lambda,
            rho,
            radius,
            quadratic: 0.0,
            slope_error,
            noise: noise * spectral_norm(&w_inv),
        };
        // Directions ±e_i and (±e_i ± e_j)/√2 in modal coordinates, at two radii.
        let mut dirs: Vec<SVector<f64, M>> = Vec::new();
        for i in 0..M {
            for s in [1.0, -1.0] {
                let mut e = SVector::<f64, M>::zeros();
                e[i] = s;
                dirs.push(e);
                for j in i + 1..M {
                    for t in [1.0, -1.0] {
                        let mut u = SVector::<f64, M>::zeros();
                        u[i] = s;
                        u[j] = t;
                        dirs.push(u / 2f64.sqrt());
                    }
                }
            }
        }
        let mut c = 0.0f64;
        for r in [radius, radius / 3.0] {
            for u in &dirs {
                let w0 = u * r;
                let z0 = z_star + tail.w * w0;
                let next = return_map(sys, section, &z0, opts)
                    .map_err(|e| TailError::Return(e.to_string()))?;
                let miss = (tail.w_inv * (next.z - z_star) - tail.lambda * w0).norm();
                // Whatever the slope error and the noise explain is not counted twice.
                let explained = slope_error * r + tail.noise;
                c = c.max((miss - explained).max(0.0) / (r * r));
            }
        }
        tail.quadratic = SAFETY * c;
        Ok(tail)
    }

    /// The spectral radius of J.
    pub fn spectral_radius(&self) -> f64 {
        self.rho
    }

    /// The quadratic constant the bound uses (modal coordinates).
    pub fn quadratic_constant(&self) -> f64 {
        self.quadratic
    }

    /// The number of further returns after which a start now at `z_star + d` (with |d| > tol)
    /// is first within `tol` of z*, when the bound decides it within `returns_left`; `None`
    /// when it does not (outside the ball, too close to call, or beyond the budget).
    pub fn decide(&self, d: &SVector<f64, M>, tol: f64, returns_left: usize) -> Option<usize> {
        let mut w = self.w_inv * d;
        let mut e = 0.0f64;
        if w.norm() > self.radius {
            return None;
        }
        for j in 1..=returns_left {
            let size = w.norm();
            e = self.rho * e
                + self.quadratic * (size + e) * (size + e)
                + self.slope_error * (size + e)
                + self.noise;
            w = self.lambda * w;
            if w.norm() + e > self.radius {
                return None;
            }
            let dist = (self.w * w).norm();
            let err = self.w_norm * e;
            if dist + err <= tol {
                return Some(j);
            }
            if dist - err <= tol {
                return None;
            }
        }
        None
    }
}

/// ‖m‖₂ (the largest singular value).
fn spectral_norm<const M: usize>(m: &SMatrix<f64, M, M>) -> f64 {
    nalgebra::DMatrix::from_column_slice(M, M, m.as_slice())
        .singular_values()
        .max()
}

/// The real modal basis W of `j` and Λ = W⁻¹ J W with its off-block entries (checked to be
/// rounding) set to zero.
fn modal_basis<const M: usize>(
    j: &SMatrix<f64, M, M>,
) -> Result<(SMatrix<f64, M, M>, SMatrix<f64, M, M>), TailError> {
    let jd = nalgebra::DMatrix::from_column_slice(M, M, j.as_slice());
    let mut values: Vec<Complex<f64>> = jd.complex_eigenvalues().iter().copied().collect();
    values.sort_by(|a, b| b.norm().total_cmp(&a.norm()).then(b.im.total_cmp(&a.im)));
    let scale = j.norm().max(1e-300);
    let mut w = SMatrix::<f64, M, M>::zeros();
    let mut blocks = Vec::new();
    let mut col = 0;
    let mut i = 0;
    while i < M {
        let lam = values[i];
        if lam.im.abs() <= 1e-12 * scale {
            // A real eigenvalue: rotate the vector real.
            let v = eigenvector(j, Complex::new(lam.re, 0.0))?;
            let k = (0..M)
                .max_by(|&a, &b| v[a].norm().total_cmp(&v[b].norm()))
                .unwrap_or(0);
            let phase = v[k].conj() / v[k].norm();
            let real = (v * phase).map(|c| c.re);
            w.set_column(col, &(real / real.norm()));
            blocks.push((col, 1));
            col += 1;
            i += 1;
        } else {
            // A conjugate pair (the one with Im > 0 first): Re v, Im v.
            if i + 1 >= M {
                return Err(TailError::Basis("unpaired complex eigenvalue".into()));
            }
            let lam = if lam.im > 0.0 { lam } else { lam.conj() };
            let v = eigenvector(j, lam)?;
            let re = v.map(|c| c.re);
            let im = v.map(|c| c.im);
            let n = re.norm().max(im.norm());
            w.set_column(col, &(re / n));
            w.set_column(col + 1, &(im / n));
            blocks.push((col, 2));
            col += 2;
            i += 2;
        }
    }
    let w_inv = w
        .try_inverse()
        .ok_or_else(|| TailError::Basis("the eigenvectors are dependent".into()))?;
    let cond = spectral_norm(&w) * spectral_norm(&w_inv);
    if cond.is_nan() || cond >= 1e6 {
        return Err(TailError::Basis(format!("condition number {cond:.1e}")));
    }
    let mut lambda = w_inv * j * w;
    let mut off = 0.0f64;
    for r in 0..M {
        for c in 0..M {
            let same = blocks
                .iter()
                .any(|&(s, n)| (s..s + n).contains(&r) && (s..s + n).contains(&c));
            if !same {
                off = off.max(lambda[(r, c)].abs());
                lambda[(r, c)] = 0.0;
            }
        }
    }
    if off > 1e-9 * scale {
        return Err(TailError::Basis(format!(
            "W⁻¹ J W is {off:.1e} off block diagonal"
        )));
    }
    Ok((w, lambda))
}

/// An eigenvector of `j` for the eigenvalue `lam` by two steps of inverse iteration.
fn eigenvector<const M: usize>(
    j: &SMatrix<f64, M, M>,
    lam: Complex<f64>,
) -> Result<SVector<Complex<f64>, M>, TailError> {
    let shift = lam + Complex::new(1e-10 * (1.0 + lam.norm()), 0.0);
    let a = nalgebra::DMatrix::<Complex<f64>>::from_fn(M, M, |r, c| {
        Complex::new(j[(r, c)], 0.0)
            - if r == c {
                shift
            } else {
                Complex::new(0.0, 0.0)
            }
    });
    let lu = a.lu();
    let mut v = nalgebra::DVector::<Complex<f64>>::from_fn(M, |i, _| {
        Complex::new(1.0 + 0.37 * i as f64, 0.1)
    });
    for _ in 0..3 {
        v = lu
            .solve(&v)
            .ok_or_else(|| TailError::Basis("inverse iteration failed".into()))?;
        let n = v.norm();
        if !(n.is_finite() && n > 0.0) {
            return Err(TailError::Basis("inverse iteration failed".into()));
        }
        v /= Complex::new(n, 0.0);
    }
    let v = SVector::<Complex<f64>, M>::from_fn(|i, _| v[i]);
    Ok(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_modal_basis_block_diagonalizes_a_matrix_with_a_complex_pair() {
        // Eigenvalues 0.5 ± 0.3i and 0.1 in a skewed basis.
        let block = SMatrix::<f64, 3, 3>::new(0.5, 0.3, 0.0, -0.3, 0.5, 0.0, 0.0, 0.0, 0.1);
        let t = SMatrix::<f64, 3, 3>::new(1.0, 0.4, 0.2, 0.0, 1.0, -0.5, 0.3, 0.0, 1.0);
        let j = t * block * t.try_inverse().unwrap();
        let (w, lambda) = modal_basis(&j).unwrap();
        assert!((w * lambda * w.try_inverse().unwrap() - j).norm() < 1e-12);
        assert!((spectral_norm(&lambda) - 0.5f64.hypot(0.3)).abs() < 1e-12);
        assert_eq!(lambda[(0, 2)], 0.0);
        assert_eq!(lambda[(2, 1)], 0.0);
    }
}
