//! The lecture's toy hybrid system: θ̈ + θ = 0 on θ > 0, and at θ = 0 (reached with θ̇ < 0)
//! the reset θ̇+ = θ̇− sin θ̇−. Its cycles θ̇+ = 2πn + π/2 have the multiplier 1 and are
//! semi-stable: attracting from above, repelling below.

pub mod cli;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod planner;
pub mod view;

pub use frame::{ToyCycleView, ToyFrame, ToySample};
pub use live::{DESCRIPTOR, MAX_CYCLE, ToyLive, ToySettings};

/// The registry's name of this system.
pub const ID: &str = "toy";
