//! `orbitscope._native`: orbitscope's engine for Python. The bindings are thin and name no
//! system: a [`Scenario`] is a loaded scenario file (a built-in, a path or TOML text), and
//! every call goes through the seam every system implements — its named numbers
//! (`System::params`), its cycle (`System::cycle`), its return map (`System::returns`) — and
//! through the generic methods above it (the walk of returns, the basin of a slice, the sweep
//! over a named number), the same code the command line runs. Long calls run on a thread of
//! their own with the GIL released; Ctrl-C stops them.

use std::panic::AssertUnwindSafe;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{RecvTimeoutError, Sender};
use std::sync::{Arc, Mutex, PoisonError};
use std::time::Duration;

use numpy::ndarray::{Array2, Array3};
use numpy::{Complex64, IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use orbitscope::methods::basin::{Fate, SliceFates, classify_rows};
use orbitscope::param_sweep::{ParamRange, ParamSweep, sweep_until};
use orbitscope::seam::basin::classify_offset;
use orbitscope::seam::cycle::{ReturnWalk, TracedWalk, offset_start, walk, walk_traced};
use orbitscope::seam::{Cycle as CoreCycle, LoadedScenario, Returns};
use orbitscope::verbs::basin::returns_slice;

pyo3::create_exception!(
    orbitscope,
    OrbitscopeError,
    PyValueError,
    "An error of orbitscope: a bad scenario, name or value, or a method that found no answer. The message is the command line's one line."
);

/// The error of a one-line message.
fn error(e: impl std::fmt::Display) -> PyErr {
    OrbitscopeError::new_err(e.to_string())
}

/// How often a long call looks for Ctrl-C.
const SIGNAL_POLL: Duration = Duration::from_millis(50);

/// How long a caller, and an idle thread of the bindings, poll their channel before they
/// sleep on it: a short call's answer, and the next call in a loop, are then taken without
/// waking a sleeping thread (tens of µs on a virtual machine).
const SPIN: Duration = Duration::from_millis(1);

/// The message on `rx`, polled for up to [`SPIN`] and then waited for up to `timeout` (or for
/// ever).
fn receive<T>(
    rx: &std::sync::mpsc::Receiver<T>,
    timeout: Option<Duration>,
) -> Result<T, RecvTimeoutError> {
    let started = std::time::Instant::now();
    while started.elapsed() < SPIN {
        match rx.try_recv() {
            Ok(v) => return Ok(v),
            Err(std::sync::mpsc::TryRecvError::Disconnected) => {
                return Err(RecvTimeoutError::Disconnected);
            }
            Err(std::sync::mpsc::TryRecvError::Empty) => std::hint::spin_loop(),
        }
    }
    match timeout {
        Some(t) => rx.recv_timeout(t),
        None => rx.recv().map_err(|_| RecvTimeoutError::Disconnected),
    }
}

/// Work for a thread of the bindings' own.
type Job = Box<dyn FnOnce() + Send>;

/// The bindings' idle threads, each waiting for a job on its channel: a call reuses one (a
/// thread is started only when every one is busy), so that a short call does not pay for a
/// thread's start.
static IDLE: Mutex<Vec<Sender<Job>>> = Mutex::new(Vec::new());

/// Runs `job` on an idle thread of the bindings, or on a new one.
fn run_on_worker(job: Job) -> std::io::Result<()> {
    let idle = IDLE.lock().unwrap_or_else(PoisonError::into_inner).pop();
    let job = match idle {
        Some(tx) => match tx.send(job) {
            Ok(()) => return Ok(()),
            Err(back) => back.0,
        },
        None => job,
    };
    let (tx, rx) = std::sync::mpsc::channel::<Job>();
    std::thread::Builder::new()
        .name("orbitscope-call".into())
        .spawn(move || {
            let mut next = Some(job);
            while let Some(job) = next.take() {
                job();
                IDLE.lock()
                    .unwrap_or_else(PoisonError::into_inner)
                    .push(tx.clone());
                next = receive(&rx, None).ok();
            }
        })
        .map(|_| ())
}

/// Runs `work` on a thread of the bindings with the GIL released, looking for Ctrl-C
/// meanwhile: on one, `work`'s stop flag is set, its end is waited for and the
/// KeyboardInterrupt raised.
fn interruptible<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> Result<T, String> + Send + 'static,
) -> PyResult<T> {
    let stop = Arc::new(AtomicBool::new(false));
    let (tx, rx) = std::sync::mpsc::channel();
    let flag = Arc::clone(&stop);
    run_on_worker(Box::new(move || {
        let got = std::panic::catch_unwind(AssertUnwindSafe(|| work(&flag)));
        let _ = tx.send(got);
    }))
    .map_err(|e| error(format!("could not start a thread: {e}")))?;
    let rx = Mutex::new(rx);
    let wait = |timeout: Option<Duration>| {
        receive(&rx.lock().unwrap_or_else(PoisonError::into_inner), timeout)
    };
    loop {
        match py.detach(|| wait(Some(SIGNAL_POLL))) {
            Ok(Ok(got)) => return got.map_err(error),
            Ok(Err(_)) | Err(RecvTimeoutError::Disconnected) => {
                return Err(error("internal error: the computation panicked"));
            }
            Err(RecvTimeoutError::Timeout) => {
                if let Err(interrupt) = py.check_signals() {
                    stop.store(true, Ordering::Relaxed);
                    let _ = py.detach(|| wait(None));
                    return Err(interrupt);
                }
            }
        }
    }
}

/// The return map of `sc`, or why there is none.
fn returns_of(sc: &LoadedScenario) -> Result<Box<dyn Returns>, String> {
    match sc.system.returns(sc.kind, &sc.systems) {
        None => Err(format!(
            "{} scenarios have no return map to walk",
            sc.kind.name()
        )),
        Some(r) => r.map_err(|e| format!("{}: {e}", sc.source)),
    }
}

/// A return map that gives up once `stop` is set: every return after it fails, so that a walk
/// or a basin stops within one return of a Ctrl-C (its result is then dropped).
struct Stoppable<'a> {
    inner: &'a dyn Returns,
    stop: &'a AtomicBool,
}

impl Returns for Stoppable<'_> {
    fn coords(&self) -> Vec<String> {
        self.inner.coords()
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.inner.fixed_point()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        self.inner.default_slice()
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        if self.stop.load(Ordering::Relaxed) {
            return None;
        }
        self.inner.step(z)
    }
    /// The inner map's tolerance is set before it is wrapped (a borrowed map is not changed).
    fn set_tol(&mut self, _tol: f64) {}
    fn classify(&self, z0: &[f64], max_returns: usize) -> Option<Fate> {
        // A stopped basin's cells fail at once (the result is dropped).
        if self.stop.load(Ordering::Relaxed) {
            return Some(Fate::Fell(1));
        }
        self.inner.classify(z0, max_returns)
    }
    fn words(&self) -> orbitscope::methods::basin::FateWords {
        self.inner.words()
    }
    fn period_and_radius(&self) -> (f64, f64) {
        self.inner.period_and_radius()
    }
    fn what(&self) -> &'static str {
        self.inner.what()
    }
}

/// The names of the built-in scenarios, in menu order.
#[pyfunction]
fn scenarios() -> Vec<&'static str> {
    orbitscope::registry::builtins()
        .map(|b| b.scenario.name())
        .collect()
}

/// Loads a scenario: a built-in by name (see `scenarios()`), a TOML file by path, or TOML
/// text given as `toml=`.
#[pyfunction]
#[pyo3(signature = (name = None, *, toml = None))]
fn load(name: Option<&str>, toml: Option<&str>) -> PyResult<Scenario> {
    let sc = match (name, toml) {
        (Some(n), None) => orbitscope::scenario::load(n).map_err(error)?,
        (None, Some(text)) => orbitscope::scenario::parse("<toml>", text).map_err(error)?,
        (Some(_), Some(_)) => return Err(error("load takes a name or path, or toml=, not both")),
        (None, None) => {
            return Err(error(format!(
                "load needs a built-in name ({}), a path or toml=",
                orbitscope::scenario::builtin_names()
            )));
        }
    };
    Ok(Scenario { sc })
}

/// A loaded scenario: one system configured by one file.
#[pyclass(frozen, module = "orbitscope")]
struct Scenario {
    sc: LoadedScenario,
}

#[pymethods]
impl Scenario {
    /// The scenario's kind (its menu entry): "compass", "devil-stick", "rimless-wheel", …
    #[getter]
    fn kind(&self) -> &'static str {
        self.sc.kind.name()
    }

    /// The registered system that serves it.
    #[getter]
    fn system(&self) -> &'static str {
        self.sc.system.id()
    }

    /// Where it came from: the built-in's name, the path, or "<toml>".
    #[getter]
    fn source(&self) -> &str {
        &self.sc.source
    }

    /// The file's free text.
    #[getter]
    fn description(&self) -> &str {
        &self.sc.description
    }

    /// The scenario's named numbers as its file names them ("walker.slope_rad": 0.0525, …).
    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for (name, v) in self.sc.system.params(self.sc.kind, &self.sc.systems) {
            d.set_item(name, v)?;
        }
        Ok(d)
    }

    /// This scenario with some of its named numbers set (the others kept); an unknown name or
    /// a value the system refuses raises, naming what is allowed.
    fn with_params(&self, values: &Bound<'_, PyDict>) -> PyResult<Scenario> {
        let mut pairs: Vec<(String, f64)> = Vec::new();
        for (k, v) in values.iter() {
            let name: String = k.extract()?;
            let value: f64 = v
                .extract()
                .map_err(|_| error(format!("{name} must be a number, got {v}")))?;
            pairs.push((name, value));
        }
        let refs: Vec<(&str, f64)> = pairs.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let mut sc = self.sc.clone();
        sc.system
            .set_params(sc.kind, &refs, &mut sc.systems)
            .map_err(error)?;
        Ok(Scenario { sc })
    }

    /// The scenario's periodic cycle, found by the system's own method (Newton shooting, the
    /// planner and the controller's design): the same numbers as `orbitscope sweep --param`'s
    /// and the generic `analyze --json`.
    fn cycle(&self, py: Python<'_>) -> PyResult<Cycle> {
        let sc = self.sc.clone();
        interruptible(py, move |_| {
            let started = std::time::Instant::now();
            match sc.system.cycle(sc.kind, &sc.systems) {
                None => Err(format!("{} scenarios report no cycle", sc.kind.name())),
                Some(c) => c
                    .map(|c| (c, started.elapsed().as_secs_f64()))
                    .map_err(|e| format!("{}: {e}", sc.source)),
            }
        })
        .map(|(c, seconds)| Cycle {
            c,
            seconds,
            sc: Some(self.sc.clone()),
        })
    }

    /// The hybrid transverse LQR designed on the scenario's cycle: `Q` (one weight per
    /// transverse coordinate, also at the jump) and `R` (one per input) are the diagonals; the
    /// scenario's own weights where not given. Where the system has no input to design for
    /// (a passive walker without a motor, the ball), an error says so.
    #[pyo3(name = "lqr", signature = (q = None, r = None))]
    fn lqr_py(&self, py: Python<'_>, q: Option<Vec<f64>>, r: Option<Vec<f64>>) -> PyResult<Lqr> {
        let sc = self.sc.clone();
        let ask = orbitscope::seam::LqrAsk { q, r };
        interruptible(py, move |_| {
            match sc.system.lqr(sc.kind, &sc.systems, &ask) {
                None => Err(format!(
                    "{} scenarios have no input to design a transverse LQR for",
                    sc.kind.name()
                )),
                Some(l) => l.map_err(|e| format!("{}: {e}", sc.source)),
            }
        })
        .map(|l| Lqr { l })
    }

    /// Walks the return map `steps` times from the cycle's point on its section plus
    /// `perturb` (offsets by the section's coordinate names, e.g. {"dq1": 0.05}); a start that
    /// fails (a fall) ends the walk early (`failed_at`). Each return is integrated to `tol`
    /// (relative and absolute; the system's own, what its basin uses, without). The motion
    /// between the points (`t`, `x`, `events`) is sampled at the integrator's steps, or every
    /// `dt` seconds from each return's start (the integrator's dense output: the same walk);
    /// it is kept up to 2 million samples (`motion=None`: a longer walk keeps its points
    /// only; `motion=True`: an error instead; `motion=False`: never kept).
    #[pyo3(signature = (steps, perturb = None, tol = None, dt = None, motion = None))]
    fn simulate(
        &self,
        py: Python<'_>,
        steps: usize,
        perturb: Option<&Bound<'_, PyDict>>,
        tol: Option<f64>,
        dt: Option<f64>,
        motion: Option<bool>,
    ) -> PyResult<Walk> {
        let tol = tol.map(check_tol).transpose().map_err(error)?;
        if let Some(dt) = dt
            && !(dt.is_finite() && (1e-6..=10.0).contains(&dt))
        {
            return Err(error(format!("dt must be in [1e-6, 10] s, got {dt}")));
        }
        if !(1..=orbitscope::verbs::MAX_STEPS as usize).contains(&steps) {
            return Err(error(format!(
                "steps must be 1..={}, got {steps}",
                orbitscope::verbs::MAX_STEPS
            )));
        }
        let mut offsets = Vec::new();
        if let Some(d) = perturb {
            for (k, v) in d.iter() {
                let name: String = k.extract()?;
                let value: f64 = v
                    .extract()
                    .map_err(|_| error(format!("perturb: {name} must be a number, got {v}")))?;
                offsets.push((name, value));
            }
        }
        let sc = self.sc.clone();
        interruptible(py, move |stop| {
            let mut r = returns_of(&sc)?;
            if let Some(tol) = tol {
                r.set_tol(tol);
            }
            let z0 = offset_start(&*r, "perturb", &offsets)?;
            let traced = match motion {
                Some(false) => Err("the motion was not asked for (motion=False)".to_string()),
                _ => walk_traced(&*r, z0.clone(), steps, dt, MOTION_SAMPLES, stop),
            };
            let walked = match traced {
                Ok(m) => Ok(m),
                Err(why) if motion == Some(true) => return Err(why),
                Err(why) => Err((walk(&*r, z0, steps, stop), why)),
            };
            Ok(Walk {
                coords: r.coords(),
                fixed_point: r.fixed_point(),
                walked,
            })
        })
    }

    /// Follows the cycle over the named number `name` taking `values` (in order): each
    /// value solved by the system's method, the stability changes located by bisection.
    fn sweep(&self, py: Python<'_>, name: &str, values: Vec<f64>) -> PyResult<Sweep> {
        let range = ParamRange {
            name: name.to_string(),
            values,
        };
        let sc = self.sc.clone();
        interruptible(py, move |stop| {
            sweep_until(&sc, &range, stop).map_err(|e| format!("{e:#}"))
        })
        .map(|s| Sweep { s })
    }

    /// Classifies the starts of a slice of the section through the cycle's point: `grid`
    /// starts a side along the coordinates `axes` (names; the system's default without) over
    /// ± `half_range`, each walked up to `max_steps` returns.
    #[pyo3(signature = (grid = 64, max_steps = 50, axes = None, half_range = None))]
    fn basin(
        &self,
        py: Python<'_>,
        grid: usize,
        max_steps: usize,
        axes: Option<[String; 2]>,
        half_range: Option<[f64; 2]>,
    ) -> PyResult<Basin> {
        if !(1..=1024).contains(&grid) {
            return Err(error(format!("grid must be 1..=1024, got {grid}")));
        }
        if !(1..=orbitscope::verbs::MAX_RETURNS as usize).contains(&max_steps) {
            return Err(error(format!(
                "max_steps must be 1..={}, got {max_steps}",
                orbitscope::verbs::MAX_RETURNS
            )));
        }
        if let Some(h) = half_range
            && !h.iter().all(|v| v.is_finite() && *v > 0.0 && *v <= 20.0)
        {
            return Err(error(format!(
                "half_range must be two numbers in (0, 20], got {h:?}"
            )));
        }
        let sc = self.sc.clone();
        interruptible(py, move |stop| {
            let r = returns_of(&sc)?;
            let slice = returns_slice(&*r, axes.as_ref().map(|a| &a[..]), half_range, grid)
                .map_err(|e| format!("{e:#}"))?;
            let z_star = r.fixed_point();
            let (xs, ys) = (slice.offsets(0), slice.offsets(1));
            let started = std::time::Instant::now();
            let all: Vec<usize> = (0..grid).collect();
            let stoppable = Stoppable { inner: &*r, stop };
            let rows = classify_rows(&all, &xs, &ys, &|| {}, |dx, dy| {
                classify_offset(&stoppable, &z_star, slice.axes, [dx, dy], max_steps)
            });
            if stop.load(Ordering::Relaxed) {
                return Err("the basin was stopped".into());
            }
            let coords = r.coords();
            Ok(Basin {
                fates: SliceFates::of_rows(&slice, rows),
                axes: [coords[slice.axes[0]].clone(), coords[slice.axes[1]].clone()],
                fixed_point: z_star,
                coords,
                seconds: started.elapsed().as_secs_f64(),
            })
        })
    }

    fn __repr__(&self) -> String {
        let params: Vec<String> = self
            .sc
            .system
            .params(self.sc.kind, &self.sc.systems)
            .iter()
            .map(|(n, v)| format!("{n:?}: {v}"))
            .collect();
        format!(
            "<orbitscope.Scenario {:?} (kind {:?}) params={{{}}}>",
            self.sc.source,
            self.sc.kind.name(),
            params.join(", ")
        )
    }
}

/// A periodic cycle as its system's method found it.
#[pyclass(frozen, module = "orbitscope")]
struct Cycle {
    c: CoreCycle,
    /// Wall time of the system's method, s (NaN where the cycle came with a sweep).
    seconds: f64,
    /// The scenario it is of (none for a sweep's cycles): what the differences route walks.
    sc: Option<LoadedScenario>,
}

/// The relative step of the differences route's central differences.
const DIFFERENCES_STEP: f64 = 1e-5;
/// The integration tolerance of the differences route's returns.
const DIFFERENCES_TOL: f64 = 1e-12;

/// Checks an integration tolerance asked for.
fn check_tol(tol: f64) -> Result<f64, String> {
    if tol.is_finite() && (1e-14..=1e-3).contains(&tol) {
        Ok(tol)
    } else {
        Err(format!("tol must be in [1e-14, 1e-3], got {tol}"))
    }
}

impl Cycle {
    /// The return map's Jacobian at z* by central differences (relative step `h_rel`).
    fn differences(&self, py: Python<'_>, h_rel: f64, tol: f64) -> PyResult<Vec<Vec<f64>>> {
        let Some(sc) = self.sc.clone() else {
            return Err(error(
                "a sweep's cycle has no scenario of its own to walk: load the scenario at that value (with_params) and ask its cycle()",
            ));
        };
        if !(h_rel.is_finite() && h_rel > 0.0 && h_rel <= 0.1) {
            return Err(error(format!("h_rel must be in (0, 0.1], got {h_rel}")));
        }
        let tol = check_tol(tol).map_err(error)?;
        interruptible(py, move |_| {
            let mut r = returns_of(&sc)?;
            r.set_tol(tol);
            orbitscope::seam::cycle::jacobian_by_differences(&*r, h_rel)
        })
    }
}

#[pymethods]
impl Cycle {
    /// Time once around the cycle, s.
    #[getter]
    fn period_s(&self) -> f64 {
        self.c.period_s
    }

    /// The names of the state's coordinates at the cycle's start (`x0`'s order).
    #[getter]
    fn names(&self) -> Vec<String> {
        self.c.start.iter().map(|(n, _)| n.clone()).collect()
    }

    /// The state where the cycle crosses its section (just after the reset).
    #[getter]
    fn x0<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self.c.start.iter().map(|(_, v)| *v).collect();
        v.into_pyarray(py)
    }

    /// The multipliers of the return map, complex, by decreasing modulus.
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        let v: Vec<Complex64> = self
            .c
            .multipliers
            .iter()
            .map(|m| Complex64::new(m[0], m[1]))
            .collect();
        v.into_pyarray(py)
    }

    /// The largest modulus of the multipliers.
    #[getter]
    fn spectral_radius(&self) -> f64 {
        self.c.spectral_radius()
    }

    /// Which return map the multipliers are of.
    #[getter]
    fn map(&self) -> &str {
        &self.c.map
    }

    /// How the system's method computed `multipliers`: "variational" (variational equations
    /// and saltation matrices), "transverse" (the transverse linearization's monodromy) or
    /// "differences" (central differences of the simulated map).
    #[getter]
    fn route(&self) -> &'static str {
        self.c.route.name()
    }

    /// The multipliers by `route`: the system's own (`self.route`), or "differences" — the
    /// eigenvalues of `jacobian()`, central differences of the return map that `simulate`
    /// walks, a route that knows nothing of the system's method.
    fn multipliers_by<'py>(
        &self,
        py: Python<'py>,
        route: &str,
    ) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let pairs = if route == self.c.route.name() {
            self.c.multipliers.clone()
        } else if route == "differences" {
            orbitscope::seam::cycle::eigenvalues(&self.differences(
                py,
                DIFFERENCES_STEP,
                DIFFERENCES_TOL,
            )?)
        } else {
            return Err(error(format!(
                "this cycle's multipliers are by {:?} or \"differences\", not {route:?}",
                self.c.route.name()
            )));
        };
        let v: Vec<Complex64> = pairs.iter().map(|m| Complex64::new(m[0], m[1])).collect();
        Ok(v.into_pyarray(py))
    }

    /// The cycle's hybrid transverse linearization: A(τ), B(τ) along it, the jump L and the
    /// monodromy A0 = L Φ⊥(T), whose eigenvalues are a third route to the multipliers.
    fn transverse(&self, py: Python<'_>) -> PyResult<Transverse> {
        let Some(sc) = self.sc.clone() else {
            return Err(error(
                "a sweep's cycle has no scenario of its own: load the scenario at that value (with_params) and ask its cycle()",
            ));
        };
        interruptible(py, move |_| {
            match sc.system.transverse(sc.kind, &sc.systems) {
                None => Err(format!(
                    "{} scenarios have no transverse linearization",
                    sc.kind.name()
                )),
                Some(t) => t.map_err(|e| format!("{}: {e}", sc.source)),
            }
        })
        .map(|t| Transverse { t })
    }

    /// The Jacobian of the return map at the cycle's point on its section (rows and columns
    /// by the section's coordinates, `simulate().coords`), by central differences with the
    /// step `h_rel` · max(1, |z_i|), each return integrated to `tol`.
    #[pyo3(signature = (h_rel = DIFFERENCES_STEP, tol = DIFFERENCES_TOL))]
    fn jacobian<'py>(
        &self,
        py: Python<'py>,
        h_rel: f64,
        tol: f64,
    ) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let j = self.differences(py, h_rel, tol)?;
        let m = j.len();
        Array2::from_shape_vec((m, m), j.into_iter().flatten().collect())
            .map(|a| a.into_pyarray(py))
            .map_err(|e| error(format!("internal error: {e}")))
    }

    /// Whether the contact can carry the cycle out (None: its system does not check).
    #[getter]
    fn physical(&self) -> Option<bool> {
        self.c.physical()
    }

    /// Why the cycle is not physical (empty when it is; None: not checked).
    #[getter]
    fn unphysical(&self) -> Option<Vec<String>> {
        self.c.unphysical.clone()
    }

    /// Wall time of the system's method that found it, s, measured in the engine (NaN for
    /// the cycles of a sweep, which times itself as a whole).
    #[getter]
    fn seconds(&self) -> f64 {
        self.seconds
    }

    /// The cycle as the command line's JSON (`cycle` of `analyze --json`).
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.c).map_err(error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<orbitscope.Cycle period_s={:.10} spectral_radius={:.6} physical={}>",
            self.c.period_s,
            self.c.spectral_radius(),
            match self.c.physical() {
                Some(true) => "True",
                Some(false) => "False",
                None => "None",
            }
        )
    }
}

/// A walk of the return map: the points on the section, start first.
#[pyclass(frozen, module = "orbitscope")]
struct Walk {
    coords: Vec<String>,
    fixed_point: Vec<f64>,
    /// The points with the motion between them, or the points alone and why the motion was
    /// not kept.
    walked: Result<TracedWalk, (ReturnWalk, String)>,
}

/// The most samples of a walk's motion kept (each a time and a state, one vector per sample:
/// about 200 MB at most, for the kneed walker's seven numbers).
const MOTION_SAMPLES: usize = 2_000_000;

impl Walk {
    /// The points.
    fn walk(&self) -> &ReturnWalk {
        match &self.walked {
            Ok(m) => &m.walk,
            Err((w, _)) => w,
        }
    }

    /// The motion, or why there is none.
    fn motion(&self) -> PyResult<&TracedWalk> {
        self.walked.as_ref().map_err(|(_, why)| error(why))
    }
}

#[pymethods]
impl Walk {
    /// The section's coordinates with their units (`z`'s columns).
    #[getter]
    fn coords(&self) -> Vec<String> {
        self.coords.clone()
    }

    /// The cycle's point z* on the section.
    #[getter]
    fn fixed_point<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.fixed_point.clone().into_pyarray(py)
    }

    /// The points, one row per return (row 0: the start).
    #[getter]
    fn z<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let n = self.fixed_point.len();
        let flat: Vec<f64> = self.walk().z.iter().flatten().copied().collect();
        Array2::from_shape_vec((self.walk().z.len(), n), flat)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| error(format!("internal error: a return of another size ({e})")))
    }

    /// |z − z*| of each point.
    #[getter]
    fn distances<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.walk().distances.clone().into_pyarray(py)
    }

    /// The return (1-based) whose start failed, or None.
    #[getter]
    fn failed_at(&self) -> Option<usize> {
        self.walk().failed_at
    }

    /// The times of the motion's samples from the walk's start, s: every accepted step of
    /// the integrator, and each event twice (before and after its reset).
    #[getter]
    fn t<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.motion()?.t_s.clone().into_pyarray(py))
    }

    /// The system's state at those times, one row each (columns: `state_names`).
    #[getter]
    fn x<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let m = self.motion()?;
        let n = m.state_names.len();
        let flat: Vec<f64> = m.x.iter().flatten().copied().collect();
        Array2::from_shape_vec((m.x.len(), n), flat)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| error(format!("internal error: a state of another size ({e})")))
    }

    /// The names of the state's columns in `x`.
    #[getter]
    fn state_names(&self) -> PyResult<Vec<String>> {
        Ok(self.motion()?.state_names.clone())
    }

    /// The times of the events (impacts, resets, strikes) from the walk's start, s.
    #[getter]
    fn events<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t: Vec<f64> = self.motion()?.events.iter().map(|e| e.0).collect();
        Ok(t.into_pyarray(py))
    }

    /// The events' names, in `events`' order.
    #[getter]
    fn event_names(&self) -> PyResult<Vec<String>> {
        Ok(self.motion()?.events.iter().map(|e| e.1.clone()).collect())
    }

    /// Writes the walk as CSV, whole or not at all: one row per return (step, the section's
    /// coordinates, distance), or with `motion=True` one row per sample of the motion (t_s,
    /// the state, event: 1 on an event's two samples).
    #[pyo3(signature = (path, motion = false))]
    fn to_csv(&self, path: std::path::PathBuf, motion: bool) -> PyResult<()> {
        let m = if motion { Some(self.motion()?) } else { None };
        orbitscope::output::check_writable([path.as_path()])
            .map_err(|e| error(format!("{e:#}")))?;
        match m {
            Some(m) => orbitscope::verbs::generic::write_motion_csv(&path, m),
            None => orbitscope::verbs::generic::write_walk_csv(&path, &self.coords, self.walk()),
        }
        .map_err(|e| error(format!("{e:#}")))
    }

    fn __len__(&self) -> usize {
        self.walk().z.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "<orbitscope.Walk {} returns, last |z − z*| = {:.3e}{}>",
            self.walk().z.len() - 1,
            self.walk().distances.last().copied().unwrap_or(f64::NAN),
            self.walk()
                .failed_at
                .map_or(String::new(), |k| format!(", failed at return {k}"))
        )
    }
}

/// A sweep of a named number: the cycle at each value and where its stability changes.
#[pyclass(frozen, module = "orbitscope")]
struct Sweep {
    s: ParamSweep,
}

impl Sweep {
    /// One number of each point's cycle (NaN where there is none).
    fn column<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&CoreCycle) -> f64,
    ) -> Bound<'py, PyArray1<f64>> {
        let v: Vec<f64> = self
            .s
            .points
            .iter()
            .map(|p| p.cycle.as_ref().map_or(f64::NAN, &f))
            .collect();
        v.into_pyarray(py)
    }
}

#[pymethods]
impl Sweep {
    /// The named number swept.
    #[getter]
    fn param(&self) -> &str {
        &self.s.param.name
    }

    /// Its values.
    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.s.param.values.clone().into_pyarray(py)
    }

    /// The period at each value, s (NaN where no cycle was found).
    #[getter]
    fn period_s<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, |c| c.period_s)
    }

    /// The spectral radius at each value (NaN where no cycle was found).
    #[getter]
    fn spectral_radius<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.column(py, CoreCycle::spectral_radius)
    }

    /// The leading multiplier at each value (NaN where no cycle was found).
    #[getter]
    fn leading<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        let v: Vec<Complex64> = self
            .s
            .points
            .iter()
            .map(|p| {
                p.cycle
                    .as_ref()
                    .and_then(CoreCycle::leading)
                    .map_or(Complex64::new(f64::NAN, f64::NAN), |m| {
                        Complex64::new(m[0], m[1])
                    })
            })
            .collect();
        v.into_pyarray(py)
    }

    /// The cycle at each value, or None where the method found none.
    #[getter]
    fn cycles(&self) -> Vec<Option<Cycle>> {
        self.s
            .points
            .iter()
            .map(|p| {
                p.cycle.clone().map(|c| Cycle {
                    c,
                    seconds: f64::NAN,
                    sc: None,
                })
            })
            .collect()
    }

    /// Why there is no cycle at each value (None where there is one).
    #[getter]
    fn errors(&self) -> Vec<Option<String>> {
        self.s.points.iter().map(|p| p.error.clone()).collect()
    }

    /// The located changes of stability: kind ("period doubling", "fold or branch point",
    /// "Neimark–Sacker", "cycle lost"), at, bracket, between, stable_before, leading.
    #[getter]
    fn crossings<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.s
            .crossings
            .iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("kind", &c.kind)?;
                d.set_item("at", c.at)?;
                d.set_item("bracket", (c.bracket[0], c.bracket[1]))?;
                d.set_item("between", (c.between[0], c.between[1]))?;
                d.set_item("stable_before", c.stable_before)?;
                d.set_item("leading", Complex64::new(c.leading[0], c.leading[1]))?;
                d.set_item("bisections", c.bisections)?;
                Ok(d)
            })
            .collect()
    }

    /// Wall time of the sweep, s.
    #[getter]
    fn seconds(&self) -> f64 {
        self.s.seconds
    }

    /// The sweep as the command line's `sweep --param … --json`.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.s).map_err(error)
    }

    fn __len__(&self) -> usize {
        self.s.points.len()
    }

    fn __repr__(&self) -> String {
        let kinds: Vec<String> = self
            .s
            .crossings
            .iter()
            .map(|c| format!("{} at {:.6}", c.kind, c.at))
            .collect();
        format!(
            "<orbitscope.Sweep {} over {} values; {}>",
            self.s.param.name,
            self.s.points.len(),
            if kinds.is_empty() {
                "no change of stability".into()
            } else {
                kinds.join(", ")
            }
        )
    }
}

/// The codes of `Basin.fates`, in order.
const FATE_NAMES: [&str; 5] = ["converged", "periodic", "fell", "rest", "undecided"];

/// A classified slice of the section.
#[pyclass(frozen, module = "orbitscope")]
struct Basin {
    fates: SliceFates,
    axes: [String; 2],
    coords: Vec<String>,
    fixed_point: Vec<f64>,
    seconds: f64,
}

impl Basin {
    /// One integer per cell (rows: the second axis' offsets; columns: the first's).
    fn grid<'py>(
        &self,
        py: Python<'py>,
        f: impl Fn(&Fate) -> i64,
    ) -> PyResult<Bound<'py, PyArray2<i64>>> {
        let rows = self.fates.fates.len();
        let cols = self.fates.x_offsets.len();
        let flat: Vec<i64> = self.fates.fates.iter().flatten().map(f).collect();
        Array2::from_shape_vec((rows, cols), flat)
            .map(|a| a.into_pyarray(py))
            .map_err(|e| error(format!("internal error: a row of another length ({e})")))
    }
}

#[pymethods]
impl Basin {
    /// Each start's fate, `fates[row, col]`, as a code: the index in `names`.
    #[getter]
    fn fates<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        self.grid(py, |f| match f {
            Fate::Converged(_) => 0,
            Fate::Periodic(_) => 1,
            Fate::Fell(_) => 2,
            Fate::Rest(_) => 3,
            Fate::Undecided => 4,
        })
    }

    /// The count that goes with each fate: returns to converge, the other orbit's period,
    /// the return it fell (or came to rest) in; 0 where undecided.
    #[getter]
    fn steps<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<i64>>> {
        self.grid(py, |f| match *f {
            Fate::Converged(k) | Fate::Periodic(k) | Fate::Fell(k) | Fate::Rest(k) => k as i64,
            Fate::Undecided => 0,
        })
    }

    /// The names of the fate codes.
    #[getter]
    fn names(&self) -> Vec<&'static str> {
        FATE_NAMES.to_vec()
    }

    /// The two section coordinates the slice varies (columns, rows).
    #[getter]
    fn axes(&self) -> (String, String) {
        (self.axes[0].clone(), self.axes[1].clone())
    }

    /// Every coordinate of the section.
    #[getter]
    fn coords(&self) -> Vec<String> {
        self.coords.clone()
    }

    /// The cycle's point z* the slice goes through.
    #[getter]
    fn fixed_point<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.fixed_point.clone().into_pyarray(py)
    }

    /// The offsets of the columns (along the first axis).
    #[getter]
    fn x_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.fates.x_offsets.clone().into_pyarray(py)
    }

    /// The offsets of the rows (along the second axis).
    #[getter]
    fn y_offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.fates.y_offsets.clone().into_pyarray(py)
    }

    /// How many starts converged, went to another attractor (another periodic orbit or
    /// rest), fell, or are undecided, as the command line's `counts`.
    #[getter]
    fn counts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let c = self.fates.counts();
        let d = PyDict::new(py);
        for (k, name) in ["converged", "other_attractor", "fell", "undecided"]
            .iter()
            .enumerate()
        {
            d.set_item(name, c[k])?;
        }
        Ok(d)
    }

    /// Wall time, s.
    #[getter]
    fn seconds(&self) -> f64 {
        self.seconds
    }

    fn __repr__(&self) -> String {
        let c = self.fates.counts();
        let n: usize = c.iter().sum();
        format!(
            "<orbitscope.Basin {}×{} over ({}, {}): {} of {} converged>",
            self.fates.x_offsets.len(),
            self.fates.y_offsets.len(),
            self.axes[0],
            self.axes[1],
            c[0],
            n
        )
    }
}

/// Renders the app's frame of `scenario` at `time_s` offscreen (the software rasterizer where
/// there is no GPU): every view, or the one `view` names filling the frame
/// ("mechanism", "phase", "3d", "multipliers", "bottom-right"), with the bottom-right view's
/// `picture` ("basin", "diagram", …) computed first, from the cycle plus `perturb` (the
/// scenario's own words, as `orbitscope screenshot --perturb`). The pixels of
/// `orbitscope screenshot`, as an (H, W, 4) uint8 array.
#[pyfunction]
#[pyo3(signature = (scenario, time_s = 1.0, size = (1280, 720), view = None, picture = None, perturb = None))]
fn render<'py>(
    py: Python<'py>,
    scenario: &Scenario,
    time_s: f64,
    size: (u32, u32),
    view: Option<String>,
    picture: Option<String>,
    perturb: Option<String>,
) -> PyResult<Bound<'py, numpy::PyArray3<u8>>> {
    let range = orbitscope::app::frame::SIZE_RANGE_PX;
    if !(range.contains(&size.0) && range.contains(&size.1)) {
        return Err(error(format!(
            "size sides must lie in {}..={} px, got {size:?}",
            range.start(),
            range.end()
        )));
    }
    let mut config = scenario.sc.session_config(true);
    if let Some(p) = &perturb {
        orbitscope::registry::system(config.scenario)
            .set_perturbation(p, &mut config.systems)
            .map_err(error)?;
    }
    let o = orbitscope::app::FrameOptions {
        config,
        time_s,
        size: [size.0, size.1],
        picture,
        maximize: view,
        render_profile: None,
    };
    let rgba = interruptible(py, move |_| {
        orbitscope::app::render_frame(&o, None)
            .map(|(rgba, _, _)| rgba)
            .map_err(|e| format!("{e:#}"))
    })?;
    let (w, h) = (size.0 as usize, size.1 as usize);
    numpy::ndarray::Array3::from_shape_vec((h, w, 4), rgba)
        .map(|a| a.into_pyarray(py))
        .map_err(error)
}

/// The module.
/// Samples of matrices as a (k, rows, cols) array.
fn stack<'py>(
    py: Python<'py>,
    m: &[orbitscope::seam::transverse::Rows],
    cols: usize,
) -> PyResult<Bound<'py, PyArray3<f64>>> {
    let rows = m.first().map_or(0, Vec::len);
    let flat: Vec<f64> = m.iter().flatten().flatten().copied().collect();
    Array3::from_shape_vec((m.len(), rows, cols), flat)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| error(format!("internal error: a matrix of another size ({e})")))
}

/// A matrix by rows as a 2-D array.
fn matrix<'py>(
    py: Python<'py>,
    m: &orbitscope::seam::transverse::Rows,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let cols = m.first().map_or(0, Vec::len);
    let flat: Vec<f64> = m.iter().flatten().copied().collect();
    Array2::from_shape_vec((m.len(), cols), flat)
        .map(|a| a.into_pyarray(py))
        .map_err(|e| error(format!("internal error: a matrix of another size ({e})")))
}

/// `[re, im]` pairs as a complex array.
fn complex<'py>(py: Python<'py>, v: &[[f64; 2]]) -> Bound<'py, PyArray1<Complex64>> {
    let v: Vec<Complex64> = v.iter().map(|m| Complex64::new(m[0], m[1])).collect();
    v.into_pyarray(py)
}

/// A cycle's hybrid transverse linearization: d/dτ x⊥ = A(τ) x⊥ + B(τ) u along the cycle,
/// x⊥(0+) = L x⊥(T−) at the jump.
#[pyclass(frozen, module = "orbitscope")]
struct Transverse {
    t: orbitscope::seam::Transverse,
}

#[pymethods]
impl Transverse {
    /// The transverse coordinates x⊥ with their units (A's rows and columns).
    #[getter]
    fn coords(&self) -> Vec<String> {
        self.t.coords.clone()
    }

    /// The inputs u with their units (B's columns; none for a passive walker).
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.t.inputs.clone()
    }

    /// The samples' times τ on [0, T], s.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.t.tau_s.clone().into_pyarray(py)
    }

    /// A(τ) at the samples, (k, n, n).
    #[getter(A)]
    fn a<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        stack(py, &self.t.a, self.t.coords.len())
    }

    /// B(τ) at the samples, (k, n, m).
    #[getter(B)]
    fn b<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        stack(py, &self.t.b, self.t.inputs.len())
    }

    /// The jump L: x⊥(T−) ↦ x⊥(0+), (n, n).
    #[getter(L)]
    fn l<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.t.jump)
    }

    /// The open loop's monodromy A0 = L Φ⊥(T), on x⊥ just after the jump.
    #[getter(A0)]
    fn a0<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        matrix(py, &self.t.monodromy)
    }

    /// A0's eigenvalues, complex, by decreasing modulus.
    #[getter]
    fn multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex(py, &self.t.multipliers)
    }

    /// As JSON.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.t).map_err(error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<orbitscope.Transverse x⊥ of {} coordinates, {} inputs, {} samples over {:.6} s>",
            self.t.coords.len(),
            self.t.inputs.len(),
            self.t.tau_s.len(),
            self.t.tau_s.last().copied().unwrap_or(f64::NAN)
        )
    }
}

/// The hybrid transverse LQR designed on a cycle: u = −K(τ) x⊥, K = R⁻¹ Bᵀ P from the
/// periodic Riccati solution P(τ).
#[pyclass(frozen, module = "orbitscope")]
struct Lqr {
    l: orbitscope::seam::Lqr,
}

#[pymethods]
impl Lqr {
    /// The transverse coordinates x⊥ (K's columns).
    #[getter]
    fn coords(&self) -> Vec<String> {
        self.l.coords.clone()
    }

    /// The inputs u (K's rows).
    #[getter]
    fn inputs(&self) -> Vec<String> {
        self.l.inputs.clone()
    }

    /// diag Q used (on x⊥, and at the jump).
    #[getter(Q)]
    fn q<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.l.q.clone().into_pyarray(py)
    }

    /// diag R used (on u).
    #[getter(R)]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.l.r.clone().into_pyarray(py)
    }

    /// The samples' times τ, s.
    #[getter]
    fn tau<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.l.tau_s.clone().into_pyarray(py)
    }

    /// The gains K(τ) at the samples, (k, m, n).
    #[getter(K)]
    fn k<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        stack(py, &self.l.k, self.l.coords.len())
    }

    /// The Riccati solution P(τ) at the samples, (k, n, n).
    #[getter(P)]
    fn p<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        stack(py, &self.l.p, self.l.coords.len())
    }

    /// The closed loop's multipliers (the linear monodromy L Φ_cl(T)), by decreasing modulus.
    #[getter]
    fn closed_loop_multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex(py, &self.l.closed_loop_multipliers)
    }

    /// The open loop's multipliers.
    #[getter]
    fn open_loop_multipliers<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<Complex64>> {
        complex(py, &self.l.open_loop_multipliers)
    }

    /// The closed loop's spectral radius.
    #[getter]
    fn rho(&self) -> f64 {
        self.l.closed_loop_radius()
    }

    /// Periods the Riccati iteration took, and its final periodicity residual.
    #[getter]
    fn convergence(&self) -> (usize, f64) {
        (self.l.periods, self.l.periodicity_residual)
    }

    /// As JSON.
    fn to_json(&self) -> PyResult<String> {
        serde_json::to_string(&self.l).map_err(error)
    }

    fn __repr__(&self) -> String {
        format!(
            "<orbitscope.Lqr closed-loop rho={:.6} ({} inputs, {} samples)>",
            self.l.closed_loop_radius(),
            self.l.inputs.len(),
            self.l.tau_s.len()
        )
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OrbitscopeError", m.py().get_type::<OrbitscopeError>())?;
    m.add_function(wrap_pyfunction!(scenarios, m)?)?;
    m.add_function(wrap_pyfunction!(load, m)?)?;
    m.add_function(wrap_pyfunction!(render, m)?)?;
    m.add_class::<Scenario>()?;
    m.add_class::<Cycle>()?;
    m.add_class::<Walk>()?;
    m.add_class::<Sweep>()?;
    m.add_class::<Basin>()?;
    m.add_class::<Transverse>()?;
    m.add_class::<Lqr>()?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
