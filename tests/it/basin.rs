//! Basin classification: known starting points, determinism across thread counts.

use orbitscope::systems::compass::basin::{BasinOptions, Fate, basin, classify};
use orbitscope::systems::compass::gait::{
    GaitOptions, SectionPoint, find_gait_cold, section_coords,
};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};

#[test]
fn known_points_converge_or_fall() {
    let params = CompassParams::default();
    let model = CompassBiped::new(params).unwrap();
    let g = find_gait_cold(&params, &GaitOptions::default()).unwrap();
    let z = section_coords(&g.fixed_point);
    let opts = BasinOptions::default();
    assert_eq!(classify(&model, &z, &z, &opts), Fate::Converged(0));
    // A small offset contracts like ρ^k = 0.58^k: from 1e-3 to 1e-6 in about 13 steps.
    match classify(&model, &z, &(z + SectionPoint::new(0.0, 1e-3, 0.0)), &opts) {
        Fate::Converged(k) => assert!((8..=25).contains(&k), "{k} steps"),
        other => panic!("{other:?}"),
    }
    // Far too slow a start: the walker falls back within two steps.
    assert!(matches!(
        classify(&model, &z, &(z + SectionPoint::new(0.0, 0.6, 0.0)), &opts),
        Fate::Fell(1 | 2)
    ));
}

#[test]
fn basin_is_deterministic_across_thread_counts() {
    let params = CompassParams::default();
    let opts = BasinOptions {
        grid: 24,
        max_steps: 30,
        ..BasinOptions::default()
    };
    let a = basin(&params, &opts).unwrap();
    let b = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| basin(&params, &opts).unwrap());
    assert_eq!(a, b);
    let [conv, _, fell, _] = a.counts();
    assert!(conv > 0 && fell > 0, "{:?}", a.counts());
    // The centre row/column through the gait converges.
    let mid = opts.grid / 2;
    assert!(matches!(a.fates[mid][mid], Fate::Converged(_)));
}

/// The exact early exit (issue 18): on the default 256² grid, 50 steps, the fates with it are
/// the fates of walking every start to its end — every count of steps included.
#[test]
fn the_early_exit_gives_the_fates_of_walking_every_start_to_its_end() {
    let params = CompassParams::default();
    let with = basin(&params, &BasinOptions::default()).unwrap();
    let without = basin(
        &params,
        &BasinOptions {
            early_exit: false,
            ..BasinOptions::default()
        },
    )
    .unwrap();
    assert_eq!(with.fates.len(), 256);
    let [conv, _, fell, _] = with.counts();
    assert!(conv > 10_000 && fell > 10_000, "{:?}", with.counts());
    for (row, (a, b)) in with.fates.iter().zip(&without.fates).enumerate() {
        assert_eq!(a, b, "row {row}");
    }
}

/// Where the gait's linearization decides a start's remaining way in, the walk converges at
/// exactly that step; and it decides for nine in ten of the starts that converge, steps
/// before (the rest come too close to the radius to call and are walked to the end).
#[test]
fn where_the_taylor_tail_decides_the_walk_converges_at_that_step() {
    use orbitscope::dynamics::SimOptions;
    use orbitscope::methods::poincare::{ReturnOptions, return_map};
    use orbitscope::systems::compass::basin::BasinSetup;
    use orbitscope::systems::compass::gait::{GammaPlus, WALK_TOL};
    let params = CompassParams::default();
    let opts = BasinOptions::default();
    let setup = BasinSetup::new(&params, &opts).unwrap();
    let tail = setup.tail().expect("the gait is stable: an early exit");
    assert!((tail.spectral_radius() - 0.582).abs() < 1e-3);
    let model = CompassBiped::new(params).unwrap();
    let g = find_gait_cold(&params, &GaitOptions::default()).unwrap();
    let z_star = section_coords(&g.fixed_point);
    let section = GammaPlus {
        slope_rad: params.slope_rad,
    };
    let step = ReturnOptions {
        sim: SimOptions::with_tol(WALK_TOL),
        max_time_s: 3.0,
    };
    let (mut decided, mut starts, mut saved) = (0, 0, 0);
    for i in 0..40 {
        let a = i as f64 * 0.7;
        let z0 = z_star + SectionPoint::new(0.0, 0.15 * a.cos(), 0.4 * a.sin());
        let mut walk = vec![z0];
        for _ in 0..opts.max_steps {
            let Ok(r) = return_map(&model, &section, walk.last().unwrap(), &step) else {
                break;
            };
            walk.push(r.z);
        }
        let Some(first) = walk.iter().position(|z| (z - z_star).norm() <= opts.tol) else {
            continue;
        };
        starts += 1;
        let mut any = false;
        for (k, z) in walk.iter().enumerate().take(first) {
            if let Some(j) = tail.decide(&(z - z_star), opts.tol, opts.max_steps - k) {
                assert_eq!(k + j, first, "start {i}: decided at step {k}");
                if !any {
                    saved += j;
                }
                any = true;
            }
        }
        decided += usize::from(any);
    }
    assert!(starts >= 10, "{starts} converging starts");
    assert!(
        10 * decided >= 9 * starts,
        "{decided} of {starts} converging starts decided before they converged"
    );
    eprintln!(
        "{decided} of {starts} converging starts decided, {:.1} steps early on average",
        saved as f64 / decided.max(1) as f64
    );
}
