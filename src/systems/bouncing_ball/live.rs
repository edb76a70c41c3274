//! The ball advanced in real time: its bounce found once (Newton shooting, a few
//! milliseconds), the run from the bounce plus the start's offset, impact after impact, with the
//! iterates of the impact map and their distance to the bounce.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::Vector2;

use super::config::{BallConfig, DESCRIPTOR};
use super::frame::{BallCycleView, BallFrame, BallSample};
use super::model::{AfterImpact, BallState, BallSystem, closed_form};
use crate::dynamics::{SimError, SimOptions};
use crate::live::{
    Driver, Failure, Held, Live, Motion, Parts, Plant, Player, Ran, Segment, push_bounded,
};
use crate::methods::poincare::Section;
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Status, SystemConfigs, SystemFrame};

/// History kept, samples.
const HISTORY_LEN: usize = 1500;
/// Iterates kept.
const ITERATES_LEN: usize = 400;

/// The ball of `config` simulated in real time.
pub fn start(config: BallConfig) -> Box<dyn LiveSystem> {
    Box::new(Live::new(BallLive::new(config)))
}

/// The live ball.
struct BallLive {
    config: BallConfig,
    cycle: Option<Arc<BallCycleView>>,
    player: Player<3, BallSample, Trail>,
}

/// The ball's own part of the motion: the impact map's iterates and their distance to z*.
#[derive(Clone, Debug, Default)]
struct Trail {
    iterates: VecDeque<[f64; 2]>,
    distances: VecDeque<f64>,
}

/// The ball's part of the player.
struct Ball<'a> {
    sys: BallSystem,
    z_star: Option<&'a [f64; 2]>,
}

impl Ball<'_> {
    fn sample(&self, t_s: f64, x: &BallState, after_impact: bool) -> BallSample {
        BallSample {
            t_s,
            x: (*x).into(),
            table_m: self.sys.params.table_m(x[2]),
            after_impact,
        }
    }
}

impl Plant<3> for Ball<'_> {
    type Sample = BallSample;
    type Trail = Trail;

    fn event_name(&self) -> &'static str {
        "impact"
    }

    fn segment(&self, seg: &mut Segment<'_, 3, BallSample, Trail>) -> Ran {
        let t_end = seg.t_end_s();
        seg.run(&self.sys, t_end, |t, x, after| self.sample(t, x, after))
    }

    fn jumped(
        &self,
        now: &mut Motion<3, BallSample, Trail>,
        _pre: &BallState,
        held: &Held<3, BallSample>,
    ) -> Option<Status> {
        let z = [held.post[2], held.post[1]];
        push_bounded(&mut now.trail.iterates, ITERATES_LEN, z);
        if let Some(s) = self.z_star {
            let d = (z[0] - s[0]).hypot(z[1] - s[1]);
            push_bounded(&mut now.trail.distances, ITERATES_LEN, d);
        }
        None
    }

    fn failed(&self, now: &mut Motion<3, BallSample, Trail>, why: Failure<'_>) -> Status {
        match why {
            Failure::Sim(SimError::Zeno { .. }) => Status::warning(format!(
                "the ball came to rest on the table after {} impacts (t = {:.4} s): the bounces piled up ever closer; press R",
                now.events, now.t_s
            )),
            other => Status::error(format!(
                "simulation stopped after impact {}: {other}; press R",
                now.events
            )),
        }
    }

    fn jump_note(&self, now: &Motion<3, BallSample, Trail>) -> String {
        format!(
            "v+ = −e v− + (1 + e) ṡ = {:.6} m/s at the phase {:.6} rad",
            now.x[1], now.x[2]
        )
    }

    /// δv on the ball; δθ moves the table's phase where the table stays below the ball.
    fn kick(&self, x: &mut BallState, dx: &[f64]) {
        x[1] += dx[0];
        if x[0] > self.sys.params.table_m(x[2] + dx[1]) {
            x[2] += dx[1];
        }
    }
}

impl BallLive {
    fn new(config: BallConfig) -> Self {
        let mut s = Self {
            config,
            cycle: None,
            // The flight lasts a period of the table (0.2 s by default): none in 20 periods is
            // a stalled ball.
            player: Player::new(
                SimOptions::with_tol(super::TOL),
                HISTORY_LEN,
                20.0 / config.params.frequency_hz,
                Trail::default(),
            ),
        };
        s.find_bounce();
        s.restart_on_bounce();
        s
    }

    /// The bounce by Newton shooting, with its closed form beside it.
    fn find_bounce(&mut self) {
        let p = self.config.params;
        let orbit = match super::bounce(&p) {
            Ok(found) => found,
            Err(e) => {
                self.cycle = None;
                self.player
                    .say(Status::error(format!("no period-1 bounce: {e}")));
                return;
            }
        };
        let cycle = super::cycle_of(&p, &orbit);
        let z = orbit.points[0];
        let closed = closed_form(&p, 1);
        let flight = (0..=100)
            .map(|k| {
                let t = orbit.step_durations_s[0] * k as f64 / 100.0;
                let y = p.table_m(z[0]) + z[1] * t - 0.5 * p.gravity_m_s2 * t * t;
                [t, y, p.table_m(z[0] + p.omega_rad_s() * t)]
            })
            .collect();
        self.cycle = Some(Arc::new(BallCycleView {
            z_star: [z[0], z[1]],
            period_s: orbit.step_durations_s[0],
            multipliers: cycle.multipliers,
            closed_z: closed.map(|c| [c.phase_rad, c.velocity_m_s]),
            closed_multipliers: closed.map_or_else(Vec::new, |c| {
                crate::seam::cycle::pairs(&crate::methods::poincare::multipliers(&c.jacobian))
            }),
            fold_and_doubling_m: closed.map(|c| [c.fold_amplitude_m, c.doubling_amplitude_m]),
            flight,
            unphysical: cycle.unphysical.unwrap_or_default(),
        }));
    }

    /// Back to z* plus the offset (from (π/4, gT/2) without a bounce, to show what happens).
    fn restart_on_bounce(&mut self) {
        let p = self.config.params;
        let z_star = self.cycle.as_ref().map_or(
            [
                std::f64::consts::FRAC_PI_4,
                0.5 * p.gravity_m_s2 / p.frequency_hz,
            ],
            |c| c.z_star,
        );
        let d = self.config.perturbation;
        let z0 = Vector2::new(z_star[0] + d[1], z_star[1] + d[0]);
        let x0 = AfterImpact { params: p }.lift(&z0);
        let mut trail = Trail::default();
        trail.iterates.push_back([z0[0], z0[1]]);
        trail.distances.push_back(d[0].hypot(d[1]));
        let (player, ball) = self.split();
        let first = ball.map(|b| b.sample(0.0, &x0, false));
        if let Ok(first) = first {
            player.start(x0, first, trail);
        }
        if x0[1] <= p.table_velocity_m_s(x0[2]) {
            self.player.halt(Status::error(
                "the start does not leave the table (v ≤ ṡ): choose a larger δv",
            ));
        } else {
            let s = self.start_status();
            self.player.say(s);
        }
    }

    fn start_status(&self) -> Status {
        match &self.cycle {
            Some(c) => {
                let rho = c
                    .multipliers
                    .iter()
                    .map(|m| m[0].hypot(m[1]))
                    .fold(0.0, f64::max);
                Status::info(format!(
                    "bouncing ball: bounce every {:.4} s at the phase θ* = {:.6} rad, v* = {:.6} m/s, ρ = {rho:.4} ({}); started {:?} from it",
                    c.period_s,
                    c.z_star[0],
                    c.z_star[1],
                    if rho < 1.0 { "stable" } else { "unstable" },
                    self.config.perturbation
                ))
            }
            None => self.player.now.status.clone(),
        }
    }
}

impl Driver<3> for BallLive {
    type Sample = BallSample;
    type Trail = Trail;
    type Plant<'a> = Ball<'a>;

    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn player(&self) -> &Player<3, BallSample, Trail> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 3> {
        let ball = Ball {
            sys: BallSystem {
                params: self.config.params,
            },
            z_star: self.cycle.as_ref().map(|c| &c.z_star),
        };
        (&mut self.player, Ok(ball))
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match cmd {
            // (Checked against the descriptor by the shell: two values in range.)
            Command::SetPerturbation { dx } => self.config.perturbation = [dx[0], dx[1]],
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.restart_on_bounce();
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        let now = &self.player.now;
        Arc::new(BallFrame {
            params: self.config.params,
            state: now.x.into(),
            table_m: self.config.params.table_m(now.x[2]),
            impacts: now.events,
            history: now.history.iter().copied().collect(),
            iterates: now.trail.iterates.iter().copied().collect(),
            distances: now.trail.distances.iter().copied().collect(),
            cycle: self.cycle.clone(),
            perturbation: self.config.perturbation,
            stopped: now.stopped,
        })
    }

    fn save(&self, configs: &mut SystemConfigs) {
        configs.set(self.config);
    }
}
