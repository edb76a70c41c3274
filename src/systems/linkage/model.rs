//! A planar linkage pinned at its stance contact: rigid links in a tree, each with a length,
//! a mass at its centre of mass along the link, an inertia about that centre and point masses
//! along it. The equations of motion M(q) q̈ + h(q, q̇) + G(q) = B u are derived from the
//! description, not typed in.
//!
//! **Coordinates.** q_k is link k's absolute angle from the upward vertical, counter-clockwise,
//! of the direction from its base (the joint to its parent, or the contact for the root) to its
//! tip: d(θ) = (−sin θ, cos θ) — the compass's convention, so that a leg at q points from its
//! foot to the hip along d(q). Absolute angles make every angular velocity a coordinate rate
//! (ω_k = q̇_k) and every point a sum over its chain: a point fixed to link k is
//! p = Σ_{j ∈ chain(k)} w_j ⊗ d(q_j) with constant w_j — the attachment distances along the
//! ancestors, then the point's own (along, across) coordinates in link k's frame — where
//! w ⊗ d is the complex product, (a + ib)(d_x + i d_y): `along` runs along the link, `across`
//! a quarter turn counter-clockwise from it.
//!
//! **Derivation.** With J_p = ∂p/∂q (column j: c_j d′(q_j)) and the velocity-product term
//! q̇ᵀ∇²p q̇ = Σ_j c_j d″(q_j) q̇_j² (d″ = −d), Lagrange's equations of point masses and rigid
//! links read M = Σ_p m_p J_pᵀ J_p + Σ_k I_k e_k e_kᵀ, h = Σ_p m_p J_pᵀ (q̇ᵀ∇²p q̇) (the
//! Coriolis and centrifugal terms C(q, q̇) q̇), G = Σ_p m_p g J_pᵀ e_y. Every function here is
//! generic over the scalar (f64 or a dual number), so the field's Jacobian for the variational
//! equations is exact. Tests check M, h and G against the hand-written compass and h against
//! the Christoffel symbols of M (differentiated by dual numbers), a second route.

use num_dual::DualNum;

/// One rigid link.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkSpec {
    /// Name (for errors and the views).
    pub name: String,
    /// The parent link and where this link's base sits on it (distance from the parent's base
    /// along the parent, m); `None` for the root, whose base is the stance contact.
    pub parent: Option<(usize, f64)>,
    /// Length, m.
    pub length_m: f64,
    /// Mass of the link's body, kg (at `com_m`).
    pub mass_kg: f64,
    /// Centre of mass: distance from the base along the link, m.
    pub com_m: f64,
    /// Moment of inertia about the centre of mass, kg·m².
    pub inertia_kg_m2: f64,
    /// Point masses along the link: (distance from the base, m; mass, kg).
    pub point_masses: Vec<(f64, f64)>,
}

impl LinkSpec {
    /// A link with its body's mass at `com_m` and no point masses.
    pub fn new(
        name: &str,
        parent: Option<(usize, f64)>,
        length_m: f64,
        mass_kg: f64,
        com_m: f64,
        inertia_kg_m2: f64,
    ) -> Self {
        Self {
            name: name.into(),
            parent,
            length_m,
            mass_kg,
            com_m,
            inertia_kg_m2,
            point_masses: Vec::new(),
        }
    }

    /// The link with a point mass `mass_kg` at `at_m` from its base.
    pub fn with_point_mass(mut self, at_m: f64, mass_kg: f64) -> Self {
        self.point_masses.push((at_m, mass_kg));
        self
    }
}

/// A planar linkage: links in a tree (every parent listed before its children) and gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct Linkage {
    /// The links; link 0 is the root.
    pub links: Vec<LinkSpec>,
    /// Gravity, m/s².
    pub gravity_m_s2: f64,
}

/// Why a linkage cannot be used.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LinkageError {
    /// A field out of its range.
    #[error("link {link:?}: {field} = {value} is out of range: it must be {allowed}")]
    Range {
        /// The link's name.
        link: String,
        /// The field.
        field: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: String,
    },
    /// The links do not form a tree rooted at link 0.
    #[error("link {link:?}: {reason}")]
    Tree {
        /// The link's name.
        link: String,
        /// What is wrong.
        reason: String,
    },
}

/// One term w ⊗ d(q_j) of a chain: the link j and w = (along, across), m.
pub type Term = (usize, [f64; 2]);

/// A mass point of the linkage: its mass and its chain p = Σ w_j ⊗ d(q_j).
#[derive(Clone, Debug, PartialEq)]
struct MassPoint {
    mass_kg: f64,
    chain: Vec<Term>,
}

/// A linkage ready to evaluate: its mass points' chains, the links' inertias, gravity.
#[derive(Clone, Debug, PartialEq)]
pub struct LinkageModel {
    dof: usize,
    /// Chain of each link's base.
    base_chains: Vec<Vec<Term>>,
    points: Vec<MassPoint>,
    inertia_kg_m2: Vec<f64>,
    gravity_m_s2: f64,
}

/// d(θ) = (−sin θ, cos θ): a link's direction from base to tip.
#[inline]
fn dir<T: DualNum<Primitive = f64> + Copy>(q: T) -> [T; 2] {
    [-q.sin(), q.cos()]
}

impl Linkage {
    /// Checks the description: a tree rooted at link 0 (each parent before its children),
    /// positive lengths, non-negative masses and inertias, attachments and masses on their
    /// links, some mass, finite gravity.
    pub fn validate(&self) -> Result<(), LinkageError> {
        let range = |l: &LinkSpec, field, value: f64, allowed: &str| LinkageError::Range {
            link: l.name.clone(),
            field,
            value,
            allowed: allowed.into(),
        };
        if self.links.is_empty() {
            return Err(LinkageError::Tree {
                link: String::new(),
                reason: "a linkage needs at least one link".into(),
            });
        }
        let mut total_mass = 0.0;
        for (k, l) in self.links.iter().enumerate() {
            // The ranges of the scenario files' comments: a body, not an astronomical one (a
            // mass of 1e308 kg overflows the equations of motion).
            if !(l.length_m.is_finite() && l.length_m > 0.0 && l.length_m <= 100.0) {
                return Err(range(l, "length_m", l.length_m, "in (0, 100] m"));
            }
            if !(l.mass_kg.is_finite() && (0.0..=1000.0).contains(&l.mass_kg)) {
                return Err(range(l, "mass_kg", l.mass_kg, "in [0, 1000] kg"));
            }
            if !(l.inertia_kg_m2.is_finite() && (0.0..=1000.0).contains(&l.inertia_kg_m2)) {
                return Err(range(
                    l,
                    "inertia_kg_m2",
                    l.inertia_kg_m2,
                    "in [0, 1000] kg·m²",
                ));
            }
            if !(l.com_m.is_finite() && (0.0..=l.length_m).contains(&l.com_m)) {
                return Err(range(l, "com_m", l.com_m, "on the link (0 ..= length_m)"));
            }
            for &(at, m) in &l.point_masses {
                if !(at.is_finite() && (0.0..=l.length_m).contains(&at)) {
                    return Err(range(
                        l,
                        "point mass at_m",
                        at,
                        "on the link (0 ..= length_m)",
                    ));
                }
                if !(m.is_finite() && (0.0..=1000.0).contains(&m)) {
                    return Err(range(l, "point mass mass_kg", m, "in [0, 1000] kg"));
                }
                total_mass += m;
            }
            total_mass += l.mass_kg;
            match (k, l.parent) {
                (0, None) => {}
                (0, Some(_)) => {
                    return Err(LinkageError::Tree {
                        link: l.name.clone(),
                        reason: "the root (the first link) has no parent: its base is the stance contact".into(),
                    });
                }
                (_, None) => {
                    return Err(LinkageError::Tree {
                        link: l.name.clone(),
                        reason: "only the first link may be the root; give this one a parent"
                            .into(),
                    });
                }
                (_, Some((p, at))) => {
                    if p >= k {
                        return Err(LinkageError::Tree {
                            link: l.name.clone(),
                            reason: format!(
                                "its parent (link {p}) must be listed before it (a tree, parents first)"
                            ),
                        });
                    }
                    let parent = &self.links[p];
                    if !(at.is_finite() && (0.0..=parent.length_m).contains(&at)) {
                        return Err(range(
                            l,
                            "attach_m",
                            at,
                            "on the parent (0 ..= its length_m)",
                        ));
                    }
                }
            }
        }
        if total_mass <= 0.0 {
            return Err(range(
                &self.links[0],
                "mass_kg",
                0.0,
                "some mass in the linkage (> 0 kg in all)",
            ));
        }
        if !(self.gravity_m_s2.is_finite() && self.gravity_m_s2 >= 0.0) {
            return Err(range(
                &self.links[0],
                "gravity_m_s2",
                self.gravity_m_s2,
                "≥ 0 m/s²",
            ));
        }
        Ok(())
    }

    /// The model: every mass point's chain (validated first).
    pub fn model(&self) -> Result<LinkageModel, LinkageError> {
        self.validate()?;
        // Chain of each link's base: Σ c_j d(q_j) over the ancestors.
        let mut base_chain: Vec<Vec<Term>> = Vec::with_capacity(self.links.len());
        for l in &self.links {
            let chain = match l.parent {
                None => Vec::new(),
                Some((p, at)) => {
                    let mut c = base_chain[p].clone();
                    c.push((p, [at, 0.0]));
                    c
                }
            };
            base_chain.push(chain);
        }
        let mut points = Vec::new();
        for (k, l) in self.links.iter().enumerate() {
            let along = |s: f64| {
                let mut c = base_chain[k].clone();
                if s != 0.0 {
                    c.push((k, [s, 0.0]));
                }
                c
            };
            if l.mass_kg > 0.0 {
                points.push(MassPoint {
                    mass_kg: l.mass_kg,
                    chain: along(l.com_m),
                });
            }
            for &(at, m) in &l.point_masses {
                if m > 0.0 {
                    points.push(MassPoint {
                        mass_kg: m,
                        chain: along(at),
                    });
                }
            }
        }
        // A link that moves no mass and has no inertia leaves its row of M empty: M(q) is then
        // singular everywhere (its angle has no dynamics).
        for (k, l) in self.links.iter().enumerate() {
            let moves_mass = points
                .iter()
                .any(|p| p.chain.iter().any(|&(j, w)| j == k && w != [0.0, 0.0]));
            if !moves_mass && l.inertia_kg_m2 == 0.0 {
                return Err(LinkageError::Range {
                    link: l.name.clone(),
                    field: "mass_kg",
                    value: l.mass_kg,
                    allowed: "mass away from its base, on it or on the links it carries, or an inertia (else M(q) is singular)".into(),
                });
            }
        }
        Ok(LinkageModel {
            dof: self.links.len(),
            base_chains: base_chain,
            points,
            inertia_kg_m2: self.links.iter().map(|l| l.inertia_kg_m2).collect(),
            gravity_m_s2: self.gravity_m_s2,
        })
    }
}

/// The terms of M(q) q̈ + h(q, q̇) + G(q) = B u at one state, in the scalar T.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dynamics<T, const N: usize> {
    /// M(q), symmetric positive definite.
    pub mass: [[T; N]; N],
    /// h(q, q̇) = C(q, q̇) q̇.
    pub bias: [T; N],
    /// G(q) = ∂V/∂q.
    pub gravity: [T; N],
}

impl LinkageModel {
    /// Degrees of freedom (one angle per link).
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The chain of link `link`'s base (relative to the contact).
    pub fn base_chain(&self, link: usize) -> Vec<Term> {
        self.base_chains[link].clone()
    }

    /// The chain of the point at (`along_m`, `across_m`) in link `link`'s frame (from its
    /// base; positions relative to the contact).
    pub fn point_chain(&self, link: usize, along_m: f64, across_m: f64) -> Vec<Term> {
        let mut c = self.base_chains[link].clone();
        c.push((link, [along_m, across_m]));
        c
    }

    /// The mass points: each mass and its chain (positions relative to the contact).
    pub fn mass_points(&self) -> impl Iterator<Item = (f64, &[Term])> {
        self.points.iter().map(|p| (p.mass_kg, p.chain.as_slice()))
    }

    /// The links' moments of inertia about their centres of mass, kg·m².
    pub fn inertias_kg_m2(&self) -> &[f64] {
        &self.inertia_kg_m2
    }

    /// Gravitational acceleration, m/s².
    pub fn gravity_m_s2(&self) -> f64 {
        self.gravity_m_s2
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.points.iter().map(|p| p.mass_kg).sum()
    }

    /// Σ_p m_p J_p (2 × N, as columns [x, y] per coordinate): the momentum's Jacobian, the
    /// coupling of the angles with a translation of the whole linkage.
    pub fn momentum_jacobian<T: DualNum<Primitive = f64> + Copy, const N: usize>(
        &self,
        q: &[T; N],
    ) -> [[T; 2]; N] {
        let zero = T::from(0.0);
        let mut out = [[zero; 2]; N];
        for p in &self.points {
            let j = chain_jacobian(&p.chain, q);
            for (o, jk) in out.iter_mut().zip(j) {
                o[0] += jk[0] * p.mass_kg;
                o[1] += jk[1] * p.mass_kg;
            }
        }
        out
    }

    /// M, h and G at (q, q̇) (N must equal [`Self::dof`]).
    #[allow(clippy::needless_range_loop)] // index arithmetic of a symmetric matrix
    pub fn dynamics<T: DualNum<Primitive = f64> + Copy, const N: usize>(
        &self,
        q: &[T; N],
        dq: &[T; N],
    ) -> Dynamics<T, N> {
        debug_assert_eq!(N, self.dof);
        let zero = T::from(0.0);
        let mut mass = [[zero; N]; N];
        let mut bias = [zero; N];
        let mut gravity = [zero; N];
        let dirs: [[T; 2]; N] = core::array::from_fn(|k| dir(q[k]));
        for p in &self.points {
            // J_p columns (c_j d′(q_j), d′ = (−cos, −sin)) and q̇ᵀ∇²p q̇ = −Σ c_j d(q_j) q̇_j².
            let mut jac = [[zero; 2]; N];
            let mut acc = [zero; 2];
            for &(j, [a, b]) in &p.chain {
                let [dx, dy] = dirs[j];
                // w ⊗ d′ with d′ = i d, and −w ⊗ d q̇².
                jac[j][0] += dy * (-a) - dx * b;
                jac[j][1] += dx * a - dy * b;
                let w2 = dq[j] * dq[j];
                acc[0] -= (dx * a - dy * b) * w2;
                acc[1] -= (dy * a + dx * b) * w2;
            }
            let m = p.mass_kg;
            for a in 0..N {
                let [ja0, ja1] = jac[a];
                bias[a] += (ja0 * acc[0] + ja1 * acc[1]) * m;
                gravity[a] += ja1 * (m * self.gravity_m_s2);
                for b in a..N {
                    let v = (ja0 * jac[b][0] + ja1 * jac[b][1]) * m;
                    mass[a][b] += v;
                }
            }
        }
        for k in 0..N {
            mass[k][k] += T::from(self.inertia_kg_m2[k]);
            for b in 0..k {
                mass[k][b] = mass[b][k];
            }
        }
        Dynamics {
            mass,
            bias,
            gravity,
        }
    }

    /// q̈ = M⁻¹ (B u − h − G) for generalized forces `tau` = B u.
    pub fn accelerations<T: DualNum<Primitive = f64> + Copy, const N: usize>(
        &self,
        q: &[T; N],
        dq: &[T; N],
        tau: &[T; N],
    ) -> Option<[T; N]> {
        let d = self.dynamics(q, dq);
        let rhs: [T; N] = core::array::from_fn(|k| tau[k] - d.bias[k] - d.gravity[k]);
        solve(d.mass, rhs)
    }

    /// Kinetic plus potential energy, J (potential from the contact's height).
    #[allow(clippy::needless_range_loop)]
    pub fn energy_j<const N: usize>(&self, q: &[f64; N], dq: &[f64; N]) -> f64 {
        let d = self.dynamics(q, dq);
        let mut kinetic = 0.0;
        for a in 0..N {
            for b in 0..N {
                kinetic += 0.5 * dq[a] * d.mass[a][b] * dq[b];
            }
        }
        let potential: f64 = self
            .points
            .iter()
            .map(|p| {
                let y: f64 = p
                    .chain
                    .iter()
                    .map(|&(j, [a, b])| a * q[j].cos() - b * q[j].sin())
                    .sum();
                p.mass_kg * self.gravity_m_s2 * y
            })
            .sum();
        kinetic + potential
    }
}

/// Position Σ w_j ⊗ d(q_j) of a chain, relative to the contact, m.
pub fn chain_position<T: DualNum<Primitive = f64> + Copy, const N: usize>(
    chain: &[Term],
    q: &[T; N],
) -> [T; 2] {
    let zero = T::from(0.0);
    let mut p = [zero; 2];
    for &(j, [a, b]) in chain {
        let [dx, dy] = dir(q[j]);
        p[0] += dx * a - dy * b;
        p[1] += dy * a + dx * b;
    }
    p
}

/// ∂p/∂q_k of a chain, one [x, y] per coordinate.
pub fn chain_jacobian<T: DualNum<Primitive = f64> + Copy, const N: usize>(
    chain: &[Term],
    q: &[T; N],
) -> [[T; 2]; N] {
    let zero = T::from(0.0);
    let mut jac = [[zero; 2]; N];
    for &(j, [a, b]) in chain {
        let [dx, dy] = dir(q[j]);
        jac[j][0] += dy * (-a) - dx * b;
        jac[j][1] += dx * a - dy * b;
    }
    jac
}

/// Solves A x = b (n × n, row-major in `a`) by Gaussian elimination with partial pivoting,
/// for systems whose size is known only at run time (the impact's); `None` when singular.
pub fn solve_dyn<T: DualNum<Primitive = f64> + Copy>(
    n: usize,
    a: &mut [T],
    b: &mut [T],
) -> Option<()> {
    let scale = a.iter().map(|v| v.re().abs()).fold(0.0, f64::max);
    for col in 0..n {
        let piv = (col..n).max_by(|&i, &j| {
            a[i * n + col]
                .re()
                .abs()
                .total_cmp(&a[j * n + col].re().abs())
        })?;
        let pivot = a[piv * n + col].re().abs();
        if pivot.is_nan() || pivot <= 1e-14 * scale {
            return None;
        }
        if piv != col {
            for c in 0..n {
                a.swap(col * n + c, piv * n + c);
            }
            b.swap(col, piv);
        }
        for r in col + 1..n {
            let f = a[r * n + col] / a[col * n + col];
            for c in col..n {
                let v = a[col * n + c];
                a[r * n + c] -= f * v;
            }
            let v = b[col];
            b[r] -= f * v;
        }
    }
    for r in (0..n).rev() {
        let mut s = b[r];
        for c in r + 1..n {
            s -= a[r * n + c] * b[c];
        }
        b[r] = s / a[r * n + r];
    }
    Some(())
}

/// Solves A x = b by Gaussian elimination with partial pivoting (on the real parts), in any
/// scalar; `None` when A is singular to working precision.
#[allow(clippy::needless_range_loop)] // row operations
pub fn solve<T: DualNum<Primitive = f64> + Copy, const N: usize>(
    mut a: [[T; N]; N],
    mut b: [T; N],
) -> Option<[T; N]> {
    let scale = a
        .iter()
        .flat_map(|r| r.iter())
        .map(|v| v.re().abs())
        .fold(0.0, f64::max);
    for col in 0..N {
        let piv =
            (col..N).max_by(|&i, &j| a[i][col].re().abs().total_cmp(&a[j][col].re().abs()))?;
        let pivot = a[piv][col].re().abs();
        // (A NaN pivot is singular too.)
        if pivot.is_nan() || pivot <= 1e-14 * scale {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        for r in col + 1..N {
            let f = a[r][col] / a[col][col];
            for c in col..N {
                let v = a[col][c];
                a[r][c] -= f * v;
            }
            let v = b[col];
            b[r] -= f * v;
        }
    }
    let mut x = b;
    for r in (0..N).rev() {
        let mut s = x[r];
        for c in r + 1..N {
            s -= a[r][c] * x[c];
        }
        x[r] = s / a[r][r];
    }
    Some(x)
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;
    use crate::systems::compass::model::{CompassBiped, CompassParams};
    use nalgebra::Vector2;
    use num_dual::Dual64;

    fn compass_linkage(p: &CompassParams) -> Linkage {
        super::super::compass::compass_linkage(p).0
    }

    fn states() -> Vec<([f64; 2], [f64; 2])> {
        vec![
            ([0.2168, -0.3168], [-1.0839, -0.3981]),
            ([-0.3, 0.45], [0.7, -2.1]),
            ([1.1, -0.2], [3.0, 0.4]),
            ([0.0, 0.0], [0.0, 0.0]),
        ]
    }

    #[test]
    fn the_compass_linkage_has_the_hand_written_compass_equations() {
        let p = CompassParams::default();
        let hand = CompassBiped::new(p).unwrap();
        let link = compass_linkage(&p).model().unwrap();
        for (q, dq) in states() {
            let lq = [q[0], q[1] + std::f64::consts::PI];
            let d = link.dynamics(&lq, &dq);
            let m = hand.mass_matrix(q[0], q[1]);
            let (cdq, g) = hand.coriolis_and_gravity(Vector2::from(q), Vector2::from(dq));
            for a in 0..2 {
                for b in 0..2 {
                    assert!((d.mass[a][b] - m[(a, b)]).abs() < 1e-12, "M at {q:?}");
                }
                assert!((d.bias[a] - cdq[a]).abs() < 1e-11, "h at {q:?}, {dq:?}");
                assert!((d.gravity[a] - g[a]).abs() < 1e-11, "G at {q:?}");
            }
        }
    }

    /// A second route to h: the Christoffel symbols of M, with ∂M/∂q by dual numbers:
    /// h_i = Σ_jk (∂M_ij/∂q_k − ½ ∂M_jk/∂q_i) q̇_j q̇_k. On a three-link linkage with
    /// inertias and an off-tip attachment (a torso on the hip).
    #[test]
    fn the_velocity_terms_are_the_christoffel_symbols_of_the_mass_matrix() {
        let link = LinkSpec::new;
        let model = Linkage {
            links: vec![
                link("stance", None, 1.0, 5.0, 0.5, 0.2),
                link("torso", Some((0, 1.0)), 0.6, 10.0, 0.5, 0.5),
                link("swing", Some((0, 0.9)), 1.0, 5.0, 0.4, 0.1),
            ],
            gravity_m_s2: 9.8,
        }
        .model()
        .unwrap();
        let q = [0.3, 0.1, 2.9];
        let dq = [-1.2, 0.4, 2.5];
        let d = model.dynamics(&q, &dq);
        // dM[k][i][j] = ∂M_ij/∂q_k.
        let mut dm = [[[0.0; 3]; 3]; 3];
        for k in 0..3 {
            let qd: [Dual64; 3] =
                core::array::from_fn(|i| Dual64::new(q[i], if i == k { 1.0 } else { 0.0 }));
            let zd = [Dual64::from(0.0); 3];
            let dd = model.dynamics(&qd, &zd);
            for i in 0..3 {
                for j in 0..3 {
                    dm[k][i][j] = dd.mass[i][j].eps;
                }
            }
        }
        for i in 0..3 {
            let mut h = 0.0;
            for j in 0..3 {
                for k in 0..3 {
                    h += (dm[k][i][j] - 0.5 * dm[i][j][k]) * dq[j] * dq[k];
                }
            }
            assert!((h - d.bias[i]).abs() < 1e-12, "h_{i}: {h} vs {}", d.bias[i]);
        }
        // G = ∂V/∂q, V from energy_j at rest.
        for i in 0..3 {
            let e = 1e-6;
            let mut qp = q;
            qp[i] += e;
            let mut qm = q;
            qm[i] -= e;
            let fd = (model.energy_j(&qp, &[0.0; 3]) - model.energy_j(&qm, &[0.0; 3])) / (2.0 * e);
            assert!(
                (fd - d.gravity[i]).abs() < 1e-7,
                "G_{i}: {fd} vs {}",
                d.gravity[i]
            );
        }
    }

    /// Energy is conserved along the passive flow (integrated here with a small RK4 step).
    #[test]
    fn energy_is_conserved_by_the_derived_equations() {
        let model = compass_linkage(&CompassParams::default()).model().unwrap();
        let f = |x: [f64; 4]| {
            let a = model
                .accelerations(&[x[0], x[2]], &[x[1], x[3]], &[0.0; 2])
                .unwrap();
            [x[1], a[0], x[3], a[1]]
        };
        let mut x = [0.2, -1.0, 3.4, 0.5];
        let e0 = model.energy_j(&[x[0], x[2]], &[x[1], x[3]]);
        let h = 1e-3;
        for _ in 0..500 {
            let k1 = f(x);
            let k2 = f(core::array::from_fn(|i| x[i] + 0.5 * h * k1[i]));
            let k3 = f(core::array::from_fn(|i| x[i] + 0.5 * h * k2[i]));
            let k4 = f(core::array::from_fn(|i| x[i] + h * k3[i]));
            x = core::array::from_fn(|i| {
                x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        let e1 = model.energy_j(&[x[0], x[2]], &[x[1], x[3]]);
        assert!((e1 - e0).abs() < 1e-8 * e0.abs().max(1.0), "{e0} → {e1}");
    }

    #[test]
    fn bad_descriptions_are_refused_with_the_link_and_field() {
        let mut l = compass_linkage(&CompassParams::default());
        l.links[1].parent = Some((1, 0.5));
        let e = l.validate().unwrap_err().to_string();
        assert!(
            e.contains("swing leg") && e.contains("listed before"),
            "{e}"
        );
        let mut l = compass_linkage(&CompassParams::default());
        l.links[0].length_m = -1.0;
        let e = l.validate().unwrap_err().to_string();
        assert!(
            e.contains("stance leg") && e.contains("length_m = -1"),
            "{e}"
        );
        let mut l = compass_linkage(&CompassParams::default());
        l.links[1].parent = Some((0, 5.0));
        assert!(l.validate().unwrap_err().to_string().contains("attach_m"));
        let mut l = compass_linkage(&CompassParams::default());
        l.links[1].parent = None;
        assert!(
            l.validate()
                .unwrap_err()
                .to_string()
                .contains("only the first link")
        );
    }

    #[test]
    fn a_singular_mass_matrix_is_reported_not_divided_by() {
        // One massless link: M = 0.
        let l = Linkage {
            links: vec![LinkSpec {
                name: "rod".into(),
                parent: None,
                length_m: 1.0,
                mass_kg: 0.0,
                com_m: 0.5,
                inertia_kg_m2: 0.0,
                point_masses: vec![(0.0, 1.0)],
            }],
            gravity_m_s2: 9.81,
        };
        let e = l.model().unwrap_err().to_string();
        assert!(e.contains("rod") && e.contains("M(q) is singular"), "{e}");
        // And the solver itself refuses a singular matrix rather than dividing by it.
        assert!(solve([[0.0, 0.0], [0.0, 1.0]], [1.0, 1.0]).is_none());
        assert!(solve([[1.0, 2.0], [2.0, 4.0]], [1.0, 1.0]).is_none());
    }
}
