//! The compass biped advanced in real time: its gait (followed in the slope), footprints and
//! state history, the hybrid transverse LQR of the actuated scenario (switchable, with
//! adjustable Q and R) and the bifurcation diagram computed on a thread of its own.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Vector2, Vector4};

use super::config::{CompassConfig, DESCRIPTOR};
use super::cycle_view::gait_view;
use super::frame::{CompassFrame, ControllerView, GaitView, Sample, WalkerPose};
use crate::dynamics::ClosedLoop;
use crate::dynamics::{SimError, SimOptions};
use crate::live::{
    BasinWork, Driver, Failure, Held, Job, Live, Motion, Parts, Plant, Player, Ran, Segment,
    push_bounded,
};
use crate::seam::SystemConfigs;
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Scenario, Status, SystemFrame};
use crate::systems::compass::basin::{BasinOptions, CompassReturns};
use crate::systems::compass::gait::WALK_TOL;
use crate::systems::compass::gait::{Gait, GaitError, GaitOptions, find_gait_cold, follow_gait};
use crate::systems::compass::linearization::LinearizationView;
use crate::systems::compass::lqr::{
    self, CompassLqr, LqrWeights, TransverseFeedback, design, design_on,
};
use crate::systems::compass::model::{CompassBiped, CompassParams, CompassState};
use crate::systems::compass::sweep::{SweepOptions, SweepReport, sweep};
use crate::systems::compass::transverse::CycleVhc;

/// History length kept, samples (about 30 steps of the walker: long enough for a transient,
/// short enough that drawing it stays within a frame on a software rasterizer).
const HISTORY_LEN: usize = 600;
/// Footprints kept.
const FOOTPRINTS_LEN: usize = 24;

/// The walker of `config` simulated in real time, actuated (its hip-torque controller
/// designed: the compass-lqr entry) or not.
pub fn start(config: &CompassConfig, actuated: bool) -> Box<dyn LiveSystem> {
    Box::new(Live::new(CompassLive::new(config, actuated)))
}

/// The walker simulated in real time (the passive compass, or with its hip-torque controller
/// in the actuated scenario).
struct CompassLive {
    /// With the hip-torque controller designed (the compass-lqr entry).
    actuated: bool,
    params: CompassParams,
    model: Option<CompassBiped>,
    gait: Option<Arc<GaitView>>,
    last_gait: Option<Gait>,
    vhc: Option<Arc<CycleVhc>>,
    controller: Option<CompassLqr>,
    controller_on: bool,
    weights: LqrWeights,
    gait_opts: GaitOptions,
    perturbation: [f64; 4],
    solves: u64,
    /// The walker's bifurcation diagram, once asked for.
    diagram: Option<Arc<SweepReport>>,
    /// The diagram being computed; its label ("0.5°..6° (111 slopes") is completed in the
    /// status line when it arrives.
    diagram_job: Job<SweepReport>,
    /// The walk: step after step, an impact at each heel strike.
    player: Player<4, Sample, Trail>,
    /// The walker's linearization, once asked for (kept current as the slope changes).
    linearization: Option<Arc<LinearizationView>>,
    /// The linearization being computed, and the slope it was started at, rad.
    linearization_job: (Job<LinearizationView>, f64),
}

/// The walker's own part of the motion: where its feet are.
#[derive(Clone, Debug, Default)]
struct Trail {
    /// The stance foot, world m.
    stance_foot: Vector2<f64>,
    /// The last footprints, world m.
    footprints: VecDeque<[f64; 2]>,
}

/// The walker's part of the player: the passive walker or its closed loop, and what a
/// history sample holds.
struct Walk<'a> {
    model: &'a CompassBiped,
    /// The hip-torque LQR of the actuated scenario (switched on or off).
    controller: Option<TransverseFeedback<'a>>,
    vhc: Option<&'a CycleVhc>,
}

impl Walk<'_> {
    fn sample(&self, t_s: f64, x: &CompassState, after_impact: bool) -> Sample {
        Sample {
            t_s,
            x: (*x).into(),
            after_impact,
            torque_nm: self.controller.as_ref().map_or(0.0, |fb| fb.torque(x)),
            transverse: transverse_of(self.vhc, x),
        }
    }
}

type WalkMotion = Motion<4, Sample, Trail>;

impl Plant<4> for Walk<'_> {
    type Sample = Sample;
    type Trail = Trail;

    fn event_name(&self) -> &'static str {
        "impact"
    }

    fn segment(&self, seg: &mut Segment<'_, 4, Sample, Trail>) -> Ran {
        let t_end = seg.t_end_s();
        let sample = |t, x: &CompassState, after| self.sample(t, x, after);
        match &self.controller {
            Some(fb) => {
                let cl = ClosedLoop {
                    plant: self.model,
                    feedback: fb,
                };
                seg.run(&cl, t_end, sample)
            }
            None => seg.run(self.model, t_end, sample),
        }
    }

    /// The swing foot becomes the stance foot.
    fn jumped(
        &self,
        now: &mut WalkMotion,
        pre: &CompassState,
        _held: &Held<4, Sample>,
    ) -> Option<Status> {
        let foot = self.model.points(pre, now.trail.stance_foot).swing_foot;
        now.trail.stance_foot = foot;
        push_bounded(&mut now.trail.footprints, FOOTPRINTS_LEN, [foot.x, foot.y]);
        None
    }

    fn failed(&self, now: &mut WalkMotion, why: Failure<'_>) -> Status {
        Status::error(match why {
            Failure::Sim(SimError::Terminal { t_s, .. }) => format!(
                "the walker fell at step {} (t = {t_s:.2} s); press R to reset",
                now.events + 1
            ),
            other => format!(
                "simulation stopped at step {}: {other}; press R to reset",
                now.events + 1
            ),
        })
    }
}

impl CompassLive {
    /// The walker of `config` at its slope, actuated or not; a failure to find the gait is
    /// reported in the status.
    pub fn new(config: &CompassConfig, actuated: bool) -> Self {
        let mut s = Self {
            actuated,
            params: config.params,
            model: None,
            gait: None,
            last_gait: None,
            vhc: None,
            controller: None,
            controller_on: config.controller_on,
            weights: config.lqr_weights,
            gait_opts: GaitOptions::default(),
            perturbation: if config.perturbation.iter().all(|v| v.is_finite()) {
                config.perturbation
            } else {
                [0.0; 4]
            },
            solves: 0,
            diagram: None,
            diagram_job: Job::default(),
            // "step" gives up on a walker that does not strike within a step's longest time.
            player: Player::new(
                SimOptions::with_tol(WALK_TOL),
                HISTORY_LEN,
                GaitOptions::default().max_step_duration_s,
                Trail::default(),
            ),
            linearization: None,
            linearization_job: (Job::default(), 0.0),
        };
        s.set_slope(config.params.slope_rad);
        s
    }

    /// Re-solves the gait at a new slope (warm start from the current gait, then a cold start)
    /// and resets the walker onto it.
    fn set_slope(&mut self, slope_rad: f64) {
        let params = self.params.with_slope_rad(slope_rad);
        let model = match CompassBiped::new(params) {
            Ok(m) => m,
            Err(e) => {
                self.player.now.status = Status::error(format!("slope not changed: {e}"));
                return;
            }
        };
        self.params = params;
        self.model = Some(model.clone());
        let started = Instant::now();
        self.solves += 1;
        // Followed from the current gait in small slope steps, so that a round trip through
        // steep slopes comes back on the same gait family (a direct warm start at 10° lands on
        // the short-step gait, and the way back stays there).
        let solved: Result<Gait, GaitError> = match &self.last_gait {
            Some(g) => follow_gait(g, slope_rad, &self.gait_opts),
            None => find_gait_cold(&params, &self.gait_opts),
        };
        let solve_ms = started.elapsed().as_secs_f64() * 1e3;
        match solved {
            Ok(g) => {
                self.vhc = CycleVhc::from_gait(&model, &g).ok().map(Arc::new);
                let view = gait_view(&model, &g, solve_ms, self.vhc.as_deref());
                let text = format!(
                    "at ψ = {:.3}°: Te = {:.4} s, ρ = {:.4} ({} Newton iterations)",
                    slope_rad.to_degrees(),
                    g.period_s,
                    g.spectral_radius(),
                    g.iterations
                );
                self.player.now.status = match view.validity.as_ref().filter(|v| !v.physical) {
                    Some(v) => Status::warning(format!(
                        "cycle {text} — NOT PHYSICAL: {}",
                        v.reasons.join("; ")
                    )),
                    None => Status::info(format!("gait {text}")),
                };
                self.gait = Some(Arc::new(view));
                self.last_gait = Some(g);
                self.redesign();
            }
            Err(e) => {
                if let (Some(_), Some(g)) = (&self.gait, &self.last_gait) {
                    // Keep the last good gait, its slope and the walker as they are.
                    let kept = g.params;
                    self.params = kept;
                    self.model = CompassBiped::new(kept).ok();
                    self.player.now.status = Status::error(format!(
                        "no gait at ψ = {:.3}° on this gait's branch: {}; kept the gait at ψ = {:.3}°",
                        slope_rad.to_degrees(),
                        e.innermost(),
                        kept.slope_rad.to_degrees()
                    ));
                    return;
                }
                self.gait = None;
                self.vhc = None;
                self.player.now.status = Status::error(format!(
                    "no gait at ψ = {:.3}°: {}",
                    slope_rad.to_degrees(),
                    e.innermost()
                ));
            }
        }
        self.reset_keeping_status();
    }

    /// The bifurcation diagram over `from_deg`..`to_deg` (what `orbitscope sweep` computes:
    /// 150 transient and 24 kept steps per brute-force slope, the cascade up to period 8).
    fn compute_diagram(&mut self, from_deg: f64, to_deg: f64, slopes: usize) {
        if !(from_deg.is_finite() && to_deg.is_finite() && from_deg > 0.0 && to_deg > from_deg)
            || to_deg > 30.0
            || !(2..=1000).contains(&slopes)
        {
            self.player.now.status = Status::error(format!(
                "bifurcation diagram not computed: need 0 < from < to ≤ 30° and 2..1000 slopes (got {from_deg}°..{to_deg}°, {slopes})"
            ));
            return;
        }
        let slopes_rad: Vec<f64> = (0..slopes)
            .map(|k| (from_deg + (to_deg - from_deg) * k as f64 / (slopes - 1) as f64).to_radians())
            .collect();
        let opts = SweepOptions {
            slopes_rad,
            transient_steps: 150,
            kept_steps: 24,
            max_period: 8,
        };
        // On a thread of its own (about a second on two cores): the walker keeps walking;
        // [`Self::poll_diagram`] picks the result up.
        let params = self.params;
        let spawned = self.diagram_job.start(
            "orbitscope-sweep",
            format!("{from_deg}°..{to_deg}° ({slopes} slopes"),
            move || sweep(&params, &opts, &|| {}).map_err(|e| e.to_string()),
        );
        self.player.now.status = match spawned {
            Ok(()) => Status::info(format!(
                "computing the bifurcation diagram over {from_deg}°..{to_deg}° ({slopes} slopes)…"
            )),
            Err(e) => Status::error(format!("bifurcation diagram not computed: {e}")),
        };
    }

    /// Starts the linearization at the current slope on a thread of its own, unless one for
    /// this slope is running (one for another slope is left to finish: its successor starts
    /// when it arrives).
    fn compute_linearization(&mut self) {
        if self.linearization_job.0.running() {
            return;
        }
        let params = self.params;
        let job = &mut self.linearization_job;
        job.1 = params.slope_rad;
        if let Err(e) = job
            .0
            .start("orbitscope-linearize", "linearization", move || {
                super::linearization::linearization(&params)
            })
        {
            self.player.now.status = Status::error(format!("linearization not computed: {e}"));
        }
    }

    /// Takes a finished linearization (true); if the slope moved on meanwhile, starts the
    /// next one.
    fn poll_linearization(&mut self, block: bool) -> bool {
        let Some((_, got)) = self.linearization_job.0.take(block) else {
            return false;
        };
        let slope_rad = self.linearization_job.1;
        match got {
            Ok(v) => self.linearization = Some(Arc::new(v)),
            Err(e) => {
                self.linearization = None;
                self.player.now.status = Status::error(format!(
                    "linearization at ψ = {:.4}° not computed: {e}",
                    slope_rad.to_degrees()
                ));
            }
        }
        if slope_rad != self.params.slope_rad {
            self.compute_linearization();
            if block {
                self.poll_linearization(true);
            }
        }
        true
    }

    /// Takes the bifurcation diagram if its thread has finished (true; waits for it with
    /// `block`).
    fn poll_diagram(&mut self, block: bool) -> bool {
        let Some((label, got)) = self.diagram_job.take(block) else {
            return false;
        };
        match got {
            Ok(r) => {
                let pd = r
                    .bifurcations
                    .iter()
                    .find(|b| b.kind == "period doubling")
                    .map_or(String::new(), |b| {
                        format!("; first period doubling at ψ = {:.4}°", b.slope_deg)
                    });
                self.player.now.status = Status::info(format!(
                    "bifurcation diagram over {label}, {} branches){pd}",
                    r.branches.len()
                ));
                self.diagram = Some(Arc::new(r));
            }
            Err(e) => {
                self.player.now.status =
                    Status::error(format!("bifurcation diagram not computed: {e}"));
            }
        }
        true
    }

    /// Designs the hybrid transverse LQR for the actuated scenario (no-op otherwise), on the
    /// session's own gait.
    fn redesign(&mut self) {
        self.design(false);
    }

    /// New weights: the controller retuned on its gait from its Riccati solution (designed
    /// anew where there is none yet).
    fn retune(&mut self) {
        self.design(true);
    }

    /// [`Self::redesign`], or with `retune` [`Self::retune`].
    fn design(&mut self, retune: bool) {
        if !self.actuated {
            self.controller = None;
            return;
        }
        let started = Instant::now();
        // On the session's own gait: the controller stabilizes the gait the views show.
        let (designed, how) = match (&self.controller, &self.last_gait) {
            (Some(c), _) if retune => (lqr::retune(c, self.weights), " retuned"),
            (_, Some(g)) if self.gait.is_some() => (design_on(g, self.weights), ""),
            _ => (design(&self.params, self.weights), ""),
        };
        match designed {
            Ok(d) => {
                self.player.now.status = Status::info(format!(
                    "hybrid transverse LQR{how} at ψ = {:.3}°: open-loop ρ = {:.4}, closed-loop ρ = {:.4}",
                    self.params.slope_rad.to_degrees(),
                    d.gait.spectral_radius(),
                    d.riccati.closed_loop_radius()
                ))
                .took_ms(started.elapsed().as_secs_f64() * 1e3);
                self.controller = Some(d);
            }
            Err(e) if retune => {
                self.player.now.status = Status::error(format!("gains not changed: {e}"));
            }
            Err(e) => {
                self.controller = None;
                self.player.now.status = Status::error(format!("controller design failed: {e}"));
            }
        }
    }

    /// The player and its view of the walker (none without a model).
    fn walk(&mut self) -> (&mut Player<4, Sample, Trail>, Option<Walk<'_>>) {
        let walk = self.model.as_ref().map(|model| Walk {
            model,
            controller: self
                .controller
                .as_ref()
                .filter(|_| self.actuated)
                .map(|d| TransverseFeedback::new(d, self.controller_on)),
            vhc: self.vhc.as_deref(),
        });
        (&mut self.player, walk)
    }

    /// Back to the gait's x*(0+) plus the perturbation; the status is kept.
    fn reset_keeping_status(&mut self) {
        // Without a gait the walker starts from the last gait's state (or the default guess) so
        // the user sees what happens at this slope.
        let start = match (&self.gait, &self.last_gait) {
            (Some(g), _) => Vector4::from(g.fixed_point),
            (None, Some(g)) => g.fixed_point,
            (None, None) => {
                let psi = self.params.slope_rad;
                let z = crate::systems::compass::gait::DEFAULT_GUESS;
                Vector4::new(z[0], z[1], -z[0] - 2.0 * psi, z[2])
            }
        };
        let x0 = start + Vector4::from(self.perturbation);
        let mut trail = Trail::default();
        trail.footprints.push_back([0.0, 0.0]);
        let (player, walk) = self.walk();
        let Some(walk) = walk else {
            player.clear(trail);
            return;
        };
        let first = Sample {
            torque_nm: 0.0,
            ..walk.sample(0.0, &x0, false)
        };
        player.start(x0, first, trail);
    }

    /// The published view of the walker.
    fn compass_frame(&self) -> CompassFrame {
        let now = &self.player.now;
        let pose = match &self.model {
            Some(m) => WalkerPose::of(m, &now.x, now.trail.stance_foot),
            None => WalkerPose::default(),
        };
        CompassFrame {
            params: self.params,
            state: now.x.into(),
            step_index: now.events,
            step_phase_s: now.t_s - now.last_event_s,
            pose,
            footprints: now.trail.footprints.iter().copied().collect(),
            history: now.history.iter().copied().collect(),
            gait: self.gait.clone(),
            perturbation: self.perturbation,
            fallen: self.model.is_some() && now.stopped,
            gait_solves: self.solves,
            // I about the cycle, where q1 lies on the constraint's domain.
            controller: self.controller.as_ref().map(|d| ControllerView {
                on: self.controller_on,
                q: self.weights.q,
                r: self.weights.r,
                open_loop_radius: d.gait.spectral_radius(),
                closed_loop_radius: d.riccati.closed_loop_radius(),
                closed_loop_multipliers: std::array::from_fn(|k| {
                    d.riccati
                        .closed_loop_multipliers
                        .get(k)
                        .map_or([f64::NAN; 2], |z| [z.re, z.im])
                }),
                // The hip torque of the last sample: where the walk is now.
                torque_nm: now.history.back().map_or(0.0, |s| s.torque_nm),
            }),
            integral: self.vhc.as_ref().and_then(|v| {
                let (a, b) = (
                    v.theta_end.min(v.theta_start),
                    v.theta_end.max(v.theta_start),
                );
                (a..=b)
                    .contains(&now.x[0])
                    .then(|| now.x[1] * now.x[1] - v.theta_dot_sq(0, now.x[0]))
            }),
            diagram: self.diagram.clone(),
            diagram_pending: self.diagram_job.running(),
            linearization: self.linearization.clone(),
            linearization_pending: self.linearization_job.0.running(),
        }
    }
}

impl Driver<4> for CompassLive {
    type Sample = Sample;
    type Trail = Trail;
    type Plant<'a> = Walk<'a>;

    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn player(&self) -> &Player<4, Sample, Trail> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 4> {
        let (player, walk) = self.walk();
        (player, walk.ok_or("there is no walker"))
    }

    fn ready(&self) -> bool {
        self.model.is_some()
    }

    /// The actuated entry designs its controller (its status says how it came out); the
    /// passive one drops it; either is then reset (the same entry keeps its design).
    fn enter(&mut self, scenario: Scenario) -> bool {
        let actuated = scenario == super::ACTUATED;
        let redesigned = actuated && !self.actuated;
        if actuated != self.actuated {
            self.actuated = actuated;
            self.redesign();
        }
        if redesigned {
            self.reset_keeping_status();
        }
        redesigned
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            Command::ComputeDiagram {
                from_deg,
                to_deg,
                slopes,
            } => self.compute_diagram(from_deg, to_deg, slopes),
            Command::SetController(on) => {
                self.controller_on = on;
                self.player.now.status = Status::info(if on {
                    "hip-torque controller on"
                } else {
                    "hip-torque controller off (the passive walker)"
                });
            }
            // (Checked against the descriptor by the shell: three Q, one R, in range.)
            Command::SetGains { ref q, ref r } => {
                let q = [q[0], q[1], q[2]];
                self.weights.q = q;
                self.weights.q_jump = q;
                self.weights.r = r[0];
                self.retune();
            }
            Command::SetSlope { slope_rad } => {
                self.set_slope(slope_rad);
                // A linearization asked for is kept current.
                if self.linearization.is_some() {
                    self.compute_linearization();
                }
            }
            Command::ComputeLinearization => self.compute_linearization(),
            Command::SetPerturbation { ref dx } => self.perturbation = [dx[0], dx[1], dx[2], dx[3]],
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.reset_keeping_status();
    }

    fn reset_status(&self) -> Option<Status> {
        self.gait
            .is_some()
            .then(|| Status::info("reset to the gait's post-impact state"))
    }

    fn poll_jobs(&mut self, block: bool) -> bool {
        let diagram = self.poll_diagram(block);
        let linearization = self.poll_linearization(block);
        diagram || linearization
    }

    /// The basin of the gait on the slice of Γ+ that `orbitscope basin compass` classifies
    /// (δq̇1, δq̇2 offsets, 50 steps, converged within 1e-6) — of the closed loop when the
    /// hip-torque controller is on.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        let (Some(model), Some(g)) = (&self.model, &self.last_gait) else {
            return Err("there is no gait to start from".into());
        };
        let ctrl = self
            .controller
            .clone()
            .filter(|_| self.actuated && self.controller_on);
        let what = format!(
            "the gait at ψ = {:.3}°{}",
            g.params.slope_rad.to_degrees(),
            if ctrl.is_some() {
                " under the hip-torque LQR"
            } else {
                ""
            }
        );
        let returns = CompassReturns::of(model.clone(), g, ctrl);
        let max_steps = BasinOptions::default().max_steps;
        Ok(BasinWork::of_returns(
            what,
            Box::new(returns),
            grid,
            max_steps,
        ))
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        Arc::new(self.compass_frame())
    }

    fn save(&self, config: &mut SystemConfigs) {
        config.set(CompassConfig {
            params: self.params,
            lqr_weights: self.weights,
            controller_on: self.controller_on,
            perturbation: self.perturbation,
        });
    }
}

/// x⊥ = [I, y, ẏ] of `x` about the cycle's constraint, where q1 lies on its arc (none
/// elsewhere, or without a constraint).
fn transverse_of(vhc: Option<&CycleVhc>, x: &CompassState) -> Option<[f64; 3]> {
    vhc.filter(|v| v.covers(x[0]))
        .map(|v| v.transverse(x).into())
}
