//! The exact early exit of a basin: once a start's returns come close enough to a stable fixed
//! point z* of the return map P, the rest of its way in — and so the return at which it first
//! comes within the convergence radius — follows from P's second-order Taylor model at z*, with
//! a bound on how far the true map can be from it.
//!
//! In the real modal coordinates w = W⁻¹ (z − z*) of J = DP(z*) (the columns of W: the real
//! eigenvectors and the real and imaginary parts of the complex ones), J acts as the block
//! diagonal Λ of 2×2 rotation–scalings and reals, whose norm is the spectral radius ρ < 1. The
//! map in these coordinates is w ↦ Λ w + Q(w) + r(w): Q the second-order terms (Hessians by
//! second differences of returns at half the ball's radius), |r(w)| ≤ c |w|³ on the ball
//! |w| ≤ R with c measured by returns from points on the ball and at half its radius (times a
//! safety factor). The prediction ŵⱼ₊₁ = Λ ŵⱼ + Q(ŵⱼ) differs from the true wⱼ by at most eⱼ:
//!
//! e₀ = 0, eⱼ₊₁ = ρ eⱼ + q (2 |ŵⱼ| eⱼ + eⱼ²) + c sⱼ³ + ε_H sⱼ² + ε sⱼ + η, sⱼ = |ŵⱼ| + eⱼ,
//!
//! with q the bound of Q's bilinear form, ε_H the Hessians' error, ε the slope error of J and
//! η the error of one return (each set-up return is taken again at a thousandth of the
//! tolerances; η is the worst difference times the safety factor, or the floor given). A start
//! exits when the bound decides the count: |W ŵⱼ| − ‖W‖ eⱼ > tol for every j before some k and
//! |W ŵₖ| + ‖W‖ eₖ ≤ tol, all inside the ball. Where any return is too close to call, the start
//! is walked on as without the exit — the fates are the same either way, which a test checks on
//! a whole grid.

use nalgebra::{Complex, SMatrix, SVector};

use super::poincare::{ReturnOptions, Section, return_map};
use crate::dynamics::HybridSystem;

/// How much the measured cubic constant is enlarged for the bound.
const SAFETY: f64 = 4.0;

/// The second-order model of a stable fixed point's return map with its error bound, for
/// [`TaylorTail::decide`].
#[derive(Clone, Debug, PartialEq)]
pub struct TaylorTail<const M: usize> {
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
    /// The second-order terms: Q(w)ᵢ = ½ wᵀ Hᵢ w.
    hessians: [SMatrix<f64, M, M>; M],
    /// |Q(u) − Q(v)|-type bound: |B(u, v)| ≤ q |u| |v| for the bilinear form of Q.
    q_bound: f64,
    /// How far the measured Hᵢ may be off (the returns' noise over the difference step²).
    hessian_error: f64,
    /// The cubic constant c (measured × safety): |P − Λw − Q(w)| ≤ c |w|³ on the ball.
    cubic: f64,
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

impl<const M: usize> TaylorTail<M> {
    /// Sets the exit up for the fixed point `z_star` of `sys`'s return map to `section`, with
    /// its Jacobian `jacobian` (ε: how far it may be from the true one, relative), the ball
    /// |w| ≤ `radius` and the least error of a return assumed, `noise` (absolute, section
    /// coordinates). Costs M² + M + 1 returns for the Hessians and 4M² for the cubic constant,
    /// each twice (the second at a thousandth of the tolerances).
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
        let (w, w_inv, lambda) = modal_basis(jacobian)?;
        let rho = spectral_norm(&lambda);
        if rho.is_nan() || rho >= 1.0 {
            return Err(TailError::Unstable(rho));
        }
        let w_norm = spectral_norm(&w);
        // Every set-up return is also taken at a thousandth of the tolerances: the worst
        // difference (times the safety factor) is the noise η of a return in the ball.
        let mut tight = *opts;
        tight.sim.integrator.rtol /= 1000.0;
        tight.sim.integrator.atol /= 1000.0;
        let worst = std::cell::Cell::new(0.0f64);
        let ret = |w0: &SVector<f64, M>| -> Result<SVector<f64, M>, TailError> {
            let z0 = z_star + w * w0;
            let fail = |e: super::poincare::ReturnError| TailError::Return(e.to_string());
            let next = return_map(sys, section, &z0, opts).map_err(fail)?;
            let exact = return_map(sys, section, &z0, &tight).map_err(fail)?;
            worst.set(worst.get().max((next.z - exact.z).norm()));
            Ok(w_inv * (next.z - z_star))
        };
        // Second differences at half the radius: S(u) = [w(P(hu)) + w(P(−hu)) − 2 w(P(0))]/(2h²)
        // ≈ Q(u); Hᵢ from S(e_a) and S(e_a + e_b).
        let h = radius / 2.0;
        let p0 = ret(&SVector::zeros())?;
        let second = |u: &SVector<f64, M>| -> Result<SVector<f64, M>, TailError> {
            Ok((ret(&(u * h))? + ret(&(u * -h))? - p0 * 2.0) / (2.0 * h * h))
        };
        let unit = |a: usize| {
            let mut e = SVector::<f64, M>::zeros();
            e[a] = 1.0;
            e
        };
        let diag: Vec<SVector<f64, M>> =
            (0..M).map(|a| second(&unit(a))).collect::<Result<_, _>>()?;
        let mut hessians = [SMatrix::<f64, M, M>::zeros(); M];
        for a in 0..M {
            for i in 0..M {
                hessians[i][(a, a)] = 2.0 * diag[a][i];
            }
            for b in a + 1..M {
                let both = second(&(unit(a) + unit(b)))?;
                for i in 0..M {
                    let hab = both[i] - diag[a][i] - diag[b][i];
                    hessians[i][(a, b)] = hab;
                    hessians[i][(b, a)] = hab;
                }
            }
        }
        let q_bound = 0.5
            * hessians
                .iter()
                .map(|hm| spectral_norm(hm).powi(2))
                .sum::<f64>()
                .sqrt();
        let noise_w = spectral_norm(&w_inv) * noise.max(SAFETY * worst.get());
        // Each entry is off by up to three second differences' noise.
        let hessian_error = 3.0 * M as f64 * noise_w / (h * h);
        let mut tail = Self {
            w,
            w_inv,
            w_norm,
            lambda,
            rho,
            radius,
            hessians,
            q_bound,
            hessian_error,
            cubic: 0.0,
            slope_error,
            noise: noise_w,
        };
        // The cubic constant: directions ±e_i and (±e_i ± e_j)/√2 in modal coordinates, on the
        // ball and at half its radius.
        let mut dirs: Vec<SVector<f64, M>> = Vec::new();
        for i in 0..M {
            for s in [1.0, -1.0] {
                dirs.push(unit(i) * s);
                for j in i + 1..M {
                    for t in [1.0, -1.0] {
                        dirs.push((unit(i) * s + unit(j) * t) / 2f64.sqrt());
                    }
                }
            }
        }
        let mut c = 0.0f64;
        for r in [radius, radius / 2.0] {
            for u in &dirs {
                let w0 = u * r;
                let miss = (ret(&w0)? - tail.lambda * w0 - tail.second_order(&w0)).norm();
                // Whatever the slope error, the Hessians' error and the noise explain is not
                // counted twice.
                let explained = slope_error * r + hessian_error * r * r + noise_w;
                c = c.max((miss - explained).max(0.0) / (r * r * r));
            }
        }
        tail.cubic = SAFETY * c;
        // The cubic constant's returns may have shown more noise than the second differences'.
        tail.noise = tail.noise.max(spectral_norm(&w_inv) * SAFETY * worst.get());
        Ok(tail)
    }

    /// Q(w): the return map's second-order terms in modal coordinates.
    fn second_order(&self, w: &SVector<f64, M>) -> SVector<f64, M> {
        SVector::<f64, M>::from_fn(|i, _| 0.5 * w.dot(&(self.hessians[i] * w)))
    }

    /// The spectral radius of J.
    pub fn spectral_radius(&self) -> f64 {
        self.rho
    }

    /// The cubic constant the bound uses (modal coordinates).
    pub fn cubic_constant(&self) -> f64 {
        self.cubic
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
            let reach = size + e;
            e = self.rho * e
                + self.q_bound * (2.0 * size * e + e * e)
                + self.cubic * reach * reach * reach
                + self.hessian_error * reach * reach
                + self.slope_error * reach
                + self.noise;
            w = self.lambda * w + self.second_order(&w);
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

/// W, W⁻¹ and Λ of [`modal_basis`].
type Modal<const M: usize> = (SMatrix<f64, M, M>, SMatrix<f64, M, M>, SMatrix<f64, M, M>);

/// The real modal basis W of `j`, W⁻¹, and Λ = W⁻¹ J W with its off-block entries (checked to
/// be rounding) set to zero.
fn modal_basis<const M: usize>(j: &SMatrix<f64, M, M>) -> Result<Modal<M>, TailError> {
    // By decreasing modulus: a conjugate pair's two values are neighbours.
    let values = super::poincare::multipliers(j);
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
    Ok((w, w_inv, lambda))
}

/// An eigenvector of `j` for the eigenvalue `lam` by three steps of inverse iteration.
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
        let (w, w_inv, lambda) = modal_basis(&j).unwrap();
        assert!((w * lambda * w_inv - j).norm() < 1e-12);
        assert!((spectral_norm(&lambda) - 0.5f64.hypot(0.3)).abs() < 1e-12);
        assert_eq!(lambda[(0, 2)], 0.0);
        assert_eq!(lambda[(2, 1)], 0.0);
    }
}
