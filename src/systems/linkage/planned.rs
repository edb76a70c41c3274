//! A planned linkage (a file with `[linkage.plan]` and `[linkage.lqr]`, the torso biped) as
//! the live walker runs it: the walker in closed loop with its controller, owning the design,
//! as one [`HybridSystem`] ([`LiveLoop`]), with the controller switch (LQR on: v = −K(θ)x⊥;
//! off: v = 0, the constraint's torque alone), the retuning of Q and R on the same
//! linearization, the motors' torques for the views and the push at the hip.
//!
//! The walker is generic over its number of links; [`Plannable`] gives it a planned loop for
//! three links and a clear refusal for the others.

use std::sync::Arc;

use nalgebra::{SMatrix, SVector};

use super::hybrid::LinkageSystem;
use super::scenario::{LinkageScenario, LqrSpec};
use super::stabilize::{
    Design, MultiplierRoutes, Stabilizer, design, design_on, multiplier_routes,
};
use super::vhc::{LINKS, plan};
use crate::dynamics::{ClosedLoop, GuardInfo, HybridSystem};

/// What the views and the Numbers panel show of a design.
#[derive(Clone, Debug, PartialEq)]
pub struct LoopReport {
    /// x*(0+) of the planned cycle.
    pub fixed_point: Vec<f64>,
    /// Te, s.
    pub period_s: f64,
    /// Step length, m.
    pub step_length_m: f64,
    /// The zero dynamics' multiplier δ²ψ.
    pub zero_dynamics: f64,
    /// The planning equations' residual.
    pub residual: f64,
    /// The largest torque of any motor along the planned cycle, N·m.
    pub planned_peak_nm: f64,
    /// The motors' names, in input order.
    pub motors: Vec<String>,
    /// The link at whose base each motor acts (the joint between its two links: the base of
    /// the later one, a child listed after its parent; an ankle motor: the root's base).
    pub motor_links: Vec<usize>,
    /// Open-loop (v = 0) multipliers by two routes.
    pub open: MultiplierRoutes,
    /// Closed-loop (LQR) multipliers by two routes.
    pub closed: MultiplierRoutes,
    /// The weights in use.
    pub weights: LqrSpec,
    /// Planning + design time (or the retuning's), ms.
    pub design_ms: f64,
}

/// The walker in closed loop with its planned controller.
pub trait LiveLoop<const S: usize>: HybridSystem<S> + Send + Sync {
    /// The motors' torques at x, N·m.
    fn torques(&self, x: &SVector<f64, S>) -> Vec<f64>;
    /// The LQR is on (else v = 0).
    fn lqr_on(&self) -> bool;
    /// The same design with the LQR on or off.
    fn with_lqr(&self, on: bool) -> Arc<dyn LiveLoop<S>>;
    /// The design with new diag(Q) (also at the jump) and diag(R), on the same cycle and
    /// linearization.
    fn retuned(&self, q: &[f64], r: &[f64]) -> Result<Arc<dyn LiveLoop<S>>, String>;
    /// The design's numbers.
    fn report(&self) -> &LoopReport;
    /// Why a failed walk failed, if the state shows it (fell off the planned step), else "".
    fn lost_words(&self, x: &SVector<f64, S>) -> String;
}

/// Linkages whose cycle can be planned and stabilized (three links with two motors).
pub trait Plannable<const S: usize> {
    /// Plans the cycle of `sc` and designs its LQR.
    fn planned_loop(sc: &LinkageScenario) -> Result<Arc<dyn LiveLoop<S>>, String>;
}

fn not_planned(sc: &LinkageScenario) -> String {
    format!(
        "a planned cycle needs {LINKS} links and {} motors; this linkage has {} links",
        LINKS - 1,
        sc.linkage.links.len()
    )
}

impl Plannable<2> for LinkageSystem<1> {
    fn planned_loop(sc: &LinkageScenario) -> Result<Arc<dyn LiveLoop<2>>, String> {
        Err(not_planned(sc))
    }
}

impl Plannable<4> for LinkageSystem<2> {
    fn planned_loop(sc: &LinkageScenario) -> Result<Arc<dyn LiveLoop<4>>, String> {
        Err(not_planned(sc))
    }
}

impl Plannable<6> for LinkageSystem<3> {
    fn planned_loop(sc: &LinkageScenario) -> Result<Arc<dyn LiveLoop<6>>, String> {
        let started = std::time::Instant::now();
        let sys = super::gait::scenario_system::<LINKS>(sc)?;
        let spec = sc.plan.as_ref().ok_or("no [linkage.plan]")?;
        let weights = sc
            .lqr
            .as_ref()
            .ok_or("no [linkage.lqr]: the planned cycle needs its controller")?;
        let gait = plan(&sys, spec).map_err(|e| format!("planning: {e}"))?;
        let d = design(&sys, &gait, weights).map_err(|e| format!("LQR: {e}"))?;
        let motors = sc.motors.iter().map(|m| m.name.clone()).collect();
        let motor_links = sc
            .motors
            .iter()
            .map(|m| m.against.map_or(m.on, |a| a.max(m.on)))
            .collect();
        PlannedLoop::new(Arc::new(d), true, started, motors, motor_links).map(|l| Arc::new(l) as _)
    }
}

/// The torso biped's loop.
struct PlannedLoop {
    design: Arc<Design>,
    lqr: bool,
    report: Arc<LoopReport>,
}

impl PlannedLoop {
    fn new(
        design: Arc<Design>,
        lqr: bool,
        started: std::time::Instant,
        motors: Vec<String>,
        motor_links: Vec<usize>,
    ) -> Result<Self, String> {
        let (open, closed) = multiplier_routes(&design).map_err(|e| e.to_string())?;
        let g = &design.gait;
        let report = Arc::new(LoopReport {
            fixed_point: g.start_state.to_vec(),
            period_s: design.linearization.period_s,
            step_length_m: g.step_length_m,
            zero_dynamics: g.zero_dynamics_multiplier,
            residual: g.residual,
            planned_peak_nm: g.max_torque_nm.iter().copied().fold(0.0, f64::max),
            motors,
            motor_links,
            open,
            closed,
            weights: design.weights.clone(),
            design_ms: started.elapsed().as_secs_f64() * 1e3,
        });
        Ok(Self {
            design,
            lqr,
            report,
        })
    }

    /// The feedback in use: the LQR, or v = 0 within the torque limit.
    fn feedback(&self) -> Stabilizer<'_> {
        if self.lqr {
            Stabilizer::lqr(&self.design)
        } else {
            Stabilizer::open_loop(&self.design.transverse)
                .limited(self.design.weights.max_torque_nm)
        }
    }

    fn with<R>(&self, f: impl FnOnce(&dyn HybridSystem<6>) -> R) -> R {
        let fb = self.feedback();
        let cl = ClosedLoop {
            plant: self.design.transverse.system(),
            feedback: &fb,
        };
        f(&cl)
    }
}

impl HybridSystem<6> for PlannedLoop {
    fn field(&self, t_s: f64, x: &SVector<f64, 6>) -> SVector<f64, 6> {
        self.with(|s| s.field(t_s, x))
    }
    fn field_jacobian(&self, t_s: f64, x: &SVector<f64, 6>) -> SMatrix<f64, 6, 6> {
        self.with(|s| s.field_jacobian(t_s, x))
    }
    fn guards(&self) -> &[GuardInfo] {
        self.design.transverse.system().guards()
    }
    fn guard(&self, i: usize, x: &SVector<f64, 6>) -> f64 {
        self.design.transverse.system().guard(i, x)
    }
    fn guard_gradient(&self, i: usize, x: &SVector<f64, 6>) -> SVector<f64, 6> {
        self.design.transverse.system().guard_gradient(i, x)
    }
    fn guard_enabled(&self, i: usize, x: &SVector<f64, 6>) -> bool {
        self.design.transverse.system().guard_enabled(i, x)
    }
    fn reset(&self, i: usize, x: &SVector<f64, 6>) -> SVector<f64, 6> {
        self.design.transverse.system().reset(i, x)
    }
    fn reset_jacobian(&self, i: usize, x: &SVector<f64, 6>) -> SMatrix<f64, 6, 6> {
        self.design.transverse.system().reset_jacobian(i, x)
    }
}

impl LiveLoop<6> for PlannedLoop {
    fn torques(&self, x: &SVector<f64, 6>) -> Vec<f64> {
        use crate::dynamics::Feedback;
        self.feedback().input(0.0, x).iter().copied().collect()
    }

    fn lqr_on(&self) -> bool {
        self.lqr
    }

    fn with_lqr(&self, on: bool) -> Arc<dyn LiveLoop<6>> {
        Arc::new(Self {
            design: self.design.clone(),
            lqr: on,
            report: self.report.clone(),
        })
    }

    fn retuned(&self, q: &[f64], r: &[f64]) -> Result<Arc<dyn LiveLoop<6>>, String> {
        let started = std::time::Instant::now();
        let weights = LqrSpec {
            q: q.to_vec(),
            r: r.to_vec(),
            q_jump: q.to_vec(),
            max_torque_nm: self.design.weights.max_torque_nm,
        };
        let d = design_on(
            self.design.transverse.clone(),
            self.design.linearization.clone(),
            &self.design.gait,
            &weights,
            Some(&self.design.riccati),
        )
        .map_err(|e| e.to_string())?;
        Ok(Arc::new(PlannedLoop::new(
            Arc::new(d),
            self.lqr,
            started,
            self.report.motors.clone(),
            self.report.motor_links.clone(),
        )?))
    }

    fn report(&self) -> &LoopReport {
        &self.report
    }

    fn lost_words(&self, x: &SVector<f64, 6>) -> String {
        super::stabilize::lost_words(&self.design.gait, x)
    }
}
