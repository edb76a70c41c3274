//! What the bouncing ball starts from and what it takes: its configuration ([`BallConfig`],
//! read from a scenario file, saved by the app; its numbers named for `sweep --param`) and its
//! descriptor (the start's offsets on the section the panel draws and the shell checks).

use super::model::BallParams;
use crate::seam::{Axis, Descriptor, Named};

/// What the ball starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallConfig {
    /// The ball and its table.
    pub params: BallParams,
    /// The offset (δv, δθ) of the start from the cycle's z* = (θ*, v*) at every reset: the
    /// ball's velocity first (what a kick changes), then the table's phase.
    pub perturbation: [f64; 2],
}

impl Default for BallConfig {
    /// The default table ([`BallParams::default`]), started 0.2 rad late on the cycle.
    fn default() -> Self {
        Self {
            params: BallParams::default(),
            perturbation: [0.0, 0.2],
        }
    }
}

impl Named for BallConfig {
    fn named(&mut self) -> Vec<(String, &mut f64)> {
        let p = &mut self.params;
        vec![
            ("ball.gravity_m_s2".into(), &mut p.gravity_m_s2),
            ("ball.restitution".into(), &mut p.restitution),
            ("ball.amplitude_m".into(), &mut p.amplitude_m),
            ("ball.frequency_hz".into(), &mut p.frequency_hz),
        ]
    }
    fn check(&self) -> Result<(), String> {
        self.params.check()
    }
}

/// What the ball takes: an offset of its start on the section (or a kick).
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &[
        Axis::symmetric("δv", "m/s", 0.5, 0.005),
        Axis::symmetric("δθ", "rad", 1.5, 0.01),
    ],
    q: &[],
    r: &[],
    parameters: &[],
};
