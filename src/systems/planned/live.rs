//! The planned compass advanced in real time: the plan computed on its own thread, then the
//! walker under the computed hip torque of the arc it is on, switching arcs at each impact.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::{Vector2, Vector4};

use super::config::{DESCRIPTOR, PlannedConfig};
use super::frame::{PlanView, PlannedFrame};
use super::plan::{MAX_ARC_S, plan_view};
use crate::dynamics::{ClosedLoop, SimError, SimOptions};
use crate::live::{
    BasinWork, Driver, Failure, Held, Job, Live, Motion, Parts, Plant, Player, Ran, Segment,
    push_bounded,
};
use crate::seam::SystemConfigs;
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Scenario, Status, SystemFrame};
use crate::systems::compass::gait::CONTROLLED_WALK_TOL;
use crate::systems::compass::model::{CompassBiped, CompassState};
use crate::systems::compass::planner::ConstraintTorque;
use crate::systems::compass::{CompassFrame, Sample, WalkerPose};

/// History kept, samples.
const HISTORY_LEN: usize = 600;
/// Footprints kept.
const FOOTPRINTS_LEN: usize = 24;

/// The walker's own part of the motion: the arc it is on and where its feet are.
#[derive(Clone, Debug, Default)]
struct Trail {
    /// The arc of the cycle (0-based).
    arc: usize,
    /// The stance foot, world m.
    stance_foot: Vector2<f64>,
    /// The last footprints, world m.
    footprints: VecDeque<[f64; 2]>,
    /// When the cycle (its first arc) last began, s.
    cycle_start_s: f64,
}

/// The planned walker's part of the player: the walker under the computed torque of the arc
/// it is on.
struct Arcs<'a> {
    model: &'a CompassBiped,
    plan: &'a PlanView,
    jumps: usize,
}

impl Arcs<'_> {
    fn sample(&self, arc: usize, t_s: f64, x: &CompassState, after_impact: bool) -> Sample {
        Sample {
            t_s,
            x: (*x).into(),
            after_impact,
            torque_nm: ConstraintTorque::on_arc(self.model, &self.plan.cycle, arc).torque(x),
            transverse: self.plan.transverse(arc, &(*x).into()),
        }
    }
}

impl Plant<4> for Arcs<'_> {
    type Sample = Sample;
    type Trail = Trail;

    fn event_name(&self) -> &'static str {
        "impact"
    }

    fn segment(&self, seg: &mut Segment<'_, 4, Sample, Trail>) -> Ran {
        let arc = seg.motion().trail.arc;
        let next = (arc + 1) % self.jumps.max(1);
        let fb = ConstraintTorque::on_arc(self.model, &self.plan.cycle, arc);
        let cl = ClosedLoop {
            plant: self.model,
            feedback: &fb,
        };
        let t_end = seg.t_end_s();
        // x(0+) is a sample of the next arc.
        seg.run(&cl, t_end, |t, x, after| {
            self.sample(if after { next } else { arc }, t, x, after)
        })
    }

    /// The swing foot becomes the stance foot, the next arc's constraint takes over.
    fn jumped(
        &self,
        now: &mut Motion<4, Sample, Trail>,
        pre: &CompassState,
        held: &Held<4, Sample>,
    ) -> Option<Status> {
        let tr = &mut now.trail;
        let foot = self.model.points(pre, tr.stance_foot).swing_foot;
        tr.stance_foot = foot;
        push_bounded(&mut tr.footprints, FOOTPRINTS_LEN, [foot.x, foot.y]);
        tr.arc = (tr.arc + 1) % self.jumps.max(1);
        if tr.arc == 0 {
            tr.cycle_start_s = held.t_s;
        }
        None
    }

    fn failed(&self, now: &mut Motion<4, Sample, Trail>, why: Failure<'_>) -> Status {
        Status::error(match why {
            Failure::Sim(SimError::Terminal { t_s, .. }) => format!(
                "the walker fell on arc {} at step {} (t = {t_s:.2} s); press R to reset",
                now.trail.arc + 1,
                now.events + 1
            ),
            other => format!(
                "simulation stopped at step {}: {other}; press R to reset",
                now.events + 1
            ),
        })
    }

    fn jump_note(&self, now: &Motion<4, Sample, Trail>) -> String {
        format!(
            "x(0+) = [{}], now on arc {}",
            crate::live::player::fmt_state(now.x.as_slice()),
            now.trail.arc + 1
        )
    }
}

/// The walker of `config` on a cycle of `jumps` arcs, simulated in real time (the plan is
/// made on its own thread).
pub fn start(config: &PlannedConfig, jumps: usize) -> Box<dyn LiveSystem> {
    Box::new(Live::new(PlannedLive::new(config, jumps)))
}

/// The planned compass simulated in real time.
struct PlannedLive {
    config: PlannedConfig,
    jumps: usize,
    model: Option<CompassBiped>,
    plan: Option<Arc<PlanView>>,
    plan_error: Option<String>,
    job: Job<PlanView>,
    /// The walk, arc after arc.
    player: Player<4, Sample, Trail>,
}

impl PlannedLive {
    /// The walker of `config` on a cycle of `jumps` arcs; the plan starts on its own thread.
    pub fn new(config: &PlannedConfig, jumps: usize) -> Self {
        let mut s = Self {
            config: *config,
            jumps,
            model: None,
            plan: None,
            plan_error: None,
            job: Job::default(),
            player: Player::new(
                // A stretch whose computed torque turns singular fails within the basin's
                // step budget instead of crawling 7–10 s to the step size's collapse.
                SimOptions {
                    max_steps: super::plan::BASIN_MAX_STEPS,
                    ..SimOptions::with_tol(CONTROLLED_WALK_TOL)
                },
                HISTORY_LEN,
                MAX_ARC_S,
                Trail::default(),
            ),
        };
        s.replan();
        s
    }

    /// Plans the cycle of the current configuration and number of jumps on a thread.
    fn replan(&mut self) {
        self.plan = None;
        self.plan_error = None;
        self.model = None;
        self.player.clear(Trail::default());
        let model = match CompassBiped::new(self.config.params) {
            Ok(m) => m,
            Err(e) => {
                self.fail_plan(format!("invalid walker: {e}"));
                return;
            }
        };
        let (config, jumps) = (self.config, self.jumps);
        let what = if jumps == 2 {
            "the limping two-jump cycle"
        } else {
            "the one-jump cycle"
        };
        match self.job.start("orbitscope-plan", what, move || {
            plan_view(&model, &config, jumps)
        }) {
            Ok(()) => {
                self.player.now.status = Status::info(format!(
                    "planning {what} with φ = {:?} of degree {}…",
                    config.basis, config.degree
                ));
            }
            Err(e) => self.fail_plan(format!("the planner {e}")),
        }
    }

    fn fail_plan(&mut self, why: String) {
        self.player.now.status = Status::error(format!("no planned cycle: {why}"));
        self.plan_error = Some(why);
        self.job.forget();
    }

    /// Takes the plan when it is done (true).
    fn poll_plan(&mut self, block: bool) -> bool {
        let Some((_, got)) = self.job.take(block) else {
            return false;
        };
        match got {
            Ok(view) => {
                self.model = CompassBiped::new(self.config.params).ok();
                let g = &view.gait;
                let gaps: Vec<String> = view
                    .gaps
                    .iter()
                    .map(|g| format!("{:.3e}", g.own_gamma_plus))
                    .collect();
                self.player.now.status = Status::info(format!(
                    "planned: {} arc(s), period {:.4} s, residual {:.1e}; |F(γ−) − γ+| of each arc's own Z: [{}]; ρ = {:.4}",
                    view.cycle.arcs.len(),
                    g.period_s,
                    view.cycle.residual,
                    gaps.join(", "),
                    g.spectral_radius
                ))
                .took_ms(view.plan_ms);
                self.plan = Some(Arc::new(view));
                self.reset_motion();
            }
            Err(e) => self.fail_plan(e),
        }
        true
    }

    /// The player and its view of the walker (none before the plan).
    fn arcs(&mut self) -> (&mut Player<4, Sample, Trail>, Option<Arcs<'_>>) {
        let arcs = match (&self.model, &self.plan) {
            (Some(model), Some(plan)) => Some(Arcs {
                model,
                plan,
                jumps: self.jumps,
            }),
            _ => None,
        };
        (&mut self.player, arcs)
    }

    /// Back to the cycle's start plus the perturbation; the status is kept.
    fn reset_motion(&mut self) {
        let perturbation = Vector4::from(self.config.perturbation);
        let mut trail = Trail::default();
        trail.footprints.push_back([0.0, 0.0]);
        let (player, arcs) = self.arcs();
        let Some(arcs) = arcs else {
            player.clear(trail);
            return;
        };
        let x0 = CompassState::from(arcs.plan.cycle.arcs[0].start_state) + perturbation;
        let first = arcs.sample(0, 0.0, &x0, false);
        player.start(x0, first, trail);
    }

    fn walker_frame(&self) -> CompassFrame {
        let now = &self.player.now;
        let pose = match &self.model {
            Some(m) => WalkerPose::of(m, &now.x, now.trail.stance_foot),
            None => WalkerPose::default(),
        };
        let x: [f64; 4] = now.x.into();
        CompassFrame {
            params: self.config.params,
            state: x,
            step_index: now.events,
            step_phase_s: now.t_s - now.trail.cycle_start_s,
            pose,
            footprints: now.trail.footprints.iter().copied().collect(),
            history: now.history.iter().copied().collect(),
            gait: self.plan.as_ref().map(|p| p.gait.clone()),
            perturbation: self.config.perturbation,
            fallen: self.plan.is_some() && now.stopped,
            gait_solves: u64::from(self.plan.is_some()),
            integral: self
                .plan
                .as_ref()
                .and_then(|p| p.transverse(now.trail.arc, &x))
                .map(|t| t[0]),
            controller: None,
            diagram: None,
            diagram_pending: false,
            linearization: None,
            linearization_pending: false,
        }
    }
}

impl Driver<4> for PlannedLive {
    type Sample = Sample;
    type Trail = Trail;
    type Plant<'a> = Arcs<'a>;

    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn player(&self) -> &Player<4, Sample, Trail> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 4> {
        let (player, arcs) = self.arcs();
        (player, arcs.ok_or("the cycle is not planned yet"))
    }

    fn ready(&self) -> bool {
        self.plan.is_some()
    }

    fn preparing(&self) -> bool {
        self.job.running()
    }

    /// The other cycle is planned anew (the status says so); the same one is reset.
    fn enter(&mut self, scenario: Scenario) -> bool {
        let jumps = super::jumps_of(scenario);
        if jumps == self.jumps {
            return false;
        }
        self.jumps = jumps;
        self.replan();
        true
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            Command::SetPerturbation { ref dx } => {
                self.config.perturbation = [dx[0], dx[1], dx[2], dx[3]];
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.reset_motion();
    }

    fn reset_status(&self) -> Option<Status> {
        self.plan
            .is_some()
            .then(|| Status::info("reset to the planned cycle's start"))
    }

    fn poll_jobs(&mut self, block: bool) -> bool {
        self.poll_plan(block)
    }

    /// The basin on the slice of Γ+ `orbitscope basin --scenario compass-planned` classifies
    /// (the rates just after the strike), each start walked under the computed torque up to
    /// 50 steps.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        let (Some(model), Some(plan)) = (&self.model, &self.plan) else {
            return Err("there is no planned cycle yet".into());
        };
        let rho = plan
            .multipliers
            .iter()
            .map(|m| m[0].hypot(m[1]))
            .fold(0.0, f64::max);
        let what = format!(
            "the planned cycle of {} arc{} at ψ = {:.3}°",
            self.jumps,
            if self.jumps == 1 { "" } else { "s" },
            self.config.params.slope_rad.to_degrees()
        );
        let returns =
            super::plan::PlannedReturns::of(model.clone(), plan.cycle.clone(), rho, self.jumps);
        Ok(BasinWork::of_returns(what, Box::new(returns), grid, 50))
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        Arc::new(PlannedFrame {
            walker: self.walker_frame(),
            plan: self.plan.clone(),
            jumps: self.jumps,
            arc: self.player.now.trail.arc,
            planning: self.job.running(),
            plan_error: self.plan_error.clone(),
        })
    }

    fn save(&self, config: &mut SystemConfigs) {
        config.set(self.config);
    }
}
