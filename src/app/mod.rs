//! The interactive application: egui panels ([`ui`]), the per-frame composition shared with the
//! offscreen capture ([`frame`]) and the winit window ([`window`]).
//!
//! The simulation runs on the worker thread of [`crate::live`]; this module only sends commands
//! and draws the snapshots it gets back.

pub mod frame;
pub mod plot;
pub mod ui;
pub mod window;

pub use frame::{CaptureOptions, CaptureReport, OffscreenApp, capture, snapshot_at};
pub use ui::{UiAction, UiModel};
pub use window::{AppOptions, run_app};

use std::io::Write;
use std::path::Path;

use crate::live::Snapshot;

/// Writes the snapshot's state history as CSV (`t_s,q1,dq1,q2,dq2,after_impact`).
pub fn write_history_csv(path: &Path, snap: &Snapshot) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    writeln!(w, "t_s,q1_rad,dq1_rad_s,q2_rad,dq2_rad_s,after_impact")?;
    for s in &snap.history {
        writeln!(
            w,
            "{:.9},{:.12},{:.12},{:.12},{:.12},{}",
            s.t_s,
            s.x[0],
            s.x[1],
            s.x[2],
            s.x[3],
            u8::from(s.after_impact)
        )?;
    }
    w.flush()
}
