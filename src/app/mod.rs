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
#[cfg(feature = "window")]
pub mod window;

pub use frame::{
    CaptureOptions, CaptureReport, FrameOptions, OffscreenApp, advance_to, capture, render_frame,
    snapshot_after, snapshot_at,
};
pub use ui::{UiAction, UiModel};
#[cfg(feature = "window")]
pub use window::run_app;

use std::path::{Path, PathBuf};

use crate::render::RenderProfile;
use crate::seam::{SessionConfig, Snapshot};

/// Options of the windowed app.
#[derive(Clone, Debug, Default)]
pub struct AppOptions {
    /// The session to start.
    pub config: SessionConfig,
    /// Exit (status 0) after this many frames (smoke tests).
    pub exit_after_frames: Option<u64>,
    /// Where the screenshot taken at exit (with `exit_after_frames`) or by S goes; default
    /// `orbitscope-<n>.png` in the working directory.
    pub screenshot_out: Option<PathBuf>,
    /// Rewrite this file after every frame with an account of what the window shows
    /// ([`probe`]; the real-window tests read it).
    pub probe: Option<PathBuf>,
    /// Start in this tour, at its step (the session is that step's).
    pub tour: Option<tour::TourState>,
    /// The render profile (`None`: the adapter's; the settings can change it).
    pub render_profile: Option<RenderProfile>,
}

/// Without the window (built without the cargo feature `window`, as the Python bindings are):
/// says so, and what renders offscreen instead.
#[cfg(not(feature = "window"))]
pub fn run_app(opts: AppOptions) -> anyhow::Result<()> {
    let _ = opts;
    anyhow::bail!(
        "this orbitscope was built without its window (cargo feature `window`): `orbitscope screenshot` and `record` render offscreen"
    )
}

/// Writes the snapshot's state history as CSV, in the running system's columns (for the
/// walker `t_s,q1_rad,…,after_impact,hip_torque_nm`, for the devil stick
/// `t_s,r_m,…,clipped,after_reset`).
pub fn write_history_csv(path: &Path, snap: &Snapshot) -> anyhow::Result<()> {
    crate::output::write_with(path, |w| Ok(snap.system.write_history_csv(w)?))
}
