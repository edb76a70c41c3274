//! The seam between the engine and the systems: what a system is ([`System`], its menu
//! entries [`Scenario`] and its configuration in [`SystemConfigs`]), what the live shell asks
//! of a running one ([`LiveSystem`], [`Command`]), the plain data it publishes ([`Snapshot`],
//! [`SystemFrame`], [`Status`], [`Timeline`]) and how it reads its scenario sections
//! ([`ScenarioFile`]).
//!
//! Plain types and traits only, below everything that uses them: the live engine
//! (`crate::live`), the systems, the registry and the shell name the seam; the seam names
//! none of them, nor any GPU or UI crate.

pub mod basin;
pub mod command;
pub mod cycle;
pub mod file;
pub mod live;
pub mod model;
pub mod snapshot;
pub mod system;
pub mod timeline;
pub mod transverse;

pub use command::{Command, MAX_SPEED, MIN_SPEED, SessionConfig};
pub use cycle::{Cycle, Named, Returns, Route};
pub use file::{
    Header, LoadedScenario, NumOrList, ScenarioError, ScenarioFile, compact, compact_number,
    parse_assignments, set_if,
};
pub use live::{Axis, Descriptor, Handled, LiveSystem, Playback, SystemFrame};
pub use model::Model;
pub use snapshot::{Snapshot, Status, StatusLevel, interpolate};
pub use system::{Builtin, Config, Scenario, System, SystemConfigs, SystemRef, unknown_param};
pub use timeline::{Mark, SAME_EVENT_S, Timeline};
pub use transverse::{Lqr, LqrAsk, Transverse};
