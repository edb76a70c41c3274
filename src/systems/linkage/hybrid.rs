//! A walking linkage as a hybrid system: the derived field between impacts, a foot strike
//! (a named point reaching the slope, moving down, ahead of the contact) with a rigid plastic
//! impact by the extended-coordinate method and a relabelling of the links, and a fall (the
//! root's tip reaching the slope).
//!
//! **State.** x = (q_0, q̇_0, q_1, q̇_1, …): each link's absolute angle and rate, interleaved
//! (the compass's layout).
//!
//! **Impact** (Westervelt, Grizzle & Koditschek, *Feedback Control of Dynamic Bipedal Robot
//! Locomotion*, ch. 3; Hurmuzlu). The contact is freed — extended coordinates
//! q_e = (q, x_c, y_c) with the contact's position, extended mass matrix
//! M_e = [[M, Σ m J_pᵀ], [Σ m J_p, m_tot I₂]] — and the striking foot's velocity is set to zero
//! by an impulse F: [[M_e, −Eᵀ], [E, 0]] [q̇_e⁺; F] = [M_e q̇_e⁻; 0] with E = ∂p_foot/∂q_e =
//! [J_foot, I₂] and q̇_e⁻ = (q̇⁻, 0, 0) (the old contact at rest). The foot becomes the contact:
//! new link k is old link σ(k), its direction reversed when the tree's root moves through it
//! (+π), each new angle taken within π of the same label's angle before the impact so that the
//! coordinates are continuous from step to step. The reset and its Jacobian come from the same
//! generic code (dual numbers), so the saltation matrices are exact.

use std::f64::consts::{PI, TAU};

use nalgebra::{SMatrix, SVector};
use num_dual::{Dual64, DualNum};

use super::model::{LinkageModel, Term, chain_jacobian, chain_position, solve, solve_dyn};
use crate::dynamics::autodiff::jacobian;
use crate::dynamics::control::ControlledField;
use crate::dynamics::{CrossingDirection, GuardInfo, GuardKind, HybridSystem};

/// Index of the foot-strike guard.
pub const FOOT_STRIKE: usize = 0;
/// Index of the fall guard.
pub const FALL: usize = 1;

/// Most strikes besides the gait's.
pub const MAX_OTHER_STRIKES: usize = 2;

/// The guards: the gait's strike, the fall, then the other strikes (a system with k other
/// strikes uses the first 2 + k).
const GUARDS: [GuardInfo; 2 + MAX_OTHER_STRIKES] = [
    GuardInfo {
        name: "foot strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
    GuardInfo {
        name: "fall (the root's tip reached the slope)",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
    GuardInfo {
        name: "second strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
    GuardInfo {
        name: "third strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
];

/// A point fixed to a link, in the link's frame from its base.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PointRef {
    /// The link.
    pub link: usize,
    /// Along the link from its base, m.
    pub along_m: f64,
    /// Across it, a quarter turn counter-clockwise from the link's direction, m.
    pub across_m: f64,
}

/// What a foot strike is and does.
#[derive(Clone, Debug, PartialEq)]
pub struct StrikeSpec {
    /// The point that strikes (the swing foot).
    pub foot: PointRef,
    /// The strike counts only with the foot at least this far ahead of the contact along the
    /// slope, m (excludes the scuffing at mid-stance and the lift-off after an impact) — or,
    /// with `behind`, at least this far behind it.
    pub min_ahead_m: f64,
    /// The foot lands behind the contact (the rimless wheel's backward spoke rocking back).
    pub behind: bool,
    /// After the strike, new link k is old link `relabel[k].0` turned by `relabel[k].1` rad
    /// (π where the root moves through the link and reverses it; the rimless wheel's next
    /// spoke is the old one turned by 2α).
    pub relabel: Vec<(usize, f64)>,
}

/// A walking linkage with N links on a slope.
#[derive(Clone, Debug)]
pub struct LinkageSystem<const N: usize> {
    model: LinkageModel,
    slope_rad: f64,
    root_tip_chain: Vec<Term>,
    /// The gait's strike first, then the others (guard 0, then guards 2, 3, …).
    strikes: Vec<Strike<N>>,
    /// The motors, in input order: (the link driven, the link it pushes against; `None`: the
    /// ground).
    motors: Vec<(usize, Option<usize>)>,
}

/// A motor: a torque between two links (or a link and the ground).
#[derive(Clone, Debug, PartialEq)]
pub struct MotorSpec {
    /// Name (for errors and the views).
    pub name: String,
    /// The link it turns counter-clockwise (positive torque).
    pub on: usize,
    /// The link it reacts on (turned clockwise); `None`: the ground (an ankle motor on the
    /// root).
    pub against: Option<usize>,
}

/// A strike as the system evaluates it.
#[derive(Clone, Debug)]
struct Strike<const N: usize> {
    foot_chain: Vec<Term>,
    min_ahead_m: f64,
    behind: bool,
    relabel: [(usize, f64); N],
}

impl<const N: usize> Strike<N> {
    fn new(model: &LinkageModel, spec: &StrikeSpec) -> Result<Self, SystemError> {
        let mut seen = [false; N];
        let ok = spec.relabel.len() == N
            && spec.relabel.iter().all(|&(k, turn)| {
                let fresh = k < N && !seen[k] && turn.is_finite();
                if k < N {
                    seen[k] = true;
                }
                fresh
            });
        if !ok {
            return Err(SystemError::Relabel {
                dof: N,
                got: spec.relabel.clone(),
            });
        }
        if spec.foot.link >= N {
            return Err(SystemError::Foot {
                link: spec.foot.link,
            });
        }
        Ok(Self {
            foot_chain: model.point_chain(spec.foot.link, spec.foot.along_m, spec.foot.across_m),
            min_ahead_m: spec.min_ahead_m,
            behind: spec.behind,
            relabel: core::array::from_fn(|k| spec.relabel[k]),
        })
    }
}

/// Why a walking linkage cannot be built.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SystemError {
    /// The relabelling is not a permutation of the links, or names a missing one.
    #[error("the strike's relabel must name each of the {dof} links once, got {got:?}")]
    Relabel {
        /// Links.
        dof: usize,
        /// What was given.
        got: Vec<(usize, f64)>,
    },
    /// The model has another number of links than N.
    #[error("a linkage of {dof} links is not a {n}-link system")]
    Dof {
        /// Links of the model.
        dof: usize,
        /// N.
        n: usize,
    },
    /// The foot is not on a link.
    #[error(
        "the striking foot is on link {link}, which the linkage does not have (or off its length)"
    )]
    Foot {
        /// The link named.
        link: usize,
    },
    /// The slope is out of range.
    #[error("slope_rad = {0} is out of range: it must be in (−π/4, π/4)")]
    Slope(f64),
    /// The linkage itself is invalid.
    #[error("{0}")]
    Model(String),
}

impl<const N: usize> LinkageSystem<N> {
    /// The walking system of `model` on `slope_rad` with the foot strike `strike`; the root
    /// link's tip (its `root_length_m`) falling to the slope is the fall.
    pub fn new(
        model: LinkageModel,
        root_length_m: f64,
        slope_rad: f64,
        strike: &StrikeSpec,
    ) -> Result<Self, SystemError> {
        if model.dof() != N {
            return Err(SystemError::Dof {
                dof: model.dof(),
                n: N,
            });
        }
        if !(slope_rad.is_finite() && slope_rad.abs() < PI / 4.0) {
            return Err(SystemError::Slope(slope_rad));
        }
        let strikes = vec![Strike::new(&model, strike)?];
        Ok(Self {
            root_tip_chain: model.point_chain(0, root_length_m, 0.0),
            model,
            slope_rad,
            strikes,
            motors: Vec::new(),
        })
    }

    /// This system with motors (inputs u, in order): torque u_j turns link `on` and reacts on
    /// `against`, the generalized forces B u with B_(on, j) = 1, B_(against, j) = −1 (the power
    /// u_j (q̇_on − q̇_against) in absolute angles).
    pub fn with_motors(mut self, motors: &[MotorSpec]) -> Result<Self, SystemError> {
        for m in motors {
            let bad = m.on >= N || m.against.is_some_and(|a| a >= N || a == m.on);
            if bad {
                return Err(SystemError::Model(format!(
                    "motor {:?} must turn one of the {N} links against another one or the ground",
                    m.name
                )));
            }
        }
        self.motors = motors.iter().map(|m| (m.on, m.against)).collect();
        Ok(self)
    }

    /// Inputs (motors).
    pub fn input_count(&self) -> usize {
        self.motors.len()
    }

    /// The generalized forces B u of inputs `u` (one per motor).
    pub fn generalized_forces<T: DualNum<Primitive = f64> + Copy>(&self, u: &[T]) -> [T; N] {
        let mut tau = [T::from(0.0); N];
        for (&(on, against), &uj) in self.motors.iter().zip(u) {
            tau[on] += uj;
            if let Some(a) = against {
                tau[a] -= uj;
            }
        }
        tau
    }

    /// This system with further strikes (guards 2, 3, …): events a walk off the gait may meet.
    pub fn with_other_strikes(mut self, others: &[StrikeSpec]) -> Result<Self, SystemError> {
        if others.len() > MAX_OTHER_STRIKES {
            return Err(SystemError::Model(format!(
                "at most {MAX_OTHER_STRIKES} strikes besides the gait's, got {}",
                others.len()
            )));
        }
        self.strikes.truncate(1);
        for o in others {
            self.strikes.push(Strike::new(&self.model, o)?);
        }
        Ok(self)
    }

    /// The strike of guard `i` (0: the gait's; 2, 3, …: the others), if it is one.
    fn strike(&self, i: usize) -> Option<&Strike<N>> {
        match i {
            FOOT_STRIKE => self.strikes.first(),
            FALL => None,
            k => self.strikes.get(k - 1),
        }
    }

    /// The derived model.
    pub fn model(&self) -> &LinkageModel {
        &self.model
    }

    /// The slope, rad.
    pub fn slope_rad(&self) -> f64 {
        self.slope_rad
    }

    /// The gait's striking foot's chain.
    pub fn foot_chain(&self) -> &[Term] {
        &self.strikes[0].foot_chain
    }

    /// The chain of the foot of guard `guard`'s strike (the gait's for any other guard).
    pub fn strike_foot_chain(&self, guard: usize) -> &[Term] {
        &self.strike(guard).unwrap_or(&self.strikes[0]).foot_chain
    }

    /// The gait's relabelling: new link k is old link `.0` turned by `.1` rad.
    pub fn relabel(&self) -> &[(usize, f64); N] {
        &self.strikes[0].relabel
    }

    /// How far the gait's striking foot is ahead of the contact along the slope at the angles
    /// `q`, m.
    pub fn foot_ahead_m(&self, q: &[f64; N]) -> f64 {
        self.on_slope(&self.strikes[0].foot_chain, q)[1]
    }

    /// Height above the slope and distance ahead of the contact along it of a point, m.
    fn on_slope<T: DualNum<Primitive = f64> + Copy>(&self, chain: &[Term], q: &[T; N]) -> [T; 2] {
        let [x, y] = chain_position(chain, q);
        let (s, c) = self.slope_rad.sin_cos();
        // The slope descends towards +x: its line is y = −x tan ψ, its normal (sin ψ, cos ψ).
        [x * s + y * c, x * c - y * s]
    }

    /// The field in any scalar into `out`: (q̇, M⁻¹(−h − G)) interleaved; NaN where M is
    /// singular (the integrator then stops with a non-finite step). Allocation-free: it runs
    /// at every stage of every step.
    fn field_into<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T], out: &mut [T]) {
        self.field_tau_into(x, [T::from(0.0); N], out);
    }

    /// The field under generalized forces `tau` (= B u) into `out`.
    fn field_tau_into<T: DualNum<Primitive = f64> + Copy>(
        &self,
        x: &[T],
        tau: [T; N],
        out: &mut [T],
    ) {
        let q: [T; N] = core::array::from_fn(|k| x[2 * k]);
        let dq: [T; N] = core::array::from_fn(|k| x[2 * k + 1]);
        let acc = self
            .model
            .accelerations(&q, &dq, &tau)
            .unwrap_or([T::from(f64::NAN); N]);
        for k in 0..N {
            out[2 * k] = dq[k];
            out[2 * k + 1] = acc[k];
        }
    }

    /// The impact and relabelling of strike `strike` in any scalar (the state just before
    /// it).
    fn reset_generic<T: DualNum<Primitive = f64> + Copy>(
        &self,
        strike: &Strike<N>,
        x: &[T],
    ) -> Vec<T> {
        let q: [T; N] = core::array::from_fn(|k| x[2 * k]);
        let dq: [T; N] = core::array::from_fn(|k| x[2 * k + 1]);
        let zero = T::from(0.0);
        let d = self.model.dynamics(&q, &[zero; N]);
        let mj = self.model.momentum_jacobian(&q);
        let mtot = T::from(self.model.total_mass_kg());
        let jf = chain_jacobian(&strike.foot_chain, &q);
        // KKT system of size N + 2 (velocities) + 2 (impulse), row-major.
        let ne = N + 2;
        let n = ne + 2;
        let mut a = vec![zero; n * n];
        let mut b = vec![zero; n];
        let me = |i: usize, j: usize| -> T {
            match (i < N, j < N) {
                (true, true) => d.mass[i][j],
                (true, false) => mj[i][j - N],
                (false, true) => mj[j][i - N],
                (false, false) => {
                    if i == j {
                        mtot
                    } else {
                        zero
                    }
                }
            }
        };
        // E = [J_foot, I₂]: E[r][j].
        let e = |r: usize, j: usize| -> T {
            if j < N {
                jf[j][r]
            } else if j - N == r {
                T::from(1.0)
            } else {
                zero
            }
        };
        for i in 0..ne {
            for j in 0..ne {
                a[i * n + j] = me(i, j);
            }
            for r in 0..2 {
                a[i * n + ne + r] = -e(r, i);
                a[(ne + r) * n + i] = e(r, i);
            }
            // M_e q̇_e⁻ with the contact at rest.
            let mut s = zero;
            for (j, v) in dq.iter().enumerate() {
                s += me(i, j) * *v;
            }
            b[i] = s;
        }
        if solve_dyn(n, &mut a, &mut b).is_none() {
            return vec![T::from(f64::NAN); 2 * N];
        }
        let mut out = vec![zero; 2 * N];
        for k in 0..N {
            let (old, turn) = strike.relabel[k];
            let mut angle = q[old] + turn;
            // Within π of link k's angle before the impact.
            let turns = ((angle.re() - q[k].re()) / TAU).round();
            angle -= turns * TAU;
            out[2 * k] = angle;
            out[2 * k + 1] = b[old];
        }
        out
    }
}

macro_rules! hybrid_linkage {
    ($n:literal, $s:literal) => {
        impl HybridSystem<$s> for LinkageSystem<$n> {
            #[inline]
            fn field(&self, _t_s: f64, x: &SVector<f64, $s>) -> SVector<f64, $s> {
                let mut out = SVector::<f64, $s>::zeros();
                self.field_into(x.as_slice(), out.as_mut_slice());
                out
            }

            fn field_jacobian(&self, _t_s: f64, x: &SVector<f64, $s>) -> SMatrix<f64, $s, $s> {
                jacobian(
                    |v: &[Dual64; $s]| {
                        let mut out = [Dual64::from(0.0); $s];
                        self.field_into(v, &mut out);
                        out
                    },
                    x,
                )
            }

            fn guards(&self) -> &[GuardInfo] {
                &GUARDS[..1 + self.strikes.len()]
            }

            fn guard(&self, i: usize, x: &SVector<f64, $s>) -> f64 {
                let q: [f64; $n] = core::array::from_fn(|k| x[2 * k]);
                match self.strike(i) {
                    Some(s) => self.on_slope(&s.foot_chain, &q)[0],
                    None => self.on_slope(&self.root_tip_chain, &q)[0],
                }
            }

            fn guard_gradient(&self, i: usize, x: &SVector<f64, $s>) -> SVector<f64, $s> {
                let chain = match self.strike(i) {
                    Some(s) => &s.foot_chain,
                    None => &self.root_tip_chain,
                };
                let j = jacobian(
                    |v: &[Dual64; $s]| {
                        let q: [Dual64; $n] = core::array::from_fn(|k| v[2 * k]);
                        [self.on_slope(chain, &q)[0]]
                    },
                    x,
                );
                j.transpose()
            }

            fn guard_enabled(&self, i: usize, x: &SVector<f64, $s>) -> bool {
                let q: [f64; $n] = core::array::from_fn(|k| x[2 * k]);
                match self.strike(i) {
                    Some(s) => {
                        let ahead = self.on_slope(&s.foot_chain, &q)[1];
                        if s.behind {
                            ahead < -s.min_ahead_m
                        } else {
                            ahead > s.min_ahead_m
                        }
                    }
                    None => true,
                }
            }

            fn reset(&self, i: usize, x: &SVector<f64, $s>) -> SVector<f64, $s> {
                let s = self.strike(i).unwrap_or(&self.strikes[0]);
                SVector::from_column_slice(&self.reset_generic(s, x.as_slice()))
            }

            fn reset_jacobian(&self, i: usize, x: &SVector<f64, $s>) -> SMatrix<f64, $s, $s> {
                let s = self.strike(i).unwrap_or(&self.strikes[0]);
                jacobian(
                    |v: &[Dual64; $s]| {
                        let r = self.reset_generic(s, v);
                        core::array::from_fn(|i| r[i])
                    },
                    x,
                )
            }
        }
    };
}

macro_rules! controlled_linkage {
    ($n:literal, $s:literal) => {
        /// The linkage driven by its motors (U must be [`LinkageSystem::input_count`]; extra
        /// inputs are ignored, missing ones are zero).
        impl<const U: usize> ControlledField<$s, U> for LinkageSystem<$n> {
            fn field_u(
                &self,
                _t_s: f64,
                x: &SVector<f64, $s>,
                u: &SVector<f64, U>,
            ) -> SVector<f64, $s> {
                debug_assert_eq!(U, self.motors.len());
                let mut out = SVector::<f64, $s>::zeros();
                let tau = self.generalized_forces(u.as_slice());
                self.field_tau_into(x.as_slice(), tau, out.as_mut_slice());
                out
            }

            fn field_u_jacobians(
                &self,
                _t_s: f64,
                x: &SVector<f64, $s>,
                u: &SVector<f64, U>,
            ) -> (SMatrix<f64, $s, $s>, SMatrix<f64, $s, U>) {
                let tau = self.generalized_forces(u.as_slice());
                let fx = jacobian(
                    |v: &[Dual64; $s]| {
                        let mut out = [Dual64::from(0.0); $s];
                        let t: [Dual64; $n] = core::array::from_fn(|k| Dual64::from(tau[k]));
                        self.field_tau_into(v, t, &mut out);
                        out
                    },
                    x,
                );
                // ∂q̈/∂u = M⁻¹ B, column by column (the rates do not depend on u).
                let q: [f64; $n] = core::array::from_fn(|k| x[2 * k]);
                let mass = self.model.dynamics(&q, &[0.0; $n]).mass;
                let mut fu = SMatrix::<f64, $s, U>::zeros();
                for j in 0..U {
                    let mut e = [0.0; U];
                    e[j] = 1.0;
                    let b = self.generalized_forces(&e);
                    let col = solve(mass, b).unwrap_or([f64::NAN; $n]);
                    for k in 0..$n {
                        fu[(2 * k + 1, j)] = col[k];
                    }
                }
                (fx, fu)
            }
        }
    };
}

controlled_linkage!(1, 2);
controlled_linkage!(2, 4);
controlled_linkage!(3, 6);

hybrid_linkage!(1, 2);
hybrid_linkage!(2, 4);
hybrid_linkage!(3, 6);
hybrid_linkage!(4, 8);
hybrid_linkage!(5, 10);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::methods::poincare::{
        ReturnOptions, Section, multipliers, return_jacobian, return_jacobian_fd, return_map,
    };
    use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
    use crate::systems::compass::model::{CompassBiped, CompassParams};
    use crate::systems::linkage::model::LinkSpec;
    use nalgebra::{Matrix3, Matrix3x4, Matrix4x3, Vector3, Vector4};

    fn compass_system(p: &CompassParams) -> LinkageSystem<2> {
        super::super::compass::compass_system(p).unwrap()
    }

    /// The compass's section Γ+ in linkage angles: z = (q1, q̇1, q̇2), q2 = −q1 − 2ψ, the swing
    /// leg's linkage angle q2 + π.
    struct GammaPlus(f64);

    impl Section<4, 3> for GammaPlus {
        fn lift(&self, z: &Vector3<f64>) -> Vector4<f64> {
            Vector4::new(z[0], z[1], -z[0] - 2.0 * self.0 + PI, z[2])
        }
        fn coords(&self, x: &Vector4<f64>) -> Vector3<f64> {
            Vector3::new(x[0], x[1], x[3])
        }
        fn lift_jacobian(&self, _z: &Vector3<f64>) -> Matrix4x3<f64> {
            Matrix4x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, -1.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        }
        fn coords_jacobian(&self, _x: &Vector4<f64>) -> Matrix3x4<f64> {
            Matrix3x4::new(1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
        }
    }

    /// The derivation's proof: the compass written as a linkage walks the hand-written
    /// compass's gait — its own Newton solve lands on the same x*(0+), the same Te and the
    /// same multipliers.
    #[test]
    fn the_compass_linkage_walks_the_compass_gait() {
        let p = CompassParams::default();
        let sys = compass_system(&p);
        let section = GammaPlus(p.slope_rad);
        let opts = ReturnOptions {
            sim: crate::dynamics::SimOptions::with_tol(1e-13),
            max_time_s: 5.0,
        };
        // Newton on the linkage's own return map from a rough guess.
        let mut z = Vector3::new(0.2, -1.0, -0.3);
        let mut jac = Matrix3::zeros();
        for _ in 0..30 {
            let (r, j) = return_jacobian(&sys, &section, &z, &opts).unwrap();
            jac = j;
            let res = r.z - z;
            if res.norm() < 1e-13 {
                break;
            }
            z -= (j - Matrix3::identity()).try_inverse().unwrap() * res;
        }
        let r = return_map(&sys, &section, &z, &opts).unwrap();
        assert!((r.z - z).norm() < 1e-12, "residual {}", (r.z - z).norm());
        let gait = find_gait_cold(&p, &GaitOptions::default()).unwrap();
        let hand = gait.fixed_point;
        let dz = [z[0] - hand[0], z[1] - hand[1], z[2] - hand[3]];
        assert!(
            dz.iter().all(|d| d.abs() < 1e-10),
            "x*(0+) differs by {dz:?}"
        );
        assert!(
            (r.time_s - gait.period_s).abs() < 1e-10,
            "Te {} vs {}",
            r.time_s,
            gait.period_s
        );
        let ml = multipliers(&jac);
        let mh = &gait.multipliers;
        let worst = ml
            .iter()
            .zip(mh.iter())
            .map(|(a, b)| (a - b).norm())
            .fold(0.0, f64::max);
        println!(
            "compass linkage vs hand-written: x*(0+) {:.1e}, Te {:.1e} s, multipliers {worst:.1e}",
            dz.iter().map(|d| d.abs()).fold(0.0, f64::max),
            (r.time_s - gait.period_s).abs()
        );
        for (a, b) in ml.iter().zip(mh.iter()) {
            assert!((a - b).norm() < 1e-9, "multipliers {ml:?} vs {mh:?}");
        }
        // The second route on the linkage itself.
        let fd = return_jacobian_fd(&sys, &section, &z, 1e-5, &opts).unwrap();
        assert!((fd - jac).amax() < 1e-6, "variational {jac} vs fd {fd}");
        // And the impact map equals the hand-written one (Goswami's momentum balance).
        let hand_model = CompassBiped::new(p).unwrap();
        let pre = gait.pre_impact;
        let lx = Vector4::new(pre[0], pre[1], pre[2] + PI, pre[3]);
        let post = sys.reset(FOOT_STRIKE, &lx);
        let want = hand_model.reset(0, &pre);
        let want = Vector4::new(want[0], want[1], want[2] + PI, want[3]);
        assert!((post - want).amax() < 1e-12, "reset {post} vs {want}");
        let dl = sys.reset_jacobian(FOOT_STRIKE, &lx);
        let dh = hand_model.reset_jacobian(0, &pre);
        assert!((dl - dh).amax() < 1e-11, "reset Jacobians\n{dl}\n{dh}");
    }

    /// Angular momentum about a world point `c` (relative to the contact), kg·m²/s.
    fn momentum_about<const N: usize>(
        m: &LinkageModel,
        q: &[f64; N],
        dq: &[f64; N],
        c: [f64; 2],
    ) -> f64 {
        let mut h = 0.0;
        for (mass, chain) in m.mass_points() {
            let p = chain_position(chain, q);
            let j = chain_jacobian(chain, q);
            let v = (0..N).fold([0.0, 0.0], |v, k| {
                [v[0] + j[k][0] * dq[k], v[1] + j[k][1] * dq[k]]
            });
            h += mass * ((p[0] - c[0]) * v[1] - (p[1] - c[1]) * v[0]);
        }
        h + m
            .inertias_kg_m2()
            .iter()
            .zip(dq)
            .map(|(i, w)| i * w)
            .sum::<f64>()
    }

    /// The extended-coordinate impact of a three-link biped with a torso (legs with inertia,
    /// a torso on the hip): the angular momentum about the new contact is the same before and
    /// after the strike, the new foot's velocity is zero, and the coordinates are relabelled
    /// (the legs trade roles, the torso keeps its angle).
    #[test]
    fn a_torso_biped_strike_keeps_the_angular_momentum_about_the_new_foot() {
        let linkage = crate::systems::linkage::model::Linkage {
            links: vec![
                LinkSpec::new("stance", None, 1.0, 5.0, 0.5, 0.3).with_point_mass(1.0, 15.0),
                LinkSpec::new("torso", Some((0, 1.0)), 1.0, 10.0, 0.5, 0.8),
                LinkSpec::new("swing", Some((0, 1.0)), 1.0, 5.0, 0.5, 0.3),
            ],
            gravity_m_s2: 9.8,
        };
        let model = linkage.model().unwrap();
        let sys = LinkageSystem::<3>::new(
            model.clone(),
            1.0,
            0.0,
            &StrikeSpec {
                foot: PointRef {
                    link: 2,
                    along_m: 1.0,
                    across_m: 0.0,
                },
                min_ahead_m: 0.05,
                behind: false,
                relabel: vec![(2, PI), (1, 0.0), (0, PI)],
            },
        )
        .unwrap();
        // Legs symmetric about the vertical (both feet on flat ground), torso leaning.
        let (q1, qt, q2) = (-0.25, 0.1, 0.25 + PI);
        let x = nalgebra::SVector::<f64, 6>::new(q1, 1.1, qt, -0.4, q2, 2.3);
        assert!(sys.guard(FOOT_STRIKE, &x).abs() < 1e-14);
        assert!(sys.guard_enabled(FOOT_STRIKE, &x));
        let post = sys.reset(FOOT_STRIKE, &x);
        let (q, dq) = ([x[0], x[2], x[4]], [x[1], x[3], x[5]]);
        let (qp, dqp) = ([post[0], post[2], post[4]], [post[1], post[3], post[5]]);
        let foot = chain_position(&model.point_chain(2, 1.0, 0.0), &q);
        let before = momentum_about(&model, &q, &dq, foot);
        let after = momentum_about(&model, &qp, &dqp, [0.0, 0.0]);
        assert!(
            (before - after).abs() < 1e-12 * before.abs().max(1.0),
            "H {before} → {after}"
        );
        // The old contact (now the swing foot) is where the old stance foot was.
        let old_contact = chain_position(&model.point_chain(2, 1.0, 0.0), &qp);
        assert!(
            (old_contact[0] + foot[0]).abs() < 1e-14 && (old_contact[1] + foot[1]).abs() < 1e-14
        );
        assert!((qp[1] - qt).abs() < 1e-14, "the torso keeps its angle");
        // The Jacobian of the reset by dual numbers against central differences.
        let dr = sys.reset_jacobian(FOOT_STRIKE, &x);
        for k in 0..6 {
            let e = 1e-6;
            let (mut xp, mut xm) = (x, x);
            xp[k] += e;
            xm[k] -= e;
            let fd = (sys.reset(FOOT_STRIKE, &xp) - sys.reset(FOOT_STRIKE, &xm)) / (2.0 * e);
            assert!(
                (fd - dr.column(k)).amax() < 1e-7,
                "column {k}: {fd} vs {}",
                dr.column(k)
            );
        }
    }

    #[test]
    fn a_bad_relabel_is_refused() {
        let p = CompassParams::default();
        let l = p.a_m + p.b_m;
        let model = compass_system(&p).model().clone();
        let e = LinkageSystem::<2>::new(
            model,
            l,
            p.slope_rad,
            &StrikeSpec {
                foot: PointRef {
                    link: 1,
                    along_m: l,
                    across_m: 0.0,
                },
                min_ahead_m: 0.0,
                behind: false,
                relabel: vec![(0, PI), (0, PI)],
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("relabel"), "{e}");
    }
}
