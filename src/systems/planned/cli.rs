//! The planned compass's command: `analyze planned-compass [--scenario compass-planned|
//! compass-limping|FILE] [--json]` — the plan the app walks, where each jump lands against
//! γ+, and the closed loop's multipliers next to the zero dynamics' ∏ δ²Ψ.

use anyhow::{Result, bail};

use super::live::PlannedConfig;
use super::plan::plan_view;
use crate::systems::compass::model::CompassBiped;

/// `analyze planned-compass`: plans the scenario's cycle and prints what the app shows.
pub fn analyze(config: &PlannedConfig, jumps: usize, json: bool) -> Result<()> {
    let model = CompassBiped::new(config.params)?;
    let view = plan_view(&model, config, jumps).map_err(anyhow::Error::msg)?;
    if json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({
                "cycle": view.cycle,
                "period_s": view.gait.period_s,
                "gaps": view.gaps,
                "multipliers": view.multipliers,
                "zero_dynamics_multiplier": view.zero_dynamics_multiplier,
                "plan_ms": view.plan_ms,
            }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Planned {}-jump cycle of the actuated compass at ψ = {:.4}° (φ = {:?} of degree {}), computed torque kp = {}, kd = {}",
        jumps,
        config.params.slope_rad.to_degrees(),
        config.basis,
        config.degree,
        crate::systems::compass::planner::ConstraintTorque::KP,
        crate::systems::compass::planner::ConstraintTorque::KD
    );
    crate::outln!(
        "  residual {:.2e} ({} iterations), planned and analysed in {:.0} ms",
        view.cycle.residual,
        view.cycle.iterations,
        view.plan_ms
    );
    for (k, (a, g)) in view.cycle.arcs.iter().zip(&view.gaps).enumerate() {
        let b = a.boundary;
        crate::outln!(
            "  arc {}: theta+ {:+.6}, theta- {:+.6}, dtheta+ {:+.6}, dtheta- {:+.6}; {:.6} s, max |u| {:.3} N·m",
            k + 1,
            b[0],
            b[1],
            b[2],
            b[3],
            a.duration_s,
            a.max_torque_nm
        );
        crate::outln!(
            "         |F(gamma{0}-) - gamma{0}+| = {1:.3e} (own surface), |F(gamma{0}-) - gamma{2}+| = {3:.3e} (next arc)",
            k + 1,
            g.own_gamma_plus,
            (k + 1) % view.cycle.arcs.len() + 1,
            g.next_gamma_plus
        );
    }
    crate::outln!(
        "  simulated cycle: back at the start within {:.2e} after {:.6} s",
        view.cycle.simulated_return_error,
        view.gait.period_s
    );
    let m: Vec<String> = view
        .multipliers
        .iter()
        .map(|m| format!("{:+.9}{:+.1e}i", m[0], m[1]))
        .collect();
    crate::outln!(
        "  closed-loop multipliers (central differences): {}",
        m.join(", ")
    );
    crate::outln!(
        "  zero dynamics prod(delta^2 Psi)              : {:+.9}",
        view.zero_dynamics_multiplier
    );
    Ok(())
}

/// Options of `analyze planned-compass`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// compass-planned (one jump, the default), compass-limping (two jumps) or a file of
    /// either kind.
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The planned compass's command line.
pub struct PlannedCli;

impl crate::cli::SystemCli for PlannedCli {
    fn why_not(&self, verb: crate::cli::Verb) -> &'static str {
        match verb {
            crate::cli::Verb::Plan => {
                "`analyze` plans its cycle (and `plan --scenario compass` plans from a compass file)"
            }
            _ => "not written yet",
        }
    }

    fn id(&self) -> &'static str {
        super::ID
    }

    fn command(&self, verb: crate::cli::Verb) -> Option<clap::Command> {
        (verb == crate::cli::Verb::Analyze).then(|| {
            crate::cli::command::<AnalyzeArgs>(
                super::ID,
                "The actuated compass on a planned cycle (one jump, or two: the limping gait) under computed torque: the plan, F(γ−) against γ+ per arc, the multipliers by two routes.",
            )
        })
    }

    fn run(&self, verb: crate::cli::Verb, m: &clap::ArgMatches) -> Result<()> {
        match verb {
            crate::cli::Verb::Analyze => {
                let a = crate::cli::args::<AnalyzeArgs>(m)?;
                let name = a.scenario.as_deref().unwrap_or(super::ONE_JUMP.name());
                let sc = crate::scenario::load(name)?;
                if sc.kind.system().id() != super::ID {
                    bail!(
                        "scenario {name} is a {:?} scenario, not a planned compass (try --scenario compass-planned or compass-limping)",
                        sc.kind.name()
                    );
                }
                analyze(&sc.systems.get(), super::jumps_of(sc.kind), a.json)
            }
            _ => crate::cli::unanswered(super::ID, verb),
        }
    }
}
