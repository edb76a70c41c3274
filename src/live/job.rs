//! Work that takes longer than a frame, done on a named thread of its own while the worker
//! keeps answering: the bifurcation diagram, the devil stick's planning. One helper for all of
//! them — spawn, poll without blocking (or wait, for deterministic captures), and tell a
//! finished job from one whose thread died.

use std::sync::mpsc::{Receiver, RecvTimeoutError, TryRecvError};
use std::time::Duration;

/// A computation running on its own thread.
pub struct BackgroundJob<T> {
    rx: Receiver<T>,
    label: String,
}

/// What [`BackgroundJob::poll`] found.
#[derive(Debug, PartialEq)]
pub enum JobPoll<T> {
    /// Still running.
    Pending,
    /// Finished with this result.
    Done(T),
    /// The thread ended without a result (it panicked).
    Lost,
}

impl<T: Send + 'static> BackgroundJob<T> {
    /// Runs `work` on a thread named `thread_name`; `label` says what it computes (for status
    /// lines). Fails only when the thread cannot be started.
    pub fn spawn(
        thread_name: &str,
        label: impl Into<String>,
        work: impl FnOnce() -> T + Send + 'static,
    ) -> std::io::Result<Self> {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::Builder::new()
            .name(thread_name.into())
            .spawn(move || {
                // The receiver may be gone (the job was replaced): nothing to tell then.
                let _ = tx.send(work());
            })?;
        Ok(Self {
            rx,
            label: label.into(),
        })
    }
}

impl<T> BackgroundJob<T> {
    /// What the job computes.
    pub fn label(&self) -> &str {
        &self.label
    }

    /// The result if the job has finished; with `block`, waits for it.
    pub fn poll(&self, block: bool) -> JobPoll<T> {
        if block {
            return match self.rx.recv() {
                Ok(v) => JobPoll::Done(v),
                Err(_) => JobPoll::Lost,
            };
        }
        match self.rx.try_recv() {
            Ok(v) => JobPoll::Done(v),
            Err(TryRecvError::Empty) => JobPoll::Pending,
            Err(TryRecvError::Disconnected) => JobPoll::Lost,
        }
    }

    /// The result if the job finishes within `timeout`.
    pub fn wait(&self, timeout: Duration) -> JobPoll<T> {
        match self.rx.recv_timeout(timeout) {
            Ok(v) => JobPoll::Done(v),
            Err(RecvTimeoutError::Timeout) => JobPoll::Pending,
            Err(RecvTimeoutError::Disconnected) => JobPoll::Lost,
        }
    }
}

/// A job that may be running, whose result is a value or a one-line error: the slot every
/// live system keeps for each kind of background work (a plan, a diagram, a basin).
pub struct Job<T>(Option<BackgroundJob<Result<T, String>>>);

impl<T> Default for Job<T> {
    fn default() -> Self {
        Self(None)
    }
}

impl<T: Send + 'static> Job<T> {
    /// Starts `work` on a thread named `thread_name` (`label`: what it computes), replacing
    /// (and forgetting) a running one; the error says that its thread could not start.
    pub fn start(
        &mut self,
        thread_name: &str,
        label: impl Into<String>,
        work: impl FnOnce() -> Result<T, String> + Send + 'static,
    ) -> Result<(), String> {
        let job = BackgroundJob::spawn(thread_name, label, work)
            .map_err(|e| format!("cannot start its thread ({e})"))?;
        self.0 = Some(job);
        Ok(())
    }
}

impl<T> Job<T> {
    /// True while running.
    pub fn running(&self) -> bool {
        self.0.is_some()
    }

    /// What the running job computes.
    pub fn label(&self) -> Option<&str> {
        self.0.as_ref().map(BackgroundJob::label)
    }

    /// Forgets a running job (its result, when it comes, is dropped).
    pub fn forget(&mut self) {
        self.0 = None;
    }

    /// The result once the job has finished (waits for it with `block`), with its label;
    /// a thread that died without a result is the error "its thread stopped without a result
    /// (panic)". The slot is empty afterwards.
    pub fn take(&mut self, block: bool) -> Option<(String, Result<T, String>)> {
        let got = self.0.as_ref()?.poll(block);
        let result = match got {
            JobPoll::Pending => return None,
            JobPoll::Done(r) => r,
            JobPoll::Lost => Err("its thread stopped without a result (panic)".into()),
        };
        let label = self.0.take().map(|j| j.label).unwrap_or_default();
        Some((label, result))
    }
}

/// A basin the app computes: what it is of ("the gait at ψ = 2.865°") and the work, run on a
/// thread of its own by [`BasinJob::start`].
pub struct BasinWork {
    /// What the basin is of, completing "computing the basin of …".
    pub what: String,
    /// The work.
    pub work: Box<dyn FnOnce() -> Result<crate::methods::basin::BasinPicture, String> + Send>,
}

impl BasinWork {
    /// The basin of `returns` on its default slice, `grid` starts a side, each walked up to
    /// `max_returns` returns ([`crate::seam::basin::picture`]).
    pub fn of_returns(
        what: String,
        returns: Box<dyn crate::seam::Returns + Send>,
        grid: usize,
        max_returns: usize,
    ) -> Self {
        Self {
            what,
            work: Box::new(move || crate::seam::basin::picture(&*returns, grid, max_returns)),
        }
    }
}

/// A basin computed on its own thread for a system's bottom-right view: the job, and what the
/// views show meanwhile and after.
#[derive(Default)]
pub struct BasinJob {
    job: Job<crate::methods::basin::BasinPicture>,
    /// The last basin computed.
    pub picture: Option<std::sync::Arc<crate::methods::basin::BasinPicture>>,
}

/// Largest basin grid the app computes (64² starts of the devil stick take 13 s on 2 cores).
pub const MAX_APP_BASIN_GRID: usize = 256;

impl BasinJob {
    /// Starts `work` (the basin of `what`, "the gait at ψ = 2.865°") unless one is running;
    /// returns the status to show.
    pub fn start(
        &mut self,
        what: String,
        grid: usize,
        work: impl FnOnce() -> Result<crate::methods::basin::BasinPicture, String> + Send + 'static,
    ) -> crate::seam::Status {
        if !(2..=MAX_APP_BASIN_GRID).contains(&grid) {
            return crate::seam::Status::error(format!(
                "basin not computed: the grid must be 2..={MAX_APP_BASIN_GRID} cells per side (got {grid})"
            ));
        }
        if self.job.running() {
            return crate::seam::Status::warning("a basin is being computed already");
        }
        match self.job.start("orbitscope-basin", what.clone(), work) {
            Ok(()) => crate::seam::Status::info(format!(
                "computing the basin of {what} ({grid}×{grid} starts)…"
            )),
            Err(e) => crate::seam::Status::error(format!("basin not computed: {e}")),
        }
    }

    /// True while computing.
    pub fn pending(&self) -> bool {
        self.job.running()
    }

    /// Takes a finished basin (waits with `block`); returns the status to show when one
    /// arrived or failed.
    pub fn poll(&mut self, block: bool) -> Option<crate::seam::Status> {
        let (what, got) = self.job.take(block)?;
        Some(match got {
            Ok(p) => {
                let [c, per, f, u] = p.counts;
                let n = (c + per + f + u).max(1) as f64;
                let s = crate::seam::Status::info(format!(
                    "basin of {what}: converged {:.1} %, another attractor (periodic, or at rest) {:.1} %, failed {:.1} %, undecided {:.1} % ({:.1} s)",
                    100.0 * c as f64 / n,
                    100.0 * per as f64 / n,
                    100.0 * f as f64 / n,
                    100.0 * u as f64 / n,
                    p.seconds
                ));
                self.picture = Some(std::sync::Arc::new(p));
                s
            }
            Err(e) => crate::seam::Status::error(format!("basin not computed: {e}")),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_job_reports_its_result_and_a_panicking_one_is_lost() {
        let job = BackgroundJob::spawn("test-job", "two", || 1 + 1).unwrap();
        assert_eq!(job.label(), "two");
        assert_eq!(job.wait(Duration::from_secs(10)), JobPoll::Done(2));
        let slow = BackgroundJob::spawn("test-slow", "slow", || {
            std::thread::sleep(Duration::from_millis(200));
            3
        })
        .unwrap();
        assert_eq!(slow.poll(false), JobPoll::Pending);
        assert_eq!(slow.poll(true), JobPoll::Done(3));
        let lost =
            BackgroundJob::<i32>::spawn("test-panic", "panics", || panic!("on purpose")).unwrap();
        assert_eq!(lost.poll(true), JobPoll::Lost);
    }
}
