//! A walking linkage's gait: the post-strike section Γ+ (the trailing foot — the contact just
//! given up — on the slope), its coordinates, and the period-1 cycle by Newton shooting on the
//! return map with the multipliers by two routes.
//!
//! **The trailing foot.** Right after a strike the old contact is a point fixed to the link
//! that was the root (new link k₀ = σ⁻¹(0)); its place in that link's new frame follows from any
//! strike configuration: w = (p_old contact − base_k₀) ⊘ d(q⁺_k₀) (complex division), a constant
//! of the rigid body. Γ+ = {its height above the slope is 0}; its coordinates are the state
//! without q_k₀, which the lift solves for by Newton from the link's angle at a reference
//! post-strike state (the root nearest it: the other root is the trailing foot under the slope).

use nalgebra::{Complex, SMatrix, SVector};
use num_dual::{Dual64, DualNum};

use super::frame::MAX_STATE;
use super::hybrid::LinkageSystem;
use super::model::{Term, chain_position};
use crate::dynamics::HybridSystem;
use crate::dynamics::{HybridSim, SimOptions, StepOutcome};
use crate::methods::newton::{self, NewtonError, NewtonOptions};
use crate::methods::poincare::{
    ReturnError, ReturnOptions, Section, multipliers, return_jacobian, return_jacobian_fd,
    spectrum_distance,
};

/// The post-strike section of a walking linkage with N links.
#[derive(Clone, Debug)]
pub struct PostStrike<const N: usize> {
    slope_rad: f64,
    /// The trailing foot's chain (in post-strike coordinates).
    chain: Vec<Term>,
    /// The angle the lift solves for.
    solved: usize,
    /// Its value at the reference state (Newton's start).
    reference_rad: f64,
}

/// Why a gait could not be found.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GaitError {
    /// A return failed (a fall, no strike in time, a singular mass matrix).
    #[error("the walk from the guess failed: {0}")]
    Return(#[from] ReturnError),
    /// Newton did not converge.
    #[error("no gait: Newton's residual stayed at {residual:.3e} after {iterations} iterations")]
    NoConvergence {
        /// Last |P(z) − z|.
        residual: f64,
        /// Iterations done.
        iterations: usize,
    },
    /// The reference state does not put the striking foot on the slope or the section cannot
    /// be lifted.
    #[error("the section cannot be built: {0}")]
    Section(String),
}

impl<const N: usize> PostStrike<N> {
    /// The section of `sys` near the post-strike angles `post` (a guess of the gait's): the
    /// trailing foot is located from the strike's geometry (the rigid-body relation holds in
    /// any configuration; `post`'s inverse relabelling gives one), and `post`'s q_k₀ starts the
    /// lift's Newton.
    pub fn new(sys: &LinkageSystem<N>, post: &[f64; N]) -> Result<Self, GaitError> {
        let relabel = sys.relabel();
        let k0 = relabel
            .iter()
            .position(|(old, _)| *old == 0)
            .ok_or_else(|| GaitError::Section("no new link is the old root".into()))?;
        let mut pre = [0.0; N];
        for (k, (old, turn)) in relabel.iter().enumerate() {
            pre[*old] = post[k] - turn;
        }
        // The old contact relative to the new one: minus the striking foot's position.
        let foot = chain_position(sys.foot_chain(), &pre);
        let base = chain_position(&sys.model().base_chain(k0), post);
        let rel = Complex::new(-foot[0] - base[0], -foot[1] - base[1]);
        let d = Complex::new(-post[k0].sin(), post[k0].cos());
        let w = rel / d;
        if !(w.re.is_finite() && w.im.is_finite()) {
            return Err(GaitError::Section(format!(
                "the trailing foot cannot be located from {post:?}"
            )));
        }
        Ok(Self {
            slope_rad: sys.slope_rad(),
            chain: sys.model().point_chain(k0, w.re, w.im),
            solved: k0,
            reference_rad: post[k0],
        })
    }

    /// The angle the section solves for from the foot's height (the one its coordinates
    /// leave out).
    pub fn solved(&self) -> usize {
        self.solved
    }

    /// The trailing foot's height above the slope, m.
    fn height<T: DualNum<Primitive = f64> + Copy>(&self, q: &[T; N]) -> T {
        let [x, y] = chain_position(&self.chain, q);
        let (s, c) = self.slope_rad.sin_cos();
        x * s + y * c
    }

    /// The angles of a section point: the given ones and q_solved from the height equation.
    fn solve_angles(&self, others: &[f64]) -> [f64; N] {
        let mut q = [0.0; N];
        let mut it = others.iter();
        for (k, v) in q.iter_mut().enumerate() {
            if k != self.solved {
                *v = *it.next().unwrap_or(&0.0);
            }
        }
        q[self.solved] = self.reference_rad;
        for _ in 0..50 {
            let qd: [Dual64; N] = core::array::from_fn(|k| {
                Dual64::new(q[k], if k == self.solved { 1.0 } else { 0.0 })
            });
            let h = self.height(&qd);
            if h.eps == 0.0 {
                break;
            }
            let step = h.re / h.eps;
            q[self.solved] -= step;
            if step.abs() < 1e-15 {
                break;
            }
        }
        q
    }

    /// The section's normal in the angles at `q` (its rates are free, so the state-space
    /// normal has zeros there): q_solved − f(q_others) = 0 has the gradient
    /// e_solved − Σ_k (∂q_solved/∂q_k) e_k.
    pub fn normal_angles(&self, q: &[f64; N]) -> [f64; N] {
        let g = self.solved_gradient(q);
        core::array::from_fn(|k| if k == self.solved { 1.0 } else { -g[k] })
    }

    /// ∂q_solved/∂q_k on the section (implicit function), for every k.
    fn solved_gradient(&self, q: &[f64; N]) -> [f64; N] {
        let mut g = [0.0; N];
        let dh: [f64; N] = core::array::from_fn(|j| {
            let qd: [Dual64; N] =
                core::array::from_fn(|k| Dual64::new(q[k], if k == j { 1.0 } else { 0.0 }));
            self.height(&qd).eps
        });
        for k in 0..N {
            if k != self.solved {
                g[k] = -dh[k] / dh[self.solved];
            }
        }
        g
    }
}

macro_rules! post_strike_section {
    ($n:literal, $s:literal, $m:literal) => {
        impl Section<$s, $m> for PostStrike<$n> {
            fn lift(&self, z: &SVector<f64, $m>) -> SVector<f64, $s> {
                // z: the angles but q_solved, then every rate.
                let q = self.solve_angles(&z.as_slice()[..$n - 1]);
                let mut x = SVector::<f64, $s>::zeros();
                for k in 0..$n {
                    x[2 * k] = q[k];
                    x[2 * k + 1] = z[$n - 1 + k];
                }
                x
            }

            fn coords(&self, x: &SVector<f64, $s>) -> SVector<f64, $m> {
                let mut z = SVector::<f64, $m>::zeros();
                let mut i = 0;
                for k in 0..$n {
                    if k != self.solved {
                        z[i] = x[2 * k];
                        i += 1;
                    }
                }
                for k in 0..$n {
                    z[$n - 1 + k] = x[2 * k + 1];
                }
                z
            }

            fn lift_jacobian(&self, z: &SVector<f64, $m>) -> SMatrix<f64, $s, $m> {
                let q = self.solve_angles(&z.as_slice()[..$n - 1]);
                let g = self.solved_gradient(&q);
                let mut j = SMatrix::<f64, $s, $m>::zeros();
                let mut i = 0;
                for k in 0..$n {
                    if k != self.solved {
                        j[(2 * k, i)] = 1.0;
                        j[(2 * self.solved, i)] = g[k];
                        i += 1;
                    }
                }
                for k in 0..$n {
                    j[(2 * k + 1, $n - 1 + k)] = 1.0;
                }
                j
            }

            fn coords_jacobian(&self, _x: &SVector<f64, $s>) -> SMatrix<f64, $m, $s> {
                let mut c = SMatrix::<f64, $m, $s>::zeros();
                let mut i = 0;
                for k in 0..$n {
                    if k != self.solved {
                        c[(i, 2 * k)] = 1.0;
                        i += 1;
                    }
                }
                for k in 0..$n {
                    c[($n - 1 + k, 2 * k + 1)] = 1.0;
                }
                c
            }
        }

        impl LinkageGait<$n, $s, $m> for LinkageSystem<$n> {}
    };
}

post_strike_section!(1, 2, 1);
post_strike_section!(2, 4, 3);
post_strike_section!(3, 6, 5);

/// A period-1 gait of a walking linkage.
#[derive(Clone, Debug)]
pub struct LinkageGaitReport<const S: usize, const M: usize> {
    /// x*(0+), the state just after the strike.
    pub fixed_point: SVector<f64, S>,
    /// The step's duration, s.
    pub period_s: f64,
    /// |P(z*) − z*|.
    pub residual: f64,
    /// Newton iterations.
    pub iterations: usize,
    /// Multipliers by the variational equations and the saltation matrix.
    pub multipliers: Vec<Complex<f64>>,
    /// Multipliers by central differences of the simulated return map.
    pub multipliers_fd: Vec<Complex<f64>>,
    /// The two routes' largest distance.
    pub routes_distance: f64,
}

/// Newton shooting for a linkage's period-1 gait, from a post-strike guess.
pub trait LinkageGait<const N: usize, const S: usize, const M: usize>:
    HybridSystem<S> + Sized
where
    PostStrike<N>: Section<S, M>,
{
    /// The gait from `guess` (a post-strike state; only its angles but q_solved and its rates
    /// are used), its multipliers by two routes.
    fn find_gait(
        &self,
        section: &PostStrike<N>,
        guess: &SVector<f64, S>,
        opts: &ReturnOptions,
    ) -> Result<LinkageGaitReport<S, M>, GaitError> {
        let newton = NewtonOptions {
            tol: GAIT_RESIDUAL,
            stall_tol: GAIT_RESIDUAL_FLOOR,
            max_iterations: GAIT_ITERATIONS,
        };
        let fp = newton::fixed_point(&section.coords(guess), &newton, |z| {
            let (r, j) = return_jacobian(self, section, z, opts)?;
            Ok((r.z, j, r))
        })
        .map_err(|e| match e {
            NewtonError::Start(e) => GaitError::Return(e),
            other => {
                let (residual, iterations) = other.progress().unwrap_or((f64::NAN, 0));
                GaitError::NoConvergence {
                    residual,
                    iterations,
                }
            }
        })?;
        let fd = return_jacobian_fd(self, section, &fp.z, GAIT_FD_STEP, opts)?;
        let (mv, mf) = (multipliers(&fp.jacobian), multipliers(&fd));
        Ok(LinkageGaitReport {
            fixed_point: section.lift(&fp.z),
            period_s: fp.value.time_s,
            residual: fp.residual,
            iterations: fp.iterations,
            routes_distance: spectrum_distance(&mv, &mf),
            multipliers: mv,
            multipliers_fd: mf,
        })
    }
}

/// The walking system of a linkage scenario with N links (the root's tip falling to the slope
/// is the fall).
pub fn scenario_system<const N: usize>(
    sc: &super::scenario::LinkageScenario,
) -> Result<LinkageSystem<N>, String> {
    let model = sc.linkage.model().map_err(|e| e.to_string())?;
    let root_length = sc.linkage.links[0].length_m;
    LinkageSystem::<N>::new(model, root_length, sc.slope_rad, &sc.strike)
        .and_then(|s| s.with_other_strikes(&sc.other_strikes))
        .and_then(|s| s.with_motors(&sc.motors))
        .map_err(|e| e.to_string())
}

/// A scenario's period-1 gait from `guess` (or the file's `[linkage.gait]` guess), with the
/// system and the post-strike section it lives on.
#[allow(clippy::type_complexity)]
pub fn scenario_gait<const N: usize, const S: usize, const M: usize>(
    sc: &super::scenario::LinkageScenario,
    guess: Option<&SVector<f64, S>>,
    opts: &ReturnOptions,
) -> Result<(LinkageGaitReport<S, M>, LinkageSystem<N>, PostStrike<N>), String>
where
    LinkageSystem<N>: LinkageGait<N, S, M>,
    PostStrike<N>: Section<S, M>,
{
    let sys = scenario_system::<N>(sc)?;
    let guess = match (guess, &sc.gait_guess) {
        (Some(g), _) => *g,
        (None, Some(g)) if g.len() == S => SVector::<f64, S>::from_column_slice(g),
        (None, Some(g)) => {
            return Err(format!(
                "the [linkage.gait] guess has {} numbers; {N} links need {S} (q, q̇ per link)",
                g.len()
            ));
        }
        (None, None) => {
            return Err(
                "no [linkage.gait] guess: give a post-strike state (q, q̇ per link) to start Newton from"
                    .into(),
            );
        }
    };
    let angles: [f64; N] = core::array::from_fn(|k| guess[2 * k]);
    let section = PostStrike::new(&sys, &angles).map_err(|e| e.to_string())?;
    let g = sys
        .find_gait(&section, &guess, opts)
        .map_err(|e| format!("{e} (slope {} rad)", sc.slope_rad))?;
    Ok((g, sys, section))
}

/// Samples of the drawn cycle per step.
pub const CYCLE_SAMPLES: usize = 300;

/// A state in the frames' fixed-size layout (zero past `S`).
pub fn padded<const S: usize>(x: &SVector<f64, S>) -> [f64; MAX_STATE] {
    let mut out = [0.0; MAX_STATE];
    out[..S].copy_from_slice(x.as_slice());
    out
}

/// One step of the cycle from x*(0+), sampled [`CYCLE_SAMPLES`] times (integrated at `tol`),
/// the field at each sample, and x*(T−): what the views draw and the basin's state plane is
/// sized from.
#[allow(clippy::type_complexity)]
pub fn sample_cycle<H, const S: usize>(
    sys: &H,
    x0: &SVector<f64, S>,
    period_s: f64,
    tol: f64,
) -> (
    Vec<[f64; MAX_STATE]>,
    Vec<[f64; MAX_STATE]>,
    Option<SVector<f64, S>>,
)
where
    H: crate::dynamics::HybridSystem<S> + ?Sized,
{
    let mut out = vec![padded(x0)];
    let mut field = vec![padded(&sys.field(0.0, x0))];
    let Ok(mut sim) = HybridSim::new(sys, 0.0, *x0, SimOptions::with_tol(tol)) else {
        return (out, field, None);
    };
    let dt = period_s / CYCLE_SAMPLES as f64;
    // A little past the period: the strike ends the sampling.
    for k in 1..=CYCLE_SAMPLES + 10 {
        loop {
            match sim.step(dt * k as f64) {
                Ok(StepOutcome::InternalStep) => {}
                Ok(StepOutcome::EndTime) => {
                    out.push(padded(sim.state()));
                    field.push(padded(&sys.field(sim.t(), sim.state())));
                    break;
                }
                Ok(StepOutcome::Event(ev)) => {
                    out.push(padded(&ev.pre));
                    field.push(padded(&sys.field(ev.t_s, &ev.pre)));
                    return (out, field, Some(ev.pre));
                }
                Err(_) => return (out, field, None),
            }
        }
    }
    (out, field, None)
}

/// Newton's target residual |P(z) − z|.
pub const GAIT_RESIDUAL: f64 = 1e-12;
/// Newton steps at most.
pub const GAIT_ITERATIONS: usize = 40;
/// The residual accepted when Newton stalls above [`GAIT_RESIDUAL`] (round-off of an
/// ill-conditioned model); the report carries the residual reached.
pub const GAIT_RESIDUAL_FLOOR: f64 = 1e-9;

/// Relative step of the central differences that check the multipliers (the compass's and the
/// stick's checks use the same order: truncation ~1e-10, round-off ~1e-9 at tol 1e-13).
pub const GAIT_FD_STEP: f64 = 1e-5;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::SimOptions;
    use crate::systems::compass::gait::{GaitOptions, find_gait_cold};
    use crate::systems::compass::model::CompassParams;
    use crate::systems::linkage::compass::{compass_system, to_linkage};
    use crate::systems::linkage::rimless::RimlessWheel;
    use nalgebra::{Vector2, Vector4};

    fn opts() -> ReturnOptions {
        ReturnOptions {
            sim: SimOptions::with_tol(1e-13),
            max_time_s: 10.0,
        }
    }

    /// The generic section (trailing foot found from the strike's geometry) and Newton give the
    /// compass's gait, as the compass-specific Γ+ does.
    #[test]
    fn the_generic_section_finds_the_compass_gait() {
        let p = CompassParams::default();
        let sys = compass_system(&p).unwrap();
        let hand = find_gait_cold(&p, &GaitOptions::default()).unwrap();
        let guess = to_linkage(&hand.fixed_point) + Vector4::new(0.01, 0.05, 0.0, -0.05);
        let section = PostStrike::new(&sys, &[guess[0], guess[2]]).unwrap();
        let g = sys.find_gait(&section, &guess, &opts()).unwrap();
        let want = to_linkage(&hand.fixed_point);
        assert!(
            (g.fixed_point - want).amax() < 1e-10,
            "{} vs {want}",
            g.fixed_point
        );
        assert!((g.period_s - hand.period_s).abs() < 1e-10);
        assert!(spectrum_distance(&g.multipliers, &hand.multipliers) < 1e-9);
        assert!(g.routes_distance < 1e-6, "routes {}", g.routes_distance);
    }

    #[test]
    fn the_generic_section_finds_the_rolling_wheel() {
        let w = RimlessWheel::default();
        let sys = w.system().unwrap();
        let a = w.half_angle_rad();
        let guess = Vector2::new(w.post_strike_angle_rad() + 0.02, -1.3);
        let section = PostStrike::new(&sys, &[guess[0]]).unwrap();
        let g = sys.find_gait(&section, &guess, &opts()).unwrap();
        assert!((g.fixed_point[1] + w.rolling_rate_rad_s()).abs() < 1e-10);
        let c2 = (2.0 * a).cos().powi(2);
        assert!((g.multipliers[0].re - c2).abs() < 1e-10);
    }

    /// The section's normal (the angles' gradient of the trailing foot's constraint) is
    /// orthogonal to the section: central differences of the lift along each coordinate.
    #[test]
    fn the_post_strike_normal_is_orthogonal_to_the_section() {
        let p = CompassParams::default();
        let sys = compass_system(&p).unwrap();
        let hand = find_gait_cold(&p, &GaitOptions::default()).unwrap();
        let x = to_linkage(&hand.fixed_point);
        let section = PostStrike::new(&sys, &[x[0], x[2]]).unwrap();
        let z = section.coords(&x);
        let na = section.normal_angles(&[x[0], x[2]]);
        let n = Vector4::new(na[0], 0.0, na[1], 0.0);
        for i in 0..3 {
            let mut e = nalgebra::Vector3::zeros();
            e[i] = 1e-6;
            let t = (section.lift(&(z + e)) - section.lift(&(z - e))) / 2e-6;
            assert!(
                n.dot(&t).abs() < 1e-8 * t.norm().max(1.0),
                "coordinate {i}: n·t = {}",
                n.dot(&t)
            );
        }
        assert!(n.norm() > 0.5);
    }
}
