//! A live system in two parts: its [`Driver`] — what is the system's own (its model, cycle,
//! controller, background jobs, the frame it publishes, the commands only it takes) — and
//! [`Live`], which answers the shell's [`LiveSystem`] for every driver alike: it plays the
//! driver's plant on the driver's [`Player`] (simulate, "step", kick), resets, says whether
//! there is anything to run and tells the shell when a background result arrived.

use std::sync::Arc;

use super::job::{BasinJob, BasinWork};
use super::player::{Plant, Player};
use crate::seam::{
    Command, Descriptor, Handled, LiveSystem, Playback, Scenario, Status, SystemConfigs,
    SystemFrame,
};

/// The player of a driver.
pub type PlayerOf<D, const N: usize> = Player<N, <D as Driver<N>>::Sample, <D as Driver<N>>::Trail>;

/// A driver's motion and the plant that plays it (or why there is none), from [`Driver::split`].
pub type Parts<'a, D, const N: usize> = (
    &'a mut PlayerOf<D, N>,
    Result<<D as Driver<N>>::Plant<'a>, &'static str>,
);

/// What a system supplies to run live under [`Live`] (state size `N`).
pub trait Driver<const N: usize>: Send {
    /// A history sample.
    type Sample: Clone + std::fmt::Debug + Send;
    /// The system's own part of the motion.
    type Trail: Clone + std::fmt::Debug + Send;
    /// What the player plays: the field, the jumps, the words (borrowing the driver).
    type Plant<'a>: Plant<N, Sample = Self::Sample, Trail = Self::Trail>
    where
        Self: 'a;
    /// What the system takes (perturbation axes, weights, parameters).
    fn descriptor(&self) -> &'static Descriptor;
    /// The motion.
    fn player(&self) -> &PlayerOf<Self, N>;
    /// The motion, to change it.
    fn player_mut(&mut self) -> &mut PlayerOf<Self, N> {
        self.split().0
    }
    /// The motion and the plant that plays it; while there is none (no cycle yet, no model),
    /// why not, completing "nothing to kick: …".
    fn split(&mut self) -> Parts<'_, Self, N>;
    /// There is a plant to play (what [`Self::split`] would give).
    fn ready(&self) -> bool {
        true
    }
    /// A background job will give the system something to run (its plan).
    fn preparing(&self) -> bool {
        false
    }
    /// The commands only this system takes (a kick is [`Live`]'s).
    fn apply(&mut self, cmd: &Command) -> Handled;
    /// Back to the cycle's start plus the configured perturbation, history cleared (its
    /// status may say where it starts).
    fn restart(&mut self);
    /// The status a reset by the user shows after [`Self::restart`] (none: restart's own).
    fn reset_status(&self) -> Option<Status> {
        None
    }
    /// The shell switched (back) to `scenario`, one of the system's menu entries: true when
    /// the driver restarted itself on it; false (the default) asks for a reset.
    fn enter(&mut self, scenario: Scenario) -> bool {
        let _ = scenario;
        false
    }
    /// Whether the driver can show `scenario` ([`LiveSystem::serves`]); true by default.
    fn serves(&self, scenario: Scenario) -> bool {
        let _ = scenario;
        true
    }
    /// Takes the results of finished background jobs (waits for them with `block`): true
    /// when one arrived.
    fn poll_jobs(&mut self, block: bool) -> bool {
        let _ = block;
        false
    }
    /// The basin of the running cycle on `grid` starts a side that the app computes
    /// ([`Command::ComputeBasin`], run by [`Live`] on a thread of its own): what it is of and
    /// the work ([`BasinWork::of_returns`] for a system's return map); the error completes
    /// "basin not computed: …". None by default.
    fn basin(&self, grid: usize) -> Result<BasinWork, String> {
        let _ = grid;
        Err("this system's app computes no basin".into())
    }
    /// The plain data the views draw.
    fn frame(&self) -> Arc<dyn SystemFrame>;
    /// Writes the configuration that recreates the system.
    fn save(&self, configs: &mut SystemConfigs);
}

/// A driver run live: the one [`LiveSystem`] of every system.
pub struct Live<D, const N: usize> {
    driver: D,
    /// A background result arrived by itself since the last [`LiveSystem::take_news`].
    news: bool,
    /// The status its start ended with (once its plan arrived, where it plans): what a
    /// re-entry says again, as a fresh start would.
    started: Option<Status>,
    /// The basin of the driver's cycle, once asked for.
    basin: BasinJob,
}

impl<D, const N: usize> Live<D, N> {
    /// `driver`, run live.
    pub fn new(driver: D) -> Self
    where
        D: Driver<N>,
    {
        let mut live = Self {
            driver,
            news: false,
            started: None,
            basin: BasinJob::default(),
        };
        live.note_start();
        live
    }

    /// Keeps the status of a start that has finished (nothing left to plan).
    fn note_start(&mut self)
    where
        D: Driver<N>,
    {
        if self.started.is_none() && !self.driver.preparing() {
            self.started = Some(self.driver.player().now.status.clone());
        }
    }

    /// The driver.
    pub fn driver(&self) -> &D {
        &self.driver
    }
}

impl<const N: usize, D: Driver<N>> LiveSystem for Live<D, N> {
    fn descriptor(&self) -> &'static Descriptor {
        self.driver.descriptor()
    }

    /// A driver that started anew on `scenario` (a design, a plan) says so; else reset,
    /// with the status its start ended with.
    fn enter(&mut self, scenario: Scenario) {
        if self.driver.enter(scenario) {
            self.started = None;
            self.note_start();
        } else {
            self.driver.restart();
            if let Some(s) = self.started.clone() {
                self.driver.player_mut().say(s);
            }
        }
    }

    fn serves(&self, scenario: Scenario) -> bool {
        self.driver.serves(scenario)
    }

    fn preparing(&self) -> bool {
        self.driver.preparing()
    }

    /// A kick and a basin are [`Live`]'s, the other commands the driver's.
    fn apply(&mut self, cmd: &Command) -> Handled {
        match *cmd {
            Command::Kick { ref dx } => {
                let names = self.driver.descriptor().perturbation;
                match self.driver.split() {
                    (player, Ok(plant)) => player.kick(&plant, names, dx),
                    (player, Err(why)) => {
                        player.say(Status::warning(format!("nothing to kick: {why}")))
                    }
                }
            }
            Command::ComputeBasin { grid } => {
                let status = match self.driver.basin(grid) {
                    Ok(w) => self.basin.start(w.what, grid, w.work),
                    Err(e) => Status::error(format!("basin not computed: {e}")),
                };
                self.driver.player_mut().say(status);
            }
            _ => return self.driver.apply(cmd),
        }
        Handled::Done
    }

    fn simulate(&mut self, dt_s: f64) {
        // A plan that arrived meanwhile is played at once.
        self.poll_jobs(false);
        if let (player, Ok(plant)) = self.driver.split() {
            player.simulate(&plant, dt_s);
        }
    }

    fn step_to_event(&mut self) {
        self.poll_jobs(false);
        if let (player, Ok(plant)) = self.driver.split() {
            player.step(&plant);
        }
    }

    fn reset(&mut self) {
        self.driver.restart();
        if let Some(s) = self.driver.reset_status() {
            self.driver.player_mut().say(s);
        }
    }

    fn can_run(&self) -> bool {
        self.driver.preparing() || (self.driver.ready() && self.driver.player().running())
    }

    fn playback(&self) -> &dyn Playback {
        self.driver.player()
    }

    fn playback_mut(&mut self) -> &mut dyn Playback {
        self.driver.player_mut()
    }

    fn poll_jobs(&mut self, block: bool) {
        let basin = self
            .basin
            .poll(block)
            .map(|s| self.driver.player_mut().say(s));
        if self.driver.poll_jobs(block) | basin.is_some() {
            // Arrived by itself (not waited for): the worker publishes it even while paused.
            self.news |= !block;
            self.note_start();
        }
    }

    fn take_news(&mut self) -> bool {
        std::mem::take(&mut self.news)
    }

    fn frame(&self) -> Arc<dyn SystemFrame> {
        self.driver.frame()
    }

    fn basin(&self) -> (Option<Arc<crate::methods::basin::BasinPicture>>, bool) {
        (self.basin.picture.clone(), self.basin.pending())
    }

    fn save(&self, configs: &mut SystemConfigs) {
        self.driver.save(configs);
    }
}

/// A system that could not start (a file it cannot walk): stopped from the start, its status
/// says why, it shows a frame of its own and takes no command.
pub struct Unstarted {
    descriptor: &'static Descriptor,
    player: Player<1, (), ()>,
    frame: Arc<dyn SystemFrame>,
}

impl Unstarted {
    /// Stopped with the error `why`, showing `frame`.
    pub fn new(descriptor: &'static Descriptor, why: String, frame: Arc<dyn SystemFrame>) -> Self {
        let mut player = Player::new(crate::dynamics::SimOptions::default(), 1, 1.0, ());
        player.halt(Status::error(why));
        Self {
            descriptor,
            player,
            frame,
        }
    }
}

impl LiveSystem for Unstarted {
    fn descriptor(&self) -> &'static Descriptor {
        self.descriptor
    }
    fn apply(&mut self, _cmd: &Command) -> Handled {
        Handled::NotMine
    }
    fn simulate(&mut self, _dt_s: f64) {}
    fn step_to_event(&mut self) {}
    fn reset(&mut self) {}
    fn can_run(&self) -> bool {
        false
    }
    fn playback(&self) -> &dyn Playback {
        &self.player
    }
    fn playback_mut(&mut self) -> &mut dyn Playback {
        &mut self.player
    }
    fn frame(&self) -> Arc<dyn SystemFrame> {
        self.frame.clone()
    }
    /// Nothing is shown: any scenario is started anew (a file mended since, say).
    fn serves(&self, _scenario: Scenario) -> bool {
        false
    }
    fn save(&self, _configs: &mut SystemConfigs) {}
}
