//! The hybrid transverse linearization of a passive linkage's gait (any linkage file with
//! one to three links): the constraint q_k = φ_k(θ) recovered from the cycle with θ = q0,
//! transverse coordinates x⊥ = [I, y_1.., ẏ_1..] with I = θ̇² − θ̇*²(θ), y_k = q_k − φ_k(θ),
//! ẏ_k = q̇_k − φ_k′(θ) θ̇ (2N − 1 of them), A(τ) from the generic
//! [`crate::methods::transverse`], the jump L at the strike, and the monodromy A0 = L Φ⊥(Te)
//! whose eigenvalues are the gait's multipliers — a third route besides the variational
//! equations and the differences of the return map.
//!
//! **Recovery** (as the hand-written compass does it): the arc is integrated with θ as the
//! independent variable, and at Chebyshev points q_k, φ_k′ = q̇_k/q̇0,
//! φ_k″ = (q̈_k q̇0 − q̇_k q̈0)/q̇0³, θ̇*² = q̇0² and (θ̇*²)′ = 2 q̈0 are sampled from the flow
//! itself and interpolated (φ‴ and (θ̇*²)″ are the derivatives of those series), so the
//! derivatives are not amplified by differentiating one fit.

use nalgebra::{Complex, SMatrix, SVector};

use super::hybrid::{FOOT_STRIKE, LinkageSystem};
use crate::dynamics::control::ControlledField;
use crate::dynamics::{Dop853, HybridSim, HybridSystem, IntegratorOptions, SimOptions};
use crate::methods::chebyshev::Chebyshev;
use crate::methods::transverse::{TransverseCoordinates, a_b, jump};

/// Chebyshev points of the recovered series.
pub const NODES: usize = 96;
/// Samples of x⊥ along the arc for the recovery's check (the joint integration uses the exact
/// A).
pub const SAMPLES: usize = 201;
/// Samples of A(τ) a script reads ([`CycleLinearization::a`]): ten per check sample, so that
/// a second-order integration of the sampled A meets the monodromy to about 1e-4.
pub const A_SAMPLES: usize = 10 * (SAMPLES - 1) + 1;

/// The constraint recovered from a gait, for N links.
#[derive(Clone, Debug)]
pub struct CycleConstraint<const N: usize> {
    sys: LinkageSystem<N>,
    /// Per constrained link k = 1..N: φ_k, φ_k′, φ_k″, φ_k‴.
    phi: Vec<[Chebyshev; 4]>,
    /// θ̇*², its first and second θ-derivatives.
    speed_sq: [Chebyshev; 3],
}

/// Why the linearization failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CycleTransverseError {
    /// θ = q0 is not strictly monotone along the arc.
    #[error(
        "the root's angle q0 is not monotone along the step (q̇0 = {0:.3e}): it cannot be the phase"
    )]
    NotMonotone(f64),
    /// Integration failed.
    #[error("{0}")]
    Integration(String),
}

/// The transverse linearization of a gait.
#[derive(Clone, Debug)]
pub struct CycleLinearization<const K: usize> {
    /// The jump L: x⊥(Te−) ↦ x⊥(0+).
    pub jump: SMatrix<f64, K, K>,
    /// Φ⊥(Te) from d/dτ Z = A Z.
    pub arc_transition: SMatrix<f64, K, K>,
    /// A0 = L Φ⊥(Te).
    pub monodromy: SMatrix<f64, K, K>,
    /// Its eigenvalues by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// Largest |x⊥| at the samples of the integrated cycle (0 up to the recovery's error).
    pub max_transverse_on_cycle: f64,
    /// The samples' times τ on [0, Te], s.
    pub tau_s: Vec<f64>,
    /// A(τ) at the samples.
    pub a: Vec<SMatrix<f64, K, K>>,
    /// The cycle's state x*(τ) at the samples (where B(τ) of the motors is taken:
    /// [`CycleConstraint::input_samples`]).
    pub states: Vec<Vec<f64>>,
}

/// The names of x⊥ = [I, y_1.., ẏ_1..] for `links` links.
pub fn coord_names(links: usize) -> Vec<String> {
    let mut v = vec!["I (rad²/s²)".to_string()];
    v.extend((1..links).map(|j| format!("y{j} (rad)")));
    v.extend((1..links).map(|j| format!("dy{j} (rad/s)")));
    v
}

/// The transverse monodromy's eigenvalues of a linkage's gait (for the generic commands).
pub trait GaitTransverse<const S: usize> {
    /// A0's eigenvalues for the gait through x*(0+) = `x0` with step `period_s`, and the
    /// largest |x⊥| on the integrated cycle.
    fn transverse_multipliers(
        &self,
        x0: &SVector<f64, S>,
        period_s: f64,
    ) -> Result<(Vec<Complex<f64>>, f64), CycleTransverseError>;
    /// The whole linearization in plain numbers (A(τ) at the samples, no input: B has no
    /// column).
    fn transverse_view(
        &self,
        x0: &SVector<f64, S>,
        period_s: f64,
    ) -> Result<crate::seam::Transverse, CycleTransverseError>;
}

macro_rules! cycle_transverse {
    ($n:literal, $s:literal, $k:literal) => {
        impl GaitTransverse<$s> for LinkageSystem<$n> {
            fn transverse_multipliers(
                &self,
                x0: &SVector<f64, $s>,
                period_s: f64,
            ) -> Result<(Vec<Complex<f64>>, f64), CycleTransverseError> {
                let (_, lin) = self.gait_linearization(x0, period_s)?;
                Ok((lin.multipliers, lin.max_transverse_on_cycle))
            }

            fn transverse_view(
                &self,
                x0: &SVector<f64, $s>,
                period_s: f64,
            ) -> Result<crate::seam::Transverse, CycleTransverseError> {
                use crate::seam::transverse::rows;
                let (_, lin) = self.gait_linearization(x0, period_s)?;
                Ok(crate::seam::Transverse {
                    coords: coord_names($n),
                    inputs: Vec::new(),
                    tau_s: lin.tau_s.clone(),
                    a: lin.a.iter().map(rows).collect(),
                    b: lin.a.iter().map(|_| vec![Vec::new(); $k]).collect(),
                    jump: rows(&lin.jump),
                    monodromy: rows(&lin.monodromy),
                    multipliers: crate::seam::cycle::pairs(&lin.multipliers),
                })
            }
        }

        impl LinkageSystem<$n> {
            /// The constraint and the linearization of the gait through `x0` (its strike
            /// located again).
            pub fn gait_linearization(
                &self,
                x0: &SVector<f64, $s>,
                period_s: f64,
            ) -> Result<(CycleConstraint<$n>, CycleLinearization<$k>), CycleTransverseError> {
                let err = |e: String| CycleTransverseError::Integration(e);
                let mut sim = HybridSim::new(self, 0.0, *x0, SimOptions::with_tol(1e-12))
                    .map_err(|e| err(e.to_string()))?;
                let pre = match sim.advance(10.0 * period_s) {
                    Ok(Some(ev)) if ev.guard == FOOT_STRIKE => ev.pre,
                    Ok(_) => return Err(err("the gait's step did not end with its strike".into())),
                    Err(e) => return Err(err(e.to_string())),
                };
                let constraint = CycleConstraint::<$n>::from_gait(self, x0, &pre)?;
                let lin = constraint.linearize(x0, period_s)?;
                Ok((constraint, lin))
            }
        }

        impl CycleConstraint<$n> {
            /// Recovers the constraint from the gait through `x0` = x*(0+) (the strike at
            /// `pre` = x*(Te−)).
            pub fn from_gait(
                sys: &LinkageSystem<$n>,
                x0: &SVector<f64, $s>,
                pre: &SVector<f64, $s>,
            ) -> Result<Self, CycleTransverseError> {
                let (th0, th1) = (x0[0], pre[0]);
                let (lo, hi) = (th0.min(th1), th0.max(th1));
                let span = th1 - th0;
                let mut rhs = |_s: f64, x: &SVector<f64, $s>| -> SVector<f64, $s> {
                    sys.field(0.0, x) * (span / x[1])
                };
                let opts = IntegratorOptions {
                    rtol: 1e-13,
                    atol: 1e-13,
                    ..Default::default()
                };
                let err = |e: crate::dynamics::StepError| {
                    CycleTransverseError::Integration(e.to_string())
                };
                let mut ode = Dop853::new(&mut rhs, 0.0, *x0, opts).map_err(err)?;
                let nodes = Chebyshev::nodes(lo, hi, NODES);
                let mut order: Vec<(usize, f64)> = nodes
                    .iter()
                    .enumerate()
                    // In [0, 1]: an end node's (θ − θ0)/span may round to 1 + 2⁻⁵² (past the
                    // integration's end, where no step can go).
                    .map(|(k, th)| (k, ((th - th0) / span).clamp(0.0, 1.0)))
                    .collect();
                order.sort_by(|a, b| a.1.total_cmp(&b.1));
                let m = $n - 1;
                let mut q = vec![vec![0.0; NODES]; m];
                let mut ratio = vec![vec![0.0; NODES]; m];
                let mut curv = vec![vec![0.0; NODES]; m];
                let mut sq = vec![0.0; NODES];
                let mut dsq = vec![0.0; NODES];
                for &(k, s) in &order {
                    while ode.t() < s {
                        ode.step(&mut rhs, 1.0).map_err(err)?;
                        let x = ode.y();
                        if x[1].abs() < 1e-6 {
                            return Err(CycleTransverseError::NotMonotone(x[1]));
                        }
                    }
                    let x = ode.dense(&mut rhs, s);
                    let f = sys.field(0.0, &x);
                    for j in 0..m {
                        let (qi, di) = (2 * (j + 1), 2 * (j + 1) + 1);
                        q[j][k] = x[qi];
                        ratio[j][k] = x[di] / x[1];
                        curv[j][k] = (f[di] * x[1] - x[di] * f[1]) / x[1].powi(3);
                    }
                    sq[k] = x[1] * x[1];
                    dsq[k] = 2.0 * f[1];
                }
                let phi = (0..m)
                    .map(|j| {
                        let c2 = Chebyshev::from_values(lo, hi, &curv[j]);
                        let c3 = c2.derivative();
                        [
                            Chebyshev::from_values(lo, hi, &q[j]),
                            Chebyshev::from_values(lo, hi, &ratio[j]),
                            c2,
                            c3,
                        ]
                    })
                    .collect();
                let s1 = Chebyshev::from_values(lo, hi, &dsq);
                let s2 = s1.derivative();
                Ok(Self {
                    sys: sys.clone(),
                    phi,
                    speed_sq: [Chebyshev::from_values(lo, hi, &sq), s1, s2],
                })
            }

            /// x⊥ = [I, y.., ẏ..] of a state.
            pub fn transverse(&self, x: &SVector<f64, $s>) -> SVector<f64, $k> {
                let th = x[0];
                let m = $n - 1;
                let mut out = SVector::<f64, $k>::zeros();
                out[0] = x[1] * x[1] - self.speed_sq[0].eval(th);
                for j in 0..m {
                    out[1 + j] = x[2 * (j + 1)] - self.phi[j][0].eval(th);
                    out[1 + m + j] = x[2 * (j + 1) + 1] - self.phi[j][1].eval(th) * x[1];
                }
                out
            }

            /// The hybrid transverse linearization of the gait through `x0` (strike at
            /// `pre`, period `period_s`): Φ⊥ integrated with the cycle, the jump, A0.
            pub fn linearize(
                &self,
                x0: &SVector<f64, $s>,
                period_s: f64,
            ) -> Result<CycleLinearization<$k>, CycleTransverseError> {
                let err = |e: String| CycleTransverseError::Integration(e);
                // Te and x*(Te−) from the walker itself.
                let mut sim = HybridSim::new(&self.sys, 0.0, *x0, SimOptions::with_tol(1e-12))
                    .map_err(|e| err(e.to_string()))?;
                let ev = match sim.advance(10.0 * period_s) {
                    Ok(Some(ev)) if ev.guard == FOOT_STRIKE => ev,
                    Ok(_) => return Err(err("the gait's step did not end with its strike".into())),
                    Err(e) => return Err(err(e.to_string())),
                };
                let te = ev.t_s;
                const W: usize = $s + $k * $k;
                type Aug = SVector<f64, W>;
                let mut rhs = |_t: f64, s: &Aug| -> Aug {
                    let x = s.fixed_rows::<$s>(0).into_owned();
                    let f = self.sys.field(0.0, &x);
                    let (a, _) = a_b(self, &x);
                    let z = SMatrix::<f64, $k, $k>::from_column_slice(&s.as_slice()[$s..]);
                    let dz = a * z;
                    let mut out = Aug::zeros();
                    out.fixed_rows_mut::<$s>(0).copy_from(&f);
                    out.as_mut_slice()[$s..].copy_from_slice(dz.as_slice());
                    out
                };
                let mut s0 = Aug::zeros();
                s0.fixed_rows_mut::<$s>(0).copy_from(x0);
                s0.as_mut_slice()[$s..]
                    .copy_from_slice(SMatrix::<f64, $k, $k>::identity().as_slice());
                let opts = IntegratorOptions {
                    rtol: 1e-12,
                    atol: 1e-12,
                    ..Default::default()
                };
                let mut ode =
                    Dop853::new(&mut rhs, 0.0, s0, opts).map_err(|e| err(e.to_string()))?;
                let mut max_t: f64 = 0.0;
                let mut tau_s = vec![0.0];
                let mut a_samples = vec![a_b(self, x0).0];
                let mut states = vec![x0.as_slice().to_vec()];
                // Within round-off of a target the dense output is used: a last step of a
                // few ulps would be refused as a collapsed step size.
                let slack = 1e-12 * te.max(1.0);
                for k in 1..A_SAMPLES {
                    // Every tenth sample is one of the check's, at its own time.
                    let check = k % 10 == 0;
                    let t = if check {
                        te * (k / 10) as f64 / (SAMPLES - 1) as f64
                    } else {
                        te * k as f64 / (A_SAMPLES - 1) as f64
                    };
                    while ode.t() < t - slack {
                        ode.step(&mut rhs, te).map_err(|e| err(e.to_string()))?;
                    }
                    let x: SVector<f64, $s> =
                        ode.dense(&mut rhs, t).fixed_rows::<$s>(0).into_owned();
                    if check {
                        max_t = self
                            .transverse(&x)
                            .iter()
                            .fold(max_t, |m, v| m.max(v.abs()));
                    }
                    tau_s.push(t);
                    a_samples.push(a_b(self, &x).0);
                    states.push(x.as_slice().to_vec());
                }
                let end = ode.dense(&mut rhs, te);
                let arc_transition =
                    SMatrix::<f64, $k, $k>::from_column_slice(&end.as_slice()[$s..]);
                let normal = self.sys.guard_gradient(FOOT_STRIKE, &ev.pre);
                let dd = self.sys.reset_jacobian(FOOT_STRIKE, &ev.pre);
                let l = jump(self, &ev.pre, &ev.post, &dd, &normal);
                let monodromy = l * arc_transition;
                Ok(CycleLinearization {
                    jump: l,
                    arc_transition,
                    multipliers: crate::methods::poincare::multipliers(&monodromy),
                    monodromy,
                    max_transverse_on_cycle: max_t,
                    tau_s,
                    a: a_samples,
                    states,
                })
            }

            /// B(τ) = Dh ∂f/∂u of the linkage's `U` motors (u = 0 on the passive gait) at the
            /// samples of `lin`.
            pub fn input_samples<const U: usize>(
                &self,
                lin: &CycleLinearization<$k>,
            ) -> Vec<SMatrix<f64, $k, U>>
            where
                LinkageSystem<$n>: ControlledField<$s, U>,
            {
                lin.states
                    .iter()
                    .map(|x| {
                        let x = SVector::<f64, $s>::from_column_slice(x);
                        let f = self.sys.field(0.0, &x);
                        let (dh, _) = TransverseCoordinates::<$s, $k, 1>::jacobians(self, &x, &f);
                        let (_, fu) = ControlledField::<$s, U>::field_u_jacobians(
                            &self.sys,
                            0.0,
                            &x,
                            &SVector::zeros(),
                        );
                        dh * fu
                    })
                    .collect()
            }

            /// The system whose gait this constraint is recovered from.
            pub fn system(&self) -> &LinkageSystem<$n> {
                &self.sys
            }
        }

        impl TransverseCoordinates<$s, $k, 1> for CycleConstraint<$n> {
            fn field(&self, x: &SVector<f64, $s>) -> SVector<f64, $s> {
                self.sys.field(0.0, x)
            }
            /// No input (the passive gait): ∂f/∂u = 0.
            fn field_jacobians(
                &self,
                x: &SVector<f64, $s>,
            ) -> (SMatrix<f64, $s, $s>, SMatrix<f64, $s, 1>) {
                (self.sys.field_jacobian(0.0, x), SMatrix::zeros())
            }
            /// By hand from the series (see the module's documentation).
            fn jacobians(
                &self,
                x: &SVector<f64, $s>,
                f: &SVector<f64, $s>,
            ) -> (SMatrix<f64, $k, $s>, SMatrix<f64, $k, $s>) {
                let th = x[0];
                let (d0, dd0) = (x[1], f[1]);
                let m = $n - 1;
                let mut dh = SMatrix::<f64, $k, $s>::zeros();
                let mut rate = SMatrix::<f64, $k, $s>::zeros();
                dh[(0, 0)] = -self.speed_sq[1].eval(th);
                dh[(0, 1)] = 2.0 * d0;
                rate[(0, 0)] = -self.speed_sq[2].eval(th) * d0;
                rate[(0, 1)] = 2.0 * dd0;
                for j in 0..m {
                    let [_, p1, p2, p3] = &self.phi[j];
                    let (v1, v2, v3) = (p1.eval(th), p2.eval(th), p3.eval(th));
                    let (r, rd) = (1 + j, 1 + m + j);
                    let (qi, di) = (2 * (j + 1), 2 * (j + 1) + 1);
                    dh[(r, 0)] = -v1;
                    dh[(r, qi)] = 1.0;
                    rate[(r, 0)] = -v2 * d0;
                    dh[(rd, 0)] = -v2 * d0;
                    dh[(rd, 1)] = -v1;
                    dh[(rd, di)] = 1.0;
                    rate[(rd, 0)] = -v3 * d0 * d0 - v2 * dd0;
                    rate[(rd, 1)] = -v2 * d0;
                }
                (dh, rate)
            }
        }
    };
}

cycle_transverse!(1, 2, 1);
cycle_transverse!(2, 4, 3);
cycle_transverse!(3, 6, 5);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
    use crate::systems::compass::model::{CompassBiped, CompassParams};
    use crate::systems::compass::transverse::{CycleVhc, transverse_linearization};
    use crate::systems::linkage::compass::{compass_system, to_linkage};

    /// The compass written as a linkage: its recovered constraint's A0 is the hand-written
    /// compass's (same coordinates: the swing leg's angle differs by π, y does not), and its
    /// eigenvalues are the gait's multipliers.
    #[test]
    fn the_compass_linkage_has_the_hand_written_compass_monodromy() {
        let p = CompassParams::default();
        let gait = find_gait_cold(&p, &GaitOptions::default()).unwrap();
        let model = CompassBiped::new(p).unwrap();
        let vhc = CycleVhc::from_gait(&model, &gait).unwrap();
        let hand = transverse_linearization(&model, &gait, &vhc, 200).unwrap();
        let sys = compass_system(&p).unwrap();
        let (x0, pre) = (to_linkage(&gait.fixed_point), to_linkage(&gait.pre_impact));
        let c = CycleConstraint::<2>::from_gait(&sys, &x0, &pre).unwrap();
        let lin = c.linearize(&x0, gait.period_s).unwrap();
        let d = (lin.monodromy - hand.monodromy_post).abs().max();
        eprintln!(
            "A0 linkage {:.6} hand {:.6} diff {d:.2e}; max |x⊥| {:.1e}",
            lin.monodromy, hand.monodromy_post, lin.max_transverse_on_cycle
        );
        assert!(d < 1e-6, "{d}");
        let dist = crate::methods::poincare::spectrum_distance(&lin.multipliers, &gait.multipliers);
        assert!(
            dist < 1e-6,
            "{:?} vs {:?}",
            lin.multipliers,
            gait.multipliers
        );
    }

    /// One link (the rimless wheel: x⊥ = [I] alone): A0's eigenvalue is the
    /// gait's multiplier found by the variational route and the closed form cos² 2α.
    #[test]
    fn the_wheels_transverse_multiplier_is_its_multiplier_and_the_closed_form() {
        use crate::methods::poincare::ReturnOptions;
        use crate::systems::linkage::gait::scenario_gait;
        let opts = ReturnOptions {
            sim: SimOptions::with_tol(1e-13),
            max_time_s: 20.0,
        };
        let sc = crate::systems::linkage::scenario::load("rimless-wheel").unwrap();
        let (g, sys, _) = scenario_gait::<1, 2, 1>(&sc, None, &opts).unwrap();
        let (m, max_t) = sys
            .transverse_multipliers(&g.fixed_point, g.period_s)
            .unwrap();
        let d = crate::methods::poincare::spectrum_distance(&m, &g.multipliers);
        assert!(d < 1e-10 && max_t < 1e-9, "{d} {max_t}");
        let w = crate::systems::linkage::rimless::RimlessWheel::default();
        let closed = (2.0 * w.half_angle_rad()).cos().powi(2);
        assert!(
            (m[0].re - closed).abs() < 1e-10,
            "{m:?} vs cos² 2α = {closed}"
        );
    }

    /// The simplest walker (feet of 1e-6 of the hip mass): the transverse route agrees with
    /// the variational one on the complex pair that differs from Garcia's quoted values.
    #[test]
    fn the_simplest_walkers_transverse_multipliers_are_its_variational_ones() {
        use crate::methods::poincare::ReturnOptions;
        use crate::systems::linkage::gait::scenario_gait;
        let opts = ReturnOptions {
            sim: SimOptions::with_tol(1e-13),
            max_time_s: 20.0,
        };
        let sc = crate::systems::linkage::scenario::load("simplest-walker").unwrap();
        let (g, sys, _) = scenario_gait::<2, 4, 3>(&sc, None, &opts).unwrap();
        let (m, _) = sys
            .transverse_multipliers(&g.fixed_point, g.period_s)
            .unwrap();
        let d = crate::methods::poincare::spectrum_distance(&m, &g.multipliers);
        assert!(d < 1e-8, "{m:?} vs {:?}", g.multipliers);
        assert!((m[0].norm() - 0.58911).abs() < 1e-4, "{m:?}");
    }
}
