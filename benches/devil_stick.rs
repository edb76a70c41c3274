//! Devil stick: planning (shape search + equality solve), linearization + Riccati + gains,
//! one closed-loop revolution of the nonlinear stick, and the app's share: one 60 Hz tick of the
//! live session, its snapshot, and the scene built from it.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use orbitscope::app::views::build_scene;
use orbitscope::render::draw::DrawList;
use orbitscope::render::scene::{Layout, SceneOptions};
use orbitscope::seam::SessionConfig;
use orbitscope::shell::Session;
use orbitscope::systems::devil_stick::control::{
    StickLqrWeights, StickMode, StickPerturbation, design_for, simulate,
};
use orbitscope::systems::devil_stick::model::StickParams;
use orbitscope::systems::devil_stick::propeller::{PropellerSpec, plan_propeller};

fn benches(c: &mut Criterion) {
    let params = StickParams::default();
    let spec = PropellerSpec::default();
    let mut g = c.benchmark_group("devil_stick");
    g.sample_size(10);
    g.bench_function("plan_with_search_400", |b| {
        b.iter(|| plan_propeller(&params, &spec).unwrap())
    });
    let plan = plan_propeller(&params, &spec).unwrap();
    let fixed = PropellerSpec {
        shape: plan.shape,
        search_evaluations: 0,
        contact_offset_guess_m: plan.contact_offset_m(),
        ..spec
    };
    g.bench_function("plan_fixed_shape", |b| {
        b.iter(|| plan_propeller(&params, &fixed).unwrap())
    });
    g.bench_function("linearize_riccati_gains", |b| {
        b.iter(|| design_for(plan.clone(), StickLqrWeights::default()).unwrap())
    });
    // Its parts: the linearization alone (A, B on 2001 points, the jump), and the design on a
    // given linearization (periodic Riccati + gains + series: what a change of Q or R costs).
    g.bench_function("linearize_2001", |b| {
        b.iter(|| {
            orbitscope::systems::devil_stick::control::linearize(
                &plan,
                orbitscope::systems::devil_stick::control::STICK_LQR_SAMPLES,
            )
            .unwrap()
        })
    });
    let lin = orbitscope::systems::devil_stick::control::linearize(
        &plan,
        orbitscope::systems::devil_stick::control::STICK_LQR_SAMPLES,
    )
    .unwrap();
    // What the app's Q/R sliders call: the same, the sweeps started from the design's P(T)
    // (new weights: R halved).
    let ctrl0 = design_for(plan.clone(), StickLqrWeights::default()).unwrap();
    let halved = StickLqrWeights {
        r: [0.5, 0.5],
        ..StickLqrWeights::default()
    };
    g.bench_function("retune_from_previous", |b| {
        b.iter(|| orbitscope::systems::devil_stick::control::retune(&ctrl0, halved).unwrap())
    });
    g.bench_function("riccati_gains_on_linearization", |b| {
        b.iter(|| {
            orbitscope::systems::devil_stick::control::design_on(
                plan.clone(),
                lin.clone(),
                StickLqrWeights::default(),
            )
            .unwrap()
        })
    });
    let ctrl = design_for(plan.clone(), StickLqrWeights::default()).unwrap();
    let x0 = StickPerturbation::DEFAULT.apply(&ctrl.start());
    g.bench_function("closed_loop_revolution", |b| {
        b.iter(|| simulate(&ctrl, &x0, 1, StickMode::Controlled, None))
    });
    // What the app adds to every design: does the feedback stay inside the friction cone?
    g.bench_function("saturation_check", |b| {
        b.iter(|| {
            orbitscope::systems::devil_stick::control::SaturationCheck::run(
                &ctrl,
                orbitscope::systems::devil_stick::control::SATURATION_CHECK_REVOLUTIONS,
            )
        })
    });
    g.finish();

    // The app: a session on the stick after the default perturbation, mid-run.
    let mut session = Session::new(SessionConfig {
        scenario: orbitscope::systems::devil_stick::SCENARIO,
        systems: orbitscope::seam::SystemConfigs::default().with(
            orbitscope::systems::devil_stick::StickConfig {
                perturbation: [0.005, 0.02, 0.05, 0.2, 0.3],
                ..Default::default()
            },
        ),
        ..SessionConfig::default()
    });
    session.finish_jobs();
    for _ in 0..60 {
        session.advance(1.0 / 60.0);
    }
    let mut g = c.benchmark_group("devil_stick_app");
    // The session keeps running (it is back on the cycle after the first second): the steady
    // cost of a tick with a full history.
    g.bench_function("tick_1_60_s", |b| b.iter(|| session.advance(1.0 / 60.0)));
    g.bench_function("snapshot", |b| b.iter(|| black_box(session.snapshot())));
    let snap = session.snapshot();
    let layout = Layout::new(1280, 720, 1.0);
    let opts = SceneOptions::default();
    let mut draw = DrawList::default();
    g.bench_function("scene_build", |b| {
        b.iter(|| {
            build_scene(Some(black_box(&snap)), &opts, &layout, &mut draw);
            black_box(draw.viewports.len())
        })
    });
    g.finish();
}

criterion_group!(devil, benches);
criterion_main!(devil);
