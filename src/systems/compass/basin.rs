//! Basins of attraction of the gait on a 2-D slice of Γ+ through x*(0+): starting points
//! z* + (0, δq̇1, δq̇2) (section coordinates (q1, q̇1, q̇2)) are walked and classified as
//! converging to the gait (and in how many steps), settling on another periodic attractor,
//! falling (and after how many steps), or undecided — the generic
//! [`crate::methods::basin`] on the section [`GammaPlus`].

use serde::Serialize;

use crate::dynamics::SimOptions;
use crate::methods::basin::{Slice, SliceJob};
use crate::methods::poincare::ReturnOptions;
use crate::methods::taylor_tail::TaylorTail;
use crate::systems::compass::gait::{
    GaitError, GaitOptions, GammaPlus, SectionPoint, find_gait_cold, section_coords,
};
use crate::systems::compass::model::{CompassBiped, CompassParams};

pub use crate::methods::basin::Fate;

/// How the compass's basin pictures speak of fates.
pub const FATE_WORDS: crate::methods::basin::FateWords = crate::methods::basin::FateWords {
    caught: "converged",
    count: "steps",
    fell: "fell",
    unit: "step",
    other: "other periodic attractor",
};

/// How a basin's steps are simulated: at [`super::gait::WALK_TOL`], a step longer than 3 s is a
/// failure.
fn step_options() -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(super::gait::WALK_TOL),
        max_time_s: 3.0,
    }
}

/// The early exit's ball around the gait (modal coordinates of the return map's Jacobian).
const TAIL_RADIUS: f64 = 5e-2;
/// How far the gait's Jacobian (variational equations at the gait's tolerance) may be off,
/// relative.
const TAIL_SLOPE_ERROR: f64 = 1e-7;
/// The least error of one step assumed (section coordinates); the set-up measures it (each of
/// its steps again at a thousandth of the tolerance) and takes four times the worst it sees
/// where that is more. Over 200 starts 1e-5..0.1 away from the gait at [`super::gait::WALK_TOL`]
/// the worst was 2.9e-10.
const TAIL_NOISE: f64 = 2e-10;

/// Options of a basin computation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BasinOptions {
    /// Cells per side.
    pub grid: usize,
    /// Half-range of δq̇1, rad/s.
    pub range_dq1: f64,
    /// Half-range of δq̇2, rad/s.
    pub range_dq2: f64,
    /// Steps per point.
    pub max_steps: usize,
    /// Convergence radius in section coordinates.
    pub tol: f64,
    /// Stop walking a start once the gait's second-order model decides its step count
    /// ([`TaylorTail`]: the same fates, fewer steps walked). Default true.
    pub early_exit: bool,
}

impl Default for BasinOptions {
    fn default() -> Self {
        Self {
            grid: 256,
            range_dq1: 0.4,
            range_dq2: 1.5,
            max_steps: 50,
            tol: 1e-6,
            early_exit: true,
        }
    }
}

/// The classified grid.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Basin {
    /// Slope, rad.
    pub slope_rad: f64,
    /// The gait's point z* on Γ+.
    pub fixed_point: [f64; 3],
    /// δq̇1 of the columns, rad/s.
    pub dq1: Vec<f64>,
    /// δq̇2 of the rows, rad/s.
    pub dq2: Vec<f64>,
    /// `fates[row][col]`.
    pub fates: Vec<Vec<Fate>>,
}

impl Basin {
    /// (converged, periodic, fell, undecided) counts.
    pub fn counts(&self) -> [usize; 4] {
        crate::methods::basin::count_fates(self.fates.iter().flatten())
    }
}

/// Walks one starting point.
pub fn classify(
    model: &CompassBiped,
    z_star: &SectionPoint,
    z0: &SectionPoint,
    opts: &BasinOptions,
) -> Fate {
    let section = GammaPlus {
        slope_rad: model.slope_rad(),
    };
    crate::methods::basin::classify(
        model,
        &section,
        z_star,
        z0,
        opts.max_steps,
        opts.tol,
        &step_options(),
        None,
    )
}

/// A basin's setup: the gait's point on Γ+, the walker and the slice — computed once, then the
/// rows are classified (all of them, or a shard's) and put together.
pub struct BasinSetup {
    model: CompassBiped,
    z_star: SectionPoint,
    section: GammaPlus,
    slice: Slice,
    opts: BasinOptions,
    step: ReturnOptions,
    tail: Option<TaylorTail<3>>,
    /// Why the early exit is off, when it was asked for and its set-up failed.
    tail_refused: Option<String>,
    /// The gait's physical checks.
    validity: crate::methods::contact::Validity,
}

impl BasinSetup {
    /// The physical checks of the gait at the basin's centre.
    pub fn validity(&self) -> &crate::methods::contact::Validity {
        &self.validity
    }

    /// The gait at `params.slope_rad` (cold start) and the slice of `opts`.
    pub fn new(params: &CompassParams, opts: &BasinOptions) -> Result<Self, GaitError> {
        let gait = find_gait_cold(params, &GaitOptions::default())?;
        let model = CompassBiped::new(*params)?;
        let z_star = section_coords(&gait.fixed_point);
        let section = GammaPlus {
            slope_rad: params.slope_rad,
        };
        let step = step_options();
        // Where the gait is unstable or the set-up fails, every start is walked to its end
        // (and `early_exit_note` says why).
        let (tail, tail_refused) = if opts.early_exit {
            match TaylorTail::measure(
                &model,
                &section,
                &z_star,
                &gait.jacobian,
                TAIL_SLOPE_ERROR,
                TAIL_RADIUS,
                TAIL_NOISE,
                &step,
            ) {
                Ok(t) => (Some(t), None),
                Err(e) => (None, Some(e.to_string())),
            }
        } else {
            (None, None)
        };
        let validity = super::validity::check(&model, &gait.fixed_point, gait.period_s, None);
        Ok(Self {
            validity,
            model,
            z_star,
            section,
            // Offsets of q̇1 (coordinate 1) across, of q̇2 (coordinate 2) down.
            slice: Slice {
                axes: [1, 2],
                half_range: [opts.range_dq1, opts.range_dq2],
                grid: opts.grid,
            },
            opts: *opts,
            step,
            tail,
            tail_refused,
        })
    }

    /// One line on the early exit: on, off as asked, or off because its set-up failed (why).
    pub fn early_exit_note(&self) -> String {
        match (&self.tail, &self.tail_refused) {
            (Some(_), _) => format!(
                "early exit on: within {TAIL_RADIUS} of z* (modal coordinates) a start's first return within the tolerance is predicted by the gait's second-order return model and its error bound"
            ),
            (None, Some(why)) => format!(
                "early exit OFF: its set-up failed ({why}); every start is walked to its end"
            ),
            (None, None) => {
                "early exit off (--no-early-exit): every start is walked to its end".into()
            }
        }
    }

    /// The early exit in use, if any.
    pub fn tail(&self) -> Option<&TaylorTail<3>> {
        self.tail.as_ref()
    }

    /// Rows of the grid (`opts.grid` of them).
    pub fn row_count(&self) -> usize {
        self.opts.grid.max(1)
    }

    /// The fates of the given rows (`progress` once per row).
    pub fn rows(&self, rows: &[usize], progress: &(dyn Fn() + Sync)) -> Vec<Vec<Fate>> {
        SliceJob {
            sys: &self.model,
            section: &self.section,
            z_star: &self.z_star,
            slice: &self.slice,
            max_returns: self.opts.max_steps,
            tol: self.opts.tol,
            opts: &self.step,
            tail: self.tail.as_ref(),
        }
        .rows(rows, progress)
    }

    /// The basin of all rows' fates (`fates[row]`, every row).
    pub fn finish(&self, fates: Vec<Vec<Fate>>) -> Basin {
        Basin {
            slope_rad: self.model.slope_rad(),
            fixed_point: [self.z_star[0], self.z_star[1], self.z_star[2]],
            dq1: self.slice.offsets(0),
            dq2: self.slice.offsets(1),
            fates,
        }
    }
}

/// Classifies the grid at `params.slope_rad`.
pub fn basin(params: &CompassParams, opts: &BasinOptions) -> Result<Basin, GaitError> {
    let setup = BasinSetup::new(params, opts)?;
    let all: Vec<usize> = (0..setup.row_count()).collect();
    Ok(setup.finish(setup.rows(&all, &|| {})))
}

/// The compass's return map on Γ+ in plain numbers, z = (q1, q̇1, q̇2) just after the heel
/// strike: the passive step, or the closed loop's under the hip-torque LQR — what a basin and
/// a walk of returns take (`System::returns`).
pub struct CompassReturns {
    model: CompassBiped,
    controller: Option<super::lqr::CompassLqr>,
    z_star: SectionPoint,
    period_s: f64,
    radius: f64,
    tol: f64,
}

impl CompassReturns {
    /// The gait at `params.slope_rad` (cold start), with `controller` designed on it if
    /// given (LQR weights).
    pub fn new(
        params: &CompassParams,
        controller: Option<super::lqr::LqrWeights>,
    ) -> Result<Self, String> {
        let gait = find_gait_cold(params, &GaitOptions::default()).map_err(|e| e.to_string())?;
        let model = CompassBiped::new(*params).map_err(|e| e.to_string())?;
        let controller = controller
            .map(|w| super::lqr::design_on(&gait, w))
            .transpose()
            .map_err(|e| e.to_string())?;
        Ok(Self::of(model, &gait, controller))
    }

    /// The return map of `model` through its `gait`, under `controller` (designed on that
    /// gait) if given.
    pub fn of(
        model: CompassBiped,
        gait: &super::gait::Gait,
        controller: Option<super::lqr::CompassLqr>,
    ) -> Self {
        let radius = controller
            .as_ref()
            .map_or(gait.spectral_radius(), |d| d.riccati.closed_loop_radius());
        Self {
            model,
            controller,
            z_star: section_coords(&gait.fixed_point),
            period_s: gait.period_s,
            radius,
            tol: super::gait::WALK_TOL,
        }
    }
}

/// The walker's state (q1, q̇1, q2, q̇2), named as its cycle's start.
pub const STATE_NAMES: [&str; 4] = ["q1_rad", "dq1_rad_s", "q2_rad", "dq2_rad_s"];

impl crate::seam::Returns for CompassReturns {
    fn coords(&self) -> Vec<String> {
        crate::systems::compass::gait::SECTION_NAMES
            .map(String::from)
            .to_vec()
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        let o = BasinOptions::default();
        ([1, 2], [o.range_dq1, o.range_dq2])
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let section = GammaPlus {
            slope_rad: self.model.slope_rad(),
        };
        let z = SectionPoint::from_column_slice(z);
        let opts = ReturnOptions {
            sim: SimOptions::with_tol(self.tol),
            ..step_options()
        };
        let r = match &self.controller {
            Some(d) => {
                let fb = super::lqr::TransverseFeedback::new(d, true);
                let cl = crate::dynamics::control::ClosedLoop {
                    plant: &self.model,
                    feedback: &fb,
                };
                crate::methods::poincare::return_map(&cl, &section, &z, &opts)
            }
            None => crate::methods::poincare::return_map(&self.model, &section, &z, &opts),
        };
        r.ok().map(|r| r.z.as_slice().to_vec())
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn state_names(&self) -> Vec<String> {
        STATE_NAMES.map(String::from).to_vec()
    }
    /// The step traced as [`crate::seam::Returns::step`] walks it (the first event ends it).
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        use crate::dynamics::HybridSystem;
        use crate::methods::poincare::{Section, trace};
        let section = GammaPlus {
            slope_rad: self.model.slope_rad(),
        };
        let x0 = section.lift(&SectionPoint::from_column_slice(z));
        let o = step_options();
        let sim = SimOptions::with_tol(self.tol);
        let ends = |_: usize, _: usize| Some(true);
        let traced = match &self.controller {
            Some(d) => {
                let fb = super::lqr::TransverseFeedback::new(d, true);
                let cl = crate::dynamics::control::ClosedLoop {
                    plant: &self.model,
                    feedback: &fb,
                };
                trace(&cl, x0, sim, o.max_time_s, 1, dt, ends)
            }
            None => trace(&self.model, x0, sim, o.max_time_s, 1, dt, ends),
        };
        let next = traced.end.map(|x| section.coords(&x).as_slice().to_vec());
        Some(crate::seam::cycle::Trace::of(
            traced,
            self.model.guards(),
            next,
        ))
    }
    fn words(&self) -> crate::methods::basin::FateWords {
        FATE_WORDS
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (self.period_s, self.radius)
    }
    fn what(&self) -> &'static str {
        "gait"
    }
}
