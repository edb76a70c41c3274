//! Chebyshev series on an interval: fit at Chebyshev nodes, evaluation (Clenshaw), derivative
//! and antiderivative series. Used to represent functions of the generator θ along a cycle
//! (the recovered constraint φ(θ), the reduced-dynamics coefficients) with derivatives that are
//! consistent to round-off. Evaluation does not allocate.
//!
//! A high-degree series is exact but slow to evaluate where it is evaluated millions of times
//! (Clenshaw's recurrence is a chain of dependent operations: degree 127 costs ~1 µs): a
//! [`Piecewise`] re-expands it on equal pieces in degree 7, checked against the series, for
//! the feedback laws that run inside the integrator.

/// A Chebyshev series `Σ c_j T_j(u)`, `u = (2x − lo − hi)/(hi − lo)`.
#[derive(Clone, Debug, PartialEq)]
pub struct Chebyshev {
    lo: f64,
    hi: f64,
    coeffs: Vec<f64>,
}

impl Chebyshev {
    /// Interpolates `f` at `n` Chebyshev points of the first kind on [lo, hi].
    pub fn fit(lo: f64, hi: f64, n: usize, mut f: impl FnMut(f64) -> f64) -> Self {
        let n = n.max(1);
        let nodes = Self::nodes(lo, hi, n);
        let values: Vec<f64> = nodes.iter().map(|&x| f(x)).collect();
        Self::from_values(lo, hi, &values)
    }

    /// The `n` Chebyshev points of the first kind on [lo, hi] (the order [`Self::from_values`]
    /// expects).
    pub fn nodes(lo: f64, hi: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| {
                let u = (std::f64::consts::PI * (k as f64 + 0.5) / n as f64).cos();
                0.5 * (lo + hi) + 0.5 * (hi - lo) * u
            })
            .collect()
    }

    /// The interpolant of `values` given at [`Self::nodes`].
    pub fn from_values(lo: f64, hi: f64, values: &[f64]) -> Self {
        let n = values.len();
        let mut coeffs = vec![0.0; n];
        for (j, c) in coeffs.iter_mut().enumerate() {
            let mut s = 0.0;
            for (k, v) in values.iter().enumerate() {
                s += v * (std::f64::consts::PI * j as f64 * (k as f64 + 0.5) / n as f64).cos();
            }
            *c = 2.0 * s / n as f64;
        }
        if let Some(c0) = coeffs.first_mut() {
            *c0 *= 0.5;
        }
        Self { lo, hi, coeffs }
    }

    /// The interval.
    pub fn domain(&self) -> (f64, f64) {
        (self.lo, self.hi)
    }

    /// Coefficients c_j.
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Value at x (Clenshaw's recurrence). Outside the interval the series is evaluated at the
    /// nearer end: a high-degree series grows like e^{n·acosh|u|} there, so extrapolating it
    /// would be meaningless.
    pub fn eval(&self, x: f64) -> f64 {
        let u = ((2.0 * x - self.lo - self.hi) / (self.hi - self.lo)).clamp(-1.0, 1.0);
        let (mut b1, mut b2) = (0.0, 0.0);
        for &c in self.coeffs.iter().skip(1).rev() {
            let b0 = 2.0 * u * b1 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        u * b1 - b2 + self.coeffs.first().copied().unwrap_or(0.0)
    }

    /// Values at M points at once: M independent Clenshaw chains run side by side (several
    /// times faster than M calls of [`Self::eval`], whose chain is one long dependency).
    pub fn eval_many<const M: usize>(&self, xs: [f64; M]) -> [f64; M] {
        let u: [f64; M] = std::array::from_fn(|k| {
            ((2.0 * xs[k] - self.lo - self.hi) / (self.hi - self.lo)).clamp(-1.0, 1.0)
        });
        let (mut b1, mut b2) = ([0.0; M], [0.0; M]);
        for &c in self.coeffs.iter().skip(1).rev() {
            for k in 0..M {
                let b0 = 2.0 * u[k] * b1[k] - b2[k] + c;
                b2[k] = b1[k];
                b1[k] = b0;
            }
        }
        let c0 = self.coeffs.first().copied().unwrap_or(0.0);
        std::array::from_fn(|k| u[k] * b1[k] - b2[k] + c0)
    }

    /// Value at x for any scalar type (dual numbers give the derivatives of the interpolant);
    /// outside the interval the series is evaluated at the nearer end, with zero derivative.
    pub fn eval_generic<T: num_dual::DualNum<Primitive = f64> + Copy>(&self, x: T) -> T {
        let mut u = (x * 2.0 - self.lo - self.hi) / (self.hi - self.lo);
        if u.re() > 1.0 {
            u = T::from(1.0);
        } else if u.re() < -1.0 {
            u = T::from(-1.0);
        }
        let (mut b1, mut b2) = (T::zero(), T::zero());
        for &c in self.coeffs.iter().skip(1).rev() {
            let b0 = u * b1 * 2.0 - b2 + c;
            b2 = b1;
            b1 = b0;
        }
        u * b1 - b2 + self.coeffs.first().copied().unwrap_or(0.0)
    }

    /// The series of the derivative d/dx.
    pub fn derivative(&self) -> Self {
        let n = self.coeffs.len();
        if n <= 1 {
            return Self {
                lo: self.lo,
                hi: self.hi,
                coeffs: vec![0.0],
            };
        }
        let mut d = vec![0.0; n];
        // c'_{j−1} = c'_{j+1} + 2 j c_j
        for j in (1..n).rev() {
            d[j - 1] = d.get(j + 1).copied().unwrap_or(0.0) + 2.0 * j as f64 * self.coeffs[j];
        }
        d[0] *= 0.5;
        d.truncate(n - 1);
        let scale = 2.0 / (self.hi - self.lo);
        for c in &mut d {
            *c *= scale;
        }
        Self {
            lo: self.lo,
            hi: self.hi,
            coeffs: d,
        }
    }

    /// The series of an antiderivative, zero at x = lo.
    pub fn integral(&self) -> Self {
        let n = self.coeffs.len();
        let half = 0.5 * (self.hi - self.lo);
        let mut a = vec![0.0; n + 1];
        let c = |j: usize| self.coeffs.get(j).copied().unwrap_or(0.0);
        // ∫T0 = T1, ∫T1 = T2/4 (+const), ∫Tj = T_{j+1}/(2(j+1)) − T_{j−1}/(2(j−1)).
        for (j, aj) in a.iter_mut().enumerate().skip(1) {
            let cm = if j == 1 { 2.0 * c(0) } else { c(j - 1) };
            *aj = half * (cm - c(j + 1)) / (2.0 * j as f64);
        }
        let mut out = Self {
            lo: self.lo,
            hi: self.hi,
            coeffs: a,
        };
        let at_lo = out.eval(self.lo);
        out.coeffs[0] -= at_lo;
        out
    }

    /// Largest magnitude of the last `k` coefficients (a size of the truncation error).
    pub fn tail(&self, k: usize) -> f64 {
        self.coeffs
            .iter()
            .rev()
            .take(k)
            .fold(0.0, |m, c| m.max(c.abs()))
    }
}

/// Coefficients per piece of a [`Piecewise`] (local degree 7).
const PIECE_COEFFS: usize = 8;

/// A [`Chebyshev`] series re-expanded on equal pieces as local degree-7 Chebyshev series:
/// evaluation is an index and eight Clenshaw steps, whatever the degree of the series. Built
/// by [`Chebyshev::piecewise`], which doubles the number of pieces until the re-expansion
/// agrees with the series to the asked tolerance between its interpolation points.
#[derive(Clone, Debug, PartialEq)]
pub struct Piecewise {
    lo: f64,
    hi: f64,
    pieces_per_unit: f64,
    coeffs: Vec<[f64; PIECE_COEFFS]>,
    max_error: f64,
}

impl Chebyshev {
    /// The piecewise re-expansion with at least 16 and at most 4096 pieces, fine enough that
    /// it differs from the series by at most `tol` (checked at 5 points between the nodes of
    /// every piece); the deviation reached is [`Piecewise::max_error`].
    pub fn piecewise(&self, tol: f64) -> Piecewise {
        let mut n = 32usize;
        loop {
            let p = Piecewise::build(self, n);
            if p.max_error <= tol || n >= 4096 {
                return p;
            }
            // The local error falls like the piece width to the 8th: aim at once for the
            // width that meets the tolerance (with a margin), in powers of two.
            let factor = (1.3 * (p.max_error / tol).powf(1.0 / 8.0)).max(2.0);
            n = (n as f64 * factor).min(4096.0) as usize;
            n = n.next_power_of_two().min(4096);
        }
    }
}

impl Piecewise {
    fn build(series: &Chebyshev, n: usize) -> Self {
        const M: usize = PIECE_COEFFS;
        let pi = std::f64::consts::PI;
        // The local interpolation at M Chebyshev points, as one matrix for every piece (as in
        // [`Chebyshev::from_values`]): nodes u_k, coefficients c_j = Σ_k W[j][k] f(u_k).
        let nodes: [f64; M] = std::array::from_fn(|k| (pi * (k as f64 + 0.5) / M as f64).cos());
        let weights: [[f64; M]; M] = std::array::from_fn(|j| {
            std::array::from_fn(|k| {
                let w = 2.0 / M as f64 * (pi * j as f64 * (k as f64 + 0.5) / M as f64).cos();
                if j == 0 { 0.5 * w } else { w }
            })
        });
        let (lo, hi) = series.domain();
        let w = (hi - lo) / n as f64;
        let mut out = Self {
            lo,
            hi,
            pieces_per_unit: n as f64 / (hi - lo),
            coeffs: Vec::with_capacity(n),
            max_error: 0.0,
        };
        for i in 0..n {
            let mid = lo + w * (i as f64 + 0.5);
            let values = series.eval_many::<M>(std::array::from_fn(|k| mid + 0.5 * w * nodes[k]));
            let c: [f64; M] =
                std::array::from_fn(|j| (0..M).map(|k| weights[j][k] * values[k]).sum());
            out.coeffs.push(c);
            let checks: [f64; 5] =
                std::array::from_fn(|k| lo + w * (i as f64 + (k as f64 + 0.5) / 5.0));
            for (x, v) in checks.into_iter().zip(series.eval_many(checks)) {
                out.max_error = out.max_error.max((out.eval(x) - v).abs());
            }
        }
        out
    }

    /// Largest deviation from the series found when it was built.
    pub fn max_error(&self) -> f64 {
        self.max_error
    }

    /// Number of pieces.
    pub fn pieces(&self) -> usize {
        self.coeffs.len()
    }

    /// Value at x; outside the interval, the value at the nearer end (as [`Chebyshev::eval`]).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        let n = self.coeffs.len();
        let t = ((x.clamp(self.lo, self.hi) - self.lo) * self.pieces_per_unit).max(0.0);
        let i = (t as usize).min(n - 1);
        let u = (2.0 * (t - i as f64) - 1.0).clamp(-1.0, 1.0);
        let c = &self.coeffs[i];
        let (mut b1, mut b2) = (0.0, 0.0);
        for &ck in c[1..].iter().rev() {
            let b0 = 2.0 * u * b1 - b2 + ck;
            b2 = b1;
            b1 = b0;
        }
        u * b1 - b2 + c[0]
    }
}

/// K series on one interval re-expanded on the same pieces ([`Piecewise`] for several
/// functions of one variable): one index and K interleaved Clenshaw chains per evaluation —
/// independent chains that the processor runs side by side.
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseBundle<const K: usize> {
    lo: f64,
    hi: f64,
    pieces_per_unit: f64,
    coeffs: Vec<[[f64; PIECE_COEFFS]; K]>,
    max_errors: [f64; K],
}

impl<const K: usize> PiecewiseBundle<K> {
    /// The bundle of `series` (on one interval, that of the first) with the fewest pieces (a
    /// power of two, ≤ 4096) at which every function is within its `tols[k]` of its series.
    pub fn new(series: [&Chebyshev; K], tols: [f64; K]) -> Self {
        // A coarse build of each tells the width it needs (the error falls like the width to
        // the 8th); all are then built at the finest, and refined while one is off.
        let mut n = series
            .iter()
            .zip(tols)
            .map(|(s, t)| {
                let e = Piecewise::build(s, 32).max_error;
                let factor = (1.3 * (e / t).powf(1.0 / 8.0)).max(1.0);
                ((32.0 * factor) as usize).next_power_of_two()
            })
            .max()
            .unwrap_or(1)
            .min(4096);
        let mut parts: Vec<Piecewise> = series.iter().map(|s| Piecewise::build(s, n)).collect();
        while n < 4096 && parts.iter().zip(tols).any(|(p, t)| p.max_error > t) {
            n *= 2;
            parts = series.iter().map(|s| Piecewise::build(s, n)).collect();
        }
        let (lo, hi) = series.first().map_or((0.0, 1.0), |s| s.domain());
        Self {
            lo,
            hi,
            pieces_per_unit: n as f64 / (hi - lo),
            coeffs: (0..n)
                .map(|i| std::array::from_fn(|k| parts[k].coeffs[i]))
                .collect(),
            max_errors: std::array::from_fn(|k| parts[k].max_error),
        }
    }

    /// Largest deviation of each function from its series found when it was built.
    pub fn max_errors(&self) -> [f64; K] {
        self.max_errors
    }

    /// Number of pieces.
    pub fn pieces(&self) -> usize {
        self.coeffs.len()
    }

    /// The K values at x (outside the interval, at the nearer end).
    #[inline]
    pub fn eval(&self, x: f64) -> [f64; K] {
        let n = self.coeffs.len();
        let t = ((x.clamp(self.lo, self.hi) - self.lo) * self.pieces_per_unit).max(0.0);
        let i = (t as usize).min(n - 1);
        let u = (2.0 * (t - i as f64) - 1.0).clamp(-1.0, 1.0);
        let c = &self.coeffs[i];
        let (mut b1, mut b2) = ([0.0; K], [0.0; K]);
        for j in (1..PIECE_COEFFS).rev() {
            for k in 0..K {
                let b0 = 2.0 * u * b1[k] - b2[k] + c[k][j];
                b2[k] = b1[k];
                b1[k] = b0;
            }
        }
        std::array::from_fn(|k| u * b1[k] - b2[k] + c[k][0])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fit_derivative_and_integral_of_a_smooth_function() {
        let f = Chebyshev::fit(-0.4, 0.3, 24, |x| (2.0 * x).sin() + x * x * x);
        let d = f.derivative();
        let dd = d.derivative();
        let i = f.integral();
        for k in 0..=50 {
            let x = -0.4 + 0.7 * k as f64 / 50.0;
            assert!((f.eval(x) - ((2.0 * x).sin() + x.powi(3))).abs() < 1e-14);
            let err = (d.eval(x) - (2.0 * (2.0 * x).cos() + 3.0 * x * x)).abs();
            // Differentiating an interpolant loses about n² ulps near the ends.
            assert!(err < 1e-11, "x = {x}: derivative error {err:e}");
            assert!((dd.eval(x) - (-4.0 * (2.0 * x).sin() + 6.0 * x)).abs() < 1e-8);
            let exact = |x: f64| -0.5 * (2.0 * x).cos() + x.powi(4) / 4.0;
            assert!((i.eval(x) - (exact(x) - exact(-0.4))).abs() < 1e-14);
        }
    }
}
