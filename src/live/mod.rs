//! The live shell behind the app: a [`Session`] runs the [`LiveSystem`] of the scenario shown
//! in real time (playback, speed, scenario switching), and the [`worker`] thread owns a session
//! and talks to the UI through a bounded channel of [`Command`]s in and a "newest wins" slot of
//! [`Snapshot`]s out. What a system publishes for its views is its [`SystemFrame`].
//!
//! Nothing here uses a GPU or UI crate: the app and the offscreen capture consume the
//! [`Snapshot`] as plain data, and the tests drive a session or a worker directly.

pub mod job;
pub mod player;
pub mod rewind;
mod session;
mod snapshot;
mod system;
pub mod worker;

pub use job::{BackgroundJob, BasinJob, JobPoll};
pub use player::{Failure, Held, Motion, Plant, Playback, Player, Ran, Segment};
pub use rewind::{Mark, Rewind, Timeline};
pub use session::{Command, MAX_SPEED, MIN_SPEED, Session, SessionConfig};
pub use snapshot::{Scenario, Snapshot, Status, StatusLevel, interpolate};
pub use system::{Axis, Descriptor, Handled, LiveSystem, SystemFrame};
pub use worker::{Waker, WorkerError, WorkerHandle};

/// Appends `v` to a history of at most `cap` entries, dropping the oldest (every live
/// system's state history, footprints and iterates).
pub fn push_bounded<T>(q: &mut std::collections::VecDeque<T>, cap: usize, v: T) {
    if q.len() == cap {
        q.pop_front();
    }
    q.push_back(v);
}
