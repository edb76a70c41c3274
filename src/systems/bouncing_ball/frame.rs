//! The ball's published state: plain data for its views (the ball over its table, the heights
//! against time, the impact map's plane with the live iterates, the multipliers, the distance
//! to the bounce per impact).

use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use super::model::BallParams;
use crate::seam::SystemFrame;
use crate::table::CsvTable;

/// One point of the ball's history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallSample {
    /// Simulation time, s.
    pub t_s: f64,
    /// (y, v, θ): the ball's height (m), its velocity (m/s), the table's phase (rad).
    pub x: [f64; 3],
    /// The table's height s(θ), m.
    pub table_m: f64,
    /// True for the first sample after an impact.
    pub after_impact: bool,
}

/// The period-1 bounce as Newton shooting found it, next to its closed form.
#[derive(Clone, Debug, PartialEq)]
pub struct BallCycleView {
    /// z* = (θ*, v*) just after the impact (Newton shooting).
    pub z_star: [f64; 2],
    /// The flight time, s.
    pub period_s: f64,
    /// The impact map's multipliers `[re, im]` (variational equations and saltation).
    pub multipliers: Vec<[f64; 2]>,
    /// The closed form's z* (none below the fold amplitude).
    pub closed_z: Option<[f64; 2]>,
    /// The closed form's multipliers.
    pub closed_multipliers: Vec<[f64; 2]>,
    /// The amplitudes where the bounce appears (a fold) and doubles its period, m.
    pub fold_and_doubling_m: Option<[f64; 2]>,
    /// The flight sampled over one period: (t, y, s(θ)), s and m.
    pub flight: Vec<[f64; 3]>,
    /// Why the bounce is not physical (empty: it is).
    pub unphysical: Vec<String>,
}

/// Everything the ball's views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct BallFrame {
    /// The ball and its table.
    pub params: BallParams,
    /// The state now, (y, v, θ).
    pub state: [f64; 3],
    /// The table's height now, m.
    pub table_m: f64,
    /// Impacts since the last reset.
    pub impacts: usize,
    /// Recent samples, oldest first.
    pub history: Vec<BallSample>,
    /// z = (θ, v) just after each impact, the start first.
    pub iterates: Vec<[f64; 2]>,
    /// |z_k − z*| after each impact, the start first.
    pub distances: Vec<f64>,
    /// The bounce (none if Newton found none).
    pub cycle: Option<Arc<BallCycleView>>,
    /// The start's offset (δv, δθ).
    pub perturbation: [f64; 2],
    /// The run ended (the ball came to rest on the table, or the simulation failed).
    pub stopped: bool,
}

impl SystemFrame for BallFrame {
    fn events(&self) -> usize {
        self.impacts
    }
    fn stopped(&self) -> bool {
        self.stopped
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        vec![
            ("ball".to_string(), [0.0, self.state[0]]),
            ("table".to_string(), [0.0, self.table_m]),
        ]
    }
    /// `t_s,y_m,v_m_s,phase_rad,table_m,after_impact`.
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let cols = [
            "t_s",
            "y_m",
            "v_m_s",
            "phase_rad",
            "table_m",
            "after_impact",
        ];
        let mut t = CsvTable::new(w, &cols)?;
        for s in &self.history {
            t.row((
                s.t_s,
                s.x[0],
                s.x[1],
                s.x[2],
                s.table_m,
                u8::from(s.after_impact),
            ))?;
        }
        t.finish().map(|_| ())
    }
    fn probe(&self) -> serde_json::Value {
        serde_json::json!({ "ball": {
            "state": self.state,
            "impacts": self.impacts,
            "iterates": self.iterates,
            "distances": self.distances,
            "z_star": self.cycle.as_ref().map(|c| c.z_star),
            "perturbation": self.perturbation,
            "stopped": self.stopped,
            "history_len": self.history.len(),
        }})
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}
