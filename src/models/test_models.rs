//! Small hybrid systems with known answers, shared by tests and benchmarks.
//!
//! - [`Oscillator`]: x'' = −ω² x with a guard at x = level; the crossing time is analytic.
//! - [`BouncingBall`]: a ball under gravity, restitution e; the bounce times form a geometric
//!   series that accumulates at a finite time (Zeno).

use nalgebra::{Matrix2, Vector2};

use crate::dynamics::{CrossingDirection, GuardInfo, GuardKind, HybridSystem};

/// Harmonic oscillator (x, ẋ) with ω in rad/s and one guard x − level (decreasing crossing,
/// reset: reverse velocity, i.e. a perfectly elastic wall at `level`).
#[derive(Clone, Copy, Debug)]
pub struct Oscillator {
    /// Angular frequency, rad/s.
    pub omega_rad_s: f64,
    /// Wall position, m.
    pub level_m: f64,
}

const OSC_GUARDS: [GuardInfo; 1] = [GuardInfo {
    name: "wall",
    direction: CrossingDirection::Decreasing,
    kind: GuardKind::Reset,
}];

impl HybridSystem<2> for Oscillator {
    fn field(&self, _t: f64, x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(x[1], -self.omega_rad_s * self.omega_rad_s * x[0])
    }
    fn field_jacobian(&self, _t: f64, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, -self.omega_rad_s * self.omega_rad_s, 0.0)
    }
    fn guards(&self) -> &[GuardInfo] {
        &OSC_GUARDS
    }
    fn guard(&self, _i: usize, x: &Vector2<f64>) -> f64 {
        x[0] - self.level_m
    }
    fn guard_gradient(&self, _i: usize, _x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(1.0, 0.0)
    }
    fn reset(&self, _i: usize, x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(x[0], -x[1])
    }
    fn reset_jacobian(&self, _i: usize, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(1.0, 0.0, 0.0, -1.0)
    }
}

/// A ball (height, vertical velocity) under gravity bouncing on y = 0 with restitution e.
#[derive(Clone, Copy, Debug)]
pub struct BouncingBall {
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Coefficient of restitution, dimensionless, in (0, 1].
    pub restitution: f64,
}

const BALL_GUARDS: [GuardInfo; 1] = [GuardInfo {
    name: "bounce",
    direction: CrossingDirection::Decreasing,
    kind: GuardKind::Reset,
}];

impl HybridSystem<2> for BouncingBall {
    fn field(&self, _t: f64, x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(x[1], -self.gravity_m_s2)
    }
    fn field_jacobian(&self, _t: f64, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, 0.0, 0.0)
    }
    fn guards(&self) -> &[GuardInfo] {
        &BALL_GUARDS
    }
    fn guard(&self, _i: usize, x: &Vector2<f64>) -> f64 {
        x[0]
    }
    fn guard_gradient(&self, _i: usize, _x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(1.0, 0.0)
    }
    fn reset(&self, _i: usize, x: &Vector2<f64>) -> Vector2<f64> {
        Vector2::new(0.0, -self.restitution * x[1])
    }
    fn reset_jacobian(&self, _i: usize, _x: &Vector2<f64>) -> Matrix2<f64> {
        Matrix2::new(0.0, 0.0, 0.0, -self.restitution)
    }
}
