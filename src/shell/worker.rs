//! The simulation worker thread.
//!
//! The worker owns a [`Session`]. The UI sends [`Command`]s through a bounded channel (never
//! blocking: a full queue is reported as [`WorkerError::Busy`]) and reads the newest
//! [`Snapshot`] from a one-place slot that every publication overwrites. Every snapshot carries
//! the whole view of the session, so a snapshot the UI never reads loses nothing, and the one
//! it reads is always the newest (a queue that drops what arrives when full would keep stale
//! snapshots after a stalled UI — e.g. the answer to "pause" lost, the window showing a running
//! walker until the next command). After publishing, the worker calls the [`Waker`] (the app
//! wakes its event loop with it).
//!
//! A panic inside the session is caught: the worker replaces the session with a fresh one at the
//! same slope and reports the panic in the status line. If the thread is gone anyway, the handle
//! says so with [`WorkerError::Gone`] and the UI can [`WorkerHandle::restart`] it.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::sync::mpsc::{Receiver, RecvTimeoutError, SyncSender, TrySendError};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::session::Session;
use crate::seam::{Command, SessionConfig, Snapshot};

/// Called by the worker after it publishes a snapshot.
pub type Waker = Arc<dyn Fn() + Send + Sync>;

/// Commands queued before the UI gets [`WorkerError::Busy`].
pub const COMMAND_QUEUE: usize = 64;
/// Tick of the real-time simulation.
pub const TICK: Duration = Duration::from_micros(16_667);

/// Why a command did not reach the worker.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum WorkerError {
    /// The command queue is full (the worker is busy).
    #[error("the simulation worker is busy; command dropped")]
    Busy,
    /// The worker thread has stopped.
    #[error("the simulation worker has stopped")]
    Gone,
}

/// The newest snapshot, written by the worker, taken by the UI.
#[derive(Default)]
struct Latest {
    slot: Mutex<Slot>,
    changed: Condvar,
}

#[derive(Default)]
struct Slot {
    /// Published and not taken yet.
    snapshot: Option<Snapshot>,
    /// The worker thread has ended.
    closed: bool,
}

impl Latest {
    fn lock(&self) -> MutexGuard<'_, Slot> {
        // A panic while holding the lock leaves a valid slot (an assignment): go on.
        self.slot.lock().unwrap_or_else(|e| e.into_inner())
    }

    fn publish(&self, snap: Snapshot) {
        self.lock().snapshot = Some(snap);
        self.changed.notify_all();
    }
}

/// Marks the slot closed when the worker thread ends, however it ends.
struct CloseOnDrop(Arc<Latest>);

impl Drop for CloseOnDrop {
    fn drop(&mut self) {
        self.0.lock().closed = true;
        self.0.changed.notify_all();
    }
}

/// The UI's end of the worker.
pub struct WorkerHandle {
    commands: SyncSender<Command>,
    latest: Arc<Latest>,
    thread: Option<JoinHandle<()>>,
    config: SessionConfig,
    waker: Waker,
}

impl WorkerHandle {
    /// Starts the worker thread ("orbitscope-sim").
    pub fn spawn(config: SessionConfig, waker: Waker) -> std::io::Result<Self> {
        let (cmd_tx, cmd_rx) = std::sync::mpsc::sync_channel(COMMAND_QUEUE);
        let latest = Arc::new(Latest::default());
        let (w, l) = (waker.clone(), latest.clone());
        let start = config.clone();
        let thread = std::thread::Builder::new()
            .name("orbitscope-sim".into())
            .spawn(move || {
                let _close = CloseOnDrop(l.clone());
                run(start, cmd_rx, &l, w)
            })?;
        Ok(Self {
            commands: cmd_tx,
            latest,
            thread: Some(thread),
            config,
            waker,
        })
    }

    /// Queues a command without blocking.
    pub fn send(&self, cmd: Command) -> Result<(), WorkerError> {
        self.commands.try_send(cmd).map_err(|e| match e {
            TrySendError::Full(_) => WorkerError::Busy,
            TrySendError::Disconnected(_) => WorkerError::Gone,
        })
    }

    /// The newest snapshot published since the last call, if any.
    pub fn latest(&self) -> Result<Option<Snapshot>, WorkerError> {
        let mut slot = self.latest.lock();
        match slot.snapshot.take() {
            Some(s) => Ok(Some(s)),
            None if slot.closed => Err(WorkerError::Gone),
            None => Ok(None),
        }
    }

    /// Waits up to `timeout` for a newest snapshot satisfying `pred` (for tests and the
    /// offscreen capture); snapshots that do not satisfy it are consumed, and snapshots
    /// overwritten before this looked are not seen (wait for states that last).
    pub fn wait_for(
        &self,
        timeout: Duration,
        mut pred: impl FnMut(&Snapshot) -> bool,
    ) -> Result<Option<Snapshot>, WorkerError> {
        let deadline = Instant::now() + timeout;
        let mut slot = self.latest.lock();
        loop {
            if let Some(s) = slot.snapshot.take() {
                if pred(&s) {
                    return Ok(Some(s));
                }
                continue;
            }
            if slot.closed {
                return Err(WorkerError::Gone);
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                return Ok(None);
            }
            slot = self
                .latest
                .changed
                .wait_timeout(slot, left)
                .map(|(g, _)| g)
                .unwrap_or_else(|e| e.into_inner().0);
        }
    }

    /// True while the thread runs.
    pub fn is_alive(&self) -> bool {
        self.thread.as_ref().is_some_and(|t| !t.is_finished())
    }

    /// Replaces a stopped (or running) worker by a fresh one with the starting configuration.
    pub fn restart(&mut self) -> std::io::Result<()> {
        let fresh = Self::spawn(self.config.clone(), self.waker.clone())?;
        let old = std::mem::replace(self, fresh);
        drop(old);
        Ok(())
    }
}

impl Drop for WorkerHandle {
    fn drop(&mut self) {
        let _ = self.commands.try_send(Command::Shutdown);
        if let Some(t) = self.thread.take() {
            // The worker checks its queue at least every tick.
            let _ = t.join();
        }
    }
}

fn panic_message(p: &(dyn std::any::Any + Send)) -> String {
    if let Some(s) = p.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = p.downcast_ref::<String>() {
        s.clone()
    } else {
        "panic".to_string()
    }
}

fn run(config: SessionConfig, commands: Receiver<Command>, latest: &Latest, waker: Waker) {
    let mut session = match catch_unwind(|| Session::new(config.clone())) {
        Ok(s) => s,
        Err(p) => Session::recovered(config, &panic_message(p.as_ref())),
    };
    // (The UI's end going away shows as a disconnected command channel.)
    let publish = |session: &mut Session| {
        latest.publish(session.snapshot());
        waker();
    };
    publish(&mut session);
    let mut last_tick = Instant::now();
    loop {
        let next_tick = last_tick + TICK;
        match commands.recv_timeout(next_tick.saturating_duration_since(Instant::now())) {
            Ok(Command::Shutdown) | Err(RecvTimeoutError::Disconnected) => return,
            Ok(first) => {
                // Take everything that is queued and coalesce bursts (a slider drag sends a
                // command per frame): only the last of a run of the same setting is applied.
                let mut batch = vec![first];
                while let Ok(c) = commands.try_recv() {
                    batch.push(c);
                }
                let shutdown = batch.iter().any(|c| matches!(c, Command::Shutdown));
                for cmd in coalesce(batch) {
                    if matches!(cmd, Command::Shutdown) {
                        continue;
                    }
                    let cfg = session.config();
                    if let Err(p) = catch_unwind(AssertUnwindSafe(|| session.apply(cmd))) {
                        session = Session::recovered(cfg, &panic_message(p.as_ref()));
                    }
                }
                if shutdown {
                    return;
                }
                // Answer at once: the UI shows the effect of a command in its next frame.
                publish(&mut session);
            }
            Err(RecvTimeoutError::Timeout) => {}
        }
        let now = Instant::now();
        if now >= next_tick {
            let dt = (now - last_tick).as_secs_f64();
            last_tick = now;
            let cfg = session.config();
            let playing = cfg.playing;
            if let Err(p) = catch_unwind(AssertUnwindSafe(|| session.advance(dt))) {
                session = Session::recovered(cfg, &panic_message(p.as_ref()));
            }
            if playing || session.take_news() {
                publish(&mut session);
            }
        }
    }
}

/// Drops every command that a later command of the same setting in the batch overrides
/// (slope, gains, speed, perturbation, controller switch, one named parameter, the diagram
/// request, a scrubbed instant); everything else keeps its order.
pub fn coalesce(batch: Vec<Command>) -> Vec<Command> {
    let key = |c: &Command| -> Option<(u8, &'static str)> {
        match c {
            Command::SetSlope { .. } => Some((0, "")),
            Command::SetGains { .. } => Some((1, "")),
            Command::SetSpeed(_) => Some((2, "")),
            Command::SetPerturbation { .. } => Some((3, "")),
            Command::SetController(_) => Some((4, "")),
            Command::SetParameter { name, .. } => Some((5, name)),
            Command::ComputeDiagram { .. } => Some((7, "")),
            Command::ComputeBasin { .. } => Some((8, "")),
            Command::Seek { .. } => Some((9, "")),
            Command::ComputeLinearization => Some((10, "")),
            _ => None,
        }
    };
    let mut out: Vec<Command> = Vec::with_capacity(batch.len());
    for c in batch {
        if let Some(k) = key(&c) {
            // A later setting replaces an earlier one only if nothing else came between them
            // (a Reset after a SetSlope must see that slope).
            if let Some(last) = out.last()
                && key(last) == Some(k)
            {
                out.pop();
            }
        }
        out.push(c);
    }
    out
}
