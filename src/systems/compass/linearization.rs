//! The walker's linearization as the app's "linearization" window shows it: what
//! `orbitscope analyze compass --transverse` computes (m+, f*(0) and their angle, the 3×3
//! Poincaré matrix on TΓ+ and its multipliers by two routes, the recovered constraint, the
//! hybrid transverse linearization A0 = L Φ⊥(Te) and its eigenvalues, and the lecture's printed
//! numbers next to ours where they apply), computed on a thread of its own.

use std::time::Instant;

use super::gait::{GaitOptions, find_gait_cold};
use super::model::CompassParams;
use super::report::{CompassReport, analyze_compass};
use super::transverse_report::{TransverseReport, analyze_transverse};

/// The walker's linearization at one slope.
#[derive(Clone, Debug, PartialEq)]
pub struct LinearizationView {
    /// The gait's report (the same as `orbitscope analyze compass`).
    pub report: CompassReport,
    /// The transverse linearization, or why it could not be made.
    pub transverse: Result<TransverseReport, String>,
    /// Wall-clock time of the computation, ms.
    pub compute_ms: f64,
}

/// Computes the linearization of the walker `params` (about 0.1 s).
pub fn linearization(params: &CompassParams) -> Result<LinearizationView, String> {
    let started = Instant::now();
    let report = analyze_compass(params).map_err(|e| e.to_string())?;
    let transverse = find_gait_cold(params, &GaitOptions::default())
        .map_err(|e| e.to_string())
        .and_then(|g| analyze_transverse(&g).map_err(|e| e.to_string()));
    Ok(LinearizationView {
        report,
        transverse,
        compute_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}
