//! What the compass starts from and what it takes: its configuration ([`CompassConfig`], read
//! from a scenario file, saved by the app) and its descriptor (the perturbation axes and the
//! LQR weights the panels draw and the shell checks).

use super::lqr::LqrWeights;
use super::model::CompassParams;
use crate::seam::{Axis, Descriptor};

/// What the walker starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompassConfig {
    /// The walker (slope included).
    pub params: CompassParams,
    /// LQR weights of the actuated scenario.
    pub lqr_weights: LqrWeights,
    /// Start with the hip-torque controller on (actuated scenario).
    pub controller_on: bool,
    /// The perturbation (δq1, δq̇1, δq2, δq̇2) of x*(0+) at every reset.
    pub perturbation: [f64; 4],
}

impl Default for CompassConfig {
    /// The lecture's walker at ψ = 0.05 rad, the default weights, the controller on, no
    /// perturbation.
    fn default() -> Self {
        Self {
            params: CompassParams::default(),
            lqr_weights: LqrWeights::default(),
            controller_on: true,
            perturbation: [0.0; 4],
        }
    }
}

/// A perturbation (or kick) of the walker's state (q1, q̇1, q2, q̇2): the compass's and the
/// planned compass's.
pub const WALKER_PERTURBATION: [Axis; 4] = [
    Axis::symmetric("δq1", "rad", 1.0, 0.001),
    Axis::symmetric("δq̇1", "rad/s", 1.0, 0.001),
    Axis::symmetric("δq2", "rad", 1.0, 0.001),
    Axis::symmetric("δq̇2", "rad/s", 1.0, 0.001),
];

/// What the walker takes: a perturbation of (q1, q̇1, q2, q̇2) and the LQR weights of the
/// actuated scenario on x⊥ = [I, y, ẏ] and the hip torque.
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &WALKER_PERTURBATION,
    q: &[
        Axis::weight("Q on I", 0.01, 1000.0),
        Axis::weight("Q on y", 0.01, 1000.0),
        Axis::weight("Q on ẏ", 0.01, 1000.0),
    ],
    r: &[Axis::weight("R on torque", 0.001, 100.0)],
    parameters: &[],
};
