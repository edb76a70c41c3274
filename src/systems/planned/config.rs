//! What the planned compass starts from and what it takes: its configuration
//! ([`PlannedConfig`]) and its descriptor (the perturbation axes).

use crate::seam::Descriptor;
use crate::systems::compass::model::CompassParams;
use crate::systems::compass::planner::VhcBasis;

/// What the planned walker starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlannedConfig {
    /// The walker (slope included).
    pub params: CompassParams,
    /// The constraint's basis.
    pub basis: VhcBasis,
    /// Its degree.
    pub degree: usize,
    /// The (first) arc's step angle θ+, rad.
    pub step_rad: f64,
    /// The perturbation (δq1, δq̇1, δq2, δq̇2) of the cycle's start at every reset.
    pub perturbation: [f64; 4],
}

impl Default for PlannedConfig {
    /// The lecture's walker at ψ = 0.05 rad, a Bézier constraint of degree 6, θ+ = 0.2 rad:
    /// what `orbitscope plan compass` plans by default.
    fn default() -> Self {
        Self {
            params: CompassParams::default(),
            basis: VhcBasis::Bezier,
            degree: 6,
            step_rad: 0.2,
            perturbation: [0.0; 4],
        }
    }
}

/// What the planned walker takes: a perturbation of its start (or a kick).
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &crate::systems::compass::config::WALKER_PERTURBATION,
    q: &[],
    r: &[],
    parameters: &[],
};
