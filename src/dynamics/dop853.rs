//! Dormand–Prince 8(5,3) explicit Runge–Kutta integrator with its 7th-order dense output.
//!
//! Coefficients are those of Hairer, Nørsett & Wanner's `DOP853` (Solving ODEs I, §II.10),
//! with the same error estimator (a blend of the 5th- and 3rd-order embedded estimates) and the
//! same step-size controller as the reference Fortran code. The dense output needs three extra
//! stages; they are computed lazily, only when [`Dop853::dense`] is asked for (event location,
//! output), so plain stepping costs 12 field evaluations per accepted step.
//!
//! The integrator holds no reference to the right-hand side: each call takes it as a closure,
//! which lets a caller change the field between steps (after an impact) without rebuilding.

// The tableau is kept digit for digit as published; f64 rounds it.
#![allow(clippy::excessive_precision, clippy::unreadable_literal)]

use super::state::OdeState;

const N_STAGES: usize = 12;
const N_EXT: usize = 16;

const C: [f64; N_EXT] = [
    0.0,
    0.526001519587677318785587544488e-01,
    0.789002279381515978178381316732e-01,
    0.118350341907227396726757197510,
    0.281649658092772603273242802490,
    0.333333333333333333333333333333,
    0.25,
    0.307692307692307692307692307692,
    0.651282051282051282051282051282,
    0.6,
    0.857142857142857142857142857142,
    1.0,
    1.0,
    0.1,
    0.2,
    0.777777777777777777777777777778,
];

#[rustfmt::skip]
const A: [[f64; N_EXT]; N_EXT] = {
    let mut a = [[0.0; N_EXT]; N_EXT];
    a[1][0] = 5.26001519587677318785587544488e-2;
    a[2][0] = 1.97250569845378994544595329183e-2;
    a[2][1] = 5.91751709536136983633785987549e-2;
    a[3][0] = 2.95875854768068491816892993775e-2;
    a[3][2] = 8.87627564304205475450678981324e-2;
    a[4][0] = 2.41365134159266685502369798665e-1;
    a[4][2] = -8.84549479328286085344864962717e-1;
    a[4][3] = 9.24834003261792003115737966543e-1;
    a[5][0] = 3.7037037037037037037037037037e-2;
    a[5][3] = 1.70828608729473871279604482173e-1;
    a[5][4] = 1.25467687566822425016691814123e-1;
    a[6][0] = 3.7109375e-2;
    a[6][3] = 1.70252211019544039314978060272e-1;
    a[6][4] = 6.02165389804559606850219397283e-2;
    a[6][5] = -1.7578125e-2;
    a[7][0] = 3.70920001185047927108779319836e-2;
    a[7][3] = 1.70383925712239993810214054705e-1;
    a[7][4] = 1.07262030446373284651809199168e-1;
    a[7][5] = -1.53194377486244017527936158236e-2;
    a[7][6] = 8.27378916381402288758473766002e-3;
    a[8][0] = 6.24110958716075717114429577812e-1;
    a[8][3] = -3.36089262944694129406857109825;
    a[8][4] = -8.68219346841726006818189891453e-1;
    a[8][5] = 2.75920996994467083049415600797e1;
    a[8][6] = 2.01540675504778934086186788979e1;
    a[8][7] = -4.34898841810699588477366255144e1;
    a[9][0] = 4.77662536438264365890433908527e-1;
    a[9][3] = -2.48811461997166764192642586468;
    a[9][4] = -5.90290826836842996371446475743e-1;
    a[9][5] = 2.12300514481811942347288949897e1;
    a[9][6] = 1.52792336328824235832596922938e1;
    a[9][7] = -3.32882109689848629194453265587e1;
    a[9][8] = -2.03312017085086261358222928593e-2;
    a[10][0] = -9.3714243008598732571704021658e-1;
    a[10][3] = 5.18637242884406370830023853209;
    a[10][4] = 1.09143734899672957818500254654;
    a[10][5] = -8.14978701074692612513997267357;
    a[10][6] = -1.85200656599969598641566180701e1;
    a[10][7] = 2.27394870993505042818970056734e1;
    a[10][8] = 2.49360555267965238987089396762;
    a[10][9] = -3.0467644718982195003823669022;
    a[11][0] = 2.27331014751653820792359768449;
    a[11][3] = -1.05344954667372501984066689879e1;
    a[11][4] = -2.00087205822486249909675718444;
    a[11][5] = -1.79589318631187989172765950534e1;
    a[11][6] = 2.79488845294199600508499808837e1;
    a[11][7] = -2.85899827713502369474065508674;
    a[11][8] = -8.87285693353062954433549289258;
    a[11][9] = 1.23605671757943030647266201528e1;
    a[11][10] = 6.43392746015763530355970484046e-1;
    // Row 12: the 8th-order weights b_i (the solution update).
    a[12][0] = 5.42937341165687622380535766363e-2;
    a[12][5] = 4.45031289275240888144113950566;
    a[12][6] = 1.89151789931450038304281599044;
    a[12][7] = -5.8012039600105847814672114227;
    a[12][8] = 3.1116436695781989440891606237e-1;
    a[12][9] = -1.52160949662516078556178806805e-1;
    a[12][10] = 2.01365400804030348374776537501e-1;
    a[12][11] = 4.47106157277725905176885569043e-2;
    // Rows 13..15: extra stages of the dense output.
    a[13][0] = 5.61675022830479523392909219681e-2;
    a[13][6] = 2.53500210216624811088794765333e-1;
    a[13][7] = -2.46239037470802489917441475441e-1;
    a[13][8] = -1.24191423263816360469010140626e-1;
    a[13][9] = 1.5329179827876569731206322685e-1;
    a[13][10] = 8.20105229563468988491666602057e-3;
    a[13][11] = 7.56789766054569976138603589584e-3;
    a[13][12] = -8.298e-3;
    a[14][0] = 3.18346481635021405060768473261e-2;
    a[14][5] = 2.83009096723667755288322961402e-2;
    a[14][6] = 5.35419883074385676223797384372e-2;
    a[14][7] = -5.49237485713909884646569340306e-2;
    a[14][10] = -1.08347328697249322858509316994e-4;
    a[14][11] = 3.82571090835658412954920192323e-4;
    a[14][12] = -3.40465008687404560802977114492e-4;
    a[14][13] = 1.41312443674632500278074618366e-1;
    a[15][0] = -4.28896301583791923408573538692e-1;
    a[15][5] = -4.69762141536116384314449447206;
    a[15][6] = 7.68342119606259904184240953878;
    a[15][7] = 4.06898981839711007970213554331;
    a[15][8] = 3.56727187455281109270669543021e-1;
    a[15][12] = -1.39902416515901462129418009734e-3;
    a[15][13] = 2.9475147891527723389556272149;
    a[15][14] = -9.15095847217987001081870187138;
    a
};

/// 5th-order error estimator weights (over stages 0..=12).
const E5: [f64; 13] = [
    0.1312004499419488073250102996e-1,
    0.0,
    0.0,
    0.0,
    0.0,
    -0.1225156446376204440720569753e1,
    -0.4957589496572501915214079952,
    0.1664377182454986536961530415e1,
    -0.3503288487499736816886487290,
    0.3341791187130174790297318841,
    0.8192320648511571246570742613e-1,
    -0.2235530786388629525884427845e-1,
    0.0,
];

/// 3rd-order error estimator weights: b_i minus the 3rd-order weights.
const E3: [f64; 13] = {
    let mut e = [0.0; 13];
    let mut i = 0;
    while i < N_STAGES {
        e[i] = A[12][i];
        i += 1;
    }
    e[0] -= 0.244094488188976377952755905512;
    e[8] -= 0.733846688281611857341361741547;
    e[11] -= 0.220588235294117647058823529412e-1;
    e
};

/// Dense-output coefficients for the 4th..7th interpolation terms.
#[rustfmt::skip]
const D: [[f64; N_EXT]; 4] = {
    let mut d = [[0.0; N_EXT]; 4];
    d[0][0] = -0.84289382761090128651353491142e1;
    d[0][5] = 0.56671495351937776962531783590;
    d[0][6] = -0.30689499459498916912797304727e1;
    d[0][7] = 0.23846676565120698287728149680e1;
    d[0][8] = 0.21170345824450282767155149946e1;
    d[0][9] = -0.87139158377797299206789907490;
    d[0][10] = 0.22404374302607882758541771650e1;
    d[0][11] = 0.63157877876946881815570249290;
    d[0][12] = -0.88990336451333310820698117400e-1;
    d[0][13] = 0.18148505520854727256656404962e2;
    d[0][14] = -0.91946323924783554000451984436e1;
    d[0][15] = -0.44360363875948939664310572000e1;
    d[1][0] = 0.10427508642579134603413151009e2;
    d[1][5] = 0.24228349177525818288430175319e3;
    d[1][6] = 0.16520045171727028198505394887e3;
    d[1][7] = -0.37454675472269020279518312152e3;
    d[1][8] = -0.22113666853125306036270938578e2;
    d[1][9] = 0.77334326684722638389603898808e1;
    d[1][10] = -0.30674084731089398182061213626e2;
    d[1][11] = -0.93321305264302278729567221706e1;
    d[1][12] = 0.15697238121770843886131091075e2;
    d[1][13] = -0.31139403219565177677282850411e2;
    d[1][14] = -0.93529243588444783865713862664e1;
    d[1][15] = 0.35816841486394083752465898540e2;
    d[2][0] = 0.19985053242002433820987653617e2;
    d[2][5] = -0.38703730874935176555105901742e3;
    d[2][6] = -0.18917813819516756882830838328e3;
    d[2][7] = 0.52780815920542364900561016686e3;
    d[2][8] = -0.11573902539959630126141871134e2;
    d[2][9] = 0.68812326946963000169666922661e1;
    d[2][10] = -0.10006050966910838403183860980e1;
    d[2][11] = 0.77771377980534432092869265740;
    d[2][12] = -0.27782057523535084065932004339e1;
    d[2][13] = -0.60196695231264120758267380846e2;
    d[2][14] = 0.84320405506677161018159903784e2;
    d[2][15] = 0.11992291136182789328035130030e2;
    d[3][0] = -0.25693933462703749003312586129e2;
    d[3][5] = -0.15418974869023643374053993627e3;
    d[3][6] = -0.23152937917604549567536039109e3;
    d[3][7] = 0.35763911791061412378285349910e3;
    d[3][8] = 0.93405324183624310003907691704e2;
    d[3][9] = -0.37458323136451633156875139351e2;
    d[3][10] = 0.10409964950896230045147246184e3;
    d[3][11] = 0.29840293426660503123344363579e2;
    d[3][12] = -0.43533456590011143754432175058e2;
    d[3][13] = 0.96324553959188282948394950600e2;
    d[3][14] = -0.39177261675615439165231486172e2;
    d[3][15] = -0.14972683625798562581422125276e3;
    d
};

const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
/// Exponent of the controller, −1/(p+1) with the estimator order p = 7.
const ERROR_EXPONENT: f64 = -1.0 / 8.0;
/// Weight of the previous step's error in the step-size controller after an accepted step
/// (Hairer's PI stabilization, β; 0 is the plain controller).
const PI_BETA: f64 = 0.04;
/// The logarithm of the previous error ratio a controller starts from (and after a restart),
/// ln 1e-4 — also the floor of the ratio it remembers (Hairer's `facold = max(err, 1e-4)`).
const LN_ERR_OLD_START: f64 = -9.210340371976182;

/// Tolerances and limits of the integrator.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IntegratorOptions {
    /// Relative tolerance (dimensionless). Default 1e-12.
    pub rtol: f64,
    /// Absolute tolerance (units of the state). Default 1e-12.
    pub atol: f64,
    /// Largest step allowed, s. Default `f64::INFINITY`.
    pub max_step_s: f64,
    /// First step, s; `None` selects it automatically (Hairer's rule). Default `None`.
    pub first_step_s: Option<f64>,
}

impl Default for IntegratorOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-12,
            atol: 1e-12,
            max_step_s: f64::INFINITY,
            first_step_s: None,
        }
    }
}

/// Why an integration step failed.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum StepError {
    /// The controller shrank the step below ~10 ulp of t.
    #[error("step size collapsed to {h_s:e} s at t = {t_s} s (stiff or singular dynamics)")]
    StepSizeCollapse {
        /// Time of the failure, s.
        t_s: f64,
        /// Rejected step, s.
        h_s: f64,
    },
    /// The field returned NaN or ∞ at an accepted state.
    #[error("the vector field is not finite at t = {t_s} s")]
    NonFinite {
        /// Time of the failure, s.
        t_s: f64,
    },
}

/// Work counters of an integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct IntegratorStats {
    /// Right-hand-side evaluations.
    pub n_fev: u64,
    /// Accepted steps.
    pub n_accepted: u64,
    /// Rejected steps.
    pub n_rejected: u64,
}

/// y + h Σ_{j<S} A[S][j] k_j, term by term in the order of j (row `S` of the tableau; a const
/// row, so the zero entries drop out when this is inlined).
#[inline(always)]
fn combo<S: OdeState, const ROW: usize>(y: &S, h: f64, k: &[S; 13]) -> S {
    let mut ys = *y;
    let mut j = 0;
    while j < ROW {
        let a = A[ROW][j];
        if a != 0.0 {
            ys.add_scaled(h * a, &k[j]);
        }
        j += 1;
    }
    ys
}

/// Σ_j w_j k_j over the 13 stages (an error estimator's weights), zero weights skipped.
#[inline(always)]
fn weighted<S: OdeState>(w: &[f64; 13], k: &[S; 13]) -> S {
    let mut e = S::zeros();
    let mut j = 0;
    while j < 13 {
        if w[j] != 0.0 {
            e.add_scaled(w[j], &k[j]);
        }
        j += 1;
    }
    e
}

/// DOP853 stepper with dense output. Allocation-free; `S` is a fixed-size state.
#[derive(Clone, Debug)]
pub struct Dop853<S: OdeState> {
    opts: IntegratorOptions,
    t: f64,
    y: S,
    /// Stages of the last accepted step; `k[0]` = f(t_old, y_old), `k[12]` = f(t, y).
    k: [S; N_EXT],
    t_old: f64,
    y_old: S,
    h_abs: f64,
    /// The logarithm of the last accepted step's error ratio (for the PI controller).
    ln_err_old: f64,
    dense_ready: bool,
    has_step: bool,
    /// Interpolation coefficients, valid when `dense_ready`.
    interp: [S; 7],
    stats: IntegratorStats,
}

impl<S: OdeState> Dop853<S> {
    /// Starts at (t0, y0). Costs one or two field evaluations (first-step selection).
    pub fn new<F: FnMut(f64, &S) -> S>(
        f: &mut F,
        t0_s: f64,
        y0: S,
        opts: IntegratorOptions,
    ) -> Result<Self, StepError> {
        let f0 = f(t0_s, &y0);
        if !f0.is_finite() || !y0.is_finite() {
            return Err(StepError::NonFinite { t_s: t0_s });
        }
        let mut k = [S::zeros(); N_EXT];
        k[0] = f0;
        k[12] = f0;
        let mut s = Self {
            opts,
            t: t0_s,
            y: y0,
            k,
            t_old: t0_s,
            y_old: y0,
            h_abs: 0.0,
            ln_err_old: LN_ERR_OLD_START,
            dense_ready: false,
            has_step: false,
            interp: [S::zeros(); 7],
            stats: IntegratorStats {
                n_fev: 1,
                ..Default::default()
            },
        };
        s.h_abs = match opts.first_step_s {
            Some(h) if h > 0.0 => h.min(opts.max_step_s),
            _ => s.initial_step(f, &f0),
        };
        Ok(s)
    }

    fn rms(&self, v: &S, y0: &S, y1: &S) -> f64 {
        (S::scaled_sq_sum(v, y0, y1, self.opts.atol, self.opts.rtol) / S::DIM as f64).sqrt()
    }

    /// Hairer's starting-step heuristic (Solving ODEs I, II.4).
    fn initial_step<F: FnMut(f64, &S) -> S>(&mut self, f: &mut F, f0: &S) -> f64 {
        let y0 = self.y;
        let d0 = self.rms(&y0, &y0, &y0);
        let d1 = self.rms(f0, &y0, &y0);
        let h0 = if d0 < 1e-5 || d1 < 1e-5 {
            1e-6
        } else {
            0.01 * d0 / d1
        };
        let mut y1 = y0;
        y1.add_scaled(h0, f0);
        let f1 = f(self.t + h0, &y1);
        self.stats.n_fev += 1;
        let mut df = f1;
        df.add_scaled(-1.0, f0);
        let d2 = self.rms(&df, &y0, &y0) / h0;
        let h1 = if d1 <= 1e-15 && d2 <= 1e-15 {
            (h0 * 1e-3).max(1e-6)
        } else {
            (0.01 / d1.max(d2)).powf(1.0 / 8.0)
        };
        let h = (100.0 * h0).min(h1).min(self.opts.max_step_s);
        if h.is_finite() && h > 0.0 { h } else { 1e-6 }
    }

    /// Current time, s.
    #[inline]
    pub fn t(&self) -> f64 {
        self.t
    }
    /// Current state.
    #[inline]
    pub fn y(&self) -> &S {
        &self.y
    }
    /// Field at the current state.
    #[inline]
    pub fn f(&self) -> &S {
        &self.k[12]
    }
    /// Start time of the last accepted step, s.
    #[inline]
    pub fn t_old(&self) -> f64 {
        self.t_old
    }
    /// State at the start of the last accepted step.
    #[inline]
    pub fn y_old(&self) -> &S {
        &self.y_old
    }
    /// Step size the controller proposes next, s.
    #[inline]
    pub fn proposed_step_s(&self) -> f64 {
        self.h_abs
    }
    /// Work counters.
    #[inline]
    pub fn stats(&self) -> IntegratorStats {
        self.stats
    }

    /// Takes one accepted step forward, never past `t_bound_s`.
    pub fn step<F: FnMut(f64, &S) -> S>(
        &mut self,
        f: &mut F,
        t_bound_s: f64,
    ) -> Result<(), StepError> {
        let t = self.t;
        let min_step = 10.0 * (next_up(t) - t).abs();
        let mut h_abs = self.h_abs.min(self.opts.max_step_s).max(min_step);
        let mut rejected = false;
        loop {
            if h_abs < min_step {
                return Err(StepError::StepSizeCollapse { t_s: t, h_s: h_abs });
            }
            let mut t_new = t + h_abs;
            if t_new >= t_bound_s {
                t_new = t_bound_s;
            }
            let h = t_new - t;
            if h <= 0.0 {
                return Err(StepError::StepSizeCollapse { t_s: t, h_s: h });
            }
            // The stages, unrolled (each combination's row of the tableau is a constant, so
            // its zero entries and loop cost nothing): k[0] is the last step's FSAL stage.
            let mut k = [S::zeros(); 13];
            k[0] = self.k[12];
            let y = self.y;
            k[1] = f(t + C[1] * h, &combo::<S, 1>(&y, h, &k));
            k[2] = f(t + C[2] * h, &combo::<S, 2>(&y, h, &k));
            k[3] = f(t + C[3] * h, &combo::<S, 3>(&y, h, &k));
            k[4] = f(t + C[4] * h, &combo::<S, 4>(&y, h, &k));
            k[5] = f(t + C[5] * h, &combo::<S, 5>(&y, h, &k));
            k[6] = f(t + C[6] * h, &combo::<S, 6>(&y, h, &k));
            k[7] = f(t + C[7] * h, &combo::<S, 7>(&y, h, &k));
            k[8] = f(t + C[8] * h, &combo::<S, 8>(&y, h, &k));
            k[9] = f(t + C[9] * h, &combo::<S, 9>(&y, h, &k));
            k[10] = f(t + C[10] * h, &combo::<S, 10>(&y, h, &k));
            k[11] = f(t + C[11] * h, &combo::<S, 11>(&y, h, &k));
            let y_new = combo::<S, 12>(&y, h, &k);
            k[12] = f(t_new, &y_new);
            self.stats.n_fev += N_STAGES as u64;

            let err5 = weighted::<S>(&E5, &k);
            let err3 = weighted::<S>(&E3, &k);
            let (atol, rtol) = (self.opts.atol, self.opts.rtol);
            let e5 = S::scaled_sq_sum(&err5, &self.y, &y_new, atol, rtol);
            let e3 = S::scaled_sq_sum(&err3, &self.y, &y_new, atol, rtol);
            let err = if e5 == 0.0 && e3 == 0.0 {
                0.0
            } else {
                h * e5 / ((e5 + 0.01 * e3) * S::DIM as f64).sqrt()
            };

            if err < 1.0 {
                if !k[12].is_finite() || !y_new.is_finite() {
                    return Err(StepError::NonFinite { t_s: t_new });
                }
                // PI control (Hairer, DOP853): the step grows less after a step whose error
                // was small only because the one before had a large one.
                // err^(−1/8 + 0.2β) · err_old^β as one exponential of logarithms (one `ln`
                // and one `exp` per step instead of two `pow`s; the logarithm is kept).
                let ln_err = if err > 0.0 {
                    err.ln()
                } else {
                    f64::NEG_INFINITY
                };
                let mut factor = if err == 0.0 {
                    MAX_FACTOR
                } else {
                    MAX_FACTOR.min(
                        SAFETY
                            * ((ERROR_EXPONENT + 0.2 * PI_BETA) * ln_err
                                + PI_BETA * self.ln_err_old)
                                .exp(),
                    )
                };
                self.ln_err_old = ln_err.max(LN_ERR_OLD_START);
                if rejected {
                    factor = factor.min(1.0);
                }
                self.h_abs = h * factor;
                self.t_old = t;
                self.y_old = self.y;
                self.t = t_new;
                self.y = y_new;
                self.k[..13].copy_from_slice(&k);
                self.dense_ready = false;
                self.has_step = true;
                self.stats.n_accepted += 1;
                return Ok(());
            }
            // Rejected (also when err is NaN: shrink as hard as allowed).
            let factor = if err.is_finite() {
                MIN_FACTOR.max(SAFETY * err.powf(ERROR_EXPONENT))
            } else {
                MIN_FACTOR
            };
            h_abs = h * factor;
            rejected = true;
            self.stats.n_rejected += 1;
        }
    }

    /// Steps until the solution reaches `t_s`, never past `t_bound_s` (the last step ends
    /// there exactly). A target that rounding put a few ulps past the bound — the last of
    /// `te·k/(n−1)`, an end node's `(θ − θ0)/span` — is reached at the bound instead of asking
    /// for a step of zero length there (refused as a collapsed step size).
    pub fn step_until<F: FnMut(f64, &S) -> S>(
        &mut self,
        f: &mut F,
        t_s: f64,
        t_bound_s: f64,
    ) -> Result<(), StepError> {
        let target = t_s.min(t_bound_s);
        while self.t < target {
            self.step(f, t_bound_s)?;
        }
        Ok(())
    }

    /// Prepares the interpolant of the last accepted step (three extra field evaluations,
    /// once per step).
    fn prepare_dense<F: FnMut(f64, &S) -> S>(&mut self, f: &mut F) {
        if self.dense_ready {
            return;
        }
        let h = self.t - self.t_old;
        for s in 13..N_EXT {
            let mut ys = self.y_old;
            for (a, kj) in A[s].iter().zip(&self.k).take(s) {
                if *a != 0.0 {
                    ys.add_scaled(h * a, kj);
                }
            }
            self.k[s] = f(self.t_old + C[s] * h, &ys);
        }
        self.stats.n_fev += 3;
        let mut dy = self.y;
        dy.add_scaled(-1.0, &self.y_old);
        let f_old = self.k[0];
        let f_new = self.k[12];
        // r1 = h f_old − Δy
        let mut r1 = S::zeros();
        r1.add_scaled(h, &f_old);
        r1.add_scaled(-1.0, &dy);
        // r2 = 2Δy − h (f_new + f_old)
        let mut r2 = S::zeros();
        r2.add_scaled(2.0, &dy);
        r2.add_scaled(-h, &f_new);
        r2.add_scaled(-h, &f_old);
        self.interp[0] = dy;
        self.interp[1] = r1;
        self.interp[2] = r2;
        for (i, drow) in D.iter().enumerate() {
            let mut r = S::zeros();
            for (j, kj) in self.k.iter().enumerate() {
                if drow[j] != 0.0 {
                    r.add_scaled(h * drow[j], kj);
                }
            }
            self.interp[3 + i] = r;
        }
        self.dense_ready = true;
    }

    /// The 7th-order interpolant of the last accepted step at `t_s` ∈ [t_old, t].
    ///
    /// Before any step has been taken it returns the initial state.
    pub fn dense<F: FnMut(f64, &S) -> S>(&mut self, f: &mut F, t_s: f64) -> S {
        if !self.has_step {
            return self.y;
        }
        self.prepare_dense(f);
        let h = self.t - self.t_old;
        let x = (t_s - self.t_old) / h;
        let mut y = S::zeros();
        for (i, c) in self.interp.iter().rev().enumerate() {
            y.add_scaled(1.0, c);
            let w = if i % 2 == 0 { x } else { 1.0 - x };
            let mut scaled = S::zeros();
            scaled.add_scaled(w, &y);
            y = scaled;
        }
        y.add_scaled(1.0, &self.y_old);
        y
    }

    /// Restarts from a new state at the same or a later time (after a reset map): the first
    /// step is chosen again by the starting heuristic (the state and its field jumped), the
    /// PI controller's memory is cleared and the interpolant of the old step is dropped.
    pub fn restart<F: FnMut(f64, &S) -> S>(
        &mut self,
        f: &mut F,
        t_s: f64,
        y: S,
    ) -> Result<(), StepError> {
        let f0 = f(t_s, &y);
        self.stats.n_fev += 1;
        if !f0.is_finite() || !y.is_finite() {
            return Err(StepError::NonFinite { t_s });
        }
        self.t = t_s;
        self.y = y;
        self.t_old = t_s;
        self.y_old = y;
        self.k[0] = f0;
        self.k[12] = f0;
        self.dense_ready = false;
        self.has_step = false;
        let h_guess = self.initial_step(f, &f0);
        self.h_abs = h_guess;
        self.ln_err_old = LN_ERR_OLD_START;
        Ok(())
    }
}

/// The next representable f64 above `x` (for x finite).
#[inline]
fn next_up(x: f64) -> f64 {
    if x.is_nan() || x == f64::INFINITY {
        return x;
    }
    if x == 0.0 {
        return f64::from_bits(1);
    }
    let bits = x.to_bits();
    if x > 0.0 {
        f64::from_bits(bits + 1)
    } else {
        f64::from_bits(bits - 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector2;

    #[test]
    fn the_controllers_starting_logarithm_is_ln_1e_minus_4() {
        assert_eq!(LN_ERR_OLD_START, 1e-4f64.ln());
    }

    #[test]
    fn harmonic_oscillator_is_accurate() {
        let mut f = |_t: f64, y: &Vector2<f64>| Vector2::new(y[1], -y[0]);
        let opts = IntegratorOptions {
            rtol: 1e-12,
            atol: 1e-12,
            ..Default::default()
        };
        let mut ig = Dop853::new(&mut f, 0.0, Vector2::new(1.0, 0.0), opts).unwrap();
        let t_end = 10.0;
        while ig.t() < t_end {
            ig.step(&mut f, t_end).unwrap();
            // Dense output in the middle of every step matches the exact solution.
            let tm = 0.5 * (ig.t_old() + ig.t());
            let ym = ig.dense(&mut f, tm);
            assert!((ym[0] - tm.cos()).abs() < 1e-10, "dense error at {tm}");
        }
        assert_eq!(ig.t(), t_end);
        assert!((ig.y()[0] - t_end.cos()).abs() < 1e-11);
        assert!((ig.y()[1] + t_end.sin()).abs() < 1e-11);
    }

    #[test]
    fn dense_output_is_seventh_order() {
        // Fixed single step of size h on y' = y: interpolation error ~ h^8.
        let mut f = |_t: f64, y: &nalgebra::Vector1<f64>| *y;
        let mut errs = Vec::new();
        for h in [0.4, 0.2] {
            let opts = IntegratorOptions {
                rtol: 1.0,
                atol: 1.0,
                first_step_s: Some(h),
                ..Default::default()
            };
            let mut ig = Dop853::new(&mut f, 0.0, nalgebra::Vector1::new(1.0), opts).unwrap();
            ig.step(&mut f, h).unwrap();
            let y = ig.dense(&mut f, 0.37 * h);
            errs.push((y[0] - (0.37 * h).exp()).abs());
        }
        let order = (errs[0] / errs[1]).log2();
        assert!(order > 7.0, "observed local order {order}, errors {errs:?}");
    }
}
