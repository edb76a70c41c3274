//! Newton shooting: a fixed point z* = P(z*) of a map P: ℝᴰ → ℝᴰ (a return map on a section,
//! its n-fold power) from a guess, with the map's Jacobian DP supplied by the caller (the
//! variational equations with the saltation matrices), and a halving line search on the
//! residual |P(z) − z|.
//!
//! Every gait and cycle finder goes through [`fixed_point`]: the compass's period-1 gait, a
//! linkage's, the kneed walker's, and the period-n orbits of [`super::continuation`]. They
//! differ only in their map, their options and the words of their errors.
//!
//! **The step.** z ← z − λ (DP(z) − I)⁻¹ (P(z) − z), with λ = 1, ½, ¼, … (at most
//! [`LINE_SEARCH_HALVINGS`] halvings) until the map exists at the trial point (a full step from
//! a rough guess can walk into a fall) and its residual is finite and lower. When no λ lowers
//! it, Newton has reached the round-off floor of the map: the point is accepted if its
//! residual is ≤ [`NewtonOptions::stall_tol`], and is an error otherwise.

use nalgebra::{SMatrix, SVector};

/// Newton's stopping rule.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    /// Stop when |P(z) − z| ≤ this.
    pub tol: f64,
    /// When the line search can lower the residual no further (the round-off floor of an
    /// ill-conditioned return map), accept the point if the residual is ≤ this (≥ `tol`; the
    /// result carries the residual reached). Equal to `tol`: a stall is an error.
    pub stall_tol: f64,
    /// Newton steps at most.
    pub max_iterations: usize,
}

/// Halvings of the step tried before the line search gives up.
pub const LINE_SEARCH_HALVINGS: usize = 12;

/// One evaluation of the map: P(z), DP(z) and what else the caller keeps of it (the return's
/// trajectory, its duration).
pub type Evaluation<const D: usize, V> = (SVector<f64, D>, SMatrix<f64, D, D>, V);

/// A fixed point found.
#[derive(Clone, Debug, PartialEq)]
pub struct FixedPoint<const D: usize, V> {
    /// z*.
    pub z: SVector<f64, D>,
    /// DP(z*).
    pub jacobian: SMatrix<f64, D, D>,
    /// The caller's value of the evaluation at z*.
    pub value: V,
    /// |P(z*) − z*|.
    pub residual: f64,
    /// Newton steps taken.
    pub iterations: usize,
}

/// Why Newton found no fixed point.
#[derive(Clone, Debug, PartialEq)]
pub enum NewtonError<const D: usize, E> {
    /// The map failed at the guess.
    Start(E),
    /// DP(z) − I is singular at `z` (a multiplier equals 1).
    Singular {
        /// The iterate.
        z: SVector<f64, D>,
        /// Its residual.
        residual: f64,
        /// Steps taken.
        iterations: usize,
    },
    /// No step of the line search lowered the residual, which is above the stall tolerance.
    Stalled {
        /// The iterate.
        z: SVector<f64, D>,
        /// Its residual.
        residual: f64,
        /// Steps taken.
        iterations: usize,
    },
    /// The iteration limit was reached.
    NoConvergence {
        /// The last iterate.
        z: SVector<f64, D>,
        /// Its residual.
        residual: f64,
        /// Steps taken.
        iterations: usize,
    },
}

impl<const D: usize, E> NewtonError<D, E> {
    /// The last iterate, when Newton got past the guess.
    pub fn last_iterate(&self) -> Option<&SVector<f64, D>> {
        match self {
            NewtonError::Start(_) => None,
            NewtonError::Singular { z, .. }
            | NewtonError::Stalled { z, .. }
            | NewtonError::NoConvergence { z, .. } => Some(z),
        }
    }

    /// The last iterate's residual and the steps taken, when Newton got past the guess.
    pub fn progress(&self) -> Option<(f64, usize)> {
        match self {
            NewtonError::Start(_) => None,
            NewtonError::Singular {
                residual,
                iterations,
                ..
            }
            | NewtonError::Stalled {
                residual,
                iterations,
                ..
            }
            | NewtonError::NoConvergence {
                residual,
                iterations,
                ..
            } => Some((*residual, *iterations)),
        }
    }

    /// Why, in words, without the failed map's own error (which [`NewtonError::Start`] carries).
    pub fn reason(&self) -> String {
        match self {
            NewtonError::Start(_) => "the map failed at the guess".into(),
            NewtonError::Singular { .. } => "singular Newton matrix (a multiplier equals 1)".into(),
            NewtonError::Stalled {
                residual,
                iterations,
                ..
            } => format!("Newton stalled at residual {residual:.3e} after {iterations} iterations"),
            NewtonError::NoConvergence {
                residual,
                iterations,
                ..
            } => format!("no convergence in {iterations} iterations (residual {residual:.3e})"),
        }
    }
}

/// Newton shooting for z = P(z) from `guess`; `map` evaluates P and DP (see the module).
pub fn fixed_point<const D: usize, V, E>(
    guess: &SVector<f64, D>,
    opts: &NewtonOptions,
    mut map: impl FnMut(&SVector<f64, D>) -> Result<Evaluation<D, V>, E>,
) -> Result<FixedPoint<D, V>, NewtonError<D, E>> {
    let mut z = *guess;
    let (p, mut jacobian, mut value) = map(&z).map_err(NewtonError::Start)?;
    let mut r = p - z;
    let mut rn = r.norm();
    let done = |z, jacobian, value, residual, iterations| FixedPoint {
        z,
        jacobian,
        value,
        residual,
        iterations,
    };
    for it in 0..opts.max_iterations {
        if rn <= opts.tol {
            return Ok(done(z, jacobian, value, rn, it));
        }
        let Some(inv) = (jacobian - SMatrix::<f64, D, D>::identity()).try_inverse() else {
            return Err(NewtonError::Singular {
                z,
                residual: rn,
                iterations: it,
            });
        };
        let dz = -(inv * r);
        let mut lambda = 1.0;
        let mut accepted = false;
        for _ in 0..LINE_SEARCH_HALVINGS {
            let zt = z + dz * lambda;
            if let Ok((pt, jt, vt)) = map(&zt) {
                let rt = pt - zt;
                let rtn = rt.norm();
                if rtn.is_finite() && rtn < rn {
                    (z, r, rn, jacobian, value) = (zt, rt, rtn, jt, vt);
                    accepted = true;
                    break;
                }
            }
            lambda *= 0.5;
        }
        if !accepted {
            return if rn <= opts.stall_tol {
                Ok(done(z, jacobian, value, rn, it))
            } else {
                Err(NewtonError::Stalled {
                    z,
                    residual: rn,
                    iterations: it,
                })
            };
        }
    }
    if rn <= opts.tol {
        return Ok(done(z, jacobian, value, rn, opts.max_iterations));
    }
    Err(NewtonError::NoConvergence {
        z,
        residual: rn,
        iterations: opts.max_iterations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Matrix2, Vector2};

    /// P(z) = (cos z₁, z₁ z₂ / 2): its fixed point has z₁ = cos z₁ (the Dottie number
    /// 0.7390851332151607) and z₂ = 0.
    fn map(z: &Vector2<f64>) -> Result<Evaluation<2, ()>, String> {
        let p = Vector2::new(z[0].cos(), 0.5 * z[0] * z[1]);
        let j = Matrix2::new(-z[0].sin(), 0.0, 0.5 * z[1], 0.5 * z[0]);
        Ok((p, j, ()))
    }

    fn opts() -> NewtonOptions {
        NewtonOptions {
            tol: 1e-14,
            stall_tol: 1e-14,
            max_iterations: 30,
        }
    }

    #[test]
    fn finds_the_closed_form_fixed_point_quadratically() {
        let fp = fixed_point(&Vector2::new(1.0, 0.3), &opts(), map).unwrap();
        assert!(
            (fp.z[0] - 0.739_085_133_215_160_7).abs() < 1e-15,
            "{}",
            fp.z
        );
        assert!(fp.z[1].abs() < 1e-15);
        // Quadratic convergence from 0.26 away: a handful of steps, not tens.
        assert!(fp.iterations <= 6, "{} iterations", fp.iterations);
        assert!(fp.residual <= 1e-14);
    }

    #[test]
    fn the_line_search_steps_around_where_the_map_fails() {
        // The map fails for z₁ > 1.2; the full first step from 0.0 lands at z₁ = 1: allowed;
        // from −0.5 the full step overshoots past 1.2 and must be halved.
        let guarded = |z: &Vector2<f64>| {
            if z[0] > 1.2 {
                Err("fell".to_string())
            } else {
                map(z)
            }
        };
        let fp = fixed_point(&Vector2::new(-0.5, 0.1), &opts(), guarded).unwrap();
        assert!((fp.z[0] - 0.739_085_133_215_160_7).abs() < 1e-15);
    }

    #[test]
    fn failures_say_where_and_why() {
        let at_guess = fixed_point(&Vector2::new(2.0, 0.0), &opts(), |z: &Vector2<f64>| {
            if z[0] > 1.2 {
                Err("fell".to_string())
            } else {
                map(z)
            }
        });
        assert_eq!(at_guess, Err(NewtonError::Start("fell".to_string())));
        // P(z) = z + 1 everywhere: DP − I = 0.
        let singular = fixed_point(&Vector2::new(0.0, 0.0), &opts(), |z: &Vector2<f64>| {
            Ok::<_, ()>((z.add_scalar(1.0), Matrix2::identity(), ()))
        })
        .unwrap_err();
        assert!(matches!(
            singular,
            NewtonError::Singular { iterations: 0, .. }
        ));
        assert!(singular.reason().contains("singular"));
        // One step only: the limit is reached above the tolerance.
        let short = NewtonOptions {
            max_iterations: 1,
            ..opts()
        };
        let limited = fixed_point(&Vector2::new(1.0, 0.3), &short, map).unwrap_err();
        assert!(matches!(
            limited,
            NewtonError::NoConvergence { iterations: 1, .. }
        ));
        assert!(limited.last_iterate().is_some());
    }

    #[test]
    fn a_stall_is_accepted_only_below_the_stall_tolerance() {
        // A map with a floor of 1e-9 under its residual (an error of that size pushing P(z)
        // away from z, as round-off can): no step lowers the residual below it.
        let noisy = |z: &Vector2<f64>| {
            let (p, j, ()) = map(z)?;
            let push = Vector2::new(1e-9 * (p[0] - z[0]).signum(), 0.0);
            Ok::<_, String>((p + push, j, ()))
        };
        let strict = fixed_point(&Vector2::new(1.0, 0.3), &opts(), noisy).unwrap_err();
        assert!(matches!(strict, NewtonError::Stalled { .. }), "{strict:?}");
        let lenient = NewtonOptions {
            stall_tol: 1e-8,
            ..opts()
        };
        let fp = fixed_point(&Vector2::new(1.0, 0.3), &lenient, noisy).unwrap();
        assert!(
            fp.residual > 0.99e-9 && fp.residual <= 1e-8,
            "{}",
            fp.residual
        );
    }
}
