//! Plain data sent from the simulation worker to the UI and the renderer.

use std::sync::Arc;

use crate::models::compass::CompassParams;
use crate::models::devil_stick::StickParams;

/// Which system is simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Scenario {
    /// The passive compass biped on a slope.
    #[default]
    Compass,
    /// The compass biped with a hip torque, stabilized on its period-1 gait by the hybrid
    /// transverse LQR (switchable, with adjustable Q and R).
    ActuatedCompass,
    /// The devil stick's propeller motion under the hybrid transverse LQR (switchable, with
    /// adjustable Q and R).
    DevilStick,
}

impl Scenario {
    /// All scenarios, in menu order.
    pub const ALL: [Scenario; 3] = [
        Scenario::Compass,
        Scenario::ActuatedCompass,
        Scenario::DevilStick,
    ];

    /// Name for menus and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Compass => "compass",
            Scenario::ActuatedCompass => "compass-lqr",
            Scenario::DevilStick => "devil-stick",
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
    /// Hip torque applied here, N·m (0 for the passive walker).
    pub torque_nm: f64,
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
        interpolate(&self.cycle, &self.cycle_field, tau_s / self.period_s)
    }
}

/// Linear interpolation of uniformly spaced samples (and the field at them) at the fraction
/// `u` ∈ [0, 1] of the way from the first to the last (clamped).
fn interpolate<const N: usize>(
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
    /// The devil stick (only in [`Scenario::DevilStick`]; the walker's fields then describe
    /// no motion: no gait, no history).
    pub stick: Option<StickFrame>,
    /// The walker's bifurcation diagram, once computed ([`super::Command::ComputeDiagram`]).
    pub diagram: Option<Arc<crate::analysis::sweep::SweepReport>>,
    /// A bifurcation diagram is being computed (on its own thread).
    pub diagram_pending: bool,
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
    /// The closed-loop transverse multipliers (re, im), by decreasing modulus.
    pub closed_loop_multipliers: [[f64; 2]; 3],
    /// Hip torque at the current state, N·m.
    pub torque_nm: f64,
}

/// One point of the devil stick's history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StickSample {
    /// Simulation time, s.
    pub t_s: f64,
    /// State (r, θ, φ, ṙ, θ̇, φ̇), m, rad, rad, m/s, rad/s, rad/s.
    pub x: [f64; 6],
    /// Applied hand force (Ft, Fn), N.
    pub force_n: [f64; 2],
    /// The controller wanted a force outside the friction cone (it was clipped).
    pub clipped: bool,
    /// |x⊥| with I scaled (see `propeller_control::scaled_norm`).
    pub transverse_norm: f64,
    /// True for the first sample after a contact reset (φ jumped from 2π to 0).
    pub after_reset: bool,
}

/// The planned propeller cycle, sampled uniformly in φ ∈ [0, 2π].
#[derive(Clone, Debug, PartialEq)]
pub struct StickCycleView {
    /// Revolution period T, s.
    pub period_s: f64,
    /// φ̇*(0), rad/s.
    pub spin0_rad_s: f64,
    /// Contact point at φ = 0, m.
    pub contact_offset_m: f64,
    /// Largest residual of the cycle conditions.
    pub residual: f64,
    /// Smallest friction-cone margin along the cycle, rad.
    pub min_margin_rad: f64,
    /// Cone half-angle atan μ, rad.
    pub cone_half_angle_rad: f64,
    /// Smallest and largest nominal normal force, N.
    pub normal_range_n: [f64; 2],
    /// Nominal (Ft, Fn) at the samples, N.
    pub forces_n: Vec<[f64; 2]>,
    /// x*(φ) at the samples.
    pub cycle: Vec<[f64; 6]>,
    /// The nominal closed-loop field at the samples.
    pub cycle_field: Vec<[f64; 6]>,
    /// The stick's points (centre of mass, ends, contact, hand) at the samples, m.
    pub points: Vec<[[f64; 2]; 5]>,
}

impl StickCycleView {
    /// The cycle and its field interpolated at φ (clamped to [0, 2π]).
    pub fn at_phi(&self, phi_rad: f64) -> ([f64; 6], [f64; 6]) {
        interpolate(
            &self.cycle,
            &self.cycle_field,
            phi_rad / std::f64::consts::TAU,
        )
    }
}

/// The devil stick's hybrid transverse LQR, as shown in the panels.
#[derive(Clone, Debug, PartialEq)]
pub struct StickControllerView {
    /// diag(Q) on x⊥ = [I, y1, y2, ẏ1, ẏ2].
    pub q: [f64; 5],
    /// diag(R) on v = (ÿ1, ÿ2).
    pub r: [f64; 2],
    /// Open-loop transverse multipliers (re, im).
    pub open_loop_multipliers: Vec<[f64; 2]>,
    /// Closed-loop transverse multipliers (re, im), linear prediction.
    pub closed_loop_multipliers: Vec<[f64; 2]>,
    /// Largest closed-loop modulus.
    pub closed_loop_radius: f64,
    /// Periods the Riccati sweep took to become periodic.
    pub riccati_periods: usize,
    /// Wall-clock time of the design, ms.
    pub design_ms: f64,
    /// The closed loop from the default perturbation: the fraction of its samples clipped
    /// into the friction cone.
    pub saturated_fraction: f64,
    /// Set when that run saturates or drops the stick (the linear ρ then misleads).
    pub saturation_warning: Option<String>,
}

/// Everything the devil-stick views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct StickFrame {
    /// The stick.
    pub params: StickParams,
    /// The planned cycle (None when planning failed).
    pub cycle: Option<Arc<StickCycleView>>,
    /// The controller (None when the design failed).
    pub controller: Option<Arc<StickControllerView>>,
    /// Whether the feedback is applied (else the nominal forces are replayed).
    pub controller_on: bool,
    /// Current state (r, θ, φ, ṙ, θ̇, φ̇).
    pub state: [f64; 6],
    /// Centre of mass, end at +L/2, end at −L/2, contact point, hand-stick centre, m.
    pub points: [[f64; 2]; 5],
    /// The same points of the cycle's state at the current φ (the "ghost").
    pub nominal_points: [[f64; 2]; 5],
    /// Applied hand force (Ft, Fn), N.
    pub force_n: [f64; 2],
    /// Force the controller wanted before the friction-cone clipping, N.
    pub wanted_force_n: [f64; 2],
    /// x⊥ = [I, y1, y2, ẏ1, ẏ2] now.
    pub transverse: [f64; 5],
    /// Its scaled norm.
    pub transverse_norm: f64,
    /// Revolutions since the last reset.
    pub revolution: usize,
    /// Time since the last contact reset, s.
    pub time_since_reset_s: f64,
    /// Recent samples, oldest first.
    pub history: Vec<StickSample>,
    /// The perturbation (δr, δθ, δṙ, δθ̇, δφ̇) added to x*(0) at every reset.
    pub perturbation: [f64; 5],
    /// True after a drop.
    pub dropped: bool,
    /// The cycle is still being planned (on its own thread).
    pub planning: bool,
}
