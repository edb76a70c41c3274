//! Planning hybrid cycles with a parametric virtual holonomic constraint φ(θ, P): unknowns are
//! the coefficients P and the boundary values (a, b, x, y) = (θ+, θ−, θ̇+, θ̇−) of one
//! continuous arc; the conditions are the lecture's
//!
//! - the reduced dynamics connects (a, x) to (b, y): I([a, b], [x, y], P) = 0,
//! - the end point lies on Γ− and the reset maps it onto the start (positions and velocities),
//! - for a passive system ("hunting for gaits"): the input that would keep the constraint
//!   invariant vanishes at collocation points.
//!
//! The equations are solved by Levenberg–Marquardt with a central-difference Jacobian
//! ([`solve`]). The lecture's toy system is planned with it too (`systems::toy::planner`); the compass
//! gait hunt is not here yet (see the project's issue notes: a parametric-constraint search
//! from a rough guess falls into the trivial solutions — zero step, zero speed — that satisfy
//! every planning equation).

use nalgebra::{DMatrix, DVector, Vector2};

use crate::methods::lm::{PlanError, Solution, SolveOptions, solve, solve_min_norm};
use crate::systems::compass::model::{CompassBiped, CompassParams, CompassState};
/// Basis of the parametric constraint q2 = φ(q1, P).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum VhcBasis {
    /// Chebyshev polynomials on the domain.
    Chebyshev,
    /// Bernstein polynomials (a Bézier curve) on the domain.
    Bezier,
}

impl VhcBasis {
    /// Parses `bezier:K` or `cheb:K` (K = degree).
    pub fn parse(s: &str) -> Result<(Self, usize), PlanError> {
        let (kind, deg) = s.split_once(':').ok_or_else(|| {
            PlanError::Invalid(format!(
                "--vhc must look like bezier:6 or cheb:40, got {s:?}"
            ))
        })?;
        let basis = match kind {
            "bezier" => VhcBasis::Bezier,
            "cheb" | "chebyshev" => VhcBasis::Chebyshev,
            _ => {
                return Err(PlanError::Invalid(format!(
                    "unknown basis {kind:?} (bezier or cheb)"
                )));
            }
        };
        let degree: usize = deg
            .parse()
            .map_err(|_| PlanError::Invalid(format!("degree {deg:?} is not a number")))?;
        if !(3..=80).contains(&degree) {
            return Err(PlanError::Invalid(format!(
                "degree must lie in 3..=80, got {degree}"
            )));
        }
        Ok((basis, degree))
    }
}

/// φ, φ′, φ″ of a parametric constraint at θ.
fn eval_basis(basis: VhcBasis, c: &[f64], lo: f64, hi: f64, theta: f64) -> (f64, f64, f64) {
    let n = c.len();
    match basis {
        VhcBasis::Chebyshev => {
            let s = 2.0 / (hi - lo);
            let u = (2.0 * theta - lo - hi) / (hi - lo);
            let (mut t0, mut t1) = (1.0, u);
            let (mut d0, mut d1) = (0.0, 1.0);
            let (mut e0, mut e1) = (0.0, 0.0);
            let mut f = c[0];
            let mut df = 0.0;
            let mut ddf = 0.0;
            if n > 1 {
                f += c[1] * t1;
                df += c[1] * d1;
            }
            for &ck in c.iter().skip(2) {
                let t2 = 2.0 * u * t1 - t0;
                let d2 = 2.0 * t1 + 2.0 * u * d1 - d0;
                let e2 = 4.0 * d1 + 2.0 * u * e1 - e0;
                f += ck * t2;
                df += ck * d2;
                ddf += ck * e2;
                (t0, t1, d0, d1, e0, e1) = (t1, t2, d1, d2, e1, e2);
            }
            (f, df * s, ddf * s * s)
        }
        VhcBasis::Bezier => {
            let s = 1.0 / (hi - lo);
            let u = (theta - lo) * s;
            let deg = n - 1;
            let bern = |coef: &mut [f64]| -> f64 {
                // de Casteljau in place.
                let m = coef.len();
                for r in 1..m {
                    for i in 0..m - r {
                        coef[i] = (1.0 - u) * coef[i] + u * coef[i + 1];
                    }
                }
                coef.first().copied().unwrap_or(0.0)
            };
            let mut w = [0.0; 96];
            w[..n].copy_from_slice(c);
            let f = bern(&mut w[..n]);
            let mut d = [0.0; 96];
            for i in 0..deg {
                d[i] = deg as f64 * (c[i + 1] - c[i]);
            }
            let df = if deg >= 1 { bern(&mut d[..deg]) } else { 0.0 };
            let mut dd = [0.0; 96];
            for i in 0..deg.saturating_sub(1) {
                dd[i] = (deg * (deg - 1)) as f64 * (c[i + 2] - 2.0 * c[i + 1] + c[i]);
            }
            let ddf = if deg >= 2 {
                bern(&mut dd[..deg - 1])
            } else {
                0.0
            };
            (f, df * s, ddf * s * s)
        }
    }
}

/// α, β, γ (B⊥ = [1, 1]) and the swing-leg torque u that keeps q2 = φ(q1) for a motion with
/// θ̇² = `td2` and θ̈ = `tdd` (u = row 2 of M q̈ + C q̇ + G with the hip-torque input [−1, 1]).
fn reduced_terms(
    model: &CompassBiped,
    theta: f64,
    (p, dp, ddp): (f64, f64, f64),
) -> (f64, f64, f64, [f64; 3]) {
    let q = Vector2::new(theta, p);
    let d = Vector2::new(1.0, dp);
    let m = model.mass_matrix(q[0], q[1]);
    let (cd, g) = model.coriolis_and_gravity(q, d);
    let md = m * d;
    let mdd = m * Vector2::new(0.0, ddp);
    let alpha = md[0] + md[1];
    let beta = mdd[0] + cd[0] + mdd[1] + cd[1];
    let gamma = g[0] + g[1];
    // Row 2 of the equations: u = (M Φ′)_2 θ̈ + (M Φ″ + C Φ′)_2 θ̇² + G_2.
    (alpha, beta, gamma, [md[1], mdd[1] + cd[1], g[1]])
}

/// Least-squares Bézier coefficients of degree `deg` fitting f on `dom`.
pub(crate) fn bezier_fit(deg: usize, dom: (f64, f64), f: &dyn Fn(f64) -> f64) -> Vec<f64> {
    let m = 4 * (deg + 1);
    let mut a = DMatrix::zeros(m, deg + 1);
    let mut rhs = DVector::zeros(m);
    for i in 0..m {
        let u = (i as f64 + 0.5) / m as f64;
        let th = dom.0 + u * (dom.1 - dom.0);
        for j in 0..=deg {
            a[(i, j)] = binomial(deg, j) * u.powi(j as i32) * (1.0 - u).powi((deg - j) as i32);
        }
        rhs[i] = f(th);
    }
    let svd = a.svd(true, true);
    svd.solve(&rhs, 1e-14)
        .map(|v| v.as_slice().to_vec())
        .unwrap_or_else(|_| vec![0.0; deg + 1])
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

/// Integrates Y = θ̇² along the arc from (a, x²) to b with RK4, calling `visit(θ, Y, Y′)` at
/// each grid point. Returns Y(b).
#[allow(clippy::too_many_arguments)]
fn integrate_arc(
    model: &CompassBiped,
    basis: VhcBasis,
    c: &[f64],
    dom: (f64, f64),
    a: f64,
    b: f64,
    x: f64,
    steps: usize,
    mut visit: impl FnMut(f64, f64, f64, [f64; 3]),
) -> f64 {
    let rhs = |th: f64, y: f64| -> (f64, [f64; 3]) {
        let (al, be, ga, row2) = reduced_terms(model, th, eval_basis(basis, c, dom.0, dom.1, th));
        (-2.0 * (be * y + ga) / al, row2)
    };
    let h = (b - a) / steps as f64;
    let mut th = a;
    let mut y = x * x;
    for k in 0..=steps {
        let (k1, row2) = rhs(th, y);
        visit(th, y, k1, row2);
        if k == steps {
            break;
        }
        let (k2, _) = rhs(th + 0.5 * h, y + 0.5 * h * k1);
        let (k3, _) = rhs(th + 0.5 * h, y + 0.5 * h * k2);
        let (k4, _) = rhs(th + h, y + h * k3);
        y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        th = a + h * (k + 1) as f64;
    }
    y
}

/// Hip torque on the constraint at a grid point (θ̈ = Y′/2).
fn torque(row2: [f64; 3], y: f64, dy: f64) -> f64 {
    row2[0] * 0.5 * dy + row2[1] * y + row2[2]
}

/// Start state, duration, torque and θ̇² bounds of an arc on a fine grid.
fn arc_summary(
    model: &CompassBiped,
    basis: VhcBasis,
    c: &[f64],
    dom: (f64, f64),
    bnd: [f64; 4],
) -> PlannedArc {
    let [a, b, x, _] = bnd;
    let (pa, dpa, _) = eval_basis(basis, c, dom.0, dom.1, a);
    let (mut max_u, mut min_y, mut dur) = (0.0f64, f64::INFINITY, 0.0);
    let mut prev: Option<(f64, f64)> = None;
    integrate_arc(model, basis, c, dom, a, b, x, 4000, |th, yv, dy, row2| {
        max_u = max_u.max(torque(row2, yv, dy).abs());
        min_y = min_y.min(yv);
        let td = yv.max(0.0).sqrt();
        if let Some((t0, v0)) = prev {
            dur += (th - t0).abs() * 0.5 * (1.0 / v0 + 1.0 / td);
        }
        prev = Some((th, td));
    });
    PlannedArc {
        coeffs: c.to_vec(),
        boundary: bnd,
        start_state: [a, x, pa, dpa * x],
        duration_s: dur,
        max_torque_nm: max_u,
        min_theta_dot_sq: min_y,
    }
}

/// Extra step angle of the second arc of a two-jump cycle, rad.
pub const STEP_ASYMMETRY: f64 = 0.02;

/// Stance-leg speed |θ̇| required at mid-arc by [`plan_compass_cycle`], rad/s.
pub const MID_SPEED: f64 = 0.6;

/// One planned arc of an actuated compass cycle.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlannedArc {
    /// Coefficients P of φ.
    pub coeffs: Vec<f64>,
    /// (θ+, θ−, θ̇+, θ̇−) of the arc.
    pub boundary: [f64; 4],
    /// Its start state (q1, q̇1, q2, q̇2).
    pub start_state: [f64; 4],
    /// Duration ∫ dθ/θ̇, s.
    pub duration_s: f64,
    /// Largest |u| of the hip torque along the arc, N·m.
    pub max_torque_nm: f64,
    /// Smallest θ̇² on the arc (> 0: the arc is traversed).
    pub min_theta_dot_sq: f64,
}

/// A cycle of the actuated compass planned with φ(θ, P).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PlannedCycle {
    /// Basis of φ.
    pub basis: VhcBasis,
    /// Degree.
    pub degree: usize,
    /// Domain of the basis, rad.
    pub domain: [f64; 2],
    /// The arcs (one per impact).
    pub arcs: Vec<PlannedArc>,
    /// max |r| of the planning equations.
    pub residual: f64,
    /// Solver iterations.
    pub iterations: usize,
    /// Second route: the actuated walker under computed torque that enforces each arc's
    /// constraint, simulated from the first arc's start: after the last impact it must be back
    /// at the start. Largest |x(end) − x(start)| over the cycle.
    pub simulated_return_error: f64,
    /// The simulated cycle duration, s.
    pub simulated_period_s: f64,
}

impl PlannedCycle {
    /// φ_k(θ), φ_k′(θ), φ_k″(θ) of arc `k`'s constraint.
    pub fn constraint(&self, k: usize, theta: f64) -> (f64, f64, f64) {
        eval_basis(
            self.basis,
            &self.arcs[k].coeffs,
            self.domain[0],
            self.domain[1],
            theta,
        )
    }

    /// Arc `k`'s reduced dynamics α θ̈ + β θ̇² + γ = 0 integrated from its θ+ with the start
    /// speed `theta_dot_start` to its θ− on `steps` RK4 steps: (θ, θ̇²) at the grid points,
    /// θ+ first.
    pub fn arc_profile(
        &self,
        model: &CompassBiped,
        k: usize,
        theta_dot_start: f64,
        steps: usize,
    ) -> Vec<[f64; 2]> {
        let arc = &self.arcs[k];
        let [a, b, _, _] = arc.boundary;
        let mut out = Vec::with_capacity(steps + 1);
        integrate_arc(
            model,
            self.basis,
            &arc.coeffs,
            (self.domain[0], self.domain[1]),
            a,
            b,
            theta_dot_start,
            steps.max(1),
            |th, y, _, _| out.push([th, y]),
        );
        out
    }
}

/// Computed-torque feedback enforcing q2 = φ(q1): ÿ = −kp y − kd ẏ with y = q2 − φ(q1).
pub struct ConstraintTorque<'a> {
    model: &'a CompassBiped,
    basis: VhcBasis,
    coeffs: &'a [f64],
    dom: (f64, f64),
}

impl<'a> ConstraintTorque<'a> {
    /// Proportional gain on y, 1/s².
    pub const KP: f64 = 400.0;
    /// Derivative gain on ẏ, 1/s.
    pub const KD: f64 = 40.0;

    /// The feedback that keeps arc `k`'s constraint of `cycle` on `model`.
    pub fn on_arc(model: &'a CompassBiped, cycle: &'a PlannedCycle, k: usize) -> Self {
        Self {
            model,
            basis: cycle.basis,
            coeffs: &cycle.arcs[k].coeffs,
            dom: (cycle.domain[0], cycle.domain[1]),
        }
    }

    /// The hip torque at `x`, N·m.
    pub fn torque(&self, x: &CompassState) -> f64 {
        use crate::dynamics::ControlledField;
        let f0 = self
            .model
            .field_u(0.0, x, &nalgebra::SVector::<f64, 1>::new(0.0));
        let f1 = self
            .model
            .field_u(0.0, x, &nalgebra::SVector::<f64, 1>::new(1.0));
        let (p, dp, ddp) = eval_basis(self.basis, self.coeffs, self.dom.0, self.dom.1, x[0]);
        let y = x[2] - p;
        let yd = x[3] - dp * x[1];
        let drift = f0[3] - dp * f0[1] - ddp * x[1] * x[1];
        let gain = (f1[3] - f0[3]) - dp * (f1[1] - f0[1]);
        (-Self::KP * y - Self::KD * yd - drift) / gain
    }
}

impl crate::dynamics::Feedback<4, 1> for ConstraintTorque<'_> {
    fn input(&self, _t: f64, x: &CompassState) -> nalgebra::SVector<f64, 1> {
        nalgebra::SVector::<f64, 1>::new(self.torque(x))
    }
    /// Central differences (this feedback is used for simulation, not for variational
    /// equations).
    fn input_jacobian(&self, _t: f64, x: &CompassState) -> nalgebra::SMatrix<f64, 1, 4> {
        let mut j = nalgebra::SMatrix::<f64, 1, 4>::zeros();
        for k in 0..4 {
            let h = 1e-6 * x[k].abs().max(1.0);
            let (mut a, mut b) = (*x, *x);
            a[k] += h;
            b[k] -= h;
            j[k] = (self.torque(&a) - self.torque(&b)) / (2.0 * h);
        }
        j
    }
}

/// Plans a cycle of the actuated compass with `jumps` impacts (1 or 2), each arc on its own
/// constraint q2 = φ_k(q1, P_k) of the given basis and degree: the hybrid conditions plus two
/// design requirements (step angle θ+ = `step_rad`, |θ̇| = [`MID_SPEED`] at mid-arc) are solved for
/// the coefficients and boundary values closest to a rough symmetric guess, and the hip torque
/// that keeps the constraint is reported. With two jumps the second arc's step is
/// [`STEP_ASYMMETRY`] longer (a limping period-2 cycle), reached by continuation from the
/// symmetric cycle. Verified by simulating the closed loop under computed torque.
pub fn plan_compass_cycle(
    params: &CompassParams,
    basis: VhcBasis,
    degree: usize,
    jumps: usize,
    step_rad: f64,
) -> Result<PlannedCycle, PlanError> {
    if !(step_rad.is_finite() && step_rad > 0.02 && step_rad < 0.6) {
        return Err(PlanError::Invalid(format!(
            "the step angle θ+ must lie in (0.02, 0.6) rad, got {step_rad}"
        )));
    }
    // The equations are written for any number of arcs, but from the symmetric guess the
    // two-arc search ends with a swing foot rising through Γ− (rejected below): only one jump
    // is offered until a better guess or an inequality-aware solver exists.
    if !(1..=2).contains(&jumps) {
        return Err(PlanError::Invalid(format!(
            "--jumps must be 1 or 2, got {jumps}"
        )));
    }
    let model = CompassBiped::new(*params).map_err(|e| PlanError::Invalid(e.to_string()))?;
    let psi = params.slope_rad;
    let nc = degree + 1;
    let per = nc + 4;
    let steps = 400;
    // Two jumps: the second arc's step angle is STEP_ASYMMETRY larger, reached by continuation
    // from the symmetric cycle (both arcs alike, a one-jump cycle walked twice).
    let design_a = |k: usize, sigma: f64| {
        if jumps == 2 && k == 1 {
            step_rad + sigma * STEP_ASYMMETRY
        } else {
            step_rad
        }
    };
    let guess_a = |k: usize| design_a(k, 0.0);
    let wide = if jumps == 2 { STEP_ASYMMETRY } else { 0.0 };
    // A domain just wider than the arcs: a Chebyshev series on a much larger interval
    // represents an arc badly at high degree (the hunt raises the degree).
    let dom = (-step_rad - wide - 2.0 * psi - 0.04, step_rad + wide + 0.04);
    let mut z0 = Vec::with_capacity(per * jumps);
    for k in 0..jumps {
        let a = guess_a(k);
        let b = -guess_a((k + 1) % jumps) - 2.0 * psi;
        // Legs swap over the step (φ(a) ≈ b, φ(b) ≈ a for a symmetric step) and the swing
        // leg passes the stance leg.
        let phi = |th: f64| -th - 2.0 * psi + 4.0 * (a - th) * (th - b);
        let c = match basis {
            VhcBasis::Chebyshev => crate::methods::chebyshev::Chebyshev::fit(dom.0, dom.1, nc, phi)
                .coeffs()
                .to_vec(),
            VhcBasis::Bezier => bezier_fit(degree, dom, &phi),
        };
        z0.extend_from_slice(&c);
        z0.extend_from_slice(&[a, b, -1.1, -1.4]);
    }
    let arc = |z: &[f64], k: usize| -> (Vec<f64>, [f64; 4]) {
        let s = &z[k * per..(k + 1) * per];
        (s[..nc].to_vec(), [s[nc], s[nc + 1], s[nc + 2], s[nc + 3]])
    };
    // Per arc: the 6 hybrid conditions and two design requirements: the step angle θ+ (the
    // guess) and θ̇ = MID_SPEED at mid-arc, which keeps θ̇² away from zero (the stance leg must
    // pass the vertical).
    let n_res = 8 * jumps;
    let sigmas: &[f64] = if jumps == 2 {
        &[0.0, 0.25, 0.5, 0.75, 1.0]
    } else {
        &[0.0]
    };
    let mut z_cur = z0;
    let mut sol = None;
    for &sigma in sigmas {
        let res = |z: &[f64], r: &mut [f64]| {
            for k in 0..jumps {
                let (c, [a, b, x, y]) = arc(z, k);
                let (cn, [an, _, xn, _]) = arc(z, (k + 1) % jumps);
                let (pb, dpb, _) = eval_basis(basis, &c, dom.0, dom.1, b);
                let (pan, dpan, _) = eval_basis(basis, &cn, dom.0, dom.1, an);
                let o = 6 * k;
                r[o] = b + pb + 2.0 * psi; // this arc ends on Γ−
                r[o + 1] = an - pb; // positions swap into the next arc's start
                r[o + 2] = pan - b;
                let v = model.impact_velocity_map(b, pb) * Vector2::new(y, dpb * y);
                r[o + 3] = v[0] - xn;
                r[o + 4] = v[1] - dpan * xn;
                let mut y_mid = f64::NAN;
                let mut i = 0;
                let yb = integrate_arc(&model, basis, &c, dom, a, b, x, steps, |_, yv, _, _| {
                    if i == steps / 2 {
                        y_mid = yv;
                    }
                    i += 1;
                });
                r[o + 5] = y * y - yb;
                r[6 * jumps + 2 * k] = a - design_a(k, sigma);
                r[6 * jumps + 2 * k + 1] = y_mid - MID_SPEED * MID_SPEED;
            }
        };
        let opts = SolveOptions {
            tol: 1e-11,
            max_iterations: 60,
            fd_step: 1e-7,
        };
        let s = solve_min_norm(res, n_res, &z_cur, &opts)?;
        z_cur = s.z.clone();
        sol = Some(s);
    }
    let sol = sol.ok_or_else(|| PlanError::Invalid("no continuation step was taken".into()))?;
    let mut arcs = Vec::new();
    for k in 0..jumps {
        let (c, bnd) = arc(&sol.z, k);
        let b = bnd[1];
        let summary = arc_summary(&model, basis, &c, dom, bnd);
        let min_y = summary.min_theta_dot_sq;
        // The heel strike must be a crossing of Γ− with g = q1 + q2 + 2ψ decreasing:
        // ġ = θ̇−(1 + φ′(θ−)) < 0.
        let (_, dpb, _) = eval_basis(basis, &c, dom.0, dom.1, b);
        let g_dot = bnd[3] * (1.0 + dpb);
        if g_dot >= 0.0 {
            return Err(PlanError::Invalid(format!(
                "the planned arc {} meets Γ− with the swing foot rising (dg/dt = {g_dot:.3e})",
                k + 1
            )));
        }
        if min_y <= 0.0 {
            return Err(PlanError::Invalid(format!(
                "the planned arc {} stops (dθ/dt = 0) before reaching Γ− (min (dθ/dt)² = {min_y:.3e}; \
                 boundary (θ+, θ−, θ̇+, θ̇−) = ({:.4}, {:.4}, {:.4}, {:.4}))",
                k + 1,
                bnd[0],
                bnd[1],
                bnd[2],
                bnd[3]
            )));
        }
        arcs.push(summary);
    }
    // Second route: simulate the closed loop arc by arc from the first start.
    let (xk, period) = walk_arcs(
        &model,
        basis,
        dom,
        &arcs,
        CompassState::from(arcs[0].start_state),
        WALK_MAX_ARC_S,
        walk_options(),
    )
    .map_err(PlanError::NotFinite)?;
    let start = CompassState::from(arcs[0].start_state);
    Ok(PlannedCycle {
        basis,
        degree,
        domain: [dom.0, dom.1],
        arcs,
        residual: sol.residual,
        iterations: sol.iterations,
        simulated_return_error: (xk - start).abs().max(),
        simulated_period_s: period,
    })
}

/// The walker under computed torque on each arc of `arcs` in turn (arc k on its own
/// constraint), from `x0`: the state just after the last arc's impact and the time it took.
/// How long an arc of a closed-loop walk may take to reach Γ−, s.
pub const WALK_MAX_ARC_S: f64 = 5.0;

/// The options of a closed-loop walk: [`super::gait::CONTROLLED_WALK_TOL`].
fn walk_options() -> crate::dynamics::SimOptions {
    crate::dynamics::SimOptions::with_tol(super::gait::CONTROLLED_WALK_TOL)
}

fn walk_arcs(
    model: &CompassBiped,
    basis: VhcBasis,
    dom: (f64, f64),
    arcs: &[PlannedArc],
    x0: CompassState,
    max_arc_s: f64,
    sim: crate::dynamics::SimOptions,
) -> Result<(CompassState, f64), String> {
    let mut x = x0;
    let mut period = 0.0;
    for (k, arc) in arcs.iter().enumerate() {
        let fb = ConstraintTorque {
            model,
            basis,
            coeffs: &arc.coeffs,
            dom,
        };
        let cl = crate::dynamics::ClosedLoop {
            plant: model,
            feedback: &fb,
        };
        let mut sim =
            crate::dynamics::HybridSim::new(&cl, 0.0, x, sim).map_err(|e| e.to_string())?;
        match sim.advance(max_arc_s) {
            Ok(Some(ev)) => {
                period += ev.t_s;
                x = ev.post;
            }
            Ok(None) => {
                return Err(format!(
                    "the simulated arc {} did not reach Γ− within {max_arc_s} s",
                    k + 1
                ));
            }
            Err(e) => return Err(format!("simulated arc {}: {e}", k + 1)),
        }
    }
    Ok((x, period))
}

impl PlannedCycle {
    /// The closed loop (computed torque on each arc's constraint in turn) over the whole
    /// cycle from `x0` at the start of the first arc: the state after the last impact and the
    /// time it took.
    pub fn walk(
        &self,
        model: &CompassBiped,
        x0: CompassState,
    ) -> Result<(CompassState, f64), String> {
        self.walk_within(model, x0, WALK_MAX_ARC_S, walk_options())
    }

    /// [`PlannedCycle::walk`] with each arc given at most `max_arc_s` to reach Γ− and the
    /// simulation's options `sim` (an error after that: the walker stalled or fell back).
    pub fn walk_within(
        &self,
        model: &CompassBiped,
        x0: CompassState,
        max_arc_s: f64,
        sim: crate::dynamics::SimOptions,
    ) -> Result<(CompassState, f64), String> {
        walk_arcs(
            model,
            self.basis,
            (self.domain[0], self.domain[1]),
            &self.arcs,
            x0,
            max_arc_s,
            sim,
        )
    }
}

/// A passive gait found by the constraint search alone ("hunting for gaits").
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct HuntedGait {
    /// The constraint and its cycle (torque ≈ 0).
    pub cycle: PlannedCycle,
    /// x*(0+) of the passive gait it represents.
    pub fixed_point: [f64; 4],
    /// Homotopy stages used.
    pub stages: usize,
}

/// Hunts a passive gait: starting from the actuated cycle of [`plan_compass_cycle`]
/// (Chebyshev φ of degree 16), a homotopy in s ∈ [0, 1] trades the two design requirements
/// (weight 1 − s) for zero hip torque at collocation points (weight s); at s = 1 the torque
/// vanishes at degree − 1 points. The degree is then raised in steps of 8 to `degree`, each a
/// square Newton-type solve, so that the torque vanishes on the whole arc in the limit. The
/// gait found is the passive gait the homotopy reaches from the design (step angle `step_rad`,
/// |θ̇| = 0.6 rad/s at mid-arc).
pub fn hunt_passive_gait(
    params: &CompassParams,
    degree: usize,
    step_rad: f64,
) -> Result<HuntedGait, PlanError> {
    let basis = VhcBasis::Chebyshev;
    let first_degree = 16.min(degree);
    let start = plan_compass_cycle(params, basis, first_degree, 1, step_rad)?;
    let model = CompassBiped::new(*params).map_err(|e| PlanError::Invalid(e.to_string()))?;
    let psi = params.slope_rad;
    let dom = (start.domain[0], start.domain[1]);
    let steps = 400;
    let mut z: Vec<f64> = start.arcs[0].coeffs.clone();
    z.extend_from_slice(&start.arcs[0].boundary);
    let schedule = [
        0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 0.95, 0.98, 0.99, 1.0,
    ];
    let mut stages: Vec<(usize, f64)> = schedule.iter().map(|&s| (first_degree, s)).collect();
    let mut d = first_degree;
    while d < degree {
        d = (d + 8).min(degree);
        stages.push((d, 1.0));
    }
    let mut iterations = start.iterations;
    let mut last_res = f64::NAN;
    let mut cur_deg = first_degree;
    for &(deg, s) in &stages {
        if deg != cur_deg {
            // Same function, more coefficients: pad the Chebyshev series with zeros.
            let mut c = z[..cur_deg + 1].to_vec();
            let bnd = z[cur_deg + 1..].to_vec();
            c.resize(deg + 1, 0.0);
            c.extend_from_slice(&bnd);
            z = c;
            cur_deg = deg;
        }
        let nc = deg + 1;
        let k_nodes = deg - 1;
        let wd = 1.0 - s;
        let res = |z: &[f64], r: &mut [f64]| {
            let c = &z[..nc];
            let (a, b, x, y) = (z[nc], z[nc + 1], z[nc + 2], z[nc + 3]);
            let (pa, dpa, _) = eval_basis(basis, c, dom.0, dom.1, a);
            let (pb, dpb, _) = eval_basis(basis, c, dom.0, dom.1, b);
            r[0] = b + pb + 2.0 * psi;
            r[1] = a - pb;
            r[2] = pa - b;
            let v = model.impact_velocity_map(b, pb) * Vector2::new(y, dpb * y);
            r[3] = v[0] - x;
            r[4] = v[1] - dpa * x;
            let mut us = vec![0.0; steps + 1];
            let mut y_mid = f64::NAN;
            let mut i = 0;
            let yb = integrate_arc(&model, basis, c, dom, a, b, x, steps, |_, yv, dy, row2| {
                us[i] = torque(row2, yv, dy);
                if i == steps / 2 {
                    y_mid = yv;
                }
                i += 1;
            });
            r[5] = y * y - yb;
            r[6] = wd * (a - step_rad);
            r[7] = wd * (y_mid - MID_SPEED * MID_SPEED);
            // Torque in units of the gravity torque scale m g l so it weighs like the rest.
            let scale = 1.0 / (params.leg_mass_kg * params.gravity_m_s2 * params.leg_length_m());
            for j in 0..k_nodes {
                let t =
                    0.5 * (1.0 - (std::f64::consts::PI * (j as f64 + 0.5) / k_nodes as f64).cos());
                let idx = ((t * steps as f64).round() as usize).min(steps);
                r[8 + j] = s * scale * us[idx];
            }
        };
        let opts = SolveOptions {
            tol: 1e-12,
            max_iterations: 60,
            fd_step: 1e-7,
        };
        let sol = match solve(res, 8 + k_nodes, &z, &opts) {
            Ok(sol) => sol,
            Err(PlanError::Stalled {
                residual,
                iterations,
                z,
            }) if s < 1.0 && residual.is_finite() => Solution {
                z,
                residual,
                iterations,
                singular_values: vec![],
            },
            Err(e) => return Err(e),
        };
        if std::env::var_os("ORBITSCOPE_DEBUG_PLAN").is_some() {
            eprintln!(
                "deg {deg} s = {s}: residual {:.3e}, boundary {:?}",
                sol.residual,
                &sol.z[nc..]
            );
        }
        iterations += sol.iterations;
        last_res = sol.residual;
        z = sol.z;
    }
    let nc = cur_deg + 1;
    let (c, bnd) = (z[..nc].to_vec(), [z[nc], z[nc + 1], z[nc + 2], z[nc + 3]]);
    let summary = arc_summary(&model, basis, &c, dom, bnd);
    let fixed_point = summary.start_state;
    Ok(HuntedGait {
        cycle: PlannedCycle {
            basis,
            degree: cur_deg,
            domain: [dom.0, dom.1],
            arcs: vec![summary],
            residual: last_res,
            iterations,
            simulated_return_error: f64::NAN,
            simulated_period_s: f64::NAN,
        },
        fixed_point,
        stages: stages.len(),
    })
}
