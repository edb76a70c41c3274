//! What the devil stick starts from and what it takes: its configuration ([`StickConfig`])
//! and its descriptor (the perturbation axes and the LQR weights the panels draw and the
//! shell checks).

use super::scenario::StickScenario;
use crate::seam::{Axis, Descriptor};

/// What the stick starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StickConfig {
    /// The stick, the propeller spec, the gains and the controller switch.
    pub scenario: StickScenario,
    /// The perturbation (δr, δθ, δṙ, δθ̇, δφ̇) of x*(0) at every reset.
    pub perturbation: [f64; 5],
}

/// What the stick takes: a perturbation of (r, θ, ṙ, θ̇, φ̇) on φ = 0 and the LQR weights on
/// x⊥ = [I, y1, y2, ẏ1, ẏ2] and v = (ÿ1, ÿ2).
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &[
        Axis::symmetric("δr", "m", 0.1, 0.0005),
        Axis::symmetric("δθ", "rad", 0.5, 0.001),
        Axis::symmetric("δṙ", "m/s", 1.0, 0.005),
        Axis::symmetric("δθ̇", "rad/s", 5.0, 0.01),
        Axis::symmetric("δφ̇", "rad/s", 5.0, 0.01),
    ],
    q: &[
        Axis::weight("Q on I", 0.01, 10_000.0),
        Axis::weight("Q on y1 (r)", 0.01, 10_000.0),
        Axis::weight("Q on y2 (θ)", 0.01, 10_000.0),
        Axis::weight("Q on ẏ1", 0.01, 10_000.0),
        Axis::weight("Q on ẏ2", 0.01, 10_000.0),
    ],
    r: &[
        Axis::weight("R on v1 (r̈)", 0.01, 100.0),
        Axis::weight("R on v2 (ddθ)", 0.01, 100.0),
    ],
    parameters: &[],
};
