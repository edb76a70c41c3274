//! Systems with an input: ẋ = f(t, x, u), and the closed loop with a state feedback
//! u = k(t, x), which is again an (autonomous-in-form) [`HybridSystem`] so that every analysis
//! (event location, variational equations, saltation, monodromy) applies to it unchanged.
//!
//! The plant's guards and resets are used as they are; its [`HybridSystem::field`] is the
//! field with zero input. The closed-loop Jacobian is exact: ∂f/∂x + ∂f/∂u · ∂k/∂x.

use nalgebra::{SMatrix, SVector};

use super::hybrid::{GuardInfo, HybridSystem};

/// A vector field with an input u ∈ R^M.
pub trait ControlledField<const N: usize, const M: usize> {
    /// ẋ = f(t, x, u).
    fn field_u(&self, t_s: f64, x: &SVector<f64, N>, u: &SVector<f64, M>) -> SVector<f64, N>;
    /// (∂f/∂x, ∂f/∂u) at (t, x, u).
    fn field_u_jacobians(
        &self,
        t_s: f64,
        x: &SVector<f64, N>,
        u: &SVector<f64, M>,
    ) -> (SMatrix<f64, N, N>, SMatrix<f64, N, M>);
}

/// A state feedback u = k(t, x).
pub trait Feedback<const N: usize, const M: usize> {
    /// The input at (t, x).
    fn input(&self, t_s: f64, x: &SVector<f64, N>) -> SVector<f64, M>;
    /// ∂k/∂x at (t, x).
    fn input_jacobian(&self, t_s: f64, x: &SVector<f64, N>) -> SMatrix<f64, M, N>;
}

/// The plant `P` in closed loop with the feedback `K`.
pub struct ClosedLoop<'a, P, K, const M: usize> {
    /// The controlled hybrid plant.
    pub plant: &'a P,
    /// The feedback law.
    pub feedback: &'a K,
}

impl<'a, P, K, const N: usize, const M: usize> HybridSystem<N> for ClosedLoop<'a, P, K, M>
where
    P: HybridSystem<N> + ControlledField<N, M>,
    K: Feedback<N, M>,
{
    fn field(&self, t_s: f64, x: &SVector<f64, N>) -> SVector<f64, N> {
        let u = self.feedback.input(t_s, x);
        self.plant.field_u(t_s, x, &u)
    }
    fn field_jacobian(&self, t_s: f64, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        let u = self.feedback.input(t_s, x);
        let (fx, fu) = self.plant.field_u_jacobians(t_s, x, &u);
        fx + fu * self.feedback.input_jacobian(t_s, x)
    }
    fn guards(&self) -> &[GuardInfo] {
        self.plant.guards()
    }
    fn guard(&self, i: usize, x: &SVector<f64, N>) -> f64 {
        self.plant.guard(i, x)
    }
    fn guard_gradient(&self, i: usize, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.plant.guard_gradient(i, x)
    }
    fn guard_enabled(&self, i: usize, x: &SVector<f64, N>) -> bool {
        self.plant.guard_enabled(i, x)
    }
    fn reset(&self, i: usize, x: &SVector<f64, N>) -> SVector<f64, N> {
        self.plant.reset(i, x)
    }
    fn reset_jacobian(&self, i: usize, x: &SVector<f64, N>) -> SMatrix<f64, N, N> {
        self.plant.reset_jacobian(i, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{CrossingDirection, GuardKind, HybridSim, SimOptions, Variational};
    use nalgebra::{Matrix1x2, Matrix2, Vector1, Vector2};

    /// Double integrator ẍ = u with a wall at x = −1 (elastic).
    struct DoubleIntegrator;
    const WALL: [GuardInfo; 1] = [GuardInfo {
        name: "wall",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    }];
    impl ControlledField<2, 1> for DoubleIntegrator {
        fn field_u(&self, _t: f64, x: &Vector2<f64>, u: &Vector1<f64>) -> Vector2<f64> {
            Vector2::new(x[1], u[0])
        }
        fn field_u_jacobians(
            &self,
            _t: f64,
            _x: &Vector2<f64>,
            _u: &Vector1<f64>,
        ) -> (Matrix2<f64>, nalgebra::Matrix2x1<f64>) {
            (
                Matrix2::new(0.0, 1.0, 0.0, 0.0),
                nalgebra::Matrix2x1::new(0.0, 1.0),
            )
        }
    }
    impl HybridSystem<2> for DoubleIntegrator {
        fn field(&self, t: f64, x: &Vector2<f64>) -> Vector2<f64> {
            self.field_u(t, x, &Vector1::zeros())
        }
        fn field_jacobian(&self, t: f64, x: &Vector2<f64>) -> Matrix2<f64> {
            self.field_u_jacobians(t, x, &Vector1::zeros()).0
        }
        fn guards(&self) -> &[GuardInfo] {
            &WALL
        }
        fn guard(&self, _i: usize, x: &Vector2<f64>) -> f64 {
            x[0] + 1.0
        }
        fn guard_gradient(&self, _i: usize, _x: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(1.0, 0.0)
        }
        fn reset(&self, _i: usize, x: &Vector2<f64>) -> Vector2<f64> {
            Vector2::new(x[0], -x[1])
        }
        fn reset_jacobian(&self, _i: usize, _x: &Vector2<f64>) -> Matrix2<f64> {
            Matrix2::new(1.0, 0.0, 0.0, -1.0)
        }
    }
    /// u = −x: the closed loop is the unit harmonic oscillator.
    struct Spring;
    impl Feedback<2, 1> for Spring {
        fn input(&self, _t: f64, x: &Vector2<f64>) -> Vector1<f64> {
            Vector1::new(-x[0])
        }
        fn input_jacobian(&self, _t: f64, _x: &Vector2<f64>) -> Matrix1x2<f64> {
            Matrix1x2::new(-1.0, 0.0)
        }
    }

    #[test]
    fn closed_loop_is_the_expected_autonomous_system() {
        let cl = ClosedLoop {
            plant: &DoubleIntegrator,
            feedback: &Spring,
        };
        // x = 2 cos t hits the wall x = −1 at t = 2π/3.
        let s0 = Variational::identity_at(Vector2::new(2.0, 0.0));
        let mut sim = HybridSim::new(&cl, 0.0, s0, SimOptions::default()).unwrap();
        let ev = sim.advance(10.0).unwrap().unwrap();
        assert!((ev.t_s - 2.0 * std::f64::consts::FRAC_PI_3).abs() < 1e-12);
        assert_eq!(
            cl.field_jacobian(0.0, &Vector2::zeros()),
            Matrix2::new(0.0, 1.0, -1.0, 0.0)
        );
        // Before the event the transition matrix is the rotation by t.
        let (s, c) = ev.t_s.sin_cos();
        let rot = Matrix2::new(c, s, -s, c);
        assert!((ev.pre.phi - rot).abs().max() < 1e-11);
    }
}
