//! A walking linkage's published state: plain data for its views — the mechanism drawn from
//! its links, mass points and named points (world frame), the combined phase portrait of every
//! link's angle, the gait's cycle and multipliers, and the distance to the gait after each
//! strike.

use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use crate::seam::SystemFrame;
use crate::table::CsvTable;

/// Most links a live linkage has (the gait's section is built for 1 to 3 links).
pub const MAX_LINKS: usize = 3;
/// Most state components: (q, q̇) per link.
pub const MAX_STATE: usize = 2 * MAX_LINKS;

/// One point of the history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkageSample {
    /// Simulation time, s.
    pub t_s: f64,
    /// (q_0, q̇_0, q_1, q̇_1, …), rad and rad/s; zero past the state's dimension.
    pub x: [f64; MAX_STATE],
    /// The first sample after a strike: the history jumps here from the previous sample.
    pub after_strike: bool,
}

/// A link drawn in the mechanism view.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkPose {
    /// The link's name.
    pub name: String,
    /// Its base (world frame, m).
    pub base: [f64; 2],
    /// Its tip.
    pub tip: [f64; 2],
}

/// The gait the live linkage walks around.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkageGaitView {
    /// x*(0+), just after the strike.
    pub fixed_point: Vec<f64>,
    /// x*(T−), just before it.
    pub pre_strike: Vec<f64>,
    /// The step's duration, s.
    pub period_s: f64,
    /// One step of the cycle, from x*(0+) to x*(T−), sampled every `cycle_dt_s` (the last
    /// sample is x*(T−)).
    pub cycle: Vec<[f64; MAX_STATE]>,
    /// The field f(x*(τ)) at each sample of the cycle.
    pub cycle_field: Vec<[f64; MAX_STATE]>,
    /// The sampling interval of the cycle, s.
    pub cycle_dt_s: f64,
    /// The normal of the post-strike section Γ+ at x*(0+) (angles only: the rates are free).
    pub normal_post: Vec<f64>,
    /// The gradient of the strike's guard at x*(T−) (the normal of Γ−).
    pub normal_pre: Vec<f64>,
    /// Multipliers (re, im) by the variational equations and the saltation matrix, by
    /// decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// The same by central differences of the simulated return map.
    pub multipliers_fd: Vec<[f64; 2]>,
    /// The two routes' largest distance.
    pub routes_distance: f64,
    /// Largest modulus.
    pub spectral_radius: f64,
    /// Newton's residual |P(z*) − z*| (a planned cycle: the planning equations' residual).
    pub residual: f64,
    /// What the two routes of the multipliers are (`multipliers`, then `multipliers_fd`).
    pub route_names: [&'static str; 2],
}

/// A motor's torque where it acts.
#[derive(Clone, Debug, PartialEq)]
pub struct MotorDraw {
    /// The motor's name.
    pub name: String,
    /// Its torque now, N·m (positive: counter-clockwise on its `on` link).
    pub torque_nm: f64,
    /// The joint it acts at (the `on` link's base), world frame.
    pub at: [f64; 2],
}

/// A planned linkage's controller, as the views show it.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlView {
    /// The transverse LQR is on (else v = 0: the constraint's torque alone).
    pub lqr_on: bool,
    /// The motors' torques now.
    pub motors: Vec<MotorDraw>,
    /// The torque limit, N·m.
    pub max_torque_nm: f64,
    /// The design's numbers.
    pub report: Arc<super::planned::LoopReport>,
}

/// Everything a walking linkage's views draw.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LinkageFrame {
    /// The scenario (a built-in name or a file).
    pub source: String,
    /// The slope, rad.
    pub slope_rad: f64,
    /// Links.
    pub dof: usize,
    /// The current state; zero past `2 dof`.
    pub state: [f64; MAX_STATE],
    /// Strikes since the last reset.
    pub strikes: usize,
    /// Time since the last strike, s.
    pub step_phase_s: f64,
    /// The links where they are now, root first.
    pub links: Vec<LinkPose>,
    /// The mass points: (position, mass kg), world frame.
    pub masses: Vec<([f64; 2], f64)>,
    /// The named points: (name, position).
    pub points: Vec<(String, [f64; 2])>,
    /// Drawn segments (no mass): (link, one end, the other end), world frame.
    pub shapes: Vec<(usize, [f64; 2], [f64; 2])>,
    /// The walk came to rest (the standing fixed point).
    pub at_rest: bool,
    /// Strikes other than the gait's since the last reset.
    pub other_strikes: usize,
    /// The stance contact, world frame.
    pub contact: [f64; 2],
    /// Recent contacts (footprints), oldest first.
    pub footprints: Vec<[f64; 2]>,
    /// The longest link, m (the views' length scale).
    pub scale_m: f64,
    /// Recent samples, oldest first.
    pub history: Vec<LinkageSample>,
    /// The gait (shared: it changes only with the slope).
    pub gait: Option<Arc<LinkageGaitView>>,
    /// |z_k − z*| on the post-strike section after each strike, the start first.
    pub distances: Vec<f64>,
    /// The offset added at every reset, in the state's axes.
    pub perturbation: Vec<f64>,
    /// Multiples of π taken off each angle in the phase portrait (so that a leg hanging
    /// down reads as its angle from the downward vertical).
    pub angle_offsets_rad: Vec<f64>,
    /// The run stopped (a fall, a failure) and waits for a reset.
    pub stopped: bool,
    /// A planned linkage's controller (none for a passive walker).
    pub control: Option<ControlView>,
}

impl LinkageGaitView {
    /// The cycle's sample and field nearest to `tau_s` after the strike.
    pub fn at_phase(&self, tau_s: f64) -> ([f64; MAX_STATE], [f64; MAX_STATE]) {
        let k = if self.cycle_dt_s > 0.0 {
            ((tau_s / self.cycle_dt_s).round().max(0.0) as usize).min(self.cycle.len() - 1)
        } else {
            0
        };
        (self.cycle[k], self.cycle_field[k])
    }
}

impl LinkageFrame {
    /// The state components shown: `2 dof`.
    pub fn state_dim(&self) -> usize {
        2 * self.dof
    }
}

impl SystemFrame for LinkageFrame {
    fn events(&self) -> usize {
        self.strikes
    }
    fn stopped(&self) -> bool {
        self.stopped
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        let mut out = vec![("contact".to_string(), self.contact)];
        for l in &self.links {
            out.push((format!("{} tip", l.name), l.tip));
        }
        out.extend(self.points.iter().cloned());
        out
    }
    /// `t_s,q0_rad,dq0_rad_s,…,after_strike`.
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let n = self.state_dim();
        let mut names: Vec<String> = Vec::with_capacity(n + 2);
        names.push("t_s".into());
        for k in 0..self.dof {
            names.push(format!("q{k}_rad"));
            names.push(format!("dq{k}_rad_s"));
        }
        names.push("after_strike".into());
        let header: Vec<&str> = names.iter().map(String::as_str).collect();
        let mut t = CsvTable::new(w, &header)?;
        for s in &self.history {
            let mut row: Vec<f64> = Vec::with_capacity(n + 2);
            row.push(s.t_s);
            row.extend_from_slice(&s.x[..n]);
            row.push(f64::from(u8::from(s.after_strike)));
            t.row(row)?;
        }
        t.finish().map(|_| ())
    }
    fn probe(&self) -> serde_json::Value {
        serde_json::json!({ "linkage": {
            "source": self.source,
            "dof": self.dof,
            "slope_rad": self.slope_rad,
            "perturbation": self.perturbation,
            "state": &self.state[..self.state_dim()],
            "strikes": self.strikes,
            "contact": self.contact,
            "distances": self.distances,
            "period_s": self.gait.as_ref().map(|g| g.period_s),
            "spectral_radius": self.gait.as_ref().map(|g| g.spectral_radius),
            "stopped": self.stopped,
            "at_rest": self.at_rest,
            "other_strikes": self.other_strikes,
            "history_len": self.history.len(),
            "lqr_on": self.control.as_ref().map(|c| c.lqr_on),
            "torques_nm": self.control.as_ref().map(|c| c.motors.iter().map(|m| m.torque_nm).collect::<Vec<_>>()),
            "lqr_q": self.control.as_ref().map(|c| c.report.weights.q.clone()),
        }})
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}
