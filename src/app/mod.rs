//! The interactive application: egui panels ([`ui`]), the per-frame composition shared with the
//! offscreen capture ([`frame`]) and the winit window ([`window`]).
//!
//! The simulation runs on the worker thread of [`crate::live`]; this module only sends commands
//! and draws the snapshots it gets back.

pub mod fonts;
pub mod frame;
pub mod plot;
pub mod probe;
pub mod ui;
pub mod window;

pub use frame::{
    CaptureOptions, CaptureReport, OffscreenApp, capture, snapshot_after, snapshot_at,
};
pub use ui::{UiAction, UiModel};
pub use window::{AppOptions, run_app};

use std::io::Write;
use std::path::Path;

use crate::live::Snapshot;

/// Writes the snapshot's state history as CSV: for the walker
/// `t_s,q1,dq1,q2,dq2,after_impact,hip_torque_nm`, for the devil stick
/// `t_s,r,theta,phi,dr,dtheta,dphi,ft,fn,transverse_norm,clipped,after_reset`.
pub fn write_history_csv(path: &Path, snap: &Snapshot) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    if let Some(f) = &snap.stick {
        writeln!(
            w,
            "t_s,r_m,theta_rad,phi_rad,dr_m_s,dtheta_rad_s,dphi_rad_s,ft_n,fn_n,transverse_norm,clipped,after_reset"
        )?;
        for s in &f.history {
            let values = std::iter::once(s.t_s)
                .chain(s.x)
                .chain(s.force_n)
                .chain([s.transverse_norm]);
            let row: Vec<String> = values.map(|v| format!("{v:e}")).collect();
            writeln!(
                w,
                "{},{},{}",
                row.join(","),
                u8::from(s.clipped),
                u8::from(s.after_reset)
            )?;
        }
        return w.flush();
    }
    writeln!(
        w,
        "t_s,q1_rad,dq1_rad_s,q2_rad,dq2_rad_s,after_impact,hip_torque_nm"
    )?;
    for s in &snap.history {
        writeln!(
            w,
            "{:.9},{:.12},{:.12},{:.12},{:.12},{},{:.9}",
            s.t_s,
            s.x[0],
            s.x[1],
            s.x[2],
            s.x[3],
            u8::from(s.after_impact),
            s.torque_nm
        )?;
    }
    w.flush()
}
