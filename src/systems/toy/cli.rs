//! The toy's command: `analyze toy`.

use anyhow::{Context, Result};

use super::planner::plan_toy_cycle;

/// `analyze toy`: the planner's cycles θ̇+ = 2πn + π/2, n = 0..5, and their stability.
pub fn analyze(json: bool) -> Result<()> {
    let mut cycles = Vec::new();
    for n in 0..=5 {
        // A guess a quarter turn away from the answer: the planner must find it.
        let guess = 2.0 * std::f64::consts::PI * n as f64 + 1.2;
        cycles.push(plan_toy_cycle(n, guess).with_context(|| format!("toy cycle n = {n}"))?);
    }
    if json {
        crate::outln!(
            "{}",
            serde_json::to_string(&serde_json::json!({ "cycles": cycles }))?
        );
        return Ok(());
    }
    crate::outln!(
        "Toy system: theta'' + theta = 0 on theta > 0; at theta = 0: dtheta+ = dtheta- sin(dtheta-)"
    );
    crate::outln!(
        "  n  dtheta+ (planner)   2 pi n + pi/2       |diff|     residual   min sing. val.  P'(v*)     P''(v*)"
    );
    for c in &cycles {
        crate::outln!(
            "  {}  {:<18.12} {:<18.12} {:.1e}    {:.1e}    {:.1e}         {:.6}   {:.4}",
            c.n,
            c.theta_dot_plus,
            c.analytic,
            (c.theta_dot_plus - c.analytic).abs(),
            c.residual,
            c.smallest_singular_value,
            c.multiplier,
            c.second_derivative
        );
    }
    if let Some(c) = cycles.first() {
        crate::outln!("  stability: {}", c.verdict);
    }
    Ok(())
}

/// Options of `analyze toy`.
#[derive(clap::Args, Debug)]
struct AnalyzeArgs {
    /// A toy scenario (the toy has no parameters: the file is only checked).
    #[arg(long)]
    scenario: Option<String>,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
}

/// The toy's command line.
pub struct ToyCli;

impl crate::cli::SystemCli for ToyCli {
    fn why_not(&self, verb: crate::cli::Verb) -> &'static str {
        match verb {
            crate::cli::Verb::Sweep => {
                "the toy has no parameter to follow: its cycles θ̇+ = 2πn + π/2 are fixed"
            }
            crate::cli::Verb::Basin => {
                "its section is one-dimensional (θ̇+): `analyze toy` gives each cycle's P′ and P″, which decide its one-sided basin"
            }
            crate::cli::Verb::Plan => {
                "`analyze toy` plans its cycles (the planning equations, then the simulated check)"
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
                "The lecture's toy system θ̈ + θ = 0 on θ > 0, θ̇⁺ = θ̇⁻ sin θ̇⁻ at θ = 0: its planned cycles θ̇+ = 2πn + π/2 and their semi-stability.",
            )
        })
    }

    fn run(&self, verb: crate::cli::Verb, m: &clap::ArgMatches) -> Result<()> {
        match verb {
            crate::cli::Verb::Analyze => {
                let a = crate::cli::args::<AnalyzeArgs>(m)?;
                if let Some(name) = &a.scenario {
                    let sc = crate::scenario::load(name)?;
                    if sc.kind != super::SCENARIO {
                        anyhow::bail!(
                            "scenario {name} is a {:?} scenario, not the toy (try --scenario toy)",
                            sc.kind.name()
                        );
                    }
                }
                analyze(a.json)
            }
            _ => crate::cli::unanswered(super::ID, verb),
        }
    }
}
