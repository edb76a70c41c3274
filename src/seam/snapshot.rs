//! Plain data sent from the simulation worker to the UI and the renderer: the shell's part
//! (time, status, playback) and the running system's [`SystemFrame`].

use std::sync::Arc;

use super::live::SystemFrame;
use super::system::Scenario;

/// Severity of a status message.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusLevel {
    /// Normal operation.
    Info,
    /// Something the user should know (a slow solve, a clamped input).
    Warning,
    /// A failure: no gait, a fall, a worker panic.
    Error,
}

/// A status line.
#[derive(Clone, Debug, PartialEq)]
pub struct Status {
    /// Severity.
    pub level: StatusLevel,
    /// The message (no wall-clock time in it: that is [`Status::elapsed_ms`], so that offscreen
    /// captures are the same from run to run).
    pub text: String,
    /// How long the work it reports took, ms (shown where timings are shown).
    pub elapsed_ms: Option<f64>,
}

impl Status {
    /// The text without the app's closing instruction ("…; press R to reset"): what a
    /// command line that runs a live system says.
    pub fn plain(&self) -> &str {
        self.text
            .rfind("; press R")
            .map_or(self.text.as_str(), |i| &self.text[..i])
    }

    /// An informational message.
    pub fn info(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Info,
            text: text.into(),
            elapsed_ms: None,
        }
    }

    /// A warning.
    pub fn warning(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Warning,
            text: text.into(),
            elapsed_ms: None,
        }
    }

    /// An error.
    pub fn error(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Error,
            text: text.into(),
            elapsed_ms: None,
        }
    }

    /// The same message, reporting work that took `ms`.
    pub fn took_ms(mut self, ms: f64) -> Self {
        self.elapsed_ms = Some(ms);
        self
    }

    /// The text with its time where timings are shown.
    pub fn shown(&self, show_timings: bool) -> String {
        match self.elapsed_ms {
            Some(ms) if show_timings => format!("{} ({ms:.0} ms)", self.text),
            _ => self.text.clone(),
        }
    }
}

/// Linear interpolation of uniformly spaced samples (and the field at them) at the fraction
/// `u` ∈ [0, 1] of the way from the first to the last (clamped).
pub fn interpolate<const N: usize>(
    cycle: &[[f64; N]],
    field: &[[f64; N]],
    u: f64,
) -> ([f64; N], [f64; N]) {
    let n = cycle.len().min(field.len());
    if n == 0 {
        return ([0.0; N], [0.0; N]);
    }
    let u = if u.is_finite() {
        u.clamp(0.0, 1.0)
    } else {
        0.0
    } * (n - 1) as f64;
    let i = (u.floor() as usize).min(n.saturating_sub(2));
    let w = (u - i as f64).clamp(0.0, 1.0);
    let j = (i + 1).min(n - 1);
    let lerp = |a: &[f64; N], b: &[f64; N]| std::array::from_fn(|k| a[k] + w * (b[k] - a[k]));
    (lerp(&cycle[i], &cycle[j]), lerp(&field[i], &field[j]))
}

/// Everything the UI and the renderer need for one frame.
#[derive(Clone, Debug)]
pub struct Snapshot {
    /// Increases with every snapshot the worker publishes.
    pub seq: u64,
    /// The menu entry shown.
    pub scenario: Scenario,
    /// Simulation time, s.
    pub t_s: f64,
    /// Status line.
    pub status: Status,
    /// Whether the simulation runs.
    pub playing: bool,
    /// Simulation speed (simulated seconds per real second).
    pub speed: f64,
    /// The running system's data; read it typed with [`Self::frame`].
    pub system: Arc<dyn SystemFrame>,
    /// What the time scrubber can show, if the system keeps a timeline.
    pub timeline: Option<crate::seam::Timeline>,
    /// The system is still planning what it runs ([`crate::seam::LiveSystem::preparing`]):
    /// its views show a card that says so, not a half-made cycle.
    pub preparing: bool,
    /// The configurations the last [`crate::seam::Command::Prepare`] asked for: how many
    /// of them are planned, of how many (none before a Prepare).
    pub prepared: Option<[usize; 2]>,
    /// The basin of the running cycle, once computed ([`crate::seam::Command::ComputeBasin`]),
    /// whatever the system.
    pub basin: Option<Arc<crate::methods::basin::BasinPicture>>,
    /// A basin is being computed.
    pub basin_pending: bool,
}

impl Snapshot {
    /// The system's frame as its own type, if the running system publishes that type.
    pub fn frame<F: SystemFrame>(&self) -> Option<&F> {
        self.system.as_any().downcast_ref()
    }

    /// Events (impacts, contact resets) since the last reset.
    pub fn events(&self) -> usize {
        self.system.events()
    }

    /// The system has failed (fallen, dropped) and waits for a reset.
    pub fn stopped(&self) -> bool {
        self.system.stopped()
    }
}
