//! The lecture tour's step switch (issue 17's budget: ≤ 100 ms): what the worker does on a
//! step's `Load` — the session built for the step's scenario (its cycle solved), the step's
//! commands applied and the first snapshot published ("switch"), and, for systems that plan on
//! a thread of their own (the devil stick, the planned compass), until that plan has arrived
//! ("ready"); "prepare" and "prepare_ready": the tour's start, every configuration it uses
//! prepared at once — how long that holds the worker, and until every plan is ready; and
//! "revisit": the app's path, one session whose tour start prepared every configuration the
//! tour uses — a step's `Load` resumes the system kept with it.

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
    // The tour's start on the worker: `Prepare` with every configuration the tour uses, from
    // a fresh session on step 1 — "prepare": how long it holds the worker (the systems that
    // solve their cycle on start do it there; the planners go on on their own threads), and
    // "prepare_ready": until every plan has arrived.
    let prepare = || {
        let s = Session::new(t.steps[0].config.clone());
        let mut model = orbitscope::app::ui::UiModel::from_config(&t.steps[0].config);
        let state = tour::TourState {
            tour: std::sync::Arc::new(t.clone()),
            index: 0,
        };
        let cmds: Vec<_> = tour::start(state, &mut model)
            .into_iter()
            .filter_map(|a| match a {
                orbitscope::app::ui::UiAction::Command(c) => Some(c),
                _ => None,
            })
            .collect();
        (s, cmds)
    };
    // Timed up to the Prepare's return, or on until every plan is ready; the rest waited for
    // outside the timing.
    for (name, until_ready) in [("prepare", false), ("prepare_ready", true)] {
        g.bench_function(name, |b| {
            b.iter_custom(|n| {
                let mut total = std::time::Duration::ZERO;
                for _ in 0..n {
                    let (mut s, cmds) = prepare();
                    let started = std::time::Instant::now();
                    for c in cmds {
                        s.apply(c);
                    }
                    if until_ready {
                        s.finish_all_jobs();
                    }
                    total += started.elapsed();
                    s.finish_all_jobs();
                }
                total
            })
        });
    }
    // The app's path: the worker's one session, the tour's configurations prepared at its
    // start (`tour::start`) and their plans done, then a switch to each step from another.
    let mut s = Session::new(t.steps[0].config.clone());
    let mut model = orbitscope::app::ui::UiModel::from_config(&t.steps[0].config);
    let state = tour::TourState {
        tour: std::sync::Arc::new(t.clone()),
        index: 0,
    };
    for a in tour::start(state, &mut model) {
        if let orbitscope::app::ui::UiAction::Command(c) = a {
            s.apply(c);
        }
    }
    s.finish_all_jobs();
    let show = |s: &mut Session, step: &orbitscope::panel::tour::TourStep| {
        s.apply(orbitscope::seam::Command::Load(Box::new(
            step.config.clone(),
        )));
        for cmd in &step.commands {
            s.apply(cmd.clone());
        }
        black_box(s.snapshot());
    };
    let mut seen = std::collections::HashSet::new();
    for (k, step) in t.steps.iter().enumerate() {
        if !seen.insert(step.config.scenario.name()) {
            continue;
        }
        let other = &t.steps[(k + 1) % t.steps.len()];
        g.bench_function(format!("revisit/{}", step.config.scenario.name()), |b| {
            b.iter_custom(|n| {
                let mut total = std::time::Duration::ZERO;
                // (Each step's own background work, a diagram or a basin, waited for outside
                // the timing, as in "switch".)
                for _ in 0..n {
                    show(&mut s, other);
                    s.finish_jobs();
                    let started = std::time::Instant::now();
                    show(&mut s, step);
                    total += started.elapsed();
                    s.finish_jobs();
                }
                total
            })
        });
    }
    g.finish();
}

criterion_group!(tour_benches, benches);
criterion_main!(tour_benches);
