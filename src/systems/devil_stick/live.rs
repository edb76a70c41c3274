//! The devil stick advanced in real time: the planned propeller cycle, the hybrid transverse
//! LQR (switchable, with adjustable Q and R) and the stick's recent history.
//!
//! Its driver publishes a [`StickFrame`] of plain data in every snapshot. Planning (with the
//! friction-cone search, a few tenths of a second) runs once, on a thread of its own, when
//! the session starts; a change of the gains only redesigns the controller on the same cycle.

use std::sync::Arc;
use std::time::Instant;

use super::config::{DESCRIPTOR, StickConfig};
use super::cycle_view::cycle_view;
use super::frame::{StickControllerView, StickCycleView, StickFrame, StickSample};
use super::scenario::StickScenario;
use crate::dynamics::{ClosedLoop, SimError, SimOptions};
use crate::live::{
    BasinWork, Driver, Failure, Job, Live, Motion, Parts, Plant, Player, Ran, Segment,
};
use crate::seam::SystemConfigs;
use crate::seam::{Command, Descriptor, Handled, LiveSystem, Status, StatusLevel, SystemFrame};
use crate::systems::devil_stick::control::{
    SATURATION_CHECK_REVOLUTIONS, SaturationCheck, StickController, StickFeedback, StickMode,
    StickPerturbation, design, retune, scaled_norm, transverse,
};
use crate::systems::devil_stick::model::StickState;

/// Revolutions a start of the app's basin is walked, at most.
const APP_BASIN_REVOLUTIONS: usize = 50;

/// History kept, samples (about eight revolutions at the integrator's step).
const HISTORY_LEN: usize = 800;

/// Integration tolerance of the live stick (the app's playback, kicks and the closed loop's
/// |x⊥| plot, which reads down to ~1e-6 before the view's floor).
pub const LIVE_TOL: f64 = 1e-10;

/// The devil stick of `config` simulated in real time.
pub fn start(config: &StickConfig) -> Box<dyn LiveSystem> {
    Box::new(Live::new(StickLive::new(
        config.scenario,
        config.perturbation,
    )))
}

/// The devil stick simulated in real time.
struct StickLive {
    config: StickScenario,
    ctrl: Option<StickController>,
    cycle: Option<Arc<StickCycleView>>,
    controller_view: Option<Arc<StickControllerView>>,
    /// The plan (the controller and its design time, ms) being made on its own thread.
    job: Job<(StickController, f64)>,
    perturbation: [f64; 5],
    /// The motion: revolution after revolution, a contact reset at each φ = 2π.
    player: Player<6, StickSample, ()>,
}

/// The stick's part of the player: the closed loop (or the replayed nominal forces) and what
/// a sample holds.
struct Stick<'a> {
    ctrl: &'a StickController,
    mode: StickMode,
}

impl Stick<'_> {
    fn sample(&self, t_s: f64, x: &StickState, after_reset: bool) -> StickSample {
        let (want, got) = StickFeedback::new(self.ctrl, self.mode).forces(t_s, x);
        let xa: [f64; 6] = (*x).into();
        let h = transverse(&self.ctrl.plan, &xa);
        StickSample {
            t_s,
            x: xa,
            force_n: got.into(),
            clipped: want != got,
            transverse_norm: scaled_norm(&h),
            after_reset,
        }
    }
}

impl Plant<6> for Stick<'_> {
    type Sample = StickSample;
    type Trail = ();

    fn event_name(&self) -> &'static str {
        "contact reset"
    }

    fn segment(&self, seg: &mut Segment<'_, 6, StickSample, ()>) -> Ran {
        let fb = StickFeedback::new(self.ctrl, self.mode);
        let cl = ClosedLoop {
            plant: &self.ctrl.plan.model,
            feedback: &fb,
        };
        let t_end = seg.t_end_s();
        seg.run(&cl, t_end, |t, x, after| self.sample(t, x, after))
    }

    fn failed(&self, now: &mut Motion<6, StickSample, ()>, why: Failure<'_>) -> Status {
        Status::error(match why {
            Failure::Sim(SimError::Terminal { guard, t_s, .. }) => format!(
                "{guard} (revolution {}, t = {t_s:.2} s); press R to reset",
                now.events + 1
            ),
            other => format!(
                "simulation stopped at revolution {}: {other}; press R to reset",
                now.events + 1
            ),
        })
    }

    fn jump_note(&self, _now: &Motion<6, StickSample, ()>) -> String {
        "the contact point is back at d0 and φ, θ are counted from 0 again".into()
    }

    fn kick(&self, x: &mut StickState, dx: &[f64]) {
        *x = perturbation_of(&[dx[0], dx[1], dx[2], dx[3], dx[4]]).apply(x);
    }
}

/// The perturbation as the analysis' type.
fn perturbation_of(dx: &[f64; 5]) -> StickPerturbation {
    StickPerturbation {
        r_m: dx[0],
        theta_rad: dx[1],
        dr_m_s: dx[2],
        dtheta_rad_s: dx[3],
        dphi_rad_s: dx[4],
    }
}

impl StickLive {
    /// Starts planning the cycle and designing the controller on a thread of its own (the
    /// shape search takes a few tenths of a second; the worker keeps answering meanwhile), and
    /// will start at x*(0) + `perturbation` (δr, δθ, δṙ, δθ̇, δφ̇; ignored unless finite). A
    /// failure is reported in the status, and the session then has nothing to simulate.
    pub fn new(config: StickScenario, perturbation: [f64; 5]) -> Self {
        let mut s = Self {
            config,
            ctrl: None,
            cycle: None,
            controller_view: None,
            job: Job::default(),
            perturbation: if perturbation.iter().all(|v| v.is_finite()) {
                perturbation
            } else {
                [0.0; 5]
            },
            // A revolution lasts T (0.5 s by default, up to 10 s in a file): no reset in 2 T
            // (at least 5 s) is a stalled stick.
            player: Player::new(
                SimOptions::with_tol(LIVE_TOL),
                HISTORY_LEN,
                (2.0 * config.spec.period_s).max(5.0),
                (),
            ),
        };
        let spawned = s
            .job
            .start("orbitscope-plan", "the propeller cycle", move || {
                let started = Instant::now();
                let r = design(&config.params, &config.spec, config.weights);
                r.map(|c| (c, started.elapsed().as_secs_f64() * 1e3))
                    .map_err(|e| e.to_string())
            });
        s.player.now.status = match spawned {
            Ok(()) => Status::info(
                "planning the propeller cycle (friction-cone shape search) and designing the controller…",
            ),
            Err(e) => Status::error(format!("no devil-stick cycle: the planner {e}")),
        };
        s
    }

    /// Takes the plan if its thread has finished (true; waits for it with `block`).
    fn poll(&mut self, block: bool) -> bool {
        let Some((_, got)) = self.job.take(block) else {
            return false;
        };
        // An error shown before the plan arrived (e.g. a recovered panic) stays in front.
        let earlier = (self.player.now.status.level == StatusLevel::Error)
            .then(|| self.player.now.status.text.clone());
        match got {
            Ok((c, ms)) => {
                self.cycle = Some(Arc::new(cycle_view(&c)));
                let wanted = self.config.weights;
                let used = c.weights;
                self.install(c, ms);
                self.player.now.status = self.with_saturation(format!(
                    "propeller cycle planned and controller designed: T = {:.3} s, closed-loop ρ = {:.4}",
                    self.config.spec.period_s,
                    self.ctrl
                        .as_ref()
                        .map_or(f64::NAN, |c| c.closed_loop_radius())
                ));
                self.config.weights = used;
                if wanted != used {
                    // Gains set while the plan was being made.
                    self.set_gains(wanted.q, wanted.r);
                }
                self.reset_keeping_status();
            }
            Err(e) => self.player.now.status = Status::error(format!("no devil-stick cycle: {e}")),
        }
        if let Some(text) = earlier {
            self.player.now.status =
                Status::error(format!("{text} — {}", self.player.now.status.text));
        }
        true
    }

    fn install(&mut self, c: StickController, design_ms: f64) {
        // The linear ρ assumes the feedback stays inside the friction cone: check it on the
        // nonlinear loop from the default perturbation.
        let check = SaturationCheck::run(&c, SATURATION_CHECK_REVOLUTIONS);
        let r = &c.riccati;
        let cplx = |v: &[nalgebra::Complex<f64>]| v.iter().map(|z| [z.re, z.im]).collect();
        self.controller_view = Some(Arc::new(StickControllerView {
            q: c.weights.q,
            r: c.weights.r,
            open_loop_multipliers: cplx(&r.open_loop_multipliers),
            closed_loop_multipliers: cplx(&r.closed_loop_multipliers),
            closed_loop_radius: c.closed_loop_radius(),
            riccati_periods: r.periods,
            design_ms,
            saturated_fraction: check.saturated_fraction,
            saturation_warning: check.warning(),
        }));
        self.ctrl = Some(c);
    }

    /// `text` as the status, with the design's saturation warning (a warning then).
    fn with_saturation(&self, text: String) -> Status {
        match self
            .controller_view
            .as_ref()
            .and_then(|v| v.saturation_warning.as_ref())
        {
            Some(w) => Status::warning(format!("{text} — but {w}")),
            None => Status::info(text),
        }
    }

    /// Switches the feedback on (PFL + transverse LQR) or off (the nominal forces replayed).
    pub fn set_controller(&mut self, on: bool) {
        self.config.controller_on = on;
        self.player.now.status = Status::info(if on {
            "devil-stick controller on (PFL + hybrid transverse LQR, saturated into the friction cone)"
        } else {
            "devil-stick controller off: the hand replays the nominal forces u*(t)"
        });
    }

    /// New weights diag(Q) (also at the reset) and diag(R); redesigns on the same cycle. A
    /// failed design keeps the previous controller.
    pub fn set_gains(&mut self, q: [f64; 5], r: [f64; 2]) {
        let mut w = self.config.weights;
        w.q = q;
        w.q_jump = q;
        w.r = r;
        if let Err(e) = w.validate() {
            self.player.now.status = Status::error(format!("gains ignored: {e}"));
            return;
        }
        // The cycle and its linearization do not depend on Q and R: only the Riccati
        // solution (from the current one's P(T)) and the gains are computed again.
        let started = Instant::now();
        let Some(result) = self.ctrl.as_ref().map(|c| retune(c, w)) else {
            if self.job.running() {
                self.config.weights = w;
                self.player.now.status =
                    Status::info("gains kept: they apply once the cycle is planned");
            } else {
                self.player.now.status =
                    Status::error("gains ignored: there is no cycle to design for");
            }
            return;
        };
        match result {
            Ok(c) => {
                let ms = started.elapsed().as_secs_f64() * 1e3;
                self.config.weights = w;
                let rho = c.closed_loop_radius();
                self.install(c, ms);
                self.player.now.status = self.with_saturation(format!(
                    "transverse LQR redesigned: closed-loop ρ = {rho:.4} (Q and R as set)"
                ));
            }
            Err(e) => {
                self.player.now.status = Status::error(format!(
                    "controller design failed ({e}); kept the previous gains"
                ));
            }
        }
    }

    /// Sets the perturbation (δr, δθ, δṙ, δθ̇, δφ̇) added to x*(0) at every reset.
    pub fn set_perturbation(&mut self, dx: [f64; 5]) {
        if dx.iter().all(|v| v.is_finite()) {
            self.perturbation = dx;
        } else {
            self.player.now.status = Status::error("perturbation ignored: not a finite number");
        }
    }

    /// Back to x*(0) plus the perturbation (nothing to run before the plan); the status is
    /// kept.
    fn reset_keeping_status(&mut self) {
        let Some(c) = &self.ctrl else {
            self.player.clear(());
            return;
        };
        let plant = Stick {
            ctrl: c,
            mode: self.mode(),
        };
        let x0 = perturbation_of(&self.perturbation).apply(&c.start());
        let first = plant.sample(0.0, &x0, false);
        self.player.start(x0, first, ());
    }

    fn mode(&self) -> StickMode {
        if self.config.controller_on {
            StickMode::Controlled
        } else {
            StickMode::OpenLoop
        }
    }

    /// The published view.
    pub fn stick_frame(&self) -> StickFrame {
        let now = &self.player.now;
        let xa: [f64; 6] = now.x.into();
        let (points, nominal_points, force, wanted, h) = match &self.ctrl {
            Some(c) => {
                let model = &c.plan.model;
                let (want, got) = StickFeedback::new(c, self.mode()).forces(now.t_s, &now.x);
                let nominal = c
                    .plan
                    .state_at_phi(now.x[2].clamp(0.0, std::f64::consts::TAU));
                (
                    model.points(&now.x),
                    model.points(&nominal),
                    got.into(),
                    want.into(),
                    transverse(&c.plan, &xa),
                )
            }
            None => ([[0.0; 2]; 5], [[0.0; 2]; 5], [0.0; 2], [0.0; 2], [0.0; 5]),
        };
        StickFrame {
            params: self.config.params,
            cycle: self.cycle.clone(),
            controller: self.controller_view.clone(),
            controller_on: self.config.controller_on,
            state: xa,
            points,
            nominal_points,
            force_n: force,
            wanted_force_n: wanted,
            transverse: h,
            transverse_norm: scaled_norm(&h),
            revolution: now.events,
            time_since_reset_s: now.t_s - now.last_event_s,
            history: now.history.iter().copied().collect(),
            perturbation: self.perturbation,
            dropped: self.ctrl.is_some() && now.stopped,
            planning: self.job.running(),
        }
    }
}

impl Driver<6> for StickLive {
    type Sample = StickSample;
    type Trail = ();
    type Plant<'a> = Stick<'a>;

    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
    }

    fn player(&self) -> &Player<6, StickSample, ()> {
        &self.player
    }

    fn split(&mut self) -> Parts<'_, Self, 6> {
        let mode = self.mode();
        let plant = self.ctrl.as_ref().map(|ctrl| Stick { ctrl, mode });
        (
            &mut self.player,
            plant.ok_or("the cycle is still being planned"),
        )
    }

    fn ready(&self) -> bool {
        self.ctrl.is_some()
    }

    fn preparing(&self) -> bool {
        self.job.running()
    }

    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            Command::SetController(on) => self.set_controller(on),
            // (Checked against the descriptor by the shell: five Q, two R, five δ.)
            Command::SetGains { ref q, ref r } => {
                self.set_gains([q[0], q[1], q[2], q[3], q[4]], [r[0], r[1]])
            }
            Command::SetPerturbation { ref dx } => {
                self.set_perturbation([dx[0], dx[1], dx[2], dx[3], dx[4]])
            }
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    fn restart(&mut self) {
        self.reset_keeping_status();
    }

    fn reset_status(&self) -> Option<Status> {
        self.ctrl
            .is_some()
            .then(|| Status::info("reset to the cycle's start x*(0) plus the perturbation"))
    }

    fn poll_jobs(&mut self, block: bool) -> bool {
        self.poll(block)
    }

    /// The basin on the slice of φ = 0 that `orbitscope basin devil-stick` classifies by
    /// default (kicks of φ̇ across, of θ down), 50 revolutions, caught within 1e-6 — of the
    /// closed loop, or of the open loop while the controller is off.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        let Some(ctrl) = &self.ctrl else {
            return Err("there is no cycle yet".into());
        };
        let returns = super::returns::StickReturns::of(ctrl.clone(), self.config.controller_on);
        let what = format!("the {}", crate::seam::Returns::what(&returns));
        Ok(BasinWork::of_returns(
            what,
            Box::new(returns),
            grid,
            APP_BASIN_REVOLUTIONS,
        ))
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        Arc::new(self.stick_frame())
    }

    fn save(&self, config: &mut SystemConfigs) {
        config.set(StickConfig {
            scenario: self.config,
            perturbation: self.perturbation,
        });
    }
}
