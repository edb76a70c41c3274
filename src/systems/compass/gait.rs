//! Periodic gaits of the passive compass biped: one-step return map on Γ+, its exact Jacobian,
//! Newton shooting for the period-1 gait, and a cold start that works at every slope where the
//! gait exists.
//!
//! **Section and basis.** The Poincaré section is Γ+ (the heel-strike branch
//! `q1 + q2 + 2ψ = 0`, just after an impact). It is parametrized by `z = (q1, q̇1, q̇2)`, with
//! `q2 = −q1 − 2ψ`; the tangent basis of TΓ+ used for the 3×3 linearized return map is
//! `e1 = (1, 0, −1, 0)`, `e2 = (0, 1, 0, 0)`, `e3 = (0, 0, 0, 1)` in `(q1, q̇1, q2, q̇2)`, and the
//! left inverse reads off components (q1, q̇1, q̇2).
//!
//! **Jacobian.** With Φ the state-transition matrix of the arc up to the impact, n the guard
//! normal, f⁻ the field before and DΔ the Jacobian of the impact map, the derivative of the
//! return map is `DP = DΔ (I − f⁻nᵀ/(nᵀf⁻)) Φ`, which equals the monodromy `S Φ` (S: saltation
//! matrix) projected along f⁺ onto TΓ+.

use nalgebra::{Complex, Matrix3, Matrix4, Matrix4x3, Vector3};

use crate::dynamics::{HybridSim, HybridSystem, SimError, SimOptions, Variational};
use crate::methods::newton::{self, NewtonError, NewtonOptions};
use crate::systems::compass::model::{
    CompassBiped, CompassParams, CompassState, HEEL_STRIKE, ParamError,
};

/// Coordinates on Γ+: (q1, q̇1, q̇2).
pub type SectionPoint = Vector3<f64>;

/// Why a gait computation failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// The parameters are invalid.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The simulation failed during a step (a fall, a grazing impact, …).
    #[error("in step {}: {source}", step + 1)]
    Sim {
        /// Index of the step (0 = first) in which it happened; printed 1-based.
        step: usize,
        /// The underlying failure.
        source: SimError,
    },
    /// No heel strike within the allowed duration.
    #[error("in step {}: no heel strike within {max_s} s", step + 1)]
    NoHeelStrike {
        /// Index of the step.
        step: usize,
        /// Allowed duration, s.
        max_s: f64,
    },
    /// Newton shooting did not converge.
    #[error(
        "no gait found near (q1, dq1, dq2) = ({:.4}, {:.4}, {:.4}) at slope {slope_deg:.4} deg: {reason}",
        near[0], near[1], near[2]
    )]
    NoGait {
        /// Slope, degrees.
        slope_deg: f64,
        /// Last iterate on Γ+.
        near: [f64; 3],
        /// What went wrong.
        reason: String,
    },
}

impl GaitError {
    /// The reason without the "no gait found near … at slope …" frame of a [`GaitError::NoGait`]
    /// (for messages that already say where).
    pub fn innermost(&self) -> String {
        match self {
            GaitError::NoGait { reason, .. } => reason.clone(),
            other => other.to_string(),
        }
    }
}

/// Options of the gait computations.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GaitOptions {
    /// Simulation options (tolerances). Default rtol = atol = 1e-12.
    pub sim: SimOptions,
    /// Longest step before "no heel strike" is declared, s. Default 5.
    pub max_step_duration_s: f64,
    /// Newton stops when |P(z) − z| ≤ this. Default 1e-11.
    pub newton_tol: f64,
    /// Newton iteration limit. Default 40.
    pub max_newton_iterations: usize,
}

impl Default for GaitOptions {
    fn default() -> Self {
        Self {
            sim: SimOptions::default(),
            max_step_duration_s: 5.0,
            newton_tol: 1e-11,
            max_newton_iterations: 40,
        }
    }
}

/// Integration tolerance (rtol = atol) of the walks that are watched rather than
/// differentiated: the live walker, the basin's and the bifurcation diagram's brute-force
/// walks, the soak run and the walking benchmark. Measured (tests/it/compass.rs): 20 steps from a
/// perturbed start agree with the same steps at 1e-13 to about 1e-10 in the state (1.3e-10),
/// far below a pixel of any view and the basin's 1e-6 "converged" threshold.
pub const WALK_TOL: f64 = 1e-10;

/// Integration tolerance of the walker under a feedback (the LQR's closed loop, the planned
/// cycles' checks): one decade tighter than [`WALK_TOL`], because the closed loop's
/// contraction is read off distances to the cycle: at ρ ≈ 0.11 per step a 0.05 kick is down to
/// 1e-9 after about eight steps, and the walk must stay accurate below that.
pub const CONTROLLED_WALK_TOL: f64 = 1e-11;

/// One step of the walker: from just after an impact to just after the next.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRecord {
    /// State just after the next impact.
    pub post: CompassState,
    /// State just before that impact.
    pub pre: CompassState,
    /// Duration of the step, s.
    pub duration_s: f64,
}

/// A step with sensitivities.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VariationalStep {
    /// The step itself.
    pub step: StepRecord,
    /// State-transition matrix of the continuous arc, Φ(T⁻).
    pub arc_transition: Matrix4<f64>,
    /// Monodromy of the hybrid step, S Φ(T⁻).
    pub monodromy: Matrix4<f64>,
    /// Derivative of the return map on Γ+ (4×4, maps TΓ+ into TΓ+).
    pub return_map_derivative: Matrix4<f64>,
}

/// Tangent basis of TΓ+ in which the 3×3 return map is written.
pub fn section_basis() -> Matrix4x3<f64> {
    Matrix4x3::new(
        1.0, 0.0, 0.0, //
        0.0, 1.0, 0.0, //
        -1.0, 0.0, 0.0, //
        0.0, 0.0, 1.0,
    )
}

/// The point of Γ+ with coordinates z.
pub fn section_point(model: &CompassBiped, z: &SectionPoint) -> CompassState {
    CompassState::new(z[0], z[1], -z[0] - 2.0 * model.slope_rad(), z[2])
}

/// The names of the coordinates on Γ+ ([`section_coords`]), with their units.
pub const SECTION_NAMES: [&str; 3] = ["q1 (rad)", "dq1 (rad/s)", "dq2 (rad/s)"];

/// Coordinates on Γ+ of a post-impact state.
pub fn section_coords(x: &CompassState) -> SectionPoint {
    SectionPoint::new(x[0], x[1], x[3])
}

/// Γ+ as a section for the generic methods ([`crate::methods::poincare`]): the post-impact
/// surface q2 = −q1 − 2ψ with the coordinates z = (q1, q̇1, q̇2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GammaPlus {
    /// The slope ψ, rad.
    pub slope_rad: f64,
}

impl crate::methods::poincare::Section<4, 3> for GammaPlus {
    fn lift(&self, z: &SectionPoint) -> CompassState {
        CompassState::new(z[0], z[1], -z[0] - 2.0 * self.slope_rad, z[2])
    }
    fn coords(&self, x: &CompassState) -> SectionPoint {
        section_coords(x)
    }
    fn lift_jacobian(&self, _z: &SectionPoint) -> Matrix4x3<f64> {
        section_basis()
    }
    fn coords_jacobian(&self, _x: &CompassState) -> nalgebra::Matrix3x4<f64> {
        nalgebra::Matrix3x4::new(
            1.0, 0.0, 0.0, 0.0, //
            0.0, 1.0, 0.0, 0.0, //
            0.0, 0.0, 0.0, 1.0,
        )
    }
}

/// Simulates one step from `x0` to just after the next heel strike.
pub fn walk_step(
    model: &CompassBiped,
    x0: &CompassState,
    opts: &GaitOptions,
    step: usize,
) -> Result<StepRecord, GaitError> {
    let mut sim = HybridSim::new(model, 0.0, *x0, opts.sim)
        .map_err(|source| GaitError::Sim { step, source })?;
    match sim.advance(opts.max_step_duration_s) {
        Ok(Some(ev)) => Ok(StepRecord {
            post: ev.post,
            pre: ev.pre,
            duration_s: ev.t_s,
        }),
        Ok(None) => Err(GaitError::NoHeelStrike {
            step,
            max_s: opts.max_step_duration_s,
        }),
        Err(source) => Err(GaitError::Sim { step, source }),
    }
}

/// One step with the variational equations and the saltation matrix.
pub fn walk_step_variational(
    model: &CompassBiped,
    x0: &CompassState,
    opts: &GaitOptions,
) -> Result<VariationalStep, GaitError> {
    let s0 = Variational::identity_at(*x0);
    let mut sim = HybridSim::new(model, 0.0, s0, opts.sim)
        .map_err(|source| GaitError::Sim { step: 0, source })?;
    let ev = match sim.advance(opts.max_step_duration_s) {
        Ok(Some(ev)) => ev,
        Ok(None) => {
            return Err(GaitError::NoHeelStrike {
                step: 0,
                max_s: opts.max_step_duration_s,
            });
        }
        Err(source) => return Err(GaitError::Sim { step: 0, source }),
    };
    debug_assert_eq!(ev.guard, HEEL_STRIKE);
    let t = ev.t_s;
    let f_minus = model.field(t, &ev.pre.x);
    let f_plus = model.field(t, &ev.post.x);
    let n = model.guard_gradient(HEEL_STRIKE, &ev.pre.x);
    let phi = ev.pre.phi;
    let monodromy = ev.post.phi;
    // DP = SΦ − f⁺ (nᵀΦ)/(nᵀf⁻)
    let return_map_derivative = monodromy - f_plus * (n.transpose() * phi) / n.dot(&f_minus);
    Ok(VariationalStep {
        step: StepRecord {
            post: ev.post.x,
            pre: ev.pre.x,
            duration_s: t,
        },
        arc_transition: phi,
        monodromy,
        return_map_derivative,
    })
}

/// The 3×3 return-map Jacobian in the documented basis of TΓ+.
pub fn reduce_to_section(dp: &Matrix4<f64>) -> Matrix3<f64> {
    let full = dp * section_basis();
    Matrix3::new(
        full[(0, 0)],
        full[(0, 1)],
        full[(0, 2)],
        full[(1, 0)],
        full[(1, 1)],
        full[(1, 2)],
        full[(3, 0)],
        full[(3, 1)],
        full[(3, 2)],
    )
}

/// Eigenvalues of a 3×3 matrix, sorted by decreasing modulus (ties: by real part).
pub fn eigenvalues_sorted(m: &Matrix3<f64>) -> Vec<Complex<f64>> {
    let mut ev: Vec<Complex<f64>> = m.complex_eigenvalues().iter().copied().collect();
    ev.sort_by(|a, b| {
        b.norm()
            .total_cmp(&a.norm())
            .then(b.re.total_cmp(&a.re))
            .then(b.im.total_cmp(&a.im))
    });
    ev
}

/// A period-1 gait and its linearization.
#[derive(Clone, Debug, PartialEq)]
pub struct Gait {
    /// The walker.
    pub params: CompassParams,
    /// x*(0+): state just after the impact.
    pub fixed_point: CompassState,
    /// x*(Te−): state just before the impact.
    pub pre_impact: CompassState,
    /// Step period Te, s.
    pub period_s: f64,
    /// 3×3 linearized return map on TΓ+ (basis: [`section_basis`]).
    pub jacobian: Matrix3<f64>,
    /// 4×4 monodromy S Φ(Te−) of the hybrid cycle.
    pub monodromy: Matrix4<f64>,
    /// Nontrivial Floquet multipliers, by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// Newton iterations used.
    pub iterations: usize,
    /// Final residual |P(z) − z|.
    pub residual: f64,
}

impl Gait {
    /// Largest multiplier modulus.
    pub fn spectral_radius(&self) -> f64 {
        self.multipliers.first().map_or(f64::NAN, |c| c.norm())
    }
}

/// Newton shooting for the period-1 gait from a guess on Γ+.
pub fn find_gait(
    params: &CompassParams,
    guess: &SectionPoint,
    opts: &GaitOptions,
) -> Result<Gait, GaitError> {
    let model = CompassBiped::new(*params)?;
    let slope_deg = params.slope_rad.to_degrees();
    let no_gait = |z: &SectionPoint, reason: String| GaitError::NoGait {
        slope_deg,
        near: [z[0], z[1], z[2]],
        reason,
    };
    let newton = NewtonOptions {
        tol: opts.newton_tol,
        stall_tol: opts.newton_tol,
        max_iterations: opts.max_newton_iterations,
    };
    let fp = newton::fixed_point(guess, &newton, |z| {
        let vs = walk_step_variational(&model, &section_point(&model, z), opts)?;
        let jacobian = reduce_to_section(&vs.return_map_derivative);
        Ok::<_, GaitError>((section_coords(&vs.step.post), jacobian, vs))
    })
    .map_err(|e| match e {
        NewtonError::Start(e) => no_gait(guess, format!("first step failed: {e}")),
        NewtonError::Singular { z, .. } => no_gait(
            &z,
            "singular Newton matrix (a multiplier equals 1: fold)".into(),
        ),
        other => no_gait(other.last_iterate().unwrap_or(guess), other.reason()),
    })?;
    let vs = fp.value;
    Ok(Gait {
        params: *params,
        fixed_point: section_point(&model, &fp.z),
        pre_impact: vs.step.pre,
        period_s: vs.step.duration_s,
        jacobian: fp.jacobian,
        monodromy: vs.monodromy,
        multipliers: eigenvalues_sorted(&fp.jacobian),
        iterations: fp.iterations,
        residual: fp.residual,
    })
}

/// Slope at which the default guess is known to lie in the basin of Newton's method, rad.
pub const REFERENCE_SLOPE_RAD: f64 = 0.05;

/// The default cold guess on Γ+ at [`REFERENCE_SLOPE_RAD`]: a long step, stance leg ahead
/// (q1 = 0.2 rad) rotating back at 1 rad/s, swing leg nearly at rest.
pub const DEFAULT_GUESS: [f64; 3] = [0.2, -1.0, -0.5];

/// Finds the period-1 gait with no guess from the caller.
///
/// Newton starts from [`DEFAULT_GUESS`] at [`REFERENCE_SLOPE_RAD`] (the lecture's long-step
/// gait) and the gait is then followed in the slope to the target by [`follow_gait`].
/// Following the branch, rather than starting Newton at the target slope, keeps the answer on
/// the same gait family: at slopes below about 0.4° the default guess lies in the Newton basin
/// of the other, short-step (unstable) period-1 gait, and so does a warm start from 2.9° at 10°.
pub fn find_gait_cold(params: &CompassParams, opts: &GaitOptions) -> Result<Gait, GaitError> {
    params.validate()?;
    let guess = SectionPoint::from(DEFAULT_GUESS);
    let gait = find_gait(&params.with_slope_rad(REFERENCE_SLOPE_RAD), &guess, opts)?;
    follow_gait(&gait, params.slope_rad, opts)
}

/// Largest slope step of [`follow_gait`], rad (0.29°): small enough that the secant predictor
/// stays in the Newton basin of the gait being followed and never jumps to another family.
pub const MAX_FOLLOW_STEP_RAD: f64 = 0.005;

/// Follows the gait `from` in the slope to `target_slope_rad` (natural-parameter
/// continuation: secant predictor, steps of at most [`MAX_FOLLOW_STEP_RAD`], halved where
/// Newton fails, each point warm-started from the last), so that the answer is the same gait
/// family at the new slope. Where the family ends (a fold, a fall, no convergence down to
/// steps of 1e-7 rad) the error says where.
pub fn follow_gait(
    from: &Gait,
    target_slope_rad: f64,
    opts: &GaitOptions,
) -> Result<Gait, GaitError> {
    let params = from.params.with_slope_rad(target_slope_rad);
    params.validate()?;
    let start_deg = from.params.slope_rad.to_degrees();
    let target = target_slope_rad;
    let mut gait = from.clone();
    let mut prev: Option<(f64, SectionPoint)> = None;
    let mut slope = from.params.slope_rad;
    let mut dslope = (target - slope).clamp(-MAX_FOLLOW_STEP_RAD, MAX_FOLLOW_STEP_RAD);
    let min_dslope = 1e-7;
    while slope != target {
        let next = if (target - slope).abs() <= dslope.abs() {
            target
        } else {
            slope + dslope
        };
        let z = section_coords(&gait.fixed_point);
        let predicted = match prev {
            Some((s0, z0)) if slope != s0 => z + (z - z0) * ((next - slope) / (slope - s0)),
            _ => z,
        };
        match find_gait(&params.with_slope_rad(next), &predicted, opts) {
            Ok(g) => {
                prev = Some((slope, z));
                slope = next;
                gait = g;
                dslope = (dslope * 1.5).clamp(-MAX_FOLLOW_STEP_RAD, MAX_FOLLOW_STEP_RAD);
            }
            Err(e) => {
                dslope *= 0.5;
                if dslope.abs() < min_dslope {
                    let z = section_coords(&gait.fixed_point);
                    return Err(GaitError::NoGait {
                        slope_deg: target.to_degrees(),
                        near: [z[0], z[1], z[2]],
                        reason: format!(
                            "the gait followed from {start_deg:.4} deg ends near {:.6} deg ({})",
                            slope.to_degrees(),
                            e.innermost()
                        ),
                    });
                }
            }
        }
    }
    Ok(gait)
}

/// A walk of several steps; it keeps the steps made before a failure.
#[derive(Clone, Debug, PartialEq)]
pub struct Walk {
    /// Completed steps, in order.
    pub steps: Vec<StepRecord>,
    /// Why the walk ended early, if it did.
    pub failure: Option<GaitError>,
}

/// Walks up to `n_steps` steps from `x0`.
pub fn walk(model: &CompassBiped, x0: &CompassState, n_steps: usize, opts: &GaitOptions) -> Walk {
    let mut steps = Vec::with_capacity(n_steps);
    let mut x = *x0;
    for k in 0..n_steps {
        match walk_step(model, &x, opts, k) {
            Ok(s) => {
                x = s.post;
                steps.push(s);
            }
            Err(e) => {
                return Walk {
                    steps,
                    failure: Some(e),
                };
            }
        }
    }
    Walk {
        steps,
        failure: None,
    }
}
