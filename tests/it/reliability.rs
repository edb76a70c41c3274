//! Reliability: the laws of the core over random walkers, typed errors for random invalid
//! ones, coalescing of command bursts, and determinism of a session under a command sequence.

use std::sync::Arc;
use std::time::Duration;

use nalgebra::Vector2;
use orbitscope::dynamics::{HybridSim, HybridSystem, SimOptions};
use orbitscope::seam::{Command, SessionConfig};
use orbitscope::shell::worker::coalesce;
use orbitscope::shell::{Session, WorkerHandle};
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::model::{CompassBiped, CompassParams, CompassState};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Energy is conserved on every arc and the angular momentum about the new stance foot
    /// across every impact, for random walkers and starts.
    #[test]
    fn laws_hold_for_random_walkers(
        m in 0.5f64..20.0, mh in 0.0f64..30.0, a in 0.2f64..0.8, b in 0.2f64..0.8,
        psi in 0.0f64..0.1, q1 in 0.1f64..0.3, dq1 in -1.5f64..-0.6, dq2 in -1.0f64..0.5,
    ) {
        let p = CompassParams { leg_mass_kg: m, hip_mass_kg: mh, a_m: a, b_m: b, slope_rad: psi, ..Default::default() };
        let model = CompassBiped::new(p).unwrap();
        let x0 = CompassState::new(q1, dq1, -q1 - 2.0 * psi, dq2);
        let mut sim = HybridSim::new(&model, 0.0, x0, SimOptions::default()).unwrap();
        let mut e0 = model.energy_j(&x0);
        for _ in 0..3 {
            match sim.advance(5.0) {
                Ok(Some(ev)) => {
                    let e_pre = model.energy_j(&ev.pre);
                    prop_assert!((e_pre - e0).abs() <= 1e-9 * e0.abs().max(1.0), "arc energy {e0} → {e_pre}");
                    let foot = model.points(&ev.pre, Vector2::zeros()).swing_foot;
                    let h_pre = model.angular_momentum_about(&ev.pre, Vector2::zeros(), foot);
                    let h_post = model.angular_momentum_about(&ev.post, foot, foot);
                    prop_assert!((h_pre - h_post).abs() <= 1e-10 * h_pre.abs().max(1e-6));
                    e0 = model.energy_j(&ev.post);
                }
                // A random start may fall or not strike in time: a typed outcome, not a panic.
                Ok(None) | Err(_) => break,
            }
        }
    }

    /// Random (also non-finite) parameters: a typed error or a valid walker, and the field
    /// never produces NaN from finite states of a valid one.
    #[test]
    fn invalid_parameters_give_typed_errors(
        m in prop_oneof![Just(f64::NAN), Just(f64::INFINITY), -5.0f64..10.0],
        a in prop_oneof![Just(-0.0), -1.0f64..2.0],
        psi in -2.0f64..2.0,
    ) {
        let p = CompassParams { leg_mass_kg: m, a_m: a, slope_rad: psi, ..Default::default() };
        match CompassBiped::new(p) {
            Ok(model) => {
                prop_assert!(p.validate().is_ok());
                let f = model.field(0.0, &CompassState::new(0.1, -1.0, -0.2, 0.3));
                prop_assert!(f.iter().all(|v| v.is_finite()));
            }
            Err(e) => prop_assert!(!e.to_string().is_empty()),
        }
    }
}

#[test]
fn coalescing_keeps_the_last_of_a_run_and_the_order_of_the_rest() {
    let s = |d: f64| Command::SetSlope { slope_rad: d };
    let out = coalesce(vec![
        s(0.01),
        s(0.02),
        s(0.03),
        Command::Reset,
        s(0.04),
        Command::SetSpeed(2.0),
        Command::SetSpeed(3.0),
    ]);
    assert_eq!(
        out,
        vec![s(0.03), Command::Reset, s(0.04), Command::SetSpeed(3.0)]
    );
}

#[test]
fn a_burst_of_slider_commands_is_coalesced_by_the_worker() {
    let w = WorkerHandle::spawn(SessionConfig::default(), Arc::new(|| {})).unwrap();
    w.wait_for(Duration::from_secs(20), |s| s.walker().gait.is_some())
        .unwrap()
        .unwrap();
    let n = 60;
    for k in 0..n {
        let slope_rad = (2.0 + 0.01 * k as f64).to_radians();
        w.send(Command::SetSlope { slope_rad })
            .expect("the queue holds the burst");
    }
    let last = (2.0 + 0.01 * (n - 1) as f64).to_radians();
    let s = w
        .wait_for(Duration::from_secs(20), |s| {
            (s.walker().params.slope_rad - last).abs() < 1e-15
        })
        .unwrap()
        .expect("the last slope arrives");
    assert!(s.walker().gait.is_some());
    // One solve at start, and far fewer than one per command after.
    assert!(
        s.walker().gait_solves < 1 + n as u64 / 3,
        "{} solves for {n} commands",
        s.walker().gait_solves
    );
}

#[test]
fn a_session_is_deterministic_under_a_command_sequence() {
    let run = || {
        let mut s = Session::new(SessionConfig::default());
        let cmds = [
            Command::SetSlope { slope_rad: 0.06 },
            Command::SetPerturbation {
                dx: vec![0.01, 0.0, -0.01, 0.05],
            },
            Command::Reset,
            Command::Kick {
                dx: vec![0.0, 0.02, 0.0, 0.0],
            },
            Command::SetSpeed(2.0),
        ];
        for c in cmds {
            s.apply(c);
            for _ in 0..45 {
                s.advance(1.0 / 60.0);
            }
        }
        s.snapshot()
    };
    let (a, b) = (run(), run());
    assert_eq!(a.t_s.to_bits(), b.t_s.to_bits());
    assert_eq!(
        a.walker().state.map(f64::to_bits),
        b.walker().state.map(f64::to_bits)
    );
    assert_eq!(a.walker().history, b.walker().history);
    assert_eq!(a.walker().footprints, b.walker().footprints);
    assert_eq!(a.events(), b.events());
}

/// One step of a random session: a command, or some real time passing.
#[derive(Clone, Debug)]
enum Op {
    Cmd(Command),
    Advance(f64),
}

/// Finite values of a useful size, and the ones a careless caller sends.
fn value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -2.0..2.0f64,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(-1e300),
        1 => Just(0.0),
    ]
}

fn op() -> impl Strategy<Value = Op> {
    let scenario = prop_oneof![
        Just(orbitscope::systems::compass::PASSIVE),
        Just(orbitscope::systems::compass::ACTUATED),
        Just(orbitscope::systems::devil_stick::SCENARIO),
    ];
    prop_oneof![
        2 => scenario.prop_map(|s| Op::Cmd(Command::SetScenario(s))),
        3 => (0.0..0.5f64).prop_map(Op::Advance),
        1 => value().prop_map(|v| Op::Cmd(Command::SetSlope { slope_rad: 0.05 * v })),
        // Vectors of the stick's and the walker's lengths (and of the wrong length) whatever
        // the scenario shown: the descriptor check answers the wrong ones.
        1 => (prop::collection::vec(value(), 4..=5)).prop_map(|dx| Op::Cmd(Command::SetPerturbation {
            dx: dx.into_iter().map(|v| 0.01 * v).collect(),
        })),
        1 => prop::collection::vec(value(), 3..=6).prop_map(|dx| Op::Cmd(Command::Kick { dx })),
        1 => (prop::collection::vec(value(), 5), prop::collection::vec(value(), 2))
            .prop_map(|(q, r)| Op::Cmd(Command::SetGains {
                q: q.into_iter().map(|v| 10f64.powf(2.0 * v)).collect(),
                r: r.into_iter().map(|v| 10f64.powf(v)).collect(),
            })),
        1 => (prop::collection::vec(value(), 3), value()).prop_map(|(q, r)| Op::Cmd(
            Command::SetGains { q, r: vec![r] }
        )),
        1 => any::<bool>().prop_map(|b| Op::Cmd(Command::SetController(b))),
        1 => value().prop_map(|v| Op::Cmd(Command::SetSpeed(4.0 * v))),
        1 => (value(), value(), 0usize..8).prop_map(|(a, b, n)| Op::Cmd(
            Command::ComputeDiagram { from_deg: 3.0 + a, to_deg: 3.5 + b, slopes: n }
        )),
        1 => Just(Op::Cmd(Command::StepOnce)),
        1 => Just(Op::Cmd(Command::Reset)),
        1 => Just(Op::Cmd(Command::TogglePlay)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// Any sequence of commands (bad values included) across the walker and the devil stick
    /// leaves a session that answers with a snapshot whose state is finite unless it says the
    /// walker fell or the stick dropped.
    #[test]
    fn random_command_sequences_over_both_systems_never_break_a_session(
        ops in prop::collection::vec(op(), 1..14)
    ) {
        let mut s = Session::new(SessionConfig::default());
        for o in ops {
            match o {
                Op::Cmd(c) => s.apply(c),
                Op::Advance(t) => {
                    for _ in 0..(t * 60.0) as usize {
                        s.advance(1.0 / 60.0);
                    }
                }
            }
        }
        s.finish_jobs();
        s.advance(1.0 / 60.0);
        let snap = s.snapshot();
        prop_assert!(!snap.status.text.is_empty());
        match &snap.stick() {
            Some(f) => prop_assert!(
                f.dropped || f.cycle.is_none() || f.state.iter().all(|v| v.is_finite()),
                "{:?} {:?}", f.state, snap.status
            ),
            None => prop_assert!(
                snap.stopped() || snap.walker().gait.is_none() || snap.walker().state.iter().all(|v| v.is_finite()),
                "{:?} {:?}", snap.walker().state, snap.status
            ),
        }
        prop_assert!(snap.speed.is_finite() && snap.speed > 0.0);
    }
}
