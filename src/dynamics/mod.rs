//! The numerical core: fixed-size states, the DOP853 integrator with dense output, and hybrid
//! systems (guards, resets, exact event location, variational equations and saltation).
//!
//! Nothing here knows about rendering or the UI.

pub mod autodiff;
pub mod control;
pub mod dop853;
pub mod hybrid;
pub mod state;

pub use control::{ClosedLoop, ControlledField, Feedback};
pub use dop853::{Dop853, IntegratorOptions, IntegratorStats, StepError};
pub use hybrid::{
    CrossingDirection, EventRecord, FlowState, GuardInfo, GuardKind, HybridSim, HybridSystem,
    SimError, SimOptions, StepOutcome, saltation_matrix,
};
pub use state::{OdeState, Variational};
