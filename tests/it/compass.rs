//! Laws and lecture numbers of the passive compass biped.

use nalgebra::Vector2;
use orbitscope::dynamics::{HybridSim, HybridSystem, SimError, SimOptions, StepOutcome};
use orbitscope::systems::compass::gait::{
    GaitError, GaitOptions, find_gait, find_gait_cold, section_coords, section_point, walk,
    walk_step_variational,
};
use orbitscope::systems::compass::model::{
    CompassBiped, CompassParams, CompassState, FALL, HEEL_STRIKE, LECTURE_SLOPE_RAD, ParamError,
};
use orbitscope::systems::compass::report::{
    analyze_compass, measure_contraction, return_map_jacobian_fd,
};

fn lecture_gait() -> orbitscope::systems::compass::gait::Gait {
    find_gait_cold(&CompassParams::default(), &GaitOptions::default()).expect("gait exists")
}

#[test]
fn kinetic_energy_of_point_masses_matches_mass_matrix() {
    let m = CompassBiped::new(CompassParams::default()).unwrap();
    let p = m.params();
    for x in [
        CompassState::new(0.2, -1.1, -0.3, 0.4),
        CompassState::new(-0.5, 2.0, 0.7, -3.0),
    ] {
        let v = m.mass_velocities(&x);
        let ke = 0.5
            * (p.leg_mass_kg * (v[0].norm_squared() + v[2].norm_squared())
                + p.hip_mass_kg * v[1].norm_squared());
        let dq = Vector2::new(x[1], x[3]);
        let ke_m = 0.5 * dq.dot(&(m.mass_matrix(x[0], x[2]) * dq));
        assert!((ke - ke_m).abs() < 1e-13 * ke, "{ke} vs {ke_m}");
    }
}

#[test]
fn energy_is_conserved_on_every_arc() {
    // Relative drift ≤ 1e-10 at the default tolerance, checked at every step end and at the
    // middle of every step (dense output), over 5 gait steps from a perturbed start.
    let m = CompassBiped::new(CompassParams::default()).unwrap();
    let g = lecture_gait();
    let x0 = g.fixed_point + CompassState::new(0.0, 0.02, 0.0, -0.03);
    let mut sim = HybridSim::new(&m, 0.0, x0, SimOptions::default()).unwrap();
    let mut e_arc = m.energy_j(&x0);
    let mut arcs = 0;
    let mut worst: f64 = 0.0;
    while arcs < 5 {
        match sim.step(100.0).unwrap() {
            StepOutcome::InternalStep => {
                let tm = 0.5 * (sim.t_old() + sim.t());
                let xm = sim.dense(tm);
                for x in [*sim.state(), xm] {
                    worst = worst.max((m.energy_j(&x) - e_arc).abs() / e_arc.abs());
                }
            }
            StepOutcome::Event(ev) => {
                worst = worst.max((m.energy_j(&ev.pre) - e_arc).abs() / e_arc.abs());
                // The impact dissipates kinetic energy (positions do not change).
                assert!(m.kinetic_energy_j(&ev.post) < m.kinetic_energy_j(&ev.pre));
                e_arc = m.energy_j(&ev.post);
                arcs += 1;
            }
            StepOutcome::EndTime => panic!("no impacts"),
        }
    }
    assert!(worst <= 1e-10, "relative energy drift {worst:e}");
}

#[test]
fn angular_momenta_are_conserved_across_impacts() {
    let m = CompassBiped::new(CompassParams::default()).unwrap();
    let g = lecture_gait();
    let x0 = g.fixed_point + CompassState::new(0.0, 0.05, 0.0, 0.1);
    let mut sim = HybridSim::new(&m, 0.0, x0, SimOptions::default()).unwrap();
    for _ in 0..4 {
        let ev = sim.advance(100.0).unwrap().unwrap();
        assert_eq!(ev.guard, HEEL_STRIKE);
        let origin = Vector2::zeros();
        let foot = m.points(&ev.pre, origin).swing_foot;
        // Whole walker about the impacting foot (the new stance foot).
        let h_pre = m.angular_momentum_about(&ev.pre, origin, foot);
        let h_post = m.angular_momentum_about(&ev.post, foot, foot);
        assert!(
            (h_pre - h_post).abs() <= 1e-12 * h_pre.abs(),
            "{h_pre} vs {h_post}"
        );
        // Trailing leg (old stance, new swing) about the hip.
        let l_pre = m.leg_momentum_about_hip(&ev.pre, true);
        let l_post = m.leg_momentum_about_hip(&ev.post, false);
        assert!(
            (l_pre - l_post).abs() <= 1e-12 * l_pre.abs().max(1e-3),
            "{l_pre} vs {l_post}"
        );
        // Both feet on the slope; the legs swap roles.
        assert!(m.swing_foot_height_m(&ev.pre).abs() < 1e-12);
        assert_eq!(ev.post[0], ev.pre[2]);
        assert_eq!(ev.post[2], ev.pre[0]);
    }
}

#[test]
fn jacobians_match_finite_differences() {
    let m = CompassBiped::new(CompassParams::default()).unwrap();
    let x = CompassState::new(-0.3, -1.4, 0.2, -1.7);
    let jf = m.field_jacobian(0.0, &x);
    let jr = m.reset_jacobian(HEEL_STRIKE, &x);
    let h = 1e-6;
    for j in 0..4 {
        let mut e = CompassState::zeros();
        e[j] = h;
        let cf = (m.field(0.0, &(x + e)) - m.field(0.0, &(x - e))) / (2.0 * h);
        let cr = (m.reset(0, &(x + e)) - m.reset(0, &(x - e))) / (2.0 * h);
        for i in 0..4 {
            assert!((jf[(i, j)] - cf[i]).abs() < 1e-7 * (1.0 + cf[i].abs()));
            assert!((jr[(i, j)] - cr[i]).abs() < 1e-7 * (1.0 + cr[i].abs()));
        }
    }
}

#[test]
fn lecture_gait_matches_printed_period_and_field() {
    let g = lecture_gait();
    assert_eq!(g.params.slope_rad, LECTURE_SLOPE_RAD);
    // Te ≈ 0.7324 s to the printed 4 decimals.
    assert_eq!(
        (g.period_s * 1e4).round() / 1e4,
        0.7324,
        "Te = {}",
        g.period_s
    );
    let m = CompassBiped::new(g.params).unwrap();
    let f = m.field(0.0, &g.fixed_point);
    let round = |x: f64, d: i32| (x * 10f64.powi(d)).round() / 10f64.powi(d);
    assert_eq!(round(f[0], 2), -1.08);
    assert_eq!(round(f[1], 1), 3.8);
    // Printed −0.39: ours is −0.398, which the lecture truncated (it rounds to −0.40).
    assert_eq!((f[2] * 100.0).trunc() / 100.0, -0.39);
    assert_eq!(round(f[3], 2), 11.47);
    // |m+| entries ≈ 0.26 (the printed sign of the third entry is a slip, see the report).
    let n = m.lecture_guard_normal(&g.fixed_point);
    assert_eq!(round(n[0], 2), -0.26);
    assert_eq!(round(n[2].abs(), 2), 0.26);
    assert!((n[0] - n[2]).abs() < 1e-12);
}

#[test]
fn at_exactly_2_87_degrees_the_period_rounds_differently() {
    let p = CompassParams::default().with_slope_rad(2.87f64.to_radians());
    let g = find_gait_cold(&p, &GaitOptions::default()).unwrap();
    assert_eq!(
        (g.period_s * 1e4).round() / 1e4,
        0.7325,
        "Te = {}",
        g.period_s
    );
}

#[test]
fn multipliers_agree_three_ways() {
    let g = lecture_gait();
    let m = CompassBiped::new(g.params).unwrap();
    let z = section_coords(&g.fixed_point);
    let fd_opts = GaitOptions {
        sim: SimOptions::with_tol(1e-13),
        ..GaitOptions::default()
    };
    // 1 vs 2: exact Jacobian vs central differences.
    let j_fd = return_map_jacobian_fd(&m, &z, 1e-4, &fd_opts).unwrap();
    let diff = (g.jacobian - j_fd).abs().max();
    assert!(diff < 1e-8, "max |J - J_fd| = {diff:e}");
    let mult_fd = orbitscope::systems::compass::gait::eigenvalues_sorted(&j_fd);
    for (a, b) in g.multipliers.iter().zip(&mult_fd) {
        assert!((a - b).norm() < 1e-7, "{a} vs {b}");
    }
    // 3: per-step contraction of perturbed walkers, 40 steps.
    let c = measure_contraction(&m, &z, 40, 1e-4, &fd_opts);
    assert_eq!(c.steps, 40);
    let rho = g.spectral_radius();
    let measured = c.per_step.expect("measurable");
    assert!(
        (measured - rho).abs() < 1e-7,
        "simulated {measured} vs |λ|max {rho}"
    );
    // The walker really returns to the gait.
    let d = &c.distance_to_gait;
    assert!(
        d[40] < 1e-8 * d[0] * 1e4,
        "distance after 40 steps {}",
        d[40]
    );
    assert!(rho < 1.0);
}

#[test]
fn monodromy_has_the_trivial_multiplier_and_the_return_map_ones() {
    let g = lecture_gait();
    let m = CompassBiped::new(g.params).unwrap();
    let vs = walk_step_variational(&m, &g.fixed_point, &GaitOptions::default()).unwrap();
    // The field at x*(0+) is an eigenvector with eigenvalue 1 of the monodromy S Φ.
    let f0 = m.field(0.0, &g.fixed_point);
    let mf = vs.monodromy * f0;
    assert!((mf - f0).norm() < 1e-8 * f0.norm(), "{mf} vs {f0}");
    // Its other eigenvalues are the return-map multipliers.
    let ev = vs.monodromy.complex_eigenvalues();
    for mu in &g.multipliers {
        let best = ev
            .iter()
            .map(|e| (e - mu).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            best < 1e-8,
            "multiplier {mu} not in the monodromy spectrum {ev:?}"
        );
    }
}

#[test]
fn heel_strike_ignores_the_mid_stance_scuffing_crossing() {
    // Along the gait the strike branch q1 + q2 + 2ψ crosses zero upwards before the legs pass:
    // that crossing must not end the step.
    let g = lecture_gait();
    let m = CompassBiped::new(g.params).unwrap();
    let mut sim = HybridSim::new(&m, 0.0, g.fixed_point, SimOptions::default()).unwrap();
    let mut scuff_seen = false;
    let mut prev = m.strike_function(&g.fixed_point);
    loop {
        match sim.step(10.0).unwrap() {
            StepOutcome::InternalStep => {
                let x = *sim.state();
                let s = m.strike_function(&x);
                if prev < 0.0 && s >= 0.0 && x[2] < x[0] {
                    scuff_seen = true;
                }
                prev = s;
            }
            StepOutcome::Event(ev) => {
                assert!(scuff_seen, "the gait should scuff before the legs pass");
                assert!(
                    ev.pre[2] > ev.pre[0],
                    "heel strike with the swing foot ahead"
                );
                assert!((ev.t_s - g.period_s).abs() < 1e-12);
                break;
            }
            StepOutcome::EndTime => panic!("no heel strike"),
        }
    }
}

#[test]
fn a_strong_push_makes_the_walker_fall_with_a_typed_error() {
    let g = lecture_gait();
    let m = CompassBiped::new(g.params).unwrap();
    let w = walk(
        &m,
        &(g.fixed_point + CompassState::new(0.0, -0.6, 0.0, 0.0)),
        50,
        &GaitOptions::default(),
    );
    match w.failure {
        Some(GaitError::Sim {
            step,
            source: SimError::Terminal { guard, .. },
        }) => {
            assert_eq!(step, w.steps.len());
            assert_eq!(guard, m.guards()[FALL].name);
        }
        other => panic!("expected a fall, got {other:?}"),
    }
}

#[test]
fn invalid_parameters_are_rejected() {
    let base = CompassParams::default();
    let cases = [
        CompassParams {
            leg_mass_kg: -5.0,
            ..base
        },
        CompassParams {
            hip_mass_kg: -1.0,
            ..base
        },
        CompassParams { a_m: 0.0, ..base },
        CompassParams {
            b_m: f64::NAN,
            ..base
        },
        CompassParams {
            gravity_m_s2: f64::INFINITY,
            ..base
        },
        CompassParams {
            slope_rad: 1.0,
            ..base
        },
    ];
    for p in cases {
        let e = CompassBiped::new(p).unwrap_err();
        assert!(
            matches!(
                e,
                ParamError::OutOfRange { .. } | ParamError::NotFinite { .. }
            ),
            "{e}"
        );
        assert!(matches!(
            find_gait_cold(&p, &GaitOptions::default()),
            Err(GaitError::Params(_))
        ));
    }
}

#[test]
fn uphill_has_no_gait_and_says_so() {
    let p = CompassParams::default().with_slope_rad(-0.01);
    match find_gait_cold(&p, &GaitOptions::default()) {
        Err(GaitError::NoGait { reason, .. }) => assert!(!reason.is_empty()),
        other => panic!("expected NoGait, got {other:?}"),
    }
}

#[test]
fn newton_converges_from_the_cold_guess_across_the_stable_range() {
    let opts = GaitOptions::default();
    // Down to small slopes the cold start stays on the long-step gait family (stable there;
    // the short-step gait that Newton would find from the guess at 0.2° is unstable).
    for deg in [0.2, 1.0, 2.0, 3.0, 4.0] {
        let p = CompassParams::default().with_slope_rad(f64::to_radians(deg));
        let g = find_gait_cold(&p, &opts).unwrap();
        // It is a fixed point of the independently simulated return map.
        let m = CompassBiped::new(p).unwrap();
        let z = section_coords(&g.fixed_point);
        let w = walk(&m, &section_point(&m, &z), 1, &opts);
        let z1 = section_coords(&w.steps[0].post);
        assert!(
            (z1 - z).norm() < 1e-10,
            "{deg} deg: |P(z) - z| = {}",
            (z1 - z).norm()
        );
        assert!(g.spectral_radius() < 1.0, "{deg} deg should be stable");
    }
    // A warm guess converges in few iterations.
    let p = CompassParams::default().with_slope_rad(0.051);
    let g0 = lecture_gait();
    let g = find_gait(&p, &section_coords(&g0.fixed_point), &opts).unwrap();
    assert!(g.iterations <= 4);
}

#[test]
fn report_lists_every_lecture_number() {
    let r = analyze_compass(&CompassParams::default()).unwrap();
    let names: Vec<&str> = r
        .lecture_comparison
        .iter()
        .map(|i| i.quantity.as_str())
        .collect();
    for q in ["slope ψ", "Te", "m+", "cos(m+, f*(0))"] {
        assert!(names.contains(&q), "{q} missing");
    }
    assert_eq!(names.iter().filter(|n| n.starts_with("f*(0)")).count(), 4);
    // Cosine by its definition.
    let f = r.field_at_start;
    let n = r.guard_normal;
    let dot: f64 = (0..4).map(|i| f[i] * n[i]).sum();
    let nf: f64 = f.iter().map(|v| v * v).sum::<f64>().sqrt();
    let nn: f64 = n.iter().map(|v| v * v).sum::<f64>().sqrt();
    assert!((r.cos_normal_field - dot / (nf * nn)).abs() < 1e-15);
}

#[test]
fn equation_terms_and_the_actuated_field_match_the_passive_field() {
    use nalgebra::{SVector, Vector2, Vector4};
    use orbitscope::dynamics::{ControlledField, HybridSystem};
    use orbitscope::systems::compass::model::{CompassBiped, CompassParams, HIP_TORQUE_INPUT};
    let m = CompassBiped::new(CompassParams::default()).unwrap();
    for x in [
        Vector4::new(0.1, -0.7, -0.2, 1.3),
        Vector4::new(-0.3, -1.5, 0.25, -2.0),
    ] {
        let f = m.field(0.0, &x);
        // M⁻¹(−C q̇ − G) from the separate terms equals the field's accelerations.
        let (cd, g) = m.coriolis_and_gravity(Vector2::new(x[0], x[2]), Vector2::new(x[1], x[3]));
        let mm = m.mass_matrix(x[0], x[2]);
        let acc = mm.try_inverse().unwrap() * (-cd - g);
        assert!((acc[0] - f[1]).abs() < 1e-12 && (acc[1] - f[3]).abs() < 1e-12);
        // The actuated field: u = 0 is the passive field; u enters as M⁻¹ B u.
        let u0 = SVector::<f64, 1>::new(0.0);
        assert!((m.field_u(0.0, &x, &u0) - f).abs().max() < 1e-14);
        let u = SVector::<f64, 1>::new(2.5);
        let fu = m.field_u(0.0, &x, &u);
        let du = mm.try_inverse().unwrap() * Vector2::from(HIP_TORQUE_INPUT) * 2.5;
        assert!((fu[1] - f[1] - du[0]).abs() < 1e-12 && (fu[3] - f[3] - du[1]).abs() < 1e-12);
        // Exact Jacobians against central differences.
        let (fx, fuj) = m.field_u_jacobians(0.0, &x, &u);
        let h = 1e-6;
        for j in 0..4 {
            let (mut a, mut b) = (x, x);
            a[j] += h;
            b[j] -= h;
            let col = (m.field_u(0.0, &a, &u) - m.field_u(0.0, &b, &u)) / (2.0 * h);
            assert!((col - fx.column(j)).abs().max() < 1e-7);
        }
        let col = (m.field_u(0.0, &x, &SVector::<f64, 1>::new(2.5 + h))
            - m.field_u(0.0, &x, &SVector::<f64, 1>::new(2.5 - h)))
            / (2.0 * h);
        assert!((col - fuj.column(0)).abs().max() < 1e-7);
    }
}

/// What `WALK_TOL` costs in accuracy: 20 steps from a perturbed start at WALK_TOL against the
/// same steps at 1e-13 (the gap is printed; the bound is what `WALK_TOL`'s comment says).
#[test]
fn walks_at_walk_tol_agree_with_tight_ones() {
    use orbitscope::systems::compass::gait::{GaitOptions, WALK_TOL, walk_step};
    let g = lecture_gait();
    let m = CompassBiped::new(g.params).unwrap();
    let opts = |tol: f64| GaitOptions {
        sim: SimOptions::with_tol(tol),
        ..GaitOptions::default()
    };
    let (loose, tight) = (opts(WALK_TOL), opts(1e-13));
    let start = g.fixed_point
        + orbitscope::systems::compass::model::CompassState::new(0.0, 0.02, 0.0, -0.05);
    let (mut a, mut b) = (start, start);
    let mut gap: f64 = 0.0;
    for k in 0..20 {
        a = walk_step(&m, &a, &loose, k).unwrap().post;
        b = walk_step(&m, &b, &tight, k).unwrap().post;
        gap = gap.max((a - b).amax());
    }
    println!("20 steps at WALK_TOL vs 1e-13: max state gap {gap:.2e}");
    assert!(gap < 1e-9, "gap {gap:e}");
}
