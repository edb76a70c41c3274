//! The toy system's published state: plain data for its views (the (θ, θ̇) plane with the
//! cycles, the return map with the live iterates, the distance to the chosen cycle).

use crate::table::CsvTable;
use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use crate::seam::SystemFrame;

/// One point of the toy's history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToySample {
    /// Simulation time, s.
    pub t_s: f64,
    /// (θ, θ̇), rad and rad/s.
    pub x: [f64; 2],
    /// True for the first sample after a reset (θ̇ jumped from θ̇− to θ̇− sin θ̇−).
    pub after_reset: bool,
}

/// A cycle θ̇+ = 2πn + π/2, found by the planner and checked by the simulated return map.
#[derive(Clone, Debug, PartialEq)]
pub struct ToyCycleView {
    /// n.
    pub n: usize,
    /// θ̇+ = v* found by the planner, rad/s.
    pub v_star: f64,
    /// The closed form 2πn + π/2.
    pub analytic: f64,
    /// P′(v*) of the simulated return map (central differences).
    pub multiplier: f64,
    /// P″(v*) (central differences).
    pub second_derivative: f64,
    /// What the second order says about its stability.
    pub verdict: String,
}

/// Everything the toy's views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct ToyFrame {
    /// Current state (θ, θ̇).
    pub state: [f64; 2],
    /// Resets since the last reset of the run.
    pub resets: usize,
    /// Recent samples, oldest first.
    pub history: Vec<ToySample>,
    /// θ̇+ after each reset, v0 (the start) first: the iterates of the return map on Γ+.
    pub iterates: Vec<f64>,
    /// The cycles n = 0.. (planned once; empty if planning failed).
    pub cycles: Arc<Vec<ToyCycleView>>,
    /// The cycle the run starts next to.
    pub cycle_n: usize,
    /// δθ̇+ of the start: the run starts at (0, v*_n + δ).
    pub perturbation: f64,
    /// The run ended (the reset sent θ̇+ ≤ 0: the motion leaves θ ≥ 0, where the toy is
    /// defined).
    pub stopped: bool,
}

impl ToyFrame {
    /// The chosen cycle, if planned.
    pub fn cycle(&self) -> Option<&ToyCycleView> {
        self.cycles.iter().find(|c| c.n == self.cycle_n)
    }
}

impl SystemFrame for ToyFrame {
    fn events(&self) -> usize {
        self.resets
    }
    fn stopped(&self) -> bool {
        self.stopped
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        vec![("state", self.state)]
            .into_iter()
            .map(|(name, p)| (name.to_string(), p))
            .collect()
    }
    /// `t_s,theta_rad,dtheta_rad_s,after_reset`.
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut t = CsvTable::new(w, &["t_s", "theta_rad", "dtheta_rad_s", "after_reset"])?;
        for s in &self.history {
            t.row((s.t_s, s.x[0], s.x[1], u8::from(s.after_reset)))?;
        }
        t.finish().map(|_| ())
    }
    fn probe(&self) -> serde_json::Value {
        serde_json::json!({ "toy": {
            "state": self.state,
            "resets": self.resets,
            "iterates": self.iterates,
            "cycle_n": self.cycle_n,
            "v_star": self.cycle().map(|c| c.v_star),
            "perturbation": self.perturbation,
            "stopped": self.stopped,
            "history_len": self.history.len(),
        }})
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}
