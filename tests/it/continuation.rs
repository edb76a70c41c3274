//! Continuation in the slope: the period-doubling point is a property of the gait, not of the
//! step or the tolerance; the period-2 gait born there is a genuine two-impact cycle.

use nalgebra::Matrix3;
use orbitscope::systems::compass::continuation::{
    BifurcationKind, ContinuationOptions, continue_branch, period_one, switch_at_period_doubling,
};
use orbitscope::systems::compass::gait::{
    GaitOptions, eigenvalues_sorted, reduce_to_section, section_coords, section_point,
    walk_step_variational,
};
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};

fn grid(a_deg: f64, b_deg: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| (a_deg + (b_deg - a_deg) * k as f64 / (n - 1) as f64).to_radians())
        .collect()
}

fn pd_slope(
    n: usize,
    newton_tol: f64,
) -> (f64, orbitscope::systems::compass::continuation::Bifurcation) {
    let p = CompassParams::default();
    let opts = ContinuationOptions {
        gait: GaitOptions {
            newton_tol,
            ..GaitOptions::default()
        },
        ..ContinuationOptions::default()
    };
    let slopes = grid(3.0, 4.8, n);
    let start = period_one(&p.with_slope_rad(slopes[0]), &opts.gait).unwrap();
    let br = continue_branch(&p, start, &slopes, &opts);
    assert!(br.ended.is_none(), "{:?}", br.ended);
    let pd: Vec<_> = br
        .bifurcations
        .iter()
        .filter(|b| b.kind == BifurcationKind::PeriodDoubling)
        .collect();
    assert_eq!(pd.len(), 1, "one period doubling between 3° and 4.8°");
    (pd[0].parameter, pd[0].clone())
}

#[test]
fn period_doubling_slope_is_independent_of_step_and_tolerance() {
    let (a, bif) = pd_slope(19, 1e-11);
    let (b, _) = pd_slope(37, 1e-11);
    let (c, _) = pd_slope(37, 1e-13);
    assert!(
        (a - b).abs() < 1e-6_f64.to_radians(),
        "{} vs {}",
        a.to_degrees(),
        b.to_degrees()
    );
    assert!(
        (b - c).abs() < 1e-6_f64.to_radians(),
        "{} vs {}",
        b.to_degrees(),
        c.to_degrees()
    );
    // There, a multiplier is −1.
    let m = bif
        .orbit
        .multipliers
        .iter()
        .map(|z| (z - nalgebra::Complex::new(-1.0, 0.0)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(m < 1e-6, "closest multiplier to −1 is {m:e} away");
    assert!((a.to_degrees() - 4.3909).abs() < 1e-3, "{}", a.to_degrees());
}

#[test]
fn period_two_gait_has_two_impacts_whose_composition_gives_its_multipliers() {
    let (_, bif) = pd_slope(19, 1e-11);
    let p = CompassParams::default();
    let o2 = switch_at_period_doubling(&p, &bif, &GaitOptions::default()).expect("period 2");
    assert_eq!(o2.period, 2);
    let params = p.with_slope_rad(o2.parameter);
    let model = CompassBiped::new(params).unwrap();
    let (z0, z1) = (o2.points[0], o2.points[1]);
    assert!((z0 - z1).norm() > 1e-4, "two distinct impacts");
    // Walking: z0 → z1 → z0, and the product of the two one-step Jacobians.
    let opts = GaitOptions::default();
    let s0 = walk_step_variational(&model, &section_point(&model, &z0), &opts).unwrap();
    let s1 = walk_step_variational(&model, &s0.step.post, &opts).unwrap();
    assert!((section_coords(&s0.step.post) - z1).norm() < 1e-9);
    assert!((section_coords(&s1.step.post) - z0).norm() < 1e-9);
    let j: Matrix3<f64> =
        reduce_to_section(&s1.return_map_derivative) * reduce_to_section(&s0.return_map_derivative);
    for (a, b) in eigenvalues_sorted(&j).iter().zip(&o2.multipliers) {
        assert!((a - b).norm() < 1e-8, "{a} vs {b}");
    }
    // Just past the doubling the new orbit is stable and its multiplier near +1 (λ² of −1).
    assert!(o2.spectral_radius() < 1.0);
    assert!((o2.multipliers[0].re - 1.0).abs() < 0.1);
}

#[test]
fn a_sweep_over_no_slopes_is_an_error_not_a_panic() {
    use orbitscope::systems::compass::sweep::{SweepOptions, sweep};
    let opts = SweepOptions {
        slopes_rad: vec![],
        transient_steps: 1,
        kept_steps: 1,
        max_period: 1,
    };
    assert!(sweep(&CompassParams::default(), &opts, &|| {}).is_err());
}

/// The cascade from a sweep: the period-doubling slopes of each period and every bifurcation's
/// kind.
fn cascade(a_deg: f64, b_deg: f64, count: usize) -> (Vec<(usize, f64)>, Vec<String>) {
    use orbitscope::systems::compass::sweep::{SweepOptions, sweep};
    let opts = SweepOptions {
        slopes_rad: grid(a_deg, b_deg, count),
        transient_steps: 0,
        kept_steps: 1,
        max_period: 8,
    };
    let r = sweep(&CompassParams::default(), &opts, &|| {}).unwrap();
    // No branch point is a shorter orbit traversed again: its copies would coincide.
    for b in &r.branches {
        for p in &b.points {
            let n = b.period;
            for d in (1..n).filter(|d| n.is_multiple_of(*d)) {
                let gap = (0..n)
                    .map(|k| (p.inter_leg_rad[k] - p.inter_leg_rad[(k + d) % n]).abs())
                    .fold(0.0, f64::max);
                assert!(
                    gap > 1e-6,
                    "period-{n} point at {}° repeats after {d} impacts (inter-leg angles {:?}, grid {a_deg}:{b_deg}:{count})",
                    p.slope_deg,
                    p.inter_leg_rad
                );
            }
        }
    }
    let pds = r
        .bifurcations
        .iter()
        .filter(|b| b.kind == "period doubling")
        .map(|b| (b.period, b.slope_deg))
        .collect();
    let kinds = r.bifurcations.iter().map(|b| b.kind.clone()).collect();
    (pds, kinds)
}

#[test]
fn the_cascade_does_not_depend_on_the_grid_and_has_no_spurious_folds() {
    // The app's grid (which used to accept the period-2 orbit traversed twice as "period 4"),
    // a fine grid around the cascade and a coarse one.
    let grids = [(0.5, 6.0, 111), (4.3, 5.1, 161), (1.0, 5.6, 47)];
    let results: Vec<_> = grids.iter().map(|&(a, b, n)| cascade(a, b, n)).collect();
    for ((pds, kinds), g) in results.iter().zip(&grids) {
        assert!(
            !kinds.iter().any(|k| k.starts_with("fold")),
            "grid {g:?}: a fold on the cascade: {kinds:?}"
        );
        let periods: Vec<usize> = pds.iter().map(|p| p.0).collect();
        assert_eq!(periods, [1, 2, 4, 8], "grid {g:?}: {pds:?}");
    }
    for k in 0..4 {
        let s: Vec<f64> = results.iter().map(|r| r.0[k].1).collect();
        let spread = s.iter().copied().fold(f64::NEG_INFINITY, f64::max)
            - s.iter().copied().fold(f64::INFINITY, f64::min);
        assert!(
            spread < 1e-6,
            "period doubling {k}: {s:?}° (spread {spread:e}°)"
        );
    }
    // The period-doubling slopes shrink towards Feigenbaum's ratio.
    let s: Vec<f64> = results[0].0.iter().map(|p| p.1).collect();
    let ratio = (s[2] - s[1]) / (s[3] - s[2]);
    assert!((4.0..5.5).contains(&ratio), "interval ratio {ratio}");
}

/// Issue 33: every reported event — period doublings, folds and the complex/real changes of
/// multiplier pairs — is the same from the 111- and 221-slope grids to 1e-6°; the complex/real
/// changes alternate in direction on each branch, and none is of a pair far below the dominant
/// multiplier (the 15 "complex pair becomes real" of the period-8 branch were rounding noise of
/// multipliers ~1e-7 next to −84…−1687).
#[test]
fn every_event_is_the_same_from_two_grids_and_pair_changes_alternate() {
    use orbitscope::methods::continuation::SIGNIFICANT_PAIR_RATIO;
    use orbitscope::systems::compass::sweep::{SweepOptions, sweep};
    let run = |n: usize| {
        let opts = SweepOptions {
            slopes_rad: grid(0.5, 6.0, n),
            transient_steps: 0,
            kept_steps: 1,
            max_period: 8,
        };
        sweep(&CompassParams::default(), &opts, &|| {}).unwrap()
    };
    let (a, b) = (run(111), run(221));
    let events =
        |r: &orbitscope::systems::compass::sweep::SweepReport| -> Vec<(String, usize, f64)> {
            r.bifurcations
                .iter()
                .map(|e| (e.kind.clone(), e.period, e.slope_deg))
                .collect()
        };
    let (ea, eb) = (events(&a), events(&b));
    assert_eq!(ea.len(), eb.len(), "{ea:?}\n{eb:?}");
    for (x, y) in ea.iter().zip(&eb) {
        assert!(
            x.0 == y.0 && x.1 == y.1 && (x.2 - y.2).abs() < 1e-6,
            "{x:?} vs {y:?}"
        );
    }
    for period in [1, 2, 4, 8] {
        let pair: Vec<&String> = ea
            .iter()
            .filter(|e| e.1 == period && e.0.contains("pair"))
            .map(|e| &e.0)
            .collect();
        assert!(
            pair.windows(2).all(|w| w[0] != w[1]),
            "period {period}: {pair:?}"
        );
    }
    for e in a.bifurcations.iter().filter(|e| e.kind.contains("pair")) {
        let m: Vec<f64> = e.multipliers.iter().map(|c| c[0].hypot(c[1])).collect();
        let rho = m.iter().copied().fold(0.0, f64::max);
        // The pair that meets: the two closest multipliers.
        let mut best = (f64::INFINITY, 0.0);
        for i in 0..m.len() {
            for j in i + 1..m.len() {
                let d = (e.multipliers[i][0] - e.multipliers[j][0])
                    .hypot(e.multipliers[i][1] - e.multipliers[j][1]);
                if d < best.0 {
                    best = (d, m[i].max(m[j]));
                }
            }
        }
        assert!(best.1 >= SIGNIFICANT_PAIR_RATIO * rho, "{e:?}");
    }
    assert!(
        !ea.iter()
            .any(|e| e.1 == 8 && e.0.contains("pair") && e.2 > 5.3),
        "{ea:?}"
    );
}

/// Issue 33: the sweep marks where the period-1 branch stops being physical, and the slope
/// agrees with the trailing foot's liftoff velocity computed here from x*(0+) by hand
/// (l [−sin(q1+ψ) q̇1 + sin(q2+ψ) q̇2] = 0, by bisection).
#[test]
fn the_sweep_marks_the_liftoff_boundary() {
    use orbitscope::systems::compass::gait::GaitOptions;
    use orbitscope::systems::compass::sweep::{SweepOptions, sweep};
    let opts = SweepOptions {
        slopes_rad: grid(10.0, 14.0, 9),
        transient_steps: 0,
        kept_steps: 1,
        max_period: 1,
    };
    let r = sweep(&CompassParams::default(), &opts, &|| {}).unwrap();
    let limit = r
        .physical_limits
        .iter()
        .find(|l| l.period == 1)
        .expect("a physical limit on the period-1 branch");
    assert!(limit.physical_below, "{limit:?}");
    assert!(limit.reason.contains("cannot lift off"), "{limit:?}");
    let liftoff = |slope_rad: f64| {
        let p = CompassParams::default().with_slope_rad(slope_rad);
        let g = orbitscope::systems::compass::gait::find_gait_cold(&p, &GaitOptions::default())
            .unwrap();
        let x = g.fixed_point;
        (p.a_m + p.b_m) * (-(x[0] + slope_rad).sin() * x[1] + (x[2] + slope_rad).sin() * x[3])
    };
    let (mut lo, mut hi) = (10f64.to_radians(), 14f64.to_radians());
    while hi - lo > 1e-11 {
        let mid = 0.5 * (lo + hi);
        if liftoff(mid) > 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    assert!(
        (limit.slope_rad - lo).abs() < 2e-9,
        "sweep {} rad, by hand {lo} rad",
        limit.slope_rad
    );
    for p in &r.branches[0].points {
        assert_eq!(
            p.physical,
            p.slope_deg < lo.to_degrees(),
            "{}°",
            p.slope_deg
        );
    }
}

#[test]
fn a_repeated_orbit_is_not_primitive() {
    let p = CompassParams::default().with_slope_rad(3f64.to_radians());
    let o1 = period_one(&p, &GaitOptions::default()).unwrap();
    assert!(o1.is_primitive());
    // Newton on the two-fold map from the period-1 point converges to it traversed twice.
    let o2 = orbitscope::systems::compass::continuation::find_periodic(
        &p,
        &o1.points[0],
        2,
        &GaitOptions::default(),
    )
    .unwrap();
    assert_eq!(o2.primitive_period(1e-7), 1);
    assert!(!o2.is_primitive());
}
