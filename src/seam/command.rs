//! What the shell and the app ask of the simulation ([`Command`]) and how a session starts
//! ([`SessionConfig`]).

use super::system::{Scenario, SystemConfigs};

/// Largest allowed speed factor.
pub const MAX_SPEED: f64 = 8.0;
/// Smallest allowed speed factor.
pub const MIN_SPEED: f64 = 0.01;

/// A request to the simulation.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    /// Switch the scenario (resets).
    SetScenario(Scenario),
    /// Change the slope ψ, rad: re-solves the gait warm-started from the current one and resets
    /// the walker onto it.
    SetSlope {
        /// New slope, rad.
        slope_rad: f64,
    },
    /// Set the perturbation added to the cycle's start at every reset, in the running
    /// system's perturbation axes ([`super::Descriptor::perturbation`]: the walker's
    /// (δq1, δq̇1, δq2, δq̇2), the stick's (δr, δθ, δṙ, δθ̇, δφ̇), …).
    SetPerturbation {
        /// One value per axis, in its unit.
        dx: Vec<f64>,
    },
    /// Add `dx` (in the perturbation axes) to the current state now.
    Kick {
        /// One value per axis, in its unit.
        dx: Vec<f64>,
    },
    /// Push the running system at its push point (a linkage's hip) with an impulse, N·s
    /// (world x, y).
    Push {
        /// The impulse, N·s.
        impulse_ns: [f64; 2],
    },
    /// Run.
    Play,
    /// Stop.
    Pause,
    /// Run if stopped, stop if running.
    TogglePlay,
    /// While paused: advance to just after the next impact.
    StepOnce,
    /// Simulated seconds per real second (clamped to [`MIN_SPEED`], [`MAX_SPEED`]).
    SetSpeed(f64),
    /// Back to x*(0+) plus the perturbation.
    Reset,
    /// Pause and show the instant `t_s` of the recorded span ([`crate::seam::Timeline`]): the
    /// system rewinds to its last checkpoint before it and simulates on to it; play goes on
    /// from there.
    Seek {
        /// The instant, s (clamped to the span).
        t_s: f64,
    },
    /// Pause at the recorded event at `t_s`, exactly: just before its jump (x(T−)), or just
    /// after it (x(0+)) with `after`.
    SeekEvent {
        /// The event's time, s (one of [`crate::seam::Timeline::events_s`]).
        t_s: f64,
        /// Just after the jump instead of just before it.
        after: bool,
    },
    /// Switch the hip-torque controller of the actuated scenario on or off.
    SetController(bool),
    /// New LQR weights of the running system's controller, diag(Q) on its transverse state
    /// (also at the jump) and diag(R) on its inputs ([`super::Descriptor::q`], [`super::Descriptor::r`]);
    /// redesigns on the same cycle.
    SetGains {
        /// diag(Q).
        q: Vec<f64>,
        /// diag(R).
        r: Vec<f64>,
    },
    /// Set one of the running system's named parameters ([`super::Descriptor::parameters`]).
    SetParameter {
        /// Its name.
        name: &'static str,
        /// Its value, in its unit.
        value: f64,
    },
    /// Compute the bifurcation diagram of this walker over slopes `from_deg`..`to_deg`
    /// (`slopes` points): the period-1 branch, the period-doubling cascade and the brute-force
    /// walks (what `orbitscope sweep` computes).
    ComputeDiagram {
        /// First slope, degrees (> 0).
        from_deg: f64,
        /// Last slope, degrees (> from_deg, ≤ 30).
        to_deg: f64,
        /// Number of slopes (2..=1000).
        slopes: usize,
    },
    /// Compute the basin of the running system's cycle on its default 2-D slice (what
    /// `orbitscope basin` computes), on a thread of its own.
    ComputeBasin {
        /// Cells per side (2..=256).
        grid: usize,
    },
    /// Compute the running walker's linearization (what `orbitscope analyze compass
    /// --transverse` reports) on a thread of its own; it is kept current as the slope changes.
    ComputeLinearization,
    /// Show this configuration (a scenario file opened, a tour step): a system kept with the
    /// same configuration is resumed on its cycle, else one is started.
    Load(Box<SessionConfig>),
    /// Start the systems of these configurations and keep them, planning on their own threads,
    /// so that showing one later is at once (a tour's scenarios, when it starts).
    Prepare(Vec<SessionConfig>),
    /// Stop the worker.
    Shutdown,
    /// Makes the worker panic (tests of the UI's survival).
    #[doc(hidden)]
    DebugPanic,
}

/// How a session starts.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionConfig {
    /// The menu entry shown.
    pub scenario: Scenario,
    /// Start running.
    pub playing: bool,
    /// Speed factor.
    pub speed: f64,
    /// What each registered system starts from (and keeps while another is shown).
    pub systems: SystemConfigs,
}
