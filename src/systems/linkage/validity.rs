//! The physical checks of a passive linkage's cycle (see [`crate::methods::contact`]), from the
//! derived model: the contact force is the whole linkage's momentum balance,
//! F = Σ_p m_p a_p + (0, M g), each mass point's acceleration from its chain
//! (a_p = Σ_j w_j ⊗ (d′(q_j) q̈_j − d(q_j) q̇_j²)) and q̈ from the equations of motion; the
//! trailing foot's liftoff velocity is the strike guard's rate at x*(0+) where the foot that
//! strikes next starts on the slope (a biped: the legs swap), and is not checked where it does
//! not (a rimless wheel's next spoke is another than the one that leaves). The test compares
//! the compass linkage with the hand-written compass's checks.

use nalgebra::SVector;

use super::hybrid::{FOOT_STRIKE, LinkageSystem};
use super::model::LinkageModel;
use crate::dynamics::HybridSystem;
use crate::methods::contact::{Validity, check_arc};

/// How close to the slope the next strike's foot must start for it to be the trailing foot, m.
const ON_SLOPE_M: f64 = 1e-7;

/// The force of the ground on the contact, world frame, N, at (q, q̇, q̈).
pub fn contact_force_n<const N: usize>(
    model: &LinkageModel,
    q: &[f64; N],
    dq: &[f64; N],
    ddq: &[f64; N],
) -> [f64; 2] {
    let mut f = [0.0, model.total_mass_kg() * model.gravity_m_s2()];
    for (m, chain) in model.mass_points() {
        for &(j, [a, b]) in chain {
            // d(q) = (−sin q, cos q), d′(q) = (−cos q, −sin q); the point is a d + b i d.
            let (s, c) = q[j].sin_cos();
            let (d, dp) = ([-s, c], [-c, -s]);
            let w2 = dq[j] * dq[j];
            let ax = (dp[0] * a - dp[1] * b) * ddq[j] - (d[0] * a - d[1] * b) * w2;
            let ay = (dp[1] * a + dp[0] * b) * ddq[j] - (d[1] * a + d[0] * b) * w2;
            f[0] += m * ax;
            f[1] += m * ay;
        }
    }
    f
}

/// Checks the passive cycle through `x0` = x*(0+) of period `period_s`.
pub fn check<const N: usize, const S: usize>(
    sys: &LinkageSystem<N>,
    x0: &SVector<f64, S>,
    period_s: f64,
    friction_coeff: Option<f64>,
) -> Validity
where
    LinkageSystem<N>: HybridSystem<S>,
{
    let liftoff = (sys.guard(FOOT_STRIKE, x0).abs() < ON_SLOPE_M)
        .then(|| sys.guard_gradient(FOOT_STRIKE, x0).dot(&sys.field(0.0, x0)));
    check_arc(
        sys,
        x0,
        period_s,
        sys.slope_rad(),
        liftoff,
        friction_coeff,
        |_, x| {
            let q: [f64; N] = core::array::from_fn(|i| x[2 * i]);
            let dq: [f64; N] = core::array::from_fn(|i| x[2 * i + 1]);
            let ddq = sys.model().accelerations(&q, &dq, &[0.0; N])?;
            Some((
                contact_force_n(sys.model(), &q, &dq, &ddq),
                sys.guard(FOOT_STRIKE, x),
            ))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
    use crate::systems::compass::model::{CompassBiped, CompassParams};
    use nalgebra::Vector4;
    use std::f64::consts::PI;

    /// The compass linkage's checks are the hand-written compass's: its derived mass points
    /// against the hand-written force formula, its strike guard against the hand-written
    /// foot velocity, at a physical and an unphysical slope.
    #[test]
    fn the_compass_linkage_checks_as_the_compass() {
        for slope_deg in [2.8648, 20.0] {
            let p = CompassParams::default().with_slope_rad(f64::to_radians(slope_deg));
            let gait = find_gait_cold(&p, &GaitOptions::default()).unwrap();
            let x = gait.fixed_point;
            let hand = crate::systems::compass::validity::check(
                &CompassBiped::new(p).unwrap(),
                &x,
                gait.period_s,
                None,
            );
            let sys = super::super::compass::compass_system(&p).unwrap();
            // The linkage measures the swing leg from its base at the hip: q2 + π.
            let xl = Vector4::new(x[0], x[1], x[2] + PI, x[3]);
            let link = check(&sys, &xl, gait.period_s, None);
            let (lh, ll) = (
                hand.liftoff_velocity_m_s.unwrap(),
                link.liftoff_velocity_m_s
                    .expect("a biped's trailing foot is checked"),
            );
            assert!((lh - ll).abs() < 1e-8, "{slope_deg}°: liftoff {lh} vs {ll}");
            let d = (hand.min_normal_force_n - link.min_normal_force_n).abs();
            assert!(
                d < 1e-6 * hand.min_normal_force_n.abs().max(1.0),
                "{slope_deg}°: {hand:?} vs {link:?}"
            );
            assert_eq!(hand.physical, link.physical, "{slope_deg}°");
            assert_eq!(hand.reasons.len(), link.reasons.len(), "{slope_deg}°");
        }
    }
}
