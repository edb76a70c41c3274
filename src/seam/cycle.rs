//! What every system says about its periodic cycle, in one shape ([`Cycle`]), and its named
//! numbers ([`Named`]): what the methods above the systems (`sweep --param`, scripts) read
//! and set without knowing the system.

use serde::Serialize;

/// A scenario's periodic cycle as its own method finds it (Newton shooting for a passive
/// walker, the planner and the controller's design for a planned one), in the terms every
/// system shares.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cycle {
    /// Time once around the cycle, s.
    pub period_s: f64,
    /// The state where the cycle crosses its section (just after the reset), named.
    pub start: Vec<(String, f64)>,
    /// The multipliers of the return map, `[re, im]`, by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Which return map they are of ("the passive walker's step", "the closed loop's
    /// revolution").
    pub map: String,
    /// How the system's method computed them: [`Route::Variational`] (variational equations
    /// and saltation matrices), [`Route::Transverse`] (the transverse linearization's
    /// monodromy) or [`Route::Differences`] (central differences of the simulated map).
    pub route: Route,
    /// Why the cycle is not one the ground (the hand, the contact) can carry out: empty when
    /// it is physical, `None` where the system does not check its contact forces yet.
    pub unphysical: Option<Vec<String>>,
}

impl Cycle {
    /// The largest modulus of the multipliers (NaN without any).
    pub fn spectral_radius(&self) -> f64 {
        self.multipliers
            .iter()
            .map(|m| m[0].hypot(m[1]))
            .fold(f64::NAN, f64::max)
    }

    /// Whether every check of the physics passes (`None`: not checked).
    pub fn physical(&self) -> Option<bool> {
        self.unphysical.as_ref().map(Vec::is_empty)
    }

    /// The leading multiplier (largest modulus), `[re, im]`.
    pub fn leading(&self) -> Option<[f64; 2]> {
        self.multipliers
            .iter()
            .copied()
            .max_by(|a, b| a[0].hypot(a[1]).total_cmp(&b[0].hypot(b[1])))
    }
}

/// How a cycle's multipliers were computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Route {
    /// The variational equations along the flow and the saltation matrix at each event.
    Variational,
    /// The monodromy of the transverse linearization (the Riccati design's prediction).
    Transverse,
    /// Central differences of the simulated return map.
    Differences,
    /// A closed form (the toy's P′(v*) = sin v* + v* cos v*).
    ClosedForm,
}

impl Serialize for Route {
    /// As its name.
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_str(self.name())
    }
}

impl Route {
    /// Its name: `variational`, `transverse`, `differences`, `closed form`.
    pub fn name(self) -> &'static str {
        match self {
            Route::Variational => "variational",
            Route::Transverse => "transverse",
            Route::Differences => "differences",
            Route::ClosedForm => "closed form",
        }
    }
}

/// The Jacobian of `returns` at its fixed point by central differences, rows by the
/// section's coordinates, with the step `h_rel` · max(1, |z_i|) per coordinate: a route to
/// the multipliers that knows nothing of the system's own.
pub fn jacobian_by_differences(returns: &dyn Returns, h_rel: f64) -> Result<Vec<Vec<f64>>, String> {
    let z = returns.fixed_point();
    let m = z.len();
    let mut j = vec![vec![0.0; m]; m];
    for c in 0..m {
        let h = h_rel * z[c].abs().max(1.0);
        let at = |sign: f64| {
            let mut p = z.clone();
            p[c] += sign * h;
            returns.step(&p).filter(|v| v.len() == m).ok_or_else(|| {
                format!(
                    "the return from z* {} {h:.1e} along {} failed",
                    if sign > 0.0 { "+" } else { "−" },
                    returns.coords()[c]
                )
            })
        };
        let (a, b) = (at(1.0)?, at(-1.0)?);
        for r in 0..m {
            j[r][c] = (a[r] - b[r]) / (2.0 * h);
        }
    }
    Ok(j)
}

/// The eigenvalues of a square matrix given by rows, `[re, im]` by decreasing modulus.
pub fn eigenvalues(rows: &[Vec<f64>]) -> Vec<[f64; 2]> {
    let m = rows.len();
    let j = nalgebra::DMatrix::from_fn(m, m, |r, c| rows[r][c]);
    pairs(j.complex_eigenvalues().as_slice())
}

/// Multipliers as `[re, im]` pairs sorted by decreasing modulus.
pub fn pairs(multipliers: &[nalgebra::Complex<f64>]) -> Vec<[f64; 2]> {
    let mut v: Vec<[f64; 2]> = multipliers.iter().map(|c| [c.re, c.im]).collect();
    v.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    v
}

/// A configuration whose numbers a scenario file names (`walker.slope_rad`): one list of the
/// names and the numbers they name, from which both reading ([`params_of`]) and setting
/// ([`set_params_of`]) follow.
pub trait Named: Clone {
    /// Every named number, as the file names it, with a handle to it.
    fn named(&mut self) -> Vec<(String, &mut f64)>;
    /// Checks the numbers (after setting them); the error says which and what is allowed.
    fn check(&self) -> Result<(), String>;
}

/// The named numbers of `value` and what they are.
pub fn params_of<T: Named>(value: &T) -> Vec<(String, f64)> {
    let mut v = value.clone();
    v.named().into_iter().map(|(n, x)| (n, *x)).collect()
}

/// Sets named numbers of `value` together, then checks it; on an error (an unknown name, a
/// value [`Named::check`] refuses) `value` is unchanged. `system` names the system in the
/// error of an unknown name.
pub fn set_params_of<T: Named>(
    system: &str,
    value: &mut T,
    values: &[(&str, f64)],
) -> Result<(), String> {
    let mut v = value.clone();
    {
        let mut fields = v.named();
        for &(name, x) in values {
            match fields.iter_mut().find(|(n, _)| n == name) {
                Some((_, field)) => **field = x,
                None => {
                    let names: Vec<&str> = fields.iter().map(|(n, _)| n.as_str()).collect();
                    return Err(unknown(system, name, &names));
                }
            }
        }
    }
    v.check()?;
    *value = v;
    Ok(())
}

/// The error of a name that is not among `names` (the system's named numbers).
pub fn unknown(system: &str, name: &str, names: &[&str]) -> String {
    if names.is_empty() {
        format!("{system} scenarios have no named parameters (asked for {name})")
    } else {
        format!(
            "{name} is not a parameter of {system} scenarios (they have {})",
            names.join(", ")
        )
    }
}

/// A system's return map on the section through its cycle, in plain numbers: what a basin
/// walks start after start, whatever the system.
pub trait Returns: Sync {
    /// The section's coordinates, named with their units (`"q̇1 (rad/s)"`), in the order of
    /// [`Returns::fixed_point`].
    fn coords(&self) -> Vec<String>;
    /// The cycle's point z* on the section.
    fn fixed_point(&self) -> Vec<f64>;
    /// The two coordinates a basin's slice varies unless told otherwise, and their
    /// half-ranges.
    fn default_slice(&self) -> ([usize; 2], [f64; 2]);
    /// The next return from `z`; `None` where the start fails (falls, leaves its contact, or
    /// its return cannot be simulated).
    fn step(&self, z: &[f64]) -> Option<Vec<f64>>;
    /// Integrates every return to the tolerance `tol` (relative and absolute) from now on,
    /// instead of the system's own (what its basin uses).
    fn set_tol(&mut self, tol: f64);
    /// How a basin's report speaks of one return and its fates.
    fn words(&self) -> crate::methods::basin::FateWords;
    /// The cycle's period, s, and the spectral radius of its return map.
    fn period_and_radius(&self) -> (f64, f64);
    /// What the cycle is called in a report ("gait", "planned cycle").
    fn what(&self) -> &'static str;
    /// The fate of the start `z0` walked up to `max_returns` returns, where the system tells
    /// more than convergence, a fall and a periodic tail (a linkage that comes to rest);
    /// `None` (the default): the same walk of [`Returns::step`] classified alike for every
    /// system.
    fn classify(&self, z0: &[f64], max_returns: usize) -> Option<crate::methods::basin::Fate> {
        let _ = (z0, max_returns);
        None
    }
    /// The names of the system's state, the columns of a [`Trace`]'s rows (none where the
    /// system traces no return).
    fn state_names(&self) -> Vec<String> {
        Vec::new()
    }
    /// One return from `z` traced: the state over time (at the integrator's steps, or every
    /// `sample_dt_s` from the return's start) and the events on the way, ending where
    /// [`Returns::step`] does; `None` (the default) where the system gives the points of its
    /// returns only.
    fn trace(&self, z: &[f64], sample_dt_s: Option<f64>) -> Option<Trace> {
        let _ = (z, sample_dt_s);
        None
    }
}

/// |a − b|.
fn distance(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).powi(2))
        .sum::<f64>()
        .sqrt()
}

/// A walk of a return map from a start: every return's point and its distance to the cycle.
#[derive(Clone, Debug, PartialEq)]
pub struct ReturnWalk {
    /// The points, the start first (one per return walked).
    pub z: Vec<Vec<f64>>,
    /// |z − z*| of each point.
    pub distances: Vec<f64>,
    /// The return (1-based) whose start failed (fell, left its contact), if one did.
    pub failed_at: Option<usize>,
    /// The walk was stopped by `stop` before its steps were done.
    pub stopped: bool,
}

/// The name of a section coordinate without its unit: `"phase (rad)"` → `"phase"`.
pub fn bare(coord: &str) -> &str {
    coord.split(" (").next().unwrap_or(coord).trim()
}

/// The cycle's point on the section of `returns` plus offsets by the coordinates' names
/// (without their units, as [`bare`]); `what` names the option in errors.
pub fn offset_start(
    returns: &dyn Returns,
    what: &str,
    offsets: &[(String, f64)],
) -> Result<Vec<f64>, String> {
    let coords = returns.coords();
    let mut z = returns.fixed_point();
    if coords.len() != z.len() || z.is_empty() {
        return Err(format!(
            "a section of {} coordinates ({} named) is not one a walk takes",
            z.len(),
            coords.len()
        ));
    }
    for (name, v) in offsets {
        let Some(k) = coords.iter().position(|c| bare(c) == name) else {
            let names: Vec<&str> = coords.iter().map(|c| bare(c)).collect();
            return Err(format!(
                "{what}: unknown name {name:?} (the section's are {})",
                names.join(", ")
            ));
        };
        if !v.is_finite() {
            return Err(format!("{what}: {name} must be a finite number, got {v}"));
        }
        z[k] += v;
    }
    Ok(z)
}

/// Walks `returns` from `z0` for `steps` returns, or until a start fails or `stop` is set.
pub fn walk(
    returns: &dyn Returns,
    z0: Vec<f64>,
    steps: usize,
    stop: &std::sync::atomic::AtomicBool,
) -> ReturnWalk {
    let z_star = returns.fixed_point();
    let dist = |z: &[f64]| distance(z, &z_star);
    let mut w = ReturnWalk {
        distances: vec![dist(&z0)],
        z: vec![z0],
        failed_at: None,
        stopped: false,
    };
    for k in 1..=steps {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            w.stopped = true;
            break;
        }
        let Some(next) = w.z.last().and_then(|z| returns.step(z)) else {
            w.failed_at = Some(k);
            break;
        };
        w.distances.push(dist(&next));
        w.z.push(next);
    }
    w
}

/// One return traced in plain numbers: the system's state over time, what [`Returns::trace`]
/// gives.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    /// The samples' times from the return's start, s (an event's twice: before and after).
    pub t_s: Vec<f64>,
    /// The states (as [`Returns::state_names`] names them), one per time.
    pub x: Vec<Vec<f64>>,
    /// The events on the way: time and name (the last one ends the return).
    pub events: Vec<(f64, String)>,
    /// The next return's point on the section ([`Returns::step`]'s); `None` when it failed.
    pub next: Option<Vec<f64>>,
}

impl Trace {
    /// The plain trace of `traced` (guard names from `guards`), ending on the section point
    /// `next` (`None`: failed).
    pub fn of<const N: usize>(
        traced: crate::methods::poincare::Traced<N>,
        guards: &[crate::dynamics::GuardInfo],
        next: Option<Vec<f64>>,
    ) -> Self {
        Self {
            t_s: traced.t_s,
            x: traced.x.iter().map(|x| x.as_slice().to_vec()).collect(),
            events: traced
                .events
                .iter()
                .map(|&(t, g)| (t, guards.get(g).map_or("event", |g| g.name).to_string()))
                .collect(),
            next,
        }
    }
}

/// A walk of a return map with the motion between its points: [`walk`]'s points and the
/// state over time, every return's trace one after the other on one clock.
#[derive(Clone, Debug, PartialEq)]
pub struct TracedWalk {
    /// The points.
    pub walk: ReturnWalk,
    /// The state's names ([`Returns::state_names`]).
    pub state_names: Vec<String>,
    /// The samples' times from the walk's start, s.
    pub t_s: Vec<f64>,
    /// The states.
    pub x: Vec<Vec<f64>>,
    /// Every event: time from the walk's start and name.
    pub events: Vec<(f64, String)>,
}

/// [`walk`] with the motion: each return traced ([`Returns::trace`], sampled every
/// `sample_dt_s` from its start, or at the integrator's steps), its end the walk's next point.
/// Why there is no motion, where there is none: the system traces no return, or the motion
/// passed `max_samples` samples (memory kept bounded: a long walk is asked without it).
pub fn walk_traced(
    returns: &dyn Returns,
    z0: Vec<f64>,
    steps: usize,
    sample_dt_s: Option<f64>,
    max_samples: usize,
    stop: &std::sync::atomic::AtomicBool,
) -> Result<TracedWalk, String> {
    let untraced = || {
        "this system gives the points of its returns only, not the motion between them".to_string()
    };
    let z_star = returns.fixed_point();
    let dist = |z: &[f64]| distance(z, &z_star);
    let mut out = TracedWalk {
        walk: ReturnWalk {
            distances: vec![dist(&z0)],
            z: vec![z0],
            failed_at: None,
            stopped: false,
        },
        state_names: returns.state_names(),
        t_s: Vec::new(),
        x: Vec::new(),
        events: Vec::new(),
    };
    let mut clock_s = 0.0;
    for k in 1..=steps {
        if stop.load(std::sync::atomic::Ordering::Relaxed) {
            out.walk.stopped = true;
            break;
        }
        let z = out.walk.z.last().ok_or_else(untraced)?;
        let tr = returns.trace(z, sample_dt_s).ok_or_else(untraced)?;
        // A return's start is the last one's end: kept once.
        let skip = usize::from(k > 1);
        out.t_s
            .extend(tr.t_s.iter().skip(skip).map(|t| clock_s + t));
        out.x.extend(tr.x.into_iter().skip(skip));
        out.events
            .extend(tr.events.into_iter().map(|(t, n)| (clock_s + t, n)));
        clock_s = out.t_s.last().copied().unwrap_or(clock_s);
        if out.t_s.len() > max_samples {
            return Err(format!(
                "the motion was not kept: it passed {max_samples} samples at return {k} of {steps}"
            ));
        }
        let Some(next) = tr.next else {
            out.walk.failed_at = Some(k);
            break;
        };
        out.walk.distances.push(dist(&next));
        out.walk.z.push(next);
    }
    Ok(out)
}
