//! The propeller cycle as the devil stick's views draw it: sampled uniformly in φ with its
//! field, the stick's points, the contact forces and the friction-cone margins.

use super::control::{StickController, nominal_field};
use super::frame::StickCycleView;
use super::model::StickState;

/// Samples of the cycle kept for drawing (uniform in φ).
const CYCLE_SAMPLES: usize = 241;

/// The cycle sampled uniformly in φ, and what the views draw from it.
pub fn cycle_view(c: &StickController) -> StickCycleView {
    let plan = &c.plan;
    let samples = plan.samples(CYCLE_SAMPLES);
    let cycle: Vec<[f64; 6]> = samples.iter().map(|s| s.state).collect();
    let cycle_field = cycle
        .iter()
        .map(|x| nominal_field(plan, &StickState::from(*x)).into())
        .collect();
    let points = cycle
        .iter()
        .map(|x| plan.model.points(&StickState::from(*x)))
        .collect();
    StickCycleView {
        period_s: plan.period_s,
        spin0_rad_s: plan.spin0_rad_s,
        contact_offset_m: plan.contact_offset_m(),
        residual: plan.residuals.max_abs(),
        min_margin_rad: plan.margin.min_margin_rad,
        cone_half_angle_rad: plan.margin.cone_half_angle_rad,
        normal_range_n: [plan.margin.min_normal_n, plan.margin.max_normal_n],
        forces_n: samples.iter().map(|s| s.force_n).collect(),
        cycle,
        cycle_field,
        points,
    }
}
