//! `orbitscope sweep`: the period-1 gait followed over a slope range, the period-doubling
//! cascade followed by branch switching, the located bifurcations, and the brute-force
//! bifurcation diagram, as plain data.

use serde::Serialize;

use crate::systems::compass::continuation::{
    Branch, ContinuationOptions, PeriodicOrbit, brute_force, continue_branch, inter_leg_angles,
    period_one, switch_at_period_doubling,
};
use crate::systems::compass::gait::{GaitError, GaitOptions};
use crate::systems::compass::model::CompassParams;

/// Options of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOptions {
    /// Increasing slopes, rad.
    pub slopes_rad: Vec<f64>,
    /// Transient steps of the brute-force walks.
    pub transient_steps: usize,
    /// Steps recorded after the transient.
    pub kept_steps: usize,
    /// Follow the cascade up to this period.
    pub max_period: usize,
}

/// One point of a branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BranchPointReport {
    /// Slope, degrees.
    pub slope_deg: f64,
    /// Post-impact inter-leg angles of the n steps, rad.
    pub inter_leg_rad: Vec<f64>,
    /// Duration of the whole cycle (n steps), s.
    pub cycle_period_s: f64,
    /// Multipliers (re, im) of the n-fold map.
    pub multipliers: Vec<[f64; 2]>,
    /// Largest modulus.
    pub spectral_radius: f64,
    /// ρ < 1.
    pub stable: bool,
    /// Every step of the cycle passes the physical checks ([`crate::systems::compass::validity`]:
    /// the trailing foot lifts off, the stance foot is pushed, not pulled).
    pub physical: bool,
}

/// Where a branch stops (or starts) being physical, located by bisection in the slope.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PhysicalLimitReport {
    /// Period of the branch.
    pub period: usize,
    /// Slope, degrees (the physical side's last slope, to 1e-9 rad).
    pub slope_deg: f64,
    /// Slope, rad.
    pub slope_rad: f64,
    /// Whether the branch is physical below this slope (and not above).
    pub physical_below: bool,
    /// Why the other side is not physical.
    pub reason: String,
}

/// A branch.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BranchReport {
    /// Impacts per cycle.
    pub period: usize,
    /// Its points.
    pub points: Vec<BranchPointReport>,
    /// Why it ended early.
    pub ended: Option<String>,
}

/// A located bifurcation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BifurcationReport {
    /// What happens.
    pub kind: String,
    /// Period of the branch it is on.
    pub period: usize,
    /// Slope, degrees.
    pub slope_deg: f64,
    /// Slope, rad.
    pub slope_rad: f64,
    /// Multipliers there.
    pub multipliers: Vec<[f64; 2]>,
}

/// The whole sweep.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SweepReport {
    /// Branches: period 1 first, then the cascade.
    pub branches: Vec<BranchReport>,
    /// Bifurcations, by slope.
    pub bifurcations: Vec<BifurcationReport>,
    /// Where branches stop or start being physical, by slope.
    pub physical_limits: Vec<PhysicalLimitReport>,
    /// Brute force: (slope in degrees, inter-leg angles of the kept steps; empty = fell).
    pub brute_force: Vec<(f64, Vec<f64>)>,
    /// Remarks (branches not found, switches that failed).
    pub notes: Vec<String>,
}

fn point_report(o: &PeriodicOrbit, physical: bool) -> BranchPointReport {
    BranchPointReport {
        slope_deg: o.parameter.to_degrees(),
        inter_leg_rad: inter_leg_angles(o),
        cycle_period_s: o.step_durations_s.iter().sum(),
        multipliers: o.multipliers.iter().map(|c| [c.re, c.im]).collect(),
        spectral_radius: o.spectral_radius(),
        stable: o.spectral_radius() < 1.0,
        physical,
    }
}

/// The physical checks of every step of a period-n orbit: `None` if all pass, else the first
/// failing step's reasons.
fn unphysical_because(params: &CompassParams, o: &PeriodicOrbit) -> Option<String> {
    let model =
        match crate::systems::compass::model::CompassBiped::new(params.with_slope_rad(o.parameter))
        {
            Ok(m) => m,
            Err(e) => return Some(e.to_string()),
        };
    o.points
        .iter()
        .zip(&o.step_durations_s)
        .map(|(z, d)| {
            let x = crate::systems::compass::gait::section_point(&model, z);
            crate::systems::compass::validity::check(&model, &x, *d, None)
        })
        .find(|v| !v.physical)
        .map(|v| v.reasons.join("; "))
}

/// The slope between two orbits of a branch where its physical verdict changes, by bisection
/// (each trial a Newton solve warm-started by interpolation), to 1e-9 rad.
fn locate_physical_limit(
    params: &CompassParams,
    a: &PeriodicOrbit,
    b: &PeriodicOrbit,
) -> Option<PhysicalLimitReport> {
    let gopts = GaitOptions::default();
    let (lo, hi) = if a.parameter < b.parameter {
        (a, b)
    } else {
        (b, a)
    };
    let physical_below = unphysical_because(params, lo).is_none();
    let (mut s0, mut z0) = (lo.parameter, lo.points[0]);
    let (mut s1, mut z1) = (hi.parameter, hi.points[0]);
    // Said at the grid's point beyond the limit (at the limit itself the margins are zero).
    let reason = unphysical_because(params, if physical_below { hi } else { lo })?;
    while s1 - s0 > 1e-9 {
        let s = 0.5 * (s0 + s1);
        let guess = (z0 + z1) * 0.5;
        let o = crate::systems::compass::continuation::find_periodic(
            &params.with_slope_rad(s),
            &guess,
            lo.period,
            &gopts,
        )
        .ok()?;
        if unphysical_because(params, &o).is_none() == physical_below {
            (s0, z0) = (s, o.points[0]);
        } else {
            (s1, z1) = (s, o.points[0]);
        }
    }
    Some(PhysicalLimitReport {
        period: lo.period,
        slope_deg: s0.to_degrees(),
        slope_rad: s0,
        physical_below,
        reason,
    })
}

/// Runs the sweep; `progress` is called once per brute-force slope.
pub fn sweep(
    params: &CompassParams,
    opts: &SweepOptions,
    progress: &(dyn Fn() + Sync),
) -> Result<SweepReport, GaitError> {
    let branches = SweepBranches::new(params, opts)?;
    let all: Vec<usize> = (0..opts.slopes_rad.len()).collect();
    let brute = branches.brute_force(&all, progress);
    Ok(branches.report(brute))
}

/// A sweep's continuation part — the branches, their bifurcations and the notes (sequential,
/// cheap) — before its brute-force diagram, whose slopes are independent: all of them, or a
/// shard's ([`crate::shard`]), are walked by [`SweepBranches::brute_force`] and the whole
/// put together by [`SweepBranches::report`].
pub struct SweepBranches {
    params: CompassParams,
    opts: SweepOptions,
    branches: Vec<Branch>,
    notes: Vec<String>,
}

impl SweepBranches {
    /// Follows the period-1 gait and the cascade over the slopes.
    pub fn new(params: &CompassParams, opts: &SweepOptions) -> Result<Self, GaitError> {
        let (branches, notes) = follow_branches(params, opts)?;
        Ok(Self {
            params: *params,
            opts: opts.clone(),
            branches,
            notes,
        })
    }

    /// The brute-force diagram at the slopes `slopes_rad[k]`, k in `indices`: the inter-leg
    /// angles of the kept steps (empty where the walker fell), one entry per index.
    pub fn brute_force(&self, indices: &[usize], progress: &(dyn Fn() + Sync)) -> Vec<Vec<f64>> {
        // Brute force from the period-1 branch (or its last point beyond its end).
        let p1: Vec<(f64, nalgebra::Vector3<f64>)> = self.branches[0]
            .points
            .iter()
            .map(|o| (o.parameter, o.points[0]))
            .collect();
        let start_at = |s: f64| -> Option<nalgebra::Vector3<f64>> {
            p1.iter()
                .min_by(|a, b| (a.0 - s).abs().total_cmp(&(b.0 - s).abs()))
                .map(|p| p.1)
        };
        let slopes: Vec<f64> = indices.iter().map(|&k| self.opts.slopes_rad[k]).collect();
        brute_force(
            &self.params,
            &slopes,
            &start_at,
            self.opts.transient_steps,
            self.opts.kept_steps,
            progress,
        )
        .into_iter()
        .map(|(_, v)| v)
        .collect()
    }

    /// The report, with the brute-force diagram of every slope (`brute[k]` at `slopes_rad[k]`).
    pub fn report(self, brute: Vec<Vec<f64>>) -> SweepReport {
        let branches = self.branches;
        let mut bifurcations: Vec<BifurcationReport> = branches
            .iter()
            .flat_map(|b| b.bifurcations.iter())
            .map(|b| BifurcationReport {
                kind: b.kind.words().to_string(),
                period: b.period,
                slope_deg: b.parameter.to_degrees(),
                slope_rad: b.parameter,
                multipliers: b.orbit.multipliers.iter().map(|c| [c.re, c.im]).collect(),
            })
            .collect();
        bifurcations.sort_by(|a, b| a.slope_rad.total_cmp(&b.slope_rad));
        let params = self.params;
        let physical: Vec<Vec<bool>> = branches
            .iter()
            .map(|b| {
                b.points
                    .iter()
                    .map(|o| unphysical_because(&params, o).is_none())
                    .collect()
            })
            .collect();
        let mut physical_limits: Vec<PhysicalLimitReport> = branches
            .iter()
            .zip(&physical)
            .flat_map(|(b, ok)| {
                (1..b.points.len())
                    .filter(|&k| ok[k] != ok[k - 1])
                    .filter_map(|k| locate_physical_limit(&params, &b.points[k - 1], &b.points[k]))
                    .collect::<Vec<_>>()
            })
            .collect();
        physical_limits.sort_by(|a, b| a.slope_rad.total_cmp(&b.slope_rad));
        SweepReport {
            branches: branches
                .iter()
                .zip(&physical)
                .map(|(b, ok)| BranchReport {
                    period: b.period,
                    points: b
                        .points
                        .iter()
                        .zip(ok)
                        .map(|(o, &ok)| point_report(o, ok))
                        .collect(),
                    ended: b.ended.clone(),
                })
                .collect(),
            bifurcations,
            physical_limits,
            brute_force: self
                .opts
                .slopes_rad
                .iter()
                .zip(brute)
                .map(|(s, v)| (s.to_degrees(), v))
                .collect(),
            notes: self.notes,
        }
    }
}

/// The period-1 branch from the first slope where a gait is found, and the cascade by
/// switching at every period doubling.
fn follow_branches(
    params: &CompassParams,
    opts: &SweepOptions,
) -> Result<(Vec<Branch>, Vec<String>), GaitError> {
    let copts = ContinuationOptions::default();
    let gopts = GaitOptions::default();
    let slopes = &opts.slopes_rad;
    let mut notes = Vec::new();
    // Period 1 from the first slope where it is found.
    let mut start = None;
    for (i, &s) in slopes.iter().enumerate() {
        match period_one(&params.with_slope_rad(s), &gopts) {
            Ok(o) => {
                if i > 0 {
                    notes.push(format!(
                        "no period-1 gait found below ψ = {:.4}°",
                        s.to_degrees()
                    ));
                }
                start = Some((i, o));
                break;
            }
            Err(e) if i + 1 == slopes.len() => return Err(e),
            Err(_) => {}
        }
    }
    let Some((i0, o)) = start else {
        return Err(GaitError::NoGait {
            slope_deg: f64::NAN,
            near: [f64::NAN; 3],
            reason: "the sweep was given no slopes".into(),
        });
    };
    let mut branches: Vec<Branch> = vec![continue_branch(params, o, &slopes[i0..], &copts)];
    // The cascade: switch at every period doubling, follow the doubled orbit upwards in ψ.
    let mut k = 0;
    while k < branches.len() {
        let pds: Vec<_> = branches[k]
            .bifurcations
            .iter()
            .filter(|b| {
                b.kind == crate::systems::compass::continuation::BifurcationKind::PeriodDoubling
            })
            .cloned()
            .collect();
        let n = branches[k].period;
        for b in pds {
            if 2 * n > opts.max_period {
                continue;
            }
            match switch_at_period_doubling(params, &b, &gopts) {
                Some(o2) => {
                    let up = o2.parameter > b.parameter;
                    let mut grid = vec![o2.parameter];
                    if up {
                        grid.extend(slopes.iter().copied().filter(|s| *s > o2.parameter));
                    } else {
                        grid.extend(slopes.iter().rev().copied().filter(|s| *s < o2.parameter));
                    }
                    let mut br = continue_branch(params, o2, &grid, &copts);
                    if !up {
                        br.points.reverse();
                    }
                    branches.push(br);
                }
                None => notes.push(format!(
                    "no period-{} orbit found next to the period doubling at ψ = {:.6}°",
                    2 * n,
                    b.parameter.to_degrees()
                )),
            }
        }
        k += 1;
    }
    Ok((branches, notes))
}
