//! A ball bouncing on a table that moves up and down as s(t) = A sin ωt (Holmes 1982; the
//! vibrating-table example of Guckenheimer & Holmes, §2.4): in flight ÿ = −g; when the ball
//! meets the table moving towards it, v⁺ = −e v⁻ + (1 + e) ṡ (Newton's restitution law in the
//! table's frame). The state is x = (y, v, θ) with the table's phase θ = ωt (kept in
//! [−π/2, 3π/2) at each impact: [`wrap`]), so the system is autonomous and its cycles are fixed points of the impact
//! map on the section {y = s(θ)} with coordinates z = (θ, v).
//!
//! The period-n cycle (one impact per n periods of the table) is known in closed form: the
//! flight lasts T = 2πn/ω and starts and ends at the same phase, so v* = gT/2 and
//! cos θ* = (1 − e) g T / (2 (1 + e) A ω); the impact map's Jacobian there has determinant e²
//! and trace 1 + e² − (1 + e)² A ω² sin θ* / g ([`closed_form`]).

use nalgebra::{Matrix2, Matrix2x3, Matrix3, Matrix3x2, Vector2, Vector3};

use crate::dynamics::{CrossingDirection, GuardInfo, GuardKind, HybridSystem};
use crate::methods::poincare::Section;

/// State (y, v, θ): the ball's height (m), its velocity (m/s) and the table's phase (rad).
pub type BallState = Vector3<f64>;

/// The ball and its table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallParams {
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Coefficient of restitution e (0 < e ≤ 1).
    pub restitution: f64,
    /// The table's amplitude A, m.
    pub amplitude_m: f64,
    /// The table's frequency f (ω = 2πf), Hz.
    pub frequency_hz: f64,
}

impl Default for BallParams {
    /// g = 9.81 m/s², e = 0.5, a table at 5 Hz with A = 12.5 mm: the period-1 bounce is
    /// stable (it appears at A = 10.4 mm and doubles its period at 15.2 mm).
    fn default() -> Self {
        Self {
            gravity_m_s2: 9.81,
            restitution: 0.5,
            amplitude_m: 0.0125,
            frequency_hz: 5.0,
        }
    }
}

impl BallParams {
    /// Each number as `[ball]` names it, its value, whether it is allowed and what is.
    pub fn fields(&self) -> [(&'static str, f64, bool, &'static str); 4] {
        let within = |v: f64, hi: f64| v.is_finite() && v > 0.0 && v <= hi;
        [
            (
                "gravity_m_s2",
                self.gravity_m_s2,
                within(self.gravity_m_s2, 100.0),
                "in (0, 100] m/s²",
            ),
            (
                "restitution",
                self.restitution,
                within(self.restitution, 1.0),
                "in (0, 1] (at 0 the ball would stay on the table)",
            ),
            (
                "amplitude_m",
                self.amplitude_m,
                within(self.amplitude_m, 1.0),
                "in (0, 1] m",
            ),
            (
                "frequency_hz",
                self.frequency_hz,
                within(self.frequency_hz, 1000.0),
                "in (0, 1000] Hz",
            ),
        ]
    }

    /// What is wrong with these numbers, if anything (the first refused, by its file name).
    pub fn check(&self) -> Result<(), String> {
        match self.fields().into_iter().find(|f| !f.2) {
            Some((key, v, _, allowed)) => Err(format!("ball.{key} must be {allowed}, got {v}")),
            None => Ok(()),
        }
    }

    /// The table's angular frequency ω = 2πf, rad/s.
    pub fn omega_rad_s(&self) -> f64 {
        std::f64::consts::TAU * self.frequency_hz
    }

    /// The table's height s(θ), m.
    pub fn table_m(&self, phase_rad: f64) -> f64 {
        self.amplitude_m * phase_rad.sin()
    }

    /// The table's velocity ṡ(θ), m/s.
    pub fn table_velocity_m_s(&self, phase_rad: f64) -> f64 {
        self.amplitude_m * self.omega_rad_s() * phase_rad.cos()
    }
}

/// The period-n bounce in closed form, and its impact map's Jacobian.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosedForm {
    /// The flight time T = 2πn/ω, s.
    pub flight_s: f64,
    /// The impact phase θ* (the root born stable at the fold, sin θ* ≥ 0), rad.
    pub phase_rad: f64,
    /// The take-off velocity v* = gT/2, m/s.
    pub velocity_m_s: f64,
    /// The Jacobian of the impact map in (θ, v) at the cycle.
    pub jacobian: Matrix2<f64>,
    /// The smallest amplitude with a period-n bounce (the fold, cos θ* = 1), m.
    pub fold_amplitude_m: f64,
    /// The amplitude where it doubles its period (a multiplier −1), m.
    pub doubling_amplitude_m: f64,
}

/// The period-`n` bounce of `p` in closed form; `None` below the fold amplitude.
pub fn closed_form(p: &BallParams, n: usize) -> Option<ClosedForm> {
    let (g, e, a, w) = (
        p.gravity_m_s2,
        p.restitution,
        p.amplitude_m,
        p.omega_rad_s(),
    );
    let flight_s = std::f64::consts::TAU * n as f64 / w;
    // The table's velocity at impact: (1 + e) ṡ = (1 − e) g T / 2.
    let c = (1.0 - e) * g * flight_s / (2.0 * (1.0 + e));
    let cos = c / (a * w);
    if !(-1.0..=1.0).contains(&cos) {
        return None;
    }
    let phase_rad = cos.acos();
    // The table's acceleration (sign reversed) at impact, A ω² sin θ*.
    let s = a * w * w * phase_rad.sin();
    // The impact map (θ, v) ↦ (θ', v'): dθ'/dθ = 1, dθ'/dv = ω (1 + e)/g, dv'/dθ =
    // −(1 + e) s/ω, dv'/dv = e² − (1 + e)² s/g.
    let jacobian = Matrix2::new(
        1.0,
        w * (1.0 + e) / g,
        -(1.0 + e) * s / w,
        e * e - (1.0 + e) * (1.0 + e) * s / g,
    );
    let s_doubling = 2.0 * g * (1.0 + e * e) / ((1.0 + e) * (1.0 + e));
    Some(ClosedForm {
        flight_s,
        phase_rad,
        velocity_m_s: g * flight_s / 2.0,
        jacobian,
        fold_amplitude_m: c / w,
        doubling_amplitude_m: (s_doubling / (w * w)).hypot(c / w),
    })
}

/// The phase counted in [−π/2, 3π/2): the bounce's θ* (in [0, π]) and the saddle's near the
/// fold (just below 0) lie away from the cut, so the impact map is smooth where Newton and the
/// continuation walk.
pub fn wrap(phase_rad: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, TAU};
    (phase_rad + FRAC_PI_2).rem_euclid(TAU) - FRAC_PI_2
}

const GUARDS: [GuardInfo; 1] = [GuardInfo {
    name: "impact",
    direction: CrossingDirection::Decreasing,
    kind: GuardKind::Reset,
}];

/// The ball on its table as a hybrid system.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BallSystem {
    /// Its numbers.
    pub params: BallParams,
}

impl HybridSystem<3> for BallSystem {
    fn field(&self, _t: f64, x: &BallState) -> BallState {
        Vector3::new(x[1], -self.params.gravity_m_s2, self.params.omega_rad_s())
    }
    fn field_jacobian(&self, _t: f64, _x: &BallState) -> Matrix3<f64> {
        let mut j = Matrix3::zeros();
        j[(0, 1)] = 1.0;
        j
    }
    fn guards(&self) -> &[GuardInfo] {
        &GUARDS
    }
    /// The gap between the ball and the table, m.
    fn guard(&self, _i: usize, x: &BallState) -> f64 {
        x[0] - self.params.table_m(x[2])
    }
    fn guard_gradient(&self, _i: usize, x: &BallState) -> BallState {
        Vector3::new(1.0, 0.0, -self.params.amplitude_m * x[2].cos())
    }
    /// Only a ball coming down on the table relative to it strikes it.
    fn guard_enabled(&self, _i: usize, x: &BallState) -> bool {
        x[1] < self.params.table_velocity_m_s(x[2])
    }
    /// v⁺ = −e v⁻ + (1 + e) ṡ; the phase back into [−π/2, 3π/2).
    fn reset(&self, _i: usize, x: &BallState) -> BallState {
        let e = self.params.restitution;
        let v = -e * x[1] + (1.0 + e) * self.params.table_velocity_m_s(x[2]);
        Vector3::new(x[0], v, wrap(x[2]))
    }
    fn reset_jacobian(&self, _i: usize, x: &BallState) -> Matrix3<f64> {
        let p = &self.params;
        let e = p.restitution;
        let mut j = Matrix3::identity();
        j[(1, 1)] = -e;
        j[(1, 2)] = -(1.0 + e) * p.amplitude_m * p.omega_rad_s() * x[2].sin();
        j
    }
}

/// The section just after an impact, {y = s(θ)}, with coordinates z = (θ, v).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AfterImpact {
    /// The table it lies on.
    pub params: BallParams,
}

impl Section<3, 2> for AfterImpact {
    fn lift(&self, z: &Vector2<f64>) -> BallState {
        Vector3::new(self.params.table_m(z[0]), z[1], z[0])
    }
    fn coords(&self, x: &BallState) -> Vector2<f64> {
        Vector2::new(x[2], x[1])
    }
    fn lift_jacobian(&self, z: &Vector2<f64>) -> Matrix3x2<f64> {
        Matrix3x2::new(
            self.params.amplitude_m * z[0].cos(),
            0.0,
            0.0,
            1.0,
            1.0,
            0.0,
        )
    }
    fn coords_jacobian(&self, _x: &BallState) -> Matrix2x3<f64> {
        Matrix2x3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0)
    }
}

/// The next impact from z = (θ, v) just after one, without integrating: the flight is a
/// parabola, so the impact time is the first root τ > 0 of s(θ) + v τ − g τ²/2 = s(θ + ωτ)
/// with the ball approaching, found by scanning in steps of a fiftieth of the table's period
/// and bisecting (the second route the simulated return is checked against). `None` if there
/// is no impact within `max_time_s`.
pub fn exact_return(
    p: &BallParams,
    z: &Vector2<f64>,
    max_time_s: f64,
) -> Option<(f64, Vector2<f64>)> {
    let (g, w) = (p.gravity_m_s2, p.omega_rad_s());
    let (th, v) = (z[0], z[1]);
    let gap = |tau: f64| p.table_m(th) + v * tau - 0.5 * g * tau * tau - p.table_m(th + w * tau);
    let dt = std::f64::consts::TAU / w / 50.0;
    let mut a = 1e-9 * dt;
    let mut ga = gap(a);
    while a < max_time_s {
        let b = a + dt;
        let gb = gap(b);
        if ga > 0.0 && gb <= 0.0 {
            let (mut lo, mut hi) = (a, b);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if gap(mid) > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
                if hi - lo <= 1e-15 * hi {
                    break;
                }
            }
            let tau = 0.5 * (lo + hi);
            let phase = th + w * tau;
            let v_minus = v - g * tau;
            let e = p.restitution;
            let v_plus = -e * v_minus + (1.0 + e) * p.table_velocity_m_s(phase);
            return Some((tau, Vector2::new(wrap(phase), v_plus)));
        }
        a = b;
        ga = gb;
    }
    None
}
