//! The devil stick's propeller motion: virtual holonomic constraints, the reduced dynamics,
//! planning of the hybrid cycle with friction-cone feasibility, and the nominal forces.
//!
//! **Constraints.** The generator is the stick angle φ ∈ [0, 2π] (one revolution between two
//! contact resets). The centre of mass follows
//!
//! ```text
//! r = ϱ(φ) = R + Σ_k (a_k cos kφ + b_k sin kφ),   θ = ϑ(φ) = φ + δ + Σ_k (c_k cos kφ + e_k sin kφ)
//! ```
//!
//! (k = 1..[`HARMONICS`]): a circle of radius R at a fixed angle δ to the stick, shaped by
//! harmonics. The parametrization is 2π-periodic, so r(T) = r(0), θ(T) = θ(0) + 2π and the
//! velocities match at the reset by construction; the planner still reports these residuals,
//! and [`crate::systems::devil_stick::control`] checks them by simulating the full model.
//!
//! **Reduced dynamics.** With b⊥ = [d s, d r c, −J/m] (s, c = sin, cos(θ − φ), d = d0 − ρφ):
//!
//! ```text
//! α = d s ϱ′ + d ϱ c ϑ′ − J/m,   β = d s (ϱ″ − ϱ ϑ′²) + d c (ϱ ϑ″ + 2 ϱ′ ϑ′),   γ = d g cos φ
//! ```
//!
//! and α φ̈ + β φ̇² + γ = 0. In s = φ̇² it is linear: ds/dφ = −2(β s + γ)/α.
//!
//! **Planning.** Unknowns (s0 = φ̇(0)², d0); equations: φ̇ continuous at the reset
//! (s(2π) = s0) and the revolution lasts the requested period (∫ dφ/√s = T). Solved by the
//! Levenberg–Marquardt planner ([`crate::methods::lm::solve`]) with the reduced dynamics integrated
//! by DOP853 at tolerance 1e-13. Around that equality solve, the shape (R, δ, harmonics) is
//! searched (Nelder–Mead) to *maximize the friction-cone margin* along the cycle: the smallest
//! angle between the contact force and the boundary of the cone |Ft| ≤ μ Fn, Fn > 0. A shape
//! whose forces leave the cone anywhere has negative margin; the search rejects shapes whose
//! cycle does not exist (s ≤ 0 somewhere, α = 0, the contact off the stick).
//!
//! **Forces.** Along the constraint, q̈ = Φ′φ̈ + Φ″φ̇² and (Ft, Fn) follow from the r and θ
//! equations ([`DevilStick::forces_for`]); φ̈ = d Fn / J then holds by the reduced dynamics
//! (a test checks it).

use std::f64::consts::{PI, TAU};

use nalgebra::SVector;
use num_dual::DualNum;

use crate::dynamics::{Dop853, IntegratorOptions};
use crate::methods::chebyshev::Chebyshev;
use crate::methods::lm::{PlanError, SolveOptions, solve};
use crate::systems::devil_stick::model::{DevilStick, StickParamError, StickParams, StickState};

/// Harmonics in each constraint function.
pub const HARMONICS: usize = 2;

/// Samples of the cycle on which forces and margins are checked.
pub const MARGIN_SAMPLES: usize = 361;

/// Chebyshev nodes of the series s*(φ) = φ̇² on the cycle.
pub const SPIN_SERIES_NODES: usize = 96;

/// The constraint family's parameters.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PropellerShape {
    /// R, m.
    pub radius_m: f64,
    /// δ, rad (δ = −π/2: the centre of mass on the stick's normal, behind the contact side —
    /// centripetal forces push along the normal).
    pub angle_rad: f64,
    /// (a_k, b_k) of ϱ, m.
    pub r_harmonics_m: [[f64; 2]; HARMONICS],
    /// (c_k, e_k) of ϑ, rad.
    pub theta_harmonics_rad: [[f64; 2]; HARMONICS],
}

impl PropellerShape {
    /// The circle r = R, θ = φ − π/2.
    pub fn centripetal(radius_m: f64) -> Self {
        Self {
            radius_m,
            angle_rad: -0.5 * PI,
            r_harmonics_m: [[0.0; 2]; HARMONICS],
            theta_harmonics_rad: [[0.0; 2]; HARMONICS],
        }
    }

    /// [(ϱ, ϱ′, ϱ″), (ϑ, ϑ′, ϑ″)] at φ, for any scalar type.
    #[inline]
    pub fn jet<T: DualNum<Primitive = f64> + Copy>(&self, phi: T) -> [[T; 3]; 2] {
        let mut r = [T::from(self.radius_m), T::zero(), T::zero()];
        let mut th = [phi + self.angle_rad, T::one(), T::zero()];
        for k in 0..HARMONICS {
            let kf = (k + 1) as f64;
            let (s, c) = (phi * kf).sin_cos();
            let [a, b] = self.r_harmonics_m[k];
            r[0] += c * a + s * b;
            r[1] += (c * b - s * a) * kf;
            r[2] -= (c * a + s * b) * (kf * kf);
            let [a, b] = self.theta_harmonics_rad[k];
            th[0] += c * a + s * b;
            th[1] += (c * b - s * a) * kf;
            th[2] -= (c * a + s * b) * (kf * kf);
        }
        [r, th]
    }

    /// [(ϱ, ϱ′, ϱ″, ϱ‴), (ϑ, ϑ′, ϑ″, ϑ‴)] at φ (the analytic Jacobians of the transverse
    /// coordinates need the third derivatives).
    pub fn jet3(&self, phi: f64) -> [[f64; 4]; 2] {
        let mut r = [self.radius_m, 0.0, 0.0, 0.0];
        let mut th = [phi + self.angle_rad, 1.0, 0.0, 0.0];
        for k in 0..HARMONICS {
            let kf = (k + 1) as f64;
            let (s, c) = (phi * kf).sin_cos();
            for (out, [a, b]) in [
                (&mut r, self.r_harmonics_m[k]),
                (&mut th, self.theta_harmonics_rad[k]),
            ] {
                let (even, odd) = (c * a + s * b, c * b - s * a);
                out[0] += even;
                out[1] += odd * kf;
                out[2] -= even * (kf * kf);
                out[3] -= odd * (kf * kf * kf);
            }
        }
        [r, th]
    }

    /// Search vector [R, δ, a1, b1, c1, e1, a2, b2, c2, e2] restricted to `harmonics`.
    fn to_vec(self, harmonics: usize) -> Vec<f64> {
        let mut v = vec![self.radius_m, self.angle_rad];
        for k in 0..harmonics {
            v.extend_from_slice(&self.r_harmonics_m[k]);
            v.extend_from_slice(&self.theta_harmonics_rad[k]);
        }
        v
    }

    fn from_vec(v: &[f64], harmonics: usize) -> Self {
        let mut s = Self::centripetal(v[0]);
        s.angle_rad = v[1];
        for k in 0..harmonics {
            s.r_harmonics_m[k] = [v[2 + 4 * k], v[3 + 4 * k]];
            s.theta_harmonics_rad[k] = [v[4 + 4 * k], v[5 + 4 * k]];
        }
        s
    }
}

/// (α, β, γ) of the reduced dynamics at φ, for any scalar type.
#[inline]
pub fn abg<T: DualNum<Primitive = f64> + Copy>(
    p: &StickParams,
    shape: &PropellerShape,
    d0_m: f64,
    phi: T,
) -> [T; 3] {
    let [[r, r1, r2], [th, th1, th2]] = shape.jet(phi);
    let d = -phi * p.hand_radius_m + d0_m;
    let (s, c) = (th - phi).sin_cos();
    let alpha = d * s * r1 + d * r * c * th1 - p.inertia_kg_m2() / p.mass_kg;
    let beta = d * s * (r2 - r * th1 * th1) + d * c * (r * th2 + r1 * th1 * 2.0);
    let gamma = d * phi.cos() * p.gravity_m_s2;
    [alpha, beta, gamma]
}

/// What the designer asks for.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PropellerSpec {
    /// Duration of one revolution, s. Default 0.5 (two revolutions per second).
    pub period_s: f64,
    /// Start of the shape search.
    pub shape: PropellerShape,
    /// Guess of d0, m (default ρπ: the contact passes the centre of mass mid-revolution).
    pub contact_offset_guess_m: f64,
    /// Harmonics the search may use (0..=[`HARMONICS`]).
    pub search_harmonics: usize,
    /// Objective evaluations of the shape search (0: no search, plan `shape` as it is).
    pub search_evaluations: usize,
}

impl Default for PropellerSpec {
    fn default() -> Self {
        Self {
            period_s: 0.5,
            shape: PropellerShape::centripetal(0.15),
            contact_offset_guess_m: 0.01 * PI,
            search_harmonics: 1,
            search_evaluations: 400,
        }
    }
}

/// Why planning failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum PropellerError {
    /// Bad physical parameters.
    #[error(transparent)]
    Params(#[from] StickParamError),
    /// Bad specification.
    #[error("invalid propeller specification: {0}")]
    Spec(String),
    /// The equality solve failed.
    #[error("no propeller cycle with this shape: {0}")]
    Plan(#[from] PlanError),
    /// The cycle exists but is not usable.
    #[error("the planned cycle is not usable: {0}")]
    Unusable(String),
}

/// Residuals of the cycle conditions.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CycleResiduals {
    /// φ̇(T−) − φ̇(0+), rad/s.
    pub spin_continuity_rad_s: f64,
    /// Duration − requested period, s.
    pub period_s: f64,
    /// r(T) − r(0), m.
    pub radius_m: f64,
    /// θ(T) − θ(0) − 2π, rad.
    pub theta_rad: f64,
    /// ṙ(T) − ṙ(0), m/s, and θ̇(T) − θ̇(0), rad/s (largest magnitude).
    pub velocities: f64,
}

impl CycleResiduals {
    /// Largest magnitude.
    pub fn max_abs(&self) -> f64 {
        [
            self.spin_continuity_rad_s,
            self.period_s,
            self.radius_m,
            self.theta_rad,
            self.velocities,
        ]
        .iter()
        .fold(0.0, |m: f64, v| m.max(v.abs()))
    }
}

/// Forces along the cycle against the friction cone.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ConeMargin {
    /// Smallest angle between the force and the cone's boundary, rad (< 0: outside).
    pub min_margin_rad: f64,
    /// Where, rad.
    pub at_phi_rad: f64,
    /// Smallest normal force, N.
    pub min_normal_n: f64,
    /// Largest normal force, N.
    pub max_normal_n: f64,
    /// Largest |Ft|/Fn (must stay ≤ μ).
    pub max_friction_ratio: f64,
    /// Half-angle of the cone, atan μ, rad.
    pub cone_half_angle_rad: f64,
    /// The search objective: min over the cycle of min(angle margin, Fn/(m g) − [`NORMAL_FLOOR`]).
    pub objective: f64,
}

/// The hand should press with at least this fraction of the stick's weight (a contact that
/// barely touches is lost to the first disturbance); the search counts Fn/(m g) − this as a
/// margin next to the cone angle.
pub const NORMAL_FLOOR: f64 = 0.2;

/// How the shape search went.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SearchReport {
    /// Objective evaluations.
    pub evaluations: usize,
    /// Shapes without a usable cycle.
    pub rejected: usize,
    /// Margin of the starting shape, rad (NaN when it had no cycle).
    pub start_margin_rad: f64,
    /// Margin of the result, rad.
    pub final_margin_rad: f64,
}

/// A planned propeller cycle.
#[derive(Clone, Debug)]
pub struct PropellerPlan {
    /// The stick.
    pub model: DevilStick,
    /// The constraint.
    pub shape: PropellerShape,
    /// φ̇ at φ = 0, rad/s.
    pub spin0_rad_s: f64,
    /// Revolution period, s.
    pub period_s: f64,
    /// Residuals of the cycle conditions.
    pub residuals: CycleResiduals,
    /// Planner iterations and the Jacobian's singular values.
    pub iterations: usize,
    /// Singular values of the planning Jacobian.
    pub singular_values: Vec<f64>,
    /// Friction-cone margin along the cycle.
    pub margin: ConeMargin,
    /// The search.
    pub search: SearchReport,
    /// s*(φ) = φ̇² on [0, 2π].
    pub spin_sq: Chebyshev,
}

/// One sample of the cycle.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CycleSample {
    /// φ, rad.
    pub phi_rad: f64,
    /// State on the constraint.
    pub state: [f64; 6],
    /// φ̈, rad/s².
    pub phi_ddot: f64,
    /// (Ft, Fn), N.
    pub force_n: [f64; 2],
    /// Contact point d, m.
    pub contact_m: f64,
}

type Y2 = SVector<f64, 2>;

fn integ_opts() -> IntegratorOptions {
    IntegratorOptions {
        rtol: 1e-13,
        atol: 1e-13,
        ..Default::default()
    }
}

/// d/dφ (s, t) = (−2(β s + γ)/α, 1/√s); NaN where s ≤ 0 or α ≈ 0 (no cycle there).
fn revolution_rhs(p: &StickParams, shape: &PropellerShape, d0: f64, phi: f64, y: &Y2) -> Y2 {
    let [a, b, g] = abg(p, shape, d0, phi);
    if y[0] <= 0.0 || a.abs() < 1e-3 * p.inertia_kg_m2() / p.mass_kg {
        return Y2::new(f64::NAN, f64::NAN);
    }
    Y2::new(-2.0 * (b * y[0] + g) / a, 1.0 / y[0].sqrt())
}

/// Integrates (s, t) over φ ∈ [0, 2π] from s(0) = s0, calling `sample(φ, s, s′)` at `n`
/// uniform φ (when n > 0). Returns (s(2π), duration) or None where s ≤ 0 or α ≈ 0.
fn integrate_revolution(
    p: &StickParams,
    shape: &PropellerShape,
    d0: f64,
    s0: f64,
    n: usize,
    mut sample: impl FnMut(f64, f64, f64),
) -> Option<(f64, f64)> {
    let mut rhs = |phi: f64, y: &Y2| revolution_rhs(p, shape, d0, phi, y);
    if s0.is_nan() || s0 <= 0.0 {
        return None;
    }
    let mut ode = Dop853::new(&mut rhs, 0.0, Y2::new(s0, 0.0), integ_opts()).ok()?;
    let mut k = 0;
    while ode.t() < TAU {
        ode.step(&mut rhs, TAU).ok()?;
        while n > 0 && k < n {
            let phi = TAU * k as f64 / (n - 1) as f64;
            if phi > ode.t() {
                break;
            }
            let y = if k == 0 {
                Y2::new(s0, 0.0)
            } else {
                ode.dense(&mut rhs, phi)
            };
            let ds = rhs(phi, &y)[0];
            sample(phi, y[0], ds);
            k += 1;
        }
    }
    let y = *ode.y();
    (y[0].is_finite() && y[1].is_finite()).then_some((y[0], y[1]))
}

/// Solves for (s0, d0) with the shape fixed.
fn solve_equalities(
    p: &StickParams,
    shape: &PropellerShape,
    period_s: f64,
    guess: [f64; 2],
) -> Result<crate::methods::lm::Solution, PlanError> {
    let residual = |z: &[f64], out: &mut [f64]| match integrate_revolution(
        p,
        shape,
        z[1],
        z[0],
        0,
        |_, _, _| {},
    ) {
        Some((s_end, dur)) => {
            out[0] = (s_end - z[0]) / z[0].max(1e-9);
            out[1] = dur - period_s;
        }
        None => out.fill(f64::NAN),
    };
    solve(
        residual,
        2,
        &guess,
        &SolveOptions {
            tol: 1e-13,
            max_iterations: 60,
            fd_step: 1e-7,
        },
    )
}

/// Forces and state on the constraint at φ with φ̇² = s, dφ̇²/dφ = s′.
pub fn sample_at(
    model: &DevilStick,
    shape: &PropellerShape,
    phi: f64,
    s: f64,
    ds: f64,
) -> CycleSample {
    let [[r, r1, r2], [th, th1, th2]] = shape.jet(phi);
    let w = s.max(0.0).sqrt();
    let acc = 0.5 * ds;
    let x = StickState::new(r, th, phi, r1 * w, th1 * w, w);
    let f = model.forces_for(&x, r1 * acc + r2 * s, th1 * acc + th2 * s);
    CycleSample {
        phi_rad: phi,
        state: x.into(),
        phi_ddot: acc,
        force_n: [f[0], f[1]],
        contact_m: model.contact_point_m(phi),
    }
}

/// Angle between (Ft, Fn) and the boundary of the cone |Ft| ≤ μ Fn, rad (> 0 inside).
pub fn cone_margin_rad(mu: f64, ft: f64, fnn: f64) -> f64 {
    mu.atan() - ft.abs().atan2(fnn)
}

/// The margin of a shape, after the equality solve; `None` when no usable cycle exists.
fn evaluate(
    p: &StickParams,
    shape: &PropellerShape,
    period_s: f64,
    guess: [f64; 2],
) -> Option<(crate::methods::lm::Solution, ConeMargin)> {
    let half = 0.5 * p.length_m;
    let sol = solve_equalities(p, shape, period_s, guess).ok()?;
    let (s0, d0) = (sol.z[0], sol.z[1]);
    if d0 > half - 0.02 || d0 - TAU * p.hand_radius_m < -half + 0.02 {
        return None;
    }
    let model = DevilStick::new(*p, d0).ok()?;
    let mu = p.friction_coeff;
    let mut m = ConeMargin {
        min_margin_rad: f64::INFINITY,
        at_phi_rad: 0.0,
        min_normal_n: f64::INFINITY,
        max_normal_n: f64::NEG_INFINITY,
        max_friction_ratio: 0.0,
        cone_half_angle_rad: mu.atan(),
        objective: f64::INFINITY,
    };
    let weight = p.mass_kg * p.gravity_m_s2;
    let mut radius_ok = true;
    integrate_revolution(p, shape, d0, s0, MARGIN_SAMPLES, |phi, s, ds| {
        let c = sample_at(&model, shape, phi, s, ds);
        let [ft, fnn] = c.force_n;
        let mg = cone_margin_rad(mu, ft, fnn);
        if mg < m.min_margin_rad {
            m.min_margin_rad = mg;
            m.at_phi_rad = phi;
        }
        m.objective = m.objective.min(mg.min(fnn / weight - NORMAL_FLOOR));
        m.min_normal_n = m.min_normal_n.min(fnn);
        m.max_normal_n = m.max_normal_n.max(fnn);
        m.max_friction_ratio = m.max_friction_ratio.max(ft.abs() / fnn.max(1e-300));
        let r = c.state[0];
        radius_ok &= r > 2.0 * p.min_radius_m && r < 0.8 * p.reach_m;
    })?;
    radius_ok.then_some((sol, m))
}

/// Nelder–Mead minimization of `f` from `x0` with initial steps `steps`.
fn nelder_mead(
    mut f: impl FnMut(&[f64]) -> f64,
    x0: &[f64],
    steps: &[f64],
    max_evals: usize,
) -> (Vec<f64>, f64, usize) {
    let n = x0.len();
    let mut pts: Vec<Vec<f64>> = vec![x0.to_vec()];
    for i in 0..n {
        let mut p = x0.to_vec();
        p[i] += steps[i];
        pts.push(p);
    }
    let mut vals: Vec<f64> = pts.iter().map(|p| f(p)).collect();
    let mut evals = n + 1;
    while evals < max_evals {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        pts = idx.iter().map(|&i| pts[i].clone()).collect();
        vals = idx.iter().map(|&i| vals[i]).collect();
        if (vals[n] - vals[0]).abs() < 1e-9 {
            break;
        }
        let centroid: Vec<f64> = (0..n)
            .map(|j| pts[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64)
            .collect();
        let along = |t: f64| -> Vec<f64> {
            (0..n)
                .map(|j| centroid[j] + t * (pts[n][j] - centroid[j]))
                .collect()
        };
        let xr = along(-1.0);
        let fr = f(&xr);
        evals += 1;
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            evals += 1;
            if fe < fr {
                pts[n] = xe;
                vals[n] = fe;
            } else {
                pts[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            pts[n] = xr;
            vals[n] = fr;
        } else {
            let xc = if fr < vals[n] {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = f(&xc);
            evals += 1;
            if fc < vals[n].min(fr) {
                pts[n] = xc;
                vals[n] = fc;
            } else {
                let best = pts[0].clone();
                for i in 1..=n {
                    for (pj, bj) in pts[i].iter_mut().zip(&best) {
                        *pj = bj + 0.5 * (*pj - bj);
                    }
                    vals[i] = f(&pts[i]);
                    evals += 1;
                }
            }
        }
    }
    let best = (0..=n)
        .min_by(|&a, &b| vals[a].total_cmp(&vals[b]))
        .unwrap_or(0);
    (pts[best].clone(), vals[best], evals)
}

/// Penalty for leaving the search box.
fn box_penalty(v: &[f64]) -> f64 {
    let over = |x: f64, lo: f64, hi: f64| (lo - x).max(0.0) + (x - hi).max(0.0);
    let mut pen = over(v[0], 0.02, 0.3) * 10.0;
    for (k, x) in v.iter().enumerate().skip(2) {
        pen += if (k - 2) % 4 < 2 {
            over(*x, -0.08, 0.08) * 10.0
        } else {
            over(*x, -0.6, 0.6)
        };
    }
    pen
}

/// Plans the propeller cycle: the shape search for the widest friction-cone margin around the
/// equality solve, then the final solve and its report.
pub fn plan_propeller(
    params: &StickParams,
    spec: &PropellerSpec,
) -> Result<PropellerPlan, PropellerError> {
    params.validate()?;
    if !(spec.period_s > 0.01 && spec.period_s < 100.0) {
        return Err(PropellerError::Spec(format!(
            "period_s = {} must lie in (0.01, 100) s",
            spec.period_s
        )));
    }
    if spec.search_harmonics > HARMONICS {
        return Err(PropellerError::Spec(format!(
            "search_harmonics = {} must be at most {HARMONICS}",
            spec.search_harmonics
        )));
    }
    let omega = TAU / spec.period_s;
    let guess0 = [omega * omega, spec.contact_offset_guess_m];
    let h = spec.search_harmonics;
    let start = evaluate(params, &spec.shape, spec.period_s, guess0);
    let start_margin = start.as_ref().map_or(f64::NAN, |(_, m)| m.min_margin_rad);
    let mut rejected = 0usize;
    let mut best_guess = start.as_ref().map_or(guess0, |(s, _)| [s.z[0], s.z[1]]);
    let (shape, evaluations) = if spec.search_evaluations == 0 {
        (spec.shape, 0)
    } else {
        let x0 = spec.shape.to_vec(h);
        let mut steps = vec![0.02, 0.2];
        for _ in 0..h {
            steps.extend_from_slice(&[0.01, 0.01, 0.05, 0.05]);
        }
        let (xb, _, evals) = nelder_mead(
            |v| {
                let pen = box_penalty(v);
                if pen > 0.0 {
                    return 10.0 + pen;
                }
                let shape = PropellerShape::from_vec(v, h);
                match evaluate(params, &shape, spec.period_s, best_guess) {
                    Some((s, m)) => {
                        best_guess = [s.z[0], s.z[1]];
                        -m.objective
                    }
                    None => {
                        rejected += 1;
                        10.0
                    }
                }
            },
            &x0,
            &steps,
            spec.search_evaluations,
        );
        (PropellerShape::from_vec(&xb, h), evals)
    };
    let guess = best_guess;
    let (sol, margin) = evaluate(params, &shape, spec.period_s, guess)
        .or_else(|| evaluate(params, &shape, spec.period_s, guess0))
        .ok_or_else(|| {
            PropellerError::Unusable(
                "no shape tried has a propeller cycle (φ̇² stays positive, the contact on the stick)"
                    .into(),
            )
        })?;
    let (s0, d0) = (sol.z[0], sol.z[1]);
    let model = DevilStick::new(*params, d0)?;
    // s*(φ) as a series, from the dense output at Chebyshev nodes.
    let nodes = Chebyshev::nodes(0.0, TAU, SPIN_SERIES_NODES);
    let mut sorted: Vec<(usize, f64)> = nodes.iter().copied().enumerate().collect();
    sorted.sort_by(|a, b| a.1.total_cmp(&b.1));
    let mut values = vec![0.0; SPIN_SERIES_NODES];
    {
        let mut rhs = |phi: f64, y: &Y2| revolution_rhs(params, &shape, d0, phi, y);
        let err = |e: crate::dynamics::StepError| PropellerError::Unusable(e.to_string());
        let mut ode = Dop853::new(&mut rhs, 0.0, Y2::new(s0, 0.0), integ_opts()).map_err(err)?;
        for (i, phi) in sorted {
            ode.step_until(&mut rhs, phi, TAU).map_err(err)?;
            values[i] = ode.dense(&mut rhs, phi)[0];
        }
    }
    let spin_sq = Chebyshev::from_values(0.0, TAU, &values);
    let (s_end, dur) = integrate_revolution(params, &shape, d0, s0, 0, |_, _, _| {})
        .ok_or_else(|| PropellerError::Unusable("the final cycle does not integrate".into()))?;
    let [[r0, r01, _], [t0, t01, _]] = shape.jet(0.0);
    let [[r1, r11, _], [t1, t11, _]] = shape.jet(TAU);
    let w0 = s0.sqrt();
    let w1 = s_end.sqrt();
    let residuals = CycleResiduals {
        spin_continuity_rad_s: w1 - w0,
        period_s: dur - spec.period_s,
        radius_m: r1 - r0,
        theta_rad: t1 - t0 - TAU,
        velocities: (r11 * w1 - r01 * w0).abs().max((t11 * w1 - t01 * w0).abs()),
    };
    Ok(PropellerPlan {
        model,
        shape,
        spin0_rad_s: w0,
        period_s: dur,
        residuals,
        iterations: sol.iterations,
        singular_values: sol.singular_values,
        search: SearchReport {
            evaluations,
            rejected,
            start_margin_rad: start_margin,
            final_margin_rad: margin.min_margin_rad,
        },
        margin,
        spin_sq,
    })
}

impl PropellerPlan {
    /// Contact point at φ = 0, m.
    pub fn contact_offset_m(&self) -> f64 {
        self.model.contact_offset_m
    }

    /// (α, β, γ) at φ.
    pub fn abg(&self, phi: f64) -> [f64; 3] {
        abg(
            &self.model.params,
            &self.shape,
            self.model.contact_offset_m,
            phi,
        )
    }

    /// `n` uniform samples in φ of the cycle (state, φ̈, forces).
    pub fn samples(&self, n: usize) -> Vec<CycleSample> {
        let p = &self.model.params;
        let mut out = Vec::with_capacity(n);
        let s0 = self.spin0_rad_s * self.spin0_rad_s;
        integrate_revolution(
            p,
            &self.shape,
            self.model.contact_offset_m,
            s0,
            n.max(2),
            |phi, s, ds| out.push(sample_at(&self.model, &self.shape, phi, s, ds)),
        );
        out
    }

    /// The state on the cycle at φ (φ̇ from the series s*).
    pub fn state_at_phi(&self, phi: f64) -> StickState {
        let [[r, r1, _], [th, th1, _]] = self.shape.jet(phi);
        let w = self.spin_sq.eval(phi).max(0.0).sqrt();
        StickState::new(r, th, phi, r1 * w, th1 * w, w)
    }
}
