//! The devil stick's propeller motion: a cycle planned in the friction cone, the contact
//! reset chosen by the controller, and the hybrid transverse LQR that stabilizes it.

pub mod cli;
pub mod control;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod propeller;
pub mod report;
pub mod view;

pub use frame::{StickControllerView, StickCycleView, StickFrame, StickSample};
pub use live::{DESCRIPTOR, StickConfig, StickLive};

/// The registry's name of this system.
pub const ID: &str = "devil-stick";
