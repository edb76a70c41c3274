//! Poincaré return maps of any hybrid system, on a section of the system's choice.
//!
//! A [`Section`] is a surface the motion returns to just after an event (the walker's Γ+ after
//! a heel strike, the devil stick's φ = 0 after a contact reset) with coordinates z on it. The
//! return map P takes z to the coordinates of the state just after the next event. Its Jacobian
//! comes by two independent routes:
//!
//! - [`return_jacobian`]: the variational equations Φ along the arc and the saltation matrix S
//!   at the event, with the event time's sensitivity removed,
//!   DP = S Φ − f⁺ (nᵀ Φ)/(nᵀ f⁻) (n the guard's gradient, f∓ the field before and after),
//!   then J = C · DP · L with L = ∂lift/∂z and C = ∂coords/∂x;
//! - [`return_jacobian_fd`]: central differences of the simulated map.
//!
//! Their eigenvalues are the cycle's multipliers ([`multipliers`]).

use nalgebra::{Complex, DMatrix, SMatrix, SVector};

use crate::dynamics::{HybridSim, HybridSystem, SimError, SimOptions, Variational};

/// A section of a hybrid system's state space with coordinates z ∈ R^M.
pub trait Section<const N: usize, const M: usize> {
    /// The state on the section with coordinates `z`.
    fn lift(&self, z: &SVector<f64, M>) -> SVector<f64, N>;
    /// The coordinates of a state on the section.
    fn coords(&self, x: &SVector<f64, N>) -> SVector<f64, M>;
    /// ∂lift/∂z at `z`.
    fn lift_jacobian(&self, z: &SVector<f64, M>) -> SMatrix<f64, N, M>;
    /// ∂coords/∂x at `x`.
    fn coords_jacobian(&self, x: &SVector<f64, N>) -> SMatrix<f64, M, N>;
}

/// How a return is simulated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReturnOptions {
    /// Integration and event tolerances.
    pub sim: SimOptions,
    /// Longest time allowed before the next event, s.
    pub max_time_s: f64,
}

/// Why a return could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ReturnError {
    /// The simulation failed or a terminal guard fired (a fall, a drop).
    #[error(transparent)]
    Sim(#[from] SimError),
    /// No event within the time allowed.
    #[error("no event within {max_time_s} s")]
    NoEvent {
        /// The time allowed, s.
        max_time_s: f64,
    },
}

/// One return to the section.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Return<const N: usize, const M: usize> {
    /// P(z).
    pub z: SVector<f64, M>,
    /// The state just after the event.
    pub post: SVector<f64, N>,
    /// Time from the section to the event, s.
    pub time_s: f64,
    /// Which guard fired.
    pub guard: usize,
}

/// P(z): from lift(z) at t = 0 to just after the next event.
pub fn return_map<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z: &SVector<f64, M>,
    opts: &ReturnOptions,
) -> Result<Return<N, M>, ReturnError>
where
    H: HybridSystem<N> + ?Sized,
    S: Section<N, M> + ?Sized,
{
    let mut sim = HybridSim::new(sys, 0.0, section.lift(z), opts.sim)?;
    match sim.advance(opts.max_time_s)? {
        Some(ev) => Ok(Return {
            z: section.coords(&ev.post),
            post: ev.post,
            time_s: ev.t_s,
            guard: ev.guard,
        }),
        None => Err(ReturnError::NoEvent {
            max_time_s: opts.max_time_s,
        }),
    }
}

/// P(z) and its Jacobian by the variational equations and the saltation matrix.
pub fn return_jacobian<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z: &SVector<f64, M>,
    opts: &ReturnOptions,
) -> Result<(Return<N, M>, SMatrix<f64, M, M>), ReturnError>
where
    H: HybridSystem<N> + ?Sized,
    S: Section<N, M> + ?Sized,
{
    let x0 = section.lift(z);
    let mut sim = HybridSim::new(sys, 0.0, Variational::identity_at(x0), opts.sim)?;
    let ev = sim.advance(opts.max_time_s)?.ok_or(ReturnError::NoEvent {
        max_time_s: opts.max_time_s,
    })?;
    let t = ev.t_s;
    let f_minus = sys.field(t, &ev.pre.x);
    let f_plus = sys.field(t, &ev.post.x);
    let n = sys.guard_gradient(ev.guard, &ev.pre.x);
    // The derivative of the post-event state itself (the event time moves with the start).
    let dp = ev.post.phi - f_plus * (n.transpose() * ev.pre.phi) / n.dot(&f_minus);
    let j = section.coords_jacobian(&ev.post.x) * dp * section.lift_jacobian(z);
    Ok((
        Return {
            z: section.coords(&ev.post.x),
            post: ev.post.x,
            time_s: t,
            guard: ev.guard,
        },
        j,
    ))
}

/// The Jacobian of P at `z` by central differences with steps `h · (1 + |z_k|)`.
pub fn return_jacobian_fd<H, S, const N: usize, const M: usize>(
    sys: &H,
    section: &S,
    z: &SVector<f64, M>,
    h: f64,
    opts: &ReturnOptions,
) -> Result<SMatrix<f64, M, M>, ReturnError>
where
    H: HybridSystem<N> + ?Sized,
    S: Section<N, M> + ?Sized,
{
    let mut j = SMatrix::<f64, M, M>::zeros();
    for k in 0..M {
        let hk = h * (1.0 + z[k].abs());
        let (mut zp, mut zm) = (*z, *z);
        zp[k] += hk;
        zm[k] -= hk;
        let p = return_map(sys, section, &zp, opts)?.z;
        let m = return_map(sys, section, &zm, opts)?.z;
        j.set_column(k, &((p - m) / (2.0 * hk)));
    }
    Ok(j)
}

/// Eigenvalues of a return-map Jacobian by decreasing modulus.
pub fn multipliers<const M: usize>(j: &SMatrix<f64, M, M>) -> Vec<Complex<f64>> {
    let d = DMatrix::from_column_slice(M, M, j.as_slice());
    let mut v: Vec<Complex<f64>> = d.complex_eigenvalues().iter().copied().collect();
    v.sort_by(|a, b| b.norm().total_cmp(&a.norm()));
    v
}

/// The largest distance from each multiplier of `a` to the nearest of `b` (the two spectra
/// matched greedily, for comparing two routes).
pub fn spectrum_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    let mut left: Vec<Complex<f64>> = b.to_vec();
    let mut worst: f64 = 0.0;
    for z in a {
        let Some((k, d)) = left
            .iter()
            .enumerate()
            .map(|(k, w)| (k, (w - z).norm()))
            .min_by(|x, y| x.1.total_cmp(&y.1))
        else {
            return f64::INFINITY;
        };
        worst = worst.max(d);
        left.swap_remove(k);
    }
    worst
}

/// A stretch of a hybrid motion as its samples: the state after every accepted step of the
/// integrator (or on a uniform grid of the dense output) and on both sides of every event,
/// from t = 0.
#[derive(Clone, Debug, PartialEq)]
pub struct Traced<const N: usize> {
    /// The samples' times, s (an event's time twice: before and after its reset).
    pub t_s: Vec<f64>,
    /// The samples.
    pub x: Vec<SVector<f64, N>>,
    /// Every event on the way: its time and its guard (the last one ends the stretch).
    pub events: Vec<(f64, usize)>,
    /// The state just after the event that ended the stretch; `None` when it failed.
    pub end: Option<SVector<f64, N>>,
    /// Why it failed (a terminal guard, a guard out of turn, no event in time, the
    /// integrator), if it did.
    pub failure: Option<String>,
}

/// Simulates `sys` from `x0` at t = 0 with `sim`, sampling as [`Traced`] says, until an event
/// that `rule(k, guard)` (the k-th event of the stretch, 0-based) ends (`Some(true)`) or fails
/// (`Some(false)`); an event it passes (`None`) continues the stretch, up to `max_events`
/// events in all, each within `window_s` of the last. With `sample_dt_s` the samples between
/// events are the dense output's at every multiple of it instead of the integrator's steps.
/// The integration is the one [`HybridSim::advance`] does from each event to the next, so the
/// end equals the state a return map built on `advance` reaches.
#[allow(clippy::too_many_arguments)]
pub fn trace<H, const N: usize>(
    sys: &H,
    x0: SVector<f64, N>,
    sim: crate::dynamics::SimOptions,
    window_s: f64,
    max_events: usize,
    sample_dt_s: Option<f64>,
    mut rule: impl FnMut(usize, usize) -> Option<bool>,
) -> Traced<N>
where
    H: HybridSystem<N> + ?Sized,
{
    use crate::dynamics::StepOutcome;
    let mut out = Traced {
        t_s: vec![0.0],
        x: vec![x0],
        events: Vec::new(),
        end: None,
        failure: None,
    };
    let mut run = match HybridSim::new(sys, 0.0, x0, sim) {
        Ok(run) => run,
        Err(e) => {
            out.failure = Some(e.to_string());
            return out;
        }
    };
    if let Some(dt) = sample_dt_s {
        run.sample_every(dt);
    }
    let mut t_last = 0.0;
    loop {
        let stepped = run.step_sampled(t_last + window_s);
        for (t, x) in run.take_samples() {
            out.t_s.push(t);
            out.x.push(x);
        }
        match stepped {
            Ok(StepOutcome::InternalStep) => {
                if sample_dt_s.is_none() {
                    out.t_s.push(run.t());
                    out.x.push(*run.state());
                }
            }
            Ok(StepOutcome::Event(ev)) => {
                let k = out.events.len();
                out.events.push((ev.t_s, ev.guard));
                out.t_s.extend([ev.t_s, ev.t_s]);
                out.x.extend([ev.pre, ev.post]);
                let name = sys.guards().get(ev.guard).map_or("an event", |g| g.name);
                match rule(k, ev.guard) {
                    Some(true) => {
                        out.end = Some(ev.post);
                        return out;
                    }
                    Some(false) => {
                        out.failure = Some(format!("{name} at t = {:.4} s", ev.t_s));
                        return out;
                    }
                    None if k + 1 >= max_events => {
                        out.failure = Some(format!("{} events without the return's end", k + 1));
                        return out;
                    }
                    None => t_last = ev.t_s,
                }
            }
            Ok(StepOutcome::EndTime) => {
                out.failure = Some(format!("no event within {window_s} s"));
                return out;
            }
            Err(e) => {
                out.failure = Some(e.to_string());
                return out;
            }
        }
    }
}
