//! Exact Jacobians by forward-mode automatic differentiation (`num-dual`'s `Dual64`).
//!
//! Model code is written once, generic over [`num_dual::DualNum`], and evaluated in `f64` for
//! the field and in dual numbers (one pass per input direction) for the Jacobian. No heap
//! allocation: `Dual64` is `Copy`.

use nalgebra::{SMatrix, SVector};
use num_dual::Dual64;

/// Jacobian ∂f/∂x of `f: R^N → R^M` at `x`, exact to rounding, by N forward passes.
#[inline]
pub fn jacobian<const N: usize, const M: usize>(
    f: impl Fn(&[Dual64; N]) -> [Dual64; M],
    x: &SVector<f64, N>,
) -> SMatrix<f64, M, N> {
    let mut jac = SMatrix::<f64, M, N>::zeros();
    for j in 0..N {
        let args: [Dual64; N] =
            core::array::from_fn(|i| Dual64::new(x[i], if i == j { 1.0 } else { 0.0 }));
        let out = f(&args);
        for (i, o) in out.iter().enumerate() {
            jac[(i, j)] = o.eps;
        }
    }
    jac
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_dual::DualNum;

    #[test]
    fn matches_hand_derivative() {
        let x = SVector::<f64, 2>::new(0.3, -1.2);
        let j = jacobian(|v: &[Dual64; 2]| [v[0].sin() * v[1], v[1] * v[1]], &x);
        assert!((j[(0, 0)] - 0.3f64.cos() * -1.2).abs() < 1e-15);
        assert!((j[(0, 1)] - 0.3f64.sin()).abs() < 1e-15);
        assert_eq!(j[(1, 0)], 0.0);
        assert!((j[(1, 1)] + 2.4).abs() < 1e-15);
    }
}
