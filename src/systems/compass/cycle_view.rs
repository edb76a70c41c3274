//! The compass gait as its views draw it: the cycle sampled in time with its field, the
//! sections' normals, the multipliers, the physical checks and the constraint plane of its
//! reduced dynamics (θ*̇², φ, φ′ and F(γ−)).

use nalgebra::Vector4;

use super::frame::{GaitView, ReducedView};
use super::gait::{CONTROLLED_WALK_TOL, Gait};
use super::model::{CompassBiped, CompassState};
use super::transverse::CycleVhc;
use crate::dynamics::{HybridSim, HybridSystem, SimOptions};

/// Samples of the cycle kept for drawing.
const CYCLE_SAMPLES: usize = 241;

/// Samples the cycle and collects what the views draw.
pub(super) fn gait_view(
    model: &CompassBiped,
    g: &Gait,
    solve_ms: f64,
    vhc: Option<&CycleVhc>,
) -> GaitView {
    let mut cycle = Vec::with_capacity(CYCLE_SAMPLES);
    let mut cycle_field = Vec::with_capacity(CYCLE_SAMPLES);
    let mut push = |x: &CompassState| {
        cycle.push((*x).into());
        cycle_field.push(model.field(0.0, x).into());
    };
    push(&g.fixed_point);
    if let Ok(mut sim) = HybridSim::new(
        model,
        0.0,
        g.fixed_point,
        SimOptions::with_tol(CONTROLLED_WALK_TOL),
    ) {
        for k in 1..CYCLE_SAMPLES - 1 {
            let t = g.period_s * k as f64 / (CYCLE_SAMPLES - 1) as f64;
            match sim.advance(t) {
                Ok(None) => push(sim.state()),
                _ => break,
            }
        }
    }
    push(&g.pre_impact);
    GaitView {
        slope_rad: g.params.slope_rad,
        period_s: g.period_s,
        fixed_point: g.fixed_point.into(),
        pre_impact: g.pre_impact.into(),
        multipliers: g.multipliers.iter().map(|c| [c.re, c.im]).collect(),
        spectral_radius: g.spectral_radius(),
        cycle,
        cycle_field,
        normal_post: model.lecture_guard_normal(&g.fixed_point).into(),
        normal_pre: model.lecture_guard_normal(&g.pre_impact).into(),
        newton_iterations: g.iterations,
        newton_residual: g.residual,
        solve_ms,
        validity: Some(crate::systems::compass::validity::check(
            model,
            &g.fixed_point,
            g.period_s,
            None,
        )),
        reduced: vhc.map(|v| reduced_view(model, v)),
        more_arcs: Vec::new(),
        inner_jumps: Vec::new(),
    }
}

pub(super) fn reduced_view(model: &CompassBiped, v: &CycleVhc) -> ReducedView {
    let (a, b) = (
        v.theta_end.min(v.theta_start),
        v.theta_end.max(v.theta_start),
    );
    let theta: Vec<f64> = (0..=120).map(|k| a + (b - a) * k as f64 / 120.0).collect();
    let theta_dot_sq = theta.iter().map(|&t| v.theta_dot_sq(0, t)).collect();
    let phi = theta.iter().map(|&t| v.phi(0, t)).collect();
    let dphi = theta.iter().map(|&t| v.phi(1, t)).collect();
    // γ− on the band of Z, through the impact map.
    let th = v.theta_end;
    let speed = -v.theta_dot_sq(0, th).max(0.0).sqrt();
    let gamma_minus_image = super::frame::Z_SPEEDS
        .iter()
        .map(|s| {
            let x = Vector4::new(th, s * speed, v.phi(0, th), v.phi(1, th) * s * speed);
            model.reset(0, &x).into()
        })
        .collect();
    ReducedView {
        theta_plus: v.theta_start,
        theta_minus: v.theta_end,
        theta,
        theta_dot_sq,
        phi,
        dphi,
        gamma_minus_image,
    }
}
