//! The lecture's toy hybrid system: θ̈ + θ = 0 for θ > 0; on θ = 0 (reached with θ̇ < 0) the
//! reset θ⁺ = 0, θ̇⁺ = θ̇⁻ sin θ̇⁻. Its cycles start with θ̇⁺ = 2πn + π/2.

use nalgebra::{Matrix2, Vector2};

use crate::dynamics::{CrossingDirection, GuardInfo, GuardKind, HybridSystem};

/// State (θ, θ̇), rad and rad/s.
pub type ToyState = Vector2<f64>;

/// The toy system (no parameters).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ToySystem;

const TOY_GUARDS: [GuardInfo; 1] = [GuardInfo {
    name: "theta = 0",
    direction: CrossingDirection::Decreasing,
    kind: GuardKind::Reset,
}];

impl ToySystem {
    /// θ̇⁺ of the cycles: 2πn + π/2.
    pub fn cycle_velocity(n: usize) -> f64 {
        2.0 * std::f64::consts::PI * n as f64 + std::f64::consts::FRAC_PI_2
    }

    /// The exact return map on Γ+ = {θ = 0, θ̇ > 0}: v ↦ v sin v (half a period of the
    /// oscillator brings θ̇ = v to −v).
    pub fn return_map(v: f64) -> f64 {
        v * v.sin()
    }
}

impl HybridSystem<2> for ToySystem {
    fn field(&self, _t: f64, x: &ToyState) -> ToyState {
        Vector2::new(x[1], -x[0])
    }
    fn field_jacobian(&self, _t: f64, _x: &ToyState) -> Matrix2<f64> {
        Matrix2::new(0.0, 1.0, -1.0, 0.0)
    }
    fn guards(&self) -> &[GuardInfo] {
        &TOY_GUARDS
    }
    fn guard(&self, _i: usize, x: &ToyState) -> f64 {
        x[0]
    }
    fn guard_gradient(&self, _i: usize, _x: &ToyState) -> ToyState {
        Vector2::new(1.0, 0.0)
    }
    fn reset(&self, _i: usize, x: &ToyState) -> ToyState {
        Vector2::new(0.0, x[1] * x[1].sin())
    }
    fn reset_jacobian(&self, _i: usize, x: &ToyState) -> Matrix2<f64> {
        Matrix2::new(0.0, 0.0, 0.0, x[1].sin() + x[1] * x[1].cos())
    }
}
