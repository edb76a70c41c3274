//! The interactive application: egui panels ([`ui`]), the per-frame composition shared with the
//! offscreen capture ([`frame`]), the animation export ([`record`]) and the winit window
//! ([`window`]).
//!
//! The simulation runs on the worker thread of [`crate::live`]; this module only sends commands
//! and draws the snapshots it gets back.

pub mod commands;
pub mod frame;
pub mod probe;
pub mod record;
pub mod soak;
pub mod tour;
pub mod ui;
pub mod views;
pub mod window;

pub use frame::{
    CaptureOptions, CaptureReport, FrameOptions, OffscreenApp, advance_to, capture, render_frame,
    snapshot_after, snapshot_at,
};
pub use ui::{UiAction, UiModel};
pub use window::{AppOptions, run_app};

use std::path::Path;

use crate::seam::Snapshot;

/// Writes the snapshot's state history as CSV, in the running system's columns (for the
/// walker `t_s,q1_rad,…,after_impact,hip_torque_nm`, for the devil stick
/// `t_s,r_m,…,clipped,after_reset`).
pub fn write_history_csv(path: &Path, snap: &Snapshot) -> anyhow::Result<()> {
    crate::output::write_with(path, |w| Ok(snap.system.write_history_csv(w)?))
}
