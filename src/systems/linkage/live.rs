//! A walking linkage advanced in real time: the robot of a `[linkage]` scenario (a built-in or
//! a user's file) started on its period-1 gait plus a perturbation, walking strike after
//! strike, with the distance to the gait on the post-strike section after each one.
//!
//! [`start`] runs a [`Walker`] of the scenario's number of links (1 to [`MAX_LINKS`]; the
//! state's size is a type parameter, so the integrator and the field stay allocation-free);
//! another linkage scenario of the menu is another walker, started by the shell from the
//! saved configuration.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::SVector;

use super::config::{LinkageConfig, PLANNED, descriptor};
use super::cycle_view::{Routes, cycle_view, pairs};
use super::frame::{
    ControlView, LinkageFrame, LinkageGaitView, LinkageSample, MAX_LINKS, MotorDraw,
};
use super::gait::{LinkageGait, PostStrike, padded, scenario_gait, scenario_system};
use super::hybrid::{FALL, FOOT_STRIKE, LinkageSystem};
use super::model::chain_position;
use super::planned::{LiveLoop, Plannable};
use super::pose::Chains;
use super::scenario::LinkageScenario;
use crate::dynamics::{HybridSystem, SimError, SimOptions};
use crate::live::{
    BasinWork, Driver, Failure, Held, Job, Live, Motion, Parts, Plant, Player, Ran, Segment,
    Unstarted, push_bounded,
};
use crate::methods::poincare::{ReturnOptions, Section};
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Scenario, Status, SystemFrame};

/// History kept, samples.
const HISTORY_LEN: usize = 3000;
/// Strike distances kept.
const DISTANCES_LEN: usize = 400;
/// Footprints kept.
const FOOTPRINTS_LEN: usize = 40;
/// Integration tolerance of the live walk (the compass's).
pub const LIVE_TOL: f64 = 1e-10;
/// Integration tolerance of the gait's Newton shooting and its multipliers (the two routes
/// agree to ~1e-7 at this tolerance).
pub const GAIT_TOL: f64 = 1e-12;
/// Longest step before the walk is declared stalled, s.
const MAX_STEP_S: f64 = 20.0;
/// Strikes per start of the app's basin.
pub const APP_BASIN_STRIKES: usize = 30;

/// The walker of `scenario`'s description (its file from `config`, else its built-in), or a
/// stopped placeholder that says why not.
pub fn start(scenario: Scenario, config: &LinkageConfig) -> Box<dyn LiveSystem> {
    let d = match config.description(scenario) {
        Ok(d) => d,
        Err(e) => return failed(scenario, e),
    };
    let made: Result<Box<dyn LiveSystem>, String> = match d.linkage.links.len() {
        1 => Walker::<1, 2, 1>::new(scenario, d, config).map(|w| Box::new(Live::new(w)) as _),
        2 => Walker::<2, 4, 3>::new(scenario, d, config).map(|w| Box::new(Live::new(w)) as _),
        3 => Walker::<3, 6, 5>::new(scenario, d, config).map(|w| Box::new(Live::new(w)) as _),
        n => Err(format!(
            "the app walks linkages of 1 to {MAX_LINKS} links; {} has {n}",
            scenario.name()
        )),
    };
    made.unwrap_or_else(|e| failed(scenario, e))
}

/// The walker of a linkage with N links (state size S = 2N, section coordinates M = 2N − 1).
struct Walker<const N: usize, const S: usize, const M: usize> {
    scenario: Scenario,
    /// The configuration started from: the other scenarios' files, saved with this one's.
    config: LinkageConfig,
    description: Arc<LinkageScenario>,
    sys: Arc<LinkageSystem<N>>,
    section: Option<PostStrike<N>>,
    gait: Option<Arc<LinkageGaitView>>,
    z_star: Option<SVector<f64, M>>,
    /// What the mechanism view draws.
    chains: Chains,
    perturbation: [f64; S],
    /// The walk, strike after strike.
    player: Player<S, LinkageSample, Trail>,
    /// A planned linkage's walker in closed loop with its controller (what is integrated
    /// instead of the passive `sys`).
    control: Option<Arc<dyn LiveLoop<S>>>,
    /// A planned linkage's cycle and controller being designed (on its own thread: the torso
    /// biped's takes ~0.2 s, longer than a tour step's switch may).
    plan_job: Job<Arc<dyn LiveLoop<S>>>,
}

/// A walker's own part of the motion: where its feet are and how far it is from the gait.
#[derive(Clone, Debug, Default)]
struct Trail {
    /// The stance foot (the contact point), world m.
    contact: [f64; 2],
    /// The last footprints, world m.
    footprints: VecDeque<[f64; 2]>,
    /// The distance to the gait on the post-strike section after each gait strike.
    distances: VecDeque<f64>,
    /// Strikes other than the gait's since the last reset (the wheel's backward spoke).
    other_strikes: usize,
    /// The walk came to rest (the strikes piled up: the standing fixed point).
    at_rest: bool,
}

/// A walker's part of the player: the passive linkage or its closed loop.
struct Stride<'a, const N: usize, const S: usize, const M: usize> {
    sys: &'a LinkageSystem<N>,
    control: Option<&'a dyn LiveLoop<S>>,
    section: Option<&'a PostStrike<N>>,
    z_star: Option<&'a SVector<f64, M>>,
}

type StrideMotion<const S: usize> = Motion<S, LinkageSample, Trail>;

impl<const N: usize, const S: usize, const M: usize> Plant<S> for Stride<'_, N, S, M>
where
    LinkageSystem<N>: HybridSystem<S>,
    PostStrike<N>: Section<S, M>,
{
    type Sample = LinkageSample;
    type Trail = Trail;

    fn event_name(&self) -> &'static str {
        "strike"
    }

    fn segment(&self, seg: &mut Segment<'_, S, LinkageSample, Trail>) -> Ran {
        let t_end = seg.t_end_s();
        let sample = |t_s, x: &SVector<f64, S>, after_strike| LinkageSample {
            t_s,
            x: padded(x),
            after_strike,
        };
        match self.control {
            Some(c) => seg.run(c, t_end, sample),
            None => seg.run(self.sys, t_end, sample),
        }
    }

    /// The contact moves to the striking foot; a gait strike's distance to the gait.
    fn jumped(
        &self,
        now: &mut StrideMotion<S>,
        pre: &SVector<f64, S>,
        held: &Held<S, LinkageSample>,
    ) -> Option<Status> {
        let q: [f64; N] = core::array::from_fn(|k| pre[2 * k]);
        let foot = chain_position(self.sys.strike_foot_chain(held.guard), &q);
        let tr = &mut now.trail;
        tr.contact = [tr.contact[0] + foot[0], tr.contact[1] + foot[1]];
        push_bounded(&mut tr.footprints, FOOTPRINTS_LEN, tr.contact);
        if held.guard != FOOT_STRIKE {
            tr.other_strikes += 1;
        } else if let (Some(section), Some(z_star)) = (self.section, self.z_star) {
            let d = (section.coords(&held.post) - z_star).norm();
            push_bounded(&mut tr.distances, DISTANCES_LEN, d);
        }
        None
    }

    fn ends_at(&self, guard: usize) -> bool {
        guard == FALL
    }

    fn failed(&self, now: &mut StrideMotion<S>, why: Failure<'_>) -> Status {
        match why {
            Failure::Guard(_) => Status::error(format!(
                "the linkage fell after strike {} (t = {:.4} s); press R",
                now.events, now.t_s
            )),
            // Strikes ever closer in time: the rocking dies out in finitely many seconds
            // (each impact keeps a fixed share of the energy) — the linkage stands.
            Failure::Sim(SimError::Zeno { .. }) => {
                now.trail.at_rest = true;
                Status::info(format!(
                    "came to rest at t = {:.4} s after {} strikes ({} of them rocking back): the standing fixed point — the strikes came ever closer (each keeps a fixed share of the energy) until they piled up, rates {:.0e} rad/s; press R",
                    now.t_s,
                    now.events,
                    now.trail.other_strikes,
                    (0..N).map(|k| now.x[2 * k + 1].abs()).fold(0.0, f64::max)
                ))
            }
            Failure::Sim(e) => {
                let what = match e {
                    SimError::Terminal { .. } => "fell",
                    _ => "stopped",
                };
                let lost = self
                    .control
                    .map_or_else(String::new, |c| c.lost_words(&now.x));
                Status::error(format!(
                    "the linkage {what} after strike {}: {e}{lost}; press R",
                    now.events
                ))
            }
        }
    }

    fn jump_note(&self, _now: &StrideMotion<S>) -> String {
        "the impact map and the relabelling applied".into()
    }
}

impl<const N: usize, const S: usize, const M: usize> Walker<N, S, M>
where
    LinkageSystem<N>: LinkageGait<N, S, M> + Sync + Plannable<S>,
    PostStrike<N>: Section<S, M> + Sync,
{
    /// The walker of `description` on its gait (found from the file's guess) plus the
    /// perturbation of `config` (used when it has S components). A gait that cannot be found
    /// is said in the status; the walker then waits, stopped.
    fn new(
        scenario: Scenario,
        description: Arc<LinkageScenario>,
        config: &LinkageConfig,
    ) -> Result<Self, String> {
        let sys = Arc::new(scenario_system::<N>(&description)?);
        let chains = Chains::of(sys.model(), &description);
        let mut w = Self {
            scenario,
            config: config.clone(),
            description,
            sys,
            section: None,
            gait: None,
            z_star: None,
            chains,
            perturbation: perturbation_of(&config.perturbation),
            player: Player::new(
                SimOptions::with_tol(LIVE_TOL),
                HISTORY_LEN,
                MAX_STEP_S,
                Trail::default(),
            ),
            control: None,
            plan_job: Job::default(),
        };
        w.find_gait(None);
        w.restart();
        if w.player.running() {
            let s = w.start_status();
            w.player.say(s);
        }
        Ok(w)
    }

    /// Finds the gait at the description's slope from `guess` (the file's guess without one).
    fn find_gait(&mut self, guess: Option<&SVector<f64, S>>) {
        if self.description.plan.is_some() {
            self.find_planned();
            return;
        }
        let opts = ReturnOptions {
            sim: SimOptions::with_tol(GAIT_TOL),
            max_time_s: MAX_STEP_S,
        };
        match scenario_gait::<N, S, M>(&self.description, guess, &opts) {
            Ok((g, sys, section)) => {
                self.z_star = Some(section.coords(&g.fixed_point));
                self.gait = Some(Arc::new(cycle_view(
                    &sys,
                    &sys,
                    &section,
                    &g.fixed_point,
                    g.period_s,
                    Routes {
                        spectral_radius: g.multipliers.first().map_or(f64::NAN, |c| c.norm()),
                        first: pairs(&g.multipliers),
                        second: pairs(&g.multipliers_fd),
                        distance: g.routes_distance,
                        names: ["variational", "central differences"],
                    },
                    g.residual,
                )));
                self.sys = Arc::new(sys);
                self.section = Some(section);
            }
            Err(e) => {
                self.gait = None;
                self.section = None;
                self.z_star = None;
                self.player.now.status = Status::error(format!(
                    "{}: no gait at slope {:.5} rad: {e}",
                    self.scenario.name(),
                    self.description.slope_rad
                ));
            }
        }
    }

    /// Plans the cycle of a planned linkage, designs its LQR and walks in closed loop.
    fn find_planned(&mut self) {
        self.control = None;
        self.gait = None;
        self.section = None;
        self.z_star = None;
        let d = self.description.clone();
        let started = self
            .plan_job
            .start("orbitscope-plan", "the planned cycle", move || {
                <LinkageSystem<N> as Plannable<S>>::planned_loop(&d)
            });
        self.player.now.status = match started {
            Ok(()) => Status::info(format!(
                "{}: planning the cycle and designing its controller…",
                self.scenario.name()
            )),
            Err(e) => Status::error(format!("{}: the planner {e}", self.scenario.name())),
        };
    }

    /// Takes the planned closed loop when it is done and starts on it (true).
    fn poll_plan(&mut self, block: bool) -> bool {
        let Some((_, done)) = self.plan_job.take(block) else {
            return false;
        };
        match done {
            Ok(l) => {
                self.install_loop(l);
                self.restart_on_gait();
                if self.player.running() {
                    self.player.say(self.start_status());
                }
            }
            Err(e) => {
                self.player.now.status =
                    Status::error(format!("{}: no planned cycle: {e}", self.scenario.name()));
            }
        }
        true
    }

    /// Walks under `l` (a new design or the same with the LQR switched): the gait view shows
    /// its planned cycle and its closed-loop multipliers by the two routes.
    fn install_loop(&mut self, l: Arc<dyn LiveLoop<S>>) {
        let r = l.report();
        let x_star = SVector::<f64, S>::from_column_slice(&r.fixed_point);
        let q_post: [f64; N] = core::array::from_fn(|k| x_star[2 * k]);
        let section = match PostStrike::new(&self.sys, &q_post) {
            Ok(s) => s,
            Err(e) => {
                self.player.now.status = Status::error(format!("no post-strike section: {e}"));
                return;
            }
        };
        let routes = if l.lqr_on() { &r.closed } else { &r.open };
        self.z_star = Some(section.coords(&x_star));
        self.gait = Some(Arc::new(cycle_view(
            l.as_ref(),
            self.sys.as_ref(),
            &section,
            &x_star,
            r.period_s,
            Routes {
                spectral_radius: routes
                    .transverse
                    .iter()
                    .map(|c| c[0].hypot(c[1]))
                    .fold(0.0, f64::max),
                first: routes.transverse.clone(),
                second: routes.return_map.clone(),
                distance: routes.distance,
                names: ["transverse monodromy", "return map"],
            },
            r.residual,
        )));
        self.section = Some(section);
        self.control = Some(l);
    }

    /// The controller's line of the status.
    fn control_status(&self) -> Option<Status> {
        let c = self.control.as_ref()?;
        let r = c.report();
        let rho = |v: &[[f64; 2]]| v.iter().map(|c| c[0].hypot(c[1])).fold(0.0, f64::max);
        Some(if c.lqr_on() {
            Status::info(format!(
                "{}: planned cycle (step {:.4} s, {:.3} m/s) under the transverse LQR: closed-loop ρ {:.4} (open loop {:.3}, zero dynamics {:.4})",
                self.scenario.name(),
                r.period_s,
                r.step_length_m / r.period_s,
                rho(&r.closed.transverse),
                rho(&r.open.transverse),
                r.zero_dynamics,
            ))
            .took_ms(r.design_ms)
        } else {
            Status::info(format!(
                "{}: LQR off (v = 0: the constraint's torque alone): open-loop ρ {:.3} — it drifts off the cycle",
                self.scenario.name(),
                rho(&r.open.transverse)
            ))
        })
    }

    fn start_status(&self) -> Status {
        if let Some(s) = self.control_status() {
            return s;
        }
        let Some(g) = &self.gait else {
            return self.player.now.status.clone();
        };
        let rho = g.spectral_radius;
        Status::info(format!(
            "{}: {} link{} at slope {:.4}° on the gait (step {:.6} s, spectral radius {rho:.6}, {}){}",
            self.scenario.name(),
            N,
            if N == 1 { "" } else { "s" },
            self.description.slope_rad.to_degrees(),
            g.period_s,
            if rho < 1.0 { "stable" } else { "unstable" },
            if self.perturbation.iter().any(|v| *v != 0.0) {
                " plus the perturbation, lifted onto the post-strike section"
            } else {
                ""
            }
        ))
    }

    /// Back to x*(0+) plus the perturbation, lifted onto the post-strike section (the
    /// trailing foot on the slope), history cleared.
    fn restart_on_gait(&mut self) {
        let trail = Trail::default();
        let (Some(g), Some(section), Some(z_star)) = (&self.gait, &self.section, &self.z_star)
        else {
            self.player.clear(trail);
            return;
        };
        let x_star = SVector::<f64, S>::from_column_slice(&g.fixed_point);
        let x0 = section.lift(&section.coords(&(x_star + SVector::from(self.perturbation))));
        if x0.iter().any(|v| !v.is_finite()) {
            self.player.clear(trail);
            self.player.halt(Status::error(
                "the perturbed start cannot be lifted onto the post-strike section (no angle puts the trailing foot on the slope); choose a smaller perturbation",
            ));
            return;
        }
        let mut trail = trail;
        trail
            .distances
            .push_back((section.coords(&x0) - z_star).norm());
        trail.footprints.push_back(trail.contact);
        let first = LinkageSample {
            t_s: 0.0,
            x: padded(&x0),
            after_strike: false,
        };
        self.player.start(x0, first, trail);
    }

    /// The player and its view of the walker.
    fn stride(&mut self) -> (&mut Player<S, LinkageSample, Trail>, Stride<'_, N, S, M>) {
        let stride = Stride {
            sys: &self.sys,
            control: self.control.as_deref(),
            section: self.section.as_ref(),
            z_star: self.z_star.as_ref(),
        };
        (&mut self.player, stride)
    }

    /// The state after an impulse (N·s, world [x, y]) at the hip — the base of link 1, or
    /// the root's tip with one link: δq̇ = M⁻¹ Jᵀ P.
    fn pushed(&self, impulse_ns: [f64; 2]) -> Option<SVector<f64, S>> {
        let x = &self.player.now.x;
        let chain = if N > 1 {
            &self.chains.links[1].1
        } else {
            &self.chains.links[0].2
        };
        let q: [f64; N] = core::array::from_fn(|k| x[2 * k]);
        let mass = self.sys.model().dynamics(&q, &[0.0; N]).mass;
        let jac = super::model::chain_jacobian(chain, &q);
        let forces: [f64; N] =
            core::array::from_fn(|k| jac[k][0] * impulse_ns[0] + jac[k][1] * impulse_ns[1]);
        let dq = super::model::solve(mass, forces)?;
        let mut out = *x;
        for k in 0..N {
            out[2 * k + 1] += dq[k];
        }
        out.iter().all(|v| v.is_finite()).then_some(out)
    }

    /// The link angles now.
    fn angles(&self) -> [f64; N] {
        core::array::from_fn(|k| self.player.now.x[2 * k])
    }

    fn angle_offsets(&self) -> Vec<f64> {
        let reference = self.gait.as_ref().map_or_else(
            || self.player.now.x.as_slice().to_vec(),
            |g| g.fixed_point.clone(),
        );
        (0..N)
            .map(|k| std::f64::consts::PI * (reference[2 * k] / std::f64::consts::PI).round())
            .collect()
    }
}

impl<const N: usize, const S: usize, const M: usize> Driver<S> for Walker<N, S, M>
where
    LinkageSystem<N>: LinkageGait<N, S, M> + Sync + Plannable<S>,
    PostStrike<N>: Section<S, M> + Sync,
{
    type Sample = LinkageSample;
    type Trail = Trail;
    type Plant<'a> = Stride<'a, N, S, M>;

    fn descriptor(&self) -> &'static Descriptor {
        if self.control.is_some() {
            &PLANNED
        } else {
            descriptor(N)
        }
    }

    fn player(&self) -> &Player<S, LinkageSample, Trail> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, S> {
        let (player, stride) = self.stride();
        (player, Ok(stride))
    }

    fn preparing(&self) -> bool {
        self.plan_job.running()
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match cmd {
            // (Checked against the descriptor by the shell: S finite values in range.)
            Command::SetPerturbation { dx } => {
                self.perturbation = core::array::from_fn(|k| dx[k]);
            }
            &Command::SetSlope { slope_rad } => {
                let warm = self
                    .gait
                    .as_ref()
                    .map(|g| SVector::<f64, S>::from_column_slice(&g.fixed_point));
                let mut d = (*self.description).clone();
                d.slope_rad = slope_rad;
                self.description = Arc::new(d);
                match scenario_system::<N>(&self.description) {
                    Ok(sys) => {
                        self.sys = Arc::new(sys);
                        self.find_gait(warm.as_ref());
                    }
                    Err(e) => {
                        self.gait = None;
                        self.player.now.status = Status::error(e);
                    }
                }
                self.restart_on_gait();
                if self.player.running() {
                    self.player.say(self.start_status());
                }
            }
            &Command::SetController(on) => match self.control.clone() {
                Some(c) => {
                    self.install_loop(c.with_lqr(on));
                    self.player.now.status =
                        self.control_status().unwrap_or_else(|| Status::info(""));
                }
                None => return Handled::NotMine,
            },
            Command::SetGains { q, r } => match self.control.clone() {
                Some(c) => match c.retuned(q, r) {
                    Ok(l) => {
                        self.install_loop(l);
                        let s = self.control_status().unwrap_or_else(|| Status::info(""));
                        self.player.now.status = Status {
                            text: format!("retuned: {}", s.text),
                            ..s
                        };
                    }
                    Err(e) => {
                        self.player.now.status = Status::error(format!("gains not changed: {e}"))
                    }
                },
                None => return Handled::NotMine,
            },
            &Command::Push { impulse_ns } => {
                let (player, stride) = self.stride();
                if !player.change_state(&stride, "push", |_| {}) {
                    return Handled::Done;
                }
                match self.pushed(impulse_ns) {
                    Some(x) => {
                        let before = self.player.now.x;
                        self.player.now.x = x;
                        let dq: Vec<String> = (0..N)
                            .map(|k| format!("{:+.3}", x[2 * k + 1] - before[2 * k + 1]))
                            .collect();
                        self.player.say(Status::info(format!(
                            "pushed at the hip with ({:.1}, {:.1}) N·s: q̇ changed by [{}] rad/s",
                            impulse_ns[0],
                            impulse_ns[1],
                            dq.join(", ")
                        )));
                    }
                    None => self
                        .player
                        .say(Status::error("no push: the mass matrix is singular here")),
                }
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn poll_jobs(&mut self, block: bool) -> bool {
        self.poll_plan(block)
    }

    /// The basin of the gait on the plane `orbitscope basin linkage` classifies (a slice of
    /// the section's rates, or the stance's (q0, q̇0) plane for one link), up to
    /// [`APP_BASIN_STRIKES`] strikes per start.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        if self.control.is_some() {
            return Err("the app computes it for passive walkers; a planned linkage shows its controller's contraction (push it)".into());
        }
        let (Some(g), Some(section)) = (self.gait.clone(), self.section.clone()) else {
            return Err("there is no gait to start from".into());
        };
        let sys = self.sys.clone();
        let what = format!(
            "the {} gait at ψ = {:.3}°",
            self.scenario.name(),
            self.description.slope_rad.to_degrees()
        );
        let work = move || {
            let started = std::time::Instant::now();
            let x_star = SVector::<f64, S>::from_column_slice(&g.fixed_point);
            let plane = super::basin::basin_plane(M, &g.fixed_point, &g.cycle, None);
            let opts = ReturnOptions {
                sim: SimOptions::with_tol(LIVE_TOL),
                max_time_s: 5.0 * g.period_s,
            };
            let fates = super::basin::basin::<N, S, M>(
                sys.as_ref(),
                &section,
                &x_star,
                &plane,
                grid,
                APP_BASIN_STRIKES,
                1e-6,
                &opts,
            );
            let ([xl, yl], target, _) = super::basin::plane_words(&plane, &g.fixed_point);
            Ok(crate::methods::basin::BasinPicture::new(
                &fates,
                xl,
                yl,
                super::basin::FATE_WORDS,
                started.elapsed().as_secs_f64(),
            )
            .with_target(target))
        };
        Ok(BasinWork {
            what,
            work: Box::new(work),
        })
    }

    fn restart(&mut self) {
        self.restart_on_gait();
    }

    fn reset_status(&self) -> Option<Status> {
        self.player.running().then(|| self.start_status())
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        let now = &self.player.now;
        let (q, contact) = (self.angles(), now.trail.contact);
        let mut frame = LinkageFrame {
            source: self.scenario.name().to_string(),
            slope_rad: self.description.slope_rad,
            dof: N,
            state: padded(&now.x),
            strikes: now.events,
            step_phase_s: now.t_s - now.last_event_s,
            at_rest: now.trail.at_rest,
            other_strikes: now.trail.other_strikes,
            contact: now.trail.contact,
            footprints: now.trail.footprints.iter().copied().collect(),
            scale_m: self
                .description
                .linkage
                .links
                .iter()
                .map(|l| l.length_m)
                .fold(0.0, f64::max),
            history: now.history.iter().copied().collect(),
            gait: self.gait.clone(),
            distances: now.trail.distances.iter().copied().collect(),
            perturbation: self.perturbation.to_vec(),
            angle_offsets_rad: self.angle_offsets(),
            stopped: now.stopped,
            control: self.control.as_ref().map(|c| {
                let r = c.report();
                let u = c.torques(&now.x);
                ControlView {
                    lqr_on: c.lqr_on(),
                    motors: r
                        .motors
                        .iter()
                        .zip(&r.motor_links)
                        .zip(u)
                        .map(|((name, &link), torque_nm)| MotorDraw {
                            name: name.clone(),
                            torque_nm,
                            at: Chains::at(&self.chains.links[link].1, &q, contact),
                        })
                        .collect(),
                    max_torque_nm: r.weights.max_torque_nm,
                    report: Arc::new(r.clone()),
                }
            }),
            ..Default::default()
        };
        self.chains.place(&q, contact, &mut frame);
        Arc::new(frame)
    }

    /// Another linkage scenario is another walker: the shell saves this one and starts anew.
    fn serves(&self, scenario: Scenario) -> bool {
        scenario == self.scenario
    }

    fn save(&self, config: &mut crate::seam::SystemConfigs) {
        let mut c = self.config.clone();
        c.set_file_arc(self.scenario, self.description.clone());
        // (The configuration's own words where they say the same: an empty one is no offset.)
        if self.perturbation != perturbation_of(&c.perturbation) {
            c.perturbation = self.perturbation.to_vec();
        }
        config.set(c);
    }
}

/// The offset a configured perturbation gives a state of size S: none unless it has S
/// finite components.
fn perturbation_of<const S: usize>(perturbation: &[f64]) -> [f64; S] {
    if perturbation.len() == S && perturbation.iter().all(|v| v.is_finite()) {
        core::array::from_fn(|k| perturbation[k])
    } else {
        [0.0; S]
    }
}

/// A linkage that could not be started: stopped, its status says why.
fn failed(scenario: Scenario, why: String) -> Box<dyn LiveSystem> {
    let frame = LinkageFrame {
        source: scenario.name().to_string(),
        dof: 1,
        scale_m: 1.0,
        angle_offsets_rad: vec![0.0],
        stopped: true,
        ..Default::default()
    };
    let why = format!("{}: {why}", scenario.name());
    Box::new(Unstarted::new(descriptor(1), why, Arc::new(frame)))
}
