//! The lecture tour's step switch (issue 17's budget: ≤ 100 ms): what the worker does on a
//! step's `Load` — the session built for the step's scenario (its cycle solved), the step's
//! commands applied and the first snapshot published ("switch"), and, for systems that plan on
//! a thread of their own (the devil stick, the planned compass), until that plan has arrived
//! ("ready").

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use orbitscope::app::tour;
use orbitscope::shell::Session;

fn benches(c: &mut Criterion) {
    let t = tour::load(None).expect("the built-in tour");
    let mut g = c.benchmark_group("tour_step");
    g.sample_size(10)
        .warm_up_time(std::time::Duration::from_millis(500))
        .measurement_time(std::time::Duration::from_secs(2));
    let mut seen = std::collections::HashSet::new();
    for step in &t.steps {
        let name = step.config.scenario.name();
        if !seen.insert(name) {
            continue;
        }
        // The switch timed alone; each session's background plan is then waited for outside
        // the timing, so that detached planners do not pile up and slow the next samples.
        g.bench_function(format!("switch/{name}"), |b| {
            b.iter_custom(|n| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..n {
                    let started = std::time::Instant::now();
                    let mut s = Session::new(step.config.clone());
                    for cmd in &step.commands {
                        s.apply(cmd.clone());
                    }
                    black_box(s.snapshot());
                    total += started.elapsed();
                    s.finish_jobs();
                }
                total
            })
        });
        g.bench_function(format!("ready/{name}"), |b| {
            b.iter(|| {
                let mut s = Session::new(step.config.clone());
                for cmd in &step.commands {
                    s.apply(cmd.clone());
                }
                s.finish_jobs();
                black_box(s.snapshot())
            })
        });
    }
    g.finish();
}

criterion_group!(tour_benches, benches);
criterion_main!(tour_benches);
