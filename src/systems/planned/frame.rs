//! The planned compass's published state: the walker as the compass's views draw it (a
//! [`CompassFrame`] whose gait is the planned cycle) and the plan's own numbers.

use std::any::Any;
use std::io::Write;
use std::sync::Arc;

use crate::seam::SystemFrame;
use crate::systems::compass::CompassFrame;
use crate::systems::compass::GaitView;
use crate::systems::compass::planner::PlannedCycle;

/// Where an arc's jump lands, against the surfaces' γ+ curves.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ArcGap {
    /// Distance in the state space from F(x*(T−)) (on F(γk−)) to the nearest point of the
    /// arc's own γk+: zero where the jump keeps Z_k (a one-jump cycle), the limp otherwise.
    pub own_gamma_plus: f64,
    /// The same distance to the next arc's γ(k+1)+, where the planned cycle lands (zero up to
    /// the planner's residual).
    pub next_gamma_plus: f64,
}

/// A planned cycle and what the live walker and its views need of it.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanView {
    /// The planner's result (arcs, coefficients, residual, its own simulation check).
    pub cycle: PlannedCycle,
    /// The cycle as the compass's views draw it: samples over every arc, the jumps between
    /// them, each arc's surface Z_k with γk± and F(γk−).
    pub gait: Arc<GaitView>,
    /// Per arc: (θ, θ*̇(θ)²) from θ+ to θ− on a fine grid, for I of x⊥.
    pub profiles: Vec<Vec<[f64; 2]>>,
    /// Per arc: where its jump lands.
    pub gaps: Vec<ArcGap>,
    /// The nontrivial multipliers of the closed loop's return map to Γ+ over the whole cycle
    /// (central differences of the simulated map), (re, im) by decreasing modulus.
    pub multipliers: Vec<[f64; 2]>,
    /// Second route: the multiplier of the hybrid zero dynamics, ∏ δk² Ψk (Ψk: how arc k's
    /// reduced dynamics scales θ̇², δk = θ̇+/θ̇− of its jump) — one of the closed loop's
    /// multipliers, the others are those of y, ẏ (≈ e^(−20 T)).
    pub zero_dynamics_multiplier: f64,
    /// Wall-clock time of the plan and its analysis, ms.
    pub plan_ms: f64,
}

impl PlanView {
    /// Which arc's φ covers `q1` first, starting with `arc`: x⊥ of a state.
    pub fn transverse(&self, arc: usize, x: &[f64; 4]) -> Option<[f64; 3]> {
        let prof = self.profiles.get(arc)?;
        let (lo, hi) = match (prof.first(), prof.last()) {
            (Some(a), Some(b)) => (a[0].min(b[0]), a[0].max(b[0])),
            _ => return None,
        };
        if !(lo..=hi).contains(&x[0]) {
            return None;
        }
        let (p, dp, _) = self.cycle.constraint(arc, x[0]);
        let star = interpolate_profile(prof, x[0]);
        Some([x[1] * x[1] - star, x[2] - p, x[3] - dp * x[1]])
    }
}

/// θ*̇(θ)² at θ on a profile (linear between its grid points, θ decreasing or increasing).
pub fn interpolate_profile(prof: &[[f64; 2]], theta: f64) -> f64 {
    let n = prof.len();
    if n == 0 {
        return f64::NAN;
    }
    if n == 1 {
        return prof[0][1];
    }
    let (t0, t1) = (prof[0][0], prof[n - 1][0]);
    let u = ((theta - t0) / (t1 - t0)).clamp(0.0, 1.0) * (n - 1) as f64;
    let k = (u.floor() as usize).min(n - 2);
    let f = u - k as f64;
    prof[k][1] * (1.0 - f) + prof[k + 1][1] * f
}

/// Everything the planned compass's views draw.
#[derive(Clone, Debug, PartialEq)]
pub struct PlannedFrame {
    /// The walker, as the compass's views draw it (its gait: the planned cycle).
    pub walker: CompassFrame,
    /// The plan, once computed.
    pub plan: Option<Arc<PlanView>>,
    /// Jumps of the cycle (1, or 2 for the limping cycle).
    pub jumps: usize,
    /// The arc the walker is on (0-based).
    pub arc: usize,
    /// The plan is being computed (on its own thread).
    pub planning: bool,
    /// Why there is no plan, if planning failed.
    pub plan_error: Option<String>,
}

impl SystemFrame for PlannedFrame {
    fn events(&self) -> usize {
        self.walker.events()
    }
    fn stopped(&self) -> bool {
        self.walker.stopped()
    }
    fn named_points(&self) -> Vec<(String, [f64; 2])> {
        self.walker.named_points()
    }
    fn write_history_csv(&self, w: &mut dyn Write) -> std::io::Result<()> {
        self.walker.write_history_csv(w)
    }
    fn probe(&self) -> serde_json::Value {
        let mut v = self.walker.probe();
        if let Some(o) = v.as_object_mut() {
            o.insert("jumps".into(), self.jumps.into());
            o.insert("arc".into(), self.arc.into());
            o.insert("planning".into(), self.planning.into());
            o.insert(
                "plan".into(),
                self.plan.as_ref().map_or(serde_json::Value::Null, |p| {
                    serde_json::json!({
                        "residual": p.cycle.residual,
                        "simulated_return_error": p.cycle.simulated_return_error,
                        "period_s": p.gait.period_s,
                        "gaps": p.gaps,
                        "multipliers": p.multipliers,
                        "zero_dynamics_multiplier": p.zero_dynamics_multiplier,
                    })
                }),
            );
        }
        v
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}
