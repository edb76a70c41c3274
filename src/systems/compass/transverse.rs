//! Virtual holonomic constraints, the α-β-γ reduced dynamics with its integral I, transverse
//! coordinates and the hybrid transverse linearization of the compass gait, and linearized
//! return maps on moving Poincaré sections.
//!
//! **Constraint.** θ = q1 (the stance-leg angle, strictly monotone on the gait) and
//! q2 = φ(θ), recovered from the computed cycle: the cycle is integrated with θ as the
//! independent variable (dx/dθ = f(x)/q̇1), and q2, φ′ = q̇2/q̇1 and
//! φ″ = (q̈2 q̇1 − q̇2 q̈1)/q̇1³ are each interpolated at 128 Chebyshev points (φ‴ is the
//! derivative of the φ″ series). Fitting each derivative from the flow, rather than
//! differentiating one fit three times, keeps them accurate to ~1e-11: q2(q1) has a nearby
//! complex singularity, so its series converges slowly and repeated differentiation amplifies
//! the truncation error.
//!
//! **Reduced dynamics.** With Φ(θ) = (θ, φ(θ)) and the annihilator B⊥ = [1, 1] of the hip-torque
//! input B = [−1, 1]ᵀ (so the equation holds for any hip torque),
//! α = B⊥ M(Φ) Φ′, β = B⊥ (M(Φ) Φ″ + C(Φ, Φ′) Φ′), γ = B⊥ G(Φ), and α θ̈ + β θ̇² + γ = 0 on
//! the constraint. Its integral (Shiriaev et al. 2005) is
//! I(θ, θ̇, θ0, θ̇0) = θ̇² − ψ(θ0, θ) θ̇0² + ∫_{θ0}^{θ} ψ(s, θ) 2γ(s)/α(s) ds with
//! ψ(a, b) = exp(−2∫_a^b β/α). β/α and e^{2B}·2γ/α (B = ∫β/α) are Chebyshev series, so both
//! integrals are exact integrals of series.
//!
//! **Transverse coordinates.** x⊥ = h(x) = [I(q1, q̇1, θ*(0), θ̇*(0)), y, ẏ] with
//! y = q2 − φ(q1), ẏ = q̇2 − φ′(q1) q̇1. On the cycle h = 0 and Dh f* = 0, so the linearized
//! transverse dynamics `d/dτ x⊥ = A(τ) x⊥ (+ B(τ) u)` has
//! A = (d/dt Dh + Dh Df) Dh⁺ (any right inverse Dh⁺ gives the same A), B = Dh ∂f/∂u.
//!
//! **Jump.** L = Dh(x*⁺) DΔ(x*⁻) (I − f⁻nᵀ/(nᵀf⁻)) Dh(x*⁻)⁺ maps x⊥(Te−) to x⊥(0+).
//! The monodromy A0 = L Φ⊥(Te) acts on x⊥ just after the impact (the section Γ+ / S(0+));
//! Φ⊥(Te) L acts on x⊥ just before it (Γ− / S(Te−)). Both have the Poincaré multipliers as
//! eigenvalues.

use nalgebra::{
    Complex, Matrix3, Matrix3x4, Matrix4, Matrix4x3, SVector, Vector2, Vector3, Vector4,
};

use crate::dynamics::{
    Dop853, HybridSim, HybridSystem, IntegratorOptions, SimOptions, Variational,
};
use crate::methods::chebyshev::Chebyshev;
use crate::methods::transverse::{TransverseCoordinates, right_inverse};
use crate::systems::compass::gait::{Gait, GaitError, GaitOptions, walk_step_variational};
use crate::systems::compass::model::{CompassBiped, CompassState, HEEL_STRIKE, HIP_TORQUE_INPUT};

/// Chebyshev points used for the constraint and the reduced-dynamics series.
pub const VHC_NODES: usize = 128;
/// The annihilator B⊥ of the hip-torque input used for α, β, γ.
pub const ANNIHILATOR: [f64; 2] = [1.0, 1.0];

/// Why the transverse analysis failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TransverseError {
    /// The gait itself could not be recomputed.
    #[error(transparent)]
    Gait(#[from] GaitError),
    /// θ = q1 is not strictly monotone on the arc, so it cannot be the generator.
    #[error("q1 is not strictly monotone on the gait (q̇1 = {dq1:.3e} at t = {t_s:.4} s)")]
    NotMonotone {
        /// Time, s.
        t_s: f64,
        /// q̇1 there.
        dq1: f64,
    },
    /// The integration failed.
    #[error("integration failed: {0}")]
    Integration(String),
    /// A matrix that must be invertible is singular.
    #[error("{0} is singular")]
    Singular(&'static str),
}

/// A virtual holonomic constraint q2 = φ(q1) recovered from a cycle, with the reduced dynamics.
/// Its series are defined for θ between θ*(Te−) and θ*(0+); outside, they take the value at the
/// nearer end.
#[derive(Clone, Debug)]
pub struct CycleVhc {
    model: CompassBiped,
    /// θ*(0+) = q1*(0+).
    pub theta_start: f64,
    /// θ*(Te−).
    pub theta_end: f64,
    /// θ̇*(0+).
    pub theta_dot_start: f64,
    phi: [Chebyshev; 4],
    /// B(θ) = ∫ β/α (from θ_lo).
    beta_over_alpha_int: Chebyshev,
    /// H(θ) = ∫ e^{2B} 2γ/α (from θ_lo).
    source_int: Chebyshev,
    y_sq: [Chebyshev; 3],
    /// Largest |φ′(q1) q̇1 − q̇2| at the fit's nodes (from the θ-parametrized flow).
    pub phi_prime_mismatch: f64,
}

/// The reduced-dynamics coefficients at one θ.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct VhcSample {
    /// θ = q1, rad.
    pub theta_rad: f64,
    /// φ(θ).
    pub phi: f64,
    /// φ′(θ).
    pub dphi: f64,
    /// φ″(θ).
    pub ddphi: f64,
    /// α(θ).
    pub alpha: f64,
    /// β(θ).
    pub beta: f64,
    /// γ(θ).
    pub gamma: f64,
    /// θ̇*(θ)² on the cycle, from the integral.
    pub theta_dot_sq: f64,
}

impl CycleVhc {
    /// Recovers the constraint from the gait's arc.
    pub fn from_gait(model: &CompassBiped, gait: &Gait) -> Result<Self, TransverseError> {
        let x0 = gait.fixed_point;
        let (th0, th1) = (x0[0], gait.pre_impact[0]);
        let (lo, hi) = (th0.min(th1), th0.max(th1));
        // Integrate the arc with σ ∈ [0, 1], θ = th0 + σ (th1 − th0).
        let span = th1 - th0;
        let mut rhs = |_s: f64, x: &CompassState| -> CompassState {
            let f = model.field(0.0, x);
            f * (span / x[1])
        };
        let opts = IntegratorOptions {
            rtol: 1e-13,
            atol: 1e-13,
            ..Default::default()
        };
        let mut ode = Dop853::new(&mut rhs, 0.0, x0, opts)
            .map_err(|e| TransverseError::Integration(e.to_string()))?;
        let nodes = Chebyshev::nodes(lo, hi, VHC_NODES);
        let mut sigma: Vec<(usize, f64)> = nodes
            .iter()
            .enumerate()
            .map(|(k, th)| (k, (th - th0) / span))
            .collect();
        sigma.sort_by(|a, b| a.1.total_cmp(&b.1));
        // φ, φ′, φ″ at the nodes from the flow itself (no differentiation of a fit):
        // φ′ = q̇2/q̇1, φ″ = (q̈2 q̇1 − q̇2 q̈1)/q̇1³.
        let mut q2 = vec![0.0; VHC_NODES];
        let mut ratio = vec![0.0; VHC_NODES];
        let mut curvature = vec![0.0; VHC_NODES];
        for &(k, s) in &sigma {
            // s.min(1): an end node's s may round past the integration's end.
            while ode.t() < s.min(1.0) {
                ode.step(&mut rhs, 1.0)
                    .map_err(|e| TransverseError::Integration(e.to_string()))?;
                let x = ode.y();
                if x[1].abs() < 1e-6 {
                    return Err(TransverseError::NotMonotone {
                        t_s: f64::NAN,
                        dq1: x[1],
                    });
                }
            }
            let x = ode.dense(&mut rhs, s);
            let f = model.field(0.0, &x);
            q2[k] = x[2];
            ratio[k] = x[3] / x[1];
            curvature[k] = (f[3] * x[1] - x[3] * f[1]) / x[1].powi(3);
        }
        let phi0 = Chebyshev::from_values(lo, hi, &q2);
        let phi1 = Chebyshev::from_values(lo, hi, &ratio);
        let phi2 = Chebyshev::from_values(lo, hi, &curvature);
        let phi3 = phi2.derivative();
        // Consistency of the recovered relation: the derivative of the φ series against the
        // velocity ratio of the flow.
        let dphi0 = phi0.derivative();
        let phi_prime_mismatch = nodes
            .iter()
            .zip(&ratio)
            .map(|(th, r)| (dphi0.eval(*th) - r).abs())
            .fold(0.0, f64::max);
        let mut vhc = Self {
            model: model.clone(),
            theta_start: th0,
            theta_end: th1,
            theta_dot_start: x0[1],
            phi: [phi0, phi1, phi2, phi3],
            beta_over_alpha_int: Chebyshev::fit(lo, hi, 1, |_| 0.0),
            source_int: Chebyshev::fit(lo, hi, 1, |_| 0.0),
            y_sq: [
                Chebyshev::fit(lo, hi, 1, |_| 0.0),
                Chebyshev::fit(lo, hi, 1, |_| 0.0),
                Chebyshev::fit(lo, hi, 1, |_| 0.0),
            ],
            phi_prime_mismatch,
        };
        let b = Chebyshev::fit(lo, hi, VHC_NODES, |th| {
            let (a, b, _) = vhc.abg(th);
            b / a
        });
        vhc.beta_over_alpha_int = b.integral();
        let big_b = vhc.beta_over_alpha_int.clone();
        let src = Chebyshev::fit(lo, hi, VHC_NODES, |th| {
            let (a, _, g) = vhc.abg(th);
            (2.0 * big_b.eval(th)).exp() * 2.0 * g / a
        });
        vhc.source_int = src.integral();
        let (t0, td0) = (vhc.theta_start, vhc.theta_dot_start);
        // θ̇*(θ)² = θ̇² − I(θ, θ̇, θ0, θ̇0) for any θ̇; take θ̇ = 0. Its θ-derivative from the
        // reduced equation itself: Y′ = −2(βY + γ)/α.
        let y0 = Chebyshev::fit(lo, hi, VHC_NODES, |th| -vhc.integral(th, 0.0, t0, td0));
        let y1 = Chebyshev::fit(lo, hi, VHC_NODES, |th| {
            let (a, b, g) = vhc.abg(th);
            -2.0 * (b * y0.eval(th) + g) / a
        });
        let y2 = y1.derivative();
        vhc.y_sq = [y0, y1, y2];
        Ok(vhc)
    }

    /// φ^(k)(θ), k = 0..=3.
    pub fn phi(&self, k: usize, theta: f64) -> f64 {
        self.phi[k.min(3)].eval(theta)
    }

    /// (α, β, γ) at θ for [`ANNIHILATOR`].
    pub fn abg(&self, theta: f64) -> (f64, f64, f64) {
        let (p, dp, ddp) = (self.phi(0, theta), self.phi(1, theta), self.phi(2, theta));
        let q = Vector2::new(theta, p);
        let d = Vector2::new(1.0, dp);
        let dd = Vector2::new(0.0, ddp);
        let m = self.model.mass_matrix(q[0], q[1]);
        let (cd, g) = self.model.coriolis_and_gravity(q, d);
        let bp = Vector2::from(ANNIHILATOR);
        let alpha = bp.dot(&(m * d));
        let beta = bp.dot(&(m * dd + cd));
        let gamma = bp.dot(&g);
        (alpha, beta, gamma)
    }

    /// The integral I(θ, θ̇, θ0, θ̇0) of the reduced dynamics (the general formula).
    pub fn integral(&self, theta: f64, theta_dot: f64, theta0: f64, theta_dot0: f64) -> f64 {
        let bi = &self.beta_over_alpha_int;
        let (b, b0) = (bi.eval(theta), bi.eval(theta0));
        let h = self.source_int.eval(theta) - self.source_int.eval(theta0);
        theta_dot * theta_dot - (-2.0 * (b - b0)).exp() * theta_dot0 * theta_dot0
            + (-2.0 * b).exp() * h
    }

    /// θ̇*(θ)² of the cycle (and its first two θ-derivatives for k = 1, 2).
    pub fn theta_dot_sq(&self, k: usize, theta: f64) -> f64 {
        self.y_sq[k.min(2)].eval(theta)
    }

    /// The series of φ^(k) (k ≤ 3) in θ.
    pub fn phi_series(&self, k: usize) -> &Chebyshev {
        &self.phi[k.min(3)]
    }

    /// The series of d^k/dθ^k θ̇*² (k ≤ 2) in θ.
    pub fn theta_dot_sq_series(&self, k: usize) -> &Chebyshev {
        &self.y_sq[k.min(2)]
    }

    /// W = α θ̈ + β θ̇² + γ for a state and its acceleration θ̈ = q̈1.
    pub fn reduced_residual(&self, theta: f64, theta_dot: f64, theta_ddot: f64) -> f64 {
        let (a, b, g) = self.abg(theta);
        a * theta_ddot + b * theta_dot * theta_dot + g
    }

    /// dI/dt = (2θ̇/α)(W − β I) with I taken about the cycle's start.
    pub fn integral_rate(&self, x: &CompassState) -> f64 {
        let f = self.model.field(0.0, x);
        let (a, b, _) = self.abg(x[0]);
        let w = self.reduced_residual(x[0], x[1], f[1]);
        let i = self.transverse(x)[0];
        2.0 * x[1] / a * (w - b * i)
    }

    /// Samples of φ, φ′, φ″, α, β, γ and θ̇*² at `n` points from θ*(0+) to θ*(Te−).
    pub fn samples(&self, n: usize) -> Vec<VhcSample> {
        (0..n)
            .map(|k| {
                let th = self.theta_start
                    + (self.theta_end - self.theta_start) * k as f64 / (n.max(2) - 1) as f64;
                let (alpha, beta, gamma) = self.abg(th);
                VhcSample {
                    theta_rad: th,
                    phi: self.phi(0, th),
                    dphi: self.phi(1, th),
                    ddphi: self.phi(2, th),
                    alpha,
                    beta,
                    gamma,
                    theta_dot_sq: self.theta_dot_sq(0, th),
                }
            })
            .collect()
    }

    /// Whether `theta` lies on the arc the constraint was recovered on, [θ−, θ+].
    pub fn covers(&self, theta: f64) -> bool {
        let (a, b) = (
            self.theta_end.min(self.theta_start),
            self.theta_end.max(self.theta_start),
        );
        (a..=b).contains(&theta)
    }

    /// Transverse coordinates x⊥ = [I, y, ẏ] of a state.
    pub fn transverse(&self, x: &CompassState) -> Vector3<f64> {
        let th = x[0];
        Vector3::new(
            x[1] * x[1] - self.theta_dot_sq(0, th),
            x[2] - self.phi(0, th),
            x[3] - self.phi(1, th) * x[1],
        )
    }

    /// Dh(x), 3×4, columns in the order (q1, q̇1, q2, q̇2).
    pub fn transverse_jacobian(&self, x: &CompassState) -> Matrix3x4<f64> {
        let th = x[0];
        let (dp, ddp) = (self.phi(1, th), self.phi(2, th));
        Matrix3x4::new(
            -self.theta_dot_sq(1, th),
            2.0 * x[1],
            0.0,
            0.0,
            -dp,
            0.0,
            1.0,
            0.0,
            -ddp * x[1],
            -dp,
            0.0,
            1.0,
        )
    }

    /// d/dt Dh(x(t)) along the flow through x.
    fn transverse_jacobian_rate(&self, x: &CompassState, f: &CompassState) -> Matrix3x4<f64> {
        let th = x[0];
        let (ddp, dddp) = (self.phi(2, th), self.phi(3, th));
        let (dq1, ddq1) = (x[1], f[1]);
        Matrix3x4::new(
            -self.theta_dot_sq(2, th) * dq1,
            2.0 * ddq1,
            0.0,
            0.0,
            -ddp * dq1,
            0.0,
            0.0,
            0.0,
            -dddp * dq1 * dq1 - ddp * ddq1,
            -ddp * dq1,
            0.0,
            0.0,
        )
    }

    /// The jump map 𝓕 on the constraint manifold Z: a state on γ− = Γ− ∩ Z,
    /// (θ−, φ(θ−), θ̇, φ′(θ−) θ̇), is mapped by the impact to θ̇⁺ = δ θ̇ at θ = θ+ (the map is
    /// linear in the velocities); returns (δ, ε) where ε θ̇ = ẏ⁺ is how far the post-impact
    /// velocity leaves Z (0 when Z is invariant under the impact, as for the recovered
    /// constraint of a cycle).
    pub fn jump_map_gain(&self) -> (f64, f64) {
        let th = self.theta_end;
        let f2 = self.model.impact_velocity_map(th, self.phi(0, th));
        let v = f2 * Vector2::new(1.0, self.phi(1, th));
        let delta = v[0];
        let eps = v[1] - self.phi(1, self.theta_start) * delta;
        (delta, eps)
    }

    /// A(x) and B(x) of the transverse linearization at a point x of the cycle
    /// ([`crate::methods::transverse::a_b`] on these coordinates).
    pub fn a_b(&self, x: &CompassState) -> (Matrix3<f64>, Vector3<f64>) {
        crate::methods::transverse::a_b(self, x)
    }
}

impl TransverseCoordinates<4, 3, 1> for CycleVhc {
    /// The passive field (u = 0).
    fn field(&self, x: &CompassState) -> CompassState {
        self.model.field(0.0, x)
    }

    /// ∂f/∂x and ∂f/∂u for the hip torque: (0, (M⁻¹B)_1, 0, (M⁻¹B)_2).
    fn field_jacobians(&self, x: &CompassState) -> (Matrix4<f64>, Vector4<f64>) {
        let m = self.model.mass_matrix(x[0], x[2]);
        let mb = m
            .try_inverse()
            .map(|mi| mi * Vector2::from(HIP_TORQUE_INPUT))
            .unwrap_or_else(Vector2::zeros);
        (
            self.model.field_jacobian(0.0, x),
            Vector4::new(0.0, mb[0], 0.0, mb[1]),
        )
    }

    /// By hand from the series of φ and θ̇*² (no dual numbers: the series are f64).
    fn jacobians(&self, x: &CompassState, f: &CompassState) -> (Matrix3x4<f64>, Matrix3x4<f64>) {
        (
            self.transverse_jacobian(x),
            self.transverse_jacobian_rate(x, f),
        )
    }
}

/// The lecture's printed monodromy of the hybrid transverse linearization (slide "Hybrid
/// transverse linearization for the compass biped gait").
pub const LECTURE_A0: [[f64; 3]; 3] = [
    [0.106396835734031, 3.885253845507885, 0.395255324457403],
    [-0.114586152743185, 0.668714216213521, 0.062728332694704],
    [0.488888548158536, -7.764952916374034, -0.673609328082623],
];

/// The hybrid transverse linearization of a gait.
#[derive(Clone, Debug)]
pub struct TransverseLinearization {
    /// Sample times τ on [0, Te], s.
    pub tau_s: Vec<f64>,
    /// The cycle x*(τ) at the samples.
    pub states: Vec<CompassState>,
    /// A(τ) at the samples.
    pub a: Vec<Matrix3<f64>>,
    /// B(τ) (hip torque) at the samples.
    pub b: Vec<Vector3<f64>>,
    /// Jump L: x⊥(Te−) ↦ x⊥(0+).
    pub jump: Matrix3<f64>,
    /// The same without the projection along the field (for comparison only; with the
    /// pseudo-inverse as right inverse).
    pub jump_without_projection: Matrix3<f64>,
    /// Φ⊥(Te) by integrating d/dτ Z = A(τ) Z.
    pub arc_transition: Matrix3<f64>,
    /// Φ⊥(Te) = Dh(x*⁻) Φ(Te) Dh(x*⁺)⁺ from the variational equations (second route).
    pub arc_transition_variational: Matrix3<f64>,
    /// A0 = L Φ⊥(Te): on x⊥ just after the impact.
    pub monodromy_post: Matrix3<f64>,
    /// Φ⊥(Te) L: on x⊥ just before the impact.
    pub monodromy_pre: Matrix3<f64>,
    /// Eigenvalues of A0 by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// Largest |I| along the cycle samples.
    pub max_integral_on_cycle: f64,
}

/// Eigenvalues of a 3×3 matrix by decreasing modulus.
pub fn eigenvalues3(m: &Matrix3<f64>) -> Vec<Complex<f64>> {
    crate::systems::compass::gait::eigenvalues_sorted(m)
}

/// Computes the hybrid transverse linearization with `n_samples` samples of A(τ).
pub fn transverse_linearization(
    model: &CompassBiped,
    gait: &Gait,
    vhc: &CycleVhc,
    n_samples: usize,
) -> Result<TransverseLinearization, TransverseError> {
    let n_samples = n_samples.max(2);
    let te = gait.period_s;
    // Joint integration of the cycle x*(τ) and Z(τ) = Φ⊥(τ, 0).
    type S13 = SVector<f64, 13>;
    let mut rhs = |_t: f64, s: &S13| -> S13 {
        let x = CompassState::new(s[0], s[1], s[2], s[3]);
        let f = model.field(0.0, &x);
        let (a, _) = vhc.a_b(&x);
        let z = Matrix3::from_column_slice(&s.as_slice()[4..13]);
        let dz = a * z;
        let mut out = S13::zeros();
        out.fixed_rows_mut::<4>(0).copy_from(&f);
        out.as_mut_slice()[4..13].copy_from_slice(dz.as_slice());
        out
    };
    let mut s0 = S13::zeros();
    s0.fixed_rows_mut::<4>(0).copy_from(&gait.fixed_point);
    s0.as_mut_slice()[4..13].copy_from_slice(Matrix3::<f64>::identity().as_slice());
    let opts = IntegratorOptions {
        rtol: 1e-12,
        atol: 1e-12,
        ..Default::default()
    };
    let err = |e: crate::dynamics::StepError| TransverseError::Integration(e.to_string());
    let mut ode = Dop853::new(&mut rhs, 0.0, s0, opts).map_err(err)?;
    let mut tau_s = Vec::with_capacity(n_samples);
    let mut states = Vec::with_capacity(n_samples);
    let mut a = Vec::with_capacity(n_samples);
    let mut b = Vec::with_capacity(n_samples);
    let mut max_i: f64 = 0.0;
    for k in 0..n_samples {
        let t = te * k as f64 / (n_samples - 1) as f64;
        ode.step_until(&mut rhs, t, te).map_err(err)?;
        let s = if k == 0 { s0 } else { ode.dense(&mut rhs, t) };
        let x = CompassState::new(s[0], s[1], s[2], s[3]);
        let (ak, bk) = vhc.a_b(&x);
        max_i = max_i.max(vhc.transverse(&x)[0].abs());
        tau_s.push(t);
        states.push(x);
        a.push(ak);
        b.push(bk);
    }
    ode.step_until(&mut rhs, te, te).map_err(err)?;
    let end = ode.y();
    let arc_transition = Matrix3::from_column_slice(&end.as_slice()[4..13]);

    let pre = gait.pre_impact;
    let post = gait.fixed_point;
    let n = model.guard_gradient(HEEL_STRIKE, &pre);
    let dd = model.reset_jacobian(HEEL_STRIKE, &pre);
    let dh_post = vhc.transverse_jacobian(&post);
    let dh_pre = vhc.transverse_jacobian(&pre);
    let jump = crate::methods::transverse::jump(vhc, &pre, &post, &dd, &n);
    let jump_without_projection = dh_post * dd * right_inverse(&dh_pre);

    let vs = walk_step_variational(
        model,
        &post,
        &GaitOptions {
            sim: SimOptions::default(),
            ..GaitOptions::default()
        },
    )?;
    let arc_transition_variational = dh_pre * vs.arc_transition * right_inverse(&dh_post);
    let monodromy_post = jump * arc_transition;
    let monodromy_pre = arc_transition * jump;
    Ok(TransverseLinearization {
        tau_s,
        states,
        a,
        b,
        jump,
        jump_without_projection,
        arc_transition,
        arc_transition_variational,
        multipliers: eigenvalues3(&monodromy_post),
        monodromy_post,
        monodromy_pre,
        max_integral_on_cycle: max_i,
    })
}

/// Families of Poincaré sections along the cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum SectionFamily {
    /// S(τ) = {q1 = θ*(τ)}: the generator is constant on the section.
    ThetaConst,
    /// S(τ) orthogonal to f*(τ) (the lecture's "special Poincaré surfaces").
    Orthogonal,
    /// Γ+ at τ = 0+ (normal of the heel-strike guard).
    GammaPlus,
    /// Γ− at τ = Te− (normal of the heel-strike guard).
    GammaMinus,
}

impl SectionFamily {
    /// All families.
    pub const ALL: [SectionFamily; 4] = [
        SectionFamily::ThetaConst,
        SectionFamily::Orthogonal,
        SectionFamily::GammaPlus,
        SectionFamily::GammaMinus,
    ];

    /// Name for output.
    pub fn name(self) -> &'static str {
        match self {
            SectionFamily::ThetaConst => "theta_const",
            SectionFamily::Orthogonal => "orthogonal",
            SectionFamily::GammaPlus => "gamma_plus",
            SectionFamily::GammaMinus => "gamma_minus",
        }
    }
}

/// A section's tangent plane at a point of the cycle and the linearized return map on it.
#[derive(Clone, Debug)]
pub struct SectionMap {
    /// Family.
    pub family: SectionFamily,
    /// Phase τ, s.
    pub tau_s: f64,
    /// The cycle point x*(τ).
    pub point: CompassState,
    /// The section's normal at x*(τ).
    pub normal: CompassState,
    /// Orthonormal basis of the tangent plane (columns).
    pub basis: Matrix4x3<f64>,
    /// The 3×3 linearized return map in that basis.
    pub return_map: Matrix3<f64>,
    /// Its eigenvalues by decreasing modulus.
    pub eigenvalues: Vec<Complex<f64>>,
}

/// An orthonormal basis of the plane orthogonal to `n`.
pub fn tangent_basis(n: &CompassState) -> Matrix4x3<f64> {
    let n = n.normalize();
    // Gram–Schmidt on the coordinate axes, dropping the one most aligned with n.
    let drop = n.iamax();
    let mut cols: Vec<CompassState> = Vec::with_capacity(3);
    for i in (0..4).filter(|&i| i != drop) {
        let mut v = CompassState::zeros();
        v[i] = 1.0;
        v -= n * n.dot(&v);
        for c in &cols {
            v -= c * c.dot(&v);
        }
        cols.push(v.normalize());
    }
    Matrix4x3::from_columns(&[cols[0], cols[1], cols[2]])
}

/// The linearized return map on the section of `family` through x*(τ).
/// (`tau_s` is ignored for Γ±, which sit at 0+ and Te−.)
pub fn section_map(
    model: &CompassBiped,
    gait: &Gait,
    family: SectionFamily,
    tau_s: f64,
) -> Result<SectionMap, TransverseError> {
    let te = gait.period_s;
    let tau = match family {
        SectionFamily::GammaPlus => 0.0,
        SectionFamily::GammaMinus => te,
        _ => tau_s.clamp(0.0, te),
    };
    // Φ(τ, 0) and x*(τ) from the variational equations (τ < Te: no event on the way).
    let (point, phi_tau) = if tau == 0.0 {
        (gait.fixed_point, Matrix4::identity())
    } else if family == SectionFamily::GammaMinus {
        let vs = walk_step_variational(model, &gait.fixed_point, &GaitOptions::default())?;
        (vs.step.pre, vs.arc_transition)
    } else {
        let s0 = Variational::identity_at(gait.fixed_point);
        let mut sim = HybridSim::new(model, 0.0, s0, SimOptions::default())
            .map_err(|e| TransverseError::Integration(e.to_string()))?;
        match sim.advance(tau) {
            Ok(None) => {}
            Ok(Some(_)) => {
                return Err(TransverseError::Integration(
                    "impact before the section's phase".into(),
                ));
            }
            Err(e) => return Err(TransverseError::Integration(e.to_string())),
        }
        (sim.state().x, sim.state().phi)
    };
    // One-period monodromy from τ to τ (through the impact).
    let inv = phi_tau
        .try_inverse()
        .ok_or(TransverseError::Singular("Φ(τ, 0)"))?;
    // Φ(τ,0) · SΦ(Te) · Φ(τ,0)⁻¹; for Γ− (τ = Te−) this is Φ(Te) S: the impact, then the arc.
    let m = phi_tau * gait.monodromy * inv;
    let f = model.field(0.0, &point);
    let normal = match family {
        SectionFamily::ThetaConst => Vector4::new(1.0, 0.0, 0.0, 0.0),
        SectionFamily::Orthogonal => f,
        SectionFamily::GammaPlus | SectionFamily::GammaMinus => {
            model.guard_gradient(HEEL_STRIKE, &point)
        }
    };
    let proj = Matrix4::identity() - f * normal.transpose() / normal.dot(&f);
    let basis = tangent_basis(&normal);
    let return_map = basis.transpose() * proj * m * basis;
    Ok(SectionMap {
        family,
        tau_s: tau,
        point,
        normal,
        basis,
        eigenvalues: eigenvalues3(&return_map),
        return_map,
    })
}
