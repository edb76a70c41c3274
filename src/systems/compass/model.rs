//! The passive compass biped on a slope (Goswami, Espiau & Keramane 1996; the lecture's model).
//!
//! State `x = (q1, q̇1, q2, q̇2)`: q1 is the stance-leg angle, q2 the swing-leg angle, both from
//! the vertical, positive counter-clockwise... in the sense that a leg with angle q points from
//! its foot to the hip along `(−sin q, cos q)`. The walker moves towards +x, down a slope that
//! descends towards +x at `slope_rad` = ψ. Just after a heel strike the stance leg is ahead
//! (q1 > 0) and rotating backwards (q̇1 < 0).
//!
//! Point masses: `leg_mass_kg` on each leg at `a_m` from its foot (`b_m` from the hip) and
//! `hip_mass_kg` at the hip. With l = a + b:
//!
//! ```text
//! p1 = (m_H + m) l² + m a²   p2 = m l b   p3 = m b²   p4 = (m_H l + m a + m l) g   p5 = m b g
//! M(q) = [[p1, −p2 cos(q1−q2)], [−p2 cos(q1−q2), p3]],  V(q) = p4 (cos q1 − 1) + p5 (1 − cos q2)
//! ```
//!
//! Guard 0 ("heel strike") is the non-trivial branch `q1 + q2 + 2ψ = 0` of
//! `Γ = {cos(q1+ψ) = cos(q2+ψ)}`, firing when it decreases through zero *after the legs have
//! passed each other* (q2 > q1: the swing foot is ahead). The same branch is crossed upwards in
//! mid-stance (the swing foot dips below the slope: scuffing, which the model ignores) and is
//! left downwards right after each impact; the direction and the enabling condition exclude
//! both. Guard 1 ("fall") is terminal: the hip reaches the slope, `cos(q1 + ψ) = 0`.
//!
//! The impact map is Goswami's angular-momentum balance: q⁺ = (q2⁻, q1⁻),
//! q̇⁺ = P Q₊⁻¹ Q₋ P q̇⁻ (Q± in swing/stance order, P swaps). Tests check it against the
//! conservation of angular momentum about the new stance foot (whole walker) and about the hip
//! (trailing leg), computed from the Cartesian point masses.
//!
//! Field and reset Jacobians are exact, by forward-mode automatic differentiation (`num-dual`)
//! of the same generic code that evaluates them in `f64`.

use nalgebra::{Matrix2, SMatrix, Vector2, Vector4};
use num_dual::{Dual64, DualNum};

use crate::dynamics::autodiff::jacobian;

use crate::dynamics::{CrossingDirection, GuardInfo, GuardKind, HybridSystem};

/// State of the compass biped, `(q1, q̇1, q2, q̇2)` in rad and rad/s.
pub type CompassState = Vector4<f64>;

/// The slope the lecture states, 2.87°.
pub const LECTURE_STATED_SLOPE_DEG: f64 = 2.87;

/// The slope the lecture's printed numbers come from, rad: 0.05 rad = 2.8648°, which the lecture
/// rounds to 2.87°. At 0.05 rad the period is Te = 0.73242 s (printed: 0.7324 s); at exactly
/// 2.87° it is 0.73249 s, which would print as 0.7325 s.
pub const LECTURE_SLOPE_RAD: f64 = 0.05;

/// Index of the heel-strike guard.
pub const HEEL_STRIKE: usize = 0;
/// Index of the fall guard.
pub const FALL: usize = 1;

/// Input matrix B of a hip torque (acting on the swing leg, reacting on the stance leg) in the
/// coordinates (q1, q2): generalized forces B u.
pub const HIP_TORQUE_INPUT: [f64; 2] = [-1.0, 1.0];

/// Physical parameters of the compass biped.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CompassParams {
    /// Mass of each leg, kg (point mass at `a_m` from the foot). Default 5. Must be > 0.
    pub leg_mass_kg: f64,
    /// Hip mass, kg. Default 10. Must be ≥ 0.
    pub hip_mass_kg: f64,
    /// Distance foot → leg centre of mass, m. Default 0.5. Must be > 0.
    pub a_m: f64,
    /// Distance leg centre of mass → hip, m. Default 0.5. Must be > 0.
    pub b_m: f64,
    /// Gravitational acceleration, m/s². Default 9.81. Must be > 0.
    pub gravity_m_s2: f64,
    /// Slope angle ψ, rad (the ground descends towards +x). Default 0.05 rad
    /// ([`LECTURE_SLOPE_RAD`], the lecture's "2.87°").
    /// Must lie in (−π/4, π/4).
    pub slope_rad: f64,
}

impl Default for CompassParams {
    fn default() -> Self {
        Self {
            leg_mass_kg: 5.0,
            hip_mass_kg: 10.0,
            a_m: 0.5,
            b_m: 0.5,
            gravity_m_s2: 9.81,
            slope_rad: LECTURE_SLOPE_RAD,
        }
    }
}

/// An invalid compass-biped parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// A parameter is NaN or infinite.
    #[error("parameter {field} = {value} is not a finite number")]
    NotFinite {
        /// Parameter name.
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// A parameter is outside its allowed range.
    #[error("parameter {field} = {} is out of range: it must be {allowed}", crate::seam::compact(*value))]
    OutOfRange {
        /// Parameter name.
        field: &'static str,
        /// The value given.
        value: f64,
        /// The allowed range, in words.
        allowed: &'static str,
    },
}

impl CompassParams {
    /// Leg length l = a + b, m.
    pub fn leg_length_m(&self) -> f64 {
        self.a_m + self.b_m
    }

    /// The same walker on another slope.
    pub fn with_slope_rad(mut self, slope_rad: f64) -> Self {
        self.slope_rad = slope_rad;
        self
    }

    /// Checks every parameter; the first violation is returned.
    pub fn validate(&self) -> Result<(), ParamError> {
        // The ranges `assets/scenarios/compass.toml` documents.
        let fields: [(&'static str, f64, f64, bool, f64, &'static str); 6] = [
            (
                "leg_mass_kg",
                self.leg_mass_kg,
                0.0,
                false,
                1000.0,
                "in (0, 1000] kg",
            ),
            (
                "hip_mass_kg",
                self.hip_mass_kg,
                0.0,
                true,
                1000.0,
                "in [0, 1000] kg",
            ),
            ("a_m", self.a_m, 0.0, false, 100.0, "in (0, 100] m"),
            ("b_m", self.b_m, 0.0, false, 100.0, "in (0, 100] m"),
            (
                "gravity_m_s2",
                self.gravity_m_s2,
                0.0,
                false,
                1000.0,
                "in (0, 1000] m/s^2",
            ),
            (
                "slope_rad",
                self.slope_rad.abs(),
                0.0,
                true,
                f64::INFINITY,
                "finite",
            ),
        ];
        for (field, value, min, inclusive, max, allowed) in fields {
            if !value.is_finite() {
                return Err(ParamError::NotFinite { field, value });
            }
            if value < min || (!inclusive && value == min) || value > max {
                return Err(ParamError::OutOfRange {
                    field,
                    value,
                    allowed,
                });
            }
        }
        if self.slope_rad.abs() >= std::f64::consts::FRAC_PI_4 {
            return Err(ParamError::OutOfRange {
                field: "slope_rad",
                value: self.slope_rad,
                allowed: "in (-pi/4, pi/4) rad",
            });
        }
        Ok(())
    }
}

/// The lumped coefficients p1..p5 of the equations of motion.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Coefficients {
    /// p1 = (m_H + m) l² + m a², kg m².
    pub p1: f64,
    /// p2 = m l b, kg m².
    pub p2: f64,
    /// p3 = m b², kg m².
    pub p3: f64,
    /// p4 = (m_H l + m a + m l) g, N m.
    pub p4: f64,
    /// p5 = m b g, N m.
    pub p5: f64,
}

impl Coefficients {
    /// p1..p5 from the physical parameters.
    pub fn from_params(p: &CompassParams) -> Self {
        let (m, mh, a, b, g) = (p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m, p.gravity_m_s2);
        let l = a + b;
        Self {
            p1: (mh + m) * l * l + m * a * a,
            p2: m * l * b,
            p3: m * b * b,
            p4: (mh * l + m * a + m * l) * g,
            p5: m * b * g,
        }
    }
}

/// Positions of the walker's points in the world frame, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CompassPoints {
    /// Stance foot.
    pub stance_foot: Vector2<f64>,
    /// Stance-leg point mass.
    pub stance_mass: Vector2<f64>,
    /// Hip.
    pub hip: Vector2<f64>,
    /// Swing-leg point mass.
    pub swing_mass: Vector2<f64>,
    /// Swing foot.
    pub swing_foot: Vector2<f64>,
}

/// The passive compass biped as a hybrid system.
#[derive(Clone, Debug)]
pub struct CompassBiped {
    params: CompassParams,
    coeffs: Coefficients,
}

const GUARDS: [GuardInfo; 2] = [
    GuardInfo {
        name: "heel strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
    GuardInfo {
        name: "fall (hip reached the slope)",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
];

/// Accelerations (q̈1, q̈2) from the Euler–Lagrange equations M q̈ = r + τ, solved in
/// closed form (M is 2×2), given sin q1, sin q2, sin(q1 − q2), cos(q1 − q2) and the joint
/// torques τ; generic over dual numbers so that the same code gives exact Jacobians.
#[inline]
fn solve_accelerations<D: DualNum<Primitive = f64> + Copy>(
    c: &Coefficients,
    [sin_q1, sin_q2]: [D; 2],
    (s12, c12): (D, D),
    dq1: D,
    dq2: D,
    [tau1, tau2]: [D; 2],
) -> (D, D) {
    // M q̈ = r + τ with
    //   p1 q̈1 − p2 c q̈2 = p2 s q̇2² + p4 sin q1 + τ1
    //  −p2 c q̈1 + p3 q̈2 = −p2 s q̇1² − p5 sin q2 + τ2
    let r1 = s12 * dq2 * dq2 * c.p2 + sin_q1 * c.p4 + tau1;
    let r2 = -(s12 * dq1 * dq1 * c.p2 + sin_q2 * c.p5) + tau2;
    let m12 = c12 * (-c.p2);
    let det = -(m12 * m12) + c.p1 * c.p3;
    ((r1 * c.p3 - m12 * r2) / det, (r2 * c.p1 - m12 * r1) / det)
}

/// Accelerations with a hip torque u (input matrix [`HIP_TORQUE_INPUT`]), generic over dual
/// numbers (the exact Jacobians' route): M q̈ = r + B u.
#[inline]
fn accelerations_u<D: DualNum<Primitive = f64> + Copy>(
    c: &Coefficients,
    q1: D,
    dq1: D,
    q2: D,
    dq2: D,
    u: D,
) -> (D, D) {
    let tau = [u * HIP_TORQUE_INPUT[0], u * HIP_TORQUE_INPUT[1]];
    solve_accelerations(c, [q1.sin(), q2.sin()], (q1 - q2).sin_cos(), dq1, dq2, tau)
}

/// The same accelerations at a plain state, the integrators' hot path: the sines and cosines
/// by the `libm` crate's kernels (musl's, inlined: angles of a gait need no range reduction),
/// which cost a third of the C library's calls here; the Jacobians' dual route and this one
/// agree to rounding (a test).
#[inline]
fn accelerations_f64(c: &Coefficients, x: &CompassState, tau: [f64; 2]) -> (f64, f64) {
    let sines = [libm::sin(x[0]), libm::sin(x[2])];
    solve_accelerations(c, sines, libm::sincos(x[0] - x[2]), x[1], x[3], tau)
}

/// Post-impact velocity matrix F2(q⁻) (stance/swing order), generic over dual numbers.
#[inline]
fn impact_velocity_matrix<D: DualNum<Primitive = f64> + Copy>(
    p: &CompassParams,
    q1: D,
    q2: D,
) -> [[D; 2]; 2] {
    let (m, mh, a, b) = (p.leg_mass_kg, p.hip_mass_kg, p.a_m, p.b_m);
    let l = a + b;
    let c = (q1 - q2).cos();
    let zero = D::from(0.0);
    let mab = D::from(-m * a * b);
    // Swing/stance order.
    let qm = [[mab, mab + c * (mh * l * l + 2.0 * m * a * l)], [zero, mab]];
    let qp = [
        [
            -(c * (m * b * l)) + m * b * b,
            -(c * (m * l * b)) + (m * l * l + m * a * a + mh * l * l),
        ],
        [D::from(m * b * b), c * (-m * b * l)],
    ];
    let det = qp[0][0] * qp[1][1] - qp[0][1] * qp[1][0];
    let inv = [
        [qp[1][1] / det, -qp[0][1] / det],
        [-qp[1][0] / det, qp[0][0] / det],
    ];
    // H = Q+⁻¹ Q− (swing/stance); F2 = P H P swaps both rows and columns.
    let h = |i: usize, j: usize| inv[i][0] * qm[0][j] + inv[i][1] * qm[1][j];
    [[h(1, 1), h(1, 0)], [h(0, 1), h(0, 0)]]
}

impl CompassBiped {
    /// Builds the model, validating the parameters.
    pub fn new(params: CompassParams) -> Result<Self, ParamError> {
        params.validate()?;
        Ok(Self {
            params,
            coeffs: Coefficients::from_params(&params),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &CompassParams {
        &self.params
    }

    /// p1..p5.
    pub fn coefficients(&self) -> &Coefficients {
        &self.coeffs
    }

    /// Slope ψ, rad.
    pub fn slope_rad(&self) -> f64 {
        self.params.slope_rad
    }

    /// Mass matrix M(q).
    pub fn mass_matrix(&self, q1: f64, q2: f64) -> Matrix2<f64> {
        let c = &self.coeffs;
        let m12 = -c.p2 * (q1 - q2).cos();
        Matrix2::new(c.p1, m12, m12, c.p3)
    }

    /// Total mechanical energy ½ q̇ᵀ M q̇ + V(q), J, with the potential measured from the
    /// stance foot (so it is comparable only within one continuous arc).
    pub fn energy_j(&self, x: &CompassState) -> f64 {
        let c = &self.coeffs;
        let kinetic = self.kinetic_energy_j(x);
        let potential = c.p4 * (x[0].cos() - 1.0) + c.p5 * (1.0 - x[2].cos());
        kinetic + potential
    }

    /// The terms of `M(q) q̈ + C(q, q̇) q̇ + G(q) = B u` (u = 0 for the passive walker):
    /// returns (C(q, q̇) q̇, G(q)). With a hip torque u acting on the swing leg against the
    /// stance leg, B = [`HIP_TORQUE_INPUT`].
    pub fn coriolis_and_gravity(
        &self,
        q: Vector2<f64>,
        dq: Vector2<f64>,
    ) -> (Vector2<f64>, Vector2<f64>) {
        let c = &self.coeffs;
        let s12 = (q[0] - q[1]).sin();
        let cdq = Vector2::new(-c.p2 * s12 * dq[1] * dq[1], c.p2 * s12 * dq[0] * dq[0]);
        let g = Vector2::new(-c.p4 * q[0].sin(), c.p5 * q[1].sin());
        (cdq, g)
    }

    /// The F2(q⁻) matrix of the impact map: q̇⁺ = F2 q̇⁻.
    pub fn impact_velocity_map(&self, q1: f64, q2: f64) -> Matrix2<f64> {
        let m = impact_velocity_matrix(&self.params, q1, q2);
        Matrix2::new(m[0][0], m[0][1], m[1][0], m[1][1])
    }

    /// Positions of the walker's points, given where the stance foot is (world frame, m).
    pub fn points(&self, x: &CompassState, stance_foot: Vector2<f64>) -> CompassPoints {
        let (a, b) = (self.params.a_m, self.params.b_m);
        let l = a + b;
        let u = |q: f64| Vector2::new(-q.sin(), q.cos());
        let hip = stance_foot + u(x[0]) * l;
        CompassPoints {
            stance_foot,
            stance_mass: stance_foot + u(x[0]) * a,
            hip,
            swing_mass: hip - u(x[2]) * b,
            swing_foot: hip - u(x[2]) * l,
        }
    }

    /// Velocities of (stance mass, hip, swing mass), m/s, for a fixed stance foot.
    pub fn mass_velocities(&self, x: &CompassState) -> [Vector2<f64>; 3] {
        let (a, b) = (self.params.a_m, self.params.b_m);
        let l = a + b;
        let du = |q: f64, dq: f64| Vector2::new(-q.cos(), -q.sin()) * dq;
        let hip = du(x[0], x[1]) * l;
        [du(x[0], x[1]) * a, hip, hip - du(x[2], x[3]) * b]
    }

    /// Angular momentum of the whole walker about a world point, kg m²/s (stance foot at
    /// `stance_foot`, fixed).
    pub fn angular_momentum_about(
        &self,
        x: &CompassState,
        stance_foot: Vector2<f64>,
        about: Vector2<f64>,
    ) -> f64 {
        let p = self.points(x, stance_foot);
        let v = self.mass_velocities(x);
        let m = [
            self.params.leg_mass_kg,
            self.params.hip_mass_kg,
            self.params.leg_mass_kg,
        ];
        let r = [p.stance_mass, p.hip, p.swing_mass];
        (0..3)
            .map(|i| {
                let d = r[i] - about;
                m[i] * (d.x * v[i].y - d.y * v[i].x)
            })
            .sum()
    }

    /// Angular momentum of one leg's point mass about the hip, with absolute velocities
    /// (stance foot fixed), kg m²/s. `stance = true` for the stance leg.
    ///
    /// For the leg that leaves the ground at an impact this is conserved across the impact:
    /// the only impulse on it acts at the hip.
    pub fn leg_momentum_about_hip(&self, x: &CompassState, stance: bool) -> f64 {
        let p = self.points(x, Vector2::zeros());
        let v = self.mass_velocities(x);
        let (r, v) = if stance {
            (p.stance_mass, v[0])
        } else {
            (p.swing_mass, v[2])
        };
        let d = r - p.hip;
        self.params.leg_mass_kg * (d.x * v.y - d.y * v.x)
    }

    /// Kinetic energy ½ q̇ᵀ M q̇, J.
    pub fn kinetic_energy_j(&self, x: &CompassState) -> f64 {
        let dq = Vector2::new(x[1], x[3]);
        0.5 * dq.dot(&(self.mass_matrix(x[0], x[2]) * dq))
    }

    /// The non-trivial heel-strike branch q1 + q2 + 2ψ.
    #[inline]
    pub fn strike_function(&self, x: &CompassState) -> f64 {
        x[0] + x[2] + 2.0 * self.params.slope_rad
    }

    /// The lecture's normal of Γ± at x: ∇[cos(q1+ψ) − cos(q2+ψ)]
    /// = (−sin(q1+ψ), 0, sin(q2+ψ), 0).
    pub fn lecture_guard_normal(&self, x: &CompassState) -> CompassState {
        let psi = self.params.slope_rad;
        Vector4::new(-(x[0] + psi).sin(), 0.0, (x[2] + psi).sin(), 0.0)
    }

    /// Swing-foot height above the slope, m (`l [cos(q1+ψ) − cos(q2+ψ)]`).
    pub fn swing_foot_height_m(&self, x: &CompassState) -> f64 {
        let psi = self.params.slope_rad;
        self.params.leg_length_m() * ((x[0] + psi).cos() - (x[2] + psi).cos())
    }
}

impl HybridSystem<4> for CompassBiped {
    #[inline]
    fn field(&self, _t_s: f64, x: &CompassState) -> CompassState {
        let (a1, a2) = accelerations_f64(&self.coeffs, x, [0.0; 2]);
        Vector4::new(x[1], a1, x[3], a2)
    }

    fn field_jacobian(&self, _t_s: f64, x: &CompassState) -> SMatrix<f64, 4, 4> {
        let c = self.coeffs;
        jacobian(
            |v: &[Dual64; 4]| {
                let zero = Dual64::from(0.0);
                let (a1, a2) = accelerations_u(&c, v[0], v[1], v[2], v[3], zero);
                [v[1], a1, v[3], a2]
            },
            x,
        )
    }

    fn guards(&self) -> &[GuardInfo] {
        &GUARDS
    }

    #[inline]
    fn guard(&self, i: usize, x: &CompassState) -> f64 {
        match i {
            HEEL_STRIKE => self.strike_function(x),
            // The fall guard runs after every step: the `libm` crate's cos, inlined.
            _ => libm::cos(x[0] + self.params.slope_rad),
        }
    }

    fn guard_gradient(&self, i: usize, x: &CompassState) -> CompassState {
        match i {
            HEEL_STRIKE => Vector4::new(1.0, 0.0, 1.0, 0.0),
            _ => Vector4::new(-(x[0] + self.params.slope_rad).sin(), 0.0, 0.0, 0.0),
        }
    }

    #[inline]
    fn guard_enabled(&self, i: usize, x: &CompassState) -> bool {
        match i {
            // Only once the swing foot is ahead of the stance foot.
            HEEL_STRIKE => x[2] > x[0],
            _ => true,
        }
    }

    fn reset(&self, _i: usize, x: &CompassState) -> CompassState {
        let f2 = self.impact_velocity_map(x[0], x[2]);
        let v = f2 * Vector2::new(x[1], x[3]);
        Vector4::new(x[2], v[0], x[0], v[1])
    }

    fn reset_jacobian(&self, _i: usize, x: &CompassState) -> SMatrix<f64, 4, 4> {
        let p = self.params;
        jacobian(
            |v: &[Dual64; 4]| {
                let f2 = impact_velocity_matrix(&p, v[0], v[2]);
                [
                    v[2],
                    f2[0][0] * v[1] + f2[0][1] * v[3],
                    v[0],
                    f2[1][0] * v[1] + f2[1][1] * v[3],
                ]
            },
            x,
        )
    }
}

/// The compass biped with a hip torque u (N·m) between the legs: the actuated compass. Its
/// guards and impacts are the passive walker's; with u = 0 the field is the passive one.
impl crate::dynamics::ControlledField<4, 1> for CompassBiped {
    fn field_u(&self, _t_s: f64, x: &CompassState, u: &nalgebra::SVector<f64, 1>) -> CompassState {
        let tau = [u[0] * HIP_TORQUE_INPUT[0], u[0] * HIP_TORQUE_INPUT[1]];
        let (a1, a2) = accelerations_f64(&self.coeffs, x, tau);
        Vector4::new(x[1], a1, x[3], a2)
    }

    fn field_u_jacobians(
        &self,
        _t_s: f64,
        x: &CompassState,
        u: &nalgebra::SVector<f64, 1>,
    ) -> (SMatrix<f64, 4, 4>, SMatrix<f64, 4, 1>) {
        let c = self.coeffs;
        let xu = nalgebra::SVector::<f64, 5>::new(x[0], x[1], x[2], x[3], u[0]);
        let j = jacobian(
            |v: &[Dual64; 5]| {
                let (a1, a2) = accelerations_u(&c, v[0], v[1], v[2], v[3], v[4]);
                [v[1], a1, v[3], a2]
            },
            &xu,
        );
        (
            j.fixed_view::<4, 4>(0, 0).into_owned(),
            j.fixed_view::<4, 1>(0, 4).into_owned(),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The hot path (libm's sines) and the dual-number route of the exact Jacobians (the C
    /// library's, through num-dual) give the same accelerations to rounding, over states far
    /// outside a gait's (|q| up to 3 rad, where libm reduces the argument) and with a torque.
    #[test]
    fn the_libm_field_is_the_dual_routes_field() {
        let model = CompassBiped::new(CompassParams::default()).expect("valid");
        let c = model.coefficients();
        let mut worst: f64 = 0.0;
        for i in 0..2000 {
            let t = i as f64;
            let x = Vector4::new(
                3.0 * (0.37 * t).sin(),
                4.0 * (0.71 * t).cos(),
                3.0 * (1.13 * t).sin(),
                4.0 * (0.29 * t).cos(),
            );
            let u = 2.0 * (0.53 * t).sin();
            let tau = [u * HIP_TORQUE_INPUT[0], u * HIP_TORQUE_INPUT[1]];
            let fast = accelerations_f64(c, &x, tau);
            let dual = accelerations_u(c, x[0], x[1], x[2], x[3], u);
            for (a, b) in [(fast.0, dual.0), (fast.1, dual.1)] {
                worst = worst.max((a - b).abs() / b.abs().max(1.0));
            }
        }
        assert!(worst < 1e-13, "worst relative difference {worst:e}");
    }
}
