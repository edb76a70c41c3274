//! The live engine the systems build on: one event player ([`Player`]: time, state, the held
//! event, history, checkpoints and rewind over one motion value the system defines), the one
//! [`crate::seam::LiveSystem`] of every system ([`Live`] over the system's [`Driver`]), the
//! checkpoints ([`Rewind`]) and background jobs ([`Job`], [`BasinJob`]).
//!
//! Nothing here uses a GPU or UI crate, and nothing here names a system, the registry or the
//! shell (`crate::shell` runs a system in real time; `crate::seam` holds the traits).

pub mod driver;
pub mod job;
pub mod player;
pub mod rewind;

pub use driver::{Driver, Live, Parts, PlayerOf, Unstarted};
pub use job::{BackgroundJob, BasinJob, BasinWork, Job, JobPoll};
pub use player::{Failure, Held, Motion, Plant, Player, Ran, Segment};
pub use rewind::Rewind;

/// Appends `v` to a history of at most `cap` entries, dropping the oldest (every live
/// system's state history, footprints and iterates).
pub fn push_bounded<T>(q: &mut std::collections::VecDeque<T>, cap: usize, v: T) {
    if q.len() == cap {
        q.pop_front();
    }
    q.push_back(v);
}
