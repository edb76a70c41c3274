//! The devil stick advanced in real time: the planned propeller cycle, the hybrid transverse
//! LQR (switchable, with adjustable Q and R) and the stick's recent history.
//!
//! A [`StickLive`] is the [`LiveSystem`] of the devil-stick scenario; it publishes a
//! [`StickFrame`] of plain data in every snapshot. Planning (with the friction-cone search, a few tenths of a second) runs once, on a
//! thread of its own, when the session starts; a change of the gains only redesigns the
//! controller on the same cycle.

use std::collections::VecDeque;
use std::sync::Arc;
use std::time::Instant;

use super::frame::{StickControllerView, StickCycleView, StickFrame, StickSample};
use super::scenario::StickScenario;
use crate::dynamics::{ClosedLoop, HybridSim, SimError, SimOptions, StepOutcome};
use crate::live::{
    Axis, BackgroundJob, BasinJob, Command, Descriptor, Handled, JobPoll, LiveSystem, Mark, Rewind,
    Status, StatusLevel, SystemFrame, Timeline,
};
use crate::methods::basin::{BasinPicture, Slice};
use crate::systems::SystemConfigs;
use crate::systems::devil_stick::control::{FATE_WORDS, closed_loop_basin};
use crate::systems::devil_stick::control::{
    SATURATION_CHECK_REVOLUTIONS, SaturationCheck, StickControlError, StickController,
    StickFeedback, StickMode, StickPerturbation, design, nominal_field, retune, scaled_norm,
    transverse,
};
use crate::systems::devil_stick::model::StickState;

/// History kept, samples (about eight revolutions at the integrator's step).
const HISTORY_LEN: usize = 800;
/// Samples of the cycle kept for drawing (uniform in φ).
const CYCLE_SAMPLES: usize = 241;

/// What the stick starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StickConfig {
    /// The stick, the propeller spec, the gains and the controller switch.
    pub scenario: StickScenario,
    /// The perturbation (δr, δθ, δṙ, δθ̇, δφ̇) of x*(0) at every reset.
    pub perturbation: [f64; 5],
}

/// Integration tolerance of the live stick (the app's playback, kicks and the closed loop's
/// |x⊥| plot, which reads down to ~1e-6 before the view's floor).
pub const LIVE_TOL: f64 = 1e-10;

/// The devil stick simulated in real time.
pub struct StickLive {
    config: StickScenario,
    ctrl: Option<StickController>,
    cycle: Option<Arc<StickCycleView>>,
    controller_view: Option<Arc<StickControllerView>>,
    /// The plan being made on its own thread.
    job: Option<PlanJob>,
    /// The closed loop's basin on a slice of φ = 0.
    basin: BasinJob,
    news: bool,
    sim_opts: SimOptions,
    t_s: f64,
    x: StickState,
    revolution: usize,
    reset_time_s: f64,
    history: VecDeque<StickSample>,
    perturbation: [f64; 5],
    dropped: bool,
    status: Status,
    /// "step" stopped the stick at a contact reset, just before it: the time and x(T−) are
    /// shown, this is x(0+) (the contact point back at d0, φ and θ relabelled by −2π).
    held_reset: Option<(f64, StickState)>,
    /// The last few revolutions' checkpoints, for the time scrubber.
    rewind: Rewind<Motion>,
}

/// The stick's motion state: what a checkpoint of the time scrubber restores.
#[derive(Clone, Debug)]
struct Motion {
    t_s: f64,
    x: StickState,
    revolution: usize,
    reset_time_s: f64,
    history: VecDeque<StickSample>,
    dropped: bool,
    held_reset: Option<(f64, StickState)>,
}

/// The plan (controller and its design time, ms) from the planning thread.
type PlanJob = BackgroundJob<Result<(StickController, f64), StickControlError>>;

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
            job: None,
            basin: BasinJob::default(),
            news: false,
            sim_opts: SimOptions::with_tol(LIVE_TOL),
            t_s: 0.0,
            x: StickState::zeros(),
            revolution: 0,
            reset_time_s: 0.0,
            history: VecDeque::with_capacity(HISTORY_LEN),
            perturbation: if perturbation.iter().all(|v| v.is_finite()) {
                perturbation
            } else {
                [0.0; 5]
            },
            dropped: false,
            status: Status::info(""),
            held_reset: None,
            rewind: Rewind::default(),
        };
        let spawned = BackgroundJob::spawn("orbitscope-plan", "the propeller cycle", move || {
            let started = Instant::now();
            let r = design(&config.params, &config.spec, config.weights);
            r.map(|c| (c, started.elapsed().as_secs_f64() * 1e3))
        });
        match spawned {
            Ok(job) => {
                s.job = Some(job);
                s.status = Status::info(
                    "planning the propeller cycle (friction-cone shape search) and designing the controller…",
                );
            }
            Err(e) => {
                s.status = Status::error(format!("cannot start the planning thread: {e}"));
            }
        }
        s
    }

    /// Takes the plan if its thread has finished (waits for it with `block`).
    fn poll(&mut self, block: bool) {
        let Some(job) = &self.job else {
            return;
        };
        let got = job.poll(block);
        if matches!(got, JobPoll::Pending) {
            return;
        }
        self.job = None;
        self.news |= !block;
        // An error shown before the plan arrived (e.g. a recovered panic) stays in front.
        let earlier = (self.status.level == StatusLevel::Error).then(|| self.status.text.clone());
        match got {
            JobPoll::Done(Ok((c, ms))) => {
                self.cycle = Some(Arc::new(cycle_view(&c)));
                let wanted = self.config.weights;
                let used = c.weights;
                self.install(c, ms);
                self.status = self.with_saturation(format!(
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
            JobPoll::Done(Err(e)) => {
                self.status = Status::error(format!("no devil-stick cycle: {e}"))
            }
            JobPoll::Lost | JobPoll::Pending => {
                self.status = Status::error("no devil-stick cycle: the planning thread stopped")
            }
        }
        if let Some(text) = earlier {
            self.status = Status::error(format!("{text} — {}", self.status.text));
        }
    }

    /// True while the plan is being made.
    pub fn planning(&self) -> bool {
        self.job.is_some()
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

    /// The configuration that recreates this session (current gains and switch included).
    pub fn config(&self) -> StickScenario {
        self.config
    }

    /// The perturbation added to x*(0) at every reset.
    pub fn perturbation(&self) -> [f64; 5] {
        self.perturbation
    }

    /// True once the stick was dropped (until a reset).
    pub fn dropped(&self) -> bool {
        self.dropped
    }

    /// Revolutions completed since the last reset.
    pub fn revolution(&self) -> usize {
        self.revolution
    }

    /// Switches the feedback on (PFL + transverse LQR) or off (the nominal forces replayed).
    pub fn set_controller(&mut self, on: bool) {
        self.config.controller_on = on;
        self.status = Status::info(if on {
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
            self.status = Status::error(format!("gains ignored: {e}"));
            return;
        }
        // The cycle and its linearization do not depend on Q and R: only the Riccati
        // solution (from the current one's P(T)) and the gains are computed again.
        let started = Instant::now();
        let Some(result) = self.ctrl.as_ref().map(|c| retune(c, w)) else {
            if self.job.is_some() {
                self.config.weights = w;
                self.status = Status::info("gains kept: they apply once the cycle is planned");
            } else {
                self.status = Status::error("gains ignored: there is no cycle to design for");
            }
            return;
        };
        match result {
            Ok(c) => {
                let ms = started.elapsed().as_secs_f64() * 1e3;
                self.config.weights = w;
                let rho = c.closed_loop_radius();
                self.install(c, ms);
                self.status = self.with_saturation(format!(
                    "transverse LQR redesigned: closed-loop ρ = {rho:.4} (Q and R as set)"
                ));
            }
            Err(e) => {
                self.status = Status::error(format!(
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
            self.status = Status::error("perturbation ignored: not a finite number");
        }
    }

    /// Adds (δr, δθ, δṙ, δθ̇, δφ̇) to the current state now.
    pub fn kick(&mut self, dx: [f64; 5]) {
        if self.dropped || self.ctrl.is_none() {
            self.status = Status::warning("nothing to kick: reset the stick first");
        } else if dx.iter().all(|v| v.is_finite()) {
            self.apply_held_reset();
            self.x = perturbation_of(&dx).apply(&self.x);
            self.status = Status::info(format!(
                "kicked by δr = {:.4} m, δθ = {:.4} rad, δdr = {:.3} m/s, δdθ = {:.3} rad/s, δdφ = {:.3} rad/s",
                dx[0], dx[1], dx[2], dx[3], dx[4]
            ));
        } else {
            self.status = Status::error("kick ignored: not a finite number");
        }
    }

    fn reset_keeping_status(&mut self) {
        self.held_reset = None;
        self.t_s = 0.0;
        self.revolution = 0;
        self.reset_time_s = 0.0;
        self.history.clear();
        self.dropped = false;
        let Some(c) = &self.ctrl else {
            return;
        };
        self.x = perturbation_of(&self.perturbation).apply(&c.start());
        let s = self.sample(c, self.t_s, &self.x, false);
        self.history.push_back(s);
        self.rewind
            .record(0.0, Mark::Start, self.motion_at(0.0, self.x));
    }

    /// The motion state at (`t_s`, `x`) with the history as it is, for a checkpoint.
    fn motion_at(&self, t_s: f64, x: StickState) -> Motion {
        Motion {
            t_s,
            x,
            revolution: self.revolution,
            reset_time_s: self.reset_time_s,
            history: self.history.clone(),
            dropped: self.dropped,
            held_reset: self.held_reset,
        }
    }

    /// Back to a checkpoint's motion state.
    fn set_motion(&mut self, m: Motion) {
        self.t_s = m.t_s;
        self.x = m.x;
        self.revolution = m.revolution;
        self.reset_time_s = m.reset_time_s;
        self.history = m.history;
        self.dropped = m.dropped;
        self.held_reset = m.held_reset;
    }

    fn mode(&self) -> StickMode {
        if self.config.controller_on {
            StickMode::Controlled
        } else {
            StickMode::OpenLoop
        }
    }

    fn sample(
        &self,
        c: &StickController,
        t_s: f64,
        x: &StickState,
        after_reset: bool,
    ) -> StickSample {
        let (want, got) = StickFeedback::new(c, self.mode()).forces(t_s, x);
        let xa: [f64; 6] = (*x).into();
        let h = transverse(&c.plan, &xa);
        StickSample {
            t_s,
            x: xa,
            force_n: got.into(),
            clipped: want != got,
            transverse_norm: scaled_norm(&h),
            after_reset,
        }
    }

    fn push(&mut self, s: StickSample) {
        if self.history.len() == HISTORY_LEN {
            self.history.pop_front();
        }
        self.history.push_back(s);
    }

    /// "step": on to the next contact reset and stop just before it (φ = 2π); from there,
    /// apply the reset (the contact point jumps back to d0) and stop just after it.
    pub fn step_to_reset(&mut self) {
        self.poll(false);
        if self.dropped || self.ctrl.is_none() {
            return;
        }
        if let Some((t_s, _)) = self.held_reset {
            self.apply_held_reset();
            self.status = Status::info(format!(
                "contact reset {} at t = {t_s:.6} s: the contact point is back at d0 and φ, θ are counted from 0 again; step again for the next one",
                self.revolution
            ));
            return;
        }
        // Bounded: a revolution lasts T (0.5 s by default); 5 s is a stalled stick.
        self.run_for(self.t_s + 5.0, true);
        if self.held_reset.is_some() {
            self.status = Status::info(format!(
                "stopped at contact reset {} (t = {:.6} s, φ = {:.6} rad), just before it; step again for the reset",
                self.revolution + 1,
                self.t_s,
                self.x[2]
            ));
        } else if !self.dropped {
            self.status = Status::warning(format!(
                "no contact reset within 5 s (t = {:.3} s)",
                self.t_s
            ));
        }
    }

    /// Applies the contact reset "step" stopped at, if any.
    fn apply_held_reset(&mut self) {
        let Some((t_s, post)) = self.held_reset.take() else {
            return;
        };
        self.revolution += 1;
        self.reset_time_s = t_s;
        self.x = post;
        if let Some(ctrl) = self.ctrl.take() {
            let s = self.sample(&ctrl, t_s, &post, true);
            self.push(s);
            self.ctrl = Some(ctrl);
        }
        self.rewind
            .record(t_s, Mark::Event, self.motion_at(t_s, post));
    }

    /// Integrates to `t_end` (or, `until_reset`, to the next contact reset, which is then held);
    /// a drop ends the run with the reason.
    fn run_for(&mut self, t_end: f64, until_reset: bool) {
        // Taken out for the borrow of the closed loop, put back below.
        let Some(ctrl) = self.ctrl.take() else {
            return;
        };
        let result = self.run(&ctrl, t_end, until_reset);
        self.ctrl = Some(ctrl);
        self.rewind.reached(self.t_s);
        if let Err(e) = result {
            self.dropped = true;
            self.status = Status::error(match &e {
                SimError::Terminal { guard, t_s, .. } => format!(
                    "{guard} (revolution {}, t = {t_s:.2} s); press R to reset",
                    self.revolution + 1
                ),
                other => format!(
                    "simulation stopped at revolution {}: {other}; press R to reset",
                    self.revolution + 1
                ),
            });
        }
    }

    fn run(
        &mut self,
        ctrl: &StickController,
        t_end: f64,
        until_reset: bool,
    ) -> Result<(), SimError> {
        let fb = StickFeedback::new(ctrl, self.mode());
        let cl = ClosedLoop {
            plant: &ctrl.plan.model,
            feedback: &fb,
        };
        let mut sim = HybridSim::new(&cl, self.t_s, self.x, self.sim_opts)?;
        let outcome = loop {
            match sim.step(t_end) {
                Ok(StepOutcome::InternalStep) => {
                    let s = self.sample(ctrl, sim.t(), sim.state(), false);
                    self.push(s);
                }
                Ok(StepOutcome::Event(ev)) => {
                    let s = self.sample(ctrl, ev.t_s, &ev.pre, false);
                    self.push(s);
                    if until_reset {
                        self.t_s = ev.t_s;
                        self.x = ev.pre;
                        self.held_reset = Some((ev.t_s, ev.post));
                        return Ok(());
                    }
                    self.revolution += 1;
                    self.reset_time_s = ev.t_s;
                    let s = self.sample(ctrl, ev.t_s, &ev.post, true);
                    self.push(s);
                    let m = self.motion_at(ev.t_s, ev.post);
                    self.rewind.record(ev.t_s, Mark::Event, m);
                }
                Ok(StepOutcome::EndTime) => {
                    let s = self.sample(ctrl, sim.t(), sim.state(), false);
                    self.push(s);
                    break Ok(());
                }
                Err(e) => break Err(e),
            }
        };
        self.t_s = sim.t();
        self.x = *sim.state();
        if let Err(SimError::Terminal { state, .. }) = &outcome
            && state.len() == 6
        {
            self.x = StickState::from_column_slice(state);
        }
        outcome
    }

    /// The published view.
    pub fn stick_frame(&self) -> StickFrame {
        let xa: [f64; 6] = self.x.into();
        let (points, nominal_points, force, wanted, h) = match &self.ctrl {
            Some(c) => {
                let model = &c.plan.model;
                let (want, got) = StickFeedback::new(c, self.mode()).forces(self.t_s, &self.x);
                let nominal = c
                    .plan
                    .state_at_phi(self.x[2].clamp(0.0, std::f64::consts::TAU));
                (
                    model.points(&self.x),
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
            revolution: self.revolution,
            time_since_reset_s: self.t_s - self.reset_time_s,
            history: self.history.iter().copied().collect(),
            perturbation: self.perturbation,
            dropped: self.dropped,
            planning: self.job.is_some(),
            basin: self.basin.picture.clone(),
            basin_pending: self.basin.pending(),
        }
    }
}

/// What the stick takes: a perturbation of (r, θ, ṙ, θ̇, φ̇) on φ = 0 and the LQR weights on
/// x⊥ = [I, y1, y2, ẏ1, ẏ2] and v = (ÿ1, ÿ2).
pub static DESCRIPTOR: Descriptor = Descriptor {
    id: super::ID,
    perturbation: &[
        Axis::symmetric("δr", "m", 0.1, 0.0005),
        Axis::symmetric("δθ", "rad", 0.5, 0.001),
        Axis::symmetric("δṙ", "m/s", 1.0, 0.005),
        Axis::symmetric("δdθ", "rad/s", 5.0, 0.01),
        Axis::symmetric("δφ̇", "rad/s", 5.0, 0.01),
    ],
    q: &[
        Axis::weight("Q on I", 0.01, 10_000.0),
        Axis::weight("Q on y1 (r)", 0.01, 10_000.0),
        Axis::weight("Q on y2 (θ)", 0.01, 10_000.0),
        Axis::weight("Q on ẏ1", 0.01, 10_000.0),
        Axis::weight("Q on ẏ2", 0.01, 10_000.0),
    ],
    r: &[
        Axis::weight("R on v1 (r̈)", 0.01, 100.0),
        Axis::weight("R on v2 (ddθ)", 0.01, 100.0),
    ],
    parameters: &[],
};

impl LiveSystem for StickLive {
    fn descriptor(&self) -> &'static Descriptor {
        &DESCRIPTOR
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
            Command::Kick { ref dx } => self.kick([dx[0], dx[1], dx[2], dx[3], dx[4]]),
            Command::ComputeBasin { grid } => self.compute_basin(grid),
            _ => return Handled::NotMine,
        }
        Handled::Done
    }

    /// Simulates `dt_s` seconds, recording history and resets; a drop ends the run.
    fn simulate(&mut self, dt_s: f64) {
        self.poll(false);
        if self.dropped || dt_s <= 0.0 || !dt_s.is_finite() {
            return;
        }
        self.apply_held_reset();
        self.run_for(self.t_s + dt_s, false);
    }

    fn step_to_event(&mut self) {
        self.step_to_reset();
    }

    /// Back to x*(0) plus the perturbation.
    fn reset(&mut self) {
        self.reset_keeping_status();
        if self.ctrl.is_some() {
            self.status = Status::info("reset to the cycle's start x*(0) plus the perturbation");
        }
    }

    /// There is (or will be) a cycle to run on, and the stick is not dropped.
    fn can_run(&self) -> bool {
        (self.ctrl.is_some() || self.job.is_some()) && !self.dropped
    }

    fn t_s(&self) -> f64 {
        self.t_s
    }

    fn poll_jobs(&mut self, block: bool) {
        self.poll(block);
        if let Some(s) = self.basin.poll(block) {
            self.status = s;
            self.news |= !block;
        }
    }

    fn take_news(&mut self) -> bool {
        std::mem::take(&mut self.news)
    }

    fn status(&self) -> &Status {
        &self.status
    }

    fn set_status(&mut self, status: Status) {
        self.status = status;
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

    fn timeline(&self) -> Option<Timeline> {
        self.rewind.timeline(self.held_reset.is_some())
    }

    fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool {
        let m = self.rewind.restored(t_s, strictly_before);
        m.map(|m| self.set_motion(m)).is_some()
    }

    fn branch(&mut self) {
        if self.ctrl.is_some() {
            self.rewind
                .record(self.t_s, Mark::Branch, self.motion_at(self.t_s, self.x));
        }
    }
}

/// The app's slice of φ = 0 for the closed loop's basin: kicks of φ̇ (±1.5 rad/s) across and
/// of θ (±0.3 rad) down, as `orbitscope basin devil-stick` by default; 50 revolutions, caught
/// within 1e-6.
const APP_BASIN: ([usize; 2], [f64; 2], usize, f64) = ([4, 1], [1.5, 0.3], 50, 1e-6);

impl StickLive {
    /// The closed loop's basin, on a thread of its own.
    fn compute_basin(&mut self, grid: usize) {
        let Some(ctrl) = self.ctrl.clone() else {
            self.status = Status::error("basin not computed: there is no cycle yet");
            return;
        };
        let (axes, half_range, revolutions, tol) = APP_BASIN;
        self.status = self.basin.start(
            "the propeller cycle under the LQR".into(),
            grid,
            move || {
                let started = Instant::now();
                let slice = Slice {
                    axes,
                    half_range,
                    grid,
                };
                let fates = closed_loop_basin(&ctrl, &slice, revolutions, tol);
                Ok(BasinPicture::new(
                    &fates,
                    "δφ̇ (rad/s)".into(),
                    "δθ (rad)".into(),
                    FATE_WORDS,
                    started.elapsed().as_secs_f64(),
                ))
            },
        );
    }
}

/// The cycle sampled uniformly in φ, and what the views draw from it.
fn cycle_view(c: &StickController) -> StickCycleView {
    let plan = &c.plan;
    let samples = plan.samples(CYCLE_SAMPLES);
    let cycle: Vec<[f64; 6]> = samples.iter().map(|s| s.state).collect();
    let cycle_field = cycle
        .iter()
        .map(|x| nominal_field(plan, &StickState::from(*x)).into())
        .collect();
    let points = cycle
        .iter()
        .map(|x| plan.model.points(&StickState::from(*x)))
        .collect();
    StickCycleView {
        period_s: plan.period_s,
        spin0_rad_s: plan.spin0_rad_s,
        contact_offset_m: plan.contact_offset_m(),
        residual: plan.residuals.max_abs(),
        min_margin_rad: plan.margin.min_margin_rad,
        cone_half_angle_rad: plan.margin.cone_half_angle_rad,
        normal_range_n: [plan.margin.min_normal_n, plan.margin.max_normal_n],
        forces_n: samples.iter().map(|s| s.force_n).collect(),
        cycle,
        cycle_field,
        points,
    }
}
