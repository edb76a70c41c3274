//! Every built-in's return map traced (`Returns::trace`, what Python's `simulate` gives as
//! `t`, `x` and `events`): a traced return ends exactly where `Returns::step` does (the same
//! integration, bit for bit), its samples run forward in time from the lifted start to the
//! state after the event that ends it, and a walk of traced returns is the plain walk.

use std::sync::atomic::AtomicBool;

use orbitscope::seam::cycle::{walk, walk_traced};

/// The built-ins whose returns are not traced: the planned compass walks its arcs under their
/// own controllers and gives the points only.
const UNTRACED: [&str; 2] = ["compass-planned", "compass-limping"];

#[test]
fn a_traced_return_ends_where_the_return_map_steps() {
    let mut traced = 0;
    for b in orbitscope::registry::builtins() {
        let name = b.scenario.name();
        let sc = orbitscope::scenario::load(name).unwrap();
        let Some(r) = sc.system.returns(sc.kind, &sc.systems) else {
            assert!(UNTRACED.contains(&name), "{name} gives no return map");
            continue;
        };
        let r = r.unwrap_or_else(|e| panic!("{name}: {e}"));
        let mut z = r.fixed_point();
        // Off the cycle along the last coordinate (a rate), so that the return is not z*.
        *z.last_mut().unwrap() += 0.01;
        let Some(tr) = r.trace(&z, None) else {
            assert!(UNTRACED.contains(&name), "{name} traces no return");
            continue;
        };
        traced += 1;
        assert!(
            !UNTRACED.contains(&name),
            "{name} traces now: update UNTRACED"
        );
        let step = r
            .step(&z)
            .unwrap_or_else(|| panic!("{name}: the return failed"));
        assert_eq!(
            tr.next.as_ref(),
            Some(&step),
            "{name}: trace and step differ"
        );
        let n = r.state_names().len();
        assert!(n > 0 && tr.x.iter().all(|x| x.len() == n), "{name}");
        assert_eq!(tr.t_s.len(), tr.x.len(), "{name}");
        assert_eq!(tr.t_s[0], 0.0, "{name}");
        assert!(
            tr.t_s.windows(2).all(|w| w[1] >= w[0]),
            "{name}: time runs back"
        );
        // The last event ends the return at the last sample, recorded before and after.
        let (t_end, _) = tr
            .events
            .last()
            .unwrap_or_else(|| panic!("{name}: no event"));
        let k = tr.t_s.len();
        assert_eq!((tr.t_s[k - 2], tr.t_s[k - 1]), (*t_end, *t_end), "{name}");
        assert!(tr.t_s.len() > 4, "{name}: {} samples", tr.t_s.len());
    }
    assert_eq!(traced, 10, "the traced built-ins");
}

#[test]
fn a_walk_of_traced_returns_is_the_walk_and_keeps_one_clock() {
    let stop = AtomicBool::new(false);
    for name in [
        "compass-lqr",
        "simplest-walker",
        "kneed-walker",
        "bouncing-ball",
        "toy",
    ] {
        let sc = orbitscope::scenario::load(name).unwrap();
        let r = sc.system.returns(sc.kind, &sc.systems).unwrap().unwrap();
        let mut z0 = r.fixed_point();
        *z0.last_mut().unwrap() += 0.02;
        let plain = walk(&*r, z0.clone(), 6, &stop);
        let t = walk_traced(&*r, z0.clone(), 6, None, 100_000, &stop).unwrap();
        assert_eq!(t.walk, plain, "{name}");
        assert!(t.t_s.windows(2).all(|w| w[1] >= w[0]), "{name}");
        // Each return ends at an event (the kneed walker's at its heel strike, after its knee
        // strike), the last one at the walk's last sample.
        let per = if name == "kneed-walker" { 2 } else { 1 };
        assert!(t.events.len() >= 6 * per, "{name}: {:?}", t.events);
        assert_eq!(t.events.last().unwrap().0, *t.t_s.last().unwrap(), "{name}");
        // One clock: near the cycle, six returns take about six periods.
        let (period_s, _) = r.period_and_radius();
        let walked_s = t.t_s.last().unwrap();
        assert!(
            (walked_s / (6.0 * period_s) - 1.0).abs() < 0.05,
            "{name}: {walked_s} s"
        );
    }
}

#[test]
fn a_walk_sampled_on_a_grid_is_the_same_walk_and_its_samples_lie_on_the_flow() {
    let stop = AtomicBool::new(false);
    let sc = orbitscope::scenario::load("compass").unwrap();
    let r = sc.system.returns(sc.kind, &sc.systems).unwrap().unwrap();
    let mut z0 = r.fixed_point();
    z0[2] += 0.02;
    let steps_ = walk_traced(&*r, z0.clone(), 5, None, 100_000, &stop).unwrap();
    let dt = 0.01;
    let grid = walk_traced(&*r, z0.clone(), 5, Some(dt), 100_000, &stop).unwrap();
    // A motion past its budget is not kept, and says so.
    let over = walk_traced(&*r, z0, 5, Some(dt), 100, &stop).unwrap_err();
    assert!(
        over.contains("passed 100 samples at return 2 of 5"),
        "{over}"
    );
    // The dense output is the steps' own interpolant: the walk is the same, bit for bit.
    assert_eq!(grid.walk, steps_.walk);
    assert!(grid.t_s.len() > 5 * 70, "{} samples", grid.t_s.len());
    assert!(grid.t_s.len() > 3 * steps_.t_s.len());
    // Between events the samples are dt apart (each return's grid starts at its start).
    let events: Vec<f64> = grid.events.iter().map(|e| e.0).collect();
    for w in grid.t_s.windows(2) {
        let gap = w[1] - w[0];
        let at_event = events.iter().any(|t| *t == w[0] || *t == w[1]);
        assert!(
            at_event || (gap - dt).abs() < 1e-9,
            "a gap of {gap} s at {}",
            w[0]
        );
    }
    // The passive walker keeps its energy between impacts (the impacts take some): each
    // sample's energy equals the one after the last impact to the integration's tolerance.
    let params = orbitscope::systems::compass::CompassConfig::default().params;
    let model = orbitscope::systems::compass::model::CompassBiped::new(params).unwrap();
    let energy = |x: &[f64]| model.energy_j(&nalgebra::Vector4::from_column_slice(x));
    let mut reference = energy(&grid.x[0]);
    let mut worst: f64 = 0.0;
    for (k, (t, x)) in grid.t_s.iter().zip(&grid.x).enumerate() {
        if k > 0 && grid.t_s[k - 1] == *t {
            reference = energy(x); // just after an impact
            continue;
        }
        if events.contains(t) {
            continue; // just before one
        }
        worst = worst.max((energy(x) - reference).abs());
    }
    assert!(worst < 1e-8, "energy drifts by {worst:e} J between impacts");
}
