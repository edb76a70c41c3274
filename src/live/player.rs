//! One event player under every live system: it owns the motion — time, state, the held
//! event (x(T−) shown, x(0+) waiting), the history, the status — and plays it: simulate, "step"
//! to an event and across its jump, kick, rewind to a checkpoint, branch.
//!
//! A system supplies only what is its own through [`Plant`]: the field that drives a stretch
//! of motion (the passive model, the closed loop, the arc's constraint), what a history sample
//! holds, its bookkeeping at a jump (footprints, the contact point, distances to the cycle),
//! which guards end the motion, and its words. Everything the player owns is one value,
//! [`Motion`], so a checkpoint of the time scrubber restores all of it — status included — in
//! every system alike.

use std::collections::VecDeque;
use std::fmt::Debug;

use nalgebra::SVector;

use super::push_bounded;
use super::rewind::Rewind;
use crate::dynamics::{HybridSim, HybridSystem, SimError, SimOptions, StepOutcome};
use crate::seam::{Mark, Playback, Status, Timeline};

/// An event "step" stopped at: the system shows its x(T−), the jump is not applied yet.
#[derive(Clone, Debug)]
pub struct Held<const N: usize, S> {
    /// When it happens, s.
    pub t_s: f64,
    /// The state just after the jump, x(0+).
    pub post: SVector<f64, N>,
    /// The guard that fired.
    pub guard: usize,
    /// The history's sample at x(0+).
    pub sample: S,
}

/// The motion the player plays: everything a checkpoint restores.
#[derive(Clone, Debug)]
pub struct Motion<const N: usize, S, T> {
    /// Simulation time, s.
    pub t_s: f64,
    /// The state.
    pub x: SVector<f64, N>,
    /// Jumps applied since the start.
    pub events: usize,
    /// Time of the last jump (0 at the start), s.
    pub last_event_s: f64,
    /// The event "step" stopped at, if any.
    pub held: Option<Held<N, S>>,
    /// The motion failed (a fall, a drop, a stall) or ended (at rest) and waits for a reset.
    pub stopped: bool,
    /// The status line.
    pub status: Status,
    /// The recent samples, oldest first.
    pub history: VecDeque<S>,
    /// The system's own part of the motion (footprints, the contact point, distances).
    pub trail: T,
}

/// Why the motion stopped, for [`Plant::failed`].
#[derive(Debug)]
pub enum Failure<'a> {
    /// The simulation failed (a terminal guard, Zeno behaviour, a grazing crossing).
    Sim(&'a SimError),
    /// A guard of [`Plant::ends_at`] fired.
    Guard(usize),
}

impl std::fmt::Display for Failure<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Failure::Sim(e) => write!(f, "{e}"),
            Failure::Guard(g) => write!(f, "guard {g} fired"),
        }
    }
}

/// How a stretch of motion ended.
#[derive(Debug)]
pub enum Ran {
    /// At an event, held.
    Event,
    /// At the end time.
    EndTime,
    /// The simulation failed.
    Failed(SimError),
    /// The plant stopped the motion with this status (a stall).
    Stopped(Status),
}

/// One stretch of motion the player hands to [`Plant::segment`]: the plant picks the field
/// and runs it.
pub struct Segment<'a, const N: usize, S, T> {
    now: &'a mut Motion<N, S, T>,
    t_end_s: f64,
    opts: SimOptions,
    history_len: usize,
}

impl<const N: usize, S, T> Segment<'_, N, S, T> {
    /// The motion so far.
    pub fn motion(&self) -> &Motion<N, S, T> {
        self.now
    }

    /// Where the stretch ends at the latest, s.
    pub fn t_end_s(&self) -> f64 {
        self.t_end_s
    }

    /// Integrates `sys` from the motion's (t, x) to `t_end_s` (at most the stretch's end) or
    /// its first event, which is held; `sample` makes the history's entries (`true`: an
    /// x(0+)).
    pub fn run<H: HybridSystem<N> + ?Sized>(
        &mut self,
        sys: &H,
        t_end_s: f64,
        mut sample: impl FnMut(f64, &SVector<f64, N>, bool) -> S,
    ) -> Ran {
        let t_end_s = t_end_s.min(self.t_end_s);
        let now = &mut *self.now;
        let cap = self.history_len;
        let mut sim = match HybridSim::new(sys, now.t_s, now.x, self.opts) {
            Ok(sim) => sim,
            Err(e) => return Ran::Failed(e),
        };
        // The last state reached on the way: where a failed step leaves the motion.
        let mut last = (now.t_s, now.x);
        loop {
            match sim.step(t_end_s) {
                Ok(StepOutcome::InternalStep) => {
                    last = (sim.t(), *sim.state());
                    push_bounded(&mut now.history, cap, sample(last.0, &last.1, false));
                }
                Ok(StepOutcome::Event(ev)) => {
                    push_bounded(&mut now.history, cap, sample(ev.t_s, &ev.pre, false));
                    now.t_s = ev.t_s;
                    now.x = ev.pre;
                    now.held = Some(Held {
                        t_s: ev.t_s,
                        post: ev.post,
                        guard: ev.guard,
                        sample: sample(ev.t_s, &ev.post, true),
                    });
                    return Ran::Event;
                }
                Ok(StepOutcome::EndTime) => {
                    push_bounded(&mut now.history, cap, sample(sim.t(), sim.state(), false));
                    now.t_s = sim.t();
                    now.x = *sim.state();
                    return Ran::EndTime;
                }
                Err(e) => {
                    (now.t_s, now.x) = last;
                    if let SimError::Terminal { state, t_s, .. } = &e
                        && state.len() == N
                    {
                        now.t_s = *t_s;
                        now.x = SVector::from_column_slice(state);
                    }
                    return Ran::Failed(e);
                }
            }
        }
    }
}

/// What a system supplies to the player.
pub trait Plant<const N: usize> {
    /// A history sample.
    type Sample: Clone + Debug + Send;
    /// The system's own part of the motion.
    type Trail: Clone + Debug + Send;
    /// What an event is called ("impact", "strike", "contact reset", "reset").
    fn event_name(&self) -> &'static str;
    /// What the event of `guard` is called ("knee strike"); by default [`Self::event_name`].
    fn event_of(&self, guard: usize) -> &'static str {
        let _ = guard;
        self.event_name()
    }
    /// Plays one stretch: `seg.run(field, t_end, sample)` with the field that drives the
    /// motion from `seg.motion()` (the passive model, the closed loop, the current arc's).
    fn segment(&self, seg: &mut Segment<'_, N, Self::Sample, Self::Trail>) -> Ran;
    /// The system's bookkeeping after a jump (`now.x` is x(0+), its sample recorded, the
    /// event counted; `pre` was x(T−)). A status returned stops the motion there (it died
    /// out, it came to rest).
    fn jumped(
        &self,
        now: &mut Motion<N, Self::Sample, Self::Trail>,
        pre: &SVector<f64, N>,
        held: &Held<N, Self::Sample>,
    ) -> Option<Status> {
        let _ = (now, pre, held);
        None
    }
    /// A guard that ends the motion at its x(T−) instead of jumping (a fall).
    fn ends_at(&self, guard: usize) -> bool {
        let _ = guard;
        false
    }
    /// The status of a motion that stopped (`now` is where it stopped); by default "stopped
    /// at event k: why; press R".
    fn failed(&self, now: &mut Motion<N, Self::Sample, Self::Trail>, why: Failure<'_>) -> Status {
        Status::error(format!(
            "simulation stopped after {} {} (t = {:.4} s): {why}; press R to reset",
            self.event_name(),
            now.events,
            now.t_s
        ))
    }
    /// What "step" says after applying a jump, after "{event} k at t = …: " (by default the
    /// state x(0+)).
    fn jump_note(&self, now: &Motion<N, Self::Sample, Self::Trail>) -> String {
        format!("x(0+) = [{}]", fmt_state(now.x.as_slice()))
    }
    /// Adds a kick `dx` (in the system's perturbation axes) to the state; by default
    /// component by component.
    fn kick(&self, x: &mut SVector<f64, N>, dx: &[f64]) {
        for (x, d) in x.iter_mut().zip(dx) {
            *x += d;
        }
    }
}

/// A state as "a, b, c" with 6 decimals.
pub fn fmt_state(x: &[f64]) -> String {
    x.iter()
        .map(|v| format!("{v:.6}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The player: the motion now, its checkpoints and how it is integrated.
#[derive(Clone, Debug)]
pub struct Player<const N: usize, S, T> {
    /// The motion now.
    pub now: Motion<N, S, T>,
    /// Integration options of the live run.
    pub opts: SimOptions,
    /// Samples kept.
    history_len: usize,
    /// The motion stops as stalled after this long without an event ("step" looks this far
    /// for the next one), s.
    max_event_gap_s: f64,
    rewind: Rewind<Motion<N, S, T>>,
}

impl<const N: usize, S: Clone, T: Clone> Player<N, S, T> {
    /// A stopped player (nothing to play until [`Self::start`]) with an empty `trail`.
    pub fn new(opts: SimOptions, history_len: usize, max_event_gap_s: f64, trail: T) -> Self {
        Self {
            now: Motion {
                t_s: 0.0,
                x: SVector::zeros(),
                events: 0,
                last_event_s: 0.0,
                held: None,
                stopped: true,
                status: Status::info(""),
                history: VecDeque::with_capacity(history_len),
                trail,
            },
            opts,
            history_len: history_len.max(1),
            max_event_gap_s,
            rewind: Rewind::default(),
        }
    }

    /// Starts the motion at (0, `x0`) with `trail` and the first sample (the status is kept):
    /// the past is forgotten.
    pub fn start(&mut self, x0: SVector<f64, N>, first: S, trail: T) {
        let status = std::mem::replace(&mut self.now.status, Status::info(""));
        self.now = Motion {
            t_s: 0.0,
            x: x0,
            events: 0,
            last_event_s: 0.0,
            held: None,
            stopped: false,
            status,
            history: VecDeque::with_capacity(self.history_len),
            trail,
        };
        self.now.history.push_back(first);
        self.rewind.record(0.0, Mark::Start, self.now.clone());
    }

    /// Stops the motion with `status` (nothing can start: no cycle, a bad start).
    pub fn halt(&mut self, status: Status) {
        self.now.held = None;
        self.now.stopped = true;
        self.now.status = status;
    }

    /// Forgets the motion and its checkpoints: stopped at t = 0 with an empty history and
    /// `trail` (the status is kept).
    pub fn clear(&mut self, trail: T) {
        self.rewind.clear();
        self.now.t_s = 0.0;
        self.now.events = 0;
        self.now.last_event_s = 0.0;
        self.now.held = None;
        self.now.stopped = true;
        self.now.history.clear();
        self.now.trail = trail;
    }

    /// Replaces the status line.
    pub fn say(&mut self, status: Status) {
        self.now.status = status;
    }

    /// There is motion to play.
    pub fn running(&self) -> bool {
        !self.now.stopped
    }

    /// Applies the held jump, if any: the state jumps to x(0+), the sample and the event are
    /// recorded, the plant does its bookkeeping, a checkpoint is taken.
    pub fn apply_held<P: Plant<N, Sample = S, Trail = T>>(&mut self, plant: &P) {
        let Some(held) = self.now.held.take() else {
            return;
        };
        let pre = self.now.x;
        self.now.t_s = held.t_s;
        self.now.x = held.post;
        self.now.events += 1;
        self.now.last_event_s = held.t_s;
        push_bounded(&mut self.now.history, self.history_len, held.sample.clone());
        if let Some(s) = plant.jumped(&mut self.now, &pre, &held) {
            self.now.stopped = true;
            self.now.status = s;
        }
        self.rewind.record(held.t_s, Mark::Event, self.now.clone());
    }

    /// Plays to `t_end_s` through events (or, `until_event`, to the first one, held).
    pub fn run<P: Plant<N, Sample = S, Trail = T>>(
        &mut self,
        plant: &P,
        t_end_s: f64,
        until_event: bool,
    ) {
        while !self.now.stopped {
            self.apply_held(plant);
            if self.now.stopped {
                break;
            }
            let ran = plant.segment(&mut Segment {
                now: &mut self.now,
                t_end_s,
                opts: self.opts,
                history_len: self.history_len,
            });
            match ran {
                Ran::Event => {
                    let guard = self.now.held.as_ref().map_or(0, |h| h.guard);
                    if plant.ends_at(guard) {
                        self.now.held = None;
                        self.now.stopped = true;
                        self.now.status = plant.failed(&mut self.now, Failure::Guard(guard));
                        break;
                    }
                    if until_event {
                        break;
                    }
                }
                Ran::EndTime => break,
                Ran::Failed(e) => {
                    self.now.stopped = true;
                    self.now.status = plant.failed(&mut self.now, Failure::Sim(&e));
                    break;
                }
                Ran::Stopped(s) => {
                    self.now.stopped = true;
                    self.now.status = s;
                    break;
                }
            }
        }
        if !self.now.stopped && self.now.t_s - self.now.last_event_s > self.max_event_gap_s {
            self.now.stopped = true;
            self.now.status = Status::error(format!(
                "no {} within {} s after {} {} (it stalled, stands or rocks); press R to reset",
                plant.event_name(),
                self.max_event_gap_s,
                plant.event_name(),
                self.now.events
            ));
        }
        self.rewind.reached(self.now.t_s);
    }

    /// Plays `dt_s` seconds (nothing if stopped or `dt_s` is not a positive number).
    pub fn simulate<P: Plant<N, Sample = S, Trail = T>>(&mut self, plant: &P, dt_s: f64) {
        if self.now.stopped || dt_s <= 0.0 || !dt_s.is_finite() {
            return;
        }
        let t_end = self.now.t_s + dt_s;
        self.run(plant, t_end, false);
    }

    /// "step": on to the next event and stop just before its jump, at x(T−); from there,
    /// apply the jump and stop just after it, at x(0+). The status says which.
    pub fn step<P: Plant<N, Sample = S, Trail = T>>(&mut self, plant: &P) {
        if self.now.stopped {
            return;
        }
        if let Some((t_s, guard)) = self.now.held.as_ref().map(|h| (h.t_s, h.guard)) {
            self.apply_held(plant);
            if !self.now.stopped {
                self.now.status = Status::info(format!(
                    "{} at t = {t_s:.6} s (event {}): {}; step again for the next one",
                    plant.event_of(guard),
                    self.now.events,
                    plant.jump_note(&self.now)
                ));
            }
            return;
        }
        let t_end = self.now.t_s + self.max_event_gap_s;
        self.run(plant, t_end, true);
        if let Some(guard) = self.now.held.as_ref().map(|h| h.guard) {
            self.now.status = Status::info(format!(
                "stopped at the {}, event {} (t = {:.6} s), just before it: x(T−) = [{}]; step again for the jump",
                plant.event_of(guard),
                self.now.events + 1,
                self.now.t_s,
                fmt_state(self.now.x.as_slice())
            ));
        } else if !self.now.stopped {
            self.now.status = Status::warning(format!(
                "no {} within {:.1} s (t = {:.3} s)",
                plant.event_name(),
                self.max_event_gap_s,
                self.now.t_s
            ));
        }
    }

    /// Adds `dx` (one value per axis of `names`, in the system's perturbation axes) to the
    /// state now (a held jump is applied first); says so, or that there is nothing to kick.
    pub fn kick<P: Plant<N, Sample = S, Trail = T>>(
        &mut self,
        plant: &P,
        names: &[crate::seam::Axis],
        dx: &[f64],
    ) {
        if !self.change_state(plant, "kick", |x| plant.kick(x, dx)) {
            return;
        }
        let parts: Vec<String> = names
            .iter()
            .zip(dx)
            .filter(|(_, d)| **d != 0.0)
            .map(|(a, d)| {
                format!("{} {d:+.4} {}", a.name, a.unit)
                    .trim_end()
                    .to_string()
            })
            .collect();
        self.now.status = Status::info(format!(
            "kicked: {}",
            if parts.is_empty() {
                "nothing changed".to_string()
            } else {
                parts.join(", ")
            }
        ));
    }

    /// Changes the state now with `f` (`verb`: a kick, a push), a held jump applied first;
    /// false (and a warning "nothing to `verb`") if the motion is stopped.
    pub fn change_state<P: Plant<N, Sample = S, Trail = T>>(
        &mut self,
        plant: &P,
        verb: &str,
        f: impl FnOnce(&mut SVector<f64, N>),
    ) -> bool {
        if self.now.stopped {
            self.now.status = Status::warning(format!("nothing to {verb}: press R to reset first"));
            return false;
        }
        self.apply_held(plant);
        if self.now.stopped {
            return false;
        }
        f(&mut self.now.x);
        true
    }

    /// The recorded span the scrubber offers.
    pub fn timeline(&self) -> Option<Timeline> {
        self.rewind.timeline(self.now.held.is_some())
    }

    /// Back to the last checkpoint at or before `t_s` (strictly before with
    /// `strictly_before`), status included; false if there is none.
    pub fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool {
        match self.rewind.restored(t_s, strictly_before) {
            Some(m) => {
                self.now = m;
                true
            }
            None => false,
        }
    }

    /// The user changed the motion now: the recorded future is dropped.
    pub fn branch(&mut self) {
        if !self.now.stopped {
            self.rewind
                .record(self.now.t_s, Mark::Branch, self.now.clone());
        }
    }
}

impl<const N: usize, S: Clone, T: Clone> Playback for Player<N, S, T> {
    fn t_s(&self) -> f64 {
        self.now.t_s
    }
    fn status(&self) -> &Status {
        &self.now.status
    }
    fn say(&mut self, status: Status) {
        Player::say(self, status);
    }
    fn running(&self) -> bool {
        Player::running(self)
    }
    fn timeline(&self) -> Option<Timeline> {
        Player::timeline(self)
    }
    fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool {
        Player::rewind(self, t_s, strictly_before)
    }
    fn branch(&mut self) {
        Player::branch(self);
    }
}
