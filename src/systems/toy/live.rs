//! The lecture's toy system advanced in real time: θ̈ + θ = 0 on θ > 0 and the reset
//! θ̇+ = θ̇− sin θ̇− at θ = 0, started next to one of its cycles θ̇+ = 2πn + π/2 so that a
//! class can watch the semi-stability — a start above the cycle creeps back to it, a start
//! below drifts away to the next cycle down.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::Vector2;

use super::config::{DESCRIPTOR, MAX_CYCLE, ToySettings};
use super::frame::{ToyCycleView, ToyFrame, ToySample};
use super::planner::plan_toy_cycle;
use crate::dynamics::SimOptions;
use crate::live::{
    Driver, Failure, Held, Live, Motion, Parts, Plant, Player, Ran, Segment, push_bounded,
};
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Status, SystemFrame};
use crate::systems::toy::model::{ToyState, ToySystem};

/// History kept, samples (a dozen resets at the integrator's step).
const HISTORY_LEN: usize = 1500;
/// Return-map iterates kept.
const ITERATES_LEN: usize = 400;
/// Below this θ̇+ the motion has died out (v ↦ v sin v ≈ v² sends it to 0 in a few resets).
const REST_RAD_S: f64 = 1e-9;
/// Integration tolerance of the live run (as the walker's).
const LIVE_TOL: f64 = 1e-10;

/// The toy of `settings` simulated in real time.
pub fn start(settings: ToySettings) -> Box<dyn LiveSystem> {
    Box::new(Live::new(ToyLive::new(settings)))
}

/// The toy simulated in real time.
struct ToyLive {
    settings: ToySettings,
    cycles: Arc<Vec<ToyCycleView>>,
    player: Player<2, ToySample, VecDeque<f64>>,
}

/// The toy's part of the player: its field, its samples and θ̇+ after each reset (the
/// return map's iterates, the motion's trail).
struct Toy;

type ToyMotion = Motion<2, ToySample, VecDeque<f64>>;

impl Plant<2> for Toy {
    type Sample = ToySample;
    type Trail = VecDeque<f64>;

    fn event_name(&self) -> &'static str {
        "reset"
    }

    fn segment(&self, seg: &mut Segment<'_, 2, ToySample, VecDeque<f64>>) -> Ran {
        let t_end = seg.t_end_s();
        seg.run(&ToySystem, t_end, |t_s, x, after_reset| ToySample {
            t_s,
            x: (*x).into(),
            after_reset,
        })
    }

    fn jumped(
        &self,
        now: &mut ToyMotion,
        _pre: &ToyState,
        held: &Held<2, ToySample>,
    ) -> Option<Status> {
        let v = held.post[1];
        push_bounded(&mut now.trail, ITERATES_LEN, v);
        if v > REST_RAD_S {
            return None;
        }
        Some(if v <= 0.0 {
            Status::error(format!(
                "reset {}: dθ/dt+ = {v:.4} rad/s ≤ 0 sends the motion into θ < 0, where the toy is not defined; press R",
                now.events
            ))
        } else {
            Status::warning(format!(
                "reset {}: dθ/dt+ = {v:.2e} rad/s: the motion died out at θ = 0 (below the cycle n = 0, v ↦ v sin v ≈ v² goes to 0); press R",
                now.events
            ))
        })
    }

    fn failed(&self, now: &mut ToyMotion, why: Failure<'_>) -> Status {
        Status::error(format!(
            "simulation stopped after reset {}: {why}; press R",
            now.events
        ))
    }

    fn jump_note(&self, now: &ToyMotion) -> String {
        format!("dθ/dt+ = dθ/dt− sin dθ/dt− = {:.9} rad/s", now.x[1])
    }

    fn kick(&self, x: &mut ToyState, dx: &[f64]) {
        x[1] += dx[0];
    }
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
            // A half period of the oscillator is π s: "step" gives up after 5 s.
            player: Player::new(
                SimOptions::with_tol(LIVE_TOL),
                HISTORY_LEN,
                5.0,
                VecDeque::new(),
            ),
        };
        s.restart_on_cycle();
        if let Some(e) = failed {
            s.player.say(Status::error(e));
        }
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

    /// Back to (0, v*_n + δ), history cleared; the status says where it starts.
    fn restart_on_cycle(&mut self) {
        let v0 = self.v_star() + self.settings.perturbation_rad_s;
        let x0 = Vector2::new(0.0, v0);
        let mut iterates = VecDeque::with_capacity(ITERATES_LEN);
        iterates.push_back(v0);
        let first = ToySample {
            t_s: 0.0,
            x: x0.into(),
            after_reset: false,
        };
        self.player.start(x0, first, iterates);
        if v0 <= 0.0 {
            self.player.halt(Status::error(format!(
                "v = {v0:.4} rad/s ≤ 0 leaves θ ≥ 0 at once; choose a smaller δv"
            )));
        } else {
            let s = self.start_status();
            self.player.say(s);
        }
    }
}

impl Driver<2> for ToyLive {
    type Sample = ToySample;
    type Trail = VecDeque<f64>;
    type Plant<'a> = Toy;

    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn player(&self) -> &Player<2, ToySample, VecDeque<f64>> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 2> {
        (&mut self.player, Ok(Toy))
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            // (Checked against the descriptor by the shell: one δv, a cycle in 0..=3.)
            // Applies at the next reset, as the other systems' perturbations do.
            Command::SetPerturbation { ref dx } => self.settings.perturbation_rad_s = dx[0],
            Command::SetParameter {
                name: "cycle",
                value,
            } => {
                self.settings.cycle_n = value.round() as usize;
                self.restart();
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.restart_on_cycle();
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        let now = &self.player.now;
        Arc::new(ToyFrame {
            state: now.x.into(),
            resets: now.events,
            history: now.history.iter().copied().collect(),
            iterates: now.trail.iter().copied().collect(),
            cycles: self.cycles.clone(),
            cycle_n: self.settings.cycle_n,
            perturbation: self.settings.perturbation_rad_s,
            stopped: now.stopped,
        })
    }

    fn save(&self, config: &mut crate::seam::SystemConfigs) {
        config.set(self.settings);
    }
}
