//! The devil stick (lecture 7, "Perpetual rotations of a devil stick"): a centre stick driven by
//! the force of a hand stick that rolls on it without slipping.
//!
//! State `x = (r, θ, φ, ṙ, θ̇, φ̇)`: (r, θ) are polar coordinates of the centre stick's centre
//! of mass (m, rad; θ from the horizontal, so the height is r sin θ), φ is the stick's angle to
//! the horizontal (rad). Inputs `u = (Ft, Fn)` (N): the hand's force along and normal to the
//! stick, applied at the contact point d(φ) = −ρφ + d0 along the stick from its centre of mass
//! (ρ: hand-stick radius; d0: contact point at φ = 0). The lecture's equations:
//!
//! ```text
//! r̈ = r θ̇² − g sin θ + (cos(θ−φ) Ft + sin(θ−φ) Fn)/m
//! θ̈ = −2 ṙ θ̇ / r − g cos θ / r + (−sin(θ−φ) Ft + cos(θ−φ) Fn)/(r m)
//! φ̈ = d(φ) Fn / J
//! ```
//!
//! The hand rolls along the stick as φ grows, so once per revolution it has to re-grip: guard 0
//! ("contact reset") fires when φ reaches 2π and resets φ → φ − 2π, θ → θ − 2π (the same
//! configuration; the contact point jumps back to d0, positions and velocities are continuous).
//! This is a reset chosen by the controller, not an impact; it is still a guard + reset of the
//! hybrid core, so saltation matrices and monodromies apply unchanged.
//!
//! Terminal guards mark a dropped stick: the centre of mass leaves the hand's reach
//! (r > `reach_m`), comes near the pole of the polar coordinates (r < `min_radius_m`), or the
//! stick stops spinning forwards (φ̇ < `min_spin_rad_s`).
//!
//! A row annihilating the input matrix (used for the reduced dynamics) is
//! b⊥ = [d sin(θ−φ), d r cos(θ−φ), −J/m] (the reference's row times d, regular at d = 0).
//!
//! Field Jacobians are exact (forward-mode AD of the same generic code).

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualNum};

use crate::dynamics::autodiff::jacobian;
use crate::dynamics::{ControlledField, CrossingDirection, GuardInfo, GuardKind, HybridSystem};

/// State `(r, θ, φ, ṙ, θ̇, φ̇)`, m, rad, rad, m/s, rad/s, rad/s.
pub type StickState = SVector<f64, 6>;
/// Input `(Ft, Fn)`, N.
pub type StickInput = SVector<f64, 2>;

/// Index of the contact-reset guard (φ = 2π).
pub const CONTACT_RESET: usize = 0;
/// Index of the "out of reach" drop guard.
pub const OUT_OF_REACH: usize = 1;
/// Index of the "at the pole" drop guard.
pub const AT_POLE: usize = 2;
/// Index of the "stalled" drop guard.
pub const STALLED: usize = 3;

const GUARDS: [GuardInfo; 4] = [
    GuardInfo {
        name: "contact reset",
        direction: CrossingDirection::Increasing,
        kind: GuardKind::Reset,
    },
    GuardInfo {
        name: "dropped: the stick left the hand's reach",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
    GuardInfo {
        name: "dropped: the centre of mass reached the pole of the polar coordinates",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
    GuardInfo {
        name: "dropped: the stick stopped spinning",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
];

/// Physical parameters of the devil stick.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct StickParams {
    /// Mass of the centre stick, kg. Default 0.2 (real sticks: 0.1–0.3 kg). Must be > 0.
    pub mass_kg: f64,
    /// Length of the centre stick, m. Default 0.7 (real sticks: 0.6–0.7 m). Must be > 0.
    pub length_m: f64,
    /// Radius ρ of the hand stick, m. Default 0.01. Must be > 0.
    pub hand_radius_m: f64,
    /// Friction coefficient μ of the rolling contact (|Ft| ≤ μ Fn). Default 0.6 (silicone-covered
    /// hand stick on a taped centre stick). Must be > 0.
    pub friction_coeff: f64,
    /// Gravitational acceleration, m/s². Default 9.81. Must be > 0.
    pub gravity_m_s2: f64,
    /// The stick is dropped when its centre of mass is farther than this from the pole, m.
    /// Default 0.5. Must be > `min_radius_m`.
    pub reach_m: f64,
    /// ... or nearer than this, m. Default 0.005. Must be > 0.
    pub min_radius_m: f64,
    /// ... or when φ̇ falls below this, rad/s. Default 1. Must be > 0.
    pub min_spin_rad_s: f64,
}

impl Default for StickParams {
    fn default() -> Self {
        Self {
            mass_kg: 0.2,
            length_m: 0.7,
            hand_radius_m: 0.01,
            friction_coeff: 0.6,
            gravity_m_s2: 9.81,
            reach_m: 0.5,
            min_radius_m: 0.005,
            min_spin_rad_s: 1.0,
        }
    }
}

/// An invalid devil-stick parameter.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("devil stick parameter {field} = {value} is invalid: it must be {allowed}")]
pub struct StickParamError {
    /// Parameter name.
    pub field: &'static str,
    /// The value given.
    pub value: f64,
    /// The allowed range, in words.
    pub allowed: &'static str,
}

impl StickParams {
    /// J = m L²/12 (a uniform rod), kg·m².
    pub fn inertia_kg_m2(&self) -> f64 {
        self.mass_kg * self.length_m * self.length_m / 12.0
    }

    /// Checks every parameter; the first violation is returned.
    pub fn validate(&self) -> Result<(), StickParamError> {
        let checks: [(&'static str, f64, bool, &'static str); 8] = [
            ("mass_kg", self.mass_kg, self.mass_kg > 0.0, "> 0 kg"),
            ("length_m", self.length_m, self.length_m > 0.0, "> 0 m"),
            (
                "hand_radius_m",
                self.hand_radius_m,
                self.hand_radius_m > 0.0 && self.hand_radius_m < self.length_m,
                "> 0 m and shorter than the stick",
            ),
            (
                "friction_coeff",
                self.friction_coeff,
                self.friction_coeff > 0.0,
                "> 0",
            ),
            (
                "gravity_m_s2",
                self.gravity_m_s2,
                self.gravity_m_s2 > 0.0,
                "> 0 m/s^2",
            ),
            (
                "min_radius_m",
                self.min_radius_m,
                self.min_radius_m > 0.0,
                "> 0 m",
            ),
            (
                "reach_m",
                self.reach_m,
                self.reach_m > self.min_radius_m,
                "> min_radius_m",
            ),
            (
                "min_spin_rad_s",
                self.min_spin_rad_s,
                self.min_spin_rad_s > 0.0,
                "> 0 rad/s",
            ),
        ];
        for (field, value, ok, allowed) in checks {
            if !value.is_finite() || !ok {
                return Err(StickParamError {
                    field,
                    value,
                    allowed,
                });
            }
        }
        Ok(())
    }
}

/// The devil stick with a fixed d0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DevilStick {
    /// Physical parameters.
    pub params: StickParams,
    /// Contact point at φ = 0 (after each reset), m along the stick from its centre of mass.
    pub contact_offset_m: f64,
}

/// The accelerations' affine form in the input, q̈ = a0(x) + B(x) u: (a0, B) with rows
/// (r̈, θ̈, φ̈) and B's columns (Ft, Fn), for any scalar type (one set of sines and cosines for
/// both: the partial feedback linearization needs a0 and B, not three evaluations).
#[inline]
pub fn acceleration_parts<T: DualNum<Primitive = f64> + Copy>(
    p: &StickParams,
    d0_m: f64,
    x: &[T; 6],
) -> ([T; 3], [[T; 2]; 3]) {
    let (r, th, ph, dr, dth) = (x[0], x[1], x[2], x[3], x[4]);
    let m = p.mass_kg;
    let g = p.gravity_m_s2;
    let (s, c) = (th - ph).sin_cos();
    let (sth, cth) = th.sin_cos();
    let d = -ph * p.hand_radius_m + d0_m;
    let inv_r = r.recip();
    let drift = [
        r * dth * dth - sth * g,
        -(dr * dth * 2.0 + cth * g) * inv_r,
        T::zero(),
    ];
    let inv_rm = inv_r / m;
    let input = [
        [c / m, s / m],
        [-s * inv_rm, c * inv_rm],
        [T::zero(), d / p.inertia_kg_m2()],
    ];
    (drift, input)
}

/// Accelerations (r̈, θ̈, φ̈) for any scalar type (f64 or dual numbers): a0 + B u of
/// [`acceleration_parts`].
#[inline]
pub fn accelerations<T: DualNum<Primitive = f64> + Copy>(
    p: &StickParams,
    d0_m: f64,
    x: &[T; 6],
    u: &[T; 2],
) -> [T; 3] {
    let (a0, b) = acceleration_parts(p, d0_m, x);
    core::array::from_fn(|i| a0[i] + b[i][0] * u[0] + b[i][1] * u[1])
}

impl DevilStick {
    /// A validated model.
    pub fn new(params: StickParams, contact_offset_m: f64) -> Result<Self, StickParamError> {
        params.validate()?;
        let half = 0.5 * params.length_m;
        if !contact_offset_m.is_finite()
            || contact_offset_m > half
            || contact_offset_m - 2.0 * std::f64::consts::PI * params.hand_radius_m < -half
        {
            return Err(StickParamError {
                field: "contact_offset_m",
                value: contact_offset_m,
                allowed: "such that the contact point d0 − ρφ stays on the stick for φ in [0, 2π]",
            });
        }
        Ok(Self {
            params,
            contact_offset_m,
        })
    }

    /// Contact point d(φ) = −ρφ + d0, m.
    pub fn contact_point_m(&self, phi_rad: f64) -> f64 {
        -self.params.hand_radius_m * phi_rad + self.contact_offset_m
    }

    /// Forces (Ft, Fn) that produce the accelerations `acc` = (r̈, θ̈) at x (the r and θ
    /// equations solved for the input; the φ equation is then a constraint on φ̈).
    pub fn forces_for(&self, x: &StickState, ddr: f64, ddth: f64) -> StickInput {
        let (r, th, ph, dr, dth) = (x[0], x[1], x[2], x[3], x[4]);
        let g = self.params.gravity_m_s2;
        let m = self.params.mass_kg;
        let a_r = ddr - r * dth * dth + g * th.sin();
        let a_t = r * ddth + 2.0 * dr * dth + g * th.cos();
        let (s, c) = (th - ph).sin_cos();
        StickInput::new(m * (c * a_r - s * a_t), m * (s * a_r + c * a_t))
    }

    /// Cartesian points for drawing: (centre of mass, stick end at +L/2, end at −L/2, contact
    /// point, hand-stick centre), m.
    pub fn points(&self, x: &StickState) -> [[f64; 2]; 5] {
        let (r, th, ph) = (x[0], x[1], x[2]);
        let com = [r * th.cos(), r * th.sin()];
        let (s, c) = ph.sin_cos();
        let half = 0.5 * self.params.length_m;
        let d = self.contact_point_m(ph);
        let rho = self.params.hand_radius_m;
        let contact = [com[0] + d * c, com[1] + d * s];
        // The hand pushes along +n = (−sin φ, cos φ): it sits on the −n side.
        let hand = [contact[0] + rho * s, contact[1] - rho * c];
        [
            com,
            [com[0] + half * c, com[1] + half * s],
            [com[0] - half * c, com[1] - half * s],
            contact,
            hand,
        ]
    }

    /// Kinetic + potential energy, J.
    pub fn energy_j(&self, x: &StickState) -> f64 {
        let p = &self.params;
        let v2 = x[3] * x[3] + x[0] * x[0] * x[4] * x[4];
        0.5 * p.mass_kg * v2
            + 0.5 * p.inertia_kg_m2() * x[5] * x[5]
            + p.mass_kg * p.gravity_m_s2 * x[0] * x[1].sin()
    }
}

#[inline]
fn field_generic<T: DualNum<Primitive = f64> + Copy>(
    p: &StickParams,
    d0: f64,
    x: &[T; 6],
    u: &[T; 2],
) -> [T; 6] {
    let [a, b, c] = accelerations(p, d0, x, u);
    [x[3], x[4], x[5], a, b, c]
}

impl ControlledField<6, 2> for DevilStick {
    #[inline]
    fn field_u(&self, _t_s: f64, x: &StickState, u: &StickInput) -> StickState {
        let xa: [f64; 6] = (*x).into();
        let ua: [f64; 2] = (*u).into();
        StickState::from(field_generic(&self.params, self.contact_offset_m, &xa, &ua))
    }

    fn field_u_jacobians(
        &self,
        _t_s: f64,
        x: &StickState,
        u: &StickInput,
    ) -> (SMatrix<f64, 6, 6>, SMatrix<f64, 6, 2>) {
        let (p, d0) = (self.params, self.contact_offset_m);
        let mut xu = SVector::<f64, 8>::zeros();
        xu.fixed_rows_mut::<6>(0).copy_from(x);
        xu.fixed_rows_mut::<2>(6).copy_from(u);
        let j = jacobian(
            |v: &[Dual64; 8]| {
                let xs: [Dual64; 6] = core::array::from_fn(|i| v[i]);
                field_generic(&p, d0, &xs, &[v[6], v[7]])
            },
            &xu,
        );
        (
            j.fixed_columns::<6>(0).into(),
            j.fixed_columns::<2>(6).into(),
        )
    }
}

impl HybridSystem<6> for DevilStick {
    /// The field with the hand away (u = 0): free flight.
    fn field(&self, t_s: f64, x: &StickState) -> StickState {
        self.field_u(t_s, x, &StickInput::zeros())
    }
    fn field_jacobian(&self, t_s: f64, x: &StickState) -> SMatrix<f64, 6, 6> {
        self.field_u_jacobians(t_s, x, &StickInput::zeros()).0
    }
    fn guards(&self) -> &[GuardInfo] {
        &GUARDS
    }
    fn guard(&self, i: usize, x: &StickState) -> f64 {
        let p = &self.params;
        match i {
            CONTACT_RESET => x[2] - 2.0 * std::f64::consts::PI,
            OUT_OF_REACH => p.reach_m - x[0],
            AT_POLE => x[0] - p.min_radius_m,
            _ => x[5] - p.min_spin_rad_s,
        }
    }
    fn guard_gradient(&self, i: usize, _x: &StickState) -> StickState {
        let mut n = StickState::zeros();
        match i {
            CONTACT_RESET => n[2] = 1.0,
            OUT_OF_REACH => n[0] = -1.0,
            AT_POLE => n[0] = 1.0,
            _ => n[5] = 1.0,
        }
        n
    }
    fn reset(&self, _i: usize, x: &StickState) -> StickState {
        let mut y = *x;
        y[1] -= 2.0 * std::f64::consts::PI;
        y[2] -= 2.0 * std::f64::consts::PI;
        y
    }
    fn reset_jacobian(&self, _i: usize, _x: &StickState) -> SMatrix<f64, 6, 6> {
        SMatrix::identity()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> DevilStick {
        DevilStick::new(StickParams::default(), 0.02).unwrap()
    }

    #[test]
    fn jacobians_match_central_differences() {
        let m = model();
        let x = StickState::new(0.12, -1.1, 0.4, 0.3, 11.0, 12.5);
        let u = StickInput::new(0.3, 2.1);
        let (fx, fu) = m.field_u_jacobians(0.0, &x, &u);
        for j in 0..6 {
            let h = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[j] += h;
            xm[j] -= h;
            let fd = (m.field_u(0.0, &xp, &u) - m.field_u(0.0, &xm, &u)) / (2.0 * h);
            assert!((fd - fx.column(j)).norm() < 1e-6 * (1.0 + fd.norm()));
        }
        for j in 0..2 {
            let h = 1e-6;
            let (mut up, mut um) = (u, u);
            up[j] += h;
            um[j] -= h;
            let fd = (m.field_u(0.0, &x, &up) - m.field_u(0.0, &x, &um)) / (2.0 * h);
            assert!((fd - fu.column(j)).norm() < 1e-7 * (1.0 + fd.norm()));
        }
    }

    #[test]
    fn forces_for_inverts_the_r_theta_equations() {
        let m = model();
        let x = StickState::new(0.12, -1.1, 0.4, 0.3, 11.0, 12.5);
        let u = m.forces_for(&x, 1.5, -3.0);
        let f = m.field_u(0.0, &x, &u);
        assert!((f[3] - 1.5).abs() < 1e-12 && (f[4] + 3.0).abs() < 1e-12);
    }

    #[test]
    fn annihilator_kills_the_input() {
        // b⊥ B = 0 with b⊥ = [d sin(θ−φ), d r cos(θ−φ), −J/m].
        let m = model();
        let x = StickState::new(0.12, -1.1, 0.4, 0.3, 11.0, 12.5);
        let (_, fu) = m.field_u_jacobians(0.0, &x, &StickInput::zeros());
        let d = m.contact_point_m(x[2]);
        let p = m.params;
        let b = [
            d * (x[1] - x[2]).sin(),
            d * x[0] * (x[1] - x[2]).cos(),
            -p.inertia_kg_m2() / p.mass_kg,
        ];
        for j in 0..2 {
            let v = b[0] * fu[(3, j)] + b[1] * fu[(4, j)] + b[2] * fu[(5, j)];
            assert!(v.abs() < 1e-14, "{v}");
        }
    }

    #[test]
    fn free_flight_conserves_energy_and_bad_params_are_refused() {
        use crate::dynamics::{HybridSim, SimOptions};
        let m = model();
        let x0 = StickState::new(0.2, 0.3, 0.1, 0.5, 2.0, 3.0);
        let mut sim = HybridSim::new(&m, 0.0, x0, SimOptions::with_tol(1e-12)).unwrap();
        let e0 = m.energy_j(&x0);
        let _ = sim.advance(0.05);
        assert!((m.energy_j(sim.state()) - e0).abs() < 1e-10);
        let bad = StickParams {
            mass_kg: -1.0,
            ..StickParams::default()
        };
        assert!(DevilStick::new(bad, 0.0).is_err());
        assert!(DevilStick::new(StickParams::default(), 0.36).is_err());
        assert!(DevilStick::new(StickParams::default(), f64::NAN).is_err());
    }
}
