//! The compass biped's published state: plain data for its views (the walker, its gait, its
//! history, the controller of the actuated scenario, the bifurcation diagram).

use crate::table::CsvTable;
use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use crate::seam::SystemFrame;
use crate::seam::interpolate;
use crate::systems::compass::model::CompassParams;
use crate::systems::compass::sweep::SweepReport;

/// Everything the compass's views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct CompassFrame {
    /// The walker's parameters (slope included).
    pub params: CompassParams,
    /// Current state (q1, q̇1, q2, q̇2).
    pub state: [f64; 4],
    /// Steps completed since the last reset.
    pub step_index: usize,
    /// Time since the last impact (the cursor on the cycle), s.
    pub step_phase_s: f64,
    /// Where the walker's points are.
    pub pose: WalkerPose,
    /// Recent footprints (world frame, m), oldest first.
    pub footprints: Vec<[f64; 2]>,
    /// Recent states, oldest first.
    pub history: Vec<Sample>,
    /// The current gait, if one was found at this slope.
    pub gait: Option<Arc<GaitView>>,
    /// The perturbation added to x*(0+) on reset.
    pub perturbation: [f64; 4],
    /// True after a fall (the walker stays down until a reset).
    pub fallen: bool,
    /// Gait solves since the session started (slope changes actually applied).
    pub gait_solves: u64,
    /// I(q1, q̇1) of the current state about the cycle (None without a constraint).
    pub integral: Option<f64>,
    /// The controller of the actuated scenario, if designed.
    pub controller: Option<ControllerView>,
    /// The walker's bifurcation diagram, once computed
    /// ([`crate::seam::Command::ComputeDiagram`]).
    pub diagram: Option<Arc<SweepReport>>,
    /// A bifurcation diagram is being computed (on its own thread).
    pub diagram_pending: bool,
    /// The walker's linearization and the lecture comparison, once asked for
    /// ([`crate::seam::Command::ComputeLinearization`]); its report says at which slope.
    pub linearization: Option<Arc<crate::systems::compass::linearization::LinearizationView>>,
    /// A linearization is being computed (on its own thread).
    pub linearization_pending: bool,
}

impl SystemFrame for CompassFrame {
    fn events(&self) -> usize {
        self.step_index
    }
    fn stopped(&self) -> bool {
        self.fallen
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        let p = &self.pose;
        vec![
            ("stance_foot", p.stance_foot),
            ("stance_mass", p.stance_mass),
            ("hip", p.hip),
            ("swing_mass", p.swing_mass),
            ("swing_foot", p.swing_foot),
        ]
        .into_iter()
        .map(|(name, p)| (name.to_string(), p))
        .collect()
    }
    /// `t_s,q1_rad,dq1_rad_s,q2_rad,dq2_rad_s,after_impact,hip_torque_nm,` and x⊥:
    /// `transverse_i_rad2_s2,transverse_y_rad,transverse_dy_rad_s` (empty off the arc).
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        let mut t = CsvTable::new(
            w,
            &[
                "t_s",
                "q1_rad",
                "dq1_rad_s",
                "q2_rad",
                "dq2_rad_s",
                "after_impact",
                "hip_torque_nm",
                "transverse_i_rad2_s2",
                "transverse_y_rad",
                "transverse_dy_rad_s",
            ],
        )?;
        for s in &self.history {
            t.row((
                s.t_s,
                s.x,
                u8::from(s.after_impact),
                s.torque_nm,
                s.transverse.map_or([None; 3], |t| t.map(Some)),
            ))?;
        }
        t.finish().map(|_| ())
    }
    fn probe(&self) -> serde_json::Value {
        let g = self.gait.as_ref();
        serde_json::json!({
            "step_phase_s": self.step_phase_s,
            "state": self.state,
            "slope_rad": self.params.slope_rad,
            "period_s": g.map(|g| g.period_s),
            "spectral_radius": g.map(|g| g.spectral_radius),
            "fixed_point": g.map(|g| g.fixed_point),
            "pre_impact": g.map(|g| g.pre_impact),
            "controller_on": self.controller.map(|c| c.on),
            "controller": self.controller.map(|c| serde_json::json!({
                "q": c.q,
                "r": c.r,
                "closed_loop_radius": c.closed_loop_radius,
            })),
            "perturbation": self.perturbation,
            "history_len": self.history.len(),
            "diagram": self.diagram.is_some(),
            "diagram_pending": self.diagram_pending,
            "linearization": self.linearization.as_ref().map(|l| serde_json::json!({
                "slope_rad": l.report.slope_rad,
                "a0": l.transverse.as_ref().ok().map(|t| t.transverse.a0),
                "poincare_jacobian": l.report.poincare_jacobian,
            })),
            "linearization_pending": self.linearization_pending,
        })
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

/// One point of the state history.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Simulation time, s.
    pub t_s: f64,
    /// State (q1, q̇1, q2, q̇2), rad and rad/s.
    pub x: [f64; 4],
    /// True for the first sample after an impact: the history jumps here from the previous
    /// (pre-impact) sample.
    pub after_impact: bool,
    /// Hip torque applied here, N·m (0 for the passive walker).
    pub torque_nm: f64,
    /// The transverse coordinates x⊥ = [I, y, ẏ] about the cycle's constraint q2 = φ(q1)
    /// (I = q̇1² − θ̇*(q1)² in rad²/s², y = q2 − φ(q1) in rad, ẏ = q̇2 − φ′(q1) q̇1 in rad/s);
    /// none where q1 is off the constraint's arc or there is no constraint.
    pub transverse: Option<[f64; 3]>,
}

/// World-frame positions of the walker's points, m (x along the level ground, y up).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WalkerPose {
    /// Stance foot.
    pub stance_foot: [f64; 2],
    /// Stance-leg mass.
    pub stance_mass: [f64; 2],
    /// Hip.
    pub hip: [f64; 2],
    /// Swing-leg mass.
    pub swing_mass: [f64; 2],
    /// Swing foot.
    pub swing_foot: [f64; 2],
}

impl WalkerPose {
    /// The walker's points at `x` with the stance foot at `stance_foot`.
    pub fn of(
        model: &crate::systems::compass::model::CompassBiped,
        x: &crate::systems::compass::model::CompassState,
        stance_foot: nalgebra::Vector2<f64>,
    ) -> Self {
        let p = model.points(x, stance_foot);
        let a = |v: nalgebra::Vector2<f64>| [v.x, v.y];
        Self {
            stance_foot: a(p.stance_foot),
            stance_mass: a(p.stance_mass),
            hip: a(p.hip),
            swing_mass: a(p.swing_mass),
            swing_foot: a(p.swing_foot),
        }
    }
}

/// The current period-1 gait, its linearization and the geometry the views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct GaitView {
    /// Slope ψ, rad.
    pub slope_rad: f64,
    /// Step period Te, s.
    pub period_s: f64,
    /// x*(0+), just after the impact.
    pub fixed_point: [f64; 4],
    /// x*(Te−), just before the impact.
    pub pre_impact: [f64; 4],
    /// Nontrivial multipliers (re, im), by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Largest multiplier modulus.
    pub spectral_radius: f64,
    /// The cycle x*(τ) sampled uniformly on [0, Te] (first = x*(0+), last = x*(Te−)).
    pub cycle: Vec<[f64; 4]>,
    /// The vector field f(x*(τ)) at the same samples.
    pub cycle_field: Vec<[f64; 4]>,
    /// The lecture's normal m+ of Γ+ at x*(0+).
    pub normal_post: [f64; 4],
    /// The normal of Γ− at x*(Te−).
    pub normal_pre: [f64; 4],
    /// Newton iterations of the last solve.
    pub newton_iterations: usize,
    /// Residual |P(z) − z| of the last solve.
    pub newton_residual: f64,
    /// Wall-clock time of the solve, ms.
    pub solve_ms: f64,
    /// The passive cycle's physical checks (liftoff, the stance foot's normal force); `None`
    /// for a planned (actuated) cycle, whose contact forces depend on its torques.
    pub validity: Option<crate::systems::compass::validity::Validity>,
    /// The reduced dynamics on the constraint q2 = φ(q1) recovered from the cycle, if it
    /// could be recovered (of the first arc for a cycle with several jumps).
    pub reduced: Option<ReducedView>,
    /// The further arcs' constraints of a cycle with several jumps (a planned limping cycle:
    /// arc 2 on its own φ₂); empty for a one-jump gait.
    pub more_arcs: Vec<ReducedView>,
    /// The jumps inside the cycle of a cycle with several jumps, in order; the last jump,
    /// `pre_impact` → `fixed_point`, closes the cycle and is not listed.
    pub inner_jumps: Vec<InnerJump>,
}

/// A jump inside a cycle with several jumps.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerJump {
    /// `cycle[index]` is the first sample after the jump.
    pub index: usize,
    /// The state just before it.
    pub pre: [f64; 4],
    /// The state just after it.
    pub post: [f64; 4],
}

/// One arc of a cycle: its samples and the jump that ends it (pre, post).
pub type CycleSegment<'a> = (&'a [[f64; 4]], [f64; 4], [f64; 4]);

/// The (θ, θ̇) plane of the constraint manifold Z: θ = q1, the cycle's θ̇*(θ)² and the curves
/// γ± = Γ± ∩ Z (the lines θ = θ±).
#[derive(Clone, Debug, PartialEq)]
pub struct ReducedView {
    /// θ*(0+): γ+ is the line θ = θ+.
    pub theta_plus: f64,
    /// θ*(Te−): γ− is the line θ = θ−.
    pub theta_minus: f64,
    /// A θ grid over the arc (with a margin), rad.
    pub theta: Vec<f64>,
    /// θ̇*(θ)² at the grid: the level set I = 0 is θ̇² = this, and I = c is θ̇² = this + c.
    pub theta_dot_sq: Vec<f64>,
    /// The constraint q2 = φ(θ) at the grid, rad.
    pub phi: Vec<f64>,
    /// φ′(θ) at the grid.
    pub dphi: Vec<f64>,
    /// The impact map applied to γ− = Z ∩ Γ−: F(θ−, s θ̇*(θ−), φ(θ−), φ′(θ−) s θ̇*(θ−)) for the
    /// speed factors [`Z_SPEEDS`] — on γ+ where the jump keeps the constraint.
    pub gamma_minus_image: Vec<[f64; 4]>,
}

/// The speed factors s of the band of the constraint surface Z the 3-D view draws: the states
/// (θ, s θ̇*(θ), φ(θ), φ′(θ) s θ̇*(θ)) around the cycle (s = 1).
pub const Z_SPEEDS: [f64; 7] = [0.6, 0.733, 0.867, 1.0, 1.133, 1.267, 1.4];

impl ReducedView {
    /// The grid's end at θ+ (the grid runs over the arc from its smaller end to its larger).
    pub fn plus_index(&self) -> usize {
        if self.theta_plus <= self.theta_minus {
            0
        } else {
            self.theta.len().saturating_sub(1)
        }
    }

    /// The grid's end at θ−.
    pub fn minus_index(&self) -> usize {
        self.theta.len().saturating_sub(1) - self.plus_index()
    }
}

impl GaitView {
    /// The cycle's arcs, each with the jump that ends it: one for a one-jump gait.
    pub fn segments(&self) -> Vec<CycleSegment<'_>> {
        let mut out = Vec::with_capacity(self.inner_jumps.len() + 1);
        let mut start = 0;
        for j in &self.inner_jumps {
            let end = j.index.clamp(start, self.cycle.len());
            out.push((&self.cycle[start..end], j.pre, j.post));
            start = end;
        }
        out.push((&self.cycle[start..], self.pre_impact, self.fixed_point));
        out
    }

    /// Every arc's constraint view, the first arc's first.
    pub fn arcs(&self) -> impl Iterator<Item = &ReducedView> {
        self.reduced.iter().chain(&self.more_arcs)
    }

    /// The cycle sample nearest to phase `tau_s` ∈ [0, Te] and the field there.
    pub fn at_phase(&self, tau_s: f64) -> ([f64; 4], [f64; 4]) {
        interpolate(&self.cycle, &self.cycle_field, tau_s / self.period_s)
    }
}

/// The hybrid transverse LQR of the actuated compass, as shown in the panels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ControllerView {
    /// Whether the torque is applied.
    pub on: bool,
    /// diag(Q) on x⊥ = [I, y, ẏ].
    pub q: [f64; 3],
    /// R.
    pub r: f64,
    /// Largest open-loop multiplier modulus.
    pub open_loop_radius: f64,
    /// Largest closed-loop multiplier modulus (linear prediction).
    pub closed_loop_radius: f64,
    /// The closed-loop transverse multipliers (re, im), by decreasing modulus.
    pub closed_loop_multipliers: [[f64; 2]; 3],
    /// Hip torque at the current state, N·m.
    pub torque_nm: f64,
}
