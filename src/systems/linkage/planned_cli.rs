//! `analyze` and `simulate` for a planned linkage (a file with `[linkage.plan]`, the torso
//! biped): the cycle planned on its constraint, the zero dynamics' multiplier, the open-loop
//! (v = 0) and closed-loop (transverse LQR) multipliers by two routes each, and walks from a
//! push under the chosen controller.

use anyhow::{Result, bail};

use super::gait::scenario_system;
use super::scenario::LinkageScenario;
use super::stabilize::{
    Design, MultiplierRoutes, Stabilizer, design, multiplier_routes, push, walk,
};
use super::vhc::{ConstraintTorque, LINKS, PlannedGait, plan};

/// Plans and designs; the times of both, ms.
pub(super) fn planned(source: &str, sc: &LinkageScenario) -> Result<(Design, f64, f64)> {
    if sc.linkage.links.len() != LINKS {
        bail!(
            "{source}: a planned linkage has {LINKS} links here, the file has {}",
            sc.linkage.links.len()
        );
    }
    let sys = scenario_system::<LINKS>(sc).map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let Some(spec) = &sc.plan else {
        bail!("{source} has no [linkage.plan]");
    };
    let t0 = std::time::Instant::now();
    let gait = plan(&sys, spec).map_err(|e| anyhow::anyhow!("{source}: planning: {e}"))?;
    let t1 = std::time::Instant::now();
    let Some(weights) = &sc.lqr else {
        bail!("{source} has no [linkage.lqr]: the planned cycle needs a controller to analyze");
    };
    let d = design(&sys, &gait, weights).map_err(|e| anyhow::anyhow!("{source}: LQR: {e}"))?;
    let t2 = std::time::Instant::now();
    Ok((
        d,
        (t1 - t0).as_secs_f64() * 1e3,
        (t2 - t1).as_secs_f64() * 1e3,
    ))
}

/// Multipliers (re, im) as one line.
pub(crate) fn fmt(v: &[[f64; 2]]) -> String {
    v.iter()
        .map(|[re, im]| {
            if im.abs() < 1e-12 {
                format!("{re:+.8}")
            } else {
                format!("{re:+.8} {im:+.8}i")
            }
        })
        .collect::<Vec<_>>()
        .join(", ")
}

fn radius(v: &[[f64; 2]]) -> f64 {
    v.iter().map(|c| c[0].hypot(c[1])).fold(0.0, f64::max)
}

fn routes_json(r: &MultiplierRoutes) -> serde_json::Value {
    serde_json::json!({
        "transverse_monodromy": r.transverse,
        "return_map_variational": r.return_map,
        "routes_distance": r.distance,
        "spectral_radius": radius(&r.transverse),
    })
}

fn gait_json(g: &PlannedGait) -> serde_json::Value {
    serde_json::json!({
        "boundary_theta_plus_minus_rad_rad_s": g.boundary,
        "fixed_point": g.start_state,
        "pre_impact": g.pre_impact_state,
        "period_s": g.period_s,
        "step_length_m": g.step_length_m,
        "speed_m_s": g.step_length_m / g.period_s,
        "max_torque_nm": g.max_torque_nm,
        "min_theta_dot_sq": g.min_theta_dot_sq,
        "residual": g.residual,
        "iterations": g.iterations,
        "simulated_return_error": g.simulated_return_error,
        "simulated_period_s": g.simulated_period_s,
        "constraint_bezier": g.constraint.phi.iter().map(|p| p.coeffs.clone()).collect::<Vec<_>>(),
    })
}

/// `analyze --scenario` of a planned linkage.
pub fn analyze(source: &str, sc: &LinkageScenario, json: bool) -> Result<()> {
    let (d, plan_ms, design_ms) = planned(source, sc)?;
    let (open, closed) =
        multiplier_routes(&d).map_err(|e| anyhow::anyhow!("{source}: multipliers: {e}"))?;
    let g = &d.gait;
    let motors: Vec<&str> = sc.motors.iter().map(|m| m.name.as_str()).collect();
    if json {
        let v = serde_json::json!({
            "scenario": source,
            "links": sc.linkage.links.iter().map(|l| l.name.clone()).collect::<Vec<_>>(),
            "motors": motors,
            "slope_rad": sc.slope_rad,
            "planned_cycle": gait_json(g),
            "period_s": d.linearization.period_s,
            "fixed_point": g.start_state,
            "zero_dynamics_multiplier": g.zero_dynamics_multiplier,
            "open_loop_multipliers": routes_json(&open),
            "closed_loop_multipliers": routes_json(&closed),
            "lqr": {
                "q": d.weights.q, "r": d.weights.r, "q_jump": d.weights.q_jump,
                "max_torque_nm": d.weights.max_torque_nm,
                "riccati_periods": d.riccati.periods,
                "periodicity_residual": d.riccati.periodicity_residual,
            },
            "plan_ms": plan_ms,
            "design_ms": design_ms,
        });
        crate::outln!("{v}");
        return Ok(());
    }
    let names: Vec<&str> = sc.linkage.links.iter().map(|l| l.name.as_str()).collect();
    crate::outln!(
        "Linkage {source}: {} links ({}), motors {}, slope {:.6} rad; derived M(q), C(q, q̇)q̇, G(q)",
        names.len(),
        names.join(", "),
        motors.join(", "),
        sc.slope_rad
    );
    let [a, b, x, y] = g.boundary;
    crate::outln!(
        "  planned cycle on q_k = φ_k(θ) (Bézier degree {}), θ = {}'s angle: (θ+, θ−) = ({a:+.6}, {b:+.6}) rad, (θ̇+, θ̇−) = ({x:+.6}, {y:+.6}) rad/s",
        g.constraint.phi[0].coeffs.len() - 1,
        names[0]
    );
    crate::outln!(
        "  step {:.6} s, length {:.4} m, speed {:.4} m/s; torques up to [{}] N·m; min θ̇² {:.4}",
        g.period_s,
        g.step_length_m,
        g.step_length_m / g.period_s,
        g.max_torque_nm
            .iter()
            .map(|v| format!("{v:.2}"))
            .collect::<Vec<_>>()
            .join(", "),
        g.min_theta_dot_sq
    );
    crate::outln!(
        "  planning residual {:.1e} ({} iterations, {plan_ms:.1} ms); second route: one simulated step under computed torque returns to x*(0+) within {:.1e} (step {:.9} s)",
        g.residual,
        g.iterations,
        g.simulated_return_error,
        g.simulated_period_s
    );
    let xs: Vec<String> = g.start_state.iter().map(|v| format!("{v:+.8}")).collect();
    crate::outln!("  x*(0+) (q, q̇ per link) [{}]", xs.join(", "));
    crate::outln!(
        "  zero dynamics (on the constraint): δ²ψ = {:.10}",
        g.zero_dynamics_multiplier
    );
    crate::outln!("  open loop (v = 0: the constraint's torque, no transverse feedback):");
    crate::outln!(
        "    transverse monodromy L Φ⊥(Te)        {}",
        fmt(&open.transverse)
    );
    crate::outln!(
        "    return map (variational + saltation) {}",
        fmt(&open.return_map)
    );
    crate::outln!(
        "    routes agree to {:.1e}; spectral radius {:.6}",
        open.distance,
        radius(&open.transverse)
    );
    crate::outln!(
        "  closed loop (hybrid transverse LQR on x⊥ = [I, y, ẏ], v = ÿ; {} Riccati periods, {design_ms:.1} ms):",
        d.riccati.periods
    );
    crate::outln!(
        "    transverse monodromy                 {}",
        fmt(&closed.transverse)
    );
    crate::outln!(
        "    return map (variational + saltation) {}",
        fmt(&closed.return_map)
    );
    crate::outln!(
        "    routes agree to {:.1e}; spectral radius {:.6} ({})",
        closed.distance,
        radius(&closed.transverse),
        if radius(&closed.transverse) < 1.0 {
            "orbitally stable"
        } else {
            "unstable"
        }
    );
    Ok(())
}

/// Parses "a,b,…" into exactly `n` finite numbers.
fn numbers(flag: &str, s: &str, n: usize) -> Result<Vec<f64>> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .map_err(|_| anyhow::anyhow!("{flag} must be {n} comma-separated numbers, got {s:?}"))?;
    if v.len() != n || v.iter().any(|x| !x.is_finite()) {
        bail!("{flag} must be {n} finite numbers, got {s:?}");
    }
    Ok(v)
}

/// `simulate --scenario` of a planned linkage: walks from x*(0+) (plus a section offset and a
/// push at the hip) under the chosen controller.
pub fn simulate(
    source: &str,
    sc: &LinkageScenario,
    steps: usize,
    perturb: Option<&str>,
    push_ns: Option<&str>,
    controller: &str,
) -> Result<()> {
    if !["lqr", "pd", "open"].contains(&controller) {
        bail!("--controller must be lqr, pd or open, got {controller:?}");
    }
    let (d, _, _) = planned(source, sc)?;
    let sys = d.transverse.system();
    let (sec, z_star) = super::stabilize::section(sys, &d.gait)?;
    let mut z = z_star;
    if let Some(p) = perturb {
        let v = numbers("--perturb", p, 2 * LINKS - 1)?;
        for (zk, dv) in z.iter_mut().zip(v) {
            *zk += dv;
        }
    }
    use crate::methods::poincare::Section;
    let mut x0 = sec.lift(&z);
    if let Some(p) = push_ns {
        let v = numbers("--push", p, 2)?;
        x0 = push(sys, &x0, &sys.model().base_chain(1), [v[0], v[1]])
            .ok_or_else(|| anyhow::anyhow!("the mass matrix is singular at the start"))?;
    }
    let d0 = (sec.coords(&x0) - z_star).norm();
    let result = match controller {
        "lqr" => walk(sys, &d.gait, &Stabilizer::lqr(&d), &x0, steps),
        "open" => walk(
            sys,
            &d.gait,
            &Stabilizer::open_loop(&d.transverse),
            &x0,
            steps,
        ),
        _ => {
            let pd = ConstraintTorque::new(sys, &d.transverse.constraint)?;
            walk(sys, &d.gait, &pd, &x0, steps)
        }
    };
    crate::outln!(
        "Linkage {source} under {controller}: planned step {:.6} s; from |z − z*| = {d0:.3e} (section offset {:?}, push {:?} N·s at the hip)",
        d.gait.period_s,
        perturb.unwrap_or("none"),
        push_ns.unwrap_or("none")
    );
    crate::outln!("  step   t_s          |z - z*|       ratio      max |u| (N·m)");
    let mut prev = d0;
    let walked = match result {
        Ok(w) => w,
        Err(e) => bail!("{source} under {controller}: {e}"),
    };
    for (k, s) in walked.iter().enumerate() {
        let ratio = if prev > 0.0 {
            s.distance / prev
        } else {
            f64::NAN
        };
        let u: Vec<String> = s.max_torque_nm.iter().map(|v| format!("{v:.2}")).collect();
        crate::outln!(
            "  {:>4}   {:<12.6} {:<14.6e} {ratio:<10.6} [{}]",
            k + 1,
            s.t_s,
            s.distance,
            u.join(", ")
        );
        prev = s.distance;
    }
    Ok(())
}

/// `basin --scenario` of a planned linkage: the region of attraction of its cycle under the
/// chosen controller, on a slice of the post-strike section (the last two coordinates: the
/// swing leg's and the torso's rates after the strike).
pub fn basin(a: &super::cli::BasinArgs, sc: &LinkageScenario) -> Result<()> {
    use crate::dynamics::ClosedLoop;
    let controller = a.controller.as_str();
    if !["lqr", "pd", "open"].contains(&controller) {
        bail!("--controller must be lqr, pd or open, got {controller:?}");
    }
    let (d, _, _) = planned(&a.scenario, sc)?;
    let sys = d.transverse.system();
    let (sec, _) = super::stabilize::section(sys, &d.gait)?;
    let x_star = d.gait.start();
    let (open, closed) =
        multiplier_routes(&d).map_err(|e| anyhow::anyhow!("{}: multipliers: {e}", a.scenario))?;
    let what = format!("planned cycle under {controller}");
    macro_rules! run {
        ($fb:expr, $rho:expr) => {{
            let fb = $fb;
            let cl = ClosedLoop {
                plant: sys,
                feedback: &fb,
            };
            let (cycle, _, _) =
                super::gait::sample_cycle(&cl, &x_star, d.gait.period_s, super::LIVE_TOL);
            super::cli::run_basin::<3, 6, 5>(
                a,
                &cl,
                &sec,
                &x_star,
                (d.gait.period_s, $rho),
                &cycle,
                &what,
            )
        }};
    }
    match controller {
        "lqr" => run!(Stabilizer::lqr(&d), radius(&closed.transverse)),
        "open" => run!(
            Stabilizer::open_loop(&d.transverse).limited(d.weights.max_torque_nm),
            radius(&open.transverse)
        ),
        _ => run!(
            ConstraintTorque::new(sys, &d.transverse.constraint)?,
            d.gait.zero_dynamics_multiplier
        ),
    }
}

/// The planned cycle under its transverse LQR, as every method reads it: the nonlinear closed
/// loop's return map on the post-strike section (its contact forces are not checked yet).
pub fn cycle(source: &str, sc: &LinkageScenario) -> Result<crate::seam::Cycle> {
    let (d, _, _) = planned(source, sc)?;
    let (_, closed) =
        multiplier_routes(&d).map_err(|e| anyhow::anyhow!("{source}: multipliers: {e}"))?;
    let mut multipliers = closed.return_map;
    multipliers.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    Ok(crate::seam::Cycle {
        period_s: d.gait.period_s,
        start: super::cycle::state_names(sc.linkage.links.len())
            .into_iter()
            .zip(d.gait.start_state.iter().copied())
            .collect(),
        multipliers,
        map: "the transverse LQR's closed loop, per step".into(),
        route: crate::seam::Route::Variational,
        unphysical: None,
    })
}
