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
