//! What the toy starts from and what it takes: its settings ([`ToySettings`]) and its
//! descriptor (the start's δv and the cycle to start next to).

use crate::seam::{Axis, Descriptor};

/// The cycles offered: n = 0..=MAX_CYCLE.
pub const MAX_CYCLE: usize = 3;

/// Where the toy starts: next to cycle `cycle_n`, at θ̇+ = v*_n + `perturbation_rad_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToySettings {
    /// n of the cycle θ̇+ = 2πn + π/2 (0..=[`MAX_CYCLE`]).
    pub cycle_n: usize,
    /// δv of the start, rad/s.
    pub perturbation_rad_s: f64,
}

impl Default for ToySettings {
    /// Cycle n = 1 (v* = 2π + π/2), started 0.05 rad/s above it: inside the one-sided basin
    /// (a start much above overshoots below the cycle in one reset).
    fn default() -> Self {
        Self {
            cycle_n: 1,
            perturbation_rad_s: 0.05,
        }
    }
}

/// What the toy takes: δv of the start (or of a kick) and the cycle to start next to.
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &[Axis::symmetric("δv", "rad/s", 1.0, 0.005)],
    q: &[],
    r: &[],
    parameters: &[Axis {
        name: "cycle",
        unit: "",
        min: 0.0,
        max: MAX_CYCLE as f64,
        step: 1.0,
    }],
};
