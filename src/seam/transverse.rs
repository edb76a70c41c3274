//! A cycle's hybrid transverse linearization ([`Transverse`]) and the transverse LQR designed
//! on it ([`Lqr`]) in plain numbers, the same shape for every system that has them: what
//! scripts read without knowing the system (`System::transverse`, `System::lqr`).
//!
//! Along the cycle, d/dτ x⊥ = A(τ) x⊥ + B(τ) u; at the jump x⊥(0+) = L x⊥(T−); the
//! monodromy A0 = L Φ⊥(T) acts on x⊥ just after the jump and has the cycle's multipliers as
//! eigenvalues. The LQR's periodic Riccati solution P(τ) gives the gains K(τ) = R⁻¹ Bᵀ P and
//! the feedback u = −K(τ) x⊥.

use nalgebra::SMatrix;
use serde::Serialize;

use crate::methods::lqr::{HybridLqrProblem, PeriodicRiccati};

/// A matrix by rows.
pub type Rows = Vec<Vec<f64>>;

/// A matrix by rows.
pub fn rows<const R: usize, const C: usize>(m: &SMatrix<f64, R, C>) -> Rows {
    (0..R)
        .map(|r| (0..C).map(|c| m[(r, c)]).collect())
        .collect()
}

/// The hybrid transverse linearization of a cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Transverse {
    /// The transverse coordinates x⊥, named with their units.
    pub coords: Vec<String>,
    /// The inputs u, named with their units (B's columns).
    pub inputs: Vec<String>,
    /// The samples' times τ on [0, T], s.
    pub tau_s: Vec<f64>,
    /// A(τ) at the samples.
    pub a: Vec<Rows>,
    /// B(τ) at the samples.
    pub b: Vec<Rows>,
    /// The jump L: x⊥(T−) ↦ x⊥(0+).
    pub jump: Rows,
    /// The open loop's monodromy A0 = L Φ⊥(T).
    pub monodromy: Rows,
    /// Its eigenvalues `[re, im]` by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
}

impl Transverse {
    /// The linearization of an LQR problem's A, B and L, with the open loop's monodromy.
    pub fn of<const N: usize, const M: usize>(
        problem: &HybridLqrProblem<N, M>,
        monodromy: &SMatrix<f64, N, N>,
        coords: &[impl AsRef<str>],
        inputs: &[impl AsRef<str>],
    ) -> Self {
        Self {
            coords: coords.iter().map(|s| s.as_ref().to_string()).collect(),
            inputs: inputs.iter().map(|s| s.as_ref().to_string()).collect(),
            tau_s: problem.tau_s.clone(),
            a: problem.a.iter().map(rows).collect(),
            b: problem.b.iter().map(rows).collect(),
            jump: rows(&problem.jump),
            monodromy: rows(monodromy),
            multipliers: super::cycle::pairs(&crate::methods::poincare::multipliers(monodromy)),
        }
    }
}

/// Weights asked of an LQR design: the diagonals of Q (on x⊥; also at the jump) and of R (on
/// u); the scenario's own where not given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LqrAsk {
    /// diag Q, one per transverse coordinate.
    pub q: Option<Vec<f64>>,
    /// diag R, one per input.
    pub r: Option<Vec<f64>>,
}

impl LqrAsk {
    /// Checks the lengths (`n` coordinates, `m` inputs) and values (Q ≥ 0, R > 0, finite).
    pub fn check(&self, n: usize, m: usize) -> Result<(), String> {
        let check = |name: &str, v: &Option<Vec<f64>>, len: usize, positive: bool| match v {
            Some(v) if v.len() != len => Err(format!(
                "{name} takes {len} numbers (its diagonal), got {}",
                v.len()
            )),
            Some(v)
                if !v
                    .iter()
                    .all(|x| x.is_finite() && (*x > 0.0 || !positive && *x == 0.0)) =>
            {
                Err(format!(
                    "{name}'s diagonal must be finite and {}, got {v:?}",
                    if positive { "> 0" } else { "≥ 0" }
                ))
            }
            _ => Ok(()),
        };
        check("Q", &self.q, n, false)?;
        check("R", &self.r, m, true)
    }
}

/// The hybrid transverse LQR designed on a cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Lqr {
    /// The transverse coordinates x⊥ (K's columns).
    pub coords: Vec<String>,
    /// The inputs u (K's rows).
    pub inputs: Vec<String>,
    /// diag Q used.
    pub q: Vec<f64>,
    /// diag R used.
    pub r: Vec<f64>,
    /// diag Q at the jump used.
    pub q_jump: Vec<f64>,
    /// The samples' times τ, s.
    pub tau_s: Vec<f64>,
    /// K(τ) at the samples.
    pub k: Vec<Rows>,
    /// P(τ) at the samples.
    pub p: Vec<Rows>,
    /// The open loop's multipliers `[re, im]` by decreasing modulus.
    pub open_loop_multipliers: Vec<[f64; 2]>,
    /// The closed loop's (the linear monodromy L Φ_cl(T)).
    pub closed_loop_multipliers: Vec<[f64; 2]>,
    /// Periods the Riccati iteration took.
    pub periods: usize,
    /// |P(T−) − (Lᵀ P(0+) L + Q_jump)| / |P(T−)| at the end.
    pub periodicity_residual: f64,
}

impl Lqr {
    /// The design of `problem` whose periodic solution is `riccati`.
    pub fn of<const N: usize, const M: usize>(
        problem: &HybridLqrProblem<N, M>,
        riccati: &PeriodicRiccati<N, M>,
        coords: &[impl AsRef<str>],
        inputs: &[impl AsRef<str>],
    ) -> Self {
        let diag = |m: &SMatrix<f64, N, N>| (0..N).map(|i| m[(i, i)]).collect();
        Self {
            coords: coords.iter().map(|s| s.as_ref().to_string()).collect(),
            inputs: inputs.iter().map(|s| s.as_ref().to_string()).collect(),
            q: diag(&problem.q),
            r: (0..M).map(|i| problem.r[(i, i)]).collect(),
            q_jump: diag(&problem.q_jump),
            tau_s: problem.tau_s.clone(),
            k: riccati.k.iter().map(rows).collect(),
            p: riccati.p.iter().map(rows).collect(),
            open_loop_multipliers: super::cycle::pairs(&riccati.open_loop_multipliers),
            closed_loop_multipliers: super::cycle::pairs(&riccati.closed_loop_multipliers),
            periods: riccati.periods,
            periodicity_residual: riccati.periodicity_residual,
        }
    }

    /// The closed loop's spectral radius.
    pub fn closed_loop_radius(&self) -> f64 {
        self.closed_loop_multipliers
            .iter()
            .map(|m| m[0].hypot(m[1]))
            .fold(0.0, f64::max)
    }
}
