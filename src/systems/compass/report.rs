//! The full analysis of the compass gait at one slope, as plain serializable data: the gait,
//! its linearized return map and multipliers by three independent routes, and the comparison
//! with the numbers printed in the lecture.
//!
//! Routes to the multipliers:
//! 1. exact: variational equations + saltation matrix ([`crate::systems::compass::gait`]);
//! 2. central differences of the return map on Γ+ (step h and h/2, Richardson-extrapolated);
//! 3. direct simulation: two walkers started at z* ± δv walk `steps` steps; the half
//!    difference d_k of their post-impact coordinates follows d_{k+1} ≈ J d_k. If the d_k keep
//!    turning (a complex dominant pair) the area |d_k × d_{k+1}| shrinks by |λ|² a step; if
//!    they align (a real dominant multiplier) |d_k| shrinks by |λ|. The measured factor is
//!    `contraction_per_step`.

use nalgebra::{Matrix3, Vector3};
use serde::Serialize;

use crate::dynamics::{HybridSystem, SimOptions};
use crate::systems::compass::gait::{
    GaitError, GaitOptions, SectionPoint, eigenvalues_sorted, find_gait, find_gait_cold,
    section_coords, section_point, walk, walk_step,
};
use crate::systems::compass::model::{
    CompassBiped, CompassParams, CompassState, LECTURE_SLOPE_RAD, LECTURE_STATED_SLOPE_DEG,
};

/// Measured contraction of a perturbed walker towards the gait.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ContractionMeasurement {
    /// Steps both perturbed walkers completed (fewer than asked if one fell).
    pub steps: usize,
    /// Size of the initial perturbation on Γ+ (along (1,1,1)/√3 in (q1, q̇1, q̇2)).
    pub perturbation: f64,
    /// |z_k − z*| of the walker started at z* + δv, k = 0..=steps.
    pub distance_to_gait: Vec<f64>,
    /// First and last step of the window the factor is measured on.
    pub window: [usize; 2],
    /// "complex pair" (area estimator) or "real" (norm estimator), decided from the data.
    pub dominant: &'static str,
    /// The measured contraction factor per step (`None` when too few steps were usable).
    pub per_step: Option<f64>,
}

/// One number of the lecture next to ours.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct LectureItem {
    /// What is compared.
    pub quantity: String,
    /// As printed in the lecture.
    pub lecture: String,
    /// Ours.
    pub ours: String,
    /// Whether ours reproduces the printed digits.
    pub agrees: bool,
    /// Why they differ, or how they were matched.
    pub explanation: String,
}

/// Everything `orbitscope analyze compass` reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct CompassReport {
    /// Slope ψ, rad.
    pub slope_rad: f64,
    /// Slope ψ, degrees.
    pub slope_deg: f64,
    /// Walker parameters.
    pub params: CompassParams,
    /// Step period Te, s.
    pub period_s: f64,
    /// x*(0+) = [q1, dq1, q2, dq2] just after impact.
    pub fixed_point: [f64; 4],
    /// x*(Te−) just before impact.
    pub pre_impact: [f64; 4],
    /// f*(0) = (q̇1, q̈1, q̇2, q̈2) at x*(0+).
    pub field_at_start: [f64; 4],
    /// m+ = ∇[cos(q1+ψ) − cos(q2+ψ)] at x*(0+).
    pub guard_normal: [f64; 4],
    /// cos of the angle between m+ and f*(0).
    pub cos_normal_field: f64,
    /// Tangent basis of TΓ+ (rows are basis vectors in (q1, dq1, q2, dq2)).
    pub section_basis: [[f64; 4]; 3],
    /// Linearized return map on TΓ+ in that basis (rows).
    pub poincare_jacobian: [[f64; 3]; 3],
    /// Multipliers from the exact Jacobian, [re, im], by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Multipliers from central differences of the return map.
    pub multipliers_fd: Vec<[f64; 2]>,
    /// Largest |J_exact − J_fd| entry.
    pub jacobian_fd_max_diff: f64,
    /// Largest multiplier modulus (exact route).
    pub spectral_radius: f64,
    /// Per-step contraction measured by simulating perturbed walkers (null if undetermined).
    pub contraction_per_step: Option<f64>,
    /// Details of that measurement.
    pub contraction: ContractionMeasurement,
    /// Newton iterations from the cold guess.
    pub newton_iterations: usize,
    /// Final Newton residual |P(z) − z|.
    pub newton_residual: f64,
    /// Relative energy change along the gait's continuous arc.
    pub arc_energy_drift: f64,
    /// The lecture's printed numbers next to ours (only for the lecture's walker at its slope,
    /// see [`lecture_applies`]; empty elsewhere).
    pub lecture_comparison: Vec<LectureItem>,
    /// Why there is no comparison, where there is none.
    pub lecture_comparison_note: Option<String>,
    /// Whether a real walker can walk the cycle (`validity` says why not).
    pub physical: bool,
    /// The physical checks: liftoff after the strike, the stance foot's normal force and
    /// friction ratio along the arc, the swing foot's clearance.
    pub validity: crate::systems::compass::validity::Validity,
}

/// The lecture's numbers describe the Goswami walker (the default parameters) at ψ = 0.05 rad,
/// which the lecture prints as 2.87°: at either slope (to 0.005°) with those parameters the
/// comparison is made, elsewhere it would compare different gaits.
pub fn lecture_applies(params: &CompassParams) -> bool {
    let deg = params.slope_rad.to_degrees();
    let at_slope = (deg - LECTURE_SLOPE_RAD.to_degrees()).abs() < 0.005
        || (deg - LECTURE_STATED_SLOPE_DEG).abs() < 0.005;
    at_slope && params.with_slope_rad(LECTURE_SLOPE_RAD) == CompassParams::default()
}

fn arr4(x: &CompassState) -> [f64; 4] {
    [x[0], x[1], x[2], x[3]]
}

fn rows3(m: &Matrix3<f64>) -> [[f64; 3]; 3] {
    core::array::from_fn(|i| core::array::from_fn(|j| m[(i, j)]))
}

fn complex_list(v: &[nalgebra::Complex<f64>]) -> Vec<[f64; 2]> {
    v.iter().map(|c| [c.re, c.im]).collect()
}

/// Central-difference Jacobian of the return map on Γ+ at z: step h and h/2 combined by
/// Richardson extrapolation (error O(h⁴) plus integration noise / h).
pub fn return_map_jacobian_fd(
    model: &CompassBiped,
    z: &SectionPoint,
    h: f64,
    opts: &GaitOptions,
) -> Result<Matrix3<f64>, GaitError> {
    let p = |z: &SectionPoint| -> Result<SectionPoint, GaitError> {
        Ok(section_coords(
            &walk_step(model, &section_point(model, z), opts, 0)?.post,
        ))
    };
    let central = |h: f64| -> Result<Matrix3<f64>, GaitError> {
        let mut j = Matrix3::zeros();
        for c in 0..3 {
            let mut e = Vector3::zeros();
            e[c] = h;
            let col = (p(&(z + e))? - p(&(z - e))?) / (2.0 * h);
            j.set_column(c, &col);
        }
        Ok(j)
    };
    let j1 = central(h)?;
    let j2 = central(0.5 * h)?;
    Ok((j2 * 4.0 - j1) / 3.0)
}

/// Walks two walkers from z* ± δv for up to `steps` steps and measures the contraction per
/// step (or growth, for an unstable gait) on the steps where the difference of the two walkers
/// is both linear (δ|d_k| ≤ 1e-3) and above the integration noise (1e4 × rtol).
///
/// A walker that falls simply ends its sequence: the measurement uses the steps before.
pub fn measure_contraction(
    model: &CompassBiped,
    z_star: &SectionPoint,
    steps: usize,
    delta: f64,
    opts: &GaitOptions,
) -> ContractionMeasurement {
    let v = Vector3::new(1.0, 1.0, 1.0).normalize();
    let walk_from = |z0: SectionPoint| -> Vec<SectionPoint> {
        let w = walk(model, &section_point(model, &z0), steps, opts);
        std::iter::once(z0)
            .chain(w.steps.iter().map(|s| section_coords(&s.post)))
            .collect()
    };
    let plus = walk_from(z_star + v * delta);
    let minus = walk_from(z_star - v * delta);
    let d: Vec<Vector3<f64>> = plus
        .iter()
        .zip(&minus)
        .map(|(a, b)| (a - b) / (2.0 * delta))
        .collect();
    let noise = 1e4 * opts.sim.integrator.rtol;
    let valid = |k: usize| {
        let s = d[k].norm() * delta;
        s > noise && s <= 1e-3
    };
    // The contiguous run of valid steps from the start; measure on its tail from step 12 on
    // (the faster modes have died out by then) when it is long enough.
    let mut last = 0;
    while last + 1 < d.len() && valid(last + 1) {
        last += 1;
    }
    let first = 12.min(last.saturating_sub(2));
    let (dominant, per_step) = if last < first + 2 {
        ("undetermined", None)
    } else {
        let (k0, k1) = (first, last - 1);
        let span = (k1 - k0) as f64;
        let aligned = (k0..k1).all(|k| {
            let c = d[k].dot(&d[k + 1]) / (d[k].norm() * d[k + 1].norm());
            c.abs() > 1.0 - 1e-6
        });
        if aligned {
            ("real", Some((d[k1].norm() / d[k0].norm()).powf(1.0 / span)))
        } else {
            let area = |k: usize| d[k].cross(&d[k + 1]).norm();
            ("complex pair", Some((area(k1) / area(k0)).powf(0.5 / span)))
        }
    };
    ContractionMeasurement {
        steps: plus.len().min(minus.len()) - 1,
        perturbation: delta,
        distance_to_gait: plus.iter().map(|z| (z - z_star).norm()).collect(),
        window: [first, last.saturating_sub(1)],
        dominant,
        per_step,
    }
}

/// Subscript digits, for the components of a vector written as the lecture writes them
/// (f*(0)₁ … f*(0)₄).
const SUBSCRIPTS: [&str; 10] = ["₀", "₁", "₂", "₃", "₄", "₅", "₆", "₇", "₈", "₉"];

fn round_to(x: f64, digits: i32) -> f64 {
    let s = 10f64.powi(digits);
    (x * s).round() / s
}

/// Runs the whole analysis at the given parameters from a cold start.
pub fn analyze_compass(params: &CompassParams) -> Result<CompassReport, GaitError> {
    let opts = GaitOptions::default();
    let model = CompassBiped::new(*params)?;
    let gait = find_gait_cold(params, &opts)?;
    let z_star = section_coords(&gait.fixed_point);
    let f0 = model.field(0.0, &gait.fixed_point);
    let m_plus = model.lecture_guard_normal(&gait.fixed_point);
    let cos_normal_field = m_plus.dot(&f0) / (m_plus.norm() * f0.norm());

    let fd_opts = GaitOptions {
        sim: SimOptions::with_tol(1e-13),
        ..opts
    };
    let j_fd = return_map_jacobian_fd(&model, &z_star, 1e-4, &fd_opts)?;
    let mult_fd = eigenvalues_sorted(&j_fd);
    let contraction = measure_contraction(&model, &z_star, 40, 1e-4, &fd_opts);

    // Energy along the arc: start and end of the continuous motion.
    let e0 = model.energy_j(&gait.fixed_point);
    let e1 = model.energy_j(&gait.pre_impact);
    let arc_energy_drift = (e1 - e0).abs() / e0.abs().max(f64::MIN_POSITIVE);

    let (lecture_comparison, lecture_comparison_note) = if lecture_applies(params) {
        (
            lecture_comparison(params, &gait.period_s, &f0, &m_plus, &opts),
            None,
        )
    } else {
        (
            Vec::new(),
            Some(format!(
                "not compared with the lecture: its numbers are for the Goswami walker (m = 5 kg, \
                 m_H = 10 kg, a = b = 0.5 m) at psi = 0.05 rad (printed 2.87 deg); this is psi = \
                 {:.4} deg{}",
                params.slope_rad.to_degrees(),
                if params.with_slope_rad(LECTURE_SLOPE_RAD) == CompassParams::default() {
                    ""
                } else {
                    " with other walker parameters"
                }
            )),
        )
    };
    let basis = crate::systems::compass::gait::section_basis();
    let validity =
        crate::systems::compass::validity::check(&model, &gait.fixed_point, gait.period_s, None);
    Ok(CompassReport {
        slope_rad: params.slope_rad,
        slope_deg: params.slope_rad.to_degrees(),
        params: *params,
        period_s: gait.period_s,
        fixed_point: arr4(&gait.fixed_point),
        pre_impact: arr4(&gait.pre_impact),
        field_at_start: arr4(&f0),
        guard_normal: arr4(&m_plus),
        cos_normal_field,
        section_basis: core::array::from_fn(|c| core::array::from_fn(|r| basis[(r, c)])),
        poincare_jacobian: rows3(&gait.jacobian),
        multipliers: complex_list(&gait.multipliers),
        multipliers_fd: complex_list(&mult_fd),
        jacobian_fd_max_diff: (gait.jacobian - j_fd).abs().max(),
        spectral_radius: gait.spectral_radius(),
        contraction_per_step: contraction.per_step,
        contraction,
        newton_iterations: gait.iterations,
        newton_residual: gait.residual,
        arc_energy_drift,
        lecture_comparison,
        lecture_comparison_note,
        physical: validity.physical,
        validity,
    })
}

/// The lecture's printed numbers, each next to ours with an explanation.
///
/// Only made where [`lecture_applies`]; every explanation is computed from our numbers.
fn lecture_comparison(
    params: &CompassParams,
    period_s: &f64,
    f0: &CompassState,
    m_plus: &CompassState,
    opts: &GaitOptions,
) -> Vec<LectureItem> {
    let mut items = Vec::new();
    // Slope: which one reproduces the printed period?
    let stated = params.with_slope_rad(LECTURE_STATED_SLOPE_DEG.to_radians());
    let guess = SectionPoint::from(crate::systems::compass::gait::DEFAULT_GUESS);
    let t_stated = find_gait(&stated, &guess, opts).map(|g| g.period_s).ok();
    let t_rad = find_gait(&params.with_slope_rad(LECTURE_SLOPE_RAD), &guess, opts)
        .map(|g| g.period_s)
        .ok();
    items.push(LectureItem {
        quantity: "slope ψ".into(),
        lecture: "2.87 deg".into(),
        ours: format!(
            "{:.6} rad = {:.4} deg",
            params.slope_rad,
            params.slope_rad.to_degrees()
        ),
        // As the lecture prints it (to 0.01°), like every other row: 0.05 rad (2.8648°)
        // prints as 2.86°, 2.865° as 2.87°.
        agrees: round_to(params.slope_rad.to_degrees(), 2) == LECTURE_STATED_SLOPE_DEG,
        explanation: format!(
            "Te = {} s at 0.05 rad (2.8648 deg) and {} s at exactly 2.87 deg; the printed 0.7324 s \
             comes from 0.05 rad, which the lecture prints as 2.87 deg (it is 2.86 deg to that precision)",
            t_rad.map_or("n/a".into(), |t| format!("{t:.6}")),
            t_stated.map_or("n/a".into(), |t| format!("{t:.6}")),
        ),
    });
    items.push(LectureItem {
        quantity: "Te".into(),
        lecture: "0.7324 s".into(),
        ours: format!("{period_s:.6} s"),
        agrees: round_to(*period_s, 4) == 0.7324,
        explanation: "rounded to the printed 4 decimals".into(),
    });
    let printed = [(-1.08, 2), (3.8, 1), (-0.39, 2), (11.47, 2)];
    let names = ["dq1", "ddq1", "dq2", "ddq2"];
    for (i, ((value, digits), name)) in printed.iter().zip(names).enumerate() {
        let rounded = round_to(f0[i], *digits);
        let truncated = (f0[i] * 10f64.powi(*digits)).trunc() / 10f64.powi(*digits);
        let (agrees, explanation) = if rounded == *value {
            (true, format!("rounded to the printed {digits} decimals"))
        } else if truncated == *value {
            (
                true,
                format!(
                    "the lecture truncates here: ours rounds to {rounded}, truncates to {truncated}"
                ),
            )
        } else {
            (false, format!("ours rounds to {rounded}"))
        };
        items.push(LectureItem {
            quantity: format!("f*(0){} ({name})", SUBSCRIPTS[i + 1]),
            lecture: format!("{value}"),
            ours: format!("{:.6}", f0[i]),
            agrees,
            explanation,
        });
    }
    let printed_m = CompassState::new(-0.26, 0.0, 0.26, 0.0);
    items.push(LectureItem {
        quantity: "m+".into(),
        lecture: "[-0.26, 0, 0.26, 0]".into(),
        ours: format!("[{:.4}, 0, {:.4}, 0]", m_plus[0], m_plus[2]),
        agrees: round_to(m_plus[0], 2) == -0.26 && round_to(m_plus[2], 2) == 0.26,
        explanation: format!(
            "m+ = (-sin(q1+psi), 0, sin(q2+psi), 0); on the impact branch q2 + psi = -(q1 + psi), \
             so its 1st and 3rd entries are equal ({:.4} and {:.4}); the printed +0.26 has a sign \
             slip (magnitude {})",
            m_plus[0],
            m_plus[2],
            if round_to(m_plus[2].abs(), 2) == 0.26 {
                "agrees"
            } else {
                "differs too"
            }
        ),
    });
    let cos_ours = m_plus.dot(f0) / (m_plus.norm() * f0.norm());
    let dot_printed = printed_m.dot(f0);
    let cos_printed = dot_printed / (printed_m.norm() * f0.norm());
    items.push(LectureItem {
        quantity: "cos(m+, f*(0))".into(),
        lecture: "0.18".into(),
        ours: format!("{cos_ours:.4}"),
        agrees: round_to(cos_ours, 2) == 0.18,
        explanation: format!(
            "with the printed m+ the plain dot product m+ . f*(0) is {dot_printed:.4} (the printed \
             0.18) but its cosine is {cos_printed:.4}; with the correct m+ the cosine is \
             {cos_ours:.4}: the printed value looks like an unnormalized dot product"
        ),
    });
    items
}
