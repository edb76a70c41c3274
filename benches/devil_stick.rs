//! Devil stick: planning (shape search + equality solve), linearization + Riccati + gains, and
//! one closed-loop revolution of the nonlinear stick.

use criterion::{Criterion, criterion_group, criterion_main};
use orbitscope::analysis::propeller::{PropellerSpec, plan_propeller};
use orbitscope::analysis::propeller_control::{
    StickLqrWeights, StickMode, StickPerturbation, design_for, simulate,
};
use orbitscope::models::devil_stick::StickParams;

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
    let ctrl = design_for(plan.clone(), StickLqrWeights::default()).unwrap();
    let x0 = StickPerturbation::DEFAULT.apply(&ctrl.start());
    g.bench_function("closed_loop_revolution", |b| {
        b.iter(|| simulate(&ctrl, &x0, 1, StickMode::Controlled, None))
    });
    g.finish();
}

criterion_group!(devil, benches);
criterion_main!(devil);
