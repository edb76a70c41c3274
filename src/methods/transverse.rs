//! The hybrid transverse linearization, generic over the state dimension N, the number K of
//! transverse coordinates (N − 1 for a cycle) and the number M of inputs.
//!
//! A system supplies its transverse coordinates x⊥ = h(x) — zero on the cycle — as a
//! [`TransverseCoordinates`]: the nominal field f, its Jacobians ∂f/∂x and ∂f/∂u, and
//! Dh with its rate d/dt Dh along f (by hand, or from h written over hyper-dual numbers with
//! [`hyper_dual_jacobians`]). This module supplies the rest, the same for every system:
//!
//! - the linearized transverse dynamics d/dτ x⊥ = A(τ) x⊥ + B(τ) u with
//!   A = (d/dt Dh + Dh ∂f/∂x) Dh⁺ and B = Dh ∂f/∂u ([`a_b`]); on the cycle h = 0 and
//!   Dh f = 0, so any right inverse Dh⁺ gives the same A ([`right_inverse`] takes
//!   Dhᵀ(Dh Dhᵀ)⁻¹);
//! - the jump L = Dh(x*⁺) DΔ(x*⁻) (I − f⁻nᵀ/(nᵀf⁻)) Dh(x*⁻)⁺ that maps x⊥(T−) to x⊥(0+)
//!   at a reset Δ on the guard with normal n ([`jump`]): the projection along the field is
//!   the saltation matrix's, so that a transverse offset that changes the impact time is
//!   carried correctly.
//!
//! With the arc's transition Φ⊥(T) (integrating d/dτ Z = A(τ) Z), the monodromy L Φ⊥(T) has
//! the Poincaré multipliers as eigenvalues; [`crate::methods::lqr`] designs the transverse
//! LQR on the same A, B and L. The compass (K = 3, M = 1) and the devil stick (K = 5, M = 2)
//! use this one derivation.

use nalgebra::{SMatrix, SVector};
use num_dual::HyperDual64;

/// Transverse coordinates x⊥ = h(x) ∈ ℝᴷ of a cycle of an N-state system with M inputs.
pub trait TransverseCoordinates<const N: usize, const K: usize, const M: usize> {
    /// The nominal field f(x) (the inputs at their nominal value) whose cycle h vanishes on.
    fn field(&self, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// ∂f/∂x and ∂f/∂u at x.
    fn field_jacobians(&self, x: &SVector<f64, N>) -> (SMatrix<f64, N, N>, SMatrix<f64, N, M>);
    /// Dh(x) and d/dt Dh(x(t)) along the field `f` at x.
    fn jacobians(
        &self,
        x: &SVector<f64, N>,
        f: &SVector<f64, N>,
    ) -> (SMatrix<f64, K, N>, SMatrix<f64, K, N>);
}

/// Dhᵀ (Dh Dhᵀ)⁻¹ (zero if Dh is rank-deficient: the coordinates are then not transverse,
/// which the caller's checks on Dh f and the multipliers show).
#[inline]
pub fn right_inverse<const K: usize, const N: usize>(
    dh: &SMatrix<f64, K, N>,
) -> SMatrix<f64, N, K> {
    let g = dh * dh.transpose();
    dh.transpose() * g.try_inverse().unwrap_or_else(SMatrix::<f64, K, K>::zeros)
}

/// A(x) = (d/dt Dh + Dh ∂f/∂x) Dh⁺ and B(x) = Dh ∂f/∂u at a point x of the cycle.
#[inline]
pub fn a_b<const N: usize, const K: usize, const M: usize>(
    coords: &impl TransverseCoordinates<N, K, M>,
    x: &SVector<f64, N>,
) -> (SMatrix<f64, K, K>, SMatrix<f64, K, M>) {
    let p = a_b_parts(coords, x);
    (p.a, p.b)
}

/// A, B at a point and what they were made of: the nominal field f and Dh there (a caller
/// that also needs them — the residual Dh f, say — need not evaluate them again).
pub struct AbParts<const N: usize, const K: usize, const M: usize> {
    /// A(x).
    pub a: SMatrix<f64, K, K>,
    /// B(x).
    pub b: SMatrix<f64, K, M>,
    /// The nominal field f(x).
    pub f: SVector<f64, N>,
    /// Dh(x).
    pub dh: SMatrix<f64, K, N>,
}

/// [`a_b`] with its parts.
#[inline]
pub fn a_b_parts<const N: usize, const K: usize, const M: usize>(
    coords: &impl TransverseCoordinates<N, K, M>,
    x: &SVector<f64, N>,
) -> AbParts<N, K, M> {
    let f = coords.field(x);
    let (df, dfu) = coords.field_jacobians(x);
    let (dh, dh_rate) = coords.jacobians(x, &f);
    AbParts {
        a: (dh_rate + dh * df) * right_inverse(&dh),
        b: dh * dfu,
        f,
        dh,
    }
}

/// The jump L: x⊥(T−) ↦ x⊥(0+) at the reset from `pre` (on the guard, normal
/// `guard_normal`) to `post`, with the reset's Jacobian `reset_jacobian` at `pre`.
pub fn jump<const N: usize, const K: usize, const M: usize>(
    coords: &impl TransverseCoordinates<N, K, M>,
    pre: &SVector<f64, N>,
    post: &SVector<f64, N>,
    reset_jacobian: &SMatrix<f64, N, N>,
    guard_normal: &SVector<f64, N>,
) -> SMatrix<f64, K, K> {
    let f_minus = coords.field(pre);
    let proj = SMatrix::<f64, N, N>::identity()
        - f_minus * guard_normal.transpose() / guard_normal.dot(&f_minus);
    let (dh_pre, _) = coords.jacobians(pre, &f_minus);
    let (dh_post, _) = coords.jacobians(post, &coords.field(post));
    dh_post * reset_jacobian * proj * right_inverse(&dh_pre)
}

/// Dh(x) and d/dt Dh(x(t)) along `f` of an h written over hyper-dual numbers: one pass per
/// state component, with ε₁ = e_j and ε₂ = f, so that ε₁ gives column j of Dh and ε₁ε₂ the
/// same column of the rate (exact to round-off).
#[inline]
pub fn hyper_dual_jacobians<const N: usize, const K: usize>(
    h: impl Fn(&[HyperDual64; N]) -> [HyperDual64; K],
    x: &SVector<f64, N>,
    f: &SVector<f64, N>,
) -> (SMatrix<f64, K, N>, SMatrix<f64, K, N>) {
    let mut dh = SMatrix::<f64, K, N>::zeros();
    let mut dh_rate = SMatrix::<f64, K, N>::zeros();
    for j in 0..N {
        let xs: [HyperDual64; N] = core::array::from_fn(|i| {
            HyperDual64::new(x[i], if i == j { 1.0 } else { 0.0 }, f[i], 0.0)
        });
        let out = h(&xs);
        for (i, o) in out.iter().enumerate() {
            dh[(i, j)] = o.eps1;
            dh_rate[(i, j)] = o.eps1eps2;
        }
    }
    (dh, dh_rate)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Matrix2x1, Vector2};

    /// The harmonic oscillator's unit circle with x⊥ = |x|² − 1 (K = 1) and a force on the
    /// velocity: A and B in closed form. On the circle f = (x2, −x1), Dh = 2xᵀ,
    /// d/dt Dh = 2fᵀ, so A = (2fᵀ + 2xᵀ J) x / (4|x|²) = 0 (the circle is neutral: every
    /// radius is a cycle), and B = 2 x2.
    struct Circle;

    impl TransverseCoordinates<2, 1, 1> for Circle {
        fn field(&self, x: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(x[1], -x[0])
        }
        fn field_jacobians(&self, _x: &Vector2<f64>) -> (Matrix2<f64>, Matrix2x1<f64>) {
            (Matrix2::new(0.0, 1.0, -1.0, 0.0), Matrix2x1::new(0.0, 1.0))
        }
        fn jacobians(
            &self,
            x: &Vector2<f64>,
            f: &Vector2<f64>,
        ) -> (SMatrix<f64, 1, 2>, SMatrix<f64, 1, 2>) {
            hyper_dual_jacobians(
                |z: &[HyperDual64; 2]| [z[0] * z[0] + z[1] * z[1] - 1.0],
                x,
                f,
            )
        }
    }

    #[test]
    fn the_circle_of_the_oscillator_is_neutral_and_the_force_enters_with_2_x2() {
        for t in [0.0f64, 0.7, 2.0, 4.5] {
            let x = Vector2::new(t.cos(), -t.sin());
            let (a, b) = a_b(&Circle, &x);
            assert!(a[(0, 0)].abs() < 1e-15, "A = {a}");
            assert!((b[(0, 0)] - 2.0 * x[1]).abs() < 1e-15, "B = {b}");
            let (dh, rate) = Circle.jacobians(&x, &Circle.field(&x));
            assert!((dh - 2.0 * x.transpose()).norm() < 1e-15);
            assert!((rate - 2.0 * Circle.field(&x).transpose()).norm() < 1e-15);
        }
    }

    /// A reset that scales the velocity by e on the guard x1 = 0: the jump of |x|² − 1 from
    /// the circle's bottom point maps a radial offset by e² (the energy's restitution), with
    /// no contribution along the field (the projection removes it).
    #[test]
    fn a_velocity_restitution_scales_the_radial_offset_by_its_square() {
        let e = 0.8;
        let pre = Vector2::new(0.0, -1.0);
        let post = Vector2::new(0.0, -e);
        let dd = Matrix2::new(1.0, 0.0, 0.0, e);
        let n = Vector2::new(1.0, 0.0);
        let l = jump(&Circle, &pre, &post, &dd, &n);
        // δ(|x|²) before = 2·(−1)·δx2; after: 2·(−e)·(e δx2) = e² times it.
        assert!((l[(0, 0)] - e * e).abs() < 1e-15, "L = {l}");
    }
}
