//! The compass biped on a slope ψ: the passive walker (impacts by physics) and, in the
//! actuated scenario, the same walker with a hip torque stabilizing its gait by the hybrid
//! transverse LQR.

pub mod basin;
pub mod cli;
pub mod continuation;
pub mod frame;
pub mod gait;
mod live;
pub mod lqr;
pub mod model;
pub mod panel;
pub mod planner;
pub mod report;
pub mod sweep;
pub mod transverse;
pub mod transverse_report;
pub mod view;

pub use frame::{CompassFrame, ControllerView, GaitView, ReducedView, Sample, WalkerPose};
pub use live::{CompassConfig, CompassLive, DESCRIPTOR};

/// The registry's name of this system.
pub const ID: &str = "compass";
