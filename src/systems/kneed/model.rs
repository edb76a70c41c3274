//! McGeer's passive walker with knees (issue 15's stretch), with the parameters of Hsu Chen's
//! MIT thesis (2007): a hybrid cycle with two jumps per step and a change in the number of
//! degrees of freedom.
//!
//! **Modes.** After a heel strike the swing leg's knee is free: three links (the stance leg,
//! straight; the swing thigh; the swing shank), the equations derived from the three-link
//! linkage. When the shank swings forward into line with the thigh, the **knee strike** — a
//! plastic impact with the constraint q_shank = q_thigh, [[M, −Aᵀ], [A, 0]] [q̇⁺; Λ] = [M q̇⁻; 0]
//! with A = [0, 1, −1] — locks the knee: two degrees of freedom, the equations derived from
//! the two-link linkage of the straight legs. The **heel strike** of the straight swing leg is
//! the two-link linkage's own strike (extended-coordinate impact and relabelling); the new
//! swing leg's knee is free again.
//!
//! **State.** One vector for both modes, (q0, q̇0, q1, q̇1, q2, q̇2, mode): the linkage angles
//! of the stance leg, the swing thigh and the swing shank, and mode 0 (knee free) or 1
//! (locked; then q2 = q1 and q̇2 = q̇1 and the shank follows the thigh). The variational
//! equations run on the whole vector; the mode's row is zero.
//!
//! **Return map.** On the post-heel-strike section the knee is straight and its rates equal
//! (the new swing leg was the rigid stance leg), and the trailing foot is on the slope
//! (q1 = π − q0 − 2ψ for equal legs): three coordinates z = (q0, q̇0, q̇1), so the stride map
//! (through the knee strike and the heel strike) has three multipliers — the dimension that
//! changes across the modes is handled by the section living in the lower-dimensional mode.

use std::f64::consts::PI;

use nalgebra::{Matrix3, SMatrix, SVector, Vector3, Vector4};
use num_dual::{Dual64, DualNum};

use crate::dynamics::autodiff::jacobian;
use crate::dynamics::{
    CrossingDirection, EventRecord, FlowState, GuardInfo, GuardKind, HybridSim, HybridSystem,
    SimOptions,
};
use crate::methods::newton::{self, NewtonError, NewtonOptions};
use crate::methods::poincare::Section;
use crate::systems::linkage::gait::PostStrike;
use crate::systems::linkage::hybrid::{
    FOOT_STRIKE, LinkageSystem, PointRef, StrikeSpec, SystemError,
};
use crate::systems::linkage::model::{LinkSpec, Linkage, LinkageModel, solve};

/// The state: (q0, q̇0, q1, q̇1, q2, q̇2, mode).
pub type KneedState = SVector<f64, 7>;

/// The state's names (the mode: 0 while the knee swings free, 1 once it is locked).
pub const STATE_NAMES: [&str; 7] = [
    "q0_rad",
    "dq0_rad_s",
    "q1_rad",
    "dq1_rad_s",
    "q2_rad",
    "dq2_rad_s",
    "mode",
];

/// Index of the knee-strike guard.
pub const KNEE_STRIKE: usize = 0;
/// Index of the fall guard (the hip reaches the slope).
pub const KNEED_FALL: usize = 1;
/// Index of the heel-strike guard.
pub const HEEL_STRIKE: usize = 2;

const GUARDS: [GuardInfo; 3] = [
    GuardInfo {
        name: "knee strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
    GuardInfo {
        name: "fall (the hip reached the slope)",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Terminal,
    },
    GuardInfo {
        name: "heel strike",
        direction: CrossingDirection::Decreasing,
        kind: GuardKind::Reset,
    },
];

/// Hsu Chen's walker (thesis table; lengths in m, masses in kg): leg length L = a1 + b1 +
/// a2 + b2; shank of length a1 + b1 with its mass ms at a1 from the foot; thigh of length
/// a2 + b2 with its mass mt at a2 from the knee; hip mass mh.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KneedParams {
    /// Foot to the shank's centre of mass, m.
    pub a1_m: f64,
    /// Shank's centre of mass to the knee, m.
    pub b1_m: f64,
    /// Knee to the thigh's centre of mass, m.
    pub a2_m: f64,
    /// Thigh's centre of mass to the hip, m.
    pub b2_m: f64,
    /// Hip mass, kg.
    pub hip_mass_kg: f64,
    /// Thigh mass, kg.
    pub thigh_mass_kg: f64,
    /// Shank mass, kg.
    pub shank_mass_kg: f64,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
    /// Slope, rad.
    pub slope_rad: f64,
}

impl Default for KneedParams {
    fn default() -> Self {
        Self {
            a1_m: 0.375,
            b1_m: 0.125,
            a2_m: 0.175,
            b2_m: 0.325,
            hip_mass_kg: 0.5,
            thigh_mass_kg: 0.5,
            shank_mass_kg: 0.05,
            gravity_m_s2: 9.81,
            slope_rad: 0.0504,
        }
    }
}

impl KneedParams {
    /// Shank length, m.
    pub fn shank_m(&self) -> f64 {
        self.a1_m + self.b1_m
    }
    /// Thigh length, m.
    pub fn thigh_m(&self) -> f64 {
        self.a2_m + self.b2_m
    }
    /// Leg length, m.
    pub fn leg_m(&self) -> f64 {
        self.shank_m() + self.thigh_m()
    }

    /// The straight stance leg from the foot: its shank as its own mass, the thigh's and the
    /// hip's as point masses along it (the same in both modes).
    fn stance_leg(&self) -> LinkSpec {
        let (ls, l) = (self.shank_m(), self.leg_m());
        LinkSpec::new("stance leg", None, l, self.shank_mass_kg, self.a1_m, 0.0)
            .with_point_mass(ls + self.a2_m, self.thigh_mass_kg)
            .with_point_mass(l, self.hip_mass_kg)
    }

    /// The knee-free linkage: the straight stance leg (shank, thigh and hip masses along it,
    /// from the foot), the swing thigh from the hip, the swing shank from the knee.
    pub fn free_linkage(&self) -> Linkage {
        let (ls, lt, l) = (self.shank_m(), self.thigh_m(), self.leg_m());
        Linkage {
            links: vec![
                self.stance_leg(),
                LinkSpec::new(
                    "swing thigh",
                    Some((0, l)),
                    lt,
                    self.thigh_mass_kg,
                    self.b2_m,
                    0.0,
                ),
                LinkSpec::new(
                    "swing shank",
                    Some((1, lt)),
                    ls,
                    self.shank_mass_kg,
                    self.b1_m,
                    0.0,
                ),
            ],
            gravity_m_s2: self.gravity_m_s2,
        }
    }

    /// The knee-locked linkage: both legs straight.
    pub fn locked_linkage(&self) -> Linkage {
        let (lt, l) = (self.thigh_m(), self.leg_m());
        Linkage {
            links: vec![
                self.stance_leg(),
                LinkSpec::new(
                    "swing leg",
                    Some((0, l)),
                    l,
                    self.thigh_mass_kg,
                    self.b2_m,
                    0.0,
                )
                .with_point_mass(lt + self.b1_m, self.shank_mass_kg),
            ],
            gravity_m_s2: self.gravity_m_s2,
        }
    }
}

/// The kneed walker as one hybrid system over both modes.
#[derive(Clone, Debug)]
pub struct KneedWalker {
    slope_rad: f64,
    free: LinkageModel,
    free_linkage: Linkage,
    locked: LinkageSystem<2>,
    section: PostStrike<2>,
    hip_chain: Vec<crate::systems::linkage::model::Term>,
}

/// The locked linkage of `l`: the child `c` merged into its parent `p` (its mass a point mass
/// on the parent at the child's centre of mass, its point masses moved onto the parent, its
/// inertia added — the two turn together), the parent as long as both.
pub fn merged(l: &Linkage, p: usize, c: usize) -> Linkage {
    let mut links = l.links.clone();
    let child = links.remove(c);
    let at = child.parent.map_or(0.0, |(_, a)| a);
    let parent = &mut links[p];
    if child.mass_kg > 0.0 {
        parent.point_masses.push((at + child.com_m, child.mass_kg));
    }
    for &(d, m) in &child.point_masses {
        parent.point_masses.push((at + d, m));
    }
    parent.inertia_kg_m2 += child.inertia_kg_m2;
    parent.length_m = at + child.length_m;
    Linkage {
        links,
        gravity_m_s2: l.gravity_m_s2,
    }
}

impl KneedWalker {
    /// Hsu Chen's walker of `params`.
    pub fn new(params: KneedParams) -> Result<Self, SystemError> {
        let foot = PointRef {
            link: 2,
            along_m: params.shank_m(),
            across_m: 0.0,
        };
        let min_ahead = crate::systems::linkage::compass::STRIKE_AHEAD_FRACTION * params.leg_m();
        Self::from_parts(
            params.free_linkage(),
            foot,
            min_ahead,
            vec![(1, PI), (0, PI)],
            params.slope_rad,
        )
    }

    /// The walker of a linkage scenario with `[linkage.lock]` (the knee joining links 1 and
    /// 2; its strike's relabelling for the straight legs is the first two pairs).
    pub fn from_scenario(
        sc: &crate::systems::linkage::scenario::LinkageScenario,
    ) -> Result<Self, SystemError> {
        if sc.lock != Some([1, 2]) {
            return Err(SystemError::Model(
                "a kneed walker needs [linkage.lock] joining links 2 and 3 (the swing thigh and shank)".into(),
            ));
        }
        Self::from_parts(
            sc.linkage.clone(),
            sc.strike.foot,
            sc.strike.min_ahead_m,
            sc.strike.relabel[..2].to_vec(),
            sc.slope_rad,
        )
    }

    fn from_parts(
        free_linkage: Linkage,
        foot: PointRef,
        min_ahead_m: f64,
        relabel: Vec<(usize, f64)>,
        slope_rad: f64,
    ) -> Result<Self, SystemError> {
        let model = |l: &Linkage| l.model().map_err(|e| SystemError::Model(e.to_string()));
        let free = model(&free_linkage)?;
        let locked_linkage = merged(&free_linkage, 1, 2);
        let locked_model = model(&locked_linkage)?;
        let root = free_linkage.links[0].length_m;
        let strike = StrikeSpec {
            foot: PointRef {
                link: 1,
                along_m: free_linkage.links[1].length_m + foot.along_m,
                across_m: foot.across_m,
            },
            min_ahead_m,
            behind: false,
            relabel,
        };
        let locked = LinkageSystem::<2>::new(locked_model, root, slope_rad, &strike)?;
        // The section through a mirrored posture: the lift's Newton puts the trailing foot on
        // the slope from there.
        let section = PostStrike::new(&locked, &[0.2, PI - 0.2 - 2.0 * slope_rad])
            .map_err(|e| SystemError::Model(e.to_string()))?;
        Ok(Self {
            hip_chain: free.point_chain(0, root, 0.0),
            slope_rad,
            free,
            free_linkage,
            locked,
            section,
        })
    }

    /// The slope, rad.
    pub fn slope_rad(&self) -> f64 {
        self.slope_rad
    }

    /// The knee-free linkage (what the views draw).
    pub fn free_linkage(&self) -> &Linkage {
        &self.free_linkage
    }

    /// The state on the post-heel-strike section with coordinates z = (q0, q̇0, q̇1): the
    /// knee straight with equal rates, the trailing foot on the slope, knee free.
    pub fn lift(&self, z: &Vector3<f64>) -> KneedState {
        let x = self.section.lift(z);
        straight(&x)
    }

    /// ∂lift/∂z.
    fn lift_jacobian(&self, z: &Vector3<f64>) -> SMatrix<f64, 7, 3> {
        straight_rows(&self.section.lift_jacobian(z))
    }

    /// The section coordinates of a post-heel-strike state.
    pub fn coords(&self, x: &KneedState) -> Vector3<f64> {
        self.section.coords(&Self::locked_part(x))
    }

    /// The knee-free model (three links).
    pub fn free_model(&self) -> &LinkageModel {
        &self.free
    }

    /// The knee-locked walker (two links), whose strike is the heel strike.
    pub fn locked(&self) -> &LinkageSystem<2> {
        &self.locked
    }

    fn field_generic<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; 7]) -> [T; 7] {
        let zero = T::from(0.0);
        let mut out = [zero; 7];
        if x[6].re() < 0.5 {
            let q = [x[0], x[2], x[4]];
            let dq = [x[1], x[3], x[5]];
            let acc = self
                .free
                .accelerations(&q, &dq, &[zero; 3])
                .unwrap_or([T::from(f64::NAN); 3]);
            out[0] = dq[0];
            out[1] = acc[0];
            out[2] = dq[1];
            out[3] = acc[1];
            out[4] = dq[2];
            out[5] = acc[2];
        } else {
            let q = [x[0], x[2]];
            let dq = [x[1], x[3]];
            let acc = self
                .locked
                .model()
                .accelerations(&q, &dq, &[zero; 2])
                .unwrap_or([T::from(f64::NAN); 2]);
            out[0] = dq[0];
            out[1] = acc[0];
            out[2] = dq[1];
            out[3] = acc[1];
            // The shank follows the thigh.
            out[4] = dq[1];
            out[5] = acc[1];
        }
        out
    }

    /// The knee strike: the plastic impact that locks the knee (the shank's angle set to the
    /// thigh's), in any scalar.
    fn knee_reset<T: DualNum<Primitive = f64> + Copy>(&self, x: &[T; 7]) -> [T; 7] {
        let q = [x[0], x[2], x[4]];
        let dq = [x[1], x[3], x[5]];
        let zero = T::from(0.0);
        let m = self.free.dynamics(&q, &[zero; 3]).mass;
        // q̇⁺ = q̇⁻ − M⁻¹Aᵀ (A M⁻¹ Aᵀ)⁻¹ A q̇⁻ with A = [0, 1, −1].
        let a = [zero, T::from(1.0), T::from(-1.0)];
        let nan = [T::from(f64::NAN); 7];
        let Some(mia) = solve(m, a) else {
            return nan;
        };
        let ama = mia[1] - mia[2];
        let adq = dq[1] - dq[2];
        let lam = adq / ama;
        let post: [T; 3] = core::array::from_fn(|k| dq[k] - mia[k] * lam);
        [x[0], post[0], x[2], post[1], x[2], post[1], T::from(1.0)]
    }

    fn locked_part(x: &KneedState) -> Vector4<f64> {
        Vector4::new(x[0], x[1], x[2], x[3])
    }
}

impl HybridSystem<7> for KneedWalker {
    fn field(&self, _t_s: f64, x: &KneedState) -> KneedState {
        let xs: [f64; 7] = core::array::from_fn(|k| x[k]);
        KneedState::from(self.field_generic(&xs))
    }

    fn field_jacobian(&self, _t_s: f64, x: &KneedState) -> SMatrix<f64, 7, 7> {
        jacobian(|v: &[Dual64; 7]| self.field_generic(v), x)
    }

    fn guards(&self) -> &[GuardInfo] {
        &GUARDS
    }

    fn guard(&self, i: usize, x: &KneedState) -> f64 {
        match i {
            // Thigh minus shank: the shank lags while the knee is bent, and the strike is
            // the shank reaching the thigh. Constant once locked.
            KNEE_STRIKE => {
                if x[6] < 0.5 {
                    x[2] - x[4]
                } else {
                    1.0
                }
            }
            KNEED_FALL => {
                let q = [x[0], x[2], x[4]];
                let [px, py] = crate::systems::linkage::model::chain_position(&self.hip_chain, &q);
                let (s, c) = self.slope_rad.sin_cos();
                px * s + py * c
            }
            _ => self.locked.guard(FOOT_STRIKE, &Self::locked_part(x)),
        }
    }

    fn guard_gradient(&self, i: usize, x: &KneedState) -> KneedState {
        let mut g = KneedState::zeros();
        match i {
            KNEE_STRIKE => {
                if x[6] < 0.5 {
                    g[2] = 1.0;
                    g[4] = -1.0;
                }
            }
            KNEED_FALL => {
                let j = jacobian(
                    |v: &[Dual64; 7]| {
                        let q = [v[0], v[2], v[4]];
                        let [px, py] =
                            crate::systems::linkage::model::chain_position(&self.hip_chain, &q);
                        let (s, c) = self.slope_rad.sin_cos();
                        [px * s + py * c]
                    },
                    x,
                );
                g = j.transpose();
            }
            _ => {
                let l = self
                    .locked
                    .guard_gradient(FOOT_STRIKE, &Self::locked_part(x));
                for k in 0..4 {
                    g[k] = l[k];
                }
            }
        }
        g
    }

    fn guard_enabled(&self, i: usize, x: &KneedState) -> bool {
        match i {
            KNEE_STRIKE => x[6] < 0.5,
            KNEED_FALL => true,
            _ => {
                x[6] >= 0.5
                    && self
                        .locked
                        .guard_enabled(FOOT_STRIKE, &Self::locked_part(x))
            }
        }
    }

    fn reset(&self, i: usize, x: &KneedState) -> KneedState {
        if i == KNEE_STRIKE {
            let xs: [f64; 7] = core::array::from_fn(|k| x[k]);
            return KneedState::from(self.knee_reset(&xs));
        }
        let p = self.locked.reset(FOOT_STRIKE, &Self::locked_part(x));
        // The new swing leg (the old stance leg) straight, its knee free.
        straight(&p)
    }

    fn reset_jacobian(&self, i: usize, x: &KneedState) -> SMatrix<f64, 7, 7> {
        if i == KNEE_STRIKE {
            return jacobian(|v: &[Dual64; 7]| self.knee_reset(v), x);
        }
        let j4 = self
            .locked
            .reset_jacobian(FOOT_STRIKE, &Self::locked_part(x));
        let mut j = SMatrix::<f64, 7, 7>::zeros();
        j.fixed_columns_mut::<4>(0).copy_from(&straight_rows(&j4));
        j
    }
}

/// The knee-free state with the knee straight of a two-link (straight-legs) state: the shank
/// as the thigh, mode 0.
fn straight(x: &nalgebra::Vector4<f64>) -> KneedState {
    KneedState::from([x[0], x[1], x[2], x[3], x[2], x[3], 0.0])
}

/// The rows of a derivative of [`straight`]'s argument as rows of the seven-component state
/// (the shank's rows are the thigh's; the mode's is zero).
fn straight_rows<const C: usize>(m: &SMatrix<f64, 4, C>) -> SMatrix<f64, 7, C> {
    let mut j = SMatrix::<f64, 7, C>::zeros();
    j.fixed_rows_mut::<4>(0).copy_from(m);
    j.fixed_rows_mut::<2>(4).copy_from(&m.fixed_rows::<2>(2));
    j
}

/// One stride from the section: the knee strike, then the heel strike.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stride {
    /// P(z).
    pub z: Vector3<f64>,
    /// Time of the knee strike, s.
    pub knee_time_s: f64,
    /// Time of the heel strike (the step), s.
    pub step_time_s: f64,
    /// The state just before the knee strike.
    pub pre_knee: KneedState,
    /// Just before the heel strike.
    pub pre_heel: KneedState,
}

/// Why a stride failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum StrideError {
    /// The simulation failed or the walker fell.
    #[error("{0}")]
    Sim(String),
    /// The events came in the wrong order (a heel strike with the knee bent cannot happen:
    /// its guard is off; this is two knee strikes or none).
    #[error("the stride did not end with a knee strike then a heel strike ({0})")]
    Order(String),
}

/// The knee strike, then the heel strike, from `x0` (plain or with the variational
/// equations carried along).
#[allow(clippy::type_complexity)]
fn knee_then_heel<X: FlowState<7>>(
    w: &KneedWalker,
    x0: X,
    opts: SimOptions,
) -> Result<(EventRecord<X>, EventRecord<X>), StrideError> {
    let err = |e: crate::dynamics::SimError| StrideError::Sim(e.to_string());
    let mut sim = HybridSim::new(w, 0.0, x0, opts).map_err(err)?;
    let mut next = |after_s: f64, guard: usize, what: &str| {
        let ev = sim
            .advance(after_s + 10.0)
            .map_err(err)?
            .ok_or_else(|| StrideError::Order(format!("no {what} within 10 s")))?;
        if ev.guard != guard {
            return Err(StrideError::Order(format!(
                "{} instead of the {what}",
                GUARDS[ev.guard].name
            )));
        }
        Ok(ev)
    };
    let knee = next(0.0, KNEE_STRIKE, "knee strike")?;
    let heel = next(knee.t_s, HEEL_STRIKE, "heel strike")?;
    Ok((knee, heel))
}

/// P(z) (and with `variational`, its Jacobian by the variational equations with the saltation
/// matrices of both impacts).
pub fn stride(
    w: &KneedWalker,
    z: &Vector3<f64>,
    tol: f64,
    variational: bool,
) -> Result<(Stride, Option<Matrix3<f64>>), StrideError> {
    let x0 = w.lift(z);
    let opts = SimOptions::with_tol(tol);
    if !variational {
        let (knee, heel) = knee_then_heel(w, x0, opts)?;
        return Ok((
            Stride {
                z: w.coords(&heel.post),
                knee_time_s: knee.t_s,
                step_time_s: heel.t_s,
                pre_knee: knee.pre,
                pre_heel: heel.pre,
            },
            None,
        ));
    }
    let (knee, heel) = knee_then_heel(w, crate::dynamics::Variational::identity_at(x0), opts)?;
    let t = heel.t_s;
    let f_minus = w.field(t, &heel.pre.x);
    let f_plus = w.field(t, &heel.post.x);
    let n = w.guard_gradient(HEEL_STRIKE, &heel.pre.x);
    // The post-strike state's own derivative (the strike's time moves with the start).
    let dp = heel.post.phi - f_plus * (n.transpose() * heel.pre.phi) / n.dot(&f_minus);
    let c4 = w
        .section
        .coords_jacobian(&KneedWalker::locked_part(&heel.post.x));
    let mut c = SMatrix::<f64, 3, 7>::zeros();
    c.fixed_columns_mut::<4>(0).copy_from(&c4);
    let j = c * dp * w.lift_jacobian(z);
    Ok((
        Stride {
            z: w.coords(&heel.post.x),
            knee_time_s: knee.t_s,
            step_time_s: t,
            pre_knee: knee.pre.x,
            pre_heel: heel.pre.x,
        },
        Some(j),
    ))
}

/// The Jacobian of P by central differences with steps h (1 + |z_k|).
pub fn stride_jacobian_fd(
    w: &KneedWalker,
    z: &Vector3<f64>,
    h: f64,
    tol: f64,
) -> Result<Matrix3<f64>, StrideError> {
    let mut j = Matrix3::zeros();
    for k in 0..3 {
        let hk = h * (1.0 + z[k].abs());
        let (mut zp, mut zm) = (*z, *z);
        zp[k] += hk;
        zm[k] -= hk;
        let p = stride(w, &zp, tol, false)?.0.z;
        let m = stride(w, &zm, tol, false)?.0.z;
        j.set_column(k, &((p - m) / (2.0 * hk)));
    }
    Ok(j)
}

/// The kneed walker's period-1 gait.
#[derive(Clone, Debug, PartialEq)]
pub struct KneedGait {
    /// z* = (q0, q̇0, q̇1) just after the heel strike.
    pub z: Vector3<f64>,
    /// The stride there.
    pub stride: Stride,
    /// |P(z*) − z*|.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Multipliers by the variational equations (re, im), by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// By central differences of the stride map.
    pub multipliers_fd: Vec<[f64; 2]>,
    /// Largest distance between the two spectra.
    pub routes_distance: f64,
}

/// Newton shooting on the stride map from `guess` ([`newton::fixed_point`]), the Jacobian by
/// the variational equations.
pub fn find_gait(
    w: &KneedWalker,
    guess: &Vector3<f64>,
    tol: f64,
) -> Result<KneedGait, StrideError> {
    let newton = NewtonOptions {
        tol: 1e-11,
        stall_tol: 1e-9,
        max_iterations: 30,
    };
    let fp = newton::fixed_point(guess, &newton, |z| {
        let (s, j) = stride(w, z, tol, true)?;
        Ok((s.z, j.unwrap_or_else(Matrix3::zeros), s))
    })
    .map_err(|e| match e {
        NewtonError::Start(e) => e,
        NewtonError::Singular { .. } => StrideError::Sim("singular Newton matrix".into()),
        other => {
            let (residual, iterations) = other.progress().unwrap_or((f64::NAN, 0));
            StrideError::Sim(format!(
                "no gait: Newton's residual stayed at {residual:.3e} after {iterations} iterations"
            ))
        }
    })?;
    let (z, j, s, iterations) = (fp.z, fp.jacobian, fp.value, fp.iterations);
    let jfd = stride_jacobian_fd(w, &z, 1e-6, tol)?;
    let mv = crate::methods::poincare::multipliers(&j);
    let mf = crate::methods::poincare::multipliers(&jfd);
    let pairs = |v: &[nalgebra::Complex<f64>]| v.iter().map(|c| [c.re, c.im]).collect();
    Ok(KneedGait {
        residual: fp.residual,
        z,
        stride: s,
        iterations,
        routes_distance: crate::methods::poincare::spectrum_distance(&mv, &mf),
        multipliers: pairs(&mv),
        multipliers_fd: pairs(&mf),
    })
}

/// A guess of Hsu Chen's gait: the stance leg 0.19 rad behind the vertical at −1.1 rad/s, the
/// swing leg following slowly.
pub const GAIT_GUESS: [f64; 3] = [0.1877, -1.1014, -0.0399];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::systems::linkage::model::{chain_jacobian, chain_position};

    /// Hsu Chen's hand-written equations of the knee-free phase (thesis, ch. 3, as transcribed
    /// in a public port of it): H(q) q̈ + B(q, q̇) q̇ + G(q) = 0 in his angles (the stance leg
    /// from the upward vertical, the swing thigh and shank from the downward one: ours minus
    /// π). One sign is corrected: the port has h233 = +ms lt b1 sin(q3 − q2), the Lagrangian
    /// of H23 = ms lt b1 cos(q3 − q2) gives −ms lt b1 sin(q3 − q2) (∂H23/∂q3 q̇3² in row 2, its
    /// negative in row 3) — what the derived model has; with the port's sign they differ by
    /// exactly 2 ms lt b1 sin(q3 − q2) q̇3².
    fn hsu_free(p: &KneedParams, q: [f64; 3], dq: [f64; 3]) -> ([[f64; 3]; 3], [f64; 3], [f64; 3]) {
        let (a1, b1, a2, b2) = (p.a1_m, p.b1_m, p.a2_m, p.b2_m);
        let (mh, mt, ms, g) = (
            p.hip_mass_kg,
            p.thigh_mass_kg,
            p.shank_mass_kg,
            p.gravity_m_s2,
        );
        let (ls, lt) = (a1 + b1, a2 + b2);
        let l = ls + lt;
        let [q1, q2, q3] = [q[0], q[1] - PI, q[2] - PI];
        let h11 = ms * a1 * a1 + mt * (ls + a2).powi(2) + (mh + ms + mt) * l * l;
        let h12 = -(mt * b2 + ms * lt) * l * (q2 - q1).cos();
        let h13 = -ms * b1 * l * (q3 - q1).cos();
        let h22 = mt * b2 * b2 + ms * lt * lt;
        let h23 = ms * lt * b1 * (q3 - q2).cos();
        let h33 = ms * b1 * b1;
        let h122 = -(mt * b2 + ms * lt) * l * (q1 - q2).sin();
        let h133 = -ms * b1 * l * (q1 - q3).sin();
        let h233 = -ms * lt * b1 * (q3 - q2).sin();
        let bq = [
            h122 * dq[1] * dq[1] + h133 * dq[2] * dq[2],
            -h122 * dq[0] * dq[0] + h233 * dq[2] * dq[2],
            -h133 * dq[0] * dq[0] - h233 * dq[1] * dq[1],
        ];
        let gv = [
            -(ms * a1 + mt * (ls + a2) + (mh + ms + mt) * l) * g * q1.sin(),
            (mt * b2 + ms * lt) * g * q2.sin(),
            ms * b1 * g * q3.sin(),
        ];
        ([[h11, h12, h13], [h12, h22, h23], [h13, h23, h33]], bq, gv)
    }

    #[test]
    #[allow(clippy::needless_range_loop)] // matrix entries by index
    fn the_derived_knee_free_model_is_hsu_chens() {
        let p = KneedParams::default();
        let w = KneedWalker::new(p).unwrap();
        for (q, dq) in [
            ([0.19, PI - 0.29, PI - 0.35], [-1.1, 0.4, 2.0]),
            ([-0.05, PI + 0.26, PI + 0.1], [-0.7, 0.9, 8.0]),
        ] {
            let d = w.free_model().dynamics(&q, &dq);
            let (h, b, g) = hsu_free(&p, q, dq);
            for r in 0..3 {
                for c in 0..3 {
                    assert!((d.mass[r][c] - h[r][c]).abs() < 1e-13, "M[{r}][{c}]");
                }
                assert!(
                    (d.bias[r] - b[r]).abs() < 1e-12,
                    "C q̇[{r}]: {} vs {}",
                    d.bias[r],
                    b[r]
                );
                assert!((d.gravity[r] - g[r]).abs() < 1e-12, "G[{r}]");
            }
            // The locked legs: Hsu's H11, H12 = −(mt b2 + ms (lt + b1)) L cos(q2 − q1),
            // H22 = mt b2² + ms (lt + b1)², G2 = (mt b2 + ms (lt + b1)) g sin q2.
            let (q2, dq2) = ([q[0], q[1]], [dq[0], dq[1]]);
            let dl = w.locked().model().dynamics(&q2, &dq2);
            let k = p.thigh_mass_kg * p.b2_m + p.shank_mass_kg * (p.thigh_m() + p.b1_m);
            let qh = q[1] - PI;
            let l = p.leg_m();
            assert!((dl.mass[0][0] - h[0][0]).abs() < 1e-13);
            assert!((dl.mass[0][1] + k * l * (qh - q[0]).cos()).abs() < 1e-13);
            let h22 =
                p.thigh_mass_kg * p.b2_m.powi(2) + p.shank_mass_kg * (p.thigh_m() + p.b1_m).powi(2);
            assert!((dl.mass[1][1] - h22).abs() < 1e-13);
            assert!((dl.gravity[1] - k * p.gravity_m_s2 * qh.sin()).abs() < 1e-12);
        }
    }

    /// Angular momentum of the masses whose chains are `chains` about `about`.
    fn momentum(
        model: &LinkageModel,
        q: &[f64; 3],
        dq: &[f64; 3],
        about: [f64; 2],
        links: &[usize],
    ) -> f64 {
        let _ = links;
        model
            .mass_points()
            .filter(|(_, chain)| links.is_empty() || chain.iter().any(|(l, _)| links.contains(l)))
            .map(|(m, chain)| {
                let p = chain_position(chain, q);
                let j = chain_jacobian(chain, q);
                let v = [0, 1].map(|k| (0..3).map(|i| j[i][k] * dq[i]).sum::<f64>());
                m * ((p[0] - about[0]) * v[1] - (p[1] - about[1]) * v[0])
            })
            .sum()
    }

    #[test]
    fn the_knee_strike_keeps_both_angular_momenta_and_locks_the_knee() {
        let p = KneedParams::default();
        let w = KneedWalker::new(p).unwrap();
        let g = find_gait(&w, &Vector3::from(GAIT_GUESS), 1e-12).unwrap();
        let pre = g.stride.pre_knee;
        let post = w.reset(KNEE_STRIKE, &pre);
        let q = [pre[0], pre[2], pre[4]];
        let (dq0, dq1) = ([pre[1], pre[3], pre[5]], [post[1], post[3], post[5]]);
        assert_eq!(post[6], 1.0);
        assert!((post[3] - post[5]).abs() < 1e-15 && (post[2] - post[4]).abs() < 1e-15);
        let model = w.free_model();
        // About the stance foot (the only external impulse is there): the whole walker.
        let (a, b) = (
            momentum(model, &q, &dq0, [0.0, 0.0], &[]),
            momentum(model, &q, &dq1, [0.0, 0.0], &[]),
        );
        assert!((a - b).abs() < 1e-13 * a.abs().max(1.0), "{a} vs {b}");
        // About the hip: the swing leg (the knee's impulse is internal to it).
        let hip = chain_position(&model.point_chain(0, p.leg_m(), 0.0), &q);
        let (a, b) = (
            momentum(model, &q, &dq0, hip, &[1, 2]),
            momentum(model, &q, &dq1, hip, &[1, 2]),
        );
        assert!((a - b).abs() < 1e-13 * a.abs().max(1.0), "{a} vs {b}");
        // It dissipates.
        let e = |dq: &[f64; 3]| model.energy_j(&q, dq);
        assert!(e(&dq1) < e(&dq0));
    }

    #[test]
    fn hsu_chens_gait_is_found_and_its_multipliers_agree_by_two_routes() {
        let w = KneedWalker::new(KneedParams::default()).unwrap();
        let g = find_gait(&w, &Vector3::from(GAIT_GUESS), 1e-12).unwrap();
        assert!(g.residual < 1e-11, "{}", g.residual);
        assert!(g.routes_distance < 1e-6, "{}", g.routes_distance);
        let rho = g.multipliers[0][0].hypot(g.multipliers[0][1]);
        assert!(rho < 1.0, "stable: ρ = {rho}");
        // Between the impacts the energy is conserved (both modes).
        let s = &g.stride;
        assert!(s.knee_time_s > 0.0 && s.knee_time_s < s.step_time_s);
        let e_free = |x: &KneedState| {
            w.free_model()
                .energy_j(&[x[0], x[2], x[4]], &[x[1], x[3], x[5]])
        };
        let start = w.lift(&g.z);
        assert!((e_free(&start) - e_free(&s.pre_knee)).abs() < 1e-9);
        let post_knee = w.reset(KNEE_STRIKE, &s.pre_knee);
        assert!((e_free(&post_knee) - e_free(&s.pre_heel)).abs() < 1e-9);
        // The heel strike ends the step with the knee straight and free.
        let post = w.reset(HEEL_STRIKE, &s.pre_heel);
        assert_eq!(post[6], 0.0);
        assert!((w.lift(&g.z) - post).abs().max() < 1e-10);
    }
}
