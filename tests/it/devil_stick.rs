//! The devil stick: the planned propeller cycle (conditions, friction cone, forces), the hybrid
//! transverse linearization (structure, second routes), the Riccati solution and the nonlinear
//! closed loop against the open loop.

use std::f64::consts::TAU;
use std::sync::OnceLock;

use orbitscope::dynamics::{ControlledField, Feedback, HybridSim, SimOptions};
use orbitscope::systems::devil_stick::control::{
    StickController, StickLqrWeights, StickMode, StickPerturbation, closed_loop_monodromy,
    design_for, nominal_field, scaled_norm, simulate, transverse, transverse_jacobians,
    transverse_jacobians_hyper_dual,
};
use orbitscope::systems::devil_stick::model::{StickParams, StickState};
use orbitscope::systems::devil_stick::propeller::{
    PropellerSpec, abg, cone_margin_rad, plan_propeller,
};

fn controller() -> &'static StickController {
    static C: OnceLock<StickController> = OnceLock::new();
    C.get_or_init(|| {
        let plan = plan_propeller(&StickParams::default(), &PropellerSpec::default()).unwrap();
        design_for(plan, StickLqrWeights::default()).unwrap()
    })
}

#[test]
fn planned_cycle_meets_the_conditions_and_the_friction_cone() {
    let c = controller();
    let plan = &c.plan;
    assert!(plan.residuals.max_abs() <= 1e-10, "{:?}", plan.residuals);
    assert!((plan.period_s - 0.5).abs() < 1e-10);
    // The search improved the margin and every sample is inside the cone, pushing.
    assert!(plan.search.final_margin_rad > plan.search.start_margin_rad);
    assert!(plan.margin.min_margin_rad > 0.1, "{:?}", plan.margin);
    let mu = plan.model.params.friction_coeff;
    let samples = plan.samples(721);
    assert_eq!(samples.len(), 721);
    let j = plan.model.params.inertia_kg_m2();
    for s in &samples {
        let [ft, fnn] = s.force_n;
        assert!(fnn > 0.2 * 0.2 * 9.81, "Fn = {fnn} at φ = {}", s.phi_rad);
        assert!(ft.abs() <= mu * fnn);
        assert!(cone_margin_rad(mu, ft, fnn) >= plan.margin.min_margin_rad - 1e-3);
        // The third equation holds by the reduced dynamics: φ̈ = d Fn / J.
        let want = s.contact_m * fnn / j;
        assert!(
            (s.phi_ddot - want).abs() < 1e-9 * (1.0 + want.abs()),
            "{} vs {want}",
            s.phi_ddot
        );
    }
    // The contact point passes the centre of mass during the revolution.
    assert!(samples[0].contact_m > 0.0 && samples[720].contact_m < 0.0);
}

#[test]
fn the_full_model_under_the_nominal_pfl_returns_to_the_start() {
    // Second route for the cycle conditions: the 6-D model with u = N⁻¹(0 − n0) (the PFL with
    // v = 0) from x*(0), through the contact reset.
    let c = controller();
    let plan = &c.plan;
    struct Nominal<'a>(&'a StickController);
    impl Feedback<6, 2> for Nominal<'_> {
        fn input(&self, _t: f64, x: &nalgebra::SVector<f64, 6>) -> nalgebra::SVector<f64, 2> {
            let xa: [f64; 6] = (*x).into();
            nalgebra::SVector::<f64, 2>::from(orbitscope::systems::devil_stick::control::pfl_input(
                &self.0.plan,
                &xa,
                &[0.0, 0.0],
            ))
        }
        fn input_jacobian(
            &self,
            _t: f64,
            _x: &nalgebra::SVector<f64, 6>,
        ) -> nalgebra::SMatrix<f64, 2, 6> {
            nalgebra::SMatrix::zeros()
        }
    }
    let fb = Nominal(c);
    let cl = orbitscope::dynamics::ClosedLoop {
        plant: &plan.model,
        feedback: &fb,
    };
    let x0 = c.start();
    let mut sim = HybridSim::new(&cl, 0.0, x0, SimOptions::with_tol(1e-12)).unwrap();
    let ev = sim.advance(1.0).unwrap().expect("a contact reset");
    assert!(
        (ev.t_s - plan.period_s).abs() < 1e-9,
        "reset at {} s",
        ev.t_s
    );
    let err = (ev.post - x0).abs().max();
    eprintln!(
        "nominal PFL run returns within {err:.2e} after {} s",
        ev.t_s
    );
    assert!(err < 1e-8, "returned within {err:e}");
    // Nominal forces along it agree with the planner's samples at the start.
    let f = plan.model.field_u(0.0, &x0, &fb.input(0.0, &x0));
    assert!((f - nominal_field(plan, &x0)).norm() < 1e-12);
}

#[test]
fn transverse_linearization_has_the_expected_structure() {
    let c = controller();
    let lin = &c.linearization;
    assert!(lin.phase_closure_rad < 1e-10);
    assert!(lin.max_dh_f < 1e-6, "Dh f* = {:e}", lin.max_dh_f);
    for (a, b) in lin.a.iter().zip(&lin.b).step_by(50) {
        // ẏ = ẏ, ÿ = v: double integrators in the y rows.
        for i in 1..5 {
            for j in 0..5 {
                let want = if (i == 1 && j == 3) || (i == 2 && j == 4) {
                    1.0
                } else {
                    0.0
                };
                assert!(
                    (a[(i, j)] - want).abs() < 1e-6,
                    "A[{i},{j}] = {}",
                    a[(i, j)]
                );
            }
        }
        assert!((b[(3, 0)] - 1.0).abs() < 1e-9 && b[(3, 1)].abs() < 1e-9);
        assert!((b[(4, 1)] - 1.0).abs() < 1e-9 && b[(4, 0)].abs() < 1e-9);
        assert!(b[(1, 0)].abs() + b[(2, 1)].abs() < 1e-9);
    }
    // x⊥ is continuous across the reset (the state is, and h differs only in φ's column,
    // which the projection removes): L = I.
    assert!(
        (lin.jump - nalgebra::SMatrix::<f64, 5, 5>::identity())
            .abs()
            .max()
            < 1e-8
    );
    // Open loop (v = 0): y are double integrators (multipliers 1), and the I multiplier is the
    // slope of the φ̇² return map, exp(−2 ∫ β/α dφ) (a third route).
    let plan = &c.plan;
    let n = 4000;
    let h = TAU / n as f64;
    let ratio = |phi: f64| {
        let [a, b, _] = abg(
            &plan.model.params,
            &plan.shape,
            plan.contact_offset_m(),
            phi,
        );
        b / a
    };
    let integral: f64 = (0..n)
        .map(|k| {
            let p = k as f64 * h;
            h / 6.0 * (ratio(p) + 4.0 * ratio(p + 0.5 * h) + ratio(p + h))
        })
        .sum();
    let lambda_i = (-2.0 * integral).exp();
    let open = &c.riccati.open_loop_multipliers;
    let closest = open
        .iter()
        .map(|z| (z.re - lambda_i).abs() + z.im.abs())
        .fold(f64::INFINITY, f64::min);
    assert!(closest < 1e-6, "I multiplier {lambda_i} not among {open:?}");
    assert!(open.iter().all(|z| (z.norm() - 1.0).abs() < 1e-3));
}

#[test]
fn written_out_transverse_jacobians_match_the_hyper_dual_route() {
    let c = controller();
    let plan = &c.plan;
    let mut worst = 0.0f64;
    for k in 0..40 {
        let phi = TAU * k as f64 / 39.0;
        // On the cycle and off it (every coordinate moved), with the nominal field and an
        // arbitrary direction.
        let on = plan.state_at_phi(phi);
        let off = on + StickState::new(0.01, -0.02, 0.0, 0.1, -0.05, 0.3);
        for x in [on, off] {
            for f in [
                nominal_field(plan, &x),
                StickState::new(0.3, -1.0, 2.5, 4.0, -7.0, 0.6),
            ] {
                let (dh, rate) = transverse_jacobians(plan, &x, &f);
                let (dh_hd, rate_hd) = transverse_jacobians_hyper_dual(plan, &x, &f);
                let scale = 1.0 + dh_hd.abs().max() + rate_hd.abs().max();
                worst =
                    worst.max(((dh - dh_hd).abs().max() + (rate - rate_hd).abs().max()) / scale);
            }
        }
    }
    assert!(worst < 1e-13, "relative difference {worst:e}");
}

#[test]
fn riccati_is_periodic_and_the_closed_loop_multipliers_agree_by_two_routes() {
    let c = controller();
    assert!(c.riccati.periodicity_residual < 1e-10);
    let rho = c.closed_loop_radius();
    assert!(rho < 0.5, "closed-loop ρ = {rho}");
    // The nonlinear closed loop's monodromy from the variational equations (with the
    // saltation at the reset) has the trivial 1 and the linear closed-loop multipliers.
    let (_, var) = closed_loop_monodromy(c).unwrap();
    assert!((var[0].re - 1.0).abs() < 1e-6 && var[0].im.abs() < 1e-6);
    for z in &c.riccati.closed_loop_multipliers {
        let d = var[1..]
            .iter()
            .map(|w| (w - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-3, "linear multiplier {z} vs variational {var:?}");
    }
}

#[test]
fn nonlinear_closed_loop_contracts_and_the_open_loop_drops_the_stick() {
    let c = controller();
    let rho = c.closed_loop_radius();
    for p in [
        StickPerturbation::POSITION,
        StickPerturbation::VELOCITY,
        StickPerturbation::DEFAULT,
    ] {
        let x0 = p.apply(&c.start());
        let on = simulate(c, &x0, 8, StickMode::Controlled, None);
        assert!(on.dropped.is_none(), "{:?}", on.dropped);
        assert_eq!(on.revolutions(), 8);
        let d: Vec<f64> = on.transverse_at_resets.iter().map(scaled_norm).collect();
        assert!(d[8] < 1e-3 * d[0], "{d:?}");
        let mu = c.plan.model.params.friction_coeff;
        assert!(on.max_force_n[0] <= mu * on.max_force_n[1] + 1e-12);
        let off = simulate(c, &x0, 8, StickMode::OpenLoop, None);
        assert!(
            off.dropped.is_some(),
            "open loop kept the stick: {:?}",
            off.transverse_at_resets
        );
        // Small perturbation: the measured contraction per revolution is the predicted one.
        let mut small = p;
        small.r_m *= 0.1;
        small.theta_rad *= 0.1;
        small.dr_m_s *= 0.1;
        small.dtheta_rad_s *= 0.1;
        small.dphi_rad_s *= 0.1;
        let run = simulate(c, &small.apply(&c.start()), 8, StickMode::Controlled, None);
        let k = run.contraction(0).unwrap();
        eprintln!("measured contraction {k:.4} vs predicted ρ = {rho:.4} ({p:?})");
        assert!(
            (k / rho - 1.0).abs() < 0.3,
            "measured {k} vs predicted {rho}"
        );
    }
}

#[test]
fn the_one_revolution_map_matches_the_linear_prediction() {
    // x⊥ after one revolution from a small perturbation ≈ M_cl x⊥(0).
    let c = controller();
    let mut p = StickPerturbation::ZERO;
    p.r_m = 1e-4;
    p.dphi_rad_s = 5e-3;
    p.dtheta_rad_s = -2e-3;
    let x0 = p.apply(&c.start());
    let run = simulate(c, &x0, 1, StickMode::Controlled, None);
    let x0p = nalgebra::SVector::<f64, 5>::from(run.transverse_at_resets[0]);
    let x1p = nalgebra::SVector::<f64, 5>::from(run.transverse_at_resets[1]);
    let pred = c.riccati.closed_loop_monodromy * x0p;
    let err = (x1p - pred).norm() / pred.norm();
    eprintln!("one revolution: nonlinear vs linear relative error {err:.2e}");
    assert!(
        err < 0.05,
        "nonlinear {x1p:?} vs linear {pred:?} (rel {err:e})"
    );
    // And x⊥ of the cycle itself is zero.
    let xa: [f64; 6] = c.start().into();
    assert!(transverse(&c.plan, &xa).iter().all(|v| v.abs() < 1e-9));
}

#[test]
fn bad_input_is_an_error_not_a_panic() {
    let p = StickParams {
        friction_coeff: -1.0,
        ..Default::default()
    };
    assert!(plan_propeller(&p, &PropellerSpec::default()).is_err());
    let spec = PropellerSpec {
        period_s: f64::NAN,
        ..Default::default()
    };
    assert!(plan_propeller(&StickParams::default(), &spec).is_err());
    // A hand stick so thick that the contact runs off the stick in one revolution.
    let thick = StickParams {
        hand_radius_m: 0.2,
        ..Default::default()
    };
    assert!(
        plan_propeller(
            &thick,
            &PropellerSpec {
                search_evaluations: 20,
                ..Default::default()
            }
        )
        .is_err()
    );
    let plan = plan_propeller(
        &StickParams::default(),
        &PropellerSpec {
            search_evaluations: 0,
            ..Default::default()
        },
    )
    .unwrap();
    let w = StickLqrWeights {
        r: [0.0, 1.0],
        ..Default::default()
    };
    assert!(design_for(plan.clone(), w).is_err());
    // Weights that make the closed loop too fast for the grid: a clear error, not NaN gains.
    let w = StickLqrWeights {
        r: [1e-5, 1e-5],
        ..Default::default()
    };
    let e = design_for(plan, w).expect_err("refused").to_string();
    assert!(e.contains("larger R"), "{e}");
}

#[test]
fn stiff_weights_are_integrated_in_substeps_and_agree_with_a_finer_grid() {
    use orbitscope::systems::devil_stick::control::design_with_samples;
    let plan = controller().plan.clone();
    // The default weights need no substeps: the grid's own RK4 steps are stable.
    assert_eq!(controller().riccati.max_substeps, 1);
    let weights = |r: f64| StickLqrWeights {
        r: [r, r],
        ..Default::default()
    };
    // (R, relative agreement of ρ between the 2001- and the 8001-sample grids)
    for (r, tol) in [(0.1, 1e-3), (0.01, 1e-2)] {
        let coarse = design_with_samples(plan.clone(), weights(r), 2001).unwrap();
        let fine = design_with_samples(plan.clone(), weights(r), 8001).unwrap();
        assert!(
            coarse.riccati.max_substeps > 1,
            "R = {r}: no substeps needed"
        );
        assert!(coarse.riccati.periodicity_residual < 1e-10);
        let (a, b) = (coarse.closed_loop_radius(), fine.closed_loop_radius());
        assert!(
            (a - b).abs() <= tol * b,
            "R = {r}: ρ {a} on 2001 samples vs {b} on 8001"
        );
        assert!(
            a < controller().closed_loop_radius(),
            "cheaper input, faster decay"
        );
    }
    // Second route at R = 0.1: the nonlinear closed loop's variational monodromy.
    let c = design_with_samples(plan.clone(), weights(0.1), 2001).unwrap();
    let (_, var) = closed_loop_monodromy(&c).unwrap();
    for z in &c.riccati.closed_loop_multipliers {
        let d = var[1..]
            .iter()
            .map(|w| (w - z).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(d < 2e-3, "linear multiplier {z} vs variational {var:?}");
    }
    // R = 1e-4: closed-loop time constants far below the grid step: an error, not a number.
    let e = design_with_samples(plan, weights(1e-4), 2001)
        .expect_err("refused")
        .to_string();
    assert!(e.contains("faster than the sample grid"), "{e}");
}

#[test]
fn saturation_goes_to_the_nearest_point_of_the_cone_with_an_exact_jacobian() {
    use orbitscope::systems::devil_stick::control::StickFeedback;
    let c = controller();
    let mu = c.plan.model.params.friction_coeff;
    let fb = StickFeedback::new(c, StickMode::Controlled);
    // Samples of a run from a large perturbation, where the feedback asks for forces outside
    // the cone.
    let big = StickPerturbation {
        r_m: 0.01,
        theta_rad: 0.04,
        dr_m_s: 0.1,
        dtheta_rad_s: 0.4,
        dphi_rad_s: 0.6,
    };
    let run = simulate(
        c,
        &big.apply(&c.start()),
        2,
        StickMode::Controlled,
        Some(0.002),
    );
    let mut checked = 0;
    for s in &run.samples {
        let (want, got) = fb.forces(s.t_s, &s.state);
        assert!(got[1] >= c.weights.min_normal_n && got[0].abs() <= mu * got[1] * (1.0 + 1e-12));
        let inside_range = (c.weights.min_normal_n..=c.weights.max_normal_n).contains(&got[1]);
        if want == got || !inside_range || got[1] == c.weights.min_normal_n {
            continue;
        }
        // Nearest point: the correction is normal to the cone's edge (±μ, 1).
        let edge = [got[0].signum() * mu, 1.0];
        let d = [want[0] - got[0], want[1] - got[1]];
        assert!(
            (d[0] * edge[0] + d[1] * edge[1]).abs() <= 1e-9 * (1.0 + want.norm()),
            "want {want:?} → {got:?}"
        );
        // The Jacobian through the PFL and the projection vs central differences.
        let j = fb.input_jacobian(s.t_s, &s.state);
        for k in 0..6 {
            let h = 1e-6 * (1.0 + s.state[k].abs());
            let mut xp = s.state;
            let mut xm = s.state;
            xp[k] += h;
            xm[k] -= h;
            let fd = (fb.input(s.t_s, &xp) - fb.input(s.t_s, &xm)) / (2.0 * h);
            let err = (fd - j.column(k)).norm();
            assert!(
                err <= 1e-5 * (1.0 + fd.norm()),
                "∂u/∂x{k}: {:?} vs {:?}",
                j.column(k),
                fd
            );
        }
        checked += 1;
        if checked == 10 {
            break;
        }
    }
    assert!(checked > 0, "no projected sample found");
}

#[test]
fn faster_gains_hold_the_stick_from_the_default_perturbation() {
    // With Ft clipped alone (the first saturation), R = 0.3–0.5 dropped the stick from the
    // default perturbation (60 % of the samples clipped); the nearest point of the cone holds
    // it for the whole range of R.
    let plan = controller().plan.clone();
    let x0 = StickPerturbation::DEFAULT.apply(&controller().start());
    for r in [0.5, 0.3, 0.1] {
        let c = design_for(
            plan.clone(),
            StickLqrWeights {
                r: [r, r],
                ..Default::default()
            },
        )
        .unwrap();
        let run = simulate(&c, &x0, 6, StickMode::Controlled, None);
        assert!(run.dropped.is_none(), "R = {r}: {:?}", run.dropped);
        let k = run.contraction(0).unwrap();
        assert!(k < 0.35, "R = {r}: {k} per revolution");
        assert!(
            run.saturated_fraction < 0.1,
            "R = {r}: {}",
            run.saturated_fraction
        );
    }
}

/// Issue 13.5: a gain whose feedback saturates the hand is reported, not only its linear ρ.
/// R on v1 = 0.02 has about the default's linear ρ (0.210 vs 0.209), yet the default kick
/// drops the stick with most of the samples clipped into the friction cone.
#[test]
fn a_saturating_gain_is_reported_and_the_default_is_not() {
    use orbitscope::systems::devil_stick::control::{SATURATION_WARN_FRACTION, SaturationCheck};
    let c = controller();
    let fine = SaturationCheck::run(c, 3);
    assert!(
        fine.dropped.is_none() && fine.saturated_fraction < SATURATION_WARN_FRACTION,
        "{fine:?}"
    );
    assert!(fine.warning().is_none());

    let w = StickLqrWeights {
        r: [0.02, 1.0],
        ..StickLqrWeights::default()
    };
    let hard = design_for(c.plan.clone(), w).unwrap();
    let (rho, rho0) = (hard.closed_loop_radius(), c.closed_loop_radius());
    assert!(
        (rho / rho0 - 1.0).abs() < 0.05,
        "the linear ρ looks as good: {rho} vs {rho0}"
    );
    let check = SaturationCheck::run(&hard, 3);
    assert!(check.dropped.is_some(), "{check:?}");
    assert!(check.saturated_fraction > 0.5, "{check:?}");
    let text = check.warning().expect("a warning");
    assert!(text.contains("saturates") && text.contains("ρ"), "{text}");
    // The check runs at tolerance 1e-8 (it is made after every design in the app); the
    // evidence runs at 1e-11 read the same fraction and the same drop.
    for (ctrl, quick) in [(c, &fine), (&hard, &check)] {
        let x0 = StickPerturbation::DEFAULT.apply(&ctrl.start());
        let run = simulate(ctrl, &x0, 3, StickMode::Controlled, None);
        assert!(
            (run.saturated_fraction - quick.saturated_fraction).abs() < 0.01,
            "{} vs {}",
            run.saturated_fraction,
            quick.saturated_fraction
        );
        assert_eq!(run.dropped.is_some(), quick.dropped.is_some());
        assert_eq!(run.revolutions(), quick.revolutions);
    }
}

/// Issue 18: a change of Q or R redesigns on the cycle's linearization (the app's sliders):
/// the same controller, to the last bit, as a design from scratch with those weights — the
/// linearization does not depend on them (and its samples, computed in parallel, do not
/// depend on the thread count).
#[test]
fn retuning_on_the_linearization_is_the_design_from_scratch() {
    use orbitscope::systems::devil_stick::control::design_on;
    let c = controller();
    let w = StickLqrWeights {
        q: [2.0, 500.0, 50.0, 20.0, 2.0],
        r: [0.5, 2.0],
        ..Default::default()
    };
    let retuned = design_on(c.plan.clone(), c.linearization.clone(), w).unwrap();
    let fresh = design_for(c.plan.clone(), w).unwrap();
    assert_eq!(retuned.riccati.k, fresh.riccati.k);
    assert_eq!(retuned.riccati.p, fresh.riccati.p);
    assert_eq!(
        retuned.riccati.closed_loop_multipliers,
        fresh.riccati.closed_loop_multipliers
    );
    assert!(retuned.closed_loop_radius() != c.closed_loop_radius());
    // What the app's sliders call: the sweeps start from the current design's P(T) — the same
    // periodic solution to the sweeps' 1e-12, in fewer periods.
    let warm = orbitscope::systems::devil_stick::control::retune(c, w).unwrap();
    let rel = |a: &[nalgebra::SMatrix<f64, 2, 5>], b: &[nalgebra::SMatrix<f64, 2, 5>]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).norm() / y.norm().max(1e-300))
            .fold(0.0, f64::max)
    };
    let d = rel(&warm.riccati.k, &fresh.riccati.k);
    assert!(d < 1e-9, "gains differ by {d:e} (relative)");
    assert!(
        warm.riccati.periods < fresh.riccati.periods,
        "{} periods warm, {} from Q",
        warm.riccati.periods,
        fresh.riccati.periods
    );
    eprintln!(
        "retune: {} periods from the previous P(T), {} from Q; gains within {d:.1e}",
        warm.riccati.periods, fresh.riccati.periods
    );
    // One thread gives the same linearization as the pool.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| {
            orbitscope::systems::devil_stick::control::linearize(
                &c.plan,
                orbitscope::systems::devil_stick::control::STICK_LQR_SAMPLES,
            )
            .unwrap()
        });
    assert_eq!(one.a, c.linearization.a);
    assert_eq!(one.b, c.linearization.b);
    assert_eq!(one.jump, c.linearization.jump);
}
