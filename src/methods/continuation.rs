//! Periodic orbits of a family of return maps P_p: ℝᴰ → ℝᴰ on a section (D coordinates),
//! depending on one named parameter p, and their natural-parameter continuation in p:
//! period-n orbits by Newton shooting on the n-fold map, a secant predictor with step
//! halving, detection and location of bifurcations (a real multiplier through −1 or +1, a
//! complex pair turning real) and branch switching at a period doubling.
//!
//! A system supplies its family as a [`ReturnFamily`] — the n-fold return with its product
//! Jacobian (the variational equations with the saltation matrices), the words for its
//! parameter and its own error type — and gets everything here. The compass walks in the
//! slope ψ through it (`systems::compass::continuation`).
//!
//! **Test functions.** With J the return-map Jacobian (of the n-fold map for a period-n
//! orbit): det(J + I) changes sign exactly when a real multiplier crosses −1 (a complex pair
//! contributes |λ + 1|² > 0), det(J − I) when one crosses +1, and the discriminant of the
//! characteristic polynomial, Π_{i<j} (λᵢ − λⱼ)², when a complex pair becomes real. Each sign
//! change between two branch points is located by the Illinois (regula falsi) method in p,
//! every trial a warm-started Newton solve.
//!
//! **Which complex/real changes are reported.** The discriminant changes sign also when two
//! multipliers far below the dominant one meet, and those are rounding noise: the product
//! Jacobian of an n-fold return carries relative errors of ~1e-8 (the integrator's tolerance
//! amplified along the product), and next to a double eigenvalue a pair moves by the square
//! root of a perturbation, ~1e-4 of the spectral radius. So a complex pair becoming real (or
//! a real pair becoming complex) is reported only where the pair meets at a modulus of at least
//! [`SIGNIFICANT_PAIR_RATIO`] times the spectral radius; consecutive reported changes on a
//! branch alternate in direction (a change the other way first is dropped with the noise).
//! What is not detected: two changes between the same two branch points (the sign returns)
//! and changes of pairs below that ratio.

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

use super::newton;
use super::poincare::multipliers;

/// The points z_0..z_{n−1}, the n returns' durations, the end point and the product
/// Jacobian of an n-fold return.
pub type NFold<const D: usize> = (
    Vec<SVector<f64, D>>,
    Vec<f64>,
    SVector<f64, D>,
    SMatrix<f64, D, D>,
);

/// A one-parameter family of return maps on a section with D coordinates.
pub trait ReturnFamily<const D: usize>: Sync {
    /// Why a return or an orbit failed, in the system's words.
    type Error: std::fmt::Display;
    /// The n-fold return from `z0` at parameter `p`, with the product of the returns'
    /// Jacobians.
    fn n_fold(&self, p: f64, z0: &SVector<f64, D>, n: usize) -> Result<NFold<D>, Self::Error>;
    /// The error "no orbit at `p` near `near`, because `reason`".
    fn no_orbit(&self, p: f64, near: &SVector<f64, D>, reason: String) -> Self::Error;
    /// The parameter value in words for messages ("ψ = 4.391°").
    fn describe(&self, p: f64) -> String;
    /// The multipliers of a Jacobian by decreasing modulus ([`sorted_multipliers`] unless the
    /// system has its own eigenvalue routine).
    fn eigenvalues(&self, j: &SMatrix<f64, D, D>) -> Vec<Complex<f64>> {
        sorted_multipliers(j)
    }
    /// A unit vector v with M v ≈ 0: the right singular vector of M's smallest singular value
    /// ([`null_direction`] unless the system has its own routine; static- and dynamic-size
    /// SVDs differ in the last bits).
    fn null_direction(&self, m: &SMatrix<f64, D, D>) -> Option<SVector<f64, D>> {
        null_direction(m)
    }
}

/// A unit vector v with M v ≈ 0: the right singular vector of M's smallest singular value.
pub fn null_direction<const D: usize>(m: &SMatrix<f64, D, D>) -> Option<SVector<f64, D>> {
    let svd = DMatrix::from_column_slice(D, D, m.as_slice()).svd(false, true);
    smallest_singular_direction(svd.singular_values.as_slice(), svd.v_t?.as_slice())
}

/// The unit right singular vector of the smallest singular value, from an SVD's singular
/// values and its Vᵀ (column-major, D × D).
pub fn smallest_singular_direction<const D: usize>(
    singular_values: &[f64],
    v_t: &[f64],
) -> Option<SVector<f64, D>> {
    let (imin, _) = singular_values
        .iter()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(b.1))?;
    // Row imin of the column-major Vᵀ.
    let v = SVector::<f64, D>::from_fn(|j, _| v_t[imin + j * D]);
    Some(v / v.norm())
}

/// A period-n orbit of the return map (n returns per cycle).
#[derive(Clone, Debug, PartialEq)]
pub struct PeriodicOrbit<const D: usize> {
    /// The parameter, in the family's unit (the compass: the slope ψ in rad).
    pub parameter: f64,
    /// Returns per cycle.
    pub period: usize,
    /// The points z_0..z_{n−1} on the section.
    pub points: Vec<SVector<f64, D>>,
    /// Durations of the n returns, s.
    pub step_durations_s: Vec<f64>,
    /// Jacobian of the n-fold return map at z_0.
    pub jacobian: SMatrix<f64, D, D>,
    /// Its eigenvalues by decreasing modulus.
    pub multipliers: Vec<Complex<f64>>,
    /// Newton iterations.
    pub iterations: usize,
    /// |Pⁿ(z) − z|.
    pub residual: f64,
}

/// Two points of an orbit closer than this on the section are the same point (a repeated
/// orbit); see [`PeriodicOrbit::is_primitive`].
pub const REPEAT_TOL: f64 = 1e-7;

impl<const D: usize> PeriodicOrbit<D> {
    /// Largest multiplier modulus.
    pub fn spectral_radius(&self) -> f64 {
        self.multipliers.first().map_or(f64::NAN, |c| c.norm())
    }

    /// The smallest d ≥ 1 with z_{k+d} = z_k for every k (to `tol`): the number of returns of
    /// the orbit's primitive cycle. A period-2n orbit of Newton's that is a period-n orbit
    /// traversed twice has primitive period n.
    pub fn primitive_period(&self, tol: f64) -> usize {
        let n = self.points.len();
        (1..n)
            .filter(|d| n.is_multiple_of(*d))
            .find(|&d| (0..n).all(|k| (self.points[k] - self.points[(k + d) % n]).norm() <= tol))
            .unwrap_or(n)
    }

    /// True unless the orbit is a shorter orbit repeated ([`Self::primitive_period`] with a
    /// tolerance far above Newton's: a repeated orbit's copies agree to the Newton tolerance,
    /// a genuine period-2n orbit's halves differ like the square root of the distance in p
    /// from its period doubling — for the compass 1e-5 within 1e-10 rad of it).
    pub fn is_primitive(&self) -> bool {
        self.primitive_period(REPEAT_TOL) == self.period
    }
}

/// det M (nalgebra's: closed forms up to 3 × 3, LU beyond; through a dynamic matrix, which
/// const-generic code can call for any D).
fn det<const D: usize>(m: &SMatrix<f64, D, D>) -> f64 {
    DMatrix::from_column_slice(D, D, m.as_slice()).determinant()
}

pub use super::newton::NewtonOptions;

/// The eigenvalues of J by decreasing modulus, ties broken by the real and then the
/// imaginary part (so that a conjugate pair is listed + first).
pub fn sorted_multipliers<const D: usize>(j: &SMatrix<f64, D, D>) -> Vec<Complex<f64>> {
    let mut ev = multipliers(j);
    ev.sort_by(|a, b| {
        b.norm()
            .total_cmp(&a.norm())
            .then(b.re.total_cmp(&a.re))
            .then(b.im.total_cmp(&a.im))
    });
    ev
}

/// Newton shooting for a period-n orbit at parameter `p` from a guess
/// ([`super::newton::fixed_point`] on the n-fold return).
pub fn find_periodic<const D: usize, F: ReturnFamily<D>>(
    family: &F,
    p: f64,
    guess: &SVector<f64, D>,
    n: usize,
    opts: &NewtonOptions,
) -> Result<PeriodicOrbit<D>, F::Error> {
    let fp = newton::fixed_point(guess, opts, |z| {
        let (points, durations, end, jacobian) = family.n_fold(p, z, n)?;
        Ok((end, jacobian, (points, durations)))
    })
    .map_err(|e| match e {
        newton::NewtonError::Start(e) => e,
        other => {
            let near = other.last_iterate().copied().unwrap_or(*guess);
            family.no_orbit(p, &near, other.reason())
        }
    })?;
    let (points, step_durations_s) = fp.value;
    Ok(PeriodicOrbit {
        parameter: p,
        period: n,
        points,
        step_durations_s,
        multipliers: family.eigenvalues(&fp.jacobian),
        jacobian: fp.jacobian,
        iterations: fp.iterations,
        residual: fp.residual,
    })
}

/// Kinds of bifurcation on a branch.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum BifurcationKind {
    /// A real multiplier crosses −1.
    PeriodDoubling,
    /// A real multiplier crosses +1.
    Fold,
    /// A complex pair of multipliers becomes real.
    ComplexToReal,
    /// A real pair of multipliers becomes complex.
    RealToComplex,
}

/// The smallest modulus, relative to the spectral radius, at which a pair of multipliers
/// meeting (complex ↔ real) is reported (see the module).
pub const SIGNIFICANT_PAIR_RATIO: f64 = 1e-4;

/// Whether the two multipliers of `orbit` closest to each other (the pair that meets at a
/// complex/real change) matter next to the dominant one ([`SIGNIFICANT_PAIR_RATIO`]).
fn pair_matters<const D: usize>(orbit: &PeriodicOrbit<D>) -> bool {
    let m = &orbit.multipliers;
    let rho = orbit.spectral_radius();
    let mut closest: Option<(f64, f64)> = None;
    for (i, a) in m.iter().enumerate() {
        for b in &m[i + 1..] {
            let d = (a - b).norm();
            if closest.is_none_or(|(c, _)| d < c) {
                closest = Some((d, a.norm().max(b.norm())));
            }
        }
    }
    closest.is_some_and(|(_, modulus)| modulus >= SIGNIFICANT_PAIR_RATIO * rho)
}

impl BifurcationKind {
    /// Words for output.
    pub fn words(self) -> &'static str {
        match self {
            BifurcationKind::PeriodDoubling => "period doubling",
            BifurcationKind::Fold => "fold (multiplier +1)",
            BifurcationKind::ComplexToReal => "complex pair becomes real",
            BifurcationKind::RealToComplex => "real pair becomes complex",
        }
    }
}

/// A located bifurcation.
#[derive(Clone, Debug, PartialEq)]
pub struct Bifurcation<const D: usize> {
    /// Kind.
    pub kind: BifurcationKind,
    /// Period of the branch it lies on.
    pub period: usize,
    /// The parameter, located to the options' tolerance.
    pub parameter: f64,
    /// The orbit there.
    pub orbit: PeriodicOrbit<D>,
}

/// A followed branch.
#[derive(Clone, Debug, PartialEq)]
pub struct Branch<const D: usize> {
    /// Returns per cycle.
    pub period: usize,
    /// Orbits at the requested parameters (in order) where the branch exists.
    pub points: Vec<PeriodicOrbit<D>>,
    /// Bifurcations located between them.
    pub bifurcations: Vec<Bifurcation<D>>,
    /// Why the branch ended before the last requested parameter, if it did.
    pub ended: Option<String>,
}

/// The three test functions (period doubling, fold, complex/real) of a Jacobian. For D = 3
/// the discriminant is the characteristic cubic's, from its coefficients; for D = 2
/// tr² − 4 det; for other D the product of the squared eigenvalue differences.
pub fn test_functions<const D: usize>(j: &SMatrix<f64, D, D>) -> [f64; 3] {
    let i = SMatrix::<f64, D, D>::identity();
    let pd = det(&(j + i));
    let fold = det(&(j - i));
    let disc = match D {
        1 => 1.0,
        2 => j.trace() * j.trace() - 4.0 * det(j),
        3 => {
            // Characteristic polynomial λ³ + a λ² + b λ + c.
            let a = -j.trace();
            let b = 0.5 * (j.trace() * j.trace() - (j * j).trace());
            let c = -det(j);
            18.0 * a * b * c - 4.0 * a.powi(3) * c + a * a * b * b - 4.0 * b.powi(3) - 27.0 * c * c
        }
        _ => {
            let ev = multipliers(j);
            let mut d = Complex::new(1.0, 0.0);
            for (k, a) in ev.iter().enumerate() {
                for b in &ev[k + 1..] {
                    d *= (a - b) * (a - b);
                }
            }
            d.re
        }
    };
    [pd, fold, disc]
}

/// Options of the continuation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContinuationOptions {
    /// Newton's stopping rule.
    pub newton: NewtonOptions,
    /// Bifurcation location tolerance in the parameter.
    pub locate_tol: f64,
    /// Smallest sub-step between grid points before the branch is declared ended.
    pub min_step: f64,
    /// Largest step between the orbits whose test functions are compared (grid steps are cut
    /// into sub-steps of at most this): the bifurcations found are then the same on any grid at
    /// least this fine near them (`f64::INFINITY`: the grid's own steps).
    pub max_step: f64,
}

/// Follows a period-n orbit from `start` over the increasing or decreasing parameters
/// `grid` (start's first), with sub-steps where a grid step fails. A step whose Newton solve
/// lands on a shorter orbit repeated (near a period doubling the period-2n orbit is close to
/// the period-n one traversed twice, and a long predictor step falls onto it) is a failed step
/// too: the branch is never continued on a repeated orbit, so its test functions are those of
/// its primitive period.
pub fn continue_branch<const D: usize, F: ReturnFamily<D>>(
    family: &F,
    start: PeriodicOrbit<D>,
    grid: &[f64],
    opts: &ContinuationOptions,
) -> Branch<D> {
    let n = start.period;
    let mut last = start.clone();
    let mut points = vec![start];
    let mut bifurcations = Vec::new();
    let mut ended = None;
    let mut prev: Option<(f64, SVector<f64, D>)> = None;
    'grid: for &target in grid.iter().skip(1) {
        let mut cur = last.clone();
        let mut h = target - cur.parameter;
        h = h.signum() * h.abs().min(opts.max_step);
        loop {
            let next = if (target - cur.parameter).abs() <= h.abs() * (1.0 + 1e-12) {
                target
            } else {
                cur.parameter + h
            };
            let z = cur.points[0];
            let guess = match prev {
                Some((s0, z0)) if (cur.parameter - s0).abs() > 0.0 => {
                    z + (z - z0) * ((next - cur.parameter) / (cur.parameter - s0))
                }
                _ => z,
            };
            let solved = find_periodic(family, next, &guess, n, &opts.newton).and_then(|o| {
                if o.is_primitive() {
                    Ok(o)
                } else {
                    let d = o.primitive_period(REPEAT_TOL);
                    Err(family.no_orbit(
                        next,
                        &o.points[0],
                        format!(
                            "Newton found the period-{d} orbit traversed {} times",
                            n / d
                        ),
                    ))
                }
            });
            match solved {
                Ok(o) => {
                    let f0 = test_functions(&cur.jacobian);
                    let f1 = test_functions(&o.jacobian);
                    // The discriminant is positive where every multiplier is real.
                    let pair_kind = if f1[2] > 0.0 {
                        BifurcationKind::ComplexToReal
                    } else {
                        BifurcationKind::RealToComplex
                    };
                    for (k, kind) in [
                        BifurcationKind::PeriodDoubling,
                        BifurcationKind::Fold,
                        pair_kind,
                    ]
                    .into_iter()
                    .enumerate()
                    {
                        if f0[k].signum() == f1[k].signum() {
                            continue;
                        }
                        if k == 2 && !pair_matters(&cur) && !pair_matters(&o) {
                            continue;
                        }
                        let Some(b) = locate(family, &cur, &o, k, kind, opts) else {
                            continue;
                        };
                        if k == 2 {
                            let last_pair =
                                bifurcations.iter().rev().find(|x: &&Bifurcation<D>| {
                                    matches!(
                                        x.kind,
                                        BifurcationKind::ComplexToReal
                                            | BifurcationKind::RealToComplex
                                    )
                                });
                            if !pair_matters(&b.orbit) || last_pair.is_some_and(|x| x.kind == kind)
                            {
                                continue;
                            }
                        }
                        bifurcations.push(b);
                    }
                    prev = Some((cur.parameter, cur.points[0]));
                    let reached = next == target;
                    cur = o;
                    if reached {
                        last = cur.clone();
                        points.push(cur);
                        continue 'grid;
                    }
                }
                Err(e) => {
                    h *= 0.5;
                    if h.abs() < opts.min_step {
                        ended = Some(format!(
                            "the period-{n} branch ends near {} ({e})",
                            family.describe(cur.parameter)
                        ));
                        break 'grid;
                    }
                }
            }
        }
    }
    Branch {
        period: n,
        points,
        bifurcations,
        ended,
    }
}

/// Locates the zero of test function `k` between two orbits of a branch (Illinois method).
fn locate<const D: usize, F: ReturnFamily<D>>(
    family: &F,
    a: &PeriodicOrbit<D>,
    b: &PeriodicOrbit<D>,
    k: usize,
    kind: BifurcationKind,
    opts: &ContinuationOptions,
) -> Option<Bifurcation<D>> {
    let n = a.period;
    let (mut sa, mut fa, mut za) = (a.parameter, test_functions(&a.jacobian)[k], a.points[0]);
    let (mut sb, mut fb, mut zb) = (b.parameter, test_functions(&b.jacobian)[k], b.points[0]);
    let mut side = 0;
    let mut best = b.clone();
    for _ in 0..100 {
        if (sb - sa).abs() <= opts.locate_tol {
            break;
        }
        let mut s = sb - fb * (sb - sa) / (fb - fa);
        if !s.is_finite() || (s - sa) * (s - sb) >= 0.0 {
            s = 0.5 * (sa + sb);
        }
        let w = (s - sa) / (sb - sa);
        let guess = za + (zb - za) * w;
        let o = find_periodic(family, s, &guess, n, &opts.newton).ok()?;
        if !o.is_primitive() {
            return None;
        }
        let f = test_functions(&o.jacobian)[k];
        if f.signum() == fb.signum() {
            (sb, fb, zb) = (s, f, o.points[0]);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            (sa, fa, za) = (s, f, o.points[0]);
            if side == -1 {
                fb *= 0.5;
            }
            side = -1;
        }
        best = o;
    }
    Some(Bifurcation {
        kind,
        period: n,
        parameter: best.parameter,
        orbit: best,
    })
}

/// The period-2n orbit born at a period doubling of a period-n orbit: Newton on the 2n-fold
/// map from the orbit displaced by `eps` along the eigenvector of the multiplier near −1, at
/// parameters `dp` past the bifurcation (each pair tried in turn).
pub fn switch_at_period_doubling<const D: usize, F: ReturnFamily<D>>(
    family: &F,
    bif: &Bifurcation<D>,
    dp: &[f64],
    eps: &[f64],
    opts: &NewtonOptions,
) -> Option<PeriodicOrbit<D>> {
    let o = &bif.orbit;
    // Eigenvector for the real eigenvalue nearest −1 (null vector of J + I).
    let v = family.null_direction(&(o.jacobian + SMatrix::<f64, D, D>::identity()))?;
    for ds in dp {
        for e in eps {
            let guess = o.points[0] + v * *e;
            if let Ok(p2) = find_periodic(family, bif.parameter + ds, &guess, 2 * o.period, opts) {
                // A genuine doubled orbit: its two halves differ (clearly: 100 × the repeat
                // tolerance, so that the first continuation step does not fall back).
                if p2.primitive_period(100.0 * REPEAT_TOL) == p2.period {
                    return Some(p2);
                }
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{SMatrix, SVector};

    /// The logistic map x ↦ r x (1 − x) as a family in r (D = 1, one "return" per
    /// iteration): its fixed point 1 − 1/r has the multiplier 2 − r and doubles at r = 3;
    /// the period-2 orbit born there doubles again at r = 1 + √6.
    struct Logistic;

    impl ReturnFamily<1> for Logistic {
        type Error = String;
        fn n_fold(&self, r: f64, z0: &SVector<f64, 1>, n: usize) -> Result<NFold<1>, String> {
            let (mut x, mut jac) = (z0[0], 1.0);
            let mut pts = Vec::with_capacity(n);
            for _ in 0..n {
                pts.push(SVector::<f64, 1>::new(x));
                jac *= r * (1.0 - 2.0 * x);
                x = r * x * (1.0 - x);
            }
            Ok((
                pts,
                vec![1.0; n],
                SVector::<f64, 1>::new(x),
                SMatrix::<f64, 1, 1>::new(jac),
            ))
        }
        fn no_orbit(&self, r: f64, near: &SVector<f64, 1>, reason: String) -> String {
            format!("no orbit at r = {r} near {}: {reason}", near[0])
        }
        fn describe(&self, r: f64) -> String {
            format!("r = {r:.6}")
        }
    }

    const NEWTON: NewtonOptions = NewtonOptions {
        tol: 1e-13,
        stall_tol: 1e-13,
        max_iterations: 40,
    };

    #[test]
    fn the_logistic_cascade_is_located_where_the_closed_forms_put_it() {
        let start =
            find_periodic(&Logistic, 2.5, &SVector::<f64, 1>::new(0.5), 1, &NEWTON).unwrap();
        assert!((start.points[0][0] - 0.6).abs() < 1e-12);
        let opts = ContinuationOptions {
            newton: NEWTON,
            locate_tol: 1e-11,
            min_step: 1e-9,
            max_step: f64::INFINITY,
        };
        let grid: Vec<f64> = (0..=20).map(|k| 2.5 + 0.04 * k as f64).collect();
        let b = continue_branch(&Logistic, start, &grid, &opts);
        assert_eq!(b.points.len(), 21, "{:?}", b.ended);
        let pd: Vec<_> = b
            .bifurcations
            .iter()
            .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
            .collect();
        assert_eq!(pd.len(), 1);
        assert!((pd[0].parameter - 3.0).abs() < 1e-9, "{}", pd[0].parameter);
        let two = switch_at_period_doubling(&Logistic, pd[0], &[1e-3], &[1e-2], &NEWTON)
            .expect("the period-2 orbit");
        let r = two.parameter;
        // The period-2 points are the roots of r²x² − r(r + 1)x + (r + 1) = 0.
        let disc = ((r + 1.0) * (r - 3.0)).sqrt();
        let roots = [(r + 1.0 - disc) / (2.0 * r), (r + 1.0 + disc) / (2.0 * r)];
        for p in &two.points {
            assert!(
                roots.iter().any(|x| (x - p[0]).abs() < 1e-10),
                "{p} vs {roots:?}"
            );
        }
        let grid2: Vec<f64> = (0..=30).map(|k| r + (3.47 - r) * k as f64 / 30.0).collect();
        let b2 = continue_branch(&Logistic, two, &grid2, &opts);
        let pd2 = b2
            .bifurcations
            .iter()
            .find(|b| b.kind == BifurcationKind::PeriodDoubling)
            .expect("the second doubling");
        assert!(
            (pd2.parameter - (1.0 + 6f64.sqrt())).abs() < 1e-9,
            "{}",
            pd2.parameter
        );
    }

    #[test]
    fn test_functions_of_a_2x2_see_a_pair_turn_real() {
        // Rotation-scaling with eigenvalues a ± b i: discriminant −4b² < 0; a real pair > 0.
        let complex = SMatrix::<f64, 2, 2>::new(0.3, -0.4, 0.4, 0.3);
        let real = SMatrix::<f64, 2, 2>::new(0.3, 0.0, 0.0, -0.5);
        assert!(test_functions(&complex)[2] < 0.0);
        assert!(test_functions(&real)[2] > 0.0);
        // The D = 3 closed form agrees in sign with the eigenvalue product.
        let j3 = SMatrix::<f64, 3, 3>::new(0.1, -0.6, 0.0, 0.6, 0.1, 0.0, 0.0, 0.0, 0.4);
        let ev = multipliers(&j3);
        let mut d = Complex::new(1.0, 0.0);
        for (k, a) in ev.iter().enumerate() {
            for b in &ev[k + 1..] {
                d *= (a - b) * (a - b);
            }
        }
        let f = test_functions(&j3)[2];
        assert!(
            f < 0.0 && (f - d.re).abs() < 1e-12 * f.abs().max(1.0),
            "{f} vs {}",
            d.re
        );
    }
}
