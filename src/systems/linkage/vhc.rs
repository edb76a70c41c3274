//! Planned cycles of an actuated linkage with one degree of underactuation (issue 15's torso
//! biped: three links, two motors): a virtual holonomic constraint q_k = φ_k(θ, P) of every
//! link but the root on the root's angle θ = q_0, each φ_k a Bézier polynomial, and the
//! lecture's planning equations solved for P and the boundary values.
//!
//! **Reduced dynamics.** On the constraint q = Φ(θ) = (θ, φ_1(θ), φ_2(θ)), q̇ = Φ′θ̇,
//! M(q) q̈ + h(q, q̇) + G(q) = B u projected on the annihilator B⊥ (B⊥ B = 0) is free of the
//! inputs: α θ̈ + β θ̇² + γ = 0 with α = B⊥ M Φ′, β = B⊥ (M Φ″ + h(Φ, Φ′)), γ = B⊥ G(Φ) (h is
//! quadratic in the rates: h(Φ, Φ′θ̇) = θ̇² h(Φ, Φ′)). With Y = θ̇² it is the linear equation
//! dY/dθ = −2 (β Y + γ)/α, so Y(θ−) = ψ Y(θ+) + c is affine in Y(θ+) with
//! ψ = exp(−2∫β/α). The torques that keep the constraint are the least-squares (exact: B has
//! full rank and the B⊥ row holds) solution of B u = M (Φ′θ̈ + Φ″θ̇²) + h + G.
//!
//! **Planning equations** (unknowns: the coefficients of every φ_k, and (a, b, x, y) =
//! (θ+, θ−, θ̇+, θ̇−)): the arc ends with the swing foot on the ground, x(θ−) on Γ−; the
//! impact maps it onto the start, positions (N) and velocities (N); the reduced dynamics
//! connects (a, x²) to (b, y²); and two design requirements: θ+ = the step angle and
//! |θ̇| = the required speed at mid-step (θ = (a + b)/2). That is 2N + 4 equations in
//! (N − 1)(d + 1) + 4 unknowns; the minimum-norm Gauss–Newton of [`crate::methods::lm`] takes
//! the solution closest to the file's rough guess. Impact invariance of the constraint
//! (the post-impact velocity on Z) is one of the equations, so the constraint's zero dynamics
//! is a hybrid zero dynamics (Westervelt, Grizzle & Koditschek) and its one multiplier is
//! δ² ψ with δ = θ̇+/θ̇− ([`PlannedGait::zero_dynamics_multiplier`]).
//!
//! **Second route.** The planned start is simulated under the computed torque that enforces
//! the constraint (ÿ = −k_p y − k_d ẏ, [`ConstraintTorque`]) through the derived model and the
//! linkage's own impact map: after one step it must be back at the start.

use nalgebra::{SVector, Vector1};
use num_dual::DualNum;

use super::hybrid::{FOOT_STRIKE, LinkageSystem};
use super::model::solve;
use super::scenario::PlanSpec;
use crate::dynamics::{
    ClosedLoop, Dop853, Feedback, HybridSim, HybridSystem, IntegratorOptions, SimOptions,
};
use crate::methods::chebyshev::Chebyshev;
use crate::methods::lm::{PlanError, SolveOptions, solve_min_norm};

/// Links of a planned linkage (the torso biped's three; the state has 2 × LINKS components).
pub const LINKS: usize = 3;
/// Inputs (one degree of underactuation).
pub const INPUTS: usize = LINKS - 1;
/// Lowest Bézier degree the planner takes.
pub const MIN_DEGREE: usize = 3;
/// Highest.
pub const MAX_DEGREE: usize = 12;
/// RK4 steps of the reduced dynamics per arc in the planning equations.
pub const PLAN_STEPS: usize = 400;
/// Chebyshev nodes of the reference θ̇*²(θ).
pub const REFERENCE_NODES: usize = 48;

/// The state of a planned linkage: (q_0, q̇_0, q_1, q̇_1, q_2, q̇_2).
pub type State = SVector<f64, { 2 * LINKS }>;

/// A Bézier polynomial φ(θ) with s = (θ − from)/(to − from) ∈ [0, 1] on the step.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Bezier {
    /// θ at s = 0, rad.
    pub from_rad: f64,
    /// θ at s = 1, rad.
    pub to_rad: f64,
    /// The control values (φ(from) = first, φ(to) = last), rad.
    pub coeffs: Vec<f64>,
    #[serde(skip)]
    d1: Vec<f64>,
    #[serde(skip)]
    d2: Vec<f64>,
}

impl Bezier {
    /// The polynomial with control values `coeffs` (at most [`MAX_DEGREE`] + 1) on
    /// [from, to].
    pub fn new(from_rad: f64, to_rad: f64, coeffs: &[f64]) -> Self {
        let n = coeffs.len().min(MAX_DEGREE + 1);
        let c = &coeffs[..n];
        let deg = n.saturating_sub(1) as f64;
        let scale = 1.0 / (to_rad - from_rad);
        let d1: Vec<f64> = c.windows(2).map(|w| deg * (w[1] - w[0]) * scale).collect();
        let deg1 = (n.saturating_sub(2)) as f64;
        let d2: Vec<f64> = d1
            .windows(2)
            .map(|w| deg1 * (w[1] - w[0]) * scale)
            .collect();
        Self {
            from_rad,
            to_rad,
            coeffs: c.to_vec(),
            d1,
            d2,
        }
    }

    /// φ, φ′ and φ″ at θ (any scalar: the feedback's derivatives are exact).
    #[inline]
    pub fn eval<T: DualNum<Primitive = f64> + Copy>(&self, theta: T) -> [T; 3] {
        let s = (theta - self.from_rad) / (self.to_rad - self.from_rad);
        [
            casteljau(&self.coeffs, s),
            casteljau(&self.d1, s),
            casteljau(&self.d2, s),
        ]
    }
}

/// De Casteljau's evaluation of a Bézier polynomial with control values `c` at `s`.
#[inline]
fn casteljau<T: DualNum<Primitive = f64> + Copy>(c: &[f64], s: T) -> T {
    let n = c.len();
    if n == 0 {
        return T::from(0.0);
    }
    let mut w = [T::from(0.0); MAX_DEGREE + 1];
    for (wi, ci) in w.iter_mut().zip(c) {
        *wi = T::from(*ci);
    }
    let one_minus = -s + 1.0;
    for level in 1..n {
        for i in 0..n - level {
            w[i] = w[i] * one_minus + w[i + 1] * s;
        }
    }
    w[0]
}

/// The constraint q_k = φ_k(θ) of links 1.. on θ = q_0.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Constraint {
    /// φ_k for links 1, 2.
    pub phi: [Bezier; INPUTS],
}

impl Constraint {
    /// Φ(θ), Φ′(θ), Φ″(θ).
    #[inline]
    pub fn eval<T: DualNum<Primitive = f64> + Copy>(
        &self,
        theta: T,
    ) -> ([T; LINKS], [T; LINKS], [T; LINKS]) {
        let zero = T::from(0.0);
        let mut q = [theta, zero, zero];
        let mut d = [T::from(1.0), zero, zero];
        let mut dd = [zero; LINKS];
        for (k, p) in self.phi.iter().enumerate() {
            let [f, df, ddf] = p.eval(theta);
            q[k + 1] = f;
            d[k + 1] = df;
            dd[k + 1] = ddf;
        }
        (q, d, dd)
    }

    /// The state on the constraint at (θ, θ̇).
    pub fn state(&self, theta: f64, theta_dot: f64) -> State {
        let (q, d, _) = self.eval(theta);
        let mut x = State::zeros();
        for k in 0..LINKS {
            x[2 * k] = q[k];
            x[2 * k + 1] = d[k] * theta_dot;
        }
        x
    }
}

/// The input matrix B (N × (N − 1), column j = the generalized forces of u = e_j) and its
/// annihilator B⊥ (B⊥ B = 0, unit length, sign making its first nonzero entry positive).
pub fn input_matrix(
    sys: &LinkageSystem<LINKS>,
) -> Result<([[f64; INPUTS]; LINKS], [f64; LINKS]), PlanError> {
    if sys.input_count() != INPUTS {
        return Err(PlanError::Invalid(format!(
            "a planned cycle needs {INPUTS} motors on {LINKS} links (one degree of underactuation); the linkage has {}",
            sys.input_count()
        )));
    }
    let mut b = [[0.0; INPUTS]; LINKS];
    for j in 0..INPUTS {
        let mut e = [0.0; INPUTS];
        e[j] = 1.0;
        let col = sys.generalized_forces(&e);
        for k in 0..LINKS {
            b[k][j] = col[k];
        }
    }
    // Three links: B⊥ ∝ b_1 × b_2.
    let (c0, c1) = ([b[0][0], b[1][0], b[2][0]], [b[0][1], b[1][1], b[2][1]]);
    let mut n = [
        c0[1] * c1[2] - c0[2] * c1[1],
        c0[2] * c1[0] - c0[0] * c1[2],
        c0[0] * c1[1] - c0[1] * c1[0],
    ];
    let norm = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm.is_nan() || norm <= 1e-12 {
        return Err(PlanError::Invalid(
            "the motors' torques are not independent (B has rank < 2)".into(),
        ));
    }
    let sign = n
        .iter()
        .find(|v| v.abs() > 1e-12)
        .map_or(1.0, |v| v.signum());
    for v in &mut n {
        *v *= sign / norm;
    }
    Ok((b, n))
}

/// The reduced dynamics of a constraint on a linkage.
#[derive(Clone, Debug)]
pub struct Reduced<'a> {
    sys: &'a LinkageSystem<LINKS>,
    b: [[f64; INPUTS]; LINKS],
    annihilator: [f64; LINKS],
}

/// α, β, γ at one θ and what the torques need.
#[derive(Clone, Copy, Debug)]
pub struct ReducedTerms {
    /// α = B⊥ M Φ′.
    pub alpha: f64,
    /// β = B⊥ (M Φ″ + h(Φ, Φ′)).
    pub beta: f64,
    /// γ = B⊥ G(Φ).
    pub gamma: f64,
    m_d: [f64; LINKS],
    m_dd_h: [f64; LINKS],
    g: [f64; LINKS],
}

impl<'a> Reduced<'a> {
    /// The reduced dynamics of `sys` (which must have [`INPUTS`] motors).
    pub fn new(sys: &'a LinkageSystem<LINKS>) -> Result<Self, PlanError> {
        let (b, annihilator) = input_matrix(sys)?;
        Ok(Self {
            sys,
            b,
            annihilator,
        })
    }

    /// B⊥.
    pub fn annihilator(&self) -> [f64; LINKS] {
        self.annihilator
    }

    /// α, β, γ at θ on `vhc`.
    pub fn terms(&self, vhc: &Constraint, theta: f64) -> ReducedTerms {
        let (q, d, dd) = vhc.eval(theta);
        let dy = self.sys.model().dynamics(&q, &d);
        let mut m_d = [0.0; LINKS];
        let mut m_dd_h = [0.0; LINKS];
        for r in 0..LINKS {
            for c in 0..LINKS {
                m_d[r] += dy.mass[r][c] * d[c];
                m_dd_h[r] += dy.mass[r][c] * dd[c];
            }
            m_dd_h[r] += dy.bias[r];
        }
        let dot =
            |v: &[f64; LINKS]| -> f64 { v.iter().zip(&self.annihilator).map(|(a, b)| a * b).sum() };
        ReducedTerms {
            alpha: dot(&m_d),
            beta: dot(&m_dd_h),
            gamma: dot(&dy.gravity),
            m_d,
            m_dd_h,
            g: dy.gravity,
        }
    }

    /// dY/dθ = −2 (β Y + γ)/α.
    #[inline]
    pub fn slope(&self, vhc: &Constraint, theta: f64, y: f64) -> f64 {
        let t = self.terms(vhc, theta);
        -2.0 * (t.beta * y + t.gamma) / t.alpha
    }

    /// The torques u that keep the constraint at θ with θ̇² = `y` and θ̈ = `theta_ddot`: the
    /// least-squares solution of B u = M Φ′θ̈ + (M Φ″ + h) θ̇² + G.
    #[allow(clippy::needless_range_loop)] // the normal equations' index arithmetic
    pub fn torques(&self, terms: &ReducedTerms, y: f64, theta_ddot: f64) -> [f64; INPUTS] {
        let rhs: [f64; LINKS] =
            core::array::from_fn(|r| terms.m_d[r] * theta_ddot + terms.m_dd_h[r] * y + terms.g[r]);
        // Normal equations BᵀB u = Bᵀ rhs (2 × 2).
        let mut btb = [[0.0; INPUTS]; INPUTS];
        let mut btr = [0.0; INPUTS];
        for i in 0..INPUTS {
            for r in 0..LINKS {
                btr[i] += self.b[r][i] * rhs[r];
                for j in 0..INPUTS {
                    btb[i][j] += self.b[r][i] * self.b[r][j];
                }
            }
        }
        solve(btb, btr).unwrap_or([f64::NAN; INPUTS])
    }

    /// Integrates Y = θ̇² from (a, y_a) to b with RK4 in `steps` steps, calling
    /// `visit(θ, Y, Y′, terms)` at each grid point; returns Y(b) and ψ = ∂Y(b)/∂Y(a).
    pub fn integrate(
        &self,
        vhc: &Constraint,
        (a, y_a): (f64, f64),
        b: f64,
        steps: usize,
        mut visit: impl FnMut(f64, f64, f64, &ReducedTerms),
    ) -> (f64, f64) {
        // (Y, ψ) with ψ′ = −2 β/α ψ.
        let rhs = |th: f64, y: f64, p: f64| -> (f64, f64, ReducedTerms) {
            let t = self.terms(vhc, th);
            (
                -2.0 * (t.beta * y + t.gamma) / t.alpha,
                -2.0 * t.beta / t.alpha * p,
                t,
            )
        };
        let h = (b - a) / steps as f64;
        let (mut th, mut y, mut p) = (a, y_a, 1.0);
        for k in 0..=steps {
            let (k1, l1, terms) = rhs(th, y, p);
            visit(th, y, k1, &terms);
            if k == steps {
                break;
            }
            let (k2, l2, _) = rhs(th + 0.5 * h, y + 0.5 * h * k1, p + 0.5 * h * l1);
            let (k3, l3, _) = rhs(th + 0.5 * h, y + 0.5 * h * k2, p + 0.5 * h * l2);
            let (k4, l4, _) = rhs(th + h, y + h * k3, p + h * l3);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            p += h / 6.0 * (l1 + 2.0 * l2 + 2.0 * l3 + l4);
            th = a + h * (k + 1) as f64;
        }
        (y, p)
    }
}

/// A cycle planned on a constraint.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlannedGait {
    /// The constraint.
    pub constraint: Constraint,
    /// (θ+, θ−, θ̇+, θ̇−), rad and rad/s.
    pub boundary: [f64; 4],
    /// x*(0+): the state just after the strike.
    pub start_state: [f64; 2 * LINKS],
    /// x*(Te−): the state just before it.
    pub pre_impact_state: [f64; 2 * LINKS],
    /// Te = ∫ dθ/θ̇ over the arc, s.
    pub period_s: f64,
    /// Step length (the swing foot ahead of the contact at the strike), m.
    pub step_length_m: f64,
    /// Largest |u_j| along the arc, N·m, per motor.
    pub max_torque_nm: [f64; INPUTS],
    /// Smallest θ̇² along the arc (> 0: the arc is traversed).
    pub min_theta_dot_sq: f64,
    /// The zero dynamics' multiplier δ² ψ (δ = θ̇+/θ̇−, ψ = exp(−2∫β/α)): the planned
    /// cycle's one multiplier on the constraint.
    pub zero_dynamics_multiplier: f64,
    /// max |r| of the planning equations.
    pub residual: f64,
    /// Gauss–Newton iterations.
    pub iterations: usize,
    /// Second route: the walker under the computed torque that enforces the constraint,
    /// simulated from x*(0+) through its own impact: largest |x(after one step) − x*(0+)|.
    pub simulated_return_error: f64,
    /// The simulated step's duration, s.
    pub simulated_period_s: f64,
}

impl PlannedGait {
    /// x*(0+).
    pub fn start(&self) -> State {
        State::from_column_slice(&self.start_state)
    }
}

/// Plans a cycle of `sys` (3 links, 2 motors) from `spec`.
pub fn plan(sys: &LinkageSystem<LINKS>, spec: &PlanSpec) -> Result<PlannedGait, PlanError> {
    let reduced = Reduced::new(sys)?;
    let deg = spec.degree;
    if !(MIN_DEGREE..=MAX_DEGREE).contains(&deg) {
        return Err(PlanError::Invalid(format!(
            "the degree must lie in {MIN_DEGREE}..={MAX_DEGREE}, got {deg}"
        )));
    }
    if spec.guess.len() != INPUTS {
        return Err(PlanError::Invalid(format!(
            "the guess needs {INPUTS} links' angles, got {}",
            spec.guess.len()
        )));
    }
    let step = spec.step_rad;
    let (from, to) = (step, -step);
    let nc = deg + 1;
    // The rough guess: each link on the parabola through its three angles.
    let mut z0 = Vec::with_capacity(INPUTS * nc + 4);
    for g in &spec.guess {
        let [g0, g1, g2] = *g;
        let parabola = move |th: f64| {
            // Lagrange through (step, g0), (0, g1), (−step, g2).
            let l0 = th * (th + step) / (2.0 * step * step);
            let l1 = (step - th) * (th + step) / (step * step);
            let l2 = th * (th - step) / (2.0 * step * step);
            g0 * l0 + g1 * l1 + g2 * l2
        };
        z0.extend(crate::systems::compass::planner::bezier_fit(
            deg,
            (from, to),
            &parabola,
        ));
    }
    let speed = spec.mid_speed_rad_s;
    z0.extend_from_slice(&[step, -step, -speed, -speed]);
    let unpack = |z: &[f64]| -> (Constraint, [f64; 4]) {
        let phi = core::array::from_fn(|k| Bezier::new(from, to, &z[k * nc..(k + 1) * nc]));
        let o = INPUTS * nc;
        (Constraint { phi }, [z[o], z[o + 1], z[o + 2], z[o + 3]])
    };
    let n_res = 2 * LINKS + 4;
    let res = |z: &[f64], r: &mut [f64]| {
        let (vhc, [a, b, x, y]) = unpack(z);
        let pre = vhc.state(b, y);
        r[0] = sys.guard(FOOT_STRIKE, &pre);
        let post = sys.reset(FOOT_STRIKE, &pre);
        let start = vhc.state(a, x);
        for k in 0..2 * LINKS {
            r[1 + k] = post[k] - start[k];
        }
        let mut y_mid = f64::NAN;
        let mut i = 0;
        let (yb, _) = reduced.integrate(&vhc, (a, x * x), b, PLAN_STEPS, |_, yv, _, _| {
            if i == PLAN_STEPS / 2 {
                y_mid = yv;
            }
            i += 1;
        });
        r[2 * LINKS + 1] = y * y - yb;
        r[2 * LINKS + 2] = a - step;
        r[2 * LINKS + 3] = y_mid - speed * speed;
    };
    let opts = SolveOptions {
        tol: 1e-11,
        max_iterations: 80,
        fd_step: 1e-7,
    };
    let sol = solve_min_norm(res, n_res, &z0, &opts)?;
    let (vhc, boundary) = unpack(&sol.z);
    let [a, b, x, y] = boundary;
    if !(x < 0.0 && y < 0.0) {
        return Err(PlanError::Invalid(format!(
            "the planned arc does not walk forward (dθ/dt+ = {x:.4}, dθ/dt− = {y:.4} rad/s: both must be < 0)"
        )));
    }
    // The arc: torques, θ̇², duration, the zero dynamics' ψ.
    let (mut max_u, mut min_y, mut period) = ([0.0f64; INPUTS], f64::INFINITY, 0.0);
    let mut prev: Option<(f64, f64)> = None;
    let (_, psi) = reduced.integrate(&vhc, (a, x * x), b, 4 * PLAN_STEPS, |th, yv, dy, terms| {
        let u = reduced.torques(terms, yv, 0.5 * dy);
        for (m, v) in max_u.iter_mut().zip(u) {
            *m = m.max(v.abs());
        }
        min_y = min_y.min(yv);
        let td = yv.max(0.0).sqrt();
        if let Some((t0, v0)) = prev {
            period += (th - t0).abs() * 0.5 * (1.0 / v0 + 1.0 / td);
        }
        prev = Some((th, td));
    });
    if min_y.is_nan() || min_y <= 0.0 {
        return Err(PlanError::Invalid(format!(
            "the planned arc stops (dθ/dt = 0) before the strike: min (dθ/dt)² = {min_y:.3e} (boundary (θ+, θ−, dθ/dt+, dθ/dt−) = ({a:.4}, {b:.4}, {x:.4}, {y:.4}))"
        )));
    }
    let pre = vhc.state(b, y);
    let descent = sys
        .guard_gradient(FOOT_STRIKE, &pre)
        .dot(&sys.field(0.0, &pre));
    // The guard's rate along the constrained motion: q̇ = Φ′θ̇ (the field's rates part).
    if descent.is_nan() || descent >= 0.0 {
        return Err(PlanError::Invalid(format!(
            "the planned arc meets the ground with the swing foot rising (d height/dt = {descent:.3e} m/s)"
        )));
    }
    if !sys.guard_enabled(FOOT_STRIKE, &pre) {
        return Err(PlanError::Invalid(
            "the planned strike is not an enabled foot strike (the foot is not ahead of the contact)"
                .into(),
        ));
    }
    let delta = x / y;
    let zero_dynamics_multiplier = delta * delta * psi;
    let foot = sys.foot_ahead_m(&[pre[0], pre[2], pre[4]]);
    // Second route.
    let fb = ConstraintTorque::new(sys, &vhc)?;
    let cl = ClosedLoop {
        plant: sys,
        feedback: &fb,
    };
    let start = vhc.state(a, x);
    let mut sim = HybridSim::new(&cl, 0.0, start, SimOptions::with_tol(1e-12))
        .map_err(|e| PlanError::NotFinite(e.to_string()))?;
    let (sim_end, sim_period) = match sim.advance(10.0 * period.max(0.1)) {
        Ok(Some(ev)) if ev.guard == FOOT_STRIKE => (ev.post, ev.t_s),
        Ok(Some(ev)) => {
            return Err(PlanError::Invalid(format!(
                "the simulated step ended with the {} at {:.4} s instead of the foot strike",
                cl.guards()[ev.guard].name,
                ev.t_s
            )));
        }
        Ok(None) => {
            return Err(PlanError::NotFinite(
                "the simulated step never reached the strike".into(),
            ));
        }
        Err(e) => return Err(PlanError::NotFinite(format!("the simulated step: {e}"))),
    };
    Ok(PlannedGait {
        constraint: vhc,
        boundary,
        start_state: core::array::from_fn(|k| start[k]),
        pre_impact_state: core::array::from_fn(|k| pre[k]),
        period_s: period,
        step_length_m: foot,
        max_torque_nm: max_u,
        min_theta_dot_sq: min_y,
        zero_dynamics_multiplier,
        residual: sol.residual,
        iterations: sol.iterations,
        simulated_return_error: (sim_end - start).abs().max(),
        simulated_period_s: sim_period,
    })
}

/// The partial feedback linearization of the constraint's outputs y = q_{1..} − φ(θ): the
/// torques that give ÿ = v at the state x (in any scalar):
/// u = (H M⁻¹ B)⁻¹ (v + φ″ θ̇² + H M⁻¹ (h + G)) with H = [−φ′ | I].
#[allow(clippy::needless_range_loop)]
pub fn output_torques<T: DualNum<Primitive = f64> + Copy>(
    sys: &LinkageSystem<LINKS>,
    b: &[[f64; INPUTS]; LINKS],
    vhc: &Constraint,
    x: &[T; 2 * LINKS],
    v: [T; INPUTS],
) -> [T; INPUTS] {
    let q: [T; LINKS] = core::array::from_fn(|k| x[2 * k]);
    let dq: [T; LINKS] = core::array::from_fn(|k| x[2 * k + 1]);
    let d = sys.model().dynamics(&q, &dq);
    let nan = [T::from(f64::NAN); INPUTS];
    let hg: [T; LINKS] = core::array::from_fn(|k| d.bias[k] + d.gravity[k]);
    let Some(mhg) = solve(d.mass, hg) else {
        return nan;
    };
    let mut mb = [[T::from(0.0); INPUTS]; LINKS];
    for j in 0..INPUTS {
        let col: [T; LINKS] = core::array::from_fn(|k| T::from(b[k][j]));
        let Some(s) = solve(d.mass, col) else {
            return nan;
        };
        for k in 0..LINKS {
            mb[k][j] = s[k];
        }
    }
    let (_, dphi, ddphi) = vhc.eval(q[0]);
    // H M⁻¹ B (row i: link i + 1) and the right side.
    let mut g = [[T::from(0.0); INPUTS]; INPUTS];
    let mut rhs = [T::from(0.0); INPUTS];
    for i in 0..INPUTS {
        let l = i + 1;
        for j in 0..INPUTS {
            g[i][j] = mb[l][j] - dphi[l] * mb[0][j];
        }
        rhs[i] = v[i] + ddphi[l] * dq[0] * dq[0] + mhg[l] - dphi[l] * mhg[0];
    }
    solve(g, rhs).unwrap_or(nan)
}

/// Computed torque that enforces a constraint: ÿ = −k_p y − k_d ẏ (the planner's second
/// route; its Jacobian is exact, by dual numbers).
pub struct ConstraintTorque<'a> {
    sys: &'a LinkageSystem<LINKS>,
    b: [[f64; INPUTS]; LINKS],
    vhc: &'a Constraint,
}

impl<'a> ConstraintTorque<'a> {
    /// Stiffness of the outputs, 1/s².
    pub const KP: f64 = 400.0;
    /// Damping, 1/s.
    pub const KD: f64 = 40.0;

    /// The feedback on `sys` for `vhc`.
    pub fn new(sys: &'a LinkageSystem<LINKS>, vhc: &'a Constraint) -> Result<Self, PlanError> {
        Ok(Self {
            sys,
            b: input_matrix(sys)?.0,
            vhc,
        })
    }

    fn torques<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; 2 * LINKS]) -> [T; INPUTS] {
        let (phi, dphi, _) = self.vhc.eval(x[0]);
        let v: [T; INPUTS] = core::array::from_fn(|i| {
            let l = i + 1;
            let y = x[2 * l] - phi[l];
            let yd = x[2 * l + 1] - dphi[l] * x[1];
            -(y * Self::KP) - yd * Self::KD
        });
        output_torques(self.sys, &self.b, self.vhc, x, v)
    }
}

impl Feedback<{ 2 * LINKS }, INPUTS> for ConstraintTorque<'_> {
    fn input(&self, _t_s: f64, x: &State) -> SVector<f64, INPUTS> {
        let xs: [f64; 2 * LINKS] = core::array::from_fn(|k| x[k]);
        SVector::from(self.torques(&xs))
    }
    fn input_jacobian(
        &self,
        _t_s: f64,
        x: &State,
    ) -> nalgebra::SMatrix<f64, INPUTS, { 2 * LINKS }> {
        crate::dynamics::autodiff::jacobian(|v| self.torques(v), x)
    }
}

/// θ̇*²(θ) of the planned cycle as a Chebyshev series on `[lo, hi]` (wider than the step,
/// so that a perturbed state slightly outside it has a reference): the reduced dynamics
/// integrated by DOP853 from (θ+, θ̇+²) both ways, sampled at [`REFERENCE_NODES`] Chebyshev
/// points.
pub fn reference_speed(
    reduced: &Reduced<'_>,
    vhc: &Constraint,
    (a, y_a): (f64, f64),
    (lo, hi): (f64, f64),
) -> Result<Chebyshev, PlanError> {
    let nodes = Chebyshev::nodes(lo, hi, REFERENCE_NODES);
    let mut values = vec![f64::NAN; nodes.len()];
    let opts = IntegratorOptions {
        rtol: 1e-13,
        atol: 1e-13,
        ..Default::default()
    };
    // Forward in u = ±(θ − a), one pass per side.
    for sign in [1.0, -1.0] {
        let mut rhs = |u: f64, yv: &SVector<f64, 1>| -> SVector<f64, 1> {
            Vector1::new(sign * reduced.slope(vhc, a + sign * u, yv[0]))
        };
        let mut targets: Vec<(usize, f64)> = nodes
            .iter()
            .enumerate()
            .filter(|(_, th)| sign * (**th - a) >= 0.0)
            .map(|(i, th)| (i, sign * (th - a)))
            .collect();
        targets.sort_by(|p, q| p.1.total_cmp(&q.1));
        let Some(&(_, end)) = targets.last() else {
            continue;
        };
        let err = |e: crate::dynamics::StepError| PlanError::NotFinite(e.to_string());
        let mut ode = Dop853::new(&mut rhs, 0.0, Vector1::new(y_a), opts).map_err(err)?;
        for (i, u) in targets {
            ode.step_until(&mut rhs, u, end).map_err(err)?;
            values[i] = if u == 0.0 {
                y_a
            } else {
                ode.dense(&mut rhs, u)[0]
            };
        }
    }
    if values.iter().any(|v| !v.is_finite()) {
        return Err(PlanError::NotFinite(
            "the reduced dynamics is singular near the step (α = 0)".into(),
        ));
    }
    Ok(Chebyshev::from_values(lo, hi, &values))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::systems::linkage::gait::scenario_system;
    use crate::systems::linkage::scenario::{LinkageScenario, read};

    pub(crate) fn torso() -> LinkageScenario {
        let text = include_str!("../../../assets/scenarios/torso-biped.toml");
        read(&crate::seam::ScenarioFile {
            source: "torso-biped",
            text,
        })
        .unwrap()
    }

    #[test]
    fn the_torso_biped_plans_a_cycle_that_the_computed_torque_walks() {
        let sc = torso();
        let sys = scenario_system::<3>(&sc).unwrap();
        let (_, bp) = input_matrix(&sys).unwrap();
        let s3 = 1.0 / 3f64.sqrt();
        assert!(bp.iter().all(|v| (v - s3).abs() < 1e-15), "B⊥ = {bp:?}");
        let t0 = std::time::Instant::now();
        let g = plan(&sys, sc.plan.as_ref().unwrap()).unwrap();
        eprintln!("{:.1} ms {g:#?}", t0.elapsed().as_secs_f64() * 1e3);
        assert!(g.residual < 1e-10);
        assert!(
            g.simulated_return_error < 1e-7,
            "{}",
            g.simulated_return_error
        );
        assert!((g.simulated_period_s - g.period_s).abs() < 1e-6);
    }
}
