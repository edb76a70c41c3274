//! The lecture's toy system advanced in real time: θ̈ + θ = 0 on θ > 0 and the reset
//! θ̇+ = θ̇− sin θ̇− at θ = 0, started next to one of its cycles θ̇+ = 2πn + π/2 so that a
//! class can watch the semi-stability — a start above the cycle creeps back to it, a start
//! below drifts away to the next cycle down.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::Vector2;

use super::frame::{ToyCycleView, ToyFrame, ToySample};
use super::planner::plan_toy_cycle;
use crate::dynamics::{HybridSim, SimError, SimOptions, StepOutcome};
use crate::live::{
    Axis, Command, Descriptor, Handled, LiveSystem, Mark, Rewind, Status, SystemFrame, Timeline,
};
use crate::systems::toy::model::{ToyState, ToySystem};

/// History kept, samples (a dozen resets at the integrator's step).
const HISTORY_LEN: usize = 1500;
/// Return-map iterates kept.
const ITERATES_LEN: usize = 400;
/// The cycles offered: n = 0..=MAX_CYCLE.
pub const MAX_CYCLE: usize = 3;
/// Below this θ̇+ the motion has died out (v ↦ v sin v ≈ v² sends it to 0 in a few resets).
const REST_RAD_S: f64 = 1e-9;
/// Integration tolerance of the live run (as the walker's).
const LIVE_TOL: f64 = 1e-10;

/// Where the toy starts: next to cycle `cycle_n`, at θ̇+ = v*_n + `perturbation_rad_s`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToySettings {
    /// n of the cycle θ̇+ = 2πn + π/2 (0..=[`MAX_CYCLE`]).
    pub cycle_n: usize,
    /// δv of the start, rad/s.
    pub perturbation_rad_s: f64,
}

impl Default for ToySettings {
    /// Cycle n = 1 (v* = 2π + π/2), started 0.05 rad/s above it: inside the one-sided basin
    /// (a start much above overshoots below the cycle in one reset).
    fn default() -> Self {
        Self {
            cycle_n: 1,
            perturbation_rad_s: 0.05,
        }
    }
}

/// What the toy takes: δv of the start (or of a kick) and the cycle to start next to.
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &[Axis::symmetric("δv", "rad/s", 1.0, 0.005)],
    q: &[],
    r: &[],
    parameters: &[Axis {
        name: "cycle",
        unit: "",
        min: 0.0,
        max: MAX_CYCLE as f64,
        step: 1.0,
    }],
};

/// The toy simulated in real time.
pub struct ToyLive {
    settings: ToySettings,
    cycles: Arc<Vec<ToyCycleView>>,
    sim_opts: SimOptions,
    t_s: f64,
    x: ToyState,
    resets: usize,
    history: VecDeque<ToySample>,
    iterates: VecDeque<f64>,
    stopped: bool,
    status: Status,
    /// "step" stopped the toy at a reset, just before it: (time, x(0+)).
    held_reset: Option<(f64, ToyState)>,
    /// The last few resets' checkpoints, for the time scrubber.
    rewind: Rewind<Motion>,
}

/// The toy's motion state: what a checkpoint of the time scrubber restores.
#[derive(Clone, Debug)]
struct Motion {
    t_s: f64,
    x: ToyState,
    resets: usize,
    history: VecDeque<ToySample>,
    iterates: VecDeque<f64>,
    stopped: bool,
    status: Status,
    held_reset: Option<(f64, ToyState)>,
}

impl ToyLive {
    /// Plans the cycles n = 0..=[`MAX_CYCLE`] (a few milliseconds) and starts next to the chosen
    /// one.
    pub fn new(settings: ToySettings) -> Self {
        let mut cycles = Vec::new();
        let mut failed = None;
        for n in 0..=MAX_CYCLE {
            // A guess a quarter turn below the answer, as `orbitscope analyze toy` does.
            let guess = 2.0 * std::f64::consts::PI * n as f64 + 1.2;
            match plan_toy_cycle(n, guess) {
                Ok(c) => {
                    cycles.push(ToyCycleView {
                        n,
                        v_star: c.theta_dot_plus,
                        analytic: c.analytic,
                        multiplier: c.multiplier,
                        second_derivative: c.second_derivative,
                        verdict: c.verdict,
                    });
                }
                Err(e) => failed = Some(format!("cycle n = {n} not planned: {e}")),
            }
        }
        let mut s = Self {
            settings: ToySettings {
                cycle_n: settings.cycle_n.min(MAX_CYCLE),
                perturbation_rad_s: if settings.perturbation_rad_s.is_finite() {
                    settings.perturbation_rad_s
                } else {
                    0.0
                },
            },
            cycles: Arc::new(cycles),
            sim_opts: SimOptions::with_tol(LIVE_TOL),
            t_s: 0.0,
            x: ToyState::zeros(),
            resets: 0,
            history: VecDeque::with_capacity(HISTORY_LEN),
            iterates: VecDeque::with_capacity(ITERATES_LEN),
            stopped: false,
            status: Status::info(""),
            held_reset: None,
            rewind: Rewind::default(),
        };
        s.restart();
        s.status = match failed {
            Some(e) => Status::error(e),
            None => s.start_status(),
        };
        s
    }

    /// v* of the chosen cycle: the planner's, or the closed form if planning failed.
    fn v_star(&self) -> f64 {
        self.cycles
            .iter()
            .find(|c| c.n == self.settings.cycle_n)
            .map_or(ToySystem::cycle_velocity(self.settings.cycle_n), |c| {
                c.v_star
            })
    }

    fn start_status(&self) -> Status {
        let d = self.settings.perturbation_rad_s;
        let side = if d > 0.0 {
            "above: watch it creep back (semi-stable from above)"
        } else if d < 0.0 {
            "below: watch it drift away (semi-stable: repelling from below)"
        } else {
            "on the cycle"
        };
        Status::info(format!(
            "toy: started at v = v* {d:+.3} rad/s next to the cycle n = {} (v* = 2πn + π/2 = {:.6} rad/s), {side}",
            self.settings.cycle_n,
            self.v_star()
        ))
    }

    /// Back to (0, v*_n + δ), history cleared.
    fn restart(&mut self) {
        self.held_reset = None;
        self.t_s = 0.0;
        self.resets = 0;
        self.stopped = false;
        self.history.clear();
        self.iterates.clear();
        let v0 = self.v_star() + self.settings.perturbation_rad_s;
        self.x = Vector2::new(0.0, v0);
        self.iterates.push_back(v0);
        self.history.push_back(ToySample {
            t_s: 0.0,
            x: self.x.into(),
            after_reset: false,
        });
        if v0 <= 0.0 {
            self.stopped = true;
            self.status = Status::error(format!(
                "v = {v0:.4} rad/s ≤ 0 leaves θ ≥ 0 at once; choose a smaller δv"
            ));
        }
        self.rewind.record(0.0, Mark::Start, self.motion());
    }

    /// The motion state now, for a checkpoint.
    fn motion(&self) -> Motion {
        Motion {
            t_s: self.t_s,
            x: self.x,
            resets: self.resets,
            history: self.history.clone(),
            iterates: self.iterates.clone(),
            stopped: self.stopped,
            status: self.status.clone(),
            held_reset: self.held_reset,
        }
    }

    /// Back to a checkpoint's motion state.
    fn set_motion(&mut self, m: Motion) {
        self.t_s = m.t_s;
        self.x = m.x;
        self.resets = m.resets;
        self.history = m.history;
        self.iterates = m.iterates;
        self.stopped = m.stopped;
        self.status = m.status;
        self.held_reset = m.held_reset;
    }

    fn push(&mut self, s: ToySample) {
        if self.history.len() == HISTORY_LEN {
            self.history.pop_front();
        }
        self.history.push_back(s);
    }

    /// Applies the reset "step" stopped at, if any: θ̇ jumps to θ̇− sin θ̇−.
    fn apply_held_reset(&mut self) {
        let Some((t_s, post)) = self.held_reset.take() else {
            return;
        };
        self.resets += 1;
        self.x = post;
        self.push(ToySample {
            t_s,
            x: post.into(),
            after_reset: true,
        });
        if self.iterates.len() == ITERATES_LEN {
            self.iterates.pop_front();
        }
        self.iterates.push_back(post[1]);
        self.rewind.record(t_s, Mark::Event, self.motion());
        if post[1] <= REST_RAD_S {
            self.stopped = true;
            self.status = if post[1] <= 0.0 {
                Status::error(format!(
                    "reset {}: dθ/dt+ = {:.4} rad/s ≤ 0 sends the motion into θ < 0, where the toy is not defined; press R",
                    self.resets, post[1]
                ))
            } else {
                Status::warning(format!(
                    "reset {}: dθ/dt+ = {:.2e} rad/s: the motion died out at θ = 0 (below the cycle n = 0, v ↦ v sin v ≈ v² goes to 0); press R",
                    self.resets, post[1]
                ))
            };
        }
    }

    /// Integrates to `t_end` (or to the next reset, which is then held).
    fn run_for(&mut self, t_end: f64, until_reset: bool) {
        let sys = ToySystem;
        let result = (|| -> Result<(), SimError> {
            let mut sim = HybridSim::new(&sys, self.t_s, self.x, self.sim_opts)?;
            loop {
                match sim.step(t_end)? {
                    StepOutcome::InternalStep => self.push(ToySample {
                        t_s: sim.t(),
                        x: (*sim.state()).into(),
                        after_reset: false,
                    }),
                    StepOutcome::Event(ev) => {
                        self.push(ToySample {
                            t_s: ev.t_s,
                            x: ev.pre.into(),
                            after_reset: false,
                        });
                        self.t_s = ev.t_s;
                        self.x = ev.pre;
                        self.held_reset = Some((ev.t_s, ev.post));
                        if until_reset {
                            return Ok(());
                        }
                        self.apply_held_reset();
                        if self.stopped {
                            return Ok(());
                        }
                    }
                    StepOutcome::EndTime => {
                        self.push(ToySample {
                            t_s: sim.t(),
                            x: (*sim.state()).into(),
                            after_reset: false,
                        });
                        self.t_s = sim.t();
                        self.x = *sim.state();
                        return Ok(());
                    }
                }
            }
        })();
        if let Err(e) = result {
            self.stopped = true;
            self.status = Status::error(format!(
                "simulation stopped after reset {}: {e}; press R",
                self.resets
            ));
        }
        self.rewind.reached(self.t_s);
    }
}

impl LiveSystem for ToyLive {
    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            // (Checked against the descriptor by the shell: one δv, a cycle in 0..=3.)
            // Applies at the next reset, as the other systems' perturbations do.
            Command::SetPerturbation { ref dx } => self.settings.perturbation_rad_s = dx[0],
            Command::Kick { ref dx } => {
                if self.stopped {
                    self.status = Status::warning("nothing to kick: reset the toy first");
                } else {
                    self.apply_held_reset();
                    self.x[1] += dx[0];
                    self.status =
                        Status::info(format!("kicked: dθ/dt changed by {:+.4} rad/s", dx[0]));
                }
            }
            Command::SetParameter {
                name: "cycle",
                value,
            } => {
                self.settings.cycle_n = value.round() as usize;
                self.restart();
                if !self.stopped {
                    self.status = self.start_status();
                }
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn simulate(&mut self, dt_s: f64) {
        if self.stopped || dt_s <= 0.0 || !dt_s.is_finite() {
            return;
        }
        self.apply_held_reset();
        if !self.stopped {
            self.run_for(self.t_s + dt_s, false);
        }
    }

    fn step_to_event(&mut self) {
        if self.stopped {
            return;
        }
        if let Some((t_s, post)) = self.held_reset {
            self.apply_held_reset();
            if !self.stopped {
                self.status = Status::info(format!(
                    "reset {} at t = {t_s:.6} s: dθ/dt+ = dθ/dt− sin dθ/dt− = {:.9} rad/s; step again for the next one",
                    self.resets, post[1]
                ));
            }
            return;
        }
        // A half period of the oscillator is π s: 5 s is a stalled run.
        self.run_for(self.t_s + 5.0, true);
        if self.held_reset.is_some() {
            self.status = Status::info(format!(
                "stopped at reset {} (t = {:.6} s), just before it: dθ/dt− = {:.9} rad/s; step again for the reset",
                self.resets + 1,
                self.t_s,
                self.x[1]
            ));
        }
    }

    fn reset(&mut self) {
        self.restart();
        if !self.stopped {
            self.status = self.start_status();
        }
    }

    fn can_run(&self) -> bool {
        !self.stopped
    }

    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn status(&self) -> &Status {
        &self.status
    }

    fn set_status(&mut self, status: Status) {
        self.status = status;
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        Arc::new(ToyFrame {
            state: self.x.into(),
            resets: self.resets,
            history: self.history.iter().copied().collect(),
            iterates: self.iterates.iter().copied().collect(),
            cycles: self.cycles.clone(),
            cycle_n: self.settings.cycle_n,
            perturbation: self.settings.perturbation_rad_s,
            stopped: self.stopped,
        })
    }

    fn save(&self, config: &mut crate::systems::SystemConfigs) {
        config.set(self.settings);
    }

    fn timeline(&self) -> Option<Timeline> {
        self.rewind.timeline(self.held_reset.is_some())
    }

    fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool {
        let m = self.rewind.restored(t_s, strictly_before);
        m.map(|m| self.set_motion(m)).is_some()
    }

    fn branch(&mut self) {
        self.rewind.record(self.t_s, Mark::Branch, self.motion());
    }
}
