//! A ball bouncing on a vibrating table ([`model`]): impacts by physics, a cycle in closed form
//! with its multipliers, a fold and a period-doubling cascade in the table's amplitude. The
//! system written through the recipe of the one engine: its model, its [`Model`] (the cycle by
//! the generic Newton shooting, its return map for the basin, its named numbers for
//! `sweep --param`), its live [`crate::live::Driver`] and its views; the command line's
//! verbs are the generic ones ([`crate::verbs::generic`]).

pub mod config;
pub mod frame;
mod live;
pub mod model;
pub mod panel;
pub mod scenario;
pub mod view;

pub use config::{BallConfig, DESCRIPTOR};
pub use frame::{BallCycleView, BallFrame, BallSample};

use nalgebra::{SMatrix, SVector, Vector2};

use crate::dynamics::SimOptions;
use crate::methods::continuation::{NFold, NewtonOptions, ReturnFamily, find_periodic};
use crate::methods::poincare::{ReturnOptions, return_jacobian, return_map};
use crate::seam::cycle::{params_of, set_params_of};
use crate::seam::{Builtin, Cycle, LiveSystem, Model, Returns, Scenario, ScenarioError};
use model::{AfterImpact, BallParams, BallSystem};

/// The registry's name of this system.
pub const ID: &str = "bouncing-ball";

/// The ball's menu entry.
pub const SCENARIO: Scenario = Scenario::new(ID);

/// Integration tolerance of every return (the flight is a parabola: the integrator is exact to
/// rounding; the impact is located to this).
pub const TOL: f64 = 1e-12;

/// The longest flight a return waits for: this many periods of the table.
const MAX_FLIGHT_PERIODS: f64 = 20.0;

/// The ball in the registry.
pub struct BouncingBall;

/// The registry's entry.
pub static SYSTEM: BouncingBall = BouncingBall;

impl Model for BouncingBall {
    type Config = BallConfig;
    const ID: &'static str = ID;
    const BUILTINS: &'static [Builtin] = &scenario::BUILTINS;

    fn read(
        &self,
        _scenario: Scenario,
        file: &crate::seam::ScenarioFile<'_>,
        c: &mut BallConfig,
    ) -> Result<(), ScenarioError> {
        *c = scenario::read(file)?;
        Ok(())
    }

    fn describe(&self, _scenario: Scenario, c: &BallConfig) -> Vec<String> {
        let p = &c.params;
        vec![format!(
            "ball: g = {} m/s², e = {}, table A = {} m at f = {} Hz; start offset (δv, δθ) = {:?}",
            p.gravity_m_s2, p.restitution, p.amplitude_m, p.frequency_hz, c.perturbation
        )]
    }

    fn set_perturbation(&self, text: &str, c: &mut BallConfig) -> Result<(), String> {
        let mut d = [0.0; 2];
        for (name, v) in crate::seam::parse_assignments("--perturb", text)? {
            match name.as_str() {
                "v" => d[0] = v,
                "phase" => d[1] = v,
                other => {
                    return Err(format!(
                        "--perturb: unknown name {other:?} (the ball's are v (m/s) and phase (rad))"
                    ));
                }
            }
        }
        crate::seam::Descriptor::check(DESCRIPTOR.perturbation, &d)?;
        c.perturbation = d;
        Ok(())
    }

    fn params(&self, _scenario: Scenario, c: &BallConfig) -> Vec<(String, f64)> {
        params_of(c)
    }

    fn set_params(
        &self,
        _scenario: Scenario,
        values: &[(&str, f64)],
        c: &mut BallConfig,
    ) -> Result<(), String> {
        set_params_of(ID, c, values)
    }

    fn cycle(&self, _scenario: Scenario, c: &BallConfig) -> Option<Result<Cycle, String>> {
        Some(cycle(&c.params))
    }

    fn returns(
        &self,
        _scenario: Scenario,
        c: &BallConfig,
    ) -> Option<Result<Box<dyn Returns>, String>> {
        Some(BallReturns::new(c.params).map(|r| Box::new(r) as Box<dyn Returns>))
    }

    fn start(&self, _scenario: Scenario, c: BallConfig) -> Box<dyn LiveSystem> {
        live::start(c)
    }
}

/// How every return of the ball is simulated.
pub fn return_options(p: &BallParams) -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(TOL),
        max_time_s: MAX_FLIGHT_PERIODS / p.frequency_hz,
    }
}

/// The ball's impact maps in one number of its table, for the generic Newton shooting and
/// continuation: the parameter is the amplitude A (m).
pub struct AmplitudeFamily {
    /// The other numbers.
    pub params: BallParams,
}

impl ReturnFamily<2> for AmplitudeFamily {
    type Error = String;

    fn n_fold(&self, a: f64, z0: &SVector<f64, 2>, n: usize) -> Result<NFold<2>, String> {
        let p = BallParams {
            amplitude_m: a,
            ..self.params
        };
        let (sys, section, opts) = (
            BallSystem { params: p },
            AfterImpact { params: p },
            return_options(&p),
        );
        let (mut z, mut jac) = (*z0, SMatrix::<f64, 2, 2>::identity());
        let (mut points, mut durations) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for _ in 0..n {
            points.push(z);
            let (r, j) = return_jacobian(&sys, &section, &z, &opts).map_err(|e| e.to_string())?;
            durations.push(r.time_s);
            jac = j * jac;
            z = r.z;
        }
        Ok((points, durations, z, jac))
    }

    fn no_orbit(&self, a: f64, near: &SVector<f64, 2>, reason: String) -> String {
        format!(
            "no bounce at A = {a} m near (θ, v) = ({:.6} rad, {:.6} m/s): {reason}",
            near[0], near[1]
        )
    }

    fn describe(&self, a: f64) -> String {
        format!("A = {:.6} mm", a * 1e3)
    }
}

/// The period-1 bounce: Newton shooting on the impact map from the guess (θ, v) = (π/4, gT/2)
/// — not from the closed form, which the tests compare it with.
pub fn bounce(p: &BallParams) -> Result<crate::methods::continuation::PeriodicOrbit<2>, String> {
    p.check()?;
    let flight_s = 1.0 / p.frequency_hz;
    let guess = Vector2::new(std::f64::consts::FRAC_PI_4, 0.5 * p.gravity_m_s2 * flight_s);
    let opts = NewtonOptions {
        tol: 1e-11,
        stall_tol: 1e-9,
        max_iterations: 50,
    };
    find_periodic(
        &AmplitudeFamily { params: *p },
        p.amplitude_m,
        &guess,
        1,
        &opts,
    )
}

/// The period-1 bounce as every method reads it, with its physics checked: the ball comes
/// down on the table (relative velocity < 0 before the impact), leaves it after (> 0), and
/// stays above it in flight (sampled at 99 instants).
pub fn cycle(p: &BallParams) -> Result<Cycle, String> {
    Ok(cycle_of(p, &bounce(p)?))
}

/// [`cycle`] of a bounce Newton has found already.
pub fn cycle_of(p: &BallParams, orbit: &crate::methods::continuation::PeriodicOrbit<2>) -> Cycle {
    let z = orbit.points[0];
    let period_s = orbit.step_durations_s[0];
    let mut unphysical = Vec::new();
    let g = p.gravity_m_s2;
    let pre_v = z[1] - g * period_s;
    let pre_phase = z[0] + p.omega_rad_s() * period_s;
    if pre_v >= p.table_velocity_m_s(pre_phase) {
        unphysical.push("the ball does not come down on the table at the impact".to_string());
    }
    if z[1] <= p.table_velocity_m_s(z[0]) {
        unphysical.push("the ball does not leave the table after the impact".to_string());
    }
    let below = (1..100).map(|k| period_s * k as f64 / 100.0).find(|&t| {
        p.table_m(z[0]) + z[1] * t - 0.5 * g * t * t < p.table_m(z[0] + p.omega_rad_s() * t)
    });
    if let Some(t) = below {
        unphysical.push(format!(
            "the flight passes through the table at t = {t:.4} s"
        ));
    }
    Cycle {
        period_s,
        start: vec![("phase_rad".into(), z[0]), ("v_m_s".into(), z[1])],
        multipliers: crate::seam::cycle::pairs(&orbit.multipliers),
        map: "the impact map, bounce to bounce".into(),
        route: crate::seam::Route::Variational,
        unphysical: Some(unphysical),
    }
}

/// The ball's impact map in plain numbers: what a basin walks.
pub struct BallReturns {
    params: BallParams,
    z_star: Vector2<f64>,
    period_s: f64,
    radius: f64,
    tol: f64,
}

impl BallReturns {
    /// The impact map of `p` about its period-1 bounce.
    pub fn new(p: BallParams) -> Result<Self, String> {
        let orbit = bounce(&p)?;
        Ok(Self {
            params: p,
            z_star: orbit.points[0],
            period_s: orbit.step_durations_s[0],
            radius: orbit.spectral_radius(),
            tol: TOL,
        })
    }
}

impl Returns for BallReturns {
    fn coords(&self) -> Vec<String> {
        vec!["phase (rad)".into(), "v (m/s)".into()]
    }
    fn fixed_point(&self) -> Vec<f64> {
        self.z_star.as_slice().to_vec()
    }
    fn default_slice(&self) -> ([usize; 2], [f64; 2]) {
        ([0, 1], [1.5, 0.5])
    }
    fn step(&self, z: &[f64]) -> Option<Vec<f64>> {
        let p = self.params;
        let sys = BallSystem { params: p };
        let r = return_map(
            &sys,
            &AfterImpact { params: p },
            &Vector2::new(z[0], z[1]),
            &ReturnOptions {
                sim: SimOptions::with_tol(self.tol),
                ..return_options(&p)
            },
        )
        .ok()?;
        // A flight shorter than a thousandth of the table's period: the bounces are dying out
        // onto the table (chattering; the ball would then ride on the table until it
        // decelerates faster than g, a sticking phase this model does not follow): a fall.
        (r.time_s > 1e-3 / p.frequency_hz).then(|| r.z.as_slice().to_vec())
    }
    fn set_tol(&mut self, tol: f64) {
        self.tol = tol;
    }
    fn state_names(&self) -> Vec<String> {
        ["y_m", "v_m_s", "phase_rad"].map(String::from).to_vec()
    }
    /// The flight traced as [`Returns::step`] walks it (a chattering one fails alike).
    fn trace(&self, z: &[f64], dt: Option<f64>) -> Option<crate::seam::cycle::Trace> {
        use crate::dynamics::HybridSystem;
        use crate::methods::poincare::Section;
        let p = self.params;
        let (sys, section) = (BallSystem { params: p }, AfterImpact { params: p });
        let x0 = section.lift(&Vector2::new(*z.first()?, *z.get(1)?));
        let o = return_options(&p);
        let sim = SimOptions::with_tol(self.tol);
        let traced =
            crate::methods::poincare::trace(&sys, x0, sim, o.max_time_s, 1, dt, |_, _| Some(true));
        let flight_s = traced.events.last().map_or(0.0, |e| e.0);
        let next = traced
            .end
            .filter(|_| flight_s > 1e-3 / p.frequency_hz)
            .map(|x| section.coords(&x).as_slice().to_vec());
        Some(crate::seam::cycle::Trace::of(traced, sys.guards(), next))
    }
    fn words(&self) -> crate::methods::basin::FateWords {
        crate::methods::basin::FateWords {
            caught: "converged",
            count: "bounces",
            fell: "chattered down onto the table",
            unit: "bounce",
            other: "another periodic bounce",
        }
    }
    fn period_and_radius(&self) -> (f64, f64) {
        (self.period_s, self.radius)
    }
    fn what(&self) -> &'static str {
        "bounce"
    }
}
