//! The devil stick's analysis as one serializable report: the planned propeller cycle, its
//! friction-cone margins, the hybrid transverse linearization, the LQR and the evidence that it
//! works (closed-loop multipliers by two routes, nonlinear contraction from the documented
//! perturbations, the open loop dropping the stick from the same starts).

use std::time::Instant;

use crate::systems::devil_stick::control::{
    SaturationCheck, StickControlError, StickController, StickLqrWeights, StickMode,
    StickPerturbation, closed_loop_monodromy, design_for, simulate,
};
use crate::systems::devil_stick::model::StickParams;
use crate::systems::devil_stick::propeller::{
    ConeMargin, CycleResiduals, PropellerShape, PropellerSpec, SearchReport,
};

/// Revolutions simulated for the evidence.
pub const EVIDENCE_REVOLUTIONS: usize = 8;

/// A complex number for JSON.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Cplx {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
    /// Modulus.
    pub abs: f64,
}

fn cplx(v: &[nalgebra::Complex<f64>]) -> Vec<Cplx> {
    v.iter()
        .map(|z| Cplx {
            re: z.re,
            im: z.im,
            abs: z.norm(),
        })
        .collect()
}

/// One perturbed start, closed and open loop.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct PerturbationEvidence {
    /// "position", "velocity" or "both".
    pub name: String,
    /// The perturbation.
    pub perturbation: StickPerturbation,
    /// Measured contraction of |x⊥| per revolution, controller on.
    pub closed_loop_contraction: Option<f64>,
    /// Revolutions completed with the controller (of [`EVIDENCE_REVOLUTIONS`]).
    pub closed_loop_revolutions: usize,
    /// Largest |Ft|, Fn applied, N.
    pub closed_loop_max_force_n: [f64; 2],
    /// Fraction of samples where the wanted force was clipped into the cone.
    pub closed_loop_saturated_fraction: f64,
    /// Why the controlled run ended early (the stick dropped), if it did.
    pub closed_loop_dropped: Option<String>,
    /// |x⊥| growth per revolution without feedback (nominal forces in time).
    pub open_loop_growth: Option<f64>,
    /// Revolutions completed open loop.
    pub open_loop_revolutions: usize,
    /// Why the open loop ended (the stick dropped).
    pub open_loop_dropped: Option<String>,
}

/// The whole analysis.
#[derive(Clone, Debug, serde::Serialize)]
pub struct StickReport {
    /// The stick.
    pub params: StickParams,
    /// J, kg·m².
    pub inertia_kg_m2: f64,
    /// What was asked for.
    pub spec: PropellerSpec,
    /// The constraint found.
    pub shape: PropellerShape,
    /// d0, m.
    pub contact_offset_m: f64,
    /// Contact point range over a revolution, m.
    pub contact_range_m: [f64; 2],
    /// φ̇(0), rad/s.
    pub spin0_rad_s: f64,
    /// Revolution period, s.
    pub period_s: f64,
    /// Cycle residuals.
    pub residuals: CycleResiduals,
    /// Largest of them.
    pub residual_max: f64,
    /// Planner iterations of the final solve.
    pub planner_iterations: usize,
    /// Singular values of the planning Jacobian.
    pub planner_singular_values: Vec<f64>,
    /// The shape search.
    pub search: SearchReport,
    /// Friction-cone margin of the nominal forces.
    pub margin: ConeMargin,
    /// |φ*(T) − 2π| of the time integration, rad.
    pub phase_closure_rad: f64,
    /// max |Dh f*| on the cycle.
    pub max_dh_f: f64,
    /// The jump matrix L (row-major).
    pub jump: Vec<Vec<f64>>,
    /// Open-loop transverse multipliers (PFL, v = 0).
    pub open_loop_multipliers: Vec<Cplx>,
    /// Closed-loop transverse multipliers (linear, L Φ_cl(T)).
    pub closed_loop_multipliers: Vec<Cplx>,
    /// Their spectral radius.
    pub closed_loop_radius: f64,
    /// Eigenvalues of the nonlinear closed loop's monodromy (variational equations + saltation;
    /// one is the trivial 1).
    pub closed_loop_variational_multipliers: Vec<Cplx>,
    /// The nonlinear closed loop's return map on φ = 0 at the cycle: its multipliers by the
    /// variational equations + saltation and by central differences (the generic methods).
    pub return_map: crate::systems::devil_stick::control::ClosedLoopReturn,
    /// Riccati periods iterated.
    pub riccati_periods: usize,
    /// Riccati periodicity residual.
    pub riccati_residual: f64,
    /// Weights.
    pub weights: StickLqrWeights,
    /// K(0) (2 × 5, row-major).
    pub gain_at_start: Vec<Vec<f64>>,
    /// max over the cycle of |K_ij|.
    pub gain_max_abs: Vec<Vec<f64>>,
    /// Perturbed runs.
    pub evidence: Vec<PerturbationEvidence>,
    /// The controlled run from the default perturbation ("both"), read as a saturation check.
    pub saturation: SaturationCheck,
    /// Set when the feedback saturates or the stick is dropped from the default perturbation:
    /// the linear ρ then misleads.
    pub saturation_warning: Option<String>,
    /// Planning time (search + final solve), ms.
    pub plan_ms: f64,
    /// Linearization + Riccati + gains, ms.
    pub design_ms: f64,
}

/// Plans, designs and gathers the evidence.
pub fn analyze_stick(
    params: &StickParams,
    spec: &PropellerSpec,
    weights: StickLqrWeights,
) -> Result<(StickReport, StickController), StickControlError> {
    weights.validate()?;
    let t0 = Instant::now();
    let plan = crate::systems::devil_stick::propeller::plan_propeller(params, spec)?;
    let plan_ms = t0.elapsed().as_secs_f64() * 1e3;
    let t1 = Instant::now();
    let ctrl = design_for(plan, weights)?;
    let design_ms = t1.elapsed().as_secs_f64() * 1e3;
    let plan = &ctrl.plan;
    let (_, var) = closed_loop_monodromy(&ctrl)?;
    let mut evidence = Vec::new();
    let mut saturation = None;
    for (name, p) in [
        ("position", StickPerturbation::POSITION),
        ("velocity", StickPerturbation::VELOCITY),
        ("both", StickPerturbation::DEFAULT),
    ] {
        let x0 = p.apply(&ctrl.start());
        let on = simulate(
            &ctrl,
            &x0,
            EVIDENCE_REVOLUTIONS,
            StickMode::Controlled,
            None,
        );
        if p == StickPerturbation::DEFAULT {
            saturation = Some(SaturationCheck::from_run(&on, EVIDENCE_REVOLUTIONS));
        }
        let off = simulate(&ctrl, &x0, EVIDENCE_REVOLUTIONS, StickMode::OpenLoop, None);
        let growth = {
            let d: Vec<f64> = off
                .transverse_at_resets
                .iter()
                .map(crate::systems::devil_stick::control::scaled_norm)
                .collect();
            (d.len() >= 2 && d[0] > 0.0)
                .then(|| (d[d.len() - 1] / d[0]).powf(1.0 / (d.len() - 1) as f64))
        };
        evidence.push(PerturbationEvidence {
            name: name.into(),
            perturbation: p,
            closed_loop_contraction: on.contraction(0),
            closed_loop_revolutions: on.revolutions(),
            closed_loop_max_force_n: on.max_force_n,
            closed_loop_saturated_fraction: on.saturated_fraction,
            closed_loop_dropped: on.dropped.clone(),
            open_loop_growth: growth,
            open_loop_revolutions: off.revolutions(),
            open_loop_dropped: off.dropped,
        });
    }
    let rows = |m: &nalgebra::SMatrix<f64, 2, 5>| -> Vec<Vec<f64>> {
        (0..2)
            .map(|i| (0..5).map(|j| m[(i, j)]).collect())
            .collect()
    };
    let mut kmax = nalgebra::SMatrix::<f64, 2, 5>::zeros();
    for k in &ctrl.riccati.k {
        kmax = kmax.zip_map(k, |a, b| a.max(b.abs()));
    }
    let rho = plan.model.params.hand_radius_m;
    let d0 = plan.contact_offset_m();
    let saturation =
        saturation.unwrap_or_else(|| SaturationCheck::run(&ctrl, EVIDENCE_REVOLUTIONS));
    let report = StickReport {
        params: plan.model.params,
        inertia_kg_m2: plan.model.params.inertia_kg_m2(),
        spec: *spec,
        shape: plan.shape,
        contact_offset_m: d0,
        contact_range_m: [d0 - std::f64::consts::TAU * rho, d0],
        spin0_rad_s: plan.spin0_rad_s,
        period_s: plan.period_s,
        residuals: plan.residuals,
        residual_max: plan.residuals.max_abs(),
        planner_iterations: plan.iterations,
        planner_singular_values: plan.singular_values.clone(),
        search: plan.search,
        margin: plan.margin,
        phase_closure_rad: ctrl.linearization.phase_closure_rad,
        max_dh_f: ctrl.linearization.max_dh_f,
        jump: (0..5)
            .map(|i| (0..5).map(|j| ctrl.linearization.jump[(i, j)]).collect())
            .collect(),
        open_loop_multipliers: cplx(&ctrl.riccati.open_loop_multipliers),
        closed_loop_multipliers: cplx(&ctrl.riccati.closed_loop_multipliers),
        closed_loop_radius: ctrl.closed_loop_radius(),
        closed_loop_variational_multipliers: cplx(&var),
        return_map: crate::systems::devil_stick::control::closed_loop_return(&ctrl)?,
        riccati_periods: ctrl.riccati.periods,
        riccati_residual: ctrl.riccati.periodicity_residual,
        weights,
        gain_at_start: rows(&ctrl.riccati.k[0]),
        gain_max_abs: rows(&kmax),
        evidence,
        saturation_warning: saturation.warning(),
        saturation,
        plan_ms,
        design_ms,
    };
    Ok((report, ctrl))
}

/// The propeller cycle as every method reads it: planned (the friction-cone shape search) and
/// its controller designed; with the controller on, the multipliers of the nonlinear closed
/// loop's return map on φ = 0 (variational equations and saltation), else the open loop's
/// (the transverse linearization's). Physical when the planned contact force stays inside the
/// friction cone with the hand pushing.
pub fn cycle(sc: &super::scenario::StickScenario) -> Result<crate::seam::Cycle, String> {
    let plan = crate::systems::devil_stick::propeller::plan_propeller(&sc.params, &sc.spec)
        .map_err(|e| e.to_string())?;
    let ctrl = design_for(plan, sc.weights).map_err(|e| e.to_string())?;
    use crate::seam::Route;
    let (multipliers, map, route) = if sc.controller_on {
        let ret = crate::systems::devil_stick::control::closed_loop_return(&ctrl)
            .map_err(|e| e.to_string())?;
        let m: Vec<[f64; 2]> = ret.variational.iter().map(|&(re, im)| [re, im]).collect();
        (
            m,
            "the transverse LQR's closed loop, per revolution",
            Route::Variational,
        )
    } else {
        (
            crate::seam::cycle::pairs(&ctrl.riccati.open_loop_multipliers),
            "the open loop (transverse linearization), per revolution",
            Route::Transverse,
        )
    };
    let mut multipliers = multipliers;
    multipliers.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    let m = &ctrl.plan.margin;
    let mut unphysical = Vec::new();
    if m.min_margin_rad < 0.0 {
        unphysical.push(format!(
            "the contact force leaves the friction cone by {:.4} rad at φ = {:.3} rad",
            -m.min_margin_rad, m.at_phi_rad
        ));
    }
    if m.min_normal_n <= 0.0 {
        unphysical.push(format!(
            "the hand would have to pull (normal force {:.4} N)",
            m.min_normal_n
        ));
    }
    let x0 = ctrl.start();
    Ok(crate::seam::Cycle {
        period_s: ctrl.plan.period_s,
        // The state's columns of the live samples (after t_s, before the forces).
        start: super::frame::SAMPLE_COLUMNS[1..7]
            .iter()
            .zip(x0.iter())
            .map(|(n, v)| (n.to_string(), *v))
            .collect(),
        multipliers,
        map: map.into(),
        route,
        unphysical: Some(unphysical),
    })
}
