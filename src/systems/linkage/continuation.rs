//! A walking linkage's gaits as a family in the slope ψ for the generic continuation of
//! [`crate::methods::continuation`]: each n-fold return on the post-strike section at slope p,
//! with the product of the returns' Jacobians (variational equations + saltation). Tests check
//! it against the hand-written compass's continuation: the compass written as a linkage must
//! double its period at the same slope.

use nalgebra::{SMatrix, SVector};

use super::gait::PostStrike;
use super::hybrid::{LinkageSystem, StrikeSpec};
use super::model::LinkageModel;
use crate::dynamics::HybridSystem;
use crate::methods::continuation::{NFold, ReturnFamily};
use crate::methods::poincare::{ReturnOptions, Section, return_jacobian};

/// A linkage's gaits as a family in the slope (rad); N links, S = 2N states, M = S − 1
/// The residual accepted when Newton stalls above its tolerance on a linkage's return map
/// (the simplest walker's mass matrix has det ∝ β = 1e-6: its round-off floor is ~1e-11).
pub const LINKAGE_STALL_TOL: f64 = crate::systems::linkage::gait::GAIT_RESIDUAL_FLOOR;

/// section coordinates.
pub struct SlopeFamily<'a, const N: usize, const S: usize, const M: usize> {
    /// The derived model.
    pub model: &'a LinkageModel,
    /// The root link's length (the fall's point), m.
    pub root_length_m: f64,
    /// The gait's foot strike.
    pub strike: &'a StrikeSpec,
    /// The other strikes.
    pub other_strikes: &'a [StrikeSpec],
    /// Post-strike angles near the gaits (the section's trailing foot and lift start).
    pub reference_post: [f64; N],
    /// How each return is simulated.
    pub opts: ReturnOptions,
}

impl<const N: usize, const S: usize, const M: usize> SlopeFamily<'_, N, S, M>
where
    LinkageSystem<N>: HybridSystem<S>,
    PostStrike<N>: Section<S, M>,
{
    /// The system and its section at slope `slope_rad`.
    pub fn at(&self, slope_rad: f64) -> Result<(LinkageSystem<N>, PostStrike<N>), String> {
        let sys = LinkageSystem::<N>::new(
            self.model.clone(),
            self.root_length_m,
            slope_rad,
            self.strike,
        )
        .and_then(|s| s.with_other_strikes(self.other_strikes))
        .map_err(|e| e.to_string())?;
        let section = PostStrike::new(&sys, &self.reference_post).map_err(|e| e.to_string())?;
        Ok((sys, section))
    }
}

impl<const N: usize, const S: usize, const M: usize> ReturnFamily<M> for SlopeFamily<'_, N, S, M>
where
    LinkageSystem<N>: HybridSystem<S> + Sync,
    PostStrike<N>: Section<S, M>,
{
    type Error = String;

    fn n_fold(&self, slope_rad: f64, z0: &SVector<f64, M>, n: usize) -> Result<NFold<M>, String> {
        let (sys, section) = self.at(slope_rad)?;
        let mut z = *z0;
        let mut pts = Vec::with_capacity(n);
        let mut durations = Vec::with_capacity(n);
        let mut jac = SMatrix::<f64, M, M>::identity();
        for k in 0..n {
            pts.push(z);
            let (r, j) = return_jacobian(&sys, &section, &z, &self.opts)
                .map_err(|e| format!("step {}: {e}", k + 1))?;
            jac = j * jac;
            durations.push(r.time_s);
            z = r.z;
        }
        Ok((pts, durations, z, jac))
    }

    fn no_orbit(&self, slope_rad: f64, near: &SVector<f64, M>, reason: String) -> String {
        no_gait_at(slope_rad, near.as_slice(), &reason)
    }

    fn describe(&self, slope_rad: f64) -> String {
        describe_slope(slope_rad)
    }
}

/// A walker's family's "no orbit" in the slope: "no gait at ψ = …° near […]: reason" (the
/// linkage's and the kneed walker's).
pub fn no_gait_at(slope_rad: f64, near: &[f64], reason: &str) -> String {
    format!(
        "no gait at {} near {near:?}: {reason}",
        describe_slope(slope_rad)
    )
}

/// A slope in a family's messages: "ψ = 3.141593°".
pub fn describe_slope(slope_rad: f64) -> String {
    format!("ψ = {:.6}°", slope_rad.to_degrees())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::SimOptions;
    use crate::methods::continuation::{
        BifurcationKind, ContinuationOptions, NewtonOptions, continue_branch, find_periodic,
    };
    use crate::systems::compass::continuation as hand;
    use crate::systems::compass::gait::GaitOptions;
    use crate::systems::compass::model::CompassParams;
    use crate::systems::linkage::compass::compass_linkage;
    use nalgebra::Vector3;
    use std::f64::consts::PI;

    /// The compass linkage's period-1 branch over 4.0°..4.6° doubles its period where the
    /// hand-written compass's does (both located by the same generic continuation, each on its
    /// own model and section).
    #[test]
    fn the_compass_linkage_doubles_its_period_at_the_hand_written_slope() {
        let p = CompassParams::default().with_slope_rad(4f64.to_radians());
        let grid: Vec<f64> = (0..=6)
            .map(|k| (4.0 + 0.1 * k as f64).to_radians())
            .collect();
        // The hand-written compass.
        let gopts = GaitOptions::default();
        let start = hand::period_one(&p, &gopts).unwrap();
        let z_hand = start.points[0];
        let b = hand::continue_branch(&p, start, &grid, &hand::ContinuationOptions::default());
        let pd_hand = b
            .bifurcations
            .iter()
            .find(|b| b.kind == BifurcationKind::PeriodDoubling)
            .expect("the hand-written period doubling")
            .parameter;
        // The linkage, from the same gait (its section coordinates are the same numbers:
        // (q1, q̇1, q̇2) with the swing leg's linkage angle solved).
        let (linkage, strike) = compass_linkage(&p);
        let model = linkage.model().unwrap();
        let family = SlopeFamily::<2, 4, 3> {
            model: &model,
            root_length_m: p.a_m + p.b_m,
            strike: &strike,
            other_strikes: &[],
            reference_post: [z_hand[0], -z_hand[0] - 2.0 * p.slope_rad + PI],
            opts: ReturnOptions {
                sim: SimOptions::with_tol(1e-12),
                max_time_s: 5.0,
            },
        };
        let newton = NewtonOptions {
            tol: 1e-11,
            stall_tol: LINKAGE_STALL_TOL,
            max_iterations: 40,
        };
        let z0 = Vector3::new(z_hand[0], z_hand[1], z_hand[2]);
        let o = find_periodic(&family, grid[0], &z0, 1, &newton).unwrap();
        assert!(
            (o.points[0] - z_hand).amax() < 1e-9,
            "{} vs {z_hand}",
            o.points[0]
        );
        let opts = ContinuationOptions {
            newton,
            locate_tol: 1e-10,
            min_step: 1e-7,
            max_step: f64::INFINITY,
        };
        let b = continue_branch(&family, o, &grid, &opts);
        let pd = b
            .bifurcations
            .iter()
            .find(|b| b.kind == BifurcationKind::PeriodDoubling)
            .expect("the linkage's period doubling")
            .parameter;
        println!(
            "period doubling: hand-written ψ = {:.10}°, linkage ψ = {:.10}° ({:.1e} rad apart)",
            pd_hand.to_degrees(),
            pd.to_degrees(),
            (pd - pd_hand).abs()
        );
        assert!((pd - pd_hand).abs() < 1e-8, "{pd} vs {pd_hand}");
    }
}
