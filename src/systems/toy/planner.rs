//! Planning the toy system's cycles with the Levenberg–Marquardt planner: unknowns the arc's
//! boundary values (θ+, θ−, θ̇+, θ̇−), conditions I = 0 for θ̈ + θ = 0, both ends on θ = 0 and
//! the reset mapping the end onto the start; the stability of the (double) root from the
//! simulated return map's derivatives.

use nalgebra::Vector2;

use crate::methods::lm::{PlanError, Solution, SolveOptions, solve};
/// A cycle of the toy system found by the planner.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ToyCycle {
    /// n in θ̇+ = 2πn + π/2.
    pub n: usize,
    /// θ̇+ found by the planner.
    pub theta_dot_plus: f64,
    /// θ̇− found by the planner.
    pub theta_dot_minus: f64,
    /// The analytic value 2πn + π/2.
    pub analytic: f64,
    /// max |r| of the planning equations.
    pub residual: f64,
    /// Smallest singular value of the planning Jacobian (≈ 0: the root is degenerate).
    pub smallest_singular_value: f64,
    /// Period, s (π: half an oscillation).
    pub period_s: f64,
    /// P′(v*) of the return map v ↦ v sin v (central differences of the simulated map).
    pub multiplier: f64,
    /// P″(v*) (central differences of the simulated map).
    pub second_derivative: f64,
    /// What the second order says.
    pub verdict: String,
}

/// Plans the toy cycle near θ̇+ = `guess` and analyses its stability.
pub fn plan_toy_cycle(n: usize, guess: f64) -> Result<ToyCycle, PlanError> {
    // z = [a, b, x, y]: θ at the start and end of the arc, θ̇ there.
    // I for θ̈ + θ = 0 (α = 1, β = 0, γ = θ): I = y² − x² + b² − a².
    let res = |z: &[f64], r: &mut [f64]| {
        let (a, b, x, y) = (z[0], z[1], z[2], z[3]);
        r[0] = y * y - x * x + b * b - a * a;
        r[1] = a; // start on Γ+ (θ = 0)
        r[2] = b; // end on Γ− (θ = 0)
        r[3] = x - y * y.sin(); // the reset maps the end onto the start
    };
    // The root is double in x (the multiplier is 1), so the residual is quadratic in the error
    // and the solver converges linearly: ask for a residual that pins x to ~1e-9.
    let opts = SolveOptions {
        tol: 1e-18,
        max_iterations: 400,
        ..Default::default()
    };
    let sol = match solve(res, 4, &[0.0, 0.0, guess, -guess], &opts) {
        Ok(s) => s,
        Err(PlanError::Stalled {
            residual,
            z,
            iterations,
        }) if residual < 1e-14 => Solution {
            z,
            residual,
            iterations,
            singular_values: vec![],
        },
        Err(e) => return Err(e),
    };
    let (x, y) = (sol.z[2], sol.z[3]);
    if y >= 0.0 {
        return Err(PlanError::Stalled {
            residual: f64::NAN,
            iterations: sol.iterations,
            z: sol.z,
        });
    }
    // Second route: derivatives of the simulated return map.
    let p = |v: f64| simulate_toy_return(v);
    let h = 1e-3;
    let (pm, p0, pp) = (p(x - h), p(x), p(x + h));
    let multiplier = (pp - pm) / (2.0 * h);
    let second_derivative = (pp - 2.0 * p0 + pm) / (h * h);
    let verdict = format!(
        "P'(v*) = {multiplier:.6}: the linearization is degenerate (multiplier 1). Second order: \
         P(v*+d) - (v*+d) = {:.4} d^2 < 0, so a faster start (d > 0) returns to the cycle like \
         d_k ~ 2/({:.4} k), a slower one (d < 0) drifts away: the cycle is semi-stable \
         (attracting from above only), not asymptotically stable.",
        0.5 * second_derivative,
        -second_derivative
    );
    Ok(ToyCycle {
        n,
        theta_dot_plus: x,
        theta_dot_minus: y,
        analytic: crate::systems::toy::model::ToySystem::cycle_velocity(n),
        residual: sol.residual,
        smallest_singular_value: sol.singular_values.last().copied().unwrap_or(f64::NAN),
        period_s: std::f64::consts::PI,
        multiplier,
        second_derivative,
        verdict,
    })
}

/// One turn of the toy system from (0, v) to just after the next reset, by simulation.
pub fn simulate_toy_return(v: f64) -> f64 {
    use crate::dynamics::{HybridSim, SimOptions};
    use crate::systems::toy::model::ToySystem;
    let sys = ToySystem;
    let Ok(mut sim) = HybridSim::new(&sys, 0.0, Vector2::new(0.0, v), SimOptions::with_tol(1e-13))
    else {
        return f64::NAN;
    };
    match sim.advance(10.0) {
        Ok(Some(ev)) => ev.post[1],
        _ => f64::NAN,
    }
}
