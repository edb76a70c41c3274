//! A linkage's return map in plain numbers: strike after strike onto the post-strike section
//! (the other strikes, such as the rimless wheel's backward spoke, are passed through) — of
//! the passive gait ([`PassiveReturns`]) or of the planned cycle under its transverse LQR
//! ([`PlannedReturns`]). What a walk of returns and a basin take from any caller
//! (`System::returns`); a start is classified by the linkage's own rule
//! ([`super::basin::classify_state`]: converged, at rest, fell, periodic), so a basin of these
//! returns is the one `basin --scenario` draws on the same slice.

use nalgebra::SVector;

use super::basin::classify_state;
use super::gait::{LinkageGait, PostStrike};
use super::hybrid::{FALL, FOOT_STRIKE, LinkageSystem};
use super::scenario::LinkageScenario;
use crate::dynamics::{ClosedLoop, HybridSim, HybridSystem, SimOptions};
use crate::methods::basin::{Fate, FateWords};
use crate::methods::poincare::{ReturnOptions, Section};
use crate::seam::Returns;

/// A start is converged within this distance of z* (section coordinates), as every basin.
const CONVERGED: f64 = 1e-6;

/// The names of a linkage's post-strike coordinates: the angles but the one the section
/// solves for, then every rate.
fn coord_names<const N: usize>(section: &PostStrike<N>) -> Vec<String> {
    let angles = (0..N)
        .filter(|&k| k != section.solved())
        .map(|k| format!("q{k} (rad)"));
    let rates = (0..N).map(|k| format!("dq{k} (rad/s)"));
    angles.chain(rates).collect()
}

/// The default slice: the last two coordinates (the last two links' rates after the strike,
/// ±0.5 rad/s), as `basin --scenario` draws.
fn default_slice(m: usize) -> ([usize; 2], [f64; 2]) {
    ([m.saturating_sub(2), m.saturating_sub(1)], [0.5, 0.5])
}

/// How one return is simulated: to `tol` (the live walker's by default); five cycle periods
/// without a strike is a failure.
fn options(period_s: f64, tol: f64) -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(tol),
        max_time_s: 5.0 * period_s,
    }
}

/// The state of the section point `z` (`None`: not one of `M` coordinates).
fn lift_point<const N: usize, const S: usize, const M: usize>(
    section: &PostStrike<N>,
    z: &[f64],
) -> Option<SVector<f64, S>>
where
    PostStrike<N>: Section<S, M>,
{
    (z.len() == M).then(|| section.lift(&SVector::<f64, M>::from_column_slice(z)))
}

/// The next gait strike's point on `section` from its point `z` (up to ten other strikes
/// passed on the way); `None` on a fall, no strike in time, or a failed integration.
fn next_strike<H, const N: usize, const S: usize, const M: usize>(
    sys: &H,
    section: &PostStrike<N>,
    z: &[f64],
    opts: &ReturnOptions,
) -> Option<Vec<f64>>
where
    H: HybridSystem<S> + ?Sized,
    PostStrike<N>: Section<S, M>,
{
    let x0 = lift_point::<N, S, M>(section, z)?;
    let mut sim = HybridSim::new(sys, 0.0, x0, opts.sim).ok()?;
    let mut t_last = 0.0;
    for _ in 0..10 {
        let ev = sim.advance(t_last + opts.max_time_s).ok()??;
        match ev.guard {
            FALL => return None,
            FOOT_STRIKE => {
                let z = section.coords(&ev.post);
                return z
                    .iter()
                    .all(|v| v.is_finite())
                    .then(|| z.as_slice().to_vec());
            }
            _ => t_last = ev.t_s,
        }
    }
    None
}

/// One return from `z` traced as [`next_strike`] walks it.
fn trace_strike<H, const N: usize, const S: usize, const M: usize>(
    sys: &H,
    section: &PostStrike<N>,
    z: &[f64],
    opts: &ReturnOptions,
    dt: Option<f64>,
) -> Option<crate::seam::cycle::Trace>
where
    H: HybridSystem<S> + ?Sized,
    PostStrike<N>: Section<S, M>,
{
    let x0 = lift_point::<N, S, M>(section, z)?;
    let rule = |_: usize, guard: usize| match guard {
        FOOT_STRIKE => Some(true),
        FALL => Some(false),
        _ => None,
    };
    let traced = crate::methods::poincare::trace(sys, x0, opts.sim, opts.max_time_s, 10, dt, rule);
    let next = traced
        .end
        .map(|x| section.coords(&x))
        .filter(|z| z.iter().all(|v| v.is_finite()))
        .map(|z| z.as_slice().to_vec());
    Some(crate::seam::cycle::Trace::of(traced, sys.guards(), next))
}

/// The passive gait's return map of a linkage with `N` links (state `S`, section `M`).
pub struct PassiveReturns<const N: usize, const S: usize, const M: usize> {
    sys: LinkageSystem<N>,
    section: PostStrike<N>,
    z_star: SVector<f64, M>,
    period_s: f64,
    rho: f64,
    tol: f64,
}

impl<const N: usize, const S: usize, const M: usize> PassiveReturns<N, S, M>
where
    LinkageSystem<N>: LinkageGait<N, S, M>,
    PostStrike<N>: Section<S, M>,
{
    /// The scenario's gait (from its guess, both routes of its multipliers agreeing).
    pub fn new(source: &str, sc: &LinkageScenario) -> Result<Self, String> {
        let (g, sys, section) =
            super::cycle::gait_of::<N, S, M>(source, sc).map_err(|e| format!("{e:#}"))?;
        Ok(Self {
            z_star: section.coords(&g.fixed_point),
            rho: g.multipliers.first().map_or(f64::NAN, |c| c.norm()),
            period_s: g.period_s,
            tol: super::LIVE_TOL,
            sys,
            section,
        })
    }
}

impl<const N: usize, const S: usize, const M: usize> Returns for PassiveReturns<N, S, M>
where
    LinkageSystem<N>: HybridSystem<S> + Sync,
    PostStrike<N>: Section<S, M> + Sync,
{
    fn coords(&self) -> Vec<String> {
        coord_names(&self.section)
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        default_slice(M)
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        next_strike::<_, N, S, M>(
            &self.sys,
            &self.section,
            z,
            &options(self.period_s, self.tol),
        )
    }
    fn state_names(&self) -> Vec<String> {
        super::cycle::state_names(N)
    }
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        let opts = options(self.period_s, self.tol);
        trace_strike::<_, N, S, M>(&self.sys, &self.section, z, &opts, dt)
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn words(&self) -> FateWords {
        super::basin::FATE_WORDS
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (self.period_s, self.rho)
    }
    fn what(&self) -> &'static str {
        "gait"
    }
    fn classify(&self, z0: &[f64], max_returns: usize) -> Option<Fate> {
        classify_on(
            &self.sys,
            &self.section,
            &self.z_star,
            z0,
            max_returns,
            &options(self.period_s, self.tol),
        )
    }
}

/// The linkage's own classification of the start `z0` (at rest, periodic, …).
fn classify_on<H, const N: usize, const S: usize, const M: usize>(
    sys: &H,
    section: &PostStrike<N>,
    z_star: &SVector<f64, M>,
    z0: &[f64],
    max_returns: usize,
    opts: &ReturnOptions,
) -> Option<Fate>
where
    H: HybridSystem<S> + ?Sized,
    PostStrike<N>: Section<S, M>,
{
    (z0.len() == M).then(|| {
        let x0 = section.lift(&SVector::<f64, M>::from_column_slice(z0));
        classify_state(sys, section, z_star, &x0, max_returns, CONVERGED, opts)
    })
}

/// The planned cycle of a linkage with `[linkage.plan]` (the torso biped) under its
/// transverse LQR: the nonlinear closed loop's return map.
pub struct PlannedReturns {
    design: super::stabilize::Design,
    section: PostStrike<{ super::vhc::LINKS }>,
    z_star: SVector<f64, { 2 * super::vhc::LINKS - 1 }>,
    rho: f64,
    tol: f64,
}

impl PlannedReturns {
    /// Plans the scenario's cycle and designs its LQR.
    pub fn new(source: &str, sc: &LinkageScenario) -> Result<Self, String> {
        let design = super::planned_cli::planned(source, sc)
            .map(|(d, _, _)| d)
            .map_err(|e| format!("{e:#}"))?;
        let (section, z_star) = super::stabilize::section(design.transverse.system(), &design.gait)
            .map_err(|e| format!("{source}: {e}"))?;
        let rho = design.riccati.closed_loop_radius();
        Ok(Self {
            design,
            section,
            z_star,
            rho,
            tol: super::LIVE_TOL,
        })
    }
}

impl Returns for PlannedReturns {
    fn coords(&self) -> Vec<String> {
        coord_names(&self.section)
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        default_slice(self.z_star.len())
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let fb = super::stabilize::Stabilizer::lqr(&self.design);
        let cl = ClosedLoop {
            plant: self.design.transverse.system(),
            feedback: &fb,
        };
        next_strike::<_, 3, 6, 5>(
            &cl,
            &self.section,
            z,
            &options(self.design.gait.period_s, self.tol),
        )
    }
    fn state_names(&self) -> Vec<String> {
        super::cycle::state_names(super::vhc::LINKS)
    }
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        let fb = super::stabilize::Stabilizer::lqr(&self.design);
        let cl = ClosedLoop {
            plant: self.design.transverse.system(),
            feedback: &fb,
        };
        let opts = options(self.design.gait.period_s, self.tol);
        trace_strike::<_, 3, 6, 5>(&cl, &self.section, z, &opts, dt)
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn words(&self) -> FateWords {
        super::basin::FATE_WORDS
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (self.design.gait.period_s, self.rho)
    }
    fn what(&self) -> &'static str {
        "planned cycle under lqr"
    }
    fn classify(&self, z0: &[f64], max_returns: usize) -> Option<Fate> {
        let fb = super::stabilize::Stabilizer::lqr(&self.design);
        let cl = ClosedLoop {
            plant: self.design.transverse.system(),
            feedback: &fb,
        };
        classify_on(
            &cl,
            &self.section,
            &self.z_star,
            z0,
            max_returns,
            &options(self.design.gait.period_s, self.tol),
        )
    }
}

/// The return map of a linkage scenario: the planned cycle's where the file plans one, else
/// the passive gait's (1 to 3 links).
pub fn returns(source: &str, sc: &LinkageScenario) -> Result<Box<dyn Returns>, String> {
    if sc.plan.is_some() {
        return PlannedReturns::new(source, sc).map(|r| Box::new(r) as _);
    }
    match sc.linkage.links.len() {
        1 => PassiveReturns::<1, 2, 1>::new(source, sc).map(|r| Box::new(r) as _),
        2 => PassiveReturns::<2, 4, 3>::new(source, sc).map(|r| Box::new(r) as _),
        3 => PassiveReturns::<3, 6, 5>::new(source, sc).map(|r| Box::new(r) as _),
        n => Err(format!(
            "{source}: linkages of 1 to 3 links only for now; it has {n}"
        )),
    }
}
