//! Hybrid dynamical systems: a vector field, guards with crossing directions and enabling
//! conditions, and a reset map per guard — plus a stepper that locates guard crossings exactly on
//! the integrator's dense output and applies the resets.
//!
//! The stepper ([`HybridSim`]) is generic over what it carries along: a bare state
//! (`SVector<f64, N>`) or a state with its state-transition matrix ([`Variational`]). In the
//! second case the reset also maps the transition matrix through the saltation matrix
//! `S = DΔ + (f⁺ − DΔ f⁻) nᵀ / (nᵀ f⁻)`, so the monodromy of a hybrid cycle comes out exact to
//! integrator tolerance.
//!
//! Stop reasons are explicit ([`StepOutcome`]): an internal step, a guard event (with the state
//! just before and just after the reset), or the end time. Falls (terminal guards), Zeno
//! behaviour, grazing crossings and step-size collapse are typed errors ([`SimError`]).

use nalgebra::{SMatrix, SVector};

use super::dop853::{Dop853, IntegratorOptions, IntegratorStats, StepError};
use super::state::{OdeState, Variational};

/// In which sense a guard function must cross zero to fire.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CrossingDirection {
    /// From g > 0 to g ≤ 0.
    Decreasing,
    /// From g < 0 to g ≥ 0.
    Increasing,
    /// Either way.
    Either,
}

/// What happens when a guard fires.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GuardKind {
    /// The reset map of this guard is applied and the simulation goes on.
    Reset,
    /// The simulation stops with [`SimError::Terminal`] (e.g. the walker fell).
    Terminal,
}

/// Static description of one guard.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct GuardInfo {
    /// Short human-readable name ("heel strike", "fall").
    pub name: &'static str,
    /// Crossing direction that fires the guard.
    pub direction: CrossingDirection,
    /// Reset or terminal.
    pub kind: GuardKind,
}

/// A hybrid system with an `N`-dimensional state.
///
/// Jacobians must be exact (automatic differentiation or hand-derived and tested against finite
/// differences): the variational equations and saltation matrices are built from them.
pub trait HybridSystem<const N: usize> {
    /// The vector field ẋ = f(t, x).
    fn field(&self, t_s: f64, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// ∂f/∂x at (t, x).
    fn field_jacobian(&self, t_s: f64, x: &SVector<f64, N>) -> SMatrix<f64, N, N>;
    /// The guards, in index order.
    fn guards(&self) -> &[GuardInfo];
    /// Value of guard `i` at x.
    fn guard(&self, i: usize, x: &SVector<f64, N>) -> f64;
    /// Gradient of guard `i` at x (the normal of the guard surface).
    fn guard_gradient(&self, i: usize, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// Whether a crossing of guard `i` at x counts (default: always).
    fn guard_enabled(&self, _i: usize, _x: &SVector<f64, N>) -> bool {
        true
    }
    /// The reset map of guard `i` (only called for [`GuardKind::Reset`] guards).
    fn reset(&self, i: usize, x: &SVector<f64, N>) -> SVector<f64, N>;
    /// Jacobian of the reset map of guard `i`.
    fn reset_jacobian(&self, i: usize, x: &SVector<f64, N>) -> SMatrix<f64, N, N>;
}

/// Smallest value on [0, dt] of the cubic Hermite interpolant through (0, h0, d0) and
/// (dt, h1, d1): a cheap estimate of how deep a guard dips inside a step.
fn hermite_minimum(h0: f64, d0: f64, h1: f64, d1: f64, dt: f64) -> f64 {
    let eval = |s: f64| {
        let (s2, s3) = (s * s, s * s * s);
        (2.0 * s3 - 3.0 * s2 + 1.0) * h0
            + (s3 - 2.0 * s2 + s) * dt * d0
            + (-2.0 * s3 + 3.0 * s2) * h1
            + (s3 - s2) * dt * d1
    };
    (0..=16)
        .map(|k| eval(k as f64 / 16.0))
        .fold(f64::INFINITY, f64::min)
}

/// Why a hybrid simulation stopped early.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SimError {
    /// The integrator failed.
    #[error(transparent)]
    Step(#[from] StepError),
    /// A terminal guard fired (a fall, a drop).
    #[error("{guard} at t = {t_s:.6} s (state {state:?})")]
    Terminal {
        /// Name of the guard.
        guard: &'static str,
        /// Time, s.
        t_s: f64,
        /// State at the event.
        state: Vec<f64>,
    },
    /// Too many resets in too short a time.
    #[error(
        "Zeno behaviour: {count} resets of '{guard}' closer than {min_interval_s:e} s apart, up to t = {t_s} s"
    )]
    Zeno {
        /// Guard of the last reset.
        guard: &'static str,
        /// Consecutive short intervals.
        count: u32,
        /// Interval threshold, s.
        min_interval_s: f64,
        /// Time of the last reset, s.
        t_s: f64,
    },
    /// The field is (nearly) tangent to the guard where it crosses: the reset time is
    /// ill-conditioned and the saltation matrix undefined.
    #[error("grazing crossing of '{guard}' at t = {t_s} s (cos of field to normal {cos_angle:e})")]
    Grazing {
        /// Name of the guard.
        guard: &'static str,
        /// Time, s.
        t_s: f64,
        /// nᵀf / (|n||f|) at the crossing.
        cos_angle: f64,
    },
    /// More internal steps than allowed.
    #[error("more than {max_steps} integration steps (t = {t_s} s)")]
    MaxSteps {
        /// The limit.
        max_steps: u64,
        /// Time reached, s.
        t_s: f64,
    },
}

/// Options of a hybrid simulation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimOptions {
    /// Integrator tolerances and limits.
    pub integrator: IntegratorOptions,
    /// Guard crossings are located to |g| ≤ `event_tol` (units of g). Default 1e-12.
    pub event_tol: f64,
    /// Limit on internal steps over the life of the simulation. Default 10⁷.
    pub max_steps: u64,
    /// A reset closer than this to the previous one counts as "short", s. Default 1e-6.
    pub zeno_min_interval_s: f64,
    /// This many consecutive short intervals is Zeno behaviour. Default 10.
    pub zeno_max_events: u32,
    /// A crossing with |nᵀf| ≤ `grazing_cos` |n||f| is grazing. Default 1e-9.
    pub grazing_cos: f64,
}

impl Default for SimOptions {
    fn default() -> Self {
        Self {
            integrator: IntegratorOptions::default(),
            event_tol: 1e-12,
            max_steps: 10_000_000,
            zeno_min_interval_s: 1e-6,
            zeno_max_events: 10,
            grazing_cos: 1e-9,
        }
    }
}

impl SimOptions {
    /// Default options with rtol = atol = `tol`.
    pub fn with_tol(tol: f64) -> Self {
        let mut o = Self::default();
        o.integrator.rtol = tol;
        o.integrator.atol = tol;
        o
    }
}

/// The saltation matrix `S = DΔ + (f⁺ − DΔ f⁻) nᵀ / (nᵀ f⁻)` of a reset.
///
/// Returns `None` when nᵀf⁻ = 0 (a grazing crossing).
pub fn saltation_matrix<const N: usize>(
    reset_jacobian: &SMatrix<f64, N, N>,
    field_minus: &SVector<f64, N>,
    field_plus: &SVector<f64, N>,
    normal: &SVector<f64, N>,
) -> Option<SMatrix<f64, N, N>> {
    let nf = normal.dot(field_minus);
    if nf == 0.0 || !nf.is_finite() {
        return None;
    }
    let w = field_plus - reset_jacobian * field_minus;
    Some(reset_jacobian + w * normal.transpose() / nf)
}

/// What the hybrid stepper carries: a state, optionally with sensitivities.
pub trait FlowState<const N: usize>: OdeState {
    /// The state x.
    fn point(&self) -> &SVector<f64, N>;
    /// Time derivative of the carried quantity.
    fn rhs<H: HybridSystem<N> + ?Sized>(sys: &H, t_s: f64, s: &Self) -> Self;
    /// The carried quantity after reset `guard` at time `t_s`.
    fn jump<H: HybridSystem<N> + ?Sized>(
        sys: &H,
        guard: usize,
        t_s: f64,
        pre: &Self,
    ) -> Result<Self, SimError>;
}

impl<const N: usize> FlowState<N> for SVector<f64, N> {
    #[inline]
    fn point(&self) -> &SVector<f64, N> {
        self
    }
    #[inline]
    fn rhs<H: HybridSystem<N> + ?Sized>(sys: &H, t_s: f64, s: &Self) -> Self {
        sys.field(t_s, s)
    }
    #[inline]
    fn jump<H: HybridSystem<N> + ?Sized>(
        sys: &H,
        guard: usize,
        _t_s: f64,
        pre: &Self,
    ) -> Result<Self, SimError> {
        Ok(sys.reset(guard, pre))
    }
}

impl<const N: usize> FlowState<N> for Variational<N> {
    #[inline]
    fn point(&self) -> &SVector<f64, N> {
        &self.x
    }
    #[inline]
    fn rhs<H: HybridSystem<N> + ?Sized>(sys: &H, t_s: f64, s: &Self) -> Self {
        Variational {
            x: sys.field(t_s, &s.x),
            phi: sys.field_jacobian(t_s, &s.x) * s.phi,
        }
    }
    fn jump<H: HybridSystem<N> + ?Sized>(
        sys: &H,
        guard: usize,
        t_s: f64,
        pre: &Self,
    ) -> Result<Self, SimError> {
        let x_plus = sys.reset(guard, &pre.x);
        let d_reset = sys.reset_jacobian(guard, &pre.x);
        let f_minus = sys.field(t_s, &pre.x);
        let f_plus = sys.field(t_s, &x_plus);
        let n = sys.guard_gradient(guard, &pre.x);
        let s = saltation_matrix(&d_reset, &f_minus, &f_plus, &n).ok_or(SimError::Grazing {
            guard: sys.guards()[guard].name,
            t_s,
            cos_angle: 0.0,
        })?;
        Ok(Variational {
            x: x_plus,
            phi: s * pre.phi,
        })
    }
}

/// A located guard event.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EventRecord<S> {
    /// Index of the guard that fired.
    pub guard: usize,
    /// Event time, s.
    pub t_s: f64,
    /// Carried state just before the reset (on the guard, |g| ≤ event_tol).
    pub pre: S,
    /// Carried state just after the reset.
    pub post: S,
}

/// Why [`HybridSim::step`] returned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StepOutcome<S> {
    /// One accepted integration step, no event in it.
    InternalStep,
    /// A guard fired inside the step; the reset has been applied and the simulation restarts
    /// at the event time.
    Event(EventRecord<S>),
    /// The end time was reached.
    EndTime,
}

/// Most guards a system may have (guards are kept in fixed arrays: no allocation per step).
pub const MAX_GUARDS: usize = 8;

/// A hybrid simulation in progress.
pub struct HybridSim<'a, H: HybridSystem<N> + ?Sized, S: FlowState<N>, const N: usize> {
    sys: &'a H,
    integ: Dop853<S>,
    opts: SimOptions,
    /// Pre-crossing sign of each guard (+1: fires when g falls through 0, −1: when it rises).
    sign: [f64; MAX_GUARDS],
    /// A guard is armed once it is strictly on its pre-crossing side (beyond `event_tol`).
    armed: [bool; MAX_GUARDS],
    /// The state sits on this guard after a reset (|g| ≤ `event_tol`), not yet armed.
    on_guard: [bool; MAX_GUARDS],
    /// sign·g at the start of the current step.
    h_prev: [f64; MAX_GUARDS],
    /// d/dt (sign·g) at the start of the current step.
    hdot_prev: [f64; MAX_GUARDS],
    n_guards: usize,
    steps: u64,
    last_event_t_s: f64,
    short_events: u32,
    events: u64,
    /// Samples of the dense output on a uniform grid, when asked for ([`Self::sample_every`]).
    grid: Option<Grid<S>>,
}

/// Samples of a simulation's dense output at t0 + k·dt.
struct Grid<S> {
    t0_s: f64,
    dt_s: f64,
    /// The next sample's index k.
    next: u64,
    samples: Vec<(f64, S)>,
}

impl<'a, H: HybridSystem<N> + ?Sized, S: FlowState<N>, const N: usize> HybridSim<'a, H, S, N> {
    /// Starts a simulation at (t0, s0).
    pub fn new(sys: &'a H, t0_s: f64, s0: S, opts: SimOptions) -> Result<Self, SimError> {
        let n_guards = sys.guards().len().min(MAX_GUARDS);
        let mut f = |t: f64, y: &S| S::rhs(sys, t, y);
        let integ = Dop853::new(&mut f, t0_s, s0, opts.integrator)?;
        let mut sim = Self {
            sys,
            integ,
            opts,
            sign: [1.0; MAX_GUARDS],
            armed: [false; MAX_GUARDS],
            on_guard: [false; MAX_GUARDS],
            h_prev: [0.0; MAX_GUARDS],
            hdot_prev: [0.0; MAX_GUARDS],
            n_guards,
            steps: 0,
            last_event_t_s: f64::NEG_INFINITY,
            short_events: 0,
            events: 0,
            grid: None,
        };
        sim.arm_all();
        // A start within `event_tol` of a guard that flows into its firing side is a crossing
        // about to happen (a run cut just before an event and continued), not a state a reset
        // left on the guard: it is armed and fires at once.
        for i in 0..n_guards {
            if sim.on_guard[i] && sim.hdot_prev[i] < 0.0 {
                sim.armed[i] = true;
                sim.on_guard[i] = false;
            }
        }
        Ok(sim)
    }

    /// Arms the guards from the current state (after the start or a reset).
    fn arm_all(&mut self) {
        let x = *self.integ.y().point();
        // The integrator's last stage is the field there (a flow state's derivative carries
        // the field as its point part).
        let f = *self.integ.f().point();
        for i in 0..self.n_guards {
            let g = self.sys.guard(i, &x);
            let info = self.sys.guards()[i];
            self.sign[i] = match info.direction {
                CrossingDirection::Decreasing => 1.0,
                CrossingDirection::Increasing => -1.0,
                CrossingDirection::Either => {
                    if g >= 0.0 {
                        1.0
                    } else {
                        -1.0
                    }
                }
            };
            self.armed[i] = self.sign[i] * g > self.opts.event_tol;
            self.on_guard[i] = (self.sign[i] * g).abs() <= self.opts.event_tol;
            self.h_prev[i] = self.sign[i] * g;
            self.hdot_prev[i] = self.sign[i] * self.sys.guard_gradient(i, &x).dot(&f);
        }
    }

    /// Locates the crossing of guard `i` in [t_a, t_b]; keeps it in `first` if it is enabled
    /// there and earlier than the current first, disarms the guard otherwise.
    fn consider_crossing(
        &mut self,
        i: usize,
        t_a: f64,
        t_b: f64,
        first: &mut Option<(f64, usize)>,
    ) {
        let t_root = self.locate(i, t_a, t_b);
        let x_root = *self.dense(t_root).point();
        if self.sys.guard_enabled(i, &x_root) {
            if first.is_none_or(|(t, _)| t_root < t) {
                *first = Some((t_root, i));
            }
        } else {
            self.armed[i] = false;
        }
    }

    /// Maximum of sign·g over [a, b] on the dense output (the caller knows the guard rises and
    /// falls inside). Returns (t, h) at the maximum.
    fn guard_maximum(&mut self, i: usize, a: f64, b: f64) -> (f64, f64) {
        let (t, h) = self.golden_section(i, a, b, -1.0, 1e-12);
        (t, -h)
    }

    /// Minimum of sign·g over [a, b] on the dense output (the caller knows the guard turns
    /// around inside; a value ≤ 0 found on the way is returned at once). Returns (t, h).
    fn guard_minimum(&mut self, i: usize, a: f64, b: f64) -> (f64, f64) {
        self.golden_section(i, a, b, 1.0, 1e-10)
    }

    /// Golden-section minimum of s·sign·g over [a, b] (s = 1: the minimum, stopping early at
    /// a value ≤ 0; s = −1: the maximum), to a relative width `rel`. Returns (t, s·sign·g).
    fn golden_section(&mut self, i: usize, a: f64, b: f64, s: f64, rel: f64) -> (f64, f64) {
        let sign = s * self.sign[i];
        let sys = self.sys;
        let r = 0.5 * (5f64.sqrt() - 1.0);
        let (mut a, mut b) = (a, b);
        let mut c = b - r * (b - a);
        let mut d = a + r * (b - a);
        let mut fc = sign * sys.guard(i, self.dense(c).point());
        let mut fd = sign * sys.guard(i, self.dense(d).point());
        for _ in 0..60 {
            if s > 0.0 && fc <= 0.0 {
                return (c, fc);
            }
            if s > 0.0 && fd <= 0.0 {
                return (d, fd);
            }
            if fc < fd {
                b = d;
                d = c;
                fd = fc;
                c = b - r * (b - a);
                fc = sign * sys.guard(i, self.dense(c).point());
            } else {
                a = c;
                c = d;
                fc = fd;
                d = a + r * (b - a);
                fd = sign * sys.guard(i, self.dense(d).point());
            }
            if (b - a).abs() <= rel * (1.0 + a.abs()) {
                break;
            }
        }
        if fc < fd { (c, fc) } else { (d, fd) }
    }

    /// Current time, s.
    pub fn t(&self) -> f64 {
        self.integ.t()
    }
    /// Current carried state.
    pub fn state(&self) -> &S {
        self.integ.y()
    }
    /// Integrator work counters.
    pub fn stats(&self) -> IntegratorStats {
        self.integ.stats()
    }
    /// Number of resets applied so far.
    pub fn event_count(&self) -> u64 {
        self.events
    }
    /// The system being simulated.
    pub fn system(&self) -> &'a H {
        self.sys
    }
    /// Interpolated state in the last step ([t_old, t]); after an event, the state at the
    /// event time.
    pub fn dense(&mut self, t_s: f64) -> S {
        let sys = self.sys;
        let mut f = |t: f64, y: &S| S::rhs(sys, t, y);
        self.integ.dense(&mut f, t_s)
    }
    /// Start of the last accepted step, s.
    pub fn t_old(&self) -> f64 {
        self.integ.t_old()
    }

    /// From now on, samples the dense output at t + k·`dt_s` (k ≥ 1) as [`Self::step_sampled`]
    /// passes them — before each event up to (not at) its time — for [`Self::take_samples`].
    /// The steps themselves are unchanged (the dense output is the step's own interpolant).
    pub fn sample_every(&mut self, dt_s: f64) {
        self.grid = Some(Grid {
            t0_s: self.integ.t(),
            dt_s,
            next: 1,
            samples: Vec::new(),
        });
    }

    /// The grid's samples taken since the last call (time, state), in order.
    pub fn take_samples(&mut self) -> Vec<(f64, S)> {
        self.grid
            .as_mut()
            .map_or_else(Vec::new, |g| std::mem::take(&mut g.samples))
    }

    /// Samples the grid's points in the last step up to `t_hi_s` (with it when `inclusive`).
    fn sample_grid(&mut self, t_hi_s: f64, inclusive: bool) {
        let Some(mut g) = self.grid.take() else {
            return;
        };
        loop {
            let t = g.t0_s + g.next as f64 * g.dt_s;
            if !(t < t_hi_s || (inclusive && t == t_hi_s)) {
                break;
            }
            let x = self.dense(t);
            g.samples.push((t, x));
            g.next += 1;
        }
        self.grid = Some(g);
    }

    /// Takes one step, stopping at the first enabled guard crossing or at `t_end_s`.
    pub fn step(&mut self, t_end_s: f64) -> Result<StepOutcome<S>, SimError> {
        self.step_with::<false>(t_end_s)
    }

    /// [`Self::step`], sampling the grid of [`Self::sample_every`] on the way (the steps are
    /// the same; [`Self::step`] itself has no sampling in it).
    pub fn step_sampled(&mut self, t_end_s: f64) -> Result<StepOutcome<S>, SimError> {
        self.step_with::<true>(t_end_s)
    }

    fn step_with<const SAMPLE: bool>(&mut self, t_end_s: f64) -> Result<StepOutcome<S>, SimError> {
        if self.integ.t() >= t_end_s {
            return Ok(StepOutcome::EndTime);
        }
        if self.steps >= self.opts.max_steps {
            return Err(SimError::MaxSteps {
                max_steps: self.opts.max_steps,
                t_s: self.integ.t(),
            });
        }
        let sys = self.sys;
        let mut f = |t: f64, y: &S| S::rhs(sys, t, y);
        self.integ.step(&mut f, t_end_s)?;
        self.steps += 1;

        let x_new = *self.integ.y().point();
        let t_old = self.integ.t_old();
        let t_new = self.integ.t();
        // The field at the step's end is the integrator's last stage (FSAL), not one more
        // evaluation.
        let f_new = *self.integ.f().point();
        let mut first: Option<(f64, usize)> = None;
        let mut h_end = [0.0; MAX_GUARDS];
        let mut hdot_end = [0.0; MAX_GUARDS];
        for i in 0..self.n_guards {
            let h_new = self.sign[i] * sys.guard(i, &x_new);
            let hdot_new = self.sign[i] * sys.guard_gradient(i, &x_new).dot(&f_new);
            h_end[i] = h_new;
            hdot_end[i] = hdot_new;
            if self.armed[i]
                && h_new > 0.0
                && self.hdot_prev[i] < 0.0
                && hdot_new > 0.0
                && hermite_minimum(
                    self.h_prev[i],
                    self.hdot_prev[i],
                    h_new,
                    hdot_new,
                    t_new - t_old,
                ) <= 0.5 * self.h_prev[i].min(h_new)
            {
                // The guard turned around inside the step: it may have been crossed and
                // recrossed (both ends on the safe side), or touched tangentially.
                let (t_min, h_min) = self.guard_minimum(i, t_old, t_new);
                if h_min <= 0.0 {
                    self.consider_crossing(i, t_old, t_min, &mut first);
                    continue;
                }
                if h_min <= self.opts.event_tol {
                    let x_min = *self.dense(t_min).point();
                    if sys.guard_enabled(i, &x_min) {
                        let info = sys.guards()[i];
                        if info.kind == GuardKind::Terminal {
                            return Err(SimError::Terminal {
                                guard: info.name,
                                t_s: t_min,
                                state: x_min.iter().copied().collect(),
                            });
                        }
                        return Err(SimError::Grazing {
                            guard: info.name,
                            t_s: t_min,
                            cos_angle: 0.0,
                        });
                    }
                }
            }
            if self.armed[i] && h_new <= 0.0 {
                self.consider_crossing(i, t_old, t_new, &mut first);
            } else if h_new <= 0.0 {
                if self.on_guard[i]
                    && h_new < -self.opts.event_tol
                    && sys.guard_enabled(i, &x_new)
                    && sys.guards()[i].kind == GuardKind::Reset
                {
                    // The reset left the state on this guard, moving off to its safe side, and
                    // the flow came back within this one step (a rocking wheel's small rock):
                    // a genuine crossing after the step's highest point.
                    if self.hdot_prev[i] > 0.0 {
                        let (t_max, h_max) = self.guard_maximum(i, t_old, t_new);
                        if h_max > self.opts.event_tol {
                            self.consider_crossing(i, t_max, t_new, &mut first);
                            continue;
                        }
                    }
                    // The flow went straight on to the firing side: the resets accumulate in
                    // no time (e.g. a ball whose bounces no longer lift it by event_tol).
                    return Err(SimError::Zeno {
                        guard: sys.guards()[i].name,
                        count: self.short_events + 1,
                        min_interval_s: self.opts.zeno_min_interval_s,
                        t_s: t_old,
                    });
                }
                self.armed[i] = false;
                self.on_guard[i] = false;
            } else if h_new > self.opts.event_tol {
                self.armed[i] = true;
                self.on_guard[i] = false;
            }
        }
        self.h_prev = h_end;
        self.hdot_prev = hdot_end;
        if SAMPLE && self.grid.is_some() {
            match first {
                Some((t_ev, _)) => self.sample_grid(t_ev, false),
                None => self.sample_grid(t_new, true),
            }
        }
        let Some((t_ev, i)) = first else {
            return Ok(if t_new >= t_end_s {
                StepOutcome::EndTime
            } else {
                StepOutcome::InternalStep
            });
        };
        self.fire(i, t_ev).map(StepOutcome::Event)
    }

    /// Applies guard `i` at time `t_ev` (inside the last step).
    fn fire(&mut self, i: usize, t_ev: f64) -> Result<EventRecord<S>, SimError> {
        let sys = self.sys;
        let pre = self.dense(t_ev);
        let info = sys.guards()[i];
        let x = pre.point();
        let n = sys.guard_gradient(i, x);
        let f_minus = sys.field(t_ev, x);
        let denom = n.norm() * f_minus.norm();
        let cos_angle = if denom > 0.0 {
            n.dot(&f_minus) / denom
        } else {
            0.0
        };
        if info.kind == GuardKind::Terminal {
            return Err(SimError::Terminal {
                guard: info.name,
                t_s: t_ev,
                state: x.iter().copied().collect(),
            });
        }
        if cos_angle.abs() <= self.opts.grazing_cos {
            return Err(SimError::Grazing {
                guard: info.name,
                t_s: t_ev,
                cos_angle,
            });
        }
        let post = S::jump(sys, i, t_ev, &pre)?;
        let mut f = |t: f64, y: &S| S::rhs(sys, t, y);
        self.integ.restart(&mut f, t_ev, post)?;
        self.arm_all();
        self.events += 1;
        if t_ev - self.last_event_t_s < self.opts.zeno_min_interval_s {
            self.short_events += 1;
            if self.short_events >= self.opts.zeno_max_events {
                return Err(SimError::Zeno {
                    guard: info.name,
                    count: self.short_events,
                    min_interval_s: self.opts.zeno_min_interval_s,
                    t_s: t_ev,
                });
            }
        } else {
            self.short_events = 0;
        }
        self.last_event_t_s = t_ev;
        Ok(EventRecord {
            guard: i,
            t_s: t_ev,
            pre,
            post,
        })
    }

    /// Brent's method on the dense output for the crossing of guard `i` in (t_a, t_b], where
    /// the signed guard is > 0 at t_a and ≤ 0 at t_b. Stops at |g| ≤ event_tol.
    fn locate(&mut self, i: usize, t_a: f64, t_b: f64) -> f64 {
        let sign = self.sign[i];
        let tol_g = self.opts.event_tol;
        let sys = self.sys;
        let eval = |sim: &mut Self, t: f64| sign * sys.guard(i, sim.dense(t).point());
        let (mut a, mut b) = (t_a, t_b);
        let mut fa = eval(self, a);
        let mut fb = eval(self, b);
        if fb.abs() <= tol_g {
            return b;
        }
        if fa.abs() <= tol_g {
            return a;
        }
        let (mut c, mut fc) = (a, fa);
        let mut d = b - a;
        let mut e = d;
        for _ in 0..200 {
            if (fb > 0.0) == (fc > 0.0) {
                c = a;
                fc = fa;
                d = b - a;
                e = d;
            }
            if fc.abs() < fb.abs() {
                a = b;
                b = c;
                c = a;
                fa = fb;
                fb = fc;
                fc = fa;
            }
            let tol_t = 2.0 * f64::EPSILON * b.abs();
            let m = 0.5 * (c - b);
            if fb.abs() <= tol_g || m.abs() <= tol_t {
                break;
            }
            if e.abs() >= tol_t && fa.abs() > fb.abs() {
                let s = fb / fa;
                let (mut p, mut q);
                if a == c {
                    p = 2.0 * m * s;
                    q = 1.0 - s;
                } else {
                    let qq = fa / fc;
                    let r = fb / fc;
                    p = s * (2.0 * m * qq * (qq - r) - (b - a) * (r - 1.0));
                    q = (qq - 1.0) * (r - 1.0) * (s - 1.0);
                }
                if p > 0.0 {
                    q = -q;
                } else {
                    p = -p;
                }
                if 2.0 * p < (3.0 * m * q - (tol_t * q).abs()).min((e * q).abs()) {
                    e = d;
                    d = p / q;
                } else {
                    d = m;
                    e = m;
                }
            } else {
                d = m;
                e = m;
            }
            a = b;
            fa = fb;
            b += if d.abs() > tol_t {
                d
            } else {
                tol_t.copysign(m)
            };
            fb = eval(self, b);
        }
        b
    }

    /// Runs until the next event (returned) or `t_end_s` (`None`).
    pub fn advance(&mut self, t_end_s: f64) -> Result<Option<EventRecord<S>>, SimError> {
        loop {
            match self.step(t_end_s)? {
                StepOutcome::InternalStep => {}
                StepOutcome::Event(ev) => return Ok(Some(ev)),
                StepOutcome::EndTime => return Ok(None),
            }
        }
    }
}
