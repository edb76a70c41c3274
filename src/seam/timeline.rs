//! What the time scrubber offers ([`Timeline`]: the recorded span and its events) and why a
//! checkpoint was taken ([`Mark`]); the checkpoints themselves are the live engine's
//! (`crate::live::Rewind`).

/// Two event times closer than this are the same event met again by a replay, s.
pub const SAME_EVENT_S: f64 = 1e-6;

/// What the scrubber offers: the recorded span and its events.
#[derive(Clone, Debug, PartialEq)]
pub struct Timeline {
    /// The earliest instant that can be shown, s.
    pub start_s: f64,
    /// The latest instant recorded on the current branch, s.
    pub end_s: f64,
    /// The events' times in the span, oldest first, s.
    pub events_s: Vec<f64>,
    /// The system is held at an event, just before its jump (it shows x(T−)).
    pub held: bool,
}

impl Timeline {
    /// The event "back to the jump" goes to from time `t_s`: the last event before `t_s` —
    /// or the one at `t_s` itself when the system shows its x(0+) — with the system stopped
    /// just before that jump.
    pub fn previous_event(&self, t_s: f64) -> Option<f64> {
        let held = self.held;
        self.events_s.iter().rev().copied().find(|&e| {
            if held {
                e < t_s - SAME_EVENT_S
            } else {
                e <= t_s + SAME_EVENT_S
            }
        })
    }

    /// The event "on past the jump" goes to from `t_s`: the one held at `t_s`, else the next
    /// one after `t_s`, with the system shown just after its jump.
    pub fn next_event(&self, t_s: f64) -> Option<f64> {
        let held = self.held;
        self.events_s.iter().copied().find(|&e| {
            if held {
                e >= t_s - SAME_EVENT_S
            } else {
                e > t_s + SAME_EVENT_S
            }
        })
    }
}

/// Why a checkpoint was taken.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mark {
    /// A (re)start: everything before is forgotten.
    Start,
    /// Right after an event's jump.
    Event,
    /// The user changed the motion here (a kick, a push, new gains): the recorded future is
    /// dropped.
    Branch,
}
