//! A linkage's cycle as every method reads it ([`cycle`]: a passive gait by Newton shooting,
//! or the planned cycle under its transverse LQR), the gait the linkage's commands share
//! ([`gait_of`]) and the scenario's named numbers (slope, gravity, each link's masses and
//! inertia).

use anyhow::{Result, bail};

use super::gait::{LinkageGait, LinkageGaitReport, PostStrike};
use super::hybrid::LinkageSystem;
use super::scenario::LinkageScenario;
use crate::dynamics::SimOptions;
use crate::methods::poincare::{ReturnOptions, Section};
use crate::seam::Cycle;

/// Integration tolerance of the linkage's gaits (the multipliers are compared by two routes to
/// 1e-6; the gait's residual reaches 1e-12).
const ANALYZE_TOL: f64 = 1e-13;

/// The return options of the linkage's commands.
pub fn return_options() -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(ANALYZE_TOL),
        max_time_s: 20.0,
    }
}

/// The scenario's gait at its slope, from its guess; with the system and the section it lives
/// on.
#[allow(clippy::type_complexity)]
pub fn gait_of<const N: usize, const S: usize, const M: usize>(
    source: &str,
    sc: &LinkageScenario,
) -> Result<(LinkageGaitReport<S, M>, LinkageSystem<N>, PostStrike<N>)>
where
    LinkageSystem<N>: LinkageGait<N, S, M>,
    PostStrike<N>: Section<S, M>,
{
    let found = super::gait::scenario_gait::<N, S, M>(sc, None, &return_options())
        .map_err(|e| anyhow::anyhow!("{source}: {e}"))?;
    let g = &found.0;
    let rho = g.multipliers.first().map_or(1.0, |c| c.norm());
    let tolerance = ROUTES_TOL * rho.max(1.0);
    if g.routes_distance > tolerance || g.routes_distance.is_nan() {
        bail!(
            "{source}: the cycle's multipliers by two routes disagree by {:.3e} (variational: ρ = {:.6}, central differences: ρ = {:.6}; tolerance {ROUTES_TOL:.0e} × max(1, ρ)) — not a cycle to trust (no real gait at this slope?)",
            g.routes_distance,
            rho,
            g.multipliers_fd.first().map_or(f64::NAN, |c| c.norm())
        );
    }
    Ok(found)
}

/// How far the multipliers by the variational equations and by central differences may lie
/// apart (relative to max(1, ρ)) for a linkage's cycle to be reported: the built-in linkages
/// agree to ≤ 2e-6.
pub const ROUTES_TOL: f64 = 1e-4;

/// The cycle of a linkage scenario: a passive gait found from the file's guess (its two routes
/// of multipliers agreeing, its contact forces checked), or the planned cycle of
/// `[linkage.plan]` under its `[linkage.lqr]` (the nonlinear closed loop's return map).
pub fn cycle(source: &str, sc: &LinkageScenario) -> Result<Cycle, String> {
    let r = if sc.plan.is_some() {
        super::planned_cli::cycle(source, sc)
    } else {
        match sc.linkage.links.len() {
            1 => passive::<1, 2, 1>(source, sc),
            2 => passive::<2, 4, 3>(source, sc),
            3 => passive::<3, 6, 5>(source, sc),
            n => Err(anyhow::anyhow!(
                "{source}: linkages of 1 to 3 links only for now; it has {n}"
            )),
        }
    };
    r.map_err(|e| format!("{e:#}"))
}

/// The state's names of a linkage: (q_k, q̇_k) per link.
pub fn state_names(links: usize) -> Vec<String> {
    (0..links)
        .flat_map(|k| [format!("q{k}_rad"), format!("dq{k}_rad_s")])
        .collect()
}

fn passive<const N: usize, const S: usize, const M: usize>(
    source: &str,
    sc: &LinkageScenario,
) -> Result<Cycle>
where
    LinkageSystem<N>: LinkageGait<N, S, M>,
    PostStrike<N>: Section<S, M>,
{
    let (g, sys, _) = gait_of::<N, S, M>(source, sc)?;
    let validity = super::validity::check(&sys, &g.fixed_point, g.period_s, None);
    Ok(Cycle {
        period_s: g.period_s,
        start: state_names(N)
            .into_iter()
            .zip(g.fixed_point.iter().copied())
            .collect(),
        multipliers: crate::seam::cycle::pairs(&g.multipliers),
        map: "the passive walker's step".into(),
        route: crate::seam::Route::Variational,
        unphysical: Some(validity.reasons),
    })
}

/// A linkage's named numbers: `linkage.slope_rad`, `linkage.gravity_m_s2`, and per link `k`
/// (0 the root) `linkage.link{k}.mass_kg`, `.com_m`, `.inertia_kg_m2` and each point mass's
/// `.point{j}_kg`. (Lengths are not among them: the file's points sit at fixed distances.)
impl crate::seam::Named for LinkageScenario {
    fn named(&mut self) -> Vec<(String, &mut f64)> {
        let mut v: Vec<(String, &mut f64)> = vec![
            ("linkage.slope_rad".into(), &mut self.slope_rad),
            (
                "linkage.gravity_m_s2".into(),
                &mut self.linkage.gravity_m_s2,
            ),
        ];
        for (k, l) in self.linkage.links.iter_mut().enumerate() {
            v.push((format!("linkage.link{k}.mass_kg"), &mut l.mass_kg));
            v.push((format!("linkage.link{k}.com_m"), &mut l.com_m));
            v.push((
                format!("linkage.link{k}.inertia_kg_m2"),
                &mut l.inertia_kg_m2,
            ));
            for (j, p) in l.point_masses.iter_mut().enumerate() {
                v.push((format!("linkage.link{k}.point{j}_kg"), &mut p.1));
            }
        }
        v
    }

    fn check(&self) -> Result<(), String> {
        if !(self.slope_rad.is_finite() && self.slope_rad.abs() < std::f64::consts::FRAC_PI_4) {
            return Err(format!(
                "linkage.slope_rad = {} must be in (−π/4, π/4)",
                self.slope_rad
            ));
        }
        self.linkage.validate().map_err(|e| e.to_string())
    }
}

/// The inputs of a planned linkage's LQR: v = ÿ, one per motor of the constraint's outputs.
fn planned_inputs(links: usize) -> Vec<String> {
    (1..links)
        .map(|j| format!("v{j} = ÿ{j} (rad/s²)"))
        .collect()
}

/// The cycle's hybrid transverse linearization: the passive gait's (on its motors' torques, no
/// input without motors), or the planned cycle's on the partial feedback linearization's
/// inputs v = ÿ.
pub fn transverse(source: &str, sc: &LinkageScenario) -> Result<crate::seam::Transverse, String> {
    use super::transverse::GaitTransverse;
    fn passive<const N: usize, const S: usize, const M: usize>(
        source: &str,
        sc: &LinkageScenario,
    ) -> Result<crate::seam::Transverse, String>
    where
        LinkageSystem<N>: LinkageGait<N, S, M> + GaitTransverse<S>,
        PostStrike<N>: Section<S, M>,
    {
        let (g, sys, _) = gait_of::<N, S, M>(source, sc).map_err(|e| format!("{e:#}"))?;
        sys.transverse_view(&g.fixed_point, g.period_s)
            .map_err(|e| format!("{source}: {e}"))
    }
    if sc.plan.is_some() {
        let (d, _, _) = super::planned_cli::planned(source, sc).map_err(|e| format!("{e:#}"))?;
        let (coords, inputs) = (super::transverse::coord_names(3), planned_inputs(3));
        return Ok(crate::seam::Transverse::of(
            &super::stabilize::lqr_problem(&d.linearization, &d.weights),
            &d.riccati.open_loop_monodromy,
            &coords,
            &inputs,
        ));
    }
    if !sc.motors.is_empty() {
        return super::gait_lqr::transverse(source, sc);
    }
    match sc.linkage.links.len() {
        1 => passive::<1, 2, 1>(source, sc),
        2 => passive::<2, 4, 3>(source, sc),
        3 => passive::<3, 6, 5>(source, sc),
        n => Err(format!(
            "{source}: linkages of 1 to 3 links only for now; it has {n}"
        )),
    }
}

/// The transverse LQR of a planned linkage's cycle, or of a passive gait through the
/// linkage's motors ([`super::gait_lqr`]), with the weights `ask` asks for (its file's
/// `[linkage.lqr]` without; Q also at the strike).
pub fn lqr(
    source: &str,
    sc: &LinkageScenario,
    ask: &crate::seam::LqrAsk,
) -> Result<crate::seam::Lqr, String> {
    if sc.plan.is_none() && !sc.motors.is_empty() {
        return super::gait_lqr::lqr(source, sc, ask);
    }
    let (Some(_), Some(weights)) = (&sc.plan, &sc.lqr) else {
        return Err(format!(
            "the transverse LQR acts through motors: {source} has none ([[linkage.motor]] entries stabilize its passive gait; [linkage.plan] with [linkage.lqr] a planned cycle)"
        ));
    };
    let links = sc.linkage.links.len();
    ask.check(2 * links - 1, links - 1)?;
    let mut sc = sc.clone();
    let mut w = weights.clone();
    if let Some(q) = &ask.q {
        w.q = q.clone();
        w.q_jump = q.clone();
    }
    if let Some(r) = &ask.r {
        w.r = r.clone();
    }
    sc.lqr = Some(w);
    let (d, _, _) = super::planned_cli::planned(source, &sc).map_err(|e| format!("{e:#}"))?;
    let (coords, inputs) = (super::transverse::coord_names(links), planned_inputs(links));
    Ok(crate::seam::Lqr::of(
        &super::stabilize::lqr_problem(&d.linearization, &d.weights),
        &d.riccati,
        &coords,
        &inputs,
    ))
}
