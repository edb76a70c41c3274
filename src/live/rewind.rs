//! Rewinding the last few events: the time scrubber's memory.
//!
//! A system keeps a [`Rewind`] of checkpoints — its whole motion state (state, time, history,
//! footprints, the held jump) at its start, right after each event (impact, contact reset) and
//! where the user branched the motion (a kick, a push, new gains). To show any instant t of the
//! recorded span, the session restores the last checkpoint at or before t and simulates from
//! it to t: what is shown is the integrated motion, never an interpolation of stored samples,
//! and an event's x(T−) and x(0+) are reached exactly with "step" from the checkpoint before
//! it. Replaying from a checkpoint meets the recorded events again (to the integrator's
//! tolerance) and keeps the recorded future; a branch drops it.

use std::collections::VecDeque;

use crate::seam::{Mark, SAME_EVENT_S, Timeline};

/// Checkpoints kept: the start and the last few events ("the last few steps").
pub const CHECKPOINTS: usize = 10;
/// A system's checkpoints `C` (its motion state), newest last.
#[derive(Clone, Debug)]
pub struct Rewind<C> {
    points: VecDeque<(f64, Mark, C)>,
    end_s: f64,
}

impl<C: Clone> Default for Rewind<C> {
    fn default() -> Self {
        Self {
            points: VecDeque::with_capacity(CHECKPOINTS + 1),
            end_s: 0.0,
        }
    }
}

impl<C: Clone> Rewind<C> {
    /// Forgets everything.
    pub fn clear(&mut self) {
        self.points.clear();
        self.end_s = 0.0;
    }

    /// Records the motion state `c` at `t_s`. A start clears the past; a branch drops the
    /// recorded future; an event met again by a replay replaces its old checkpoint and keeps
    /// the future, a new one drops it.
    pub fn record(&mut self, t_s: f64, mark: Mark, c: C) {
        if !t_s.is_finite() {
            return;
        }
        match mark {
            Mark::Start => self.clear(),
            Mark::Branch => self.drop_after(t_s),
            Mark::Event => {
                if let Some(k) = self
                    .points
                    .iter()
                    .position(|p| p.1 == Mark::Event && (p.0 - t_s).abs() < SAME_EVENT_S)
                {
                    self.points[k] = (t_s, mark, c);
                    return;
                }
                self.drop_after(t_s);
            }
        }
        if mark != Mark::Event {
            self.end_s = t_s;
        }
        self.end_s = self.end_s.max(t_s);
        self.points.push_back((t_s, mark, c));
        while self.points.len() > CHECKPOINTS {
            self.points.pop_front();
        }
    }

    fn drop_after(&mut self, t_s: f64) {
        while self.points.back().is_some_and(|p| p.0 > t_s - SAME_EVENT_S) {
            self.points.pop_back();
        }
        self.end_s = self.end_s.min(t_s);
    }

    /// The motion reached `t_s` (the recorded span grows).
    pub fn reached(&mut self, t_s: f64) {
        if t_s.is_finite() && !self.points.is_empty() {
            self.end_s = self.end_s.max(t_s);
        }
    }

    /// The checkpoint to restore for showing `t_s`: the last one at or before it (strictly
    /// before with `strictly_before`), with its time.
    pub fn restore_point(&self, t_s: f64, strictly_before: bool) -> Option<(f64, &C)> {
        self.points
            .iter()
            .rev()
            .find(|p| {
                if strictly_before {
                    p.0 < t_s - SAME_EVENT_S
                } else {
                    p.0 <= t_s
                }
            })
            .map(|p| (p.0, &p.2))
    }

    /// A copy of [`Self::restore_point`]'s checkpoint.
    pub fn restored(&self, t_s: f64, strictly_before: bool) -> Option<C> {
        self.restore_point(t_s, strictly_before)
            .map(|(_, c)| c.clone())
    }

    /// The recorded span, once there is a checkpoint; `held`: the system shows an event's
    /// x(T−).
    pub fn timeline(&self, held: bool) -> Option<Timeline> {
        let first = self.points.front()?;
        Some(Timeline {
            start_s: first.0,
            end_s: self.end_s.max(first.0),
            events_s: self
                .points
                .iter()
                .filter(|p| p.1 == Mark::Event)
                .map(|p| p.0)
                .collect(),
            held,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_replay_keeps_the_future_and_a_branch_drops_it() {
        let mut r = Rewind::<u32>::default();
        r.record(0.0, Mark::Start, 0);
        for (k, t) in [0.7, 1.4, 2.1].into_iter().enumerate() {
            r.record(t, Mark::Event, k as u32 + 1);
        }
        r.reached(2.5);
        let tl = r.timeline(false).unwrap();
        assert_eq!(tl.events_s, vec![0.7, 1.4, 2.1]);
        assert_eq!((tl.start_s, tl.end_s), (0.0, 2.5));
        assert_eq!(r.restore_point(1.0, false), Some((0.7, &1)));
        assert_eq!(r.restore_point(1.4, true), Some((0.7, &1)));
        assert_eq!(r.restore_point(1.4, false), Some((1.4, &2)));
        // A replay meets 1.4 again (to 1e-10 s): the future stays.
        r.record(1.4 + 1e-10, Mark::Event, 20);
        let tl = r.timeline(false).unwrap();
        assert_eq!(tl.events_s.len(), 3);
        assert_eq!(tl.end_s, 2.5);
        // A kick at 1.0 drops what came after.
        r.record(1.0, Mark::Branch, 9);
        let tl = r.timeline(false).unwrap();
        assert_eq!(tl.events_s, vec![0.7]);
        assert_eq!(tl.end_s, 1.0);
        // The buttons' targets.
        let tl = Timeline {
            start_s: 0.0,
            end_s: 3.0,
            events_s: vec![0.7, 1.4, 2.1],
            held: false,
        };
        assert_eq!(tl.previous_event(1.4), Some(1.4));
        assert_eq!(tl.previous_event(1.0), Some(0.7));
        assert_eq!(tl.next_event(1.4), Some(2.1));
        assert_eq!(tl.previous_event(0.5), None);
        let held = Timeline { held: true, ..tl };
        assert_eq!(held.previous_event(1.4), Some(0.7));
        assert_eq!(held.next_event(1.4), Some(1.4));
    }

    #[test]
    fn only_the_last_few_are_kept() {
        let mut r = Rewind::<u32>::default();
        r.record(0.0, Mark::Start, 0);
        for k in 1..40 {
            r.record(k as f64, Mark::Event, k);
        }
        let tl = r.timeline(false).unwrap();
        assert_eq!(tl.events_s.len(), CHECKPOINTS);
        assert_eq!(tl.start_s, 30.0);
        assert_eq!(r.restore_point(10.0, false), None);
    }
}
