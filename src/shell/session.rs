//! The live shell: one [`Session`] runs the [`LiveSystem`] of the scenario shown — playback
//! (play, pause, step, speed), the snapshot sequence and scenario switching are the shell's;
//! the motion is the system's.
//!
//! Every switch starts clean: the scenario picked from the menu starts from its own file's
//! values (the loaded file's from the file), a [`Command::Load`] from the configuration given,
//! with a fresh status, no fall, the configured perturbation and no held event. A system left
//! by a switch is kept (up to [`PARKED_MAX`]) with the configuration it had, and a switch to
//! the same configuration resumes it, restarted on its cycle — planned and designed once, not
//! at every tour step.

use crate::registry;
use crate::seam::{
    Command, Descriptor, Handled, LiveSystem, MAX_SPEED, MIN_SPEED, Scenario, SessionConfig,
    Snapshot, Status, SystemConfigs,
};

/// Longest simulated time per advance, s (a stalled UI does not make the system jump).
const MAX_ADVANCE_S: f64 = 0.25;
/// Systems kept after a switch or prepared (each with its plan and its design), the oldest
/// dropped first: room for every configuration of the lecture tour.
pub const PARKED_MAX: usize = 16;

/// A system left by a switch, with the configuration it would save.
struct Parked {
    scenario: Scenario,
    configs: SystemConfigs,
    system: Box<dyn LiveSystem>,
}
impl Default for SessionConfig {
    fn default() -> Self {
        Self {
            scenario: Scenario::default(),
            playing: true,
            speed: 1.0,
            systems: SystemConfigs::default(),
        }
    }
}

/// What `system` saves: the configuration that recreates it.
fn saved(system: &dyn LiveSystem) -> SystemConfigs {
    let mut configs = SystemConfigs::default();
    system.save(&mut configs);
    configs
}

/// Whether a system showing `shown`, configured as `saved`, can show `scenario` configured by
/// `systems`: the same system, the same configuration, and it says it can.
fn fits(
    scenario: Scenario,
    systems: &SystemConfigs,
    shown: Scenario,
    saved: &SystemConfigs,
    sys: &dyn LiveSystem,
) -> bool {
    registry::system_of(shown) == registry::system_of(scenario)
        && saved.agree_with(systems)
        && sys.serves(scenario)
}

/// The simulation of the scenario shown, advanced in real time.
pub struct Session {
    scenario: Scenario,
    /// The system of the scenario shown.
    active: Box<dyn LiveSystem>,
    /// Systems left by a switch, the latest last.
    parked: Vec<Parked>,
    /// The configuration loaded: the loaded file's scenario starts from it when picked.
    origin: SessionConfig,
    /// What the last [`Command::Prepare`] asked for (its progress is in the snapshot).
    prepared: Vec<(Scenario, SystemConfigs)>,
    /// Every one of them was found planned (counted no more: the snapshot says so).
    prepared_ready: bool,
    /// Their count as the last snapshot published it.
    prepared_shown: Option<[usize; 2]>,
    playing: bool,
    speed: f64,
    seq: u64,
}

impl Session {
    /// A session on the configured scenario; a failure to find its cycle is reported in the
    /// status.
    pub fn new(config: SessionConfig) -> Self {
        let active = registry::start(config.scenario, &config.systems);
        let mut s = Self {
            scenario: config.scenario,
            playing: config.playing,
            speed: Self::speed_of(config.speed),
            active,
            parked: Vec::new(),
            prepared: Vec::new(),
            prepared_ready: false,
            prepared_shown: None,
            origin: config,
            seq: 0,
        };
        if !s.active.can_run() {
            s.playing = false;
        }
        s
    }

    /// Simulation time, s.
    pub fn t_s(&self) -> f64 {
        self.active.t_s()
    }

    /// Applies a command. [`Command::Shutdown`] is the worker's business and is ignored here.
    pub fn apply(&mut self, cmd: Command) {
        match cmd {
            Command::SetScenario(s) => {
                let systems = self.own_config(s);
                self.show(s, systems);
                self.playing = self.active.can_run();
            }
            Command::Play => self.playing = self.active.can_run(),
            Command::Pause => self.playing = false,
            Command::TogglePlay => {
                if self.playing {
                    self.playing = false;
                } else {
                    self.apply(Command::Play);
                }
            }
            Command::StepOnce => {
                self.playing = false;
                self.active.step_to_event();
            }
            Command::SetSpeed(v) => {
                if v.is_finite() {
                    self.speed = v.clamp(MIN_SPEED, MAX_SPEED);
                }
            }
            Command::Reset => self.active.reset(),
            Command::Seek { t_s } => {
                self.playing = false;
                self.seek(t_s);
            }
            Command::SeekEvent { t_s, after } => {
                self.playing = false;
                self.seek_event(t_s, after);
            }
            Command::Load(config) => {
                self.show(config.scenario, config.systems.clone());
                self.speed = Self::speed_of(config.speed);
                self.playing = config.playing && self.active.can_run();
                self.origin = *config;
            }
            Command::Prepare(configs) => {
                self.prepared.clear();
                self.prepared_ready = false;
                for c in configs {
                    self.prepare(c.scenario, &c.systems);
                    let asked = (c.scenario, c.systems.clone());
                    if !self.prepared.contains(&asked) {
                        self.prepared.push(asked);
                    }
                }
            }
            Command::Shutdown => {}
            Command::DebugPanic => panic!("debug panic requested"),
            other => self.apply_to_system(other),
        }
    }

    /// A system's command, checked against its descriptor, to the system shown; one it does
    /// not take is answered in the status line.
    fn apply_to_system(&mut self, cmd: Command) {
        let d = self.active.descriptor();
        let checked = match &cmd {
            Command::SetPerturbation { dx } => Descriptor::check(d.perturbation, dx)
                .map_err(|e| format!("perturbation ignored: {e}")),
            Command::Kick { dx } => {
                Descriptor::check(d.perturbation, dx).map_err(|e| format!("kick ignored: {e}"))
            }
            Command::SetGains { q, r } if !d.q.is_empty() => Descriptor::check(d.q, q)
                .and_then(|()| Descriptor::check(d.r, r))
                .map_err(|e| format!("gains ignored: {e}")),
            Command::SetParameter { name, value } => match d.parameter(name) {
                Some(a) => Descriptor::check(std::slice::from_ref(a), &[*value])
                    .map_err(|e| format!("{name} not changed: {e}")),
                None => Err(format!("{} has no parameter {name}", self.scenario.name())),
            },
            _ => Ok(()),
        };
        if let Err(e) = checked {
            self.active.set_status(Status::error(e));
            return;
        }
        let changes_motion = !matches!(
            cmd,
            Command::ComputeDiagram { .. }
                | Command::ComputeBasin { .. }
                | Command::ComputeLinearization
                | Command::SetPerturbation { .. }
        );
        let handled = self.active.apply(&cmd);
        if handled == Handled::Done && changes_motion {
            self.active.branch();
        }
        if handled == Handled::NotMine {
            self.active.set_status(Status::warning(format!(
                "that setting belongs to another scenario; {} has its own panel",
                self.scenario.name()
            )));
        }
    }

    /// A speed factor in range (1 if not finite).
    fn speed_of(speed: f64) -> f64 {
        if speed.is_finite() {
            speed.clamp(MIN_SPEED, MAX_SPEED)
        } else {
            1.0
        }
    }

    /// The values `scenario` starts from when picked from the menu: the loaded file's for its
    /// scenario, a built-in's own file's for a built-in.
    fn own_config(&self, scenario: Scenario) -> SystemConfigs {
        if scenario != self.origin.scenario
            && let Ok(l) = crate::scenario::load(scenario.name())
            && l.kind == scenario
        {
            return l.systems;
        }
        self.origin.systems.clone()
    }

    /// Shows `scenario` configured by `systems`: a kept system of the same configuration that
    /// can show it is resumed and restarted on its cycle, else the system starts anew.
    fn show(&mut self, scenario: Scenario, systems: SystemConfigs) {
        let configs = saved(self.active.as_ref());
        if fits(
            scenario,
            &systems,
            self.scenario,
            &configs,
            self.active.as_ref(),
        ) {
            self.active.enter(scenario);
        } else {
            let kept = self.kept(scenario, &systems);
            let next = match kept {
                Some(k) => {
                    let mut sys = self.parked.remove(k).system;
                    sys.enter(scenario);
                    sys
                }
                None => registry::start(scenario, &systems),
            };
            let left = std::mem::replace(&mut self.active, next);
            self.park(self.scenario, configs, left);
        }
        self.scenario = scenario;
    }

    /// The latest kept system that can show `scenario` configured by `systems`.
    fn kept(&self, scenario: Scenario, systems: &SystemConfigs) -> Option<usize> {
        self.parked
            .iter()
            .rposition(|p| fits(scenario, systems, p.scenario, &p.configs, p.system.as_ref()))
    }

    /// Keeps `system`, configured by `configs`, the oldest kept dropped past [`PARKED_MAX`].
    fn park(&mut self, scenario: Scenario, configs: SystemConfigs, system: Box<dyn LiveSystem>) {
        self.parked.push(Parked {
            scenario,
            configs,
            system,
        });
        if self.parked.len() > PARKED_MAX {
            self.parked.remove(0);
        }
    }

    /// Starts and keeps the system of `scenario` configured by `systems`, unless one is kept
    /// or shown already.
    fn prepare(&mut self, scenario: Scenario, systems: &SystemConfigs) {
        let shown = saved(self.active.as_ref());
        if fits(
            scenario,
            systems,
            self.scenario,
            &shown,
            self.active.as_ref(),
        ) || self.kept(scenario, systems).is_some()
        {
            return;
        }
        let system = registry::start(scenario, systems);
        self.park(scenario, saved(system.as_ref()), system);
    }

    /// Shows the instant `t_s` (clamped to the recorded span): back to the checkpoint before
    /// it, then simulated on to it.
    fn seek(&mut self, t_s: f64) {
        let Some(tl) = self.active.timeline() else {
            self.active
                .set_status(Status::warning("this system keeps no timeline to scrub"));
            return;
        };
        if !t_s.is_finite() {
            return;
        }
        let t_s = t_s.clamp(tl.start_s, tl.end_s);
        if self.active.rewind(t_s, false) {
            let dt = t_s - self.active.t_s();
            if dt > 0.0 {
                self.active.simulate(dt);
            }
            self.active.set_status(Status::info(format!(
                "t = {:.4} s of the last {:.2} s recorded; play goes on from here (the recorded motion is replayed until something is changed)",
                self.active.t_s(),
                tl.end_s - tl.start_s
            )));
        }
    }

    /// Stops at the recorded event at `t_s`: from the checkpoint before it, "step" to just
    /// before its jump, and once more past it with `after`.
    fn seek_event(&mut self, t_s: f64, after: bool) {
        if self.active.timeline().is_none() || !t_s.is_finite() {
            return;
        }
        if self.active.rewind(t_s, true) {
            self.active.step_to_event();
            if after {
                self.active.step_to_event();
            }
        }
    }

    /// Advances by `dt_s` of real time (times the speed factor) if running.
    pub fn advance(&mut self, dt_s: f64) {
        self.active.poll_jobs(false);
        if self.playing && dt_s > 0.0 {
            self.simulate((dt_s * self.speed).min(MAX_ADVANCE_S));
        }
    }

    /// Simulates `dt_s` seconds (running or not); a failure stops the playback.
    pub fn simulate(&mut self, dt_s: f64) {
        self.active.simulate(dt_s);
        if !self.active.can_run() {
            self.playing = false;
        }
    }

    /// True once after a result from another thread arrived (the worker then publishes a
    /// snapshot even while paused).
    pub fn take_news(&mut self) -> bool {
        // A prepared plan arriving is news too (the tour's count changes, paused or not).
        let counted = !self.prepared_ready && self.prepared_progress() != self.prepared_shown;
        self.active.take_news() | counted
    }

    /// Waits for the work started on other threads (the bifurcation diagram, the stick's
    /// plan), for deterministic captures and tests.
    pub fn finish_jobs(&mut self) {
        self.active.poll_jobs(true);
    }

    /// Waits for the work of every system, the kept ones too (the plans a tour's
    /// [`Command::Prepare`] started), for tests.
    pub fn finish_all_jobs(&mut self) {
        self.active.poll_jobs(true);
        for p in &mut self.parked {
            p.system.poll_jobs(true);
        }
    }

    /// The published view of the session.
    pub fn snapshot(&mut self) -> Snapshot {
        self.seq += 1;
        self.prepared_shown = self.prepared_progress();
        self.active.poll_jobs(false);
        let (basin, basin_pending) = self.active.basin();
        Snapshot {
            seq: self.seq,
            scenario: self.scenario,
            t_s: self.active.t_s(),
            status: self.active.status().clone(),
            playing: self.playing,
            speed: self.speed,
            system: self.active.frame(),
            timeline: self.active.timeline(),
            preparing: self.active.preparing(),
            prepared: self.prepared_shown,
            basin,
            basin_pending,
        }
    }

    /// How many of the last Prepare's configurations are planned (shown or kept, and not
    /// planning any more), of how many; one dropped past [`PARKED_MAX`] counts as not planned.
    fn prepared_progress(&mut self) -> Option<[usize; 2]> {
        if self.prepared.is_empty() {
            return None;
        }
        let total = self.prepared.len();
        if self.prepared_ready {
            return Some([total, total]);
        }
        for p in &mut self.parked {
            p.system.poll_jobs(false);
        }
        let shown = saved(self.active.as_ref());
        let ready = self
            .prepared
            .iter()
            .filter(|(scenario, systems)| {
                if fits(
                    *scenario,
                    systems,
                    self.scenario,
                    &shown,
                    self.active.as_ref(),
                ) {
                    return !self.active.preparing();
                }
                self.kept(*scenario, systems)
                    .is_some_and(|k| !self.parked[k].system.preparing())
            })
            .count();
        self.prepared_ready = ready == total;
        Some([ready, total])
    }

    /// After a panic inside the session: a fresh session on the same configuration, paused,
    /// with the message.
    pub fn recovered(config: SessionConfig, message: &str) -> Self {
        let mut s = Self::new(SessionConfig {
            playing: false,
            ..config
        });
        let what = s.scenario.name();
        s.active.set_status(Status::error(format!(
            "internal error in the simulation worker ({message}); the {what} scenario was reset"
        )));
        s
    }

    /// The configuration that recreates this session.
    pub fn config(&self) -> SessionConfig {
        let mut c = self.origin.clone();
        self.active.save(&mut c.systems);
        c.scenario = self.scenario;
        c.playing = self.playing;
        c.speed = self.speed;
        c
    }

    /// The running system, for tests that look inside.
    #[doc(hidden)]
    pub fn system(&self) -> &dyn LiveSystem {
        self.active.as_ref()
    }
}
