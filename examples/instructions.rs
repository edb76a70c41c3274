//! Work to count instructions of with valgrind's callgrind: `cargo run --release --example
//! instructions -- WHAT N` runs N repetitions of WHAT (`walk`: one passive gait step at tol
//! 1e-10; `lqr`: one step of the compass under the transverse LQR, tol 1e-11; `open`: the
//! same step with the controller off; `stick-design`: the devil stick's linearization on 2001
//! points + periodic Riccati + gains; `stick-retune`: the Riccati and gains alone on the same
//! linearization, what a change of Q or R costs). The setup is the same for every N, so the difference
//! of two counts (N and 0) divided by N is the instructions of one repetition —
//! `scripts/perf-table.sh` does that.

use std::hint::black_box;

use orbitscope::systems::compass::gait::{GaitOptions, find_gait_cold, walk_step};
use orbitscope::systems::compass::lqr::{LqrWeights, design, walk_controlled};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams, CompassState};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let what = args.get(1).map_or("walk", String::as_str);
    let n: usize = args.get(2).map_or(Ok(1), |s| s.parse())?;
    let params = CompassParams::default();
    match what {
        "walk" => {
            let model = CompassBiped::new(params)?;
            let gait = find_gait_cold(&params, &GaitOptions::default())?;
            let opts = GaitOptions {
                sim: orbitscope::dynamics::SimOptions::with_tol(1e-10),
                ..GaitOptions::default()
            };
            for _ in 0..n {
                black_box(walk_step(&model, black_box(&gait.fixed_point), &opts, 0)?);
            }
        }
        "lqr" | "open" => {
            let p46 = params.with_slope_rad(4.6f64.to_radians());
            let d = design(&p46, LqrWeights::default())?;
            let x0 = d.gait.fixed_point + CompassState::new(0.0, 0.02, 0.0, -0.05);
            for _ in 0..n {
                black_box(walk_controlled(&d, black_box(&x0), 1, what == "lqr"));
            }
        }
        "stick-design" | "stick-retune" => {
            use orbitscope::systems::devil_stick::control::{
                STICK_LQR_SAMPLES, StickLqrWeights, design_for, design_on, linearize,
            };
            use orbitscope::systems::devil_stick::model::StickParams;
            use orbitscope::systems::devil_stick::propeller::{PropellerSpec, plan_propeller};
            let plan = plan_propeller(&StickParams::default(), &PropellerSpec::default())?;
            let lin = linearize(&plan, STICK_LQR_SAMPLES)?;
            for _ in 0..n {
                let w = StickLqrWeights::default();
                if what == "stick-design" {
                    black_box(design_for(plan.clone(), w)?);
                } else {
                    black_box(design_on(plan.clone(), lin.clone(), w)?);
                }
            }
        }
        other => {
            return Err(format!(
                "unknown work {other:?}: walk, lqr, open, stick-design or stick-retune"
            )
            .into());
        }
    }
    Ok(())
}
