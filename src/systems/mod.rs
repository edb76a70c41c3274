//! The systems orbitscope simulates, one folder each; `crate::registry` lists them.
//!
//! A system's folder holds everything about it: its model, its cycle, its controller, its
//! scenario sections and built-in scenario files, its live part (a
//! [`crate::seam::LiveSystem`] on the [`crate::live`] engine), its frame (the plain data its
//! views draw), its views and panels and its command-line subcommands. What the rest of
//! orbitscope needs from a folder is its [`crate::seam::System`]: the menu entries it serves,
//! how it reads its scenario sections and how it starts. The shell, the scenario loader and
//! the command line go through the registry and name no system.

pub mod bouncing_ball;
pub mod compass;
pub mod devil_stick;
pub mod kneed;
pub mod linkage;
pub mod planned;
pub mod toy;

/// Typed access to the frames of the registered systems, for tests and tools that know which
/// system they run (the app's views use [`crate::seam::Snapshot::frame`]).
pub trait SnapshotFrames {
    /// The walker's frame.
    ///
    /// # Panics
    /// If the snapshot is not the compass's (a test's own mistake).
    fn walker(&self) -> &compass::CompassFrame;
    /// The devil stick's frame, if the snapshot is the stick's.
    fn stick(&self) -> Option<&devil_stick::StickFrame>;
}

impl SnapshotFrames for crate::seam::Snapshot {
    fn walker(&self) -> &compass::CompassFrame {
        self.frame()
            .unwrap_or_else(|| panic!("the snapshot is {:?}, not the compass", self.scenario))
    }
    fn stick(&self) -> Option<&devil_stick::StickFrame> {
        self.frame()
    }
}
