//! The seam between the live shell and a system: what the [`crate::shell::Session`] asks of the
//! system it runs ([`LiveSystem`]), and the plain data a system publishes for its views
//! ([`SystemFrame`], carried by every [`super::Snapshot`]).
//!
//! The shell owns playback (play, pause, speed), the snapshot sequence, scenario switching and
//! the recovery from a panic; everything about the motion — the model, its cycle, its
//! controller, its history, its background jobs — is the system's. A system answers the
//! commands it understands and says [`Handled::NotMine`] to the others; the shell then tells
//! the user that the setting belongs to another scenario.

use std::any::Any;
use std::fmt::Debug;
use std::io::Write;
use std::sync::Arc;

use super::command::Command;
use super::snapshot::Status;
use super::system::Scenario;
use super::timeline::Timeline;

/// Whether a system took a command.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Handled {
    /// Applied (or refused with a status line of its own).
    Done,
    /// Not a command of this system.
    NotMine,
}

/// A system simulated in real time, owned by the worker's [`crate::shell::Session`].
///
/// Every method returns quickly (at most a frame's worth of work); anything longer runs on a
/// [`crate::live::BackgroundJob`] that [`Self::poll_jobs`] picks up.
pub trait LiveSystem: Send {
    /// What the system takes: its perturbation axes, weights and parameters (names, units,
    /// ranges). The shell checks every command against it; the panels are drawn from it.
    fn descriptor(&self) -> &'static Descriptor;
    /// The shell switched (back) to `scenario`, one of this system's menu entries (the compass
    /// with or without its hip-torque controller): restart on its cycle. By default a
    /// [`Self::reset`].
    fn enter(&mut self, scenario: Scenario) {
        let _ = scenario;
        self.reset();
    }
    /// A background job is making what the system will run (its plan): its views have
    /// nothing whole to draw yet. False by default.
    fn preparing(&self) -> bool {
        false
    }
    /// Whether this running system can show `scenario`, one of its system's menu entries
    /// (by [`Self::enter`]); false (a linkage of another file) has the shell save it and start
    /// the system anew on `scenario`. True by default.
    fn serves(&self, scenario: Scenario) -> bool {
        let _ = scenario;
        true
    }
    /// Applies a command of this system.
    fn apply(&mut self, cmd: &Command) -> Handled;
    /// Simulates `dt_s` seconds, recording history and events; a failure (a fall, a drop)
    /// stops the system and says why in its status.
    fn simulate(&mut self, dt_s: f64);
    /// "step": on to the next event (impact, contact reset) and stop just before its jump;
    /// from there, apply the jump and stop just after it.
    fn step_to_event(&mut self);
    /// Back to the cycle's start plus the configured perturbation.
    fn reset(&mut self);
    /// There is (or will be, once a background job is done) something to simulate, and it has
    /// not failed.
    fn can_run(&self) -> bool;
    /// The system's motion as the shell sees it (its [`crate::live::Player`]).
    fn playback(&self) -> &dyn Playback;
    /// The same, to change it.
    fn playback_mut(&mut self) -> &mut dyn Playback;
    /// Simulation time, s.
    fn t_s(&self) -> f64 {
        self.playback().t_s()
    }
    /// Takes the results of finished background jobs (waits for them with `block`); none by
    /// default.
    fn poll_jobs(&mut self, block: bool) {
        let _ = block;
    }
    /// True once after a background result arrived by itself (the worker then publishes a
    /// snapshot even while paused); never by default.
    fn take_news(&mut self) -> bool {
        false
    }
    /// The status line.
    fn status(&self) -> &Status {
        self.playback().status()
    }
    /// Replaces the status line.
    fn set_status(&mut self, status: Status) {
        self.playback_mut().say(status);
    }
    /// The plain data the views draw.
    fn frame(&self) -> Arc<dyn SystemFrame>;
    /// Writes this system's part of the configuration that recreates it.
    fn save(&self, config: &mut super::SystemConfigs);
    /// The recorded span the time scrubber offers ([`crate::live::Rewind`]).
    fn timeline(&self) -> Option<Timeline> {
        self.playback().timeline()
    }
    /// Goes back to the last checkpoint at or before `t_s` (strictly before with
    /// `strictly_before`): the motion state then, history included. False if there is none
    /// (or the system cannot rewind); the session then simulates on to `t_s`.
    fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool {
        self.playback_mut().rewind(t_s, strictly_before)
    }
    /// The basin of the running cycle computed in the app, once asked for
    /// ([`Command::ComputeBasin`]), and whether one is being computed; none by default.
    fn basin(&self) -> (Option<Arc<crate::methods::basin::BasinPicture>>, bool) {
        (None, false)
    }
    /// The user changed the motion now (a kick, a push, new gains, a parameter): the recorded
    /// future is no longer this motion's.
    fn branch(&mut self) {
        self.playback_mut().branch();
    }
}

/// A system's published state: plain data, read by its views through
/// [`super::Snapshot::frame`].
pub trait SystemFrame: Any + Send + Sync + Debug {
    /// Events (impacts, contact resets) since the last reset.
    fn events(&self) -> usize;
    /// The system has failed (fallen, dropped) and waits for a reset.
    fn stopped(&self) -> bool;
    /// The mechanism's named points (world frame, m): what the mechanism view draws, for the
    /// app's probe and the tests that check the pixels.
    fn named_points(&self) -> Vec<(String, [f64; 2])>;
    /// Writes the recent history as CSV (a header, then one row per sample).
    fn write_history_csv(&self, out: &mut dyn Write) -> std::io::Result<()>;
    /// The system's fields for the app's probe (an object merged into the probe's snapshot).
    fn probe(&self) -> serde_json::Value;
    /// For the downcast in [`super::Snapshot::frame`].
    fn as_any(&self) -> &dyn Any;
}

/// One named number a system takes: a perturbation component, a weight, a parameter.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Axis {
    /// Name as shown ("δq1", "Q on I").
    pub name: &'static str,
    /// Unit ("rad/s"; empty for weights).
    pub unit: &'static str,
    /// Smallest accepted value.
    pub min: f64,
    /// Largest accepted value.
    pub max: f64,
    /// A sensible increment for a drag or a key press.
    pub step: f64,
}

impl Axis {
    /// A perturbation component in −`max`..`max`.
    pub const fn symmetric(name: &'static str, unit: &'static str, max: f64, step: f64) -> Self {
        Self {
            name,
            unit,
            min: -max,
            max,
            step,
        }
    }

    /// An LQR weight in `min`..`max` (dimensionless; a log-scale slider in the panel).
    pub const fn weight(name: &'static str, min: f64, max: f64) -> Self {
        Self {
            name,
            unit: "",
            min,
            max,
            step: 0.0,
        }
    }

    /// "name (unit)", or the name alone without a unit.
    pub fn label(&self) -> String {
        if self.unit.is_empty() {
            self.name.to_string()
        } else {
            format!("{} ({})", self.name, self.unit)
        }
    }
}

/// What a system takes from the user, MuJoCo-style: the commands are checked against it and
/// the panel's controls are drawn from it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Descriptor {
    /// The registry's name of the system.
    pub id: &'static str,
    /// What a perturbation (added to the cycle's start at every reset) or a kick (added to the
    /// state now) is made of.
    pub perturbation: &'static [Axis],
    /// diag(Q) of the controller's LQR weights (empty without a controller).
    pub q: &'static [Axis],
    /// diag(R).
    pub r: &'static [Axis],
    /// Named parameters of [`super::Command::SetParameter`].
    pub parameters: &'static [Axis],
}

impl Descriptor {
    /// Checks `values` against `axes`: as many values as axes, each finite and in its range.
    /// The error names the first offending component.
    pub fn check(axes: &[Axis], values: &[f64]) -> Result<(), String> {
        if values.len() != axes.len() {
            return Err(format!(
                "{} values given, {} expected ({})",
                values.len(),
                axes.len(),
                axes.iter().map(|a| a.name).collect::<Vec<_>>().join(", ")
            ));
        }
        for (a, &v) in axes.iter().zip(values) {
            if !v.is_finite() {
                return Err(format!("{} = {v} is not a finite number", a.name));
            }
            if !(a.min..=a.max).contains(&v) {
                return Err(format!(
                    "{} = {v} {} is outside {}..{} {}",
                    a.name, a.unit, a.min, a.max, a.unit
                ));
            }
        }
        Ok(())
    }

    /// The parameter called `name`, if the system has one.
    pub fn parameter(&self, name: &str) -> Option<&'static Axis> {
        self.parameters.iter().find(|a| a.name == name)
    }
}

/// What the shell asks of a player, whatever its state size: the default answers of a
/// [`LiveSystem`] (time, status, timeline, rewind, branch).
pub trait Playback {
    /// Simulation time, s.
    fn t_s(&self) -> f64;
    /// The status line.
    fn status(&self) -> &Status;
    /// Replaces the status line.
    fn say(&mut self, status: Status);
    /// There is motion to play.
    fn running(&self) -> bool;
    /// The recorded span the scrubber offers.
    fn timeline(&self) -> Option<Timeline>;
    /// Back to a checkpoint (`Player::rewind`).
    fn rewind(&mut self, t_s: f64, strictly_before: bool) -> bool;
    /// The recorded future is dropped (`Player::branch`).
    fn branch(&mut self);
}
