//! Orbital stabilization of a planned linkage cycle (the torso biped) by the hybrid transverse
//! LQR.
//!
//! **Inputs.** The motors' torques are written through the partial feedback linearization of
//! the constraint's outputs y = (q_1 − φ_1(θ), q_2 − φ_2(θ)): u = u(x, v) gives ÿ = v exactly
//! ([`super::vhc::output_torques`]). The planned cycle is the motion with v = 0 (on it y ≡ 0).
//!
//! **Transverse coordinates** (2N − 1 = 5): x⊥ = [I, y_1, y_2, ẏ_1, ẏ_2] with
//! I = θ̇² − θ̇*²(θ), θ̇*² the planned cycle's (the reduced dynamics integrated by DOP853 and
//! expanded in a Chebyshev series), so h(x) = 0 on the cycle and I = 0 is invariant under the
//! reduced dynamics. Dh and its rate come from hyper-dual numbers, ∂f/∂x and ∂f/∂v of the
//! PFL field from dual numbers: the generic [`crate::methods::transverse`] gives A(τ), B(τ)
//! and the jump L; [`crate::methods::lqr`] the periodic Riccati solution and K(τ).
//!
//! **Feedback** on the nonlinear walker: v = −K(θ) x⊥(x), θ = q_0 fixing the phase (the θ =
//! const moving section), K(θ) as Chebyshev series, each torque limited to the file's
//! `max_torque_nm`.
//!
//! **Multipliers, two routes each.** Open loop (v = 0: the constraint's computed torque with
//! no transverse feedback) and closed loop: (1) the eigenvalues of the transverse monodromy
//! L Φ⊥(Te) (from A, or A − BK); (2) the full return map of the nonlinear walker on its
//! post-strike section (5 coordinates) by the variational equations with the exact saltation
//! matrix. The zero dynamics' δ²ψ of the planner is the open loop's multiplier along I (A is
//! block triangular there: ÿ = v does not see I).

use nalgebra::{Complex, SMatrix, SVector};
use num_dual::{Dual64, DualNum, HyperDual64};

use super::gait::PostStrike;
use super::hybrid::{FOOT_STRIKE, LinkageSystem};
use super::scenario::LqrSpec;
use super::vhc::{
    Constraint, INPUTS, LINKS, PlannedGait, Reduced, State, input_matrix, output_torques,
    reference_speed,
};
use crate::dynamics::autodiff::jacobian;
use crate::dynamics::{
    ClosedLoop, Dop853, Feedback, HybridSim, HybridSystem, IntegratorOptions, SimOptions,
};
use crate::methods::chebyshev::Chebyshev;
use crate::methods::lm::PlanError;
use crate::methods::lqr::{HybridLqrProblem, LqrError, PeriodicRiccati, design_riccati};
use crate::methods::poincare::{ReturnOptions, Section, multipliers, return_jacobian};
use crate::methods::transverse::{TransverseCoordinates, a_b, hyper_dual_jacobians, jump};

/// State components.
const S: usize = 2 * LINKS;
/// Transverse coordinates.
pub const K: usize = 2 * LINKS - 1;

/// Samples of A(τ), B(τ) on the arc (odd, for the Riccati sweep's RK4).
pub const LQR_SAMPLES: usize = 801;
/// Degree + 1 of the gains' series K(θ).
pub const GAIN_NODES: usize = 48;
/// How far the reference θ̇*²(θ) reaches beyond the step on each side, rad.
pub const REFERENCE_MARGIN_RAD: f64 = 0.15;

/// Why a design failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StabilizeError {
    /// The cycle or its reference could not be built.
    #[error(transparent)]
    Plan(#[from] PlanError),
    /// The Riccati iteration failed.
    #[error(transparent)]
    Lqr(#[from] LqrError),
    /// Integrating the cycle or a return failed.
    #[error("{0}")]
    Sim(String),
}

/// The planned cycle's transverse coordinates on the PFL field.
#[derive(Clone, Debug)]
pub struct Transverse {
    sys: LinkageSystem<LINKS>,
    b: [[f64; INPUTS]; LINKS],
    /// The constraint.
    pub constraint: Constraint,
    /// θ̇*²(θ).
    pub speed_sq: Chebyshev,
}

impl Transverse {
    /// The coordinates of `gait` on `sys`.
    pub fn new(sys: &LinkageSystem<LINKS>, gait: &PlannedGait) -> Result<Self, PlanError> {
        let reduced = Reduced::new(sys)?;
        let [a, b, x, _] = gait.boundary;
        let (lo, hi) = (
            a.min(b) - REFERENCE_MARGIN_RAD,
            a.max(b) + REFERENCE_MARGIN_RAD,
        );
        let speed_sq = reference_speed(&reduced, &gait.constraint, (a, x * x), (lo, hi))?;
        Ok(Self {
            sys: sys.clone(),
            b: input_matrix(sys)?.0,
            constraint: gait.constraint.clone(),
            speed_sq,
        })
    }

    /// The walker.
    pub fn system(&self) -> &LinkageSystem<LINKS> {
        &self.sys
    }

    /// x⊥ = h(x) in any scalar.
    #[inline]
    pub fn h<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; S]) -> [T; K] {
        let th = x[0];
        let (phi, dphi, _) = self.constraint.eval(th);
        let mut out = [T::from(0.0); K];
        out[0] = x[1] * x[1] - self.speed_sq.eval_generic(th);
        for i in 0..INPUTS {
            let l = i + 1;
            out[1 + i] = x[2 * l] - phi[l];
            out[1 + INPUTS + i] = x[2 * l + 1] - dphi[l] * x[1];
        }
        out
    }

    /// The field under the PFL torques for v, in any scalar, with the torques.
    #[inline]
    pub fn field_v<T: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &[T; S],
        v: [T; INPUTS],
        max_torque_nm: f64,
    ) -> ([T; S], [T; INPUTS]) {
        let u = limit(
            output_torques(&self.sys, &self.b, &self.constraint, x, v),
            max_torque_nm,
        );
        let tau = self.sys.generalized_forces(&u);
        let q: [T; LINKS] = core::array::from_fn(|k| x[2 * k]);
        let dq: [T; LINKS] = core::array::from_fn(|k| x[2 * k + 1]);
        let acc = self
            .sys
            .model()
            .accelerations(&q, &dq, &tau)
            .unwrap_or([T::from(f64::NAN); LINKS]);
        let mut out = [T::from(0.0); S];
        for k in 0..LINKS {
            out[2 * k] = dq[k];
            out[2 * k + 1] = acc[k];
        }
        (out, u)
    }
}

/// Each torque limited to ±`max` (the derivative is zero where it saturates).
#[inline]
fn limit<T: DualNum<Primitive = f64> + Copy>(u: [T; INPUTS], max: f64) -> [T; INPUTS] {
    u.map(|v| {
        if v.re() > max {
            T::from(max)
        } else if v.re() < -max {
            T::from(-max)
        } else {
            v
        }
    })
}

impl TransverseCoordinates<S, K, INPUTS> for Transverse {
    fn field(&self, x: &SVector<f64, S>) -> SVector<f64, S> {
        let xs: [f64; S] = core::array::from_fn(|k| x[k]);
        SVector::from(self.field_v(&xs, [0.0; INPUTS], f64::INFINITY).0)
    }

    fn field_jacobians(
        &self,
        x: &SVector<f64, S>,
    ) -> (SMatrix<f64, S, S>, SMatrix<f64, S, INPUTS>) {
        let mut z = SVector::<f64, { S + INPUTS }>::zeros();
        z.fixed_rows_mut::<S>(0).copy_from(x);
        let j = jacobian(
            |w: &[Dual64; S + INPUTS]| {
                let xs: [Dual64; S] = core::array::from_fn(|k| w[k]);
                let v: [Dual64; INPUTS] = core::array::from_fn(|k| w[S + k]);
                self.field_v(&xs, v, f64::INFINITY).0
            },
            &z,
        );
        (
            j.fixed_columns::<S>(0).into_owned(),
            j.fixed_columns::<INPUTS>(S).into_owned(),
        )
    }

    fn jacobians(
        &self,
        x: &SVector<f64, S>,
        f: &SVector<f64, S>,
    ) -> (SMatrix<f64, K, S>, SMatrix<f64, K, S>) {
        hyper_dual_jacobians(|z: &[HyperDual64; S]| self.h(z), x, f)
    }
}

/// The hybrid transverse linearization of the planned cycle.
#[derive(Clone, Debug)]
pub struct Linearization {
    /// τ samples on [0, Te], s.
    pub tau_s: Vec<f64>,
    /// The cycle at the samples.
    pub states: Vec<State>,
    /// A(τ).
    pub a: Vec<SMatrix<f64, K, K>>,
    /// B(τ) (inputs v = ÿ).
    pub b: Vec<SMatrix<f64, K, INPUTS>>,
    /// L: x⊥(Te−) ↦ x⊥(0+).
    pub jump: SMatrix<f64, K, K>,
    /// Te, s (the strike located on the PFL walker).
    pub period_s: f64,
    /// Φ⊥(Te) from d/dτ Z = A Z.
    pub arc_transition: SMatrix<f64, K, K>,
    /// Largest |x⊥| along the integrated cycle (0 up to the planning residual).
    pub max_transverse_on_cycle: f64,
}

/// Integrates the PFL cycle from x*(0+) jointly with Z(τ) = Φ⊥(τ) and samples A, B.
pub fn linearize(tr: &Transverse, gait: &PlannedGait) -> Result<Linearization, StabilizeError> {
    let start = gait.start();
    // Te from the walker itself (event location on the PFL field).
    let open = Stabilizer::open_loop(tr);
    let cl = ClosedLoop {
        plant: &tr.sys,
        feedback: &open,
    };
    let mut sim = HybridSim::new(&cl, 0.0, start, SimOptions::with_tol(1e-12))
        .map_err(|e| StabilizeError::Sim(e.to_string()))?;
    let ev = match sim.advance(10.0 * gait.period_s) {
        Ok(Some(ev)) if ev.guard == FOOT_STRIKE => ev,
        Ok(_) => return Err(StabilizeError::Sim("the PFL cycle never struck".into())),
        Err(e) => return Err(StabilizeError::Sim(e.to_string())),
    };
    let te = ev.t_s;
    let pre = ev.pre;
    const W: usize = S + K * K;
    type Aug = SVector<f64, W>;
    let mut rhs = |_t: f64, s: &Aug| -> Aug {
        let x = s.fixed_rows::<S>(0).into_owned();
        let f = tr.field(&x);
        let (a, _) = a_b(tr, &x);
        let z = SMatrix::<f64, K, K>::from_column_slice(&s.as_slice()[S..]);
        let dz = a * z;
        let mut out = Aug::zeros();
        out.fixed_rows_mut::<S>(0).copy_from(&f);
        out.as_mut_slice()[S..].copy_from_slice(dz.as_slice());
        out
    };
    let mut s0 = Aug::zeros();
    s0.fixed_rows_mut::<S>(0).copy_from(&start);
    s0.as_mut_slice()[S..].copy_from_slice(SMatrix::<f64, K, K>::identity().as_slice());
    let opts = IntegratorOptions {
        rtol: 1e-11,
        atol: 1e-11,
        ..Default::default()
    };
    let err = |e: crate::dynamics::StepError| StabilizeError::Sim(e.to_string());
    let mut ode = Dop853::new(&mut rhs, 0.0, s0, opts).map_err(err)?;
    let n = LQR_SAMPLES;
    let (mut tau_s, mut states, mut a, mut b) = (
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
        Vec::with_capacity(n),
    );
    let mut max_t: f64 = 0.0;
    // Within round-off of a target the dense output is used (a last step of a few ulps would
    // be refused as a collapsed step size).
    let slack = 1e-12 * te.max(1.0);
    for k in 0..n {
        let t = te * k as f64 / (n - 1) as f64;
        while ode.t() < t - slack {
            ode.step(&mut rhs, te).map_err(err)?;
        }
        let s = if k == 0 { s0 } else { ode.dense(&mut rhs, t) };
        let x: State = s.fixed_rows::<S>(0).into_owned();
        let (ak, bk) = a_b(tr, &x);
        let xs: [f64; S] = core::array::from_fn(|i| x[i]);
        max_t = tr.h(&xs).iter().fold(max_t, |m, v| m.max(v.abs()));
        tau_s.push(t);
        states.push(x);
        a.push(ak);
        b.push(bk);
    }
    let end = ode.dense(&mut rhs, te);
    let arc_transition = SMatrix::<f64, K, K>::from_column_slice(&end.as_slice()[S..]);
    let post = ev.post;
    let normal = tr.sys.guard_gradient(FOOT_STRIKE, &pre);
    let dd = tr.sys.reset_jacobian(FOOT_STRIKE, &pre);
    let jump = jump(tr, &pre, &post, &dd, &normal);
    Ok(Linearization {
        tau_s,
        states,
        a,
        b,
        jump,
        period_s: te,
        arc_transition,
        max_transverse_on_cycle: max_t,
    })
}

/// The designed controller.
#[derive(Clone, Debug)]
pub struct Design {
    /// The planned cycle.
    pub gait: PlannedGait,
    /// Its transverse coordinates.
    pub transverse: Transverse,
    /// The linearization.
    pub linearization: Linearization,
    /// The Riccati solution (K(τ) on the grid; open- and closed-loop monodromies).
    pub riccati: PeriodicRiccati<K, INPUTS>,
    /// K(θ), entry (i, j) at `gains[i * K + j]`.
    pub gains: Vec<Chebyshev>,
    /// The weights.
    pub weights: LqrSpec,
}

/// Solves the hybrid Riccati equation on the planned cycle's linearization and expands the
/// gains in θ.
pub fn design(
    sys: &LinkageSystem<LINKS>,
    gait: &PlannedGait,
    weights: &LqrSpec,
) -> Result<Design, StabilizeError> {
    let transverse = Transverse::new(sys, gait)?;
    let lin = linearize(&transverse, gait)?;
    design_on(transverse, lin, gait, weights, None)
}

/// The hybrid LQR problem of a linearization with these weights.
pub fn lqr_problem(lin: &Linearization, weights: &LqrSpec) -> HybridLqrProblem<K, INPUTS> {
    let diag =
        |v: &[f64]| SMatrix::<f64, K, K>::from_diagonal(&SVector::from_iterator(v.iter().copied()));
    HybridLqrProblem::<K, INPUTS> {
        tau_s: lin.tau_s.clone(),
        a: lin.a.clone(),
        b: lin.b.clone(),
        jump: lin.jump,
        q: diag(&weights.q),
        r: SMatrix::<f64, INPUTS, INPUTS>::from_diagonal(&SVector::from_iterator(
            weights.r.iter().copied(),
        )),
        q_jump: diag(&weights.q_jump),
    }
}

/// [`design`] on a linearization already computed; a retune (new weights on it) gives the
/// `previous` design's Riccati solution, whose P(T) starts the sweeps ([`design_riccati`]).
pub fn design_on(
    transverse: Transverse,
    lin: Linearization,
    gait: &PlannedGait,
    weights: &LqrSpec,
    previous: Option<&PeriodicRiccati<K, INPUTS>>,
) -> Result<Design, StabilizeError> {
    let prob = lqr_problem(&lin, weights);
    let riccati = design_riccati(&prob, previous)?;
    // θ decreases along the step: gains as functions of θ by interpolation on the samples.
    let th: Vec<f64> = lin.states.iter().map(|x| x[0]).collect();
    if th.windows(2).any(|w| w[1] >= w[0]) {
        return Err(StabilizeError::Sim(
            "θ = q_0 is not strictly decreasing along the cycle: it cannot fix the phase".into(),
        ));
    }
    let (lo, hi) = (th[th.len() - 1], th[0]);
    // Cubic Lagrange interpolation on the four samples around θ (the sampled K is smooth;
    // linear interpolation's O(Δθ²) error showed in the closed-loop multipliers at 1e-5).
    let sampled = |i: usize, j: usize, theta: f64| -> f64 {
        let last = th.len() - 1;
        let idx = th.partition_point(|t| *t > theta).clamp(2, last - 1);
        let nodes = [idx - 2, idx - 1, idx, idx + 1];
        let mut sum = 0.0;
        for &m in &nodes {
            let mut w = 1.0;
            for &n in &nodes {
                if n != m {
                    w *= (theta - th[n]) / (th[m] - th[n]);
                }
            }
            sum += w * riccati.k[m][(i, j)];
        }
        sum
    };
    let mut gains = Vec::with_capacity(INPUTS * K);
    for i in 0..INPUTS {
        for j in 0..K {
            gains.push(Chebyshev::fit(lo, hi, GAIN_NODES, |t| sampled(i, j, t)));
        }
    }
    Ok(Design {
        gait: gait.clone(),
        transverse,
        linearization: lin,
        riccati,
        gains,
        weights: weights.clone(),
    })
}

/// The feedback on the nonlinear walker: v = 0 (open loop) or v = −K(θ) x⊥.
pub struct Stabilizer<'a> {
    tr: &'a Transverse,
    gains: Option<&'a [Chebyshev]>,
    max_torque_nm: f64,
}

impl<'a> Stabilizer<'a> {
    /// v = 0: the constraint's computed torque only (no limit).
    pub fn open_loop(tr: &'a Transverse) -> Self {
        Self {
            tr,
            gains: None,
            max_torque_nm: f64::INFINITY,
        }
    }

    /// The same torques limited to ±`max_torque_nm` (the motors' limit: a walker drifting
    /// off the cycle under v = 0 then falls instead of being held by unbounded torques).
    pub fn limited(mut self, max_torque_nm: f64) -> Self {
        self.max_torque_nm = max_torque_nm;
        self
    }

    /// The transverse LQR of `design`, torques limited as the file says.
    pub fn lqr(design: &'a Design) -> Self {
        Self {
            tr: &design.transverse,
            gains: Some(&design.gains),
            max_torque_nm: design.weights.max_torque_nm,
        }
    }

    /// The torques at x in any scalar.
    pub fn torques<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; S]) -> [T; INPUTS] {
        let v: [T; INPUTS] = match self.gains {
            None => [T::from(0.0); INPUTS],
            Some(g) => {
                let xt = self.tr.h(x);
                core::array::from_fn(|i| {
                    let mut s = T::from(0.0);
                    for j in 0..K {
                        s -= g[i * K + j].eval_generic(x[0]) * xt[j];
                    }
                    s
                })
            }
        };
        limit(
            output_torques(&self.tr.sys, &self.tr.b, &self.tr.constraint, x, v),
            self.max_torque_nm,
        )
    }
}

impl Feedback<S, INPUTS> for Stabilizer<'_> {
    fn input(&self, _t_s: f64, x: &State) -> SVector<f64, INPUTS> {
        let xs: [f64; S] = core::array::from_fn(|k| x[k]);
        SVector::from(self.torques(&xs))
    }
    fn input_jacobian(&self, _t_s: f64, x: &State) -> SMatrix<f64, INPUTS, S> {
        jacobian(|v| self.torques(v), x)
    }
}

/// Multipliers of one controller by its two routes.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct MultiplierRoutes {
    /// Eigenvalues of the transverse monodromy, [re, im], by decreasing modulus.
    pub transverse: Vec<[f64; 2]>,
    /// Eigenvalues of the nonlinear walker's return map on the post-strike section
    /// (variational equations + saltation), [re, im].
    pub return_map: Vec<[f64; 2]>,
    /// Largest distance between the two spectra.
    pub distance: f64,
}

/// The post-strike section through the planned x*(0+) and its coordinates there.
pub fn section(
    sys: &LinkageSystem<LINKS>,
    gait: &PlannedGait,
) -> Result<(PostStrike<LINKS>, SVector<f64, K>), StabilizeError> {
    let x = gait.start();
    let sec = PostStrike::new(sys, &[x[0], x[2], x[4]])
        .map_err(|e| StabilizeError::Sim(e.to_string()))?;
    let z = sec.coords(&x);
    Ok((sec, z))
}

/// The return-map Jacobian of the walker under `feedback` at the planned x*(0+).
pub fn return_jacobian_at(
    sys: &LinkageSystem<LINKS>,
    gait: &PlannedGait,
    feedback: &Stabilizer<'_>,
) -> Result<SMatrix<f64, K, K>, StabilizeError> {
    let (sec, z) = section(sys, gait)?;
    let cl = ClosedLoop {
        plant: sys,
        feedback,
    };
    let opts = ReturnOptions {
        sim: SimOptions::with_tol(1e-12),
        max_time_s: 10.0 * gait.period_s,
    };
    return_jacobian(&cl, &sec, &z, &opts)
        .map(|(_, j)| j)
        .map_err(|e| StabilizeError::Sim(e.to_string()))
}

fn pairs(v: &[Complex<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|c| [c.re, c.im]).collect()
}

/// Open- and closed-loop multipliers of a design by both routes.
pub fn multiplier_routes(
    design: &Design,
) -> Result<(MultiplierRoutes, MultiplierRoutes), StabilizeError> {
    let sys = design.transverse.system();
    let open_fb = Stabilizer::open_loop(&design.transverse);
    let lqr_fb = Stabilizer::lqr(design);
    let jo = return_jacobian_at(sys, &design.gait, &open_fb)?;
    let jc = return_jacobian_at(sys, &design.gait, &lqr_fb)?;
    let route = |t: &[Complex<f64>], j: &SMatrix<f64, K, K>| {
        let r = multipliers(j);
        MultiplierRoutes {
            transverse: pairs(t),
            return_map: pairs(&r),
            distance: crate::methods::poincare::spectrum_distance(t, &r),
        }
    };
    Ok((
        route(&design.riccati.open_loop_multipliers, &jo),
        route(&design.riccati.closed_loop_multipliers, &jc),
    ))
}

/// A push: the velocity change δq̇ = M⁻¹ Jᵀ P of an impulse P (N·s, [x, y]) applied at the
/// point of `chain` (the hip: `model().base_chain(1)`), at the state `x`.
pub fn push(
    sys: &LinkageSystem<LINKS>,
    x: &State,
    chain: &[super::model::Term],
    impulse_ns: [f64; 2],
) -> Option<State> {
    let q: [f64; LINKS] = core::array::from_fn(|k| x[2 * k]);
    let mass = sys.model().dynamics(&q, &[0.0; LINKS]).mass;
    let jac = super::model::chain_jacobian(chain, &q);
    let forces: [f64; LINKS] =
        core::array::from_fn(|k| jac[k][0] * impulse_ns[0] + jac[k][1] * impulse_ns[1]);
    let dq = super::model::solve(mass, forces)?;
    let mut out = *x;
    for k in 0..LINKS {
        out[2 * k + 1] += dq[k];
    }
    Some(out)
}

/// Why a controlled walk failed, when the walker is far off the planned step: " — the stance
/// leg's angle is … outside the planned step …" (else empty).
pub fn lost_words(gait: &PlannedGait, x: &State) -> String {
    let [a, b, _, _] = gait.boundary;
    let (lo, hi) = (a.min(b), a.max(b));
    let margin = 0.5 * (hi - lo);
    if x[0] < lo - margin || x[0] > hi + margin {
        format!(
            " — the walker fell: the stance leg's angle q0 = {:.3} rad is far outside the planned step [{lo:.3}, {hi:.3}] rad, where the constraint's torques no longer hold it",
            x[0]
        )
    } else {
        String::new()
    }
}

/// One step of a controlled walk.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct WalkStep {
    /// Time of the strike that ends it, s.
    pub t_s: f64,
    /// |z − z*| on the post-strike section after it.
    pub distance: f64,
    /// Largest |u_j| over the step (at its start and the integrator's steps), N·m.
    pub max_torque_nm: [f64; INPUTS],
}

/// Walks `steps` strikes from `x0` under `feedback` (a fall or a failed step is an error
/// naming the step).
pub fn walk<F: Feedback<S, INPUTS>>(
    sys: &LinkageSystem<LINKS>,
    gait: &PlannedGait,
    feedback: &F,
    x0: &State,
    steps: usize,
) -> Result<Vec<WalkStep>, StabilizeError> {
    let (sec, z_star) = section(sys, gait)?;
    let cl = ClosedLoop {
        plant: sys,
        feedback,
    };
    let mut sim = HybridSim::new(&cl, 0.0, *x0, SimOptions::with_tol(1e-10))
        .map_err(|e| StabilizeError::Sim(e.to_string()))?;
    let mut out = Vec::with_capacity(steps);
    let u0 = feedback.input(0.0, x0);
    let mut max_u: [f64; INPUTS] = core::array::from_fn(|j| u0[j].abs());
    let limit_s = 10.0 * gait.period_s * (steps as f64 + 1.0);
    while out.len() < steps {
        let k = out.len() + 1;
        match sim.step(limit_s) {
            Ok(crate::dynamics::StepOutcome::InternalStep) => {
                let u = feedback.input(0.0, sim.state());
                for (m, v) in max_u.iter_mut().zip(u.iter()) {
                    *m = m.max(v.abs());
                }
            }
            Ok(crate::dynamics::StepOutcome::Event(ev)) => {
                if ev.guard != FOOT_STRIKE {
                    return Err(StabilizeError::Sim(format!(
                        "step {k}: {} at {:.4} s",
                        cl.guards()[ev.guard].name,
                        ev.t_s
                    )));
                }
                out.push(WalkStep {
                    t_s: ev.t_s,
                    distance: (sec.coords(&ev.post) - z_star).norm(),
                    max_torque_nm: max_u,
                });
                // The next step starts at x(0+) (where the planned torques peak).
                let u = feedback.input(0.0, &ev.post);
                max_u = core::array::from_fn(|j| u[j].abs());
            }
            Ok(crate::dynamics::StepOutcome::EndTime) => {
                return Err(StabilizeError::Sim(format!(
                    "step {k}: no strike by {limit_s:.1} s"
                )));
            }
            Err(e) => {
                return Err(StabilizeError::Sim(format!(
                    "step {k}: {e}{}",
                    lost_words(gait, sim.state())
                )));
            }
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::linkage::gait::scenario_system;
    use crate::systems::linkage::vhc::plan;

    #[test]
    fn the_torso_biped_lqr_design_and_its_multipliers_by_two_routes() {
        let sc = crate::systems::linkage::vhc::tests::torso();
        let sys = scenario_system::<3>(&sc).unwrap();
        let t0 = std::time::Instant::now();
        let gait = plan(&sys, sc.plan.as_ref().unwrap()).unwrap();
        let t1 = std::time::Instant::now();
        let d = design(&sys, &gait, sc.lqr.as_ref().unwrap()).unwrap();
        let t2 = std::time::Instant::now();
        eprintln!(
            "plan {:.1} ms, design {:.1} ms; Te {} vs {}; max |x⊥| {:.2e}",
            (t1 - t0).as_secs_f64() * 1e3,
            (t2 - t1).as_secs_f64() * 1e3,
            d.linearization.period_s,
            gait.period_s,
            d.linearization.max_transverse_on_cycle
        );
        let (open, closed) = multiplier_routes(&d).unwrap();
        eprintln!(
            "open {:?}\n     {:?}\nclosed {:?}\n     {:?}\nzero dynamics {}",
            open.transverse,
            open.return_map,
            closed.transverse,
            closed.return_map,
            gait.zero_dynamics_multiplier
        );
        // Structure of the PFL linearization: ẏ rows integrate, ÿ = v.
        let (a0, b0) = (&d.linearization.a[0], &d.linearization.b[0]);
        for i in 0..INPUTS {
            for j in 0..K {
                let want = if j == 1 + INPUTS + i { 1.0 } else { 0.0 };
                assert!((a0[(1 + i, j)] - want).abs() < 1e-9, "A = {a0}");
                assert!(a0[(1 + INPUTS + i, j)].abs() < 1e-9, "A = {a0}");
            }
            for j in 0..INPUTS {
                let want = if i == j { 1.0 } else { 0.0 };
                assert!((b0[(1 + INPUTS + i, j)] - want).abs() < 1e-9, "B = {b0}");
            }
        }
        // Open loop: the two routes, and the zero dynamics' multiplier among them.
        assert!(open.distance < 1e-8, "{open:?}");
        assert!(
            open.transverse
                .iter()
                .any(|c| (c[0] - gait.zero_dynamics_multiplier).abs() < 1e-8 && c[1].abs() < 1e-12),
            "{open:?}"
        );
        assert!(open.transverse[0][0].hypot(open.transverse[0][1]) > 1.0);
        // Closed loop: stable, the routes agree.
        let rho = closed.transverse[0][0].hypot(closed.transverse[0][1]);
        assert!(rho < 0.7, "ρ = {rho}");
        assert!(closed.distance < 1e-5, "{closed:?}");
    }
}
