//! A linkage's gait as its views draw it: the cycle sampled over one step (of the passive
//! walker or its closed loop), the sections' normals and the multipliers by two routes.

use nalgebra::{Complex, SVector};

use super::frame::LinkageGaitView;
use super::gait::{PostStrike, sample_cycle};
use super::hybrid::{FOOT_STRIKE, LinkageSystem};
use super::live::LIVE_TOL;

/// The multipliers a gait view shows, by its two routes.
pub(super) struct Routes {
    pub spectral_radius: f64,
    pub first: Vec<[f64; 2]>,
    pub second: Vec<[f64; 2]>,
    pub distance: f64,
    pub names: [&'static str; 2],
}

/// The gait view of the cycle through `x_star`: `cycle_sys` (the passive walker, or the
/// closed loop) sampled over one step, the post-strike section's normal at x*(0+) and the
/// strike guard's of `sys` at x*(T−).
#[allow(clippy::too_many_arguments)]
pub(super) fn cycle_view<H, const N: usize, const S: usize>(
    cycle_sys: &H,
    sys: &LinkageSystem<N>,
    section: &PostStrike<N>,
    x_star: &SVector<f64, S>,
    period_s: f64,
    routes: Routes,
    residual: f64,
) -> LinkageGaitView
where
    H: crate::dynamics::HybridSystem<S> + ?Sized,
    LinkageSystem<N>: crate::dynamics::HybridSystem<S>,
{
    let (cycle, cycle_field, pre) = sample_cycle(cycle_sys, x_star, period_s, LIVE_TOL);
    let q_post: [f64; N] = core::array::from_fn(|k| x_star[2 * k]);
    let np = section.normal_angles(&q_post);
    let normal_post = (0..S)
        .map(|i| if i % 2 == 0 { np[i / 2] } else { 0.0 })
        .collect();
    let normal_pre = pre.map_or_else(Vec::new, |p| {
        crate::dynamics::HybridSystem::guard_gradient(sys, FOOT_STRIKE, &p)
            .as_slice()
            .to_vec()
    });
    LinkageGaitView {
        fixed_point: x_star.as_slice().to_vec(),
        pre_strike: pre.map_or_else(Vec::new, |p| p.as_slice().to_vec()),
        period_s,
        cycle,
        cycle_field,
        cycle_dt_s: period_s / super::gait::CYCLE_SAMPLES as f64,
        normal_post,
        normal_pre,
        spectral_radius: routes.spectral_radius,
        multipliers: routes.first,
        multipliers_fd: routes.second,
        routes_distance: routes.distance,
        residual,
        route_names: routes.names,
    }
}

pub(super) fn pairs(v: &[Complex<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|c| [c.re, c.im]).collect()
}
