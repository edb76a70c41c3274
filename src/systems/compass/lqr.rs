//! The actuated compass (hip torque) stabilized on its period-1 gait by the hybrid transverse
//! LQR: the gait's constraint and transverse linearization ([`crate::systems::compass::transverse`]) with the hip
//! torque as input, the periodic Riccati solution ([`crate::methods::lqr`]), and the feedback
//! u = −K(τ) x⊥ on the nonlinear walker, τ read off the stance angle (θ = q1 is strictly
//! monotone along the step, so the θ = const moving section fixes the phase). u* = 0: the
//! gait is passive, the torque only corrects.

use nalgebra::{Matrix1, Matrix3, SMatrix, SVector};

use crate::dynamics::{ClosedLoop, Feedback, HybridSim, SimOptions};
use crate::methods::chebyshev::{Chebyshev, PiecewiseBundle};
use crate::methods::lqr::{HybridLqrProblem, LqrError, PeriodicRiccati, design_riccati};
use crate::systems::compass::gait::{Gait, GaitError, GaitOptions, find_gait_cold, section_coords};
use crate::systems::compass::model::{CompassBiped, CompassParams, CompassState};
use crate::systems::compass::transverse::{
    CycleVhc, TransverseError, TransverseLinearization, transverse_linearization,
};

/// Samples of A(τ), B(τ) for the Riccati sweep (odd).
pub const LQR_SAMPLES: usize = 2001;

/// Weights of the design.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LqrWeights {
    /// Q = diag(q_i) on x⊥ = [I, y, ẏ].
    pub q: [f64; 3],
    /// R on the hip torque.
    pub r: f64,
    /// Q_jump = diag at the impact.
    pub q_jump: [f64; 3],
    /// Torque limit of the nonlinear feedback, N·m.
    pub max_torque_nm: f64,
}

impl Default for LqrWeights {
    fn default() -> Self {
        Self {
            q: [1.0, 10.0, 1.0],
            r: 0.1,
            q_jump: [1.0, 10.0, 1.0],
            max_torque_nm: 30.0,
        }
    }
}

/// Why the design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CompassLqrError {
    /// No gait.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// The linearization failed.
    #[error(transparent)]
    Transverse(#[from] TransverseError),
    /// The Riccati iteration failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
}

/// The design.
#[derive(Clone, Debug)]
pub struct CompassLqr {
    /// The walker.
    pub model: CompassBiped,
    /// The (possibly unstable) passive gait.
    pub gait: Gait,
    /// Its constraint.
    pub vhc: CycleVhc,
    /// Its transverse linearization with the hip torque as input.
    pub linearization: TransverseLinearization,
    /// The Riccati solution and gains.
    pub riccati: PeriodicRiccati<3, 1>,
    /// Weights used.
    pub weights: LqrWeights,
    /// K(θ) as smooth series in θ = q1 (one per component of x⊥): the feedback on the
    /// nonlinear walker must be smooth, or the integrator crawls through the kinks of a
    /// sampled gain.
    pub gain_series: [Chebyshev; 3],
    /// The feedback's functions of θ re-expanded for speed (see [`FastFeedback`]).
    pub fast: FastFeedback,
}

/// What the feedback evaluates at every field evaluation — θ̇*²(θ), φ(θ), φ′(θ) for x⊥ and
/// the three gains K(θ) — as [`PiecewiseBundle`] re-expansions of their series (degree 127 and 63:
/// ~1 µs per evaluation by Clenshaw's chain, ~80× a passive walker step; the re-expansion
/// agrees with them to [`FAST_FEEDBACK_TOL`] relative).
#[derive(Clone, Debug)]
pub struct FastFeedback {
    /// θ̇*², φ, φ′ and the three gains K(θ) (one per component of x⊥), on common pieces.
    pub functions: PiecewiseBundle<6>,
}

/// Relative tolerance of the re-expansions of [`FastFeedback`] (relative to the sum of the
/// absolute coefficients, a bound of the function): far below the 1e-4 at which the closed
/// loop's ρ and contraction are compared, and near the series' own rounding.
pub const FAST_FEEDBACK_TOL: f64 = 1e-12;

impl FastFeedback {
    fn new(vhc: &CycleVhc, gains: &[Chebyshev; 3]) -> Self {
        let series = [
            vhc.theta_dot_sq_series(0),
            vhc.phi_series(0),
            vhc.phi_series(1),
            &gains[0],
            &gains[1],
            &gains[2],
        ];
        let tols = series.map(|c| {
            FAST_FEEDBACK_TOL * c.coeffs().iter().map(|v| v.abs()).sum::<f64>().max(1e-300)
        });
        Self {
            functions: PiecewiseBundle::new(series, tols),
        }
    }
}

/// Designs the controller at `params.slope_rad`.
pub fn design(params: &CompassParams, weights: LqrWeights) -> Result<CompassLqr, CompassLqrError> {
    design_on(&find_gait_cold(params, &GaitOptions::default())?, weights)
}

/// The hybrid LQR problem of a transverse linearization with these weights.
pub fn lqr_problem(tl: &TransverseLinearization, weights: &LqrWeights) -> HybridLqrProblem<3, 1> {
    HybridLqrProblem::<3, 1> {
        tau_s: tl.tau_s.clone(),
        a: tl.a.clone(),
        b: tl
            .b
            .iter()
            .map(|b| SMatrix::<f64, 3, 1>::from_column_slice(b.as_slice()))
            .collect(),
        jump: tl.jump,
        q: Matrix3::from_diagonal(&weights.q.into()),
        r: Matrix1::new(weights.r),
        q_jump: Matrix3::from_diagonal(&weights.q_jump.into()),
    }
}

/// [`design`] on a given gait (the one the app shows, followed in the slope from where the
/// user was: at some slopes two period-1 gaits coexist).
pub fn design_on(gait: &Gait, weights: LqrWeights) -> Result<CompassLqr, CompassLqrError> {
    let gait = gait.clone();
    let params = &gait.params;
    let model = CompassBiped::new(*params).map_err(GaitError::from)?;
    let vhc = CycleVhc::from_gait(&model, &gait)?;
    let tl = transverse_linearization(&model, &gait, &vhc, LQR_SAMPLES)?;
    let tl_states_ok = tl.states.windows(2).all(|w| w[1][0] < w[0][0]);
    if !tl_states_ok {
        return Err(CompassLqrError::Transverse(TransverseError::NotMonotone {
            t_s: f64::NAN,
            dq1: 0.0,
        }));
    }
    design_with(model, gait, vhc, tl, weights, None)
}

/// A design retuned to new weights on its own gait and transverse linearization, the Riccati
/// sweeps started from its P(T) ([`design_riccati`]): what the app's Q/R sliders call (the
/// gait, its constraint and A, B do not depend on the weights).
pub fn retune(d: &CompassLqr, weights: LqrWeights) -> Result<CompassLqr, CompassLqrError> {
    design_with(
        d.model.clone(),
        d.gait.clone(),
        d.vhc.clone(),
        d.linearization.clone(),
        weights,
        Some(&d.riccati),
    )
}

/// The design on a gait's constraint and transverse linearization (from `previous`'s P(T)
/// when retuning).
fn design_with(
    model: CompassBiped,
    gait: Gait,
    vhc: CycleVhc,
    tl: TransverseLinearization,
    weights: LqrWeights,
    previous: Option<&PeriodicRiccati<3, 1>>,
) -> Result<CompassLqr, CompassLqrError> {
    let prob = lqr_problem(&tl, &weights);
    let riccati = design_riccati(&prob, previous)?;
    let (lo, hi) = (
        gait.pre_impact[0].min(gait.fixed_point[0]),
        gait.pre_impact[0].max(gait.fixed_point[0]),
    );
    let sampled = |j: usize, theta: f64| -> f64 {
        let s = &tl.states;
        let last = s.len() - 1;
        let idx = s.partition_point(|x| x[0] > theta).clamp(1, last);
        let (a, b) = (idx - 1, idx);
        let w = ((s[a][0] - theta) / (s[a][0] - s[b][0])).clamp(0.0, 1.0);
        riccati.k[a][j] * (1.0 - w) + riccati.k[b][j] * w
    };
    let gain_series = [0, 1, 2].map(|j| Chebyshev::fit(lo, hi, 64, |th| sampled(j, th)));
    let fast = FastFeedback::new(&vhc, &gain_series);
    Ok(CompassLqr {
        fast,
        gain_series,
        model,
        gait,
        vhc,
        linearization: tl,
        riccati,
        weights,
    })
}

/// The feedback on the nonlinear walker.
pub struct TransverseFeedback<'a> {
    design: &'a CompassLqr,
    /// Off: u = 0 (the passive walker).
    pub enabled: bool,
    /// Evaluate the full series instead of their re-expansions (the reference).
    pub series: bool,
}

impl<'a> TransverseFeedback<'a> {
    /// The feedback of a design.
    pub fn new(design: &'a CompassLqr, enabled: bool) -> Self {
        Self {
            design,
            enabled,
            series: false,
        }
    }

    /// The same feedback from the full series (slow; the reference for the fast one).
    pub fn from_series(design: &'a CompassLqr, enabled: bool) -> Self {
        Self {
            series: true,
            ..Self::new(design, enabled)
        }
    }

    /// The gain at θ: linear interpolation between the samples that bracket θ on the
    /// decreasing sequence θ*(τ_k), clamped at the ends of the arc.
    pub fn gain_sampled(&self, theta: f64) -> SMatrix<f64, 1, 3> {
        let s = &self.design.linearization.states;
        let k = &self.design.riccati.k;
        let last = s.len() - 1;
        if theta >= s[0][0] {
            return k[0];
        }
        if theta <= s[last][0] {
            return k[last];
        }
        let (mut lo, mut hi) = (0usize, last);
        while hi - lo > 1 {
            let mid = (lo + hi) / 2;
            if s[mid][0] > theta {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        let w = (s[lo][0] - theta) / (s[lo][0] - s[hi][0]);
        k[lo] * (1.0 - w) + k[hi] * w
    }

    /// The torque at x, N·m (saturated).
    pub fn torque(&self, x: &CompassState) -> f64 {
        if !self.enabled {
            return 0.0;
        }
        if self.series {
            return self.torque_series(x);
        }
        let [ysq, phi, dphi, k0, k1, k2] = self.design.fast.functions.eval(x[0]);
        // x⊥ = [I, y, ẏ] as in [`CycleVhc::transverse`].
        let xp = [x[1] * x[1] - ysq, x[2] - phi, x[3] - dphi * x[1]];
        let u = -(k0 * xp[0] + k1 * xp[1] + k2 * xp[2]);
        let m = self.design.weights.max_torque_nm;
        u.clamp(-m, m)
    }

    /// [`Self::torque`] from the full series (the reference the fast form is checked against).
    pub fn torque_series(&self, x: &CompassState) -> f64 {
        if !self.enabled {
            return 0.0;
        }
        let xp = self.design.vhc.transverse(x);
        let g = &self.design.gain_series;
        let th = x[0];
        let u = -(g[0].eval(th) * xp[0] + g[1].eval(th) * xp[1] + g[2].eval(th) * xp[2]);
        let m = self.design.weights.max_torque_nm;
        u.clamp(-m, m)
    }
}

impl Feedback<4, 1> for TransverseFeedback<'_> {
    fn input(&self, _t: f64, x: &CompassState) -> SVector<f64, 1> {
        SVector::<f64, 1>::new(self.torque(x))
    }
    /// Central differences (used only if variational equations are run on the closed loop).
    fn input_jacobian(&self, _t: f64, x: &CompassState) -> SMatrix<f64, 1, 4> {
        let mut j = SMatrix::<f64, 1, 4>::zeros();
        for i in 0..4 {
            let h = 1e-7 * x[i].abs().max(1.0);
            let (mut a, mut b) = (*x, *x);
            a[i] += h;
            b[i] -= h;
            j[i] = (self.torque(&a) - self.torque(&b)) / (2.0 * h);
        }
        j
    }
}

/// One walk of the (possibly controlled) walker.
#[derive(Clone, Debug, PartialEq)]
pub struct ControlledWalk {
    /// Distance |z_k − z*| on Γ+ after each completed step (z = (q1, q̇1, q̇2)).
    pub distances: Vec<f64>,
    /// Largest |u| used in each step, N·m.
    pub max_torque_nm: Vec<f64>,
    /// Why the walk ended early (a fall …).
    pub failure: Option<String>,
}

impl ControlledWalk {
    /// Geometric-mean contraction per step over steps `from..` (where the distance is still
    /// well above the integration noise).
    pub fn contraction(&self, from: usize) -> Option<f64> {
        crate::methods::lqr::geometric_contraction(self.distances.iter().copied().skip(from))
    }
}

/// Walks `n` steps from `x0` with the controller on or off.
pub fn walk_controlled(
    design: &CompassLqr,
    x0: &CompassState,
    n: usize,
    controller: bool,
) -> ControlledWalk {
    walk_with_feedback(design, &TransverseFeedback::new(design, controller), x0, n)
}

/// [`walk_controlled`] with a given feedback (e.g. [`TransverseFeedback::from_series`]).
pub fn walk_with_feedback(
    design: &CompassLqr,
    fb: &TransverseFeedback<'_>,
    x0: &CompassState,
    n: usize,
) -> ControlledWalk {
    let cl = ClosedLoop {
        plant: &design.model,
        feedback: fb,
    };
    let z_star = section_coords(&design.gait.fixed_point);
    let mut out = ControlledWalk {
        distances: Vec::with_capacity(n),
        max_torque_nm: Vec::with_capacity(n),
        failure: None,
    };
    let mut sim = match HybridSim::new(
        &cl,
        0.0,
        *x0,
        SimOptions::with_tol(super::gait::CONTROLLED_WALK_TOL),
    ) {
        Ok(s) => s,
        Err(e) => {
            out.failure = Some(e.to_string());
            return out;
        }
    };
    let mut umax: f64 = 0.0;
    while out.distances.len() < n {
        let t_end = sim.t() + 5.0;
        match sim.step(t_end) {
            Ok(crate::dynamics::StepOutcome::InternalStep) => {
                umax = umax.max(fb.torque(sim.state()).abs());
            }
            Ok(crate::dynamics::StepOutcome::Event(ev)) => {
                out.distances
                    .push((section_coords(&ev.post) - z_star).norm());
                out.max_torque_nm.push(umax);
                umax = 0.0;
            }
            Ok(crate::dynamics::StepOutcome::EndTime) => {
                out.failure = Some("no heel strike within 5 s".into());
                break;
            }
            Err(e) => {
                out.failure = Some(format!("step {}: {e}", out.distances.len() + 1));
                break;
            }
        }
    }
    out
}
