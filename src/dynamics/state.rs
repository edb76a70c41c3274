//! States the integrator can advance: plain state vectors and state + state-transition matrix.
//!
//! The integrator is generic over [`OdeState`], a small fixed-size vector space, so the same
//! Dormand–Prince code advances a bare `SVector<f64, N>` (fast simulation) and a
//! [`Variational`] pair `(x, Φ)` (variational equations for exact monodromy matrices) without
//! allocation.

use nalgebra::{SMatrix, SVector};

/// A fixed-size real vector space the ODE integrator works on.
pub trait OdeState: Copy + core::fmt::Debug {
    /// Number of scalar components.
    const DIM: usize;
    /// The zero element.
    fn zeros() -> Self;
    /// `self += a * x`.
    fn add_scaled(&mut self, a: f64, x: &Self);
    /// Sum over components of `(e_i / (atol + rtol * max(|y0_i|, |y1_i|)))²`.
    fn scaled_sq_sum(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64;
    /// Whether every component is finite.
    fn is_finite(&self) -> bool;
}

#[inline]
fn slice_scaled_sq(e: &[f64], y0: &[f64], y1: &[f64], atol: f64, rtol: f64) -> f64 {
    let mut acc = 0.0;
    for ((e, a), b) in e.iter().zip(y0).zip(y1) {
        let sc = atol + rtol * a.abs().max(b.abs());
        let r = e / sc;
        acc += r * r;
    }
    acc
}

impl<const N: usize> OdeState for SVector<f64, N> {
    const DIM: usize = N;
    #[inline]
    fn zeros() -> Self {
        SVector::zeros()
    }
    #[inline]
    fn add_scaled(&mut self, a: f64, x: &Self) {
        for (s, x) in self.as_mut_slice().iter_mut().zip(x.as_slice()) {
            *s += x * a;
        }
    }
    #[inline]
    fn scaled_sq_sum(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        slice_scaled_sq(e.as_slice(), y0.as_slice(), y1.as_slice(), atol, rtol)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.iter().all(|v| v.is_finite())
    }
}

/// A state together with its state-transition matrix Φ = ∂x(t)/∂x(t₀).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variational<const N: usize> {
    /// The state x(t).
    pub x: SVector<f64, N>,
    /// The state-transition (sensitivity) matrix ∂x(t)/∂x(t₀).
    pub phi: SMatrix<f64, N, N>,
}

impl<const N: usize> Variational<N> {
    /// A state with Φ = identity (start of a variational integration).
    pub fn identity_at(x: SVector<f64, N>) -> Self {
        Self {
            x,
            phi: SMatrix::identity(),
        }
    }
}

impl<const N: usize> OdeState for Variational<N> {
    const DIM: usize = N + N * N;
    #[inline]
    fn zeros() -> Self {
        Self {
            x: SVector::zeros(),
            phi: SMatrix::zeros(),
        }
    }
    #[inline]
    fn add_scaled(&mut self, a: f64, other: &Self) {
        self.x += other.x * a;
        self.phi += other.phi * a;
    }
    #[inline]
    fn scaled_sq_sum(e: &Self, y0: &Self, y1: &Self, atol: f64, rtol: f64) -> f64 {
        slice_scaled_sq(e.x.as_slice(), y0.x.as_slice(), y1.x.as_slice(), atol, rtol)
            + slice_scaled_sq(
                e.phi.as_slice(),
                y0.phi.as_slice(),
                y1.phi.as_slice(),
                atol,
                rtol,
            )
    }
    #[inline]
    fn is_finite(&self) -> bool {
        self.x.iter().chain(self.phi.iter()).all(|v| v.is_finite())
    }
}
