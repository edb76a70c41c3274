//! Plain data sent from the simulation worker to the UI and the renderer.

use std::sync::Arc;

use crate::models::compass::CompassParams;

/// Which system is simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Scenario {
    /// The passive compass biped on a slope.
    #[default]
    Compass,
    /// The compass biped with a hip torque, stabilized on its period-1 gait by the hybrid
    /// transverse LQR (switchable, with adjustable Q and R).
    ActuatedCompass,
}

impl Scenario {
    /// All scenarios, in menu order.
    pub const ALL: [Scenario; 2] = [Scenario::Compass, Scenario::ActuatedCompass];

    /// Name for menus and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Compass => "compass",
            Scenario::ActuatedCompass => "compass-lqr",
        }
    }

    /// Parses a command-line name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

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
    /// The message.
    pub text: String,
}

impl Status {
    /// An informational message.
    pub fn info(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Info,
            text: text.into(),
        }
    }

    /// A warning.
    pub fn warning(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Warning,
            text: text.into(),
        }
    }

    /// An error.
    pub fn error(text: impl Into<String>) -> Self {
        Self {
            level: StatusLevel::Error,
            text: text.into(),
        }
    }
}

/// One point of the state history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Simulation time, s.
    pub t_s: f64,
    /// State (q1, q̇1, q2, q̇2), rad and rad/s.
    pub x: [f64; 4],
    /// True for the first sample after an impact: the history jumps here from the previous
    /// (pre-impact) sample.
    pub after_impact: bool,
}

/// World-frame positions of the walker's points, m (x along the level ground, y up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WalkerPose {
    /// Stance foot.
    pub stance_foot: [f64; 2],
    /// Stance-leg mass.
    pub stance_mass: [f64; 2],
    /// Hip.
    pub hip: [f64; 2],
    /// Swing-leg mass.
    pub swing_mass: [f64; 2],
    /// Swing foot.
    pub swing_foot: [f64; 2],
}

/// The current period-1 gait, its linearization and the geometry the views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitView {
    /// Slope ψ, rad.
    pub slope_rad: f64,
    /// Step period Te, s.
    pub period_s: f64,
    /// x*(0+), just after the impact.
    pub fixed_point: [f64; 4],
    /// x*(Te−), just before the impact.
    pub pre_impact: [f64; 4],
    /// Nontrivial multipliers (re, im), by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Largest multiplier modulus.
    pub spectral_radius: f64,
    /// The cycle x*(τ) sampled uniformly on [0, Te] (first = x*(0+), last = x*(Te−)).
    pub cycle: Vec<[f64; 4]>,
    /// The vector field f(x*(τ)) at the same samples.
    pub cycle_field: Vec<[f64; 4]>,
    /// The lecture's normal m+ of Γ+ at x*(0+).
    pub normal_post: [f64; 4],
    /// The normal of Γ− at x*(Te−).
    pub normal_pre: [f64; 4],
    /// Newton iterations of the last solve.
    pub newton_iterations: usize,
    /// Residual |P(z) − z| of the last solve.
    pub newton_residual: f64,
    /// Wall-clock time of the solve, ms.
    pub solve_ms: f64,
    /// The reduced dynamics on the constraint q2 = φ(q1) recovered from the cycle, if it
    /// could be recovered.
    pub reduced: Option<ReducedView>,
}

/// The (θ, θ̇) plane of the constraint manifold Z: θ = q1, the cycle's θ̇*(θ)² and the curves
/// γ± = Γ± ∩ Z (the lines θ = θ±).
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedView {
    /// θ*(0+): γ+ is the line θ = θ+.
    pub theta_plus: f64,
    /// θ*(Te−): γ− is the line θ = θ−.
    pub theta_minus: f64,
    /// A θ grid over the arc (with a margin), rad.
    pub theta: Vec<f64>,
    /// θ̇*(θ)² at the grid: the level set I = 0 is θ̇² = this, and I = c is θ̇² = this + c.
    pub theta_dot_sq: Vec<f64>,
}

impl GaitView {
    /// The cycle sample nearest to phase `tau_s` ∈ [0, Te] and the field there.
    pub fn at_phase(&self, tau_s: f64) -> ([f64; 4], [f64; 4]) {
        let n = self.cycle.len();
        if n == 0 {
            return ([0.0; 4], [0.0; 4]);
        }
        let u = (tau_s / self.period_s).clamp(0.0, 1.0) * (n - 1) as f64;
        let i = (u.floor() as usize).min(n.saturating_sub(2));
        let w = (u - i as f64).clamp(0.0, 1.0);
        let j = (i + 1).min(n - 1);
        let lerp = |a: &[f64; 4], b: &[f64; 4]| std::array::from_fn(|k| a[k] + w * (b[k] - a[k]));
        (
            lerp(&self.cycle[i], &self.cycle[j]),
            lerp(&self.cycle_field[i], &self.cycle_field[j]),
        )
    }
}

/// Everything the UI and the renderer need for one frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    /// Increases with every snapshot the worker publishes.
    pub seq: u64,
    /// The system.
    pub scenario: Scenario,
    /// The walker's parameters (slope included).
    pub params: CompassParams,
    /// Simulation time, s.
    pub t_s: f64,
    /// Current state (q1, q̇1, q2, q̇2).
    pub state: [f64; 4],
    /// Steps completed since the last reset.
    pub step_index: usize,
    /// Time since the last impact (the cursor on the cycle), s.
    pub step_phase_s: f64,
    /// Where the walker's points are.
    pub pose: WalkerPose,
    /// Recent footprints (world frame, m), oldest first.
    pub footprints: Vec<[f64; 2]>,
    /// Recent states, oldest first.
    pub history: Vec<Sample>,
    /// The current gait, if one was found at this slope.
    pub gait: Option<Arc<GaitView>>,
    /// Status line.
    pub status: Status,
    /// Whether the simulation runs.
    pub playing: bool,
    /// Simulation speed (simulated seconds per real second).
    pub speed: f64,
    /// The perturbation added to x*(0+) on reset.
    pub perturbation: [f64; 4],
    /// True after a fall (the walker stays down until a reset).
    pub fallen: bool,
    /// Gait solves since the session started (slope changes actually applied).
    pub gait_solves: u64,
    /// I(q1, q̇1) of the current state about the cycle (None without a constraint).
    pub integral: Option<f64>,
    /// The controller of the actuated scenario, if designed.
    pub controller: Option<ControllerView>,
}

/// The hybrid transverse LQR of the actuated compass, as shown in the panels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerView {
    /// Whether the torque is applied.
    pub on: bool,
    /// diag(Q) on x⊥ = [I, y, ẏ].
    pub q: [f64; 3],
    /// R.
    pub r: f64,
    /// Largest open-loop multiplier modulus.
    pub open_loop_radius: f64,
    /// Largest closed-loop multiplier modulus (linear prediction).
    pub closed_loop_radius: f64,
    /// Hip torque at the current state, N·m.
    pub torque_nm: f64,
}
