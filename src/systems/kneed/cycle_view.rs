//! The kneed walker's gait as the linkage's views draw it: the stride sampled over both
//! phases (knee free, then locked) with its field, the sections' normals and the multipliers
//! by both routes.

use super::live::LIVE_TOL;
use super::model::{HEEL_STRIKE, KNEE_STRIKE, KneedGait, KneedState, KneedWalker};
use crate::dynamics::{HybridSim, HybridSystem, SimOptions, StepOutcome};
use crate::systems::linkage::frame::{LinkageGaitView, MAX_STATE};

/// Samples of the gait's stride in the views.
const CYCLE_SAMPLES: usize = 300;

/// The gait's stride sampled over both phases (knee free, then locked) for the views, with
/// the sections' normals and the multipliers by both routes.
pub fn gait_view(w: &KneedWalker, g: &KneedGait) -> LinkageGaitView {
    let x0 = w.lift(&g.z);
    let period = g.stride.step_time_s;
    let dt = period / CYCLE_SAMPLES as f64;
    let mut cycle = vec![padded(&x0)];
    let mut field = vec![padded(&w.field(0.0, &x0))];
    if let Ok(mut sim) = HybridSim::new(w, 0.0, x0, SimOptions::with_tol(LIVE_TOL)) {
        'outer: for k in 1..=CYCLE_SAMPLES + 10 {
            loop {
                match sim.step(dt * k as f64) {
                    Ok(StepOutcome::InternalStep) => {}
                    Ok(StepOutcome::EndTime) => {
                        cycle.push(padded(sim.state()));
                        field.push(padded(&w.field(sim.t(), sim.state())));
                        break;
                    }
                    Ok(StepOutcome::Event(ev)) if ev.guard == KNEE_STRIKE => {}
                    Ok(StepOutcome::Event(ev)) => {
                        cycle.push(padded(&ev.pre));
                        field.push(padded(&w.field(ev.t_s, &ev.pre)));
                        break 'outer;
                    }
                    Err(_) => break 'outer,
                }
            }
        }
    }
    let pre = g.stride.pre_heel;
    // Γ+: q1 + q0 = π − 2ψ (and q2 = q1): the angles' normal.
    let normal_post = vec![1.0, 0.0, 1.0, 0.0, 0.0, 0.0];
    let n = w.guard_gradient(HEEL_STRIKE, &pre);
    LinkageGaitView {
        fixed_point: padded(&x0).to_vec(),
        pre_strike: padded(&pre).to_vec(),
        period_s: period,
        cycle,
        cycle_field: field,
        cycle_dt_s: dt,
        normal_post,
        normal_pre: n.as_slice()[..MAX_STATE].to_vec(),
        multipliers: g.multipliers.clone(),
        multipliers_fd: g.multipliers_fd.clone(),
        routes_distance: g.routes_distance,
        spectral_radius: g.multipliers[0][0].hypot(g.multipliers[0][1]),
        residual: g.residual,
        route_names: ["variational", "central differences"],
    }
}

/// The state in the linkage views' padded layout.
pub fn padded(x: &KneedState) -> [f64; MAX_STATE] {
    core::array::from_fn(|k| x[k])
}
