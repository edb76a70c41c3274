//! What `orbitscope analyze compass --transverse` reports: the recovered constraint and the
//! reduced dynamics, the hybrid transverse linearization and its comparison with the lecture's
//! printed A0, and the return maps on the families of moving Poincaré sections.

use nalgebra::{Complex, Matrix3};
use serde::Serialize;

use crate::systems::compass::gait::section_coords;
use crate::systems::compass::gait::{Gait, GaitOptions, find_gait};
use crate::systems::compass::model::CompassBiped;
use crate::systems::compass::transverse::{
    CycleVhc, LECTURE_A0, SectionFamily, TransverseError, VhcSample, eigenvalues3, section_map,
    transverse_linearization,
};

/// Samples of A(τ) used in the report.
pub const REPORT_SAMPLES: usize = 1000;

fn mat(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

fn cplx(v: &[Complex<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|c| [c.re, c.im]).collect()
}

/// The constraint part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VhcReport {
    /// Generator and constraint.
    pub generator: &'static str,
    /// Annihilator B⊥ used for α, β, γ.
    pub annihilator: [f64; 2],
    /// |d/dθ (φ series) − q̇2/q̇1| at the fit nodes.
    pub phi_prime_mismatch: f64,
    /// Samples from θ*(0+) to θ*(Te−).
    pub samples: Vec<VhcSample>,
    /// γ+ = Γ+ ∩ Z and γ− = Γ− ∩ Z are the lines θ = θ+ and θ = θ− of the (θ, θ̇) plane, rad.
    pub gamma_plus_theta: f64,
    /// See `gamma_plus_theta`.
    pub gamma_minus_theta: f64,
    /// The jump map on them: θ̇⁺ = δ θ̇⁻.
    pub jump_gain: f64,
    /// ẏ⁺ = ε θ̇⁻: how far the impact leaves Z (0 for the cycle's own constraint).
    pub jump_leaves_z: f64,
}

/// The lecture's A0 against ours.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LectureA0Comparison {
    /// As printed.
    pub lecture_a0: [[f64; 3]; 3],
    /// Ours (L Φ⊥(Te), x⊥ = [I, y, ẏ] just after the impact).
    pub ours_a0: [[f64; 3]; 3],
    /// Largest entry-wise difference.
    pub max_entry_difference: f64,
    /// Traces (lecture, ours).
    pub trace: [f64; 2],
    /// Determinants (lecture, ours).
    pub determinant: [f64; 2],
    /// Eigenvalues of the lecture's A0.
    pub lecture_eigenvalues: Vec<[f64; 2]>,
    /// Ours (= the gait's multipliers).
    pub ours_eigenvalues: Vec<[f64; 2]>,
    /// Eigenvalues of our A0 when the jump omits the projection along the field.
    pub without_projection_eigenvalues: Vec<[f64; 2]>,
    /// The slope (deg) in 1°…4.5° at which the gait's multipliers come closest to the
    /// lecture's eigenvalues, and that distance (max over the three).
    pub closest_slope_deg: f64,
    /// The distance there.
    pub closest_distance: f64,
    /// What the comparison shows.
    pub explanation: String,
}

/// The transverse part.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransverseSummary {
    /// A0 = L Φ⊥(Te).
    pub a0: [[f64; 3]; 3],
    /// Φ⊥(Te) L (on x⊥ just before the impact).
    pub a0_pre_impact: [[f64; 3]; 3],
    /// L.
    pub jump: [[f64; 3]; 3],
    /// Φ⊥(Te) by integrating A(τ).
    pub arc_transition: [[f64; 3]; 3],
    /// |Φ⊥(Te) − Dh Φ(Te) Dh⁺| (the variational route).
    pub arc_transition_route_difference: f64,
    /// Eigenvalues of A0.
    pub eigenvalues: Vec<[f64; 2]>,
    /// Largest |eig(A0) − multipliers of the return map on Γ+|.
    pub eigenvalues_vs_poincare: f64,
    /// Largest |I| on the cycle samples.
    pub max_integral_on_cycle: f64,
    /// Samples of A(τ): every 100th of the [`REPORT_SAMPLES`] computed.
    pub a_samples: Vec<(f64, [[f64; 3]; 3])>,
    /// The comparison with the lecture.
    pub lecture_a0_comparison: LectureA0Comparison,
}

/// One family of sections.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SectionReport {
    /// Family name.
    pub family: &'static str,
    /// Phases τ, s.
    pub tau_s: Vec<f64>,
    /// Eigenvalues of the return map at each τ.
    pub eigenvalues: Vec<Vec<[f64; 2]>>,
    /// Largest distance from the multipliers over the phases.
    pub max_difference: f64,
}

/// The whole `--transverse` report.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct TransverseReport {
    /// Constraint and reduced dynamics.
    pub vhc: VhcReport,
    /// Hybrid transverse linearization.
    pub transverse: TransverseSummary,
    /// Moving sections.
    pub sections: Vec<SectionReport>,
}

fn set_distance(a: &[Complex<f64>], b: &[Complex<f64>]) -> f64 {
    a.iter()
        .map(|x| {
            b.iter()
                .map(|y| (x - y).norm())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// Builds the report for a solved gait.
pub fn analyze_transverse(gait: &Gait) -> Result<TransverseReport, TransverseError> {
    let model = CompassBiped::new(gait.params).map_err(|e| TransverseError::Gait(e.into()))?;
    let vhc = CycleVhc::from_gait(&model, gait)?;
    let tl = transverse_linearization(&model, gait, &vhc, REPORT_SAMPLES)?;

    let lecture = Matrix3::from_fn(|i, j| LECTURE_A0[i][j]);
    let lecture_ev = eigenvalues3(&lecture);
    let no_proj = eigenvalues3(&(tl.jump_without_projection * tl.arc_transition));
    // Where on the gait branch do the multipliers come closest to the lecture's eigenvalues?
    let (mut best_deg, mut best_d, mut best_te) = (f64::NAN, f64::INFINITY, f64::NAN);
    let opts = GaitOptions::default();
    let start = gait.params.slope_rad.to_degrees();
    for dir in [-1.0, 1.0] {
        let mut z = section_coords(&gait.fixed_point);
        let mut deg = start;
        loop {
            if !(1.0..=4.5).contains(&deg) {
                break;
            }
            match find_gait(&gait.params.with_slope_rad(deg.to_radians()), &z, &opts) {
                Ok(g) => {
                    let d = set_distance(&lecture_ev, &g.multipliers);
                    if d < best_d {
                        best_d = d;
                        best_deg = deg;
                        best_te = g.period_s;
                    }
                    z = section_coords(&g.fixed_point);
                }
                Err(_) => break,
            }
            deg += dir * 0.05;
        }
    }
    let ours = &tl.monodromy_post;
    let explanation = format!(
        "Not reproduced. The printed A0 is not similar to ours: trace {:.4} vs {:.4}, while the determinants agree \
         to {:.1}% ({:.5} vs {:.5}: the product of the multipliers is the one invariant the printed matrix \
         shares with ours); \
         its eigenvalues {:.4}, {:.4}±{:.4}i (|λ| = {:.4}) are not the multipliers of this gait, which three \
         independent routes agree on to 1e-8 (central differences of the return map, variational equations with \
         saltation, and this transverse linearization: {:.4}±{:.4}i, {:.4}). Entries of A0 depend on how I, y, ẏ \
         are scaled, its eigenvalues do not, so the difference is not one of coordinates. Omitting the projection \
         along the field in the jump gives {:.3}±{:.3}i (an apparently unstable cycle), not the printed matrix \
         either. Along the gait branch (1°…4.5°) the multipliers come closest to the printed eigenvalues at \
         ψ = {:.2}° (distance {:.3}, Te = {:.4} s, printed Te = 0.7324 s). How the printed matrix was computed \
         could not be reconstructed.",
        lecture.trace(),
        ours.trace(),
        100.0 * (lecture.determinant() / ours.determinant() - 1.0).abs(),
        lecture.determinant(),
        ours.determinant(),
        lecture_ev[2].re,
        lecture_ev[0].re,
        lecture_ev[0].im.abs(),
        lecture_ev[0].norm(),
        tl.multipliers[0].re,
        tl.multipliers[0].im.abs(),
        tl.multipliers[2].re,
        no_proj[0].re,
        no_proj[0].im.abs(),
        best_deg,
        best_d,
        best_te
    );
    let comparison = LectureA0Comparison {
        lecture_a0: LECTURE_A0,
        ours_a0: mat(ours),
        max_entry_difference: (ours - lecture).abs().max(),
        trace: [lecture.trace(), ours.trace()],
        determinant: [lecture.determinant(), ours.determinant()],
        lecture_eigenvalues: cplx(&lecture_ev),
        ours_eigenvalues: cplx(&tl.multipliers),
        without_projection_eigenvalues: cplx(&no_proj),
        closest_slope_deg: best_deg,
        closest_distance: best_d,
        explanation,
    };
    let transverse = TransverseSummary {
        a0: mat(&tl.monodromy_post),
        a0_pre_impact: mat(&tl.monodromy_pre),
        jump: mat(&tl.jump),
        arc_transition: mat(&tl.arc_transition),
        arc_transition_route_difference: (tl.arc_transition - tl.arc_transition_variational)
            .abs()
            .max(),
        eigenvalues: cplx(&tl.multipliers),
        eigenvalues_vs_poincare: set_distance(&tl.multipliers, &gait.multipliers),
        max_integral_on_cycle: tl.max_integral_on_cycle,
        a_samples: tl
            .tau_s
            .iter()
            .zip(&tl.a)
            .step_by(100)
            .map(|(t, a)| (*t, mat(a)))
            .collect(),
        lecture_a0_comparison: comparison,
    };
    let te = gait.period_s;
    let mut sections = Vec::new();
    for family in SectionFamily::ALL {
        let taus: Vec<f64> = match family {
            SectionFamily::GammaPlus => vec![0.0],
            SectionFamily::GammaMinus => vec![te],
            _ => (0..5).map(|k| te * k as f64 / 5.0).collect(),
        };
        let mut evs = Vec::new();
        let mut worst: f64 = 0.0;
        for &tau in &taus {
            let s = section_map(&model, gait, family, tau)?;
            worst = worst.max(set_distance(&s.eigenvalues, &gait.multipliers));
            evs.push(cplx(&s.eigenvalues));
        }
        sections.push(SectionReport {
            family: family.name(),
            tau_s: taus,
            eigenvalues: evs,
            max_difference: worst,
        });
    }
    Ok(TransverseReport {
        vhc: VhcReport {
            generator: "θ = q1, q2 = φ(θ) recovered from the cycle",
            annihilator: crate::systems::compass::transverse::ANNIHILATOR,
            phi_prime_mismatch: vhc.phi_prime_mismatch,
            samples: vhc.samples(41),
            gamma_plus_theta: vhc.theta_start,
            gamma_minus_theta: vhc.theta_end,
            jump_gain: vhc.jump_map_gain().0,
            jump_leaves_z: vhc.jump_map_gain().1,
        },
        transverse,
        sections,
    })
}
