//! Whether a walker's cycle is one the ground can carry: the verdict from a system's contact
//! measurements — the trailing foot's velocity normal to the ground just after the strike (it
//! must lift off), the stance contact's force along the arc (the ground pushes, never pulls;
//! inside the friction cone where a coefficient is given) and the swing foot's clearance
//! (reported, not judged). Each walker measures these in its own model (the compass by hand,
//! a linkage from its derived mass points) and gets the same report and words from here.

use nalgebra::SVector;
use serde::Serialize;

use crate::dynamics::{HybridSim, HybridSystem, SimOptions};

/// Samples of the arc at which the contact force is evaluated (400 over a step).
pub const ARC_SAMPLES: usize = 400;

/// The physical checks of a cycle.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Validity {
    /// Whether every check passes.
    pub physical: bool,
    /// Why not (empty when physical), one sentence each.
    pub reasons: Vec<String>,
    /// The trailing foot's velocity normal to the ground just after the strike, m/s (must be
    /// positive); `None` where the foot that leaves is not the one that strikes next (a
    /// rimless wheel's spokes).
    pub liftoff_velocity_m_s: Option<f64>,
    /// Smallest normal force on the stance contact along the arc, N (must be ≥ 0).
    pub min_normal_force_n: f64,
    /// Its time after the strike, s.
    pub min_normal_force_at_s: f64,
    /// Largest |F_t| / F_n along the arc where F_n > 0 (the friction coefficient the cycle
    /// needs).
    pub max_friction_ratio: f64,
    /// The friction coefficient checked against, if one is given.
    pub friction_coeff: Option<f64>,
    /// Lowest swing-foot height above the ground between the strikes, m (negative: the foot is
    /// assumed lifted out of the way; reported, not judged).
    pub min_swing_clearance_m: f64,
}

impl Validity {
    /// The checks and the verdict as lines of text (the command line's report).
    pub fn lines(&self) -> Vec<String> {
        vec![
            match self.liftoff_velocity_m_s {
                Some(l) => format!(
                    "liftoff velocity      {l:+.6} m/s (trailing foot, normal to the slope, just after the strike; > 0 to lift off)"
                ),
                None => "liftoff velocity      not checked (the foot that leaves is not the one that strikes next)".into(),
            },
            format!(
                "stance normal force   min {:.3} N at t = {:.4} s; max |F_t|/F_n {:.4} (the friction coefficient the cycle needs)",
                self.min_normal_force_n, self.min_normal_force_at_s, self.max_friction_ratio
            ),
            if self.physical {
                "physical              yes: the ground can walk this cycle".into()
            } else {
                format!("physical              NO: {}", self.reasons.join("; "))
            },
        ]
    }
}

/// The contact force at one time of the arc, in the ground's frame, N.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactSample {
    /// Time after the strike, s.
    pub t_s: f64,
    /// Normal component (positive: the ground pushes).
    pub normal_n: f64,
    /// Tangential component.
    pub tangent_n: f64,
}

/// The verdict of the measurements: `arc_complete` says whether the samples cover the arc
/// (a failed simulation is a reason of its own).
pub fn verdict(
    liftoff_velocity_m_s: Option<f64>,
    samples: &[ContactSample],
    arc_complete: bool,
    min_swing_clearance_m: f64,
    friction_coeff: Option<f64>,
) -> Validity {
    let mut min_fn = f64::INFINITY;
    let mut min_fn_at = 0.0;
    let mut max_ratio: f64 = 0.0;
    for s in samples {
        if s.normal_n < min_fn || s.normal_n.is_nan() {
            min_fn = s.normal_n;
            min_fn_at = s.t_s;
        }
        if s.normal_n > 0.0 {
            max_ratio = max_ratio.max(s.tangent_n.abs() / s.normal_n);
        }
    }
    let mut reasons = Vec::new();
    // NaN fails every check.
    if let Some(v) = liftoff_velocity_m_s
        && (v <= 0.0 || v.is_nan())
    {
        reasons.push(format!(
            "the trailing foot moves into the slope right after the strike (normal velocity {v:+.4} m/s, must be > 0): it cannot lift off"
        ));
    }
    if !arc_complete || samples.is_empty() {
        reasons.push("the arc could not be followed to the next strike".into());
    } else if min_fn < 0.0 || min_fn.is_nan() {
        reasons.push(format!(
            "the ground would have to pull the stance foot (normal force {min_fn:.2} N at t = {min_fn_at:.3} s)"
        ));
    }
    if let Some(mu) = friction_coeff
        && (max_ratio > mu || max_ratio.is_nan())
    {
        reasons.push(format!(
            "the stance foot slips: |F_t|/F_n reaches {max_ratio:.3}, above the friction coefficient {mu}"
        ));
    }
    Validity {
        physical: reasons.is_empty(),
        reasons,
        liftoff_velocity_m_s,
        min_normal_force_n: min_fn,
        min_normal_force_at_s: min_fn_at,
        max_friction_ratio: max_ratio,
        friction_coeff,
        min_swing_clearance_m,
    }
}

/// The cycle through `x0` = x*(0+) of period `period_s` checked on `slope_rad`: the arc
/// sampled at [`ARC_SAMPLES`] times, where `at` gives the contact force (world frame, N) and
/// the swing foot's height above the ground (m), or `None` where the model cannot say (a
/// singular mass matrix: the arc counts as not followed); then the [`verdict`].
pub fn check_arc<const S: usize, H: HybridSystem<S> + ?Sized>(
    sys: &H,
    x0: &SVector<f64, S>,
    period_s: f64,
    slope_rad: f64,
    liftoff_velocity_m_s: Option<f64>,
    friction_coeff: Option<f64>,
    at: impl Fn(f64, &SVector<f64, S>) -> Option<([f64; 2], f64)>,
) -> Validity {
    let (tangent, normal) = slope_frame(slope_rad);
    let mut samples = Vec::with_capacity(ARC_SAMPLES);
    let mut min_clearance = f64::INFINITY;
    let mut complete = period_s.is_finite() && period_s > 0.0;
    match HybridSim::new(sys, 0.0, *x0, SimOptions::with_tol(1e-10)) {
        Ok(mut sim) if complete => {
            for k in 0..ARC_SAMPLES {
                let t = period_s * k as f64 / ARC_SAMPLES as f64;
                if k > 0 && !matches!(sim.advance(t), Ok(None)) {
                    complete = false;
                    break;
                }
                let x = *sim.state();
                let Some((f, height_m)) = at(t, &x) else {
                    complete = false;
                    break;
                };
                samples.push(ContactSample {
                    t_s: t,
                    normal_n: f[0] * normal[0] + f[1] * normal[1],
                    tangent_n: f[0] * tangent[0] + f[1] * tangent[1],
                });
                // The ends touch the ground by construction (h = 0): judge between them.
                if k >= ARC_SAMPLES / 20 {
                    min_clearance = min_clearance.min(height_m);
                }
            }
        }
        _ => complete = false,
    }
    verdict(
        liftoff_velocity_m_s,
        &samples,
        complete,
        min_clearance,
        friction_coeff,
    )
}

/// The slope's unit tangent (downhill, +x) and normal (up), world frame: the ground of every
/// walker here descends towards +x at `slope_rad`.
pub fn slope_frame(slope_rad: f64) -> ([f64; 2], [f64; 2]) {
    (
        [slope_rad.cos(), -slope_rad.sin()],
        [slope_rad.sin(), slope_rad.cos()],
    )
}
