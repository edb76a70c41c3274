//! The planned compass's cycle as the walker and its views need it: the plan, the sampled
//! closed-loop cycle, every arc's surface with γk± and F(γk−), the jumps' distances to the γ+
//! curves, and the multipliers by two routes (the return map's, the zero dynamics').

use std::sync::Arc;
use std::time::Instant;

use nalgebra::{Matrix3, Vector3, Vector4};

use super::PlannedConfig;
use super::frame::{ArcGap, PlanView};
use crate::dynamics::{ClosedLoop, HybridSim, HybridSystem, SimOptions};
use crate::methods::poincare::Section;
use crate::systems::compass::gait::{CONTROLLED_WALK_TOL, GammaPlus};
use crate::systems::compass::model::{CompassBiped, CompassState};
use crate::systems::compass::planner::{ConstraintTorque, PlannedCycle, plan_compass_cycle};
use crate::systems::compass::{GaitView, InnerJump, ReducedView};

/// Samples of the cycle kept for drawing.
const CYCLE_SAMPLES: usize = 241;
/// RK4 steps of an arc's θ̇² profile (for I of x⊥: interpolation error ~1e-7 rad²/s²).
const PROFILE_STEPS: usize = 1600;
/// A walker that does not strike within this long has a problem the status shows, s.
pub(super) const MAX_ARC_S: f64 = 5.0;

/// Plans the cycle and derives what the views and the walker need: the sampled closed-loop
/// cycle, every arc's surface Z_k with γk± and F(γk−), the distances of the jumps' images to
/// the γ+ curves, and the multipliers by two routes.
pub fn plan_view(
    model: &CompassBiped,
    config: &PlannedConfig,
    jumps: usize,
) -> Result<PlanView, String> {
    let started = Instant::now();
    let cycle = plan_of(config, jumps)?;
    let n = cycle.arcs.len();
    let profiles: Vec<Vec<[f64; 2]>> = (0..n)
        .map(|k| cycle.arc_profile(model, k, cycle.arcs[k].boundary[2], PROFILE_STEPS))
        .collect();
    let reduced: Vec<ReducedView> = (0..n).map(|k| arc_view(model, &cycle, k)).collect();
    let gaps: Vec<ArcGap> = (0..n)
        .map(|k| {
            let [_, b, _, y] = cycle.arcs[k].boundary;
            let (p, dp, _) = cycle.constraint(k, b);
            let image = model.reset(0, &Vector4::new(b, y, p, dp * y));
            ArcGap {
                own_gamma_plus: distance_to_gamma_plus(&cycle, k, &image),
                next_gamma_plus: distance_to_gamma_plus(&cycle, (k + 1) % n, &image),
            }
        })
        .collect();
    let (samples, fields, inner, pre, post) = sample_cycle(model, &cycle)?;
    let multipliers = return_map_multipliers(model, &cycle, config.params.slope_rad)?;
    let spectral_radius = multipliers
        .iter()
        .map(|m| m[0].hypot(m[1]))
        .fold(0.0, f64::max);
    let zero_dynamics_multiplier = zero_dynamics_multiplier(model, &cycle);
    let mut reduced = reduced.into_iter();
    let first = reduced.next();
    let gait = GaitView {
        slope_rad: config.params.slope_rad,
        period_s: cycle.simulated_period_s,
        fixed_point: cycle.arcs[0].start_state,
        pre_impact: pre,
        multipliers: multipliers.clone(),
        spectral_radius,
        cycle: samples,
        cycle_field: fields,
        normal_post: model.lecture_guard_normal(&post.into()).into(),
        normal_pre: model.lecture_guard_normal(&pre.into()).into(),
        newton_iterations: cycle.iterations,
        newton_residual: cycle.residual,
        solve_ms: 0.0,
        validity: None,
        reduced: first,
        more_arcs: reduced.collect(),
        inner_jumps: inner,
    };
    let plan_ms = started.elapsed().as_secs_f64() * 1e3;
    Ok(PlanView {
        cycle,
        gait: Arc::new(GaitView {
            solve_ms: plan_ms,
            ..gait
        }),
        profiles,
        gaps,
        multipliers,
        zero_dynamics_multiplier,
        plan_ms,
    })
}

/// Distance in the state space from `x` (on Γ+) to arc `k`'s γk+ = {(θk+, v, φk(θk+),
/// φk′(θk+) v)}: the positions' offset and the velocity's distance to the line v (1, φk′).
fn distance_to_gamma_plus(cycle: &PlannedCycle, k: usize, x: &CompassState) -> f64 {
    let a = cycle.arcs[k].boundary[0];
    let (p, dp, _) = cycle.constraint(k, a);
    let v = (x[1] + dp * x[3]) / (1.0 + dp * dp);
    let d = [x[0] - a, x[2] - p, x[1] - v, x[3] - dp * v];
    d.iter().map(|c| c * c).sum::<f64>().sqrt()
}

/// Arc `k`'s constraint plane as the compass's views draw it: θ over the arc (smaller end
/// first), θ*̇², φ, φ′, and F(γk−) for the band's speed factors.
fn arc_view(model: &CompassBiped, cycle: &PlannedCycle, k: usize) -> ReducedView {
    let [a, b, x, _] = cycle.arcs[k].boundary;
    let mut prof = cycle.arc_profile(model, k, x, 120);
    if prof.first().map(|p| p[0]) > prof.last().map(|p| p[0]) {
        prof.reverse();
    }
    let theta: Vec<f64> = prof.iter().map(|p| p[0]).collect();
    let theta_dot_sq = prof.iter().map(|p| p[1]).collect();
    let phi = theta.iter().map(|&t| cycle.constraint(k, t).0).collect();
    let dphi = theta.iter().map(|&t| cycle.constraint(k, t).1).collect();
    let (pb, dpb, _) = cycle.constraint(k, b);
    let speed = cycle.arcs[k].boundary[3];
    let gamma_minus_image = crate::systems::compass::frame::Z_SPEEDS
        .iter()
        .map(|s| {
            let v = s * speed;
            model.reset(0, &Vector4::new(b, v, pb, dpb * v)).into()
        })
        .collect();
    ReducedView {
        theta_plus: a,
        theta_minus: b,
        theta,
        theta_dot_sq,
        phi,
        dphi,
        gamma_minus_image,
    }
}

/// The closed-loop cycle sampled uniformly in time over all arcs (simulated under the computed
/// torque from the first arc's start), the closed-loop field at the samples, the jumps between
/// arcs, and the last arc's x(T−) and x(0+).
#[allow(clippy::type_complexity)]
fn sample_cycle(
    model: &CompassBiped,
    cycle: &PlannedCycle,
) -> Result<
    (
        Vec<[f64; 4]>,
        Vec<[f64; 4]>,
        Vec<InnerJump>,
        [f64; 4],
        [f64; 4],
    ),
    String,
> {
    let period = cycle.simulated_period_s;
    let dt = period / (CYCLE_SAMPLES - 1) as f64;
    let mut samples = Vec::with_capacity(CYCLE_SAMPLES + 4);
    let mut fields = Vec::with_capacity(CYCLE_SAMPLES + 4);
    let mut inner = Vec::new();
    let mut x: CompassState = cycle.arcs[0].start_state.into();
    let mut t = 0.0;
    let mut next_sample = 0usize;
    let n = cycle.arcs.len();
    for k in 0..n {
        let fb = ConstraintTorque::on_arc(model, cycle, k);
        let cl = ClosedLoop {
            plant: model,
            feedback: &fb,
        };
        // x(0+) of the arc: the uniform sample τ = 0 for the first arc, an extra sample at
        // the jump's instant for the others (so at_phase runs ≤ 2 samples late on arc 2).
        samples.push(x.into());
        fields.push(cl.field(t, &x).into());
        if k == 0 {
            next_sample += 1;
        }
        // Sample by sample (advance stops at the arc's impact).
        let mut sim = HybridSim::new(&cl, t, x, SimOptions::with_tol(CONTROLLED_WALK_TOL))
            .map_err(|e| e.to_string())?;
        let ev = loop {
            let target = next_sample as f64 * dt;
            match sim.advance(target.max(t)).map_err(|e| e.to_string())? {
                Some(ev) => break ev,
                None => {
                    samples.push((*sim.state()).into());
                    fields.push(cl.field(sim.t(), sim.state()).into());
                    next_sample += 1;
                    if sim.t() > t + MAX_ARC_S {
                        return Err(format!("arc {} never reached Γ−", k + 1));
                    }
                }
            }
        };
        samples.push(ev.pre.into());
        fields.push(cl.field(ev.t_s, &ev.pre).into());
        if k + 1 < n {
            inner.push(InnerJump {
                index: samples.len(),
                pre: ev.pre.into(),
                post: ev.post.into(),
            });
        } else {
            return Ok((samples, fields, inner, ev.pre.into(), ev.post.into()));
        }
        t = ev.t_s;
        x = ev.post;
    }
    Err("the planned cycle has no arcs".into())
}

/// The closed loop's return map to Γ+ over the whole cycle (all arcs) from section
/// coordinates z = (q1, q̇1, q̇2).
fn return_map(
    model: &CompassBiped,
    cycle: &PlannedCycle,
    section: &GammaPlus,
    z: &Vector3<f64>,
) -> Result<Vector3<f64>, String> {
    let (x, _) = cycle.walk(model, section.lift(z))?;
    Ok(section.coords(&x))
}

/// The closed loop's multipliers: eigenvalues of the return map's Jacobian on Γ+ by central
/// differences, by decreasing modulus.
fn return_map_multipliers(
    model: &CompassBiped,
    cycle: &PlannedCycle,
    slope_rad: f64,
) -> Result<Vec<[f64; 2]>, String> {
    let section = GammaPlus { slope_rad };
    let z0 = section.coords(&cycle.arcs[0].start_state.into());
    let mut j = Matrix3::zeros();
    for c in 0..3 {
        let h = 1e-6;
        let (mut a, mut b) = (z0, z0);
        a[c] += h;
        b[c] -= h;
        let d = (return_map(model, cycle, &section, &a)? - return_map(model, cycle, &section, &b)?)
            / (2.0 * h);
        j.set_column(c, &d);
    }
    let mut m: Vec<[f64; 2]> = j
        .complex_eigenvalues()
        .iter()
        .map(|c| [c.re, c.im])
        .collect();
    m.sort_by(|p, q| q[0].hypot(q[1]).total_cmp(&p[0].hypot(p[1])));
    Ok(m)
}

/// The hybrid zero dynamics' multiplier ∏ δk² Ψk: on arc k the reduced dynamics is linear in
/// θ̇², θ̇−² = Ψk θ̇+² + Vk (Ψk from two integrations), and the jump scales θ̇ by
/// δk = θ̇+(k+1) / θ̇−(k) (the planned boundary values).
fn zero_dynamics_multiplier(model: &CompassBiped, cycle: &PlannedCycle) -> f64 {
    let n = cycle.arcs.len();
    (0..n)
        .map(|k| {
            let [_, _, x, y] = cycle.arcs[k].boundary;
            let end = |v: f64| {
                cycle
                    .arc_profile(model, k, v, PROFILE_STEPS)
                    .last()
                    .map_or(f64::NAN, |p| p[1])
            };
            let (v0, v1) = (x, 1.05 * x);
            let psi = (end(v1) - end(v0)) / (v1 * v1 - v0 * v0);
            let delta = cycle.arcs[(k + 1) % n].boundary[2] / y;
            delta * delta * psi
        })
        .product()
}

/// The walker of `config` and its planned cycle of `jumps` arcs.
fn planned(config: &PlannedConfig, jumps: usize) -> Result<(CompassBiped, PlannedCycle), String> {
    let model = CompassBiped::new(config.params).map_err(|e| e.to_string())?;
    Ok((model, plan_of(config, jumps)?))
}

/// The cycle of `jumps` arcs that `config` asks the planner for.
fn plan_of(config: &PlannedConfig, jumps: usize) -> Result<PlannedCycle, String> {
    plan_compass_cycle(
        &config.params,
        config.basis,
        config.degree,
        jumps,
        config.step_rad,
    )
    .map_err(|e| e.to_string())
}

/// The planned cycle of `jumps` arcs as every method reads it: planned, then the closed loop's
/// return map by central differences (its contact forces are not checked yet).
pub fn cycle(config: &PlannedConfig, jumps: usize) -> Result<crate::seam::Cycle, String> {
    let (model, cycle) = planned(config, jumps)?;
    let mut multipliers = return_map_multipliers(&model, &cycle, config.params.slope_rad)?;
    multipliers.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    Ok(crate::seam::Cycle {
        period_s: cycle.simulated_period_s,
        start: crate::systems::compass::basin::STATE_NAMES
            .iter()
            .zip(cycle.arcs[0].start_state)
            .map(|(n, v)| (n.to_string(), v))
            .collect(),
        multipliers,
        map: format!("the computed-torque closed loop's cycle of {jumps} step(s)"),
        route: crate::seam::Route::Differences,
        unphysical: None,
    })
}

/// The closed loop's return map on Γ+, z = (q1, q̇1, q̇2) just after a strike, once around the
/// planned cycle (every arc under its computed torque): what a basin of the planned compass
/// walks.
pub struct PlannedReturns {
    model: CompassBiped,
    cycle: PlannedCycle,
    section: GammaPlus,
    z_star: Vector3<f64>,
    period_s: f64,
    rho: f64,
    jumps: usize,
    tol: f64,
}

/// The default slice of a planned compass's basin: the rates (q̇1, q̇2) just after the strike,
/// ±0.5 and ±2 rad/s.
const BASIN_SLICE: ([usize; 2], [f64; 2]) = ([1, 2], [0.5, 2.0]);

/// The integrator's steps a basin's return may take, every arc together (and the live walker
/// one stretch of its motion).
pub const BASIN_MAX_STEPS: u64 = 20_000;

/// The planned cycle's return map.
pub fn returns(config: &PlannedConfig, jumps: usize) -> Result<PlannedReturns, String> {
    let (model, cycle) = planned(config, jumps)?;
    let rho = return_map_multipliers(&model, &cycle, config.params.slope_rad)?
        .iter()
        .map(|m| m[0].hypot(m[1]))
        .fold(0.0, f64::max);
    Ok(PlannedReturns::of(model, cycle, rho, jumps))
}

impl PlannedReturns {
    /// The return map of `model` (at its slope) once around `cycle` of `jumps` arcs, whose
    /// return map has the spectral radius `rho`.
    pub fn of(model: CompassBiped, cycle: PlannedCycle, rho: f64, jumps: usize) -> Self {
        let section = GammaPlus {
            slope_rad: model.slope_rad(),
        };
        Self {
            z_star: section.coords(&cycle.arcs[0].start_state.into()),
            period_s: cycle.simulated_period_s,
            model,
            cycle,
            section,
            rho,
            jumps,
            tol: CONTROLLED_WALK_TOL,
        }
    }
}

impl crate::seam::Returns for PlannedReturns {
    fn coords(&self) -> Vec<String> {
        crate::systems::compass::gait::SECTION_NAMES
            .map(String::from)
            .to_vec()
    }

    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }

    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        BASIN_SLICE
    }

    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let x = self.section.lift(&Vector3::from_column_slice(z));
        // A return that needs more than BASIN_MAX_STEPS of the integrator's steps (the computed
        // torque turning singular, the step size collapsing: 7–10 s each before it gives up)
        // fails there instead of crawling on: on a 24 × 24 slice every fate is the one without
        // the limit (409 converged, 167 fell), in 7 s instead of 531 s on 2 cores.
        let mut sim = crate::dynamics::SimOptions::with_tol(self.tol);
        sim.max_steps = BASIN_MAX_STEPS;
        let (x, _) = self
            .cycle
            .walk_within(
                &self.model,
                x,
                crate::systems::compass::planner::WALK_MAX_ARC_S,
                sim,
            )
            .ok()?;
        Some(self.section.coords(&x).as_slice().to_vec())
    }

    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }

    fn words(&self) -> crate::methods::basin::FateWords {
        let (count, unit) = if self.jumps == 1 {
            ("steps", "step")
        } else {
            ("cycles", "cycle")
        };
        crate::methods::basin::FateWords {
            caught: "converged",
            count,
            fell: "fell",
            unit,
            other: "another attractor (a periodic walk)",
        }
    }

    fn period_and_radius(&self) -> (f64, f64) {
        (self.period_s, self.rho)
    }

    fn what(&self) -> &'static str {
        "planned cycle"
    }
}
