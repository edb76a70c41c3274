//! Continuation in the slope: the period-doubling point is a property of the gait, not of the
//! step or the tolerance; the period-2 gait born there is a genuine two-impact cycle.

use nalgebra::Matrix3;
use orbitscope::analysis::compass_gait::{
    GaitOptions, eigenvalues_sorted, reduce_to_section, section_coords, section_point,
    walk_step_variational,
};
use orbitscope::analysis::continuation::{
    BifurcationKind, ContinuationOptions, continue_branch, period_one, switch_at_period_doubling,
};
use orbitscope::models::compass::{CompassBiped, CompassParams};

fn grid(a_deg: f64, b_deg: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| (a_deg + (b_deg - a_deg) * k as f64 / (n - 1) as f64).to_radians())
        .collect()
}

fn pd_slope(n: usize, newton_tol: f64) -> (f64, orbitscope::analysis::continuation::Bifurcation) {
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
    (pd[0].slope_rad, pd[0].clone())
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
    let params = p.with_slope_rad(o2.slope_rad);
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
    use orbitscope::analysis::sweep::{SweepOptions, sweep};
    let opts = SweepOptions {
        slopes_rad: vec![],
        transient_steps: 1,
        kept_steps: 1,
        max_period: 1,
    };
    assert!(sweep(&CompassParams::default(), &opts, &|| {}).is_err());
}
