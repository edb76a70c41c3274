//! Benchmarks of the hybrid core on the passive compass biped.
//!
//! - `walk_step/tol_1e-10`: one gait step (heel strike to heel strike) at rtol = atol = 1e-10,
//!   plain state; steps per second = 1 / time.
//! - `linkage/compass_step_{hand_written,derived}_tol_1e-10`: one step of the compass, the
//!   hand-written model against the one derived from its linkage description.
//! - `walk_step_variational/tol_1e-12`: the same with the variational equations and saltation.
//! - `gait_cold/lecture_slope`: Newton from the cold guess + exact Jacobian + multipliers.
//! - `continuation/period1_1000_slopes`: the period-1 gait followed over 1000 slopes from 0.5°
//!   to 4° with multipliers and bifurcation detection (one located).
//! - `continuation/basin_64x64_50_steps`: a 64×64 basin on Γ+ with up to 50 steps per point
//!   (rayon over rows).
//! - `lqr/design_from_scratch_4.6deg`: gait (cold) + constraint + transverse linearization on
//!   2001 points + periodic hybrid Riccati + gains, at a slope where the passive gait is
//!   unstable; `lqr/redesign_on_gait_4.6deg`: new weights designed anew on that gait (its
//!   constraint, transverse linearization and Riccati solution), `lqr/retune_4.6deg`: the same
//!   weights retuned (the Riccati sweeps from the design's P(T) on its linearization: what the
//!   app's Q/R sliders call); `lqr/closed_loop_one_step`: one step of the walker under the LQR
//!   torque.
//! - `transverse/vhc_from_gait`: the constraint q2 = φ(q1) and the reduced-dynamics series
//!   recovered from the gait (θ-parametrized integration, 128-point Chebyshev fits).
//! - `transverse/linearization_1000`: A(τ), B(τ) on 1000 points, Φ⊥(Te) by integrating A, the
//!   jump L and A0 (plus the variational cross-check step).
//! - `torso/plan`: the torso biped's cycle planned on its Bézier constraint (Gauss–Newton on
//!   the planning equations + the computed-torque step that checks it); `torso/lqr_design`:
//!   the reference θ̇*², the transverse linearization on 801 points, the periodic Riccati
//!   solution and the gains' series; `torso/plan_and_design` both (issue 15's goal: ≤ 100 ms);
//!   `torso/retune_from_q` and `torso/retune`: new weights' Riccati solution and gains on the
//!   same linearization, the sweeps from Q and from the design's P(T) (what the app's sliders
//!   call); `torso/lqr_one_step`: one step under the LQR.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use orbitscope::dynamics::{HybridSim, SimOptions};
use orbitscope::systems::compass::basin::{BasinOptions, basin};
use orbitscope::systems::compass::continuation::{
    ContinuationOptions, continue_branch, period_one,
};
use orbitscope::systems::compass::gait::{
    GaitOptions, find_gait_cold, walk_step, walk_step_variational,
};
use orbitscope::systems::compass::lqr::{LqrWeights, design, design_on, retune, walk_controlled};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};
use orbitscope::systems::compass::transverse::{CycleVhc, transverse_linearization};

fn benches(c: &mut Criterion) {
    let params = CompassParams::default();
    let model = CompassBiped::new(params).expect("valid");
    let gait = find_gait_cold(&params, &GaitOptions::default()).expect("gait");
    let opts10 = GaitOptions {
        sim: SimOptions::with_tol(1e-10),
        ..GaitOptions::default()
    };
    // Work per step, printed once for the record.
    let mut sim = HybridSim::new(&model, 0.0, gait.fixed_point, opts10.sim).expect("start");
    let _ = sim.advance(10.0);
    let st = sim.stats();
    eprintln!(
        "one gait step at 1e-10: {} field evaluations, {} accepted / {} rejected steps",
        st.n_fev, st.n_accepted, st.n_rejected
    );

    c.bench_function("walk_step/tol_1e-10", |b| {
        b.iter(|| walk_step(&model, black_box(&gait.fixed_point), &opts10, 0))
    });
    // The same step of the compass derived from its linkage description against the
    // hand-written model, both through the bare hybrid simulator (issue 15's speed goal: the
    // linkage at ≥ 1/3 of the hand-written speed).
    {
        use orbitscope::systems::linkage::compass::{compass_system, to_linkage};
        let linkage = compass_system(&params).expect("valid");
        let x0 = to_linkage(&gait.fixed_point);
        let mut g = c.benchmark_group("linkage");
        g.bench_function("compass_step_hand_written_tol_1e-10", |b| {
            b.iter(|| {
                let mut sim = HybridSim::new(&model, 0.0, black_box(gait.fixed_point), opts10.sim)
                    .expect("start");
                sim.advance(10.0).expect("a step")
            })
        });
        g.bench_function("compass_step_derived_tol_1e-10", |b| {
            b.iter(|| {
                let mut sim =
                    HybridSim::new(&linkage, 0.0, black_box(x0), opts10.sim).expect("start");
                sim.advance(10.0).expect("a step")
            })
        });
        g.finish();
    }
    let opts12 = GaitOptions::default();
    c.bench_function("walk_step_variational/tol_1e-12", |b| {
        b.iter(|| walk_step_variational(&model, black_box(&gait.fixed_point), &opts12))
    });
    c.bench_function("gait_cold/lecture_slope", |b| {
        b.iter(|| find_gait_cold(black_box(&params), &opts12))
    });
    let slopes: Vec<f64> = (0..1000)
        .map(|k| (0.5 + 3.5 * k as f64 / 999.0).to_radians())
        .collect();
    let start = period_one(&params.with_slope_rad(slopes[0]), &opts12).expect("start");
    let mut g = c.benchmark_group("continuation");
    g.sample_size(10);
    g.bench_function("period1_1000_slopes", |b| {
        b.iter(|| {
            continue_branch(
                &params,
                black_box(start.clone()),
                &slopes,
                &ContinuationOptions::default(),
            )
        })
    });
    g.bench_function("basin_64x64_50_steps", |b| {
        let opts = BasinOptions {
            grid: 64,
            ..BasinOptions::default()
        };
        b.iter(|| basin(black_box(&params), &opts).expect("basin"))
    });
    g.finish();
    let p46 = params.with_slope_rad(4.6f64.to_radians());
    let mut g = c.benchmark_group("lqr");
    g.sample_size(20);
    g.bench_function("design_from_scratch_4.6deg", |b| {
        b.iter(|| design(black_box(&p46), LqrWeights::default()).expect("design"))
    });
    let d = design(&p46, LqrWeights::default()).expect("design");
    // New weights (R halved) on the same gait: designed anew on it (its constraint and
    // transverse linearization again), then retuned from the design's P(T).
    let halved = LqrWeights {
        r: 0.5 * LqrWeights::default().r,
        ..LqrWeights::default()
    };
    g.bench_function("redesign_on_gait_4.6deg", |b| {
        b.iter(|| design_on(&d.gait, black_box(halved)).expect("design"))
    });
    g.bench_function("retune_4.6deg", |b| {
        b.iter(|| retune(&d, black_box(halved)).expect("retune"))
    });
    let x0 = d.gait.fixed_point
        + orbitscope::systems::compass::model::CompassState::new(0.0, 0.02, 0.0, -0.05);
    g.bench_function("closed_loop_one_step", |b| {
        b.iter(|| walk_controlled(&d, black_box(&x0), 1, true))
    });
    // The same step with the controller off (same walker, start, tolerance and code path):
    // the passive baseline the closed loop is compared with.
    g.bench_function("open_loop_one_step", |b| {
        b.iter(|| walk_controlled(&d, black_box(&x0), 1, false))
    });
    g.finish();
    c.bench_function("transverse/vhc_from_gait", |b| {
        b.iter(|| CycleVhc::from_gait(&model, black_box(&gait)).expect("vhc"))
    });
    let vhc = CycleVhc::from_gait(&model, &gait).expect("vhc");
    c.bench_function("transverse/linearization_1000", |b| {
        b.iter(|| transverse_linearization(&model, black_box(&gait), &vhc, 1000).expect("A0"))
    });
}

/// The torso biped's planner and transverse LQR (issue 15).
fn torso(c: &mut Criterion) {
    use orbitscope::systems::linkage::gait::scenario_system;
    use orbitscope::systems::linkage::scenario::load;
    use orbitscope::systems::linkage::stabilize::{Stabilizer, design, design_on, walk};
    use orbitscope::systems::linkage::vhc::plan;
    let sc = load("torso-biped").expect("built in");
    let sys = scenario_system::<3>(&sc).expect("valid");
    let spec = sc.plan.clone().expect("a plan");
    let weights = sc.lqr.clone().expect("an LQR");
    let mut g = c.benchmark_group("torso");
    g.sample_size(20);
    g.bench_function("plan", |b| {
        b.iter(|| plan(&sys, black_box(&spec)).expect("plan"))
    });
    let gait = plan(&sys, &spec).expect("plan");
    g.bench_function("lqr_design", |b| {
        b.iter(|| design(&sys, black_box(&gait), &weights).expect("design"))
    });
    g.bench_function("plan_and_design", |b| {
        b.iter(|| {
            let gait = plan(&sys, black_box(&spec)).expect("plan");
            design(&sys, &gait, &weights).expect("design")
        })
    });
    let d = design(&sys, &gait, &weights).expect("design");
    // New weights (R halved), the sweeps from Q, then from the design's P(T).
    let halved = orbitscope::systems::linkage::scenario::LqrSpec {
        r: weights.r.iter().map(|r| 0.5 * r).collect(),
        ..weights.clone()
    };
    for (name, previous) in [("retune_from_q", None), ("retune", Some(&d.riccati))] {
        g.bench_function(name, |b| {
            b.iter(|| {
                design_on(
                    d.transverse.clone(),
                    d.linearization.clone(),
                    &gait,
                    black_box(&halved),
                    previous,
                )
                .expect("design")
            })
        });
    }
    let x0 = gait.start();
    let lqr = Stabilizer::lqr(&d);
    g.bench_function("lqr_one_step", |b| {
        b.iter(|| walk(&sys, &gait, &lqr, black_box(&x0), 1).expect("a step"))
    });
    g.finish();
}

criterion_group!(walker, benches, torso);
criterion_main!(walker);
