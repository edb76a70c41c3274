//! Is the compass's cycle one a real walker can walk? The model treats the stance foot as a
//! pin and the strike as the moment the other foot lands and the trailing one leaves; a cycle
//! of the equations is a gait only if the ground can do that:
//!
//! - **liftoff**: right after the strike the trailing foot (the new swing foot) moves *away*
//!   from the slope, ḣ = l [−sin(q1+ψ) q̇1 + sin(q2+ψ) q̇2] > 0 at x*(0+) (h the swing foot's
//!   height above the slope). Past ≈12.3° for the lecture's walker it moves into the slope:
//!   the cycle exists in the equations, not on a slope;
//! - **unilateral contact**: the stance foot's normal force stays ≥ 0 along the arc (the ground
//!   pushes, never pulls). The force is the whole walker's momentum balance,
//!   F = Σ mᵢ aᵢ − Σ mᵢ g, with the point masses' accelerations from the equations of motion;
//! - **friction**: |F_t| / F_n ≤ μ where a friction coefficient is given (the ratio is reported
//!   always);
//! - **clearance**: the swing foot's lowest height along the arc is reported, not judged: the
//!   compass's swing leg passes through the slope at mid-stance in every gait (the model, like
//!   the lecture's and Goswami's, assumes the foot is lifted out of the way), so a "scuffing"
//!   verdict would reject every compass gait.
//!
//! The test checks the force against the Lagrange multiplier of the pinned-foot constraint of a
//! floating-base model built from the point masses, and the liftoff velocity against the
//! Cartesian velocity of the foot.

use nalgebra::Vector2;

use super::model::{CompassBiped, CompassState};
use crate::dynamics::HybridSystem;
pub use crate::methods::contact::Validity;

/// The contact force on the stance foot, world frame, N, at state `x` with accelerations
/// `q̈` (stance foot fixed).
pub fn stance_force_n(model: &CompassBiped, x: &CompassState, ddq: Vector2<f64>) -> Vector2<f64> {
    let p = model.params();
    let (a, l) = (p.a_m, p.leg_length_m());
    let b = p.b_m;
    // u(q) = (−sin q, cos q) points from a foot to the hip; d²u/dt² = u'(q) q̈ − u(q) q̇².
    let u = |q: f64| Vector2::new(-q.sin(), q.cos());
    let du = |q: f64| Vector2::new(-q.cos(), -q.sin());
    let acc = |q: f64, dq: f64, ddq: f64| du(q) * ddq - u(q) * (dq * dq);
    let stance = acc(x[0], x[1], ddq[0]);
    let swing = acc(x[2], x[3], ddq[1]);
    let a_stance_mass = stance * a;
    let a_hip = stance * l;
    let a_swing_mass = a_hip - swing * b;
    let (m, mh, g) = (p.leg_mass_kg, p.hip_mass_kg, p.gravity_m_s2);
    let total = 2.0 * m + mh;
    a_stance_mass * m + a_hip * mh + a_swing_mass * m + Vector2::new(0.0, total * g)
}

/// The swing foot's velocity normal to the slope, m/s (ḣ of
/// [`CompassBiped::swing_foot_height_m`]).
pub fn swing_foot_normal_velocity_m_s(model: &CompassBiped, x: &CompassState) -> f64 {
    let psi = model.slope_rad();
    model.params().leg_length_m() * (-(x[0] + psi).sin() * x[1] + (x[2] + psi).sin() * x[3])
}

/// Checks the cycle through `x0` = x*(0+) of period `period_s` (see the module);
/// `friction_coeff` μ where the ground has one.
pub fn check(
    model: &CompassBiped,
    x0: &CompassState,
    period_s: f64,
    friction_coeff: Option<f64>,
) -> Validity {
    crate::methods::contact::check_arc(
        model,
        x0,
        period_s,
        model.slope_rad(),
        Some(swing_foot_normal_velocity_m_s(model, x0)),
        friction_coeff,
        |t, x| {
            let f = model.field(t, x);
            let force = stance_force_n(model, x, Vector2::new(f[1], f[3]));
            Some(([force.x, force.y], model.swing_foot_height_m(x)))
        },
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{HybridSim, SimOptions};
    use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
    use crate::systems::compass::model::CompassParams;
    use nalgebra::{SMatrix, SVector, Vector4};
    use std::ops::AddAssign;

    /// The point masses' positions of a floating-base compass, Q = (x, y, q1, q2) with the
    /// stance foot at (x, y): written here from the parameters, not from the model.
    fn masses(p: &CompassParams, q: &Vector4<f64>) -> [(f64, Vector2<f64>); 3] {
        let (a, b) = (p.a_m, p.b_m);
        let l = a + b;
        let foot = Vector2::new(q[0], q[1]);
        let hip = foot + Vector2::new(-q[2].sin(), q[2].cos()) * l;
        [
            (
                p.leg_mass_kg,
                foot + Vector2::new(-q[2].sin(), q[2].cos()) * a,
            ),
            (p.hip_mass_kg, hip),
            (
                p.leg_mass_kg,
                hip - Vector2::new(-q[3].sin(), q[3].cos()) * b,
            ),
        ]
    }

    /// The pinned-foot constraint's Lagrange multiplier and the accelerations, by solving the
    /// constrained floating-base equations [M −Jcᵀ; Jc 0] [Q̈; λ] = [Σ mᵢ Jᵢᵀ (g − J̇ᵢ Q̇); 0]
    /// with the masses' Jacobians and curvatures by central differences.
    fn multiplier(p: &CompassParams, x: &CompassState) -> (Vector2<f64>, Vector2<f64>) {
        let q = Vector4::new(0.0, 0.0, x[0], x[2]);
        let dq = Vector4::new(0.0, 0.0, x[1], x[3]);
        let h = 1e-6;
        let mut m = SMatrix::<f64, 6, 6>::zeros();
        let mut rhs = SVector::<f64, 6>::zeros();
        let g = Vector2::new(0.0, -p.gravity_m_s2);
        for i in 0..3 {
            let mut j = SMatrix::<f64, 2, 4>::zeros();
            for k in 0..4 {
                let mut e = Vector4::zeros();
                e[k] = h;
                let d = (masses(p, &(q + e))[i].1 - masses(p, &(q - e))[i].1) / (2.0 * h);
                j.set_column(k, &d);
            }
            let eps = 1e-4;
            let curv = (masses(p, &(q + dq * eps))[i].1 - masses(p, &q)[i].1 * 2.0
                + masses(p, &(q - dq * eps))[i].1)
                / (eps * eps);
            let mi = masses(p, &q)[i].0;
            let mm = j.transpose() * j * mi;
            m.fixed_view_mut::<4, 4>(0, 0).add_assign(&mm);
            let r = j.transpose() * (g - curv) * mi;
            rhs.fixed_rows_mut::<4>(0).add_assign(&r);
        }
        // Jc = [I 0]: the foot's position is (x, y).
        for k in 0..2 {
            m[(k, 4 + k)] = -1.0;
            m[(4 + k, k)] = 1.0;
        }
        let sol = m.lu().solve(&rhs).expect("regular");
        (Vector2::new(sol[4], sol[5]), Vector2::new(sol[2], sol[3]))
    }

    #[test]
    fn the_normal_force_is_the_pinned_foots_lagrange_multiplier() {
        for slope_deg in [2.8648, 10.0, 20.0] {
            let params = CompassParams::default().with_slope_rad(f64::to_radians(slope_deg));
            let model = CompassBiped::new(params).unwrap();
            let gait = find_gait_cold(&params, &GaitOptions::default()).unwrap();
            let mut sim =
                HybridSim::new(&model, 0.0, gait.fixed_point, SimOptions::default()).unwrap();
            let mut worst_force: f64 = 0.0;
            let mut worst_acc: f64 = 0.0;
            for k in 0..20 {
                let t = gait.period_s * k as f64 / 20.0;
                if k > 0 {
                    assert!(matches!(sim.advance(t), Ok(None)));
                }
                let x = *sim.state();
                let f = model.field(t, &x);
                let ours = stance_force_n(&model, &x, Vector2::new(f[1], f[3]));
                let (lambda, ddq) = multiplier(&params, &x);
                worst_force = worst_force.max((ours - lambda).norm() / lambda.norm());
                worst_acc = worst_acc.max((ddq - Vector2::new(f[1], f[3])).norm());
            }
            assert!(
                worst_force < 1e-6,
                "{slope_deg}°: force off by {worst_force:e} (relative)"
            );
            assert!(
                worst_acc < 1e-5,
                "{slope_deg}°: accelerations off by {worst_acc:e}"
            );
        }
    }

    /// The trailing foot's Cartesian velocity (its position differentiated along the flow),
    /// normal to the slope, at x*(0+): the liftoff boundary located by bisection on the slope,
    /// where the check's verdict flips.
    #[test]
    fn the_liftoff_boundary_by_the_feet_geometry() {
        let cartesian = |slope_rad: f64| -> (f64, f64) {
            let params = CompassParams::default().with_slope_rad(slope_rad);
            let model = CompassBiped::new(params).unwrap();
            let gait = find_gait_cold(&params, &GaitOptions::default()).unwrap();
            let x = gait.fixed_point;
            let q = |s: f64| Vector4::new(0.0, 0.0, x[0] + s * x[1], x[2] + s * x[3]);
            let eps = 1e-6;
            // masses()[2] is the swing mass: the foot is a further along the swing leg.
            let foot = |s: f64| {
                let qq = q(s);
                masses(&params, &qq)[2].1 - Vector2::new(-qq[3].sin(), qq[3].cos()) * params.a_m
            };
            let v_foot = (foot(eps) - foot(-eps)) / (2.0 * eps);
            let n = Vector2::new(slope_rad.sin(), slope_rad.cos());
            (v_foot.dot(&n), swing_foot_normal_velocity_m_s(&model, &x))
        };
        for deg in [2.8648, 8.0, 12.4, 20.0, 30.0] {
            let (c, ours) = cartesian(f64::to_radians(deg));
            assert!((c - ours).abs() < 1e-8, "{deg}°: {c} vs {ours}");
        }
        // The readings: −0.007 m/s at 12.4°, −0.64 at 20°, −1.57 at 30°.
        assert!((cartesian(f64::to_radians(20.0)).0 + 0.636).abs() < 1e-3);
        let (mut lo, mut hi) = (f64::to_radians(12.0), f64::to_radians(12.6));
        assert!(cartesian(lo).0 > 0.0 && cartesian(hi).0 < 0.0);
        while hi - lo > 1e-10 {
            let mid = 0.5 * (lo + hi);
            if cartesian(mid).0 > 0.0 {
                lo = mid
            } else {
                hi = mid
            }
        }
        let boundary_deg = lo.to_degrees();
        assert!((12.25..12.35).contains(&boundary_deg), "{boundary_deg}");
        let verdict = |deg: f64| {
            let params = CompassParams::default().with_slope_rad(f64::to_radians(deg));
            let model = CompassBiped::new(params).unwrap();
            let gait = find_gait_cold(&params, &GaitOptions::default()).unwrap();
            check(&model, &gait.fixed_point, gait.period_s, None).physical
        };
        assert!(verdict(boundary_deg - 1e-4) && !verdict(boundary_deg + 1e-4));
    }
}
