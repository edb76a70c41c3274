//! Orbital stabilization of the devil stick's propeller cycle by the hybrid transverse LQR.
//!
//! **Partial feedback linearization.** With y = (r − ϱ(φ), θ − ϑ(φ)) and q̈ = a0(x) + B(x) u,
//! ÿ = N(x) u + n0(x) with N = E B, n0 = E a0 − (ϱ″, ϑ″) φ̇², E = [[1, 0, −ϱ′], [0, 1, −ϑ′]].
//! N is invertible wherever α ≠ 0 (its null direction would be Φ′, and b⊥·Φ′ = α), so
//! u = N⁻¹(v − n0) gives ÿ = v: the new inputs v are the outputs' accelerations.
//!
//! **Transverse coordinates** x⊥ = [I, y1, y2, ẏ1, ẏ2] with I = φ̇² − s*(φ) (s* the cycle's
//! φ̇², [`PropellerPlan::spin_sq`]); on the constraint İ = −(2φ̇β/α) I, as for any integral of
//! the reduced dynamics. The linearization along the cycle is A = (d/dt Dh + Dh Df̃) Dh⁺,
//! B = Dh ∂f̃/∂v (f̃: the field under the PFL), with Dh and d/dt Dh written out from the jets
//! of ϱ, ϑ and s* (a test checks them against hyper-dual numbers) and ∂f̃ by dual numbers;
//! the y rows of A and B come out as double integrators (a test). The jump at the contact reset
//! (guard φ = 2π, identity on the state up to 2π shifts) is L = Dh⁺ᵣ · DΔ · (I − f̃⁻nᵀ/nᵀf̃⁻) ·
//! Dh⁻⁺: the field jumps there (the contact point does), so L ≠ I.
//!
//! **Controller.** The periodic Riccati solution ([`crate::methods::lqr`]) gives K(τ); the feedback on
//! the nonlinear stick is v = −K(φ) x⊥(x) with K as smooth series in the phase φ (the φ = const
//! moving section), u = N⁻¹(v − n0), then saturated into the friction cone: a force outside it
//! goes to the cone's nearest point, then Fn is limited to
//! [`StickLqrWeights::min_normal_n`, `max_normal_n`] and Ft to ±μ Fn.
//!
//! **Open loop** replays the nominal forces u*(t mod T) in time.

use crate::methods::transverse::{TransverseCoordinates, hyper_dual_jacobians};
use std::f64::consts::TAU;

use nalgebra::{Complex, SMatrix, SVector};
use num_dual::{Dual2_64, Dual64, DualNum, HyperDual64};

use crate::dynamics::autodiff::jacobian;
use crate::dynamics::{
    ClosedLoop, ControlledField, Dop853, Feedback, HybridSim, HybridSystem, IntegratorOptions,
    SimOptions, StepOutcome, Variational,
};
use crate::methods::basin::{RowsFn, Slice, SliceFates, SliceJob};
use crate::methods::chebyshev::Chebyshev;
use rayon::prelude::*;

use crate::methods::lqr::{HybridLqrProblem, LqrError, PeriodicRiccati, design_riccati};
use crate::methods::poincare::{
    ReturnError, ReturnOptions, Section, multipliers, return_jacobian, return_jacobian_fd,
    return_map, spectrum_distance,
};
use crate::systems::devil_stick::model::{
    CONTACT_RESET, DevilStick, StickInput, StickParams, StickState, acceleration_parts,
};
use crate::systems::devil_stick::propeller::{
    PropellerError, PropellerPlan, PropellerSpec, plan_propeller,
};

/// Samples of A(τ), B(τ) (odd).
pub const STICK_LQR_SAMPLES: usize = 2001;
/// Chebyshev nodes of each gain series K_ij(φ).
pub const GAIN_NODES: usize = 64;

/// 5×5 and 5×2 matrices of the transverse system.
pub type M5 = SMatrix<f64, 5, 5>;
/// Input matrix of the transverse system.
pub type M52 = SMatrix<f64, 5, 2>;

/// Transverse coordinates [I, y1, y2, ẏ1, ẏ2] at x, for any scalar type.
pub fn transverse<T: DualNum<Primitive = f64> + Copy>(plan: &PropellerPlan, x: &[T; 6]) -> [T; 5] {
    let [[r, r1, _], [th, th1, _]] = plan.shape.jet(x[2]);
    let s = plan.spin_sq.eval_generic(x[2]);
    [
        x[5] * x[5] - s,
        x[0] - r,
        x[1] - th,
        x[3] - r1 * x[5],
        x[4] - th1 * x[5],
    ]
}

/// The input u = N⁻¹(v − n0) that makes ÿ = v, for any scalar type.
pub fn pfl_input<T: DualNum<Primitive = f64> + Copy>(
    plan: &PropellerPlan,
    x: &[T; 6],
    v: &[T; 2],
) -> [T; 2] {
    let (a0, b) = acceleration_parts(&plan.model.params, plan.model.contact_offset_m, x);
    pfl_input_from(plan, x, v, &a0, &b)
}

/// [`pfl_input`] on the accelerations' parts q̈ = a0 + B u at x.
#[inline]
fn pfl_input_from<T: DualNum<Primitive = f64> + Copy>(
    plan: &PropellerPlan,
    x: &[T; 6],
    v: &[T; 2],
    a0: &[T; 3],
    b: &[[T; 2]; 3],
) -> [T; 2] {
    let [[_, r1, r2], [_, th1, th2]] = plan.shape.jet(x[2]);
    let w2 = x[5] * x[5];
    // E·(column) for a 3-vector c: (c0 − ϱ′c2, c1 − ϑ′c2).
    let e = |c: [T; 3]| [c[0] - r1 * c[2], c[1] - th1 * c[2]];
    let ea0 = e(*a0);
    let n0 = [ea0[0] - r2 * w2, ea0[1] - th2 * w2];
    let c1 = e([b[0][0], b[1][0], b[2][0]]);
    let c2 = e([b[0][1], b[1][1], b[2][1]]);
    // N = [c1 c2]; solve N u = v − n0.
    let (r0, r1v) = (v[0] - n0[0], v[1] - n0[1]);
    let det = c1[0] * c2[1] - c2[0] * c1[1];
    [
        (r0 * c2[1] - c2[0] * r1v) / det,
        (c1[0] * r1v - c1[1] * r0) / det,
    ]
}

fn pfl_field<T: DualNum<Primitive = f64> + Copy>(
    plan: &PropellerPlan,
    x: &[T; 6],
    v: &[T; 2],
) -> [T; 6] {
    let (a0, b) = acceleration_parts(&plan.model.params, plan.model.contact_offset_m, x);
    let u = pfl_input_from(plan, x, v, &a0, &b);
    let a: [T; 3] = core::array::from_fn(|i| a0[i] + b[i][0] * u[0] + b[i][1] * u[1]);
    [x[3], x[4], x[5], a[0], a[1], a[2]]
}

/// The field with the PFL and v = 0 at x (f64).
pub fn nominal_field(plan: &PropellerPlan, x: &StickState) -> StickState {
    let xa: [f64; 6] = (*x).into();
    StickState::from(pfl_field(plan, &xa, &[0.0, 0.0]))
}

/// Dh(x) and d/dt Dh along f, written out: h depends on φ only through ϱ, ϑ, their first
/// derivatives and s*, so both matrices are a few entries of their jets at φ (the shape's to
/// the third derivative, s*'s to the second) — the same to round-off as the hyper-dual route
/// [`transverse_jacobians_hyper_dual`] (a test), at a small fraction of its cost.
pub fn transverse_jacobians(
    plan: &PropellerPlan,
    x: &StickState,
    f: &StickState,
) -> (SMatrix<f64, 5, 6>, SMatrix<f64, 5, 6>) {
    let [[_, r1, r2, r3], [_, th1, th2, th3]] = plan.shape.jet3(x[2]);
    let s = plan.spin_sq.eval_generic(Dual2_64::new(x[2], 1.0, 0.0));
    let (s1, s2) = (s.v1, s.v2);
    let (w, dphi, dw) = (x[5], f[2], f[5]);
    let mut dh = SMatrix::<f64, 5, 6>::zeros();
    let mut rate = SMatrix::<f64, 5, 6>::zeros();
    // I = φ̇² − s*(φ)
    dh[(0, 2)] = -s1;
    dh[(0, 5)] = 2.0 * w;
    rate[(0, 2)] = -s2 * dphi;
    rate[(0, 5)] = 2.0 * dw;
    // y = (r − ϱ, θ − ϑ), ẏ = (ṙ − ϱ′φ̇, θ̇ − ϑ′φ̇)
    for (i, [g1, g2, g3]) in [(0, [r1, r2, r3]), (1, [th1, th2, th3])] {
        dh[(1 + i, i)] = 1.0;
        dh[(1 + i, 2)] = -g1;
        rate[(1 + i, 2)] = -g2 * dphi;
        dh[(3 + i, 3 + i)] = 1.0;
        dh[(3 + i, 2)] = -g2 * w;
        dh[(3 + i, 5)] = -g1;
        rate[(3 + i, 2)] = -(g3 * dphi * w + g2 * dw);
        rate[(3 + i, 5)] = -g2 * dphi;
    }
    (dh, rate)
}

/// [`transverse_jacobians`] by hyper-dual numbers on [`transverse`] (one pass per state
/// component): the second route the tests compare it with.
pub fn transverse_jacobians_hyper_dual(
    plan: &PropellerPlan,
    x: &StickState,
    f: &StickState,
) -> (SMatrix<f64, 5, 6>, SMatrix<f64, 5, 6>) {
    hyper_dual_jacobians(|xs: &[HyperDual64; 6]| transverse(plan, xs), x, f)
}

/// The stick's transverse coordinates x⊥ = [I, y1, y2, ẏ1, ẏ2] of a plan, with the PFL's
/// field (v = 0) as the nominal field and v as the inputs.
pub struct StickTransverse<'a>(pub &'a PropellerPlan);

impl TransverseCoordinates<6, 5, 2> for StickTransverse<'_> {
    fn field(&self, x: &StickState) -> StickState {
        nominal_field(self.0, x)
    }

    /// Dual numbers over (x, v).
    fn field_jacobians(&self, x: &StickState) -> (SMatrix<f64, 6, 6>, SMatrix<f64, 6, 2>) {
        let mut xv = SVector::<f64, 8>::zeros();
        xv.fixed_rows_mut::<6>(0).copy_from(x);
        let j = jacobian(
            |z: &[Dual64; 8]| {
                let xs: [Dual64; 6] = core::array::from_fn(|i| z[i]);
                pfl_field(self.0, &xs, &[z[6], z[7]])
            },
            &xv,
        );
        (
            j.fixed_columns::<6>(0).into(),
            j.fixed_columns::<2>(6).into(),
        )
    }

    fn jacobians(
        &self,
        x: &StickState,
        f: &StickState,
    ) -> (SMatrix<f64, 5, 6>, SMatrix<f64, 5, 6>) {
        transverse_jacobians(self.0, x, f)
    }
}

/// A(x), B(x) of the transverse linearization at a point of the cycle
/// ([`crate::methods::transverse::a_b`] on the stick's coordinates).
pub fn a_b(plan: &PropellerPlan, x: &StickState) -> (M5, M52) {
    crate::methods::transverse::a_b(&StickTransverse(plan), x)
}

/// The hybrid transverse linearization of the planned cycle.
#[derive(Clone, Debug)]
pub struct StickLinearization {
    /// Uniform grid on [0, T], s.
    pub tau_s: Vec<f64>,
    /// x*(τ).
    pub states: Vec<StickState>,
    /// A(τ).
    pub a: Vec<M5>,
    /// B(τ) (inputs v after the PFL).
    pub b: Vec<M52>,
    /// Nominal forces u*(τ), N.
    pub nominal_force: Vec<StickInput>,
    /// Jump L at the contact reset.
    pub jump: M5,
    /// |φ*(T) − 2π| from the time integration of the reduced dynamics, rad.
    pub phase_closure_rad: f64,
    /// Largest |Dh f*| along the cycle (0 up to round-off: h is constant on the cycle).
    pub max_dh_f: f64,
}

/// Why the design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StickControlError {
    /// The plan failed.
    #[error(transparent)]
    Plan(#[from] PropellerError),
    /// The Riccati iteration failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
    /// Integration along the cycle failed.
    #[error("integrating the cycle failed: {0}")]
    Integration(String),
    /// Bad weights.
    #[error("invalid controller weights: {0}")]
    Weights(String),
}

/// Linearizes along the cycle on `n` samples (odd).
pub fn linearize(plan: &PropellerPlan, n: usize) -> Result<StickLinearization, StickControlError> {
    let n = if n.is_multiple_of(2) { n + 1 } else { n }.max(3);
    let period = plan.period_s;
    let mut rhs = |_t: f64, y: &SVector<f64, 2>| -> SVector<f64, 2> {
        let [a, b, g] = plan.abg(y[0]);
        SVector::<f64, 2>::new(y[1], -(b * y[1] * y[1] + g) / a)
    };
    let err = |e: crate::dynamics::StepError| StickControlError::Integration(e.to_string());
    let y0 = SVector::<f64, 2>::new(0.0, plan.spin0_rad_s);
    let opts = IntegratorOptions {
        rtol: 1e-13,
        atol: 1e-13,
        ..Default::default()
    };
    let mut ode = Dop853::new(&mut rhs, 0.0, y0, opts).map_err(err)?;
    let mut out = StickLinearization {
        tau_s: Vec::with_capacity(n),
        states: Vec::with_capacity(n),
        a: Vec::with_capacity(n),
        b: Vec::with_capacity(n),
        nominal_force: Vec::with_capacity(n),
        jump: M5::zeros(),
        phase_closure_rad: 0.0,
        max_dh_f: 0.0,
    };
    // The reduced dynamics (one dimension, cheap) in time order, then the samples' Jacobians
    // (hyper-dual passes: the cost) in parallel — each sample on its own, so the result does
    // not depend on the thread count.
    let mut spins = Vec::with_capacity(n);
    for k in 0..n {
        let t = period * k as f64 / (n - 1) as f64;
        ode.step_until(&mut rhs, t, period).map_err(err)?;
        spins.push((t, if k == 0 { y0 } else { ode.dense(&mut rhs, t) }));
    }
    let samples: Vec<_> = spins
        .par_iter()
        .map(|&(t, y)| {
            let [[r, r1, _], [th, th1, _]] = plan.shape.jet(y[0]);
            let x = StickState::new(r, th, y[0], r1 * y[1], th1 * y[1], y[1]);
            let parts = crate::methods::transverse::a_b_parts(&StickTransverse(plan), &x);
            let dh_f = (parts.dh * parts.f).abs().max();
            let xa: [f64; 6] = x.into();
            let force = StickInput::from(pfl_input(plan, &xa, &[0.0, 0.0]));
            (t, x, parts.a, parts.b, force, dh_f)
        })
        .collect();
    for (t, x, a, b, force, dh_f) in samples {
        out.max_dh_f = out.max_dh_f.max(dh_f);
        out.nominal_force.push(force);
        out.tau_s.push(t);
        out.states.push(x);
        out.a.push(a);
        out.b.push(b);
    }
    let pre = out.states[n - 1];
    out.phase_closure_rad = (pre[2] - TAU).abs();
    let model = &plan.model;
    let nrm = model.guard_gradient(CONTACT_RESET, &pre);
    let post = model.reset(CONTACT_RESET, &pre);
    out.jump = crate::methods::transverse::jump(
        &StickTransverse(plan),
        &pre,
        &post,
        &model.reset_jacobian(CONTACT_RESET, &pre),
        &nrm,
    );
    Ok(out)
}

/// Weights and limits of the controller.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StickLqrWeights {
    /// Q = diag on x⊥ = [I, y1, y2, ẏ1, ẏ2] (units: rad²/s², m, rad, m/s, rad/s).
    pub q: [f64; 5],
    /// R = diag on v = (ÿ1, ÿ2) (m/s², rad/s²).
    pub r: [f64; 2],
    /// Q added at the reset.
    pub q_jump: [f64; 5],
    /// Smallest normal force the saturation allows, N (> 0: the hand only pushes).
    pub min_normal_n: f64,
    /// Largest normal force, N.
    pub max_normal_n: f64,
}

impl Default for StickLqrWeights {
    fn default() -> Self {
        Self {
            q: [1.0, 1000.0, 100.0, 10.0, 1.0],
            r: [1.0, 1.0],
            q_jump: [1.0, 1000.0, 100.0, 10.0, 1.0],
            min_normal_n: 0.05,
            max_normal_n: 30.0,
        }
    }
}

impl StickLqrWeights {
    /// Checks the weights.
    pub fn validate(&self) -> Result<(), StickControlError> {
        let bad = |m: String| Err(StickControlError::Weights(m));
        if self
            .q
            .iter()
            .chain(&self.q_jump)
            .any(|v| !v.is_finite() || *v < 0.0)
        {
            return bad("Q entries must be finite and ≥ 0".into());
        }
        if self.r.iter().any(|v| !v.is_finite() || *v <= 0.0) {
            return bad("R entries must be finite and > 0".into());
        }
        if !(self.min_normal_n > 0.0
            && self.max_normal_n > self.min_normal_n
            && self.max_normal_n.is_finite())
        {
            return bad(format!(
                "need 0 < min_normal_n < max_normal_n (got {} and {})",
                self.min_normal_n, self.max_normal_n
            ));
        }
        Ok(())
    }
}

/// The designed controller.
#[derive(Clone, Debug)]
pub struct StickController {
    /// The cycle.
    pub plan: PropellerPlan,
    /// Its transverse linearization.
    pub linearization: StickLinearization,
    /// The Riccati solution.
    pub riccati: PeriodicRiccati<5, 2>,
    /// Weights used.
    pub weights: StickLqrWeights,
    /// K_ij(φ), row-major (2 × 5).
    pub gain_series: Vec<Chebyshev>,
    /// u*(t) on [0, T]: (Ft, Fn) series for the open loop.
    pub nominal_series: [Chebyshev; 2],
}

/// Plans the cycle and designs the controller.
pub fn design(
    params: &StickParams,
    spec: &PropellerSpec,
    weights: StickLqrWeights,
) -> Result<StickController, StickControlError> {
    weights.validate()?;
    let plan = plan_propeller(params, spec)?;
    design_for(plan, weights)
}

/// Designs the controller for a planned cycle.
pub fn design_for(
    plan: PropellerPlan,
    weights: StickLqrWeights,
) -> Result<StickController, StickControlError> {
    design_with_samples(plan, weights, STICK_LQR_SAMPLES)
}

/// [`design_for`] with `samples` samples of A, B (odd; the Riccati sweep's RK4 step is two
/// sample intervals).
pub fn design_with_samples(
    plan: PropellerPlan,
    weights: StickLqrWeights,
    samples: usize,
) -> Result<StickController, StickControlError> {
    weights.validate()?;
    let lin = linearize(&plan, samples)?;
    design_on(plan, lin, weights)
}

/// The design on a given linearization of `plan` (periodic Riccati, gains, their series):
/// what a change of Q or R costs — the cycle and its linearization do not depend on them.
pub fn design_on(
    plan: PropellerPlan,
    lin: StickLinearization,
    weights: StickLqrWeights,
) -> Result<StickController, StickControlError> {
    design_from(plan, lin, weights, None)
}

/// A design's controller retuned to new weights: on its cycle and linearization, the Riccati
/// sweeps started from its own P(T) (the app's Q/R sliders: a small change of the weights
/// moves P little, so fewer periods reach the same 1e-12).
pub fn retune(
    ctrl: &StickController,
    weights: StickLqrWeights,
) -> Result<StickController, StickControlError> {
    design_from(
        ctrl.plan.clone(),
        ctrl.linearization.clone(),
        weights,
        Some(&ctrl.riccati),
    )
}

/// The hybrid LQR problem of a linearization with these weights.
pub fn lqr_problem(lin: &StickLinearization, weights: &StickLqrWeights) -> HybridLqrProblem<5, 2> {
    HybridLqrProblem::<5, 2> {
        tau_s: lin.tau_s.clone(),
        a: lin.a.clone(),
        b: lin.b.clone(),
        jump: lin.jump,
        q: M5::from_diagonal(&weights.q.into()),
        r: SMatrix::<f64, 2, 2>::from_diagonal(&weights.r.into()),
        q_jump: M5::from_diagonal(&weights.q_jump.into()),
    }
}

fn design_from(
    plan: PropellerPlan,
    lin: StickLinearization,
    weights: StickLqrWeights,
    previous: Option<&PeriodicRiccati<5, 2>>,
) -> Result<StickController, StickControlError> {
    weights.validate()?;
    let prob = lqr_problem(&lin, &weights);
    let riccati = design_riccati(&prob, previous)?;
    let phis: Vec<f64> = lin.states.iter().map(|x| x[2]).collect();
    let sampled = |i: usize, j: usize, phi: f64| -> f64 {
        let last = phis.len() - 1;
        let idx = phis.partition_point(|p| *p < phi).clamp(1, last);
        let (a, b) = (idx - 1, idx);
        let w = ((phi - phis[a]) / (phis[b] - phis[a])).clamp(0.0, 1.0);
        riccati.k[a][(i, j)] * (1.0 - w) + riccati.k[b][(i, j)] * w
    };
    let gain_series = (0..10)
        .map(|ij| Chebyshev::fit(0.0, TAU, GAIN_NODES, |phi| sampled(ij / 5, ij % 5, phi)))
        .collect();
    let period = plan.period_s;
    let n = lin.tau_s.len();
    let nominal = |c: usize, t: f64| -> f64 {
        let pos = (t / period * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
        let a = (pos.floor() as usize).min(n - 2);
        let w = pos - a as f64;
        lin.nominal_force[a][c] * (1.0 - w) + lin.nominal_force[a + 1][c] * w
    };
    let nominal_series = [0, 1].map(|c| Chebyshev::fit(0.0, period, 128, |t| nominal(c, t)));
    Ok(StickController {
        plan,
        linearization: lin,
        riccati,
        weights,
        gain_series,
        nominal_series,
    })
}

/// Which input the stick gets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StickMode {
    /// PFL + transverse LQR, saturated into the friction cone.
    Controlled,
    /// The nominal forces u*(t mod T), no feedback.
    OpenLoop,
}

/// The feedback on the nonlinear stick.
pub struct StickFeedback<'a> {
    ctrl: &'a StickController,
    mode: StickMode,
}

impl<'a> StickFeedback<'a> {
    /// The feedback of a design.
    pub fn new(ctrl: &'a StickController, mode: StickMode) -> Self {
        Self { ctrl, mode }
    }

    fn unsaturated<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; 6]) -> [T; 2] {
        let plan = &self.ctrl.plan;
        let h = transverse(plan, x);
        let g = &self.ctrl.gain_series;
        let mut v = [T::zero(); 2];
        for (i, vi) in v.iter_mut().enumerate() {
            for (j, hj) in h.iter().enumerate() {
                *vi -= g[5 * i + j].eval_generic(x[2]) * *hj;
            }
        }
        pfl_input(plan, x, &v)
    }

    /// The force the controller wants (before saturation) and what it applies, N.
    pub fn forces(&self, t_s: f64, x: &StickState) -> (StickInput, StickInput) {
        let want = match self.mode {
            StickMode::Controlled => {
                let xa: [f64; 6] = (*x).into();
                StickInput::from(self.unsaturated(&xa))
            }
            StickMode::OpenLoop => {
                let t = t_s.rem_euclid(self.ctrl.plan.period_s);
                let s = &self.ctrl.nominal_series;
                StickInput::new(s[0].eval(t), s[1].eval(t))
            }
        };
        (want, self.saturate(&want).0)
    }

    /// Saturates into the friction cone and returns the force and the saturation's Jacobian.
    /// A force outside the cone |Ft| ≤ μFn goes to the nearest point of the cone (pressing
    /// harder buys friction; clipping Ft alone would drop the tangential push the feedback
    /// asked for); then Fn is limited to [min_normal_n, max_normal_n] and Ft to ±μFn.
    fn saturate(&self, u: &StickInput) -> (StickInput, SMatrix<f64, 2, 2>) {
        let mut jac = SMatrix::<f64, 2, 2>::identity();
        if self.mode == StickMode::OpenLoop {
            return (*u, jac);
        }
        let w = &self.ctrl.weights;
        let mu = self.ctrl.plan.model.params.friction_coeff;
        let mut v = *u;
        if v[0].abs() > mu * v[1] {
            // Nearest point of the cone: on the boundary ray e = (±μ, 1)/√(1 + μ²), or the
            // apex when u points away from it.
            let e = StickInput::new(v[0].signum() * mu, 1.0) / (1.0 + mu * mu).sqrt();
            let s = e.dot(&v);
            if s > 0.0 {
                v = e * s;
                jac = e * e.transpose();
            } else {
                v = StickInput::zeros();
                jac = SMatrix::zeros();
            }
        }
        if v[1] < w.min_normal_n || v[1] > w.max_normal_n {
            v[1] = v[1].clamp(w.min_normal_n, w.max_normal_n);
            jac.row_mut(1).fill(0.0);
        }
        if v[0].abs() > mu * v[1] {
            let sign = v[0].signum();
            v[0] = sign * mu * v[1];
            let row1 = jac.row(1).into_owned();
            jac.set_row(0, &(row1 * (sign * mu)));
        }
        (v, jac)
    }
}

impl Feedback<6, 2> for StickFeedback<'_> {
    fn input(&self, t_s: f64, x: &StickState) -> StickInput {
        self.forces(t_s, x).1
    }
    /// Exact (AD) through the PFL and the saturation (piecewise linear: its Jacobian where the
    /// force is outside the cone is the projector onto the cone's edge).
    fn input_jacobian(&self, _t_s: f64, x: &StickState) -> SMatrix<f64, 2, 6> {
        if self.mode == StickMode::OpenLoop {
            return SMatrix::zeros();
        }
        let j = jacobian(|z: &[Dual64; 6]| self.unsaturated(z), x);
        let xa: [f64; 6] = (*x).into();
        let want = StickInput::from(self.unsaturated(&xa));
        self.saturate(&want).1 * j
    }
}

/// A perturbation of the cycle's start x*(0) on the section φ = 0.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct StickPerturbation {
    /// δr, m.
    pub r_m: f64,
    /// δθ, rad.
    pub theta_rad: f64,
    /// δṙ, m/s.
    pub dr_m_s: f64,
    /// δθ̇, rad/s.
    pub dtheta_rad_s: f64,
    /// δφ̇, rad/s.
    pub dphi_rad_s: f64,
}

impl StickPerturbation {
    /// No perturbation.
    pub const ZERO: Self = Self {
        r_m: 0.0,
        theta_rad: 0.0,
        dr_m_s: 0.0,
        dtheta_rad_s: 0.0,
        dphi_rad_s: 0.0,
    };
    /// The documented default: position and velocity together (δr = 5 mm, δθ = 0.02 rad,
    /// δṙ = 0.05 m/s, δθ̇ = 0.2 rad/s, δφ̇ = 0.3 rad/s).
    pub const DEFAULT: Self = Self {
        r_m: 0.005,
        theta_rad: 0.02,
        dr_m_s: 0.05,
        dtheta_rad_s: 0.2,
        dphi_rad_s: 0.3,
    };
    /// The default's position part.
    pub const POSITION: Self = Self {
        dr_m_s: 0.0,
        dtheta_rad_s: 0.0,
        dphi_rad_s: 0.0,
        ..Self::DEFAULT
    };
    /// The default's velocity part.
    pub const VELOCITY: Self = Self {
        r_m: 0.0,
        theta_rad: 0.0,
        ..Self::DEFAULT
    };

    /// Names accepted by [`Self::set`].
    pub const NAMES: [&'static str; 5] = ["r", "theta", "dr", "dtheta", "dphi"];

    /// Sets one component by name.
    pub fn set(&mut self, name: &str, value: f64) -> Result<(), String> {
        if !value.is_finite() {
            return Err(format!(
                "perturbation {name} = {value} is not a finite number"
            ));
        }
        match name {
            "r" => self.r_m = value,
            "theta" => self.theta_rad = value,
            "dr" => self.dr_m_s = value,
            "dtheta" => self.dtheta_rad_s = value,
            "dphi" => self.dphi_rad_s = value,
            _ => {
                return Err(format!(
                    "unknown perturbation '{name}' (known: {})",
                    Self::NAMES.join(", ")
                ));
            }
        }
        Ok(())
    }

    /// x*(0) + δ.
    pub fn apply(&self, x0: &StickState) -> StickState {
        let mut x = *x0;
        x[0] += self.r_m;
        x[1] += self.theta_rad;
        x[3] += self.dr_m_s;
        x[4] += self.dtheta_rad_s;
        x[5] += self.dphi_rad_s;
        x
    }
}

impl std::fmt::Display for StickPerturbation {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "δr = {} m, δθ = {} rad, δṙ = {} m/s, δ(dθ/dt) = {} rad/s, δφ̇ = {} rad/s",
            self.r_m, self.theta_rad, self.dr_m_s, self.dtheta_rad_s, self.dphi_rad_s
        )
    }
}

/// One recorded sample of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunSample {
    /// Time, s.
    pub t_s: f64,
    /// State.
    pub state: StickState,
    /// Applied force (Ft, Fn), N.
    pub force_n: StickInput,
    /// x⊥.
    pub transverse: [f64; 5],
}

/// A simulated run.
#[derive(Clone, Debug, PartialEq)]
pub struct StickRun {
    /// x⊥ just after each contact reset (index 0: the start).
    pub transverse_at_resets: Vec<[f64; 5]>,
    /// Times of the resets, s.
    pub reset_times_s: Vec<f64>,
    /// Largest applied |Ft| and Fn, N.
    pub max_force_n: [f64; 2],
    /// Fraction of the recorded samples where the wanted force was clipped.
    pub saturated_fraction: f64,
    /// Why the run ended early (the stick dropped, the integration failed).
    pub dropped: Option<String>,
    /// Samples every `record_dt` (empty if not asked for).
    pub samples: Vec<RunSample>,
}

impl StickRun {
    /// Geometric-mean contraction of |x⊥| per revolution over resets `from..` while it is above
    /// the integration noise.
    pub fn contraction(&self, from: usize) -> Option<f64> {
        crate::methods::lqr::geometric_contraction(
            self.transverse_at_resets.iter().map(scaled_norm).skip(from),
        )
    }

    /// Revolutions completed.
    pub fn revolutions(&self) -> usize {
        self.reset_times_s.len()
    }
}

/// |x⊥| with I scaled to the units of the others (I / (2 φ̇ ≈ 20 rad/s) ≈ δφ̇).
pub fn scaled_norm(v: &[f64; 5]) -> f64 {
    let w = [0.05, 1.0, 1.0, 1.0, 1.0];
    v.iter()
        .zip(w)
        .map(|(a, w)| (a * w) * (a * w))
        .sum::<f64>()
        .sqrt()
}

/// Integration tolerance of the command line's runs (`simulate devil-stick`): they report the
/// contraction per revolution, read off |x⊥| down to ~1e-8, so the run is kept two decades
/// below.
pub const SIM_TOL: f64 = 1e-11;

/// Integration tolerance of the saturation check after every design: it counts clipped
/// samples and drops, it measures no contraction.
pub const SATURATION_CHECK_TOL: f64 = 1e-8;

/// Simulates `periods` revolutions from x0 (on φ = 0) at [`SIM_TOL`].
pub fn simulate(
    ctrl: &StickController,
    x0: &StickState,
    periods: usize,
    mode: StickMode,
    record_dt_s: Option<f64>,
) -> StickRun {
    simulate_with_tol(ctrl, x0, periods, mode, record_dt_s, SIM_TOL)
}

/// [`simulate`] with the integrator's tolerance `tol` (relative and absolute).
pub fn simulate_with_tol(
    ctrl: &StickController,
    x0: &StickState,
    periods: usize,
    mode: StickMode,
    record_dt_s: Option<f64>,
    tol: f64,
) -> StickRun {
    let fb = StickFeedback::new(ctrl, mode);
    let plan = &ctrl.plan;
    let cl = ClosedLoop {
        plant: &plan.model,
        feedback: &fb,
    };
    let xa: [f64; 6] = (*x0).into();
    let mut run = StickRun {
        transverse_at_resets: vec![transverse(plan, &xa)],
        reset_times_s: Vec::new(),
        max_force_n: [0.0; 2],
        saturated_fraction: 0.0,
        dropped: None,
        samples: Vec::new(),
    };
    let mut opts = SimOptions::with_tol(tol);
    opts.max_steps = 2_000_000;
    let mut sim = match HybridSim::new(&cl, 0.0, *x0, opts) {
        Ok(s) => s,
        Err(e) => {
            run.dropped = Some(e.to_string());
            return run;
        }
    };
    let (mut n_samples, mut n_sat) = (0usize, 0usize);
    let mut next_record = 0.0;
    let horizon = periods as f64 * plan.period_s * 3.0 + 1.0;
    let mut record = |t: f64, x: &StickState, run: &mut StickRun| {
        let (want, got) = fb.forces(t, x);
        n_samples += 1;
        if want != got {
            n_sat += 1;
        }
        run.max_force_n[0] = run.max_force_n[0].max(got[0].abs());
        run.max_force_n[1] = run.max_force_n[1].max(got[1]);
        if record_dt_s.is_some() {
            let xa: [f64; 6] = (*x).into();
            run.samples.push(RunSample {
                t_s: t,
                state: *x,
                force_n: got,
                transverse: transverse(plan, &xa),
            });
        }
    };
    let dt = record_dt_s.unwrap_or(plan.period_s / 50.0).max(1e-4);
    while run.reset_times_s.len() < periods {
        let outcome = sim.step(horizon);
        match outcome {
            Ok(StepOutcome::InternalStep) => {
                while next_record <= sim.t() {
                    let x = sim.dense(next_record);
                    record(next_record, &x, &mut run);
                    next_record += dt;
                }
            }
            Ok(StepOutcome::Event(ev)) => {
                // The dense output of the step cut by the reset is gone: one exact sample at
                // the reset instead of the interpolated ones.
                if next_record <= ev.t_s {
                    record(ev.t_s, &ev.post, &mut run);
                    while next_record <= ev.t_s {
                        next_record += dt;
                    }
                }
                let xa: [f64; 6] = ev.post.into();
                run.transverse_at_resets.push(transverse(plan, &xa));
                run.reset_times_s.push(ev.t_s);
            }
            Ok(StepOutcome::EndTime) => {
                run.dropped = Some(format!(
                    "no contact reset for {:.2} s: the stick is not turning",
                    horizon
                ));
                break;
            }
            Err(e) => {
                run.dropped = Some(format!("{e} (revolution {})", run.reset_times_s.len() + 1));
                break;
            }
        }
    }
    run.saturated_fraction = n_sat as f64 / n_samples.max(1) as f64;
    run
}

/// Monodromy of the nonlinear closed loop from x*(0) over one revolution (variational
/// equations and the saltation matrix of the reset), and its eigenvalues by decreasing modulus:
/// one of them is the trivial 1 (the flow direction), the others are the Poincaré multipliers.
pub fn closed_loop_monodromy(
    ctrl: &StickController,
) -> Result<(SMatrix<f64, 6, 6>, Vec<Complex<f64>>), StickControlError> {
    let fb = StickFeedback::new(ctrl, StickMode::Controlled);
    let cl = ClosedLoop {
        plant: &ctrl.plan.model,
        feedback: &fb,
    };
    let x0 = ctrl.linearization.states[0];
    let err = |e: crate::dynamics::SimError| StickControlError::Integration(e.to_string());
    let mut sim = HybridSim::new(
        &cl,
        0.0,
        Variational::identity_at(x0),
        SimOptions::with_tol(1e-12),
    )
    .map_err(err)?;
    let ev = sim
        .advance(3.0 * ctrl.plan.period_s)
        .map_err(err)?
        .ok_or_else(|| StickControlError::Integration("no contact reset".into()))?;
    let m = ev.post.phi;
    let d = nalgebra::DMatrix::from_column_slice(6, 6, m.as_slice());
    let mut v: Vec<Complex<f64>> = d.complex_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    Ok((m, v))
}

impl StickController {
    /// Closed-loop spectral radius of the linear monodromy.
    pub fn closed_loop_radius(&self) -> f64 {
        self.riccati.closed_loop_radius()
    }

    /// The model under the nominal PFL field, as a plant for [`ClosedLoop`].
    pub fn model(&self) -> &DevilStick {
        &self.plan.model
    }

    /// x*(0).
    pub fn start(&self) -> StickState {
        self.linearization.states[0]
    }

    /// The plant's field with the applied input (for tests and the app).
    pub fn field(&self, mode: StickMode, t_s: f64, x: &StickState) -> StickState {
        let fb = StickFeedback::new(self, mode);
        self.plan.model.field_u(t_s, x, &fb.input(t_s, x))
    }
}

/// Share of the samples clipped into the friction cone above which the linear closed-loop ρ
/// is said not to describe the loop (a saturated feedback is not the linear one).
pub const SATURATION_WARN_FRACTION: f64 = 0.10;

/// Revolutions of the saturation check the app runs after every design.
pub const SATURATION_CHECK_REVOLUTIONS: usize = 3;

/// The nonlinear closed loop from the default perturbation ([`StickPerturbation::DEFAULT`]):
/// how much of the feedback was clipped into the friction cone, and whether the stick was held.
/// The linear ρ assumes an unsaturated feedback; this says when that assumption fails.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct SaturationCheck {
    /// Revolutions simulated (asked).
    pub revolutions_asked: usize,
    /// Revolutions completed.
    pub revolutions: usize,
    /// Fraction of the samples where the wanted force was clipped.
    pub saturated_fraction: f64,
    /// Why the run ended early (the stick dropped).
    pub dropped: Option<String>,
}

impl SaturationCheck {
    /// Runs the check over `revolutions` revolutions at [`SATURATION_CHECK_TOL`] (the app runs
    /// it after every design).
    pub fn run(ctrl: &StickController, revolutions: usize) -> Self {
        let x0 = StickPerturbation::DEFAULT.apply(&ctrl.start());
        let run = simulate_with_tol(
            ctrl,
            &x0,
            revolutions,
            StickMode::Controlled,
            None,
            SATURATION_CHECK_TOL,
        );
        Self::from_run(&run, revolutions)
    }

    /// The check read off a run of `revolutions` revolutions.
    pub fn from_run(run: &StickRun, revolutions: usize) -> Self {
        Self {
            revolutions_asked: revolutions,
            revolutions: run.revolutions(),
            saturated_fraction: run.saturated_fraction,
            dropped: run.dropped.clone(),
        }
    }

    /// A warning when the feedback saturates (more than [`SATURATION_WARN_FRACTION`] of the
    /// samples clipped) or the stick is dropped; `None` when the linear ρ can be trusted.
    pub fn warning(&self) -> Option<String> {
        let pct = 100.0 * self.saturated_fraction;
        match &self.dropped {
            Some(why) => Some(format!(
                "the feedback saturates: from the default perturbation {pct:.0} % of the samples were clipped into the friction cone and the stick fell ({why}); the linear ρ does not describe this loop"
            )),
            None if self.saturated_fraction > SATURATION_WARN_FRACTION => Some(format!(
                "the feedback saturates: from the default perturbation {pct:.0} % of the samples were clipped into the friction cone over {} revolutions; the linear ρ overstates the contraction",
                self.revolutions
            )),
            None => None,
        }
    }
}

/// φ = 0, just after a contact reset, as a section for the generic methods
/// ([`crate::methods::poincare`]), with the coordinates z = (r, θ, ṙ, θ̇, φ̇).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct PhiZero;

/// Where φ sits in the stick's state (dropped by the section's coordinates).
const PHI: usize = 2;

impl Section<6, 5> for PhiZero {
    fn lift(&self, z: &SVector<f64, 5>) -> StickState {
        StickState::from_fn(|i, _| match i {
            PHI => 0.0,
            i if i < PHI => z[i],
            i => z[i - 1],
        })
    }
    fn coords(&self, x: &StickState) -> SVector<f64, 5> {
        SVector::<f64, 5>::from_fn(|i, _| if i < PHI { x[i] } else { x[i + 1] })
    }
    fn lift_jacobian(&self, _z: &SVector<f64, 5>) -> SMatrix<f64, 6, 5> {
        SMatrix::<f64, 6, 5>::from_fn(|i, j| {
            f64::from(i != PHI && j == if i < PHI { i } else { i - 1 })
        })
    }
    fn coords_jacobian(&self, _x: &StickState) -> SMatrix<f64, 5, 6> {
        SMatrix::<f64, 5, 6>::from_fn(|i, j| f64::from(j == if i < PHI { i } else { i + 1 }))
    }
}

/// Integration tolerance of the closed-loop return map behind the multipliers.
pub const RETURN_MAP_TOL: f64 = 1e-12;
/// Relative step of the central differences of the return map. At tolerance 1e-12 the
/// simulated map jitters with the integrator's step selection (measured on the default stick:
/// the multipliers by differences against the variational ones are off by 9e-8 at h = 1e-4,
/// 1.3e-4 at 3e-5, 3.7e-6 at 1e-5, 3e-5 at 1e-6; at tolerance 1e-13, 3.5e-8 at 3e-5): the
/// truncation error ~h² is the smaller one at 1e-4.
pub const RETURN_MAP_FD_STEP: f64 = 1e-4;

/// The nonlinear closed loop's return map on φ = 0 at the cycle, and its multipliers by two
/// independent routes, next to the linear (Riccati) prediction.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ClosedLoopReturn {
    /// z* = x*(0) in the section's coordinates (r, θ, ṙ, θ̇, φ̇).
    pub fixed_point: [f64; 5],
    /// |P(z*) − z*|: how periodic the planned cycle is under the nonlinear closed loop.
    pub return_residual: f64,
    /// Multipliers from the variational equations and the saltation matrix, by modulus.
    pub variational: Vec<(f64, f64)>,
    /// Multipliers from central differences of the simulated map.
    pub finite_differences: Vec<(f64, f64)>,
    /// Largest distance between the two routes' multipliers.
    pub routes_distance: f64,
    /// The closed-loop multipliers of the transverse linearization (the Riccati design).
    pub linear: Vec<(f64, f64)>,
    /// Largest distance between the linear prediction and the variational route.
    pub linear_distance: f64,
}

/// The closed loop (PFL + transverse LQR, saturated into the cone) as a hybrid system.
fn closed_loop_of<'a>(
    ctrl: &'a StickController,
    fb: &'a StickFeedback<'a>,
) -> ClosedLoop<'a, DevilStick, StickFeedback<'a>, 2> {
    ClosedLoop {
        plant: &ctrl.plan.model,
        feedback: fb,
    }
}

/// How the closed loop's returns are simulated (tolerance `tol`; three periods without a reset
/// is a failure).
fn return_options(ctrl: &StickController, tol: f64) -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(tol),
        max_time_s: 3.0 * ctrl.plan.period_s,
    }
}

/// The next return to φ = 0 from the section point `z` under `mode` (integration tolerance
/// `tol`): `None` where the stick drops or three periods pass without a reset.
pub fn return_from(
    ctrl: &StickController,
    mode: StickMode,
    z: &SVector<f64, 5>,
    tol: f64,
) -> Option<SVector<f64, 5>> {
    let fb = StickFeedback::new(ctrl, mode);
    let cl = closed_loop_of(ctrl, &fb);
    return_map(&cl, &PhiZero, z, &return_options(ctrl, tol))
        .ok()
        .map(|r| r.z)
}

/// One return from `z` traced as [`return_from`] walks it: the stick's state over time and
/// the contact reset that ends it.
pub fn trace_from(
    ctrl: &StickController,
    mode: StickMode,
    z: &SVector<f64, 5>,
    tol: f64,
    dt: Option<f64>,
) -> crate::seam::cycle::Trace {
    let fb = StickFeedback::new(ctrl, mode);
    let cl = closed_loop_of(ctrl, &fb);
    let o = return_options(ctrl, tol);
    let traced = crate::methods::poincare::trace(
        &cl,
        PhiZero.lift(z),
        o.sim,
        o.max_time_s,
        1,
        dt,
        |_, _| Some(true),
    );
    let next = traced.end.map(|x| PhiZero.coords(&x).as_slice().to_vec());
    crate::seam::cycle::Trace::of(traced, cl.guards(), next)
}

/// The closed loop's return map on φ = 0 at the cycle and its multipliers by two routes.
pub fn closed_loop_return(ctrl: &StickController) -> Result<ClosedLoopReturn, StickControlError> {
    let fb = StickFeedback::new(ctrl, StickMode::Controlled);
    let cl = closed_loop_of(ctrl, &fb);
    let opts = return_options(ctrl, RETURN_MAP_TOL);
    let z_star = PhiZero.coords(&ctrl.start());
    let err = |e: ReturnError| StickControlError::Integration(e.to_string());
    let (ret, j_var) = return_jacobian(&cl, &PhiZero, &z_star, &opts).map_err(err)?;
    let j_fd =
        return_jacobian_fd(&cl, &PhiZero, &z_star, RETURN_MAP_FD_STEP, &opts).map_err(err)?;
    let (var, fd) = (multipliers(&j_var), multipliers(&j_fd));
    let linear = ctrl.riccati.closed_loop_multipliers.clone();
    let pairs = |v: &[Complex<f64>]| v.iter().map(|z| (z.re, z.im)).collect();
    Ok(ClosedLoopReturn {
        fixed_point: z_star.into(),
        return_residual: (ret.z - z_star).norm(),
        routes_distance: spectrum_distance(&var, &fd),
        linear_distance: spectrum_distance(&linear, &var),
        variational: pairs(&var),
        finite_differences: pairs(&fd),
        linear: pairs(&linear),
    })
}

/// Integration tolerance of the closed-loop basin (it sorts fates, it measures no rate).
pub const BASIN_TOL: f64 = 1e-9;

/// The closed loop's basin on a 2-D slice of φ = 0 through x*(0): which kicks of the section's
/// coordinates (r, θ, ṙ, θ̇, φ̇) the controller catches, in how many revolutions (|z − z*| ≤
/// `tol`), and which drop the stick.
pub fn closed_loop_basin(
    ctrl: &StickController,
    slice: &Slice,
    revolutions: usize,
    tol: f64,
) -> SliceFates {
    closed_loop_basin_rows(ctrl, slice, revolutions, tol, |job| {
        let all: Vec<usize> = (0..slice.grid.max(1)).collect();
        SliceFates::of_rows(slice, job(&all, &|| {}))
    })
}

/// [`closed_loop_basin`] row by row: `f` gets the rows' classifier (rows, progress per row) —
/// for a shard's rows ([`crate::shard`]) or a progress bar.
pub fn closed_loop_basin_rows<R>(
    ctrl: &StickController,
    slice: &Slice,
    revolutions: usize,
    tol: f64,
    f: impl FnOnce(&RowsFn<'_>) -> R,
) -> R {
    let fb = StickFeedback::new(ctrl, StickMode::Controlled);
    let cl = closed_loop_of(ctrl, &fb);
    let z_star = PhiZero.coords(&ctrl.start());
    let opts = return_options(ctrl, BASIN_TOL);
    let job = SliceJob {
        sys: &cl,
        section: &PhiZero,
        z_star: &z_star,
        slice,
        max_returns: revolutions,
        tol,
        opts: &opts,
        tail: None,
    };
    f(&|rows, progress| job.rows(rows, progress))
}

/// How the stick's basin pictures speak of fates.
pub const FATE_WORDS: crate::methods::basin::FateWords = crate::methods::basin::FateWords {
    caught: "caught",
    count: "revolutions",
    fell: "dropped",
    unit: "revolution",
    other: "other periodic attractor",
};

/// Names of the section's coordinates, for the command line.
pub const SECTION_COORDS: [&str; 5] = ["r", "theta", "dr", "dtheta", "dphi"];
