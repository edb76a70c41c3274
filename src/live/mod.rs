//! The live simulation behind the app: a [`Session`] (one walker, its gait and its recent
//! history, advanced in real time, or the devil stick of a [`StickSession`]) and the [`worker`] thread that owns a session and talks to the
//! UI through bounded channels of [`Command`]s in and [`Snapshot`]s out.
//!
//! Nothing here uses a GPU or UI crate: the app and the offscreen capture consume the
//! [`Snapshot`] as plain data, and the tests drive a session or a worker directly.

pub mod job;
mod session;
mod snapshot;
mod stick;
pub mod worker;

pub use job::{BackgroundJob, JobPoll};
pub use session::{Command, MAX_SPEED, MIN_SPEED, Session, SessionConfig};
pub use snapshot::{
    ControllerView, GaitView, ReducedView, Sample, Scenario, Snapshot, Status, StatusLevel,
    StickControllerView, StickCycleView, StickFrame, StickSample, WalkerPose,
};
pub use stick::StickSession;
pub use worker::{Waker, WorkerError, WorkerHandle};
