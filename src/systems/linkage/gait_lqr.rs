//! The hybrid transverse LQR of a passive linkage's gait through the linkage's motors (the
//! compass linkage with a hip motor, say): the gait's constraint and transverse linearization
//! ([`super::transverse`]), B(τ) = Dh ∂f/∂u of the motors at u = 0 on the gait, the periodic
//! Riccati solution ([`crate::methods::lqr::design_riccati`]) and the feedback
//! u = −K(θ) x⊥(x) on the nonlinear walker, with θ = q0 the phase along the step.
//!
//! The gait is the passive one (the motors idle on it), so the feedback only acts off the
//! cycle: it turns an unstable passive gait (the compass past its period doubling) into a
//! stable one, or a stable one into a faster-contracting one.

use nalgebra::{SMatrix, SVector};

use super::hybrid::LinkageSystem;
use super::scenario::{LinkageScenario, LqrSpec};
use super::transverse::{CycleConstraint, CycleLinearization, CycleTransverseError};
use crate::dynamics::HybridSystem;
use crate::dynamics::control::{ControlledField, Feedback};
use crate::methods::lqr::{HybridLqrProblem, LqrError, PeriodicRiccati, design_riccati};
use crate::methods::transverse::TransverseCoordinates;

/// Why a gait's LQR could not be designed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitLqrError {
    /// The gait's transverse linearization failed.
    #[error(transparent)]
    Transverse(#[from] CycleTransverseError),
    /// The Riccati equation has no periodic solution here.
    #[error(transparent)]
    Riccati(#[from] LqrError),
    /// The phase θ = q0 does not move along the step.
    #[error("the root's angle q0 does not change along the step: it cannot schedule the gains")]
    NoPhase,
}

/// The transverse LQR of a passive gait of `N` links (x⊥ of `K` = 2N − 1 coordinates) through
/// `U` motors.
#[derive(Clone, Debug)]
pub struct GaitLqr<const N: usize, const K: usize, const U: usize> {
    /// The gait's constraint (x⊥ of a state).
    pub constraint: CycleConstraint<N>,
    /// The gait's transverse linearization (A(τ) at its samples, the jump, A0).
    pub linearization: CycleLinearization<K>,
    /// B(τ) of the motors at the same samples.
    pub b: Vec<SMatrix<f64, K, U>>,
    /// The periodic Riccati solution (K(τ), the closed-loop monodromy and multipliers).
    pub riccati: PeriodicRiccati<K, U>,
    /// The weights.
    pub weights: LqrSpec,
    /// θ = q0 at the samples, increasing (with `order` giving each one's sample).
    thetas: Vec<f64>,
    order: Vec<usize>,
}

/// The LQR problem of a gait's linearization and its motors' B with these weights.
pub fn lqr_problem<const K: usize, const U: usize>(
    lin: &CycleLinearization<K>,
    b: &[SMatrix<f64, K, U>],
    weights: &LqrSpec,
) -> HybridLqrProblem<K, U> {
    let diag = |v: &[f64]| SMatrix::<f64, K, K>::from_diagonal(&SVector::from_column_slice(v));
    HybridLqrProblem {
        tau_s: lin.tau_s.clone(),
        a: lin.a.clone(),
        b: b.to_vec(),
        jump: lin.jump,
        q: diag(&weights.q),
        r: SMatrix::<f64, U, U>::from_diagonal(&SVector::from_column_slice(&weights.r)),
        q_jump: diag(&weights.q_jump),
    }
}

impl<const N: usize, const K: usize, const U: usize> GaitLqr<N, K, U> {
    /// The design on a gait's constraint and linearization (the sweeps from `previous`'s P(T)
    /// when retuning).
    pub fn on(
        constraint: CycleConstraint<N>,
        linearization: CycleLinearization<K>,
        b: Vec<SMatrix<f64, K, U>>,
        weights: &LqrSpec,
        previous: Option<&PeriodicRiccati<K, U>>,
    ) -> Result<Self, GaitLqrError> {
        let prob = lqr_problem(&linearization, &b, weights);
        let riccati = design_riccati(&prob, previous)?;
        let raw: Vec<f64> = linearization.states.iter().map(|x| x[0]).collect();
        let mut order: Vec<usize> = (0..raw.len()).collect();
        order.sort_by(|&a, &b| raw[a].total_cmp(&raw[b]));
        let thetas: Vec<f64> = order.iter().map(|&k| raw[k]).collect();
        if thetas.windows(2).any(|w| w[1] <= w[0]) {
            return Err(GaitLqrError::NoPhase);
        }
        Ok(Self {
            constraint,
            linearization,
            b,
            riccati,
            weights: weights.clone(),
            thetas,
            order,
        })
    }

    /// The same design with new weights, retuned from its Riccati solution.
    pub fn retuned(&self, weights: &LqrSpec) -> Result<Self, GaitLqrError> {
        Self::on(
            self.constraint.clone(),
            self.linearization.clone(),
            self.b.clone(),
            weights,
            Some(&self.riccati),
        )
    }

    /// K(θ): the gains interpolated linearly in the phase between the samples (held at the
    /// ends of the step).
    pub fn gain(&self, theta: f64) -> SMatrix<f64, U, K> {
        let th = &self.thetas;
        let last = th.len() - 1;
        let i = th.partition_point(|t| *t < theta).clamp(1, last);
        let w = ((theta - th[i - 1]) / (th[i] - th[i - 1])).clamp(0.0, 1.0);
        let k = &self.riccati.k;
        k[self.order[i - 1]] * (1.0 - w) + k[self.order[i]] * w
    }
}

/// The design of a gait's LQR for a linkage of a given size (state `S`, x⊥ of `K`, `U`
/// motors).
pub trait GaitLqrDesign<const S: usize, const K: usize, const U: usize>: Sized {
    /// The linkage.
    type System;
    /// The LQR of `sys`'s passive gait through x*(0+) = `x0` (step `period_s`) on its `U`
    /// motors.
    fn design(
        sys: &Self::System,
        x0: &SVector<f64, S>,
        period_s: f64,
        weights: &LqrSpec,
    ) -> Result<Self, GaitLqrError>;
    /// The gait's transverse linearization and its motors' B(τ) at the same samples (what
    /// the design is made on; no weights).
    #[allow(clippy::type_complexity)]
    fn linearized(
        sys: &Self::System,
        x0: &SVector<f64, S>,
        period_s: f64,
    ) -> Result<(CycleLinearization<K>, Vec<SMatrix<f64, K, U>>), GaitLqrError>;
}

macro_rules! gait_lqr {
    ($n:literal, $s:literal, $k:literal) => {
        impl<const U: usize> GaitLqrDesign<$s, $k, U> for GaitLqr<$n, $k, U>
        where
            LinkageSystem<$n>: ControlledField<$s, U>,
        {
            type System = LinkageSystem<$n>;
            fn design(
                sys: &LinkageSystem<$n>,
                x0: &SVector<f64, $s>,
                period_s: f64,
                weights: &LqrSpec,
            ) -> Result<Self, GaitLqrError> {
                let (constraint, lin) = sys.gait_linearization(x0, period_s)?;
                let b = constraint.input_samples::<U>(&lin);
                Self::on(constraint, lin, b, weights, None)
            }
            fn linearized(
                sys: &LinkageSystem<$n>,
                x0: &SVector<f64, $s>,
                period_s: f64,
            ) -> Result<(CycleLinearization<$k>, Vec<SMatrix<f64, $k, U>>), GaitLqrError> {
                let (constraint, lin) = sys.gait_linearization(x0, period_s)?;
                let b = constraint.input_samples::<U>(&lin);
                Ok((lin, b))
            }
        }

        /// u = −K(θ) x⊥(x), each motor's torque limited to the weights' `max_torque_nm`.
        impl<const U: usize> Feedback<$s, U> for GaitLqr<$n, $k, U> {
            fn input(&self, _t_s: f64, x: &SVector<f64, $s>) -> SVector<f64, U> {
                let u = -(self.gain(x[0]) * self.constraint.transverse(x));
                let limit = self.weights.max_torque_nm;
                u.map(|v| v.clamp(-limit, limit))
            }
            /// −K(θ) Dh(x) (the gains' own change with θ is left out: it multiplies x⊥,
            /// zero on the cycle).
            fn input_jacobian(&self, _t_s: f64, x: &SVector<f64, $s>) -> SMatrix<f64, U, $s> {
                let f = self.constraint.system().field(0.0, x);
                let (dh, _) =
                    TransverseCoordinates::<$s, $k, 1>::jacobians(&self.constraint, x, &f);
                -(self.gain(x[0]) * dh)
            }
        }
    };
}

gait_lqr!(1, 2, 1);
gait_lqr!(2, 4, 3);
gait_lqr!(3, 6, 5);

/// The motors' inputs as a report names them.
pub fn input_names(sc: &LinkageScenario) -> Vec<String> {
    sc.motors
        .iter()
        .map(|m| format!("u_{} (N·m)", m.name))
        .collect()
}

/// The weights of a gait's LQR: those `ask` gives, else the file's `[linkage.lqr]` (Q also at
/// the strike); the error says what is missing.
fn weights_of(
    source: &str,
    sc: &LinkageScenario,
    ask: &crate::seam::LqrAsk,
) -> Result<LqrSpec, String> {
    let links = sc.linkage.links.len();
    ask.check(2 * links - 1, sc.motors.len())?;
    let file = sc.lqr.clone();
    let q = ask.q.clone().or_else(|| file.as_ref().map(|w| w.q.clone()));
    let r = ask.r.clone().or_else(|| file.as_ref().map(|w| w.r.clone()));
    let (Some(q), Some(r)) = (q, r) else {
        return Err(format!(
            "{source} has no [linkage.lqr]: give Q ({} numbers) and R ({} numbers)",
            2 * links - 1,
            sc.motors.len()
        ));
    };
    let q_jump = match (&ask.q, &file) {
        (None, Some(w)) => w.q_jump.clone(),
        _ => q.clone(),
    };
    Ok(LqrSpec {
        q,
        r,
        q_jump,
        max_torque_nm: file.map_or(f64::INFINITY, |w| w.max_torque_nm),
    })
}

/// The gait of `sc` (a passive linkage with motors) and its LQR with `weights`.
#[allow(clippy::type_complexity)]
pub fn designed<const N: usize, const S: usize, const M: usize, const K: usize, const U: usize>(
    source: &str,
    sc: &LinkageScenario,
    weights: &LqrSpec,
) -> Result<(GaitLqr<N, K, U>, LinkageSystem<N>), String>
where
    LinkageSystem<N>: super::gait::LinkageGait<N, S, M>,
    super::gait::PostStrike<N>: crate::methods::poincare::Section<S, M>,
    GaitLqr<N, K, U>: GaitLqrDesign<S, K, U, System = LinkageSystem<N>>,
{
    let (g, sys, _) = super::cycle::gait_of::<N, S, M>(source, sc).map_err(|e| format!("{e:#}"))?;
    let d = GaitLqr::<N, K, U>::design(&sys, &g.fixed_point, g.period_s, weights)
        .map_err(|e| format!("{source}: {e}"))?;
    Ok((d, sys))
}

/// Runs `$f::<N, S, M, K, U>($args)` for the linkage's size, or says the size is not one.
macro_rules! by_size {
    ($sc:expr, $source:expr, $f:ident, $($args:expr),*) => {
        match ($sc.linkage.links.len(), $sc.motors.len()) {
            (1, 1) => $f::<1, 2, 1, 1, 1>($($args),*),
            (2, 1) => $f::<2, 4, 3, 3, 1>($($args),*),
            (2, 2) => $f::<2, 4, 3, 3, 2>($($args),*),
            (3, 1) => $f::<3, 6, 5, 5, 1>($($args),*),
            (3, 2) => $f::<3, 6, 5, 5, 2>($($args),*),
            (3, 3) => $f::<3, 6, 5, 5, 3>($($args),*),
            (links, motors) => Err(format!(
                "{}: a gait's LQR for 1 to 3 links with 1 motor per link at most; it has {links} links and {motors} motors",
                $source
            )),
        }
    };
}

/// The passive gait's transverse linearization with its motors' B(τ) (a linkage with
/// motors and no plan).
pub fn transverse(source: &str, sc: &LinkageScenario) -> Result<crate::seam::Transverse, String> {
    fn go<const N: usize, const S: usize, const M: usize, const K: usize, const U: usize>(
        source: &str,
        sc: &LinkageScenario,
    ) -> Result<crate::seam::Transverse, String>
    where
        LinkageSystem<N>: super::gait::LinkageGait<N, S, M> + ControlledField<S, U>,
        super::gait::PostStrike<N>: crate::methods::poincare::Section<S, M>,
        GaitLqr<N, K, U>: GaitLqrDesign<S, K, U, System = LinkageSystem<N>>,
    {
        let (g, sys, _) =
            super::cycle::gait_of::<N, S, M>(source, sc).map_err(|e| format!("{e:#}"))?;
        let (lin, b) = GaitLqr::<N, K, U>::linearized(&sys, &g.fixed_point, g.period_s)
            .map_err(|e| format!("{source}: {e}"))?;
        // (Transverse::of reads A, B and the jump; the weights are not part of it.)
        let w = LqrSpec {
            q: vec![1.0; K],
            r: vec![1.0; U],
            q_jump: vec![1.0; K],
            max_torque_nm: f64::INFINITY,
        };
        Ok(crate::seam::Transverse::of(
            &lqr_problem(&lin, &b, &w),
            &lin.monodromy,
            &super::transverse::coord_names(N),
            &input_names(sc),
        ))
    }
    by_size!(sc, source, go, source, sc)
}

/// The transverse LQR of the passive gait through the motors, with the weights `ask` asks
/// for (the file's `[linkage.lqr]` without).
pub fn lqr(
    source: &str,
    sc: &LinkageScenario,
    ask: &crate::seam::LqrAsk,
) -> Result<crate::seam::Lqr, String> {
    fn go<const N: usize, const S: usize, const M: usize, const K: usize, const U: usize>(
        source: &str,
        sc: &LinkageScenario,
        w: &LqrSpec,
    ) -> Result<crate::seam::Lqr, String>
    where
        LinkageSystem<N>: super::gait::LinkageGait<N, S, M> + ControlledField<S, U>,
        super::gait::PostStrike<N>: crate::methods::poincare::Section<S, M>,
        GaitLqr<N, K, U>: GaitLqrDesign<S, K, U, System = LinkageSystem<N>>,
    {
        let (d, _) = designed::<N, S, M, K, U>(source, sc, w)?;
        Ok(crate::seam::Lqr::of(
            &lqr_problem(&d.linearization, &d.b, w),
            &d.riccati,
            &super::transverse::coord_names(N),
            &input_names(sc),
        ))
    }
    let w = weights_of(source, sc, ask)?;
    by_size!(sc, source, go, source, sc, &w)
}

/// A passive gait's LQR as `analyze` reports it: the closed loop's multipliers by two routes.
#[derive(Clone, Debug, serde::Serialize)]
pub struct GaitLqrReport {
    /// The motors' inputs.
    pub inputs: Vec<String>,
    /// diag Q, diag R, diag Q_jump.
    pub q: Vec<f64>,
    /// diag R.
    pub r: Vec<f64>,
    /// The open loop's transverse multipliers (re, im): the gait's.
    pub open_loop: Vec<[f64; 2]>,
    /// The closed loop's, from the Riccati's linear monodromy.
    pub closed_loop_transverse: Vec<[f64; 2]>,
    /// The closed loop's, from central differences of the nonlinear closed loop's return map
    /// on the post-strike section (the feedback u = −K(θ) x⊥ on the walker).
    pub closed_loop_return_map: Vec<[f64; 2]>,
    /// Largest distance between the two closed-loop spectra.
    pub routes_distance: f64,
    /// Riccati periods and its periodicity residual.
    pub periods: usize,
}

/// The LQR of `sc`'s passive gait through its motors with the file's weights (or those
/// `ask` gives), and its closed loop's multipliers by two routes.
pub fn report(
    source: &str,
    sc: &LinkageScenario,
    ask: &crate::seam::LqrAsk,
) -> Result<GaitLqrReport, String> {
    fn go<const N: usize, const S: usize, const M: usize, const K: usize, const U: usize>(
        source: &str,
        sc: &LinkageScenario,
        w: &LqrSpec,
    ) -> Result<GaitLqrReport, String>
    where
        LinkageSystem<N>:
            super::gait::LinkageGait<N, S, M> + ControlledField<S, U> + HybridSystem<S>,
        super::gait::PostStrike<N>: crate::methods::poincare::Section<S, M>,
        GaitLqr<N, K, U>: GaitLqrDesign<S, K, U, System = LinkageSystem<N>> + Feedback<S, U>,
    {
        use crate::methods::poincare::{
            Section, multipliers, return_jacobian_fd, spectrum_distance,
        };
        let (g, sys, section) =
            super::cycle::gait_of::<N, S, M>(source, sc).map_err(|e| format!("{e:#}"))?;
        let d = GaitLqr::<N, K, U>::design(&sys, &g.fixed_point, g.period_s, w)
            .map_err(|e| format!("{source}: {e}"))?;
        let cl = crate::dynamics::control::ClosedLoop::<LinkageSystem<N>, GaitLqr<N, K, U>, U> {
            plant: &sys,
            feedback: &d,
        };
        let z_star = section.coords(&g.fixed_point);
        let j = return_jacobian_fd(
            &cl,
            &section,
            &z_star,
            1e-6,
            &super::cycle::return_options(),
        )
        .map_err(|e| format!("{source}: the closed loop's return map: {e}"))?;
        let by_map = multipliers(&j);
        let linear = &d.riccati.closed_loop_multipliers;
        let pairs = crate::seam::cycle::pairs;
        Ok(GaitLqrReport {
            inputs: input_names(sc),
            q: w.q.clone(),
            r: w.r.clone(),
            open_loop: pairs(&d.riccati.open_loop_multipliers),
            closed_loop_transverse: pairs(linear),
            closed_loop_return_map: pairs(&by_map),
            routes_distance: spectrum_distance(linear, &by_map),
            periods: d.riccati.periods,
        })
    }
    let w = weights_of(source, sc, ask)?;
    by_size!(sc, source, go, source, sc, &w)
}
