//! The live shell behind the app: a [`Session`] runs the [`crate::seam::LiveSystem`] of the
//! scenario shown in real time (playback, speed, scenario switching; it starts systems through
//! the registry), and the [`worker`] thread owns a session and talks to the UI through a
//! bounded channel of [`crate::seam::Command`]s in and a "newest wins" slot of
//! [`crate::seam::Snapshot`]s out.
//!
//! Nothing here uses a GPU or UI crate: the app and the offscreen capture consume the
//! snapshot as plain data, and the tests drive a session or a worker directly.

mod session;
pub mod worker;

pub use session::Session;
pub use worker::{Waker, WorkerError, WorkerHandle};
