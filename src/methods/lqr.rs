//! Orbital stabilization by the hybrid transverse LQR: the periodic solution of the hybrid
//! Riccati equation along a cycle with one jump,
//!
//! −Ṗ = AᵀP + PA − P B R⁻¹ Bᵀ P + Q on the arc, P(Te−) = Lᵀ P(0+) L + Q_jump at the jump,
//!
//! its gains K(τ) = R⁻¹ B(τ)ᵀ P(τ), and the closed-loop linear monodromy. Written for any
//! transverse dimension N and input count M (const generics), so the compass (N = 3, M = 1) and
//! the devil stick (N = 5, M = 2) share it.
//!
//! The periodic solution is found by iterating the Riccati map over whole periods (backward
//! RK4 over the arc on the sample grid, then the jump), which converges when (A, B, L) is
//! stabilizable; divergence is reported as not stabilizable. Once the sweeps settle, each
//! period's end value takes a Newton step instead (a Stein equation with the closed loop's
//! monodromy, solved by doubling): 5 sweeps instead of 10 for the devil stick, 4 instead of 8
//! for the compass, to the same periodic solution (a test compares both routes). Where the
//! Riccati flow is too stiff for a grid step (large Q against small R), that interval is
//! integrated in substeps.

use std::ops::{Add, Mul};

use nalgebra::{Complex, SMatrix};

/// The data of the problem on a uniform grid τ_k = k·h, k = 0..=2n (an odd number of samples:
/// RK4 with step 2h uses the exact midpoints).
#[derive(Clone, Debug)]
pub struct HybridLqrProblem<const N: usize, const M: usize> {
    /// Grid, s (uniform, odd length ≥ 3).
    pub tau_s: Vec<f64>,
    /// A(τ_k).
    pub a: Vec<SMatrix<f64, N, N>>,
    /// B(τ_k).
    pub b: Vec<SMatrix<f64, N, M>>,
    /// Jump x⊥(0+) = L x⊥(Te−).
    pub jump: SMatrix<f64, N, N>,
    /// State weight on the arc.
    pub q: SMatrix<f64, N, N>,
    /// Input weight.
    pub r: SMatrix<f64, M, M>,
    /// Weight added at the jump.
    pub q_jump: SMatrix<f64, N, N>,
}

/// Why the Riccati iteration failed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LqrError {
    /// The grid is not uniform with an odd number of points, or R is not positive definite.
    #[error("invalid LQR problem: {0}")]
    Invalid(String),
    /// P grew without bound: the pair is not stabilizable (or Q, R are badly scaled).
    #[error(
        "the hybrid Riccati iteration diverged (|P| = {norm:.3e} after {periods} periods): the cycle is not stabilizable with this input, or Q and R are badly scaled"
    )]
    NotStabilizable {
        /// |P| reached.
        norm: f64,
        /// Periods iterated.
        periods: usize,
    },
    /// The closed loop is faster than the sample grid can represent: its gains change within
    /// a grid step, so the sampled K(τ) and the monodromy from it would be wrong.
    #[error(
        "the closed loop is faster than the sample grid resolves (fastest time constant about {time_constant_s:.1e} s against a grid step of {step_s:.1e} s, {substeps} RK4 substeps per step): use a larger R or a smaller Q"
    )]
    Unresolved {
        /// Substeps the forward closed-loop sweep needed on its worst interval.
        substeps: usize,
        /// Grid step of the RK4 sweep, s.
        step_s: f64,
        /// Time constant 1/|λ| of the fastest closed-loop mode, s (estimate).
        time_constant_s: f64,
    },
    /// No convergence in the allowed periods.
    #[error(
        "the hybrid Riccati iteration did not converge in {periods} periods (relative change {change:.3e})"
    )]
    NoConvergence {
        /// Periods iterated.
        periods: usize,
        /// Last relative change of P(Te−).
        change: f64,
    },
}

/// The periodic solution and what follows from it.
#[derive(Clone, Debug)]
pub struct PeriodicRiccati<const N: usize, const M: usize> {
    /// P(τ_k).
    pub p: Vec<SMatrix<f64, N, N>>,
    /// K(τ_k) = R⁻¹ Bᵀ P.
    pub k: Vec<SMatrix<f64, M, N>>,
    /// Periods iterated.
    pub periods: usize,
    /// |P(Te−) − (Lᵀ P(0+) L + Q_jump)| / |P(Te−)| at the end.
    pub periodicity_residual: f64,
    /// Closed-loop linear monodromy L Φ_cl(Te) (on x⊥ just after the jump).
    pub closed_loop_monodromy: SMatrix<f64, N, N>,
    /// Its eigenvalues (by decreasing modulus).
    pub closed_loop_multipliers: Vec<Complex<f64>>,
    /// Open-loop monodromy L Φ(Te).
    pub open_loop_monodromy: SMatrix<f64, N, N>,
    /// Its eigenvalues.
    pub open_loop_multipliers: Vec<Complex<f64>>,
    /// Most RK4 substeps a grid interval needed, backward sweep or forward monodromy (1: the
    /// grid's own steps were stable everywhere).
    pub max_substeps: usize,
}

impl<const N: usize, const M: usize> PeriodicRiccati<N, M> {
    /// Largest closed-loop multiplier modulus.
    pub fn closed_loop_radius(&self) -> f64 {
        self.closed_loop_multipliers
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
    }

    /// Largest open-loop multiplier modulus.
    pub fn open_loop_radius(&self) -> f64 {
        self.open_loop_multipliers
            .iter()
            .map(|c| c.norm())
            .fold(0.0, f64::max)
    }
}

/// Geometric-mean contraction per period of a sequence of distances to a cycle, over the
/// prefix still above the integration noise (1e-8); `None` with fewer than 3 such values.
pub fn geometric_contraction(distances: impl Iterator<Item = f64>) -> Option<f64> {
    let d: Vec<f64> = distances.take_while(|d| *d > 1e-8).collect();
    if d.len() < 3 {
        return None;
    }
    Some((d[d.len() - 1] / d[0]).powf(1.0 / (d.len() - 1) as f64))
}

/// Most substeps per grid step the closed-loop monodromy may need before the result counts as
/// unresolved ([`LqrError::Unresolved`]): beyond this the gains vary faster than their samples
/// (the grid-refinement test measures the monodromy's error: 1e-5 relative at 4 substeps, 0.6 %
/// at 18).
pub const MAX_RESOLVED_SUBSTEPS: usize = 24;

/// Lagrange weights of the nodes u = 0, 1/2, 1 at u (quadratic interpolation across one RK4
/// interval of the grid: its start, midpoint and end samples).
fn quad_weights(u: f64) -> [f64; 3] {
    [
        2.0 * (u - 0.5) * (u - 1.0),
        -4.0 * u * (u - 1.0),
        2.0 * u * (u - 0.5),
    ]
}

/// [`substeps`] for the rate `scale` · ‖g⁸‖^⅛ of the matrices `g` — an upper bound of the
/// spectral radius that is close to it (three squarings; the Frobenius norm of g itself
/// overestimates badly for the transverse systems, whose coordinates have very different
/// scales) — skipping the bound's powers where a cheaper bound already says one step is
/// enough: ‖g‖, ‖g²‖^½ and ‖g⁴‖^¼ are each never below ‖g⁸‖^⅛ (‖g²ᵏ‖ ≤ ‖gᵏ‖² for a
/// submultiplicative norm), so
/// stopping at the first that gives one step returns the same count as the full bound, without
/// its three matrix products per interval in the common case.
fn substeps_of<const N: usize>(g: &[&SMatrix<f64, N, N>], scale: f64, hh: f64) -> usize {
    let one_step = |rate: f64| rate * scale * hh.abs() / 1.5 <= 0.999;
    if one_step(g.iter().map(|m| m.norm()).fold(0.0, f64::max)) {
        return 1;
    }
    let mut bound = 0.0f64;
    for m in g {
        let m2 = *m * *m;
        if one_step(m2.norm().sqrt()) {
            continue;
        }
        let m4 = m2 * m2;
        if one_step(m4.norm().sqrt().sqrt()) {
            continue;
        }
        bound = bound.max((m4 * m4).norm().powf(0.125));
    }
    if bound == 0.0 {
        return 1;
    }
    substeps(scale * bound, hh)
}

/// Substeps for an RK4 interval of length |hh| where the linear flow's rate is about `rate`:
/// explicit RK4 is stable for |λ h| ≲ 2.8; intervals that would exceed |λ h| = 1.5 are cut
/// into an even number of substeps (so the midpoint sample is a substep boundary).
fn substeps(rate: f64, hh: f64) -> usize {
    if !rate.is_finite() {
        return 1;
    }
    let m = ((rate * hh.abs() / 1.5).ceil() as usize).clamp(1, 1_000_000);
    if m == 1 { 1 } else { m + m % 2 }
}

/// RK4 over one interval of length `hh` in `m` substeps; `f(u, y)` is the derivative at the
/// fraction u ∈ [0, 1] of the interval. Returns the end value and the value at the midpoint
/// (m even) when `m > 1`.
fn rk4_interval<T>(y0: T, hh: f64, m: usize, f: impl Fn(f64, &T) -> T) -> (T, Option<T>)
where
    T: Copy + Add<Output = T> + Mul<f64, Output = T>,
{
    let (dh, du) = (hh / m as f64, 1.0 / m as f64);
    let mut y = y0;
    let mut mid = None;
    for j in 0..m {
        let u = j as f64 * du;
        let k1 = f(u, &y);
        let k2 = f(u + 0.5 * du, &(y + k1 * (0.5 * dh)));
        let k3 = f(u + 0.5 * du, &(y + k2 * (0.5 * dh)));
        let k4 = f(u + du, &(y + k3 * dh));
        y = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (dh / 6.0);
        if m > 1 && j + 1 == m / 2 {
            mid = Some(y);
        }
    }
    (y, mid)
}

/// P and the closed loop's backward transition Y(τ) = Φ_cl(Te, τ), integrated together in a
/// backward sweep (the Newton step's Ψ = Y(0) without a second pass over the arc).
#[derive(Clone, Copy)]
struct WithTransition<const N: usize>(SMatrix<f64, N, N>, SMatrix<f64, N, N>);

impl<const N: usize> Add for WithTransition<N> {
    type Output = Self;
    fn add(self, o: Self) -> Self {
        Self(self.0 + o.0, self.1 + o.1)
    }
}

impl<const N: usize> Mul<f64> for WithTransition<N> {
    type Output = Self;
    fn mul(self, c: f64) -> Self {
        Self(self.0 * c, self.1 * c)
    }
}

/// Newton steps start when a sweep changes P(Te−) by less than this (relative): before, the
/// gains of the first sweeps may not stabilize the arc yet.
const NEWTON_FROM: f64 = 0.5;

/// Below this change of P(Te−) a Newton step reuses the previous sweep's closed-loop
/// transition Ψ instead of one along the latest sweep.
const CHORD_BELOW: f64 = 1e-4;

/// The transition Φ over the arc of ẋ = A(τ) x, A sampled on the grid (`a(k)`, k = 0..n), by
/// forward RK4 with step 2h (the samples' midpoints as stage points; in substeps with A
/// interpolated quadratically through an interval's three samples where the step is too long
/// for it). Returns Φ and the most substeps an interval needed.
fn arc_transition<const N: usize>(
    n: usize,
    h: f64,
    a: impl Fn(usize) -> SMatrix<f64, N, N>,
) -> (SMatrix<f64, N, N>, usize) {
    let hh = 2.0 * h;
    let mut most = 1usize;
    let mut phi = SMatrix::<f64, N, N>::identity();
    let mut a0 = a(0);
    let mut k = 0;
    while k + 2 < n {
        let (a1, a2) = (a(k + 1), a(k + 2));
        let m = substeps_of(&[&a0, &a1, &a2], 1.0, hh);
        most = most.max(m);
        phi = if m == 1 {
            // The stage points are the samples themselves.
            let k1 = a0 * phi;
            let k2 = a1 * (phi + k1 * (0.5 * hh));
            let k3 = a1 * (phi + k2 * (0.5 * hh));
            let k4 = a2 * (phi + k3 * hh);
            phi + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hh / 6.0)
        } else {
            // A interpolated as a whole (exact at the samples, like the grid RK4).
            rk4_interval(phi, hh, m, |u, y| {
                let w = quad_weights(u);
                (a0 * w[0] + a1 * w[1] + a2 * w[2]) * y
            })
            .0
        };
        a0 = a2;
        k += 2;
    }
    (phi, most)
}

/// The solution of the Stein equation X − Mᵀ X M = G, X = Σₖ (Mᵀ)ᵏ G Mᵏ, by doubling
/// (Smith: X ← X + Aᵀ X A, A ← A², from X = G, A = M), or `None` where the sum does not
/// converge (M not a contraction) within the doublings allowed.
fn stein_doubling<const N: usize>(
    m: &SMatrix<f64, N, N>,
    g: &SMatrix<f64, N, N>,
) -> Option<SMatrix<f64, N, N>> {
    let mut a = *m;
    let mut x = *g;
    for _ in 0..24 {
        x += a.transpose() * x * a;
        a = a * a;
        let norm = a.norm();
        if !norm.is_finite() || norm > 1e8 {
            return None;
        }
        // The rest of the sum is about ‖A‖² ‖X‖: below rounding.
        if norm * norm < 1e-17 {
            return x.iter().all(|v| v.is_finite()).then_some(x);
        }
    }
    None
}

fn eig<const N: usize>(m: &SMatrix<f64, N, N>) -> Vec<Complex<f64>> {
    let d = nalgebra::DMatrix::from_column_slice(N, N, m.as_slice());
    let mut v: Vec<Complex<f64>> = d.complex_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    v
}

/// Solves the periodic hybrid Riccati equation (backward sweeps from P(T) = Q until P(T) is
/// periodic to `tol`).
pub fn solve_periodic_riccati<const N: usize, const M: usize>(
    prob: &HybridLqrProblem<N, M>,
    tol: f64,
    max_periods: usize,
) -> Result<PeriodicRiccati<N, M>, LqrError> {
    solve_periodic_riccati_from(prob, tol, max_periods, None)
}

/// [`solve_periodic_riccati`] from a guess of P(T) — a previous solution's, after a change of
/// Q or R: the sweeps converge to the same tolerance in fewer periods. `None` (or a guess that
/// is not finite): from Q.
pub fn solve_periodic_riccati_from<const N: usize, const M: usize>(
    prob: &HybridLqrProblem<N, M>,
    tol: f64,
    max_periods: usize,
    p_end_guess: Option<SMatrix<f64, N, N>>,
) -> Result<PeriodicRiccati<N, M>, LqrError> {
    solve_periodic_riccati_by(prob, tol, max_periods, p_end_guess, true)
}

/// The periodicity every controller design asks of P (relative).
pub const DESIGN_TOL: f64 = 1e-12;
/// Periods a design's sweeps may take.
pub const DESIGN_MAX_PERIODS: usize = 2000;

/// The periodic solution every system's transverse LQR is designed with: of `prob` to
/// [`DESIGN_TOL`], the sweeps started from the `previous` design's P(T) when there is one — a
/// retune, new weights on the same linearization (the app's Q/R sliders): the same periodic
/// solution in fewer periods than from Q.
pub fn design_riccati<const N: usize, const M: usize>(
    prob: &HybridLqrProblem<N, M>,
    previous: Option<&PeriodicRiccati<N, M>>,
) -> Result<PeriodicRiccati<N, M>, LqrError> {
    let p_end = previous.and_then(|r| r.p.last().copied());
    solve_periodic_riccati_from(prob, DESIGN_TOL, DESIGN_MAX_PERIODS, p_end)
}

/// [`solve_periodic_riccati_from`], choosing the iteration: `newton` = true (what the
/// others use) takes Newton steps on P(Te−) once the sweeps settle; false, the plain fixed-point
/// iteration of whole periods — the second route the tests compare it with.
pub fn solve_periodic_riccati_by<const N: usize, const M: usize>(
    prob: &HybridLqrProblem<N, M>,
    tol: f64,
    max_periods: usize,
    p_end_guess: Option<SMatrix<f64, N, N>>,
    newton: bool,
) -> Result<PeriodicRiccati<N, M>, LqrError> {
    let n = prob.tau_s.len();
    if n < 3 || n.is_multiple_of(2) || prob.a.len() != n || prob.b.len() != n {
        return Err(LqrError::Invalid(format!(
            "need an odd number ≥ 3 of samples of A and B, got {n} (A {}, B {})",
            prob.a.len(),
            prob.b.len()
        )));
    }
    let h = prob.tau_s[1] - prob.tau_s[0];
    if h.is_nan()
        || h <= 0.0
        || prob
            .tau_s
            .windows(2)
            .any(|w| ((w[1] - w[0]) - h).abs() > 1e-9 * h.abs().max(1.0))
    {
        return Err(LqrError::Invalid(
            "the τ grid must be uniform and increasing".into(),
        ));
    }
    let rinv = prob
        .r
        .cholesky()
        .ok_or_else(|| LqrError::Invalid("R must be symmetric positive definite".into()))?
        .inverse();
    // dP/dτ = −(AᵀP + PA − P B R⁻¹ Bᵀ P + Q)
    let rhs_ab = |a: &SMatrix<f64, N, N>,
                  b: &SMatrix<f64, N, M>,
                  p: &SMatrix<f64, N, N>|
     -> SMatrix<f64, N, N> {
        -(a.transpose() * p + p * a - p * b * rinv * b.transpose() * p + prob.q)
    };
    // On the grid: G_k = B_k C⁻ᵀ once per sample (R = C Cᵀ), so that P S P = (P G)(P G)ᵀ
    // with S = B R⁻¹ Bᵀ = G Gᵀ of rank M, and AᵀP = (PA)ᵀ for the symmetric P: one N×N
    // product and two thin ones per evaluation instead of three N×N products.
    let c_inv_t = prob
        .r
        .cholesky()
        .ok_or_else(|| LqrError::Invalid("R must be symmetric positive definite".into()))?
        .l()
        .try_inverse()
        .ok_or_else(|| LqrError::Invalid("R must be symmetric positive definite".into()))?
        .transpose();
    let g_grid: Vec<SMatrix<f64, N, M>> = prob.b.iter().map(|b| b * c_inv_t).collect();
    let rhs_pg = |k: usize, p: &SMatrix<f64, N, N>, pg: &SMatrix<f64, N, M>| {
        let pa = p * prob.a[k];
        -(pa.transpose() + pa - pg * pg.transpose() + prob.q)
    };
    // The closed-loop matrix A − S P = A − G (P G)ᵀ at sample k.
    let closed_pg = |k: usize, pg: &SMatrix<f64, N, M>| prob.a[k] - g_grid[k] * pg.transpose();
    // One stage: (dP/dτ, dY/dτ = −Y A_cl) at sample k; Y's part only where `track`.
    let stage = |k: usize, p: &SMatrix<f64, N, N>, y: &SMatrix<f64, N, N>, track: bool| {
        let pg = p * g_grid[k];
        let dy = if track {
            -(y * closed_pg(k, &pg))
        } else {
            SMatrix::<f64, N, N>::zeros()
        };
        (rhs_pg(k, p, &pg), dy)
    };
    let mut p = vec![SMatrix::<f64, N, N>::zeros(); n];
    // One backward sweep of the arc from P(Te−) = p_end, filling `p`; returns the most
    // substeps an interval needed and, where `track`, the closed loop's transition Ψ over the
    // arc along this sweep (Y(0) of Ẏ = −Y A_cl, Y(Te) = I, in the same RK4 steps).
    let sweep = |p_end: SMatrix<f64, N, N>,
                 p: &mut [SMatrix<f64, N, N>],
                 track: bool|
     -> (usize, Option<SMatrix<f64, N, N>>) {
        let mut most = 1usize;
        p[n - 1] = p_end;
        let mut yt = SMatrix::<f64, N, N>::identity();
        let mut k = n - 1;
        while k >= 2 {
            // Backward RK4 from τ_k to τ_{k−2}, step −2h, midpoint τ_{k−1}.
            let hh = -2.0 * h;
            let y = p[k];
            // Stiffness: the Riccati flow linearized at P moves δP with the closed-loop
            // matrix A − S P on both sides. Where the grid step is too long for it (large Q
            // against small R, or P far from its periodic value in the first periods), the
            // interval is cut into substeps with A and B interpolated quadratically through
            // its three samples.
            let pg = y * g_grid[k];
            let m = substeps_of(&[&closed_pg(k, &pg)], 2.0, hh);
            if m == 1 {
                let k1 = rhs_pg(k, &y, &pg);
                let l1 = if track {
                    -(yt * closed_pg(k, &pg))
                } else {
                    SMatrix::<f64, N, N>::zeros()
                };
                let (k2, l2) = stage(
                    k - 1,
                    &(y + k1 * (0.5 * hh)),
                    &(yt + l1 * (0.5 * hh)),
                    track,
                );
                let (k3, l3) = stage(
                    k - 1,
                    &(y + k2 * (0.5 * hh)),
                    &(yt + l2 * (0.5 * hh)),
                    track,
                );
                let (k4, l4) = stage(k - 2, &(y + k3 * hh), &(yt + l3 * hh), track);
                let next = y + (k1 + k2 * 2.0 + k3 * 2.0 + k4) * (hh / 6.0);
                if track {
                    yt += (l1 + l2 * 2.0 + l3 * 2.0 + l4) * (hh / 6.0);
                }
                let sym = (next + next.transpose()) * 0.5;
                // Intermediate point for the gains: average of the RK stages' midpoint
                // estimate.
                p[k - 1] = (y + sym) * 0.5 + (k1 - k4) * (hh / 8.0);
                p[k - 2] = sym;
            } else {
                most = most.max(m);
                let (end, mid) = rk4_interval(WithTransition(y, yt), hh, m, |u, z| {
                    let w = quad_weights(u);
                    let a = prob.a[k] * w[0] + prob.a[k - 1] * w[1] + prob.a[k - 2] * w[2];
                    let b = prob.b[k] * w[0] + prob.b[k - 1] * w[1] + prob.b[k - 2] * w[2];
                    let p = (z.0 + z.0.transpose()) * 0.5;
                    let dy = if track {
                        -(z.1 * (a - b * (rinv * (b.transpose() * p))))
                    } else {
                        SMatrix::<f64, N, N>::zeros()
                    };
                    WithTransition(rhs_ab(&a, &b, &p), dy)
                });
                yt = end.1;
                let mid = mid.unwrap_or(end).0;
                p[k - 1] = (mid + mid.transpose()) * 0.5;
                p[k - 2] = (end.0 + end.0.transpose()) * 0.5;
            }
            k -= 2;
        }
        (most, track.then_some(yt))
    };
    let mut p_end = p_end_guess
        .filter(|g| g.iter().all(|v| v.is_finite()))
        .map_or(prob.q, |g| (g + g.transpose()) * 0.5);
    let from_guess = p_end_guess.is_some();
    let mut periods = 0;
    let mut change = f64::INFINITY;
    let mut max_substeps = 1usize;
    let mut newton_ok = newton;
    let mut last_psi: Option<SMatrix<f64, N, N>> = None;
    while periods < max_periods {
        periods += 1;
        // Ψ rides along in the sweeps whose end may take a Newton step (not the first one
        // from Q, which is far from periodic; not once the change is below CHORD_BELOW, where
        // the previous Ψ serves).
        let track = newton_ok && (periods > 1 || from_guess) && change >= CHORD_BELOW;
        let (most, psi) = sweep(p_end, &mut p, track);
        max_substeps = most;
        let new_end = prob.jump.transpose() * p[0] * prob.jump + prob.q_jump;
        let norm = new_end.norm();
        if !norm.is_finite() || norm > 1e12 {
            return Err(LqrError::NotStabilizable { norm, periods });
        }
        let last_change = change;
        change = (new_end - p_end).norm() / norm.max(1e-300);
        if change <= tol {
            p_end = new_end;
            break;
        }
        // A Newton step on the fixed point of X ↦ F(X) = Lᵀ R(X) L + Q_jump once the sweeps
        // settle: R's derivative is δX ↦ Ψᵀ δX Ψ, with Ψ the closed loop's transition over
        // the arc along this sweep, so the step δ solves the Stein equation
        // δ − Mᵀ δ M = F(X) − X with M = Ψ L. Below CHORD_BELOW the previous sweep's Ψ is
        // used (a chord step: its error is of the order of the change times Ψ's change, far
        // below the tolerance). A step that did not shrink the change (or a closed loop that
        // does not contract) falls back to the plain iteration X = F(X).
        if newton_ok && change > last_change {
            newton_ok = false;
        }
        let step = if newton_ok && change < NEWTON_FROM {
            let psi = psi
                .or(if change < CHORD_BELOW { last_psi } else { None })
                .unwrap_or_else(|| arc_transition(n, h, |k| closed_pg(k, &(p[k] * g_grid[k]))).0);
            last_psi = Some(psi);
            stein_doubling(&(psi * prob.jump), &(new_end - p_end))
        } else {
            None
        };
        p_end = match step {
            Some(d) => {
                let x = p_end + d;
                (x + x.transpose()) * 0.5
            }
            None => new_end,
        };
    }
    if change > tol {
        return Err(LqrError::NoConvergence { periods, change });
    }
    // The last sweep ran from the previous end value; P(Te−) takes the converged one.
    p[n - 1] = p_end;
    let gains: Vec<SMatrix<f64, M, N>> = (0..n)
        .map(|k| rinv * prob.b[k].transpose() * p[k])
        .collect();
    // Closed- and open-loop monodromies by forward RK4 on the same grid (in substeps where
    // the closed loop is too fast for the grid step, A, B and K interpolated quadratically).
    let forward = |closed: bool| -> (SMatrix<f64, N, N>, usize) {
        let (phi, most) = arc_transition(n, h, |k| {
            if closed {
                prob.a[k] - prob.b[k] * gains[k]
            } else {
                prob.a[k]
            }
        });
        (prob.jump * phi, most)
    };
    let (closed, closed_substeps) = forward(true);
    let (open, open_substeps) = forward(false);
    if closed_substeps > MAX_RESOLVED_SUBSTEPS {
        let rate = closed_substeps as f64 * 1.5 / (2.0 * h);
        return Err(LqrError::Unresolved {
            substeps: closed_substeps,
            step_s: 2.0 * h,
            time_constant_s: 1.0 / rate,
        });
    }
    let max_substeps = max_substeps.max(closed_substeps).max(open_substeps);
    let residual = (p[n - 1] - (prob.jump.transpose() * p[0] * prob.jump + prob.q_jump)).norm()
        / p[n - 1].norm().max(1e-300);
    Ok(PeriodicRiccati {
        max_substeps,
        closed_loop_multipliers: eig(&closed),
        open_loop_multipliers: eig(&open),
        p,
        k: gains,
        periods,
        periodicity_residual: residual,
        closed_loop_monodromy: closed,
        open_loop_monodromy: open,
    })
}
