//! The time scrubber: every system rewinds to any instant of its last few events and shows
//! what the motion was there (checked against a second session simulated straight to that
//! instant), steps to an event's x(T−) and x(0+) exactly (checked against the impact map and
//! the guard), keeps the recorded future on a replay, drops it on a kick, and rewinds past a
//! fall.

use orbitscope::dynamics::HybridSystem;
use orbitscope::seam::{Command, SessionConfig, Snapshot};
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::model::{CompassBiped, CompassParams};

fn session(scenario: &str) -> Session {
    let mut s = Session::new(SessionConfig {
        scenario: orbitscope::registry::scenario(scenario).expect("a built-in scenario"),
        playing: true,
        ..SessionConfig::default()
    });
    s.finish_jobs();
    s.apply(Command::Reset);
    s
}

/// Runs in the app's 60 Hz ticks to `t_s`.
fn run_to(s: &mut Session, t_s: f64) {
    while s.t_s() < t_s - 1e-9 {
        s.simulate((t_s - s.t_s()).min(1.0 / 60.0));
    }
}

/// The mechanism's named points, m.
fn points(snap: &Snapshot) -> Vec<(String, [f64; 2])> {
    snap.system.named_points()
}

fn max_distance_m(a: &[(String, [f64; 2])], b: &[(String, [f64; 2])]) -> f64 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|((na, pa), (nb, pb))| {
            assert_eq!(na, nb);
            (pa[0] - pb[0]).hypot(pa[1] - pb[1])
        })
        .fold(0.0, f64::max)
}

/// Runs in the app's 60 Hz ticks until `events` events are recorded (at most 30 s); the time
/// reached.
fn run_to_events(s: &mut Session, events: usize) -> f64 {
    while s.snapshot().timeline.map_or(0, |t| t.events_s.len()) < events && s.t_s() < 30.0 {
        s.simulate(1.0 / 60.0);
    }
    s.t_s()
}

#[test]
fn every_system_shows_a_scrubbed_instant_as_the_motion_was_there() {
    for scenario in orbitscope::registry::scenarios() {
        let name = scenario.name();
        let mut a = session(name);
        let t_end = run_to_events(&mut a, 3);
        let end = a.snapshot();
        let tl = end.timeline.clone().expect("a timeline");
        assert!(
            tl.events_s.len() >= 2,
            "{name}: events {:?} by t = {t_end}",
            tl.events_s
        );
        assert!((tl.end_s - t_end).abs() < 1e-9, "{name}: {tl:?}");
        // An instant between the last two events but one.
        let k = tl.events_s.len() - 2;
        let t = 0.4 * tl.events_s[k] + 0.6 * tl.events_s[k + 1];
        a.apply(Command::Seek { t_s: t });
        let back = a.snapshot();
        assert!(!back.playing);
        assert!(
            (back.t_s - t).abs() < 1e-9,
            "{name}: at {} for {t}",
            back.t_s
        );
        // A second session simulated straight to t.
        let mut b = session(name);
        run_to(&mut b, t);
        let direct = b.snapshot();
        let d = max_distance_m(&points(&back), &points(&direct));
        assert!(d < 1e-7, "{name}: the scrubbed instant is {d:.2e} m off");
        assert_eq!(back.events(), direct.events(), "{name}");
        // The trail ends where the scrubbed instant is: the CSV's last row is at t.
        let mut csv = Vec::new();
        back.system.write_history_csv(&mut csv).unwrap();
        let csv = String::from_utf8(csv).unwrap();
        let last_t: f64 = csv
            .lines()
            .last()
            .and_then(|l| l.split(',').next())
            .and_then(|v| v.parse().ok())
            .expect("a last row");
        assert!(
            (last_t - t).abs() < 1e-9,
            "{name}: the trail ends at {last_t}"
        );
        // The recorded future is kept: forward to the end again, the same motion.
        let after = back.timeline.clone().unwrap();
        assert_eq!(after.events_s.len(), tl.events_s.len(), "{name}");
        a.apply(Command::Seek { t_s: t_end });
        let again = a.snapshot();
        let d = max_distance_m(&points(&again), &points(&end));
        assert!(d < 1e-7, "{name}: the end is {d:.2e} m off after a rewind");
        // And play goes on from a scrubbed instant.
        a.apply(Command::Seek { t_s: t });
        a.apply(Command::Play);
        a.advance(0.1);
        assert!(a.t_s() > t + 0.05, "{name}: play from the scrubbed instant");
    }
}

#[test]
fn the_event_buttons_reach_x_minus_and_x_plus_exactly() {
    let mut s = session("compass");
    run_to(&mut s, 4.0);
    let tl = s.snapshot().timeline.unwrap();
    let e = tl.events_s[tl.events_s.len() - 2];
    let model = CompassBiped::new(CompassParams::default()).unwrap();
    s.apply(Command::SeekEvent {
        t_s: e,
        after: false,
    });
    let pre = s.snapshot();
    let x_pre = pre.walker().state;
    assert!((pre.t_s - e).abs() < 1e-9, "{} vs {e}", pre.t_s);
    assert!(pre.timeline.as_ref().unwrap().held);
    let x = nalgebra::Vector4::from(x_pre);
    assert!(
        model.swing_foot_height_m(&x).abs() < 1e-9,
        "x(Te−) is on Γ−: foot height {:.2e}",
        model.swing_foot_height_m(&x)
    );
    // From x(T−), "on past the jump" of the same event: x(0+) = Δ(x(T−)).
    let near = |a: Option<f64>| a.is_some_and(|a| (a - e).abs() < 1e-9);
    assert!(near(pre.timeline.as_ref().unwrap().next_event(pre.t_s)));
    s.apply(Command::SeekEvent {
        t_s: e,
        after: true,
    });
    let post = s.snapshot();
    let want = model.reset(0, &x);
    let got = nalgebra::Vector4::from(post.walker().state);
    assert!(
        (got - want).norm() < 1e-12,
        "x(0+) {got} vs Δ(x(Te−)) {want}"
    );
    assert_eq!(post.events(), pre.events() + 1);
    assert!(!post.timeline.as_ref().unwrap().held);
    // "Back to the jump" from x(0+) is the same event's x(T−).
    assert!(near(
        post.timeline.as_ref().unwrap().previous_event(post.t_s)
    ));
    // The same x(0+) as the live run recorded at that impact.
    let recorded = post
        .walker()
        .history
        .iter()
        .rev()
        .find(|h| h.after_impact)
        .unwrap();
    assert!((recorded.t_s - e).abs() < 1e-9);
}

#[test]
fn a_kick_drops_the_recorded_future_and_a_fall_can_be_rewound() {
    let mut s = session("compass");
    run_to(&mut s, 4.0);
    let tl = s.snapshot().timeline.unwrap();
    let t = 0.5 * (tl.events_s[1] + tl.events_s[2]);
    s.apply(Command::Seek { t_s: t });
    s.apply(Command::Kick {
        dx: vec![0.0, 0.05, 0.0, 0.0],
    });
    let kicked = s.snapshot().timeline.unwrap();
    assert!((kicked.end_s - t).abs() < 1e-9, "{kicked:?}");
    assert_eq!(kicked.events_s.len(), 2);
    // A kick that fells the walker; rewinding before it walks again.
    s.apply(Command::Kick {
        dx: vec![0.0, 1.0, 0.0, -1.0],
    });
    s.apply(Command::Play);
    for _ in 0..240 {
        s.advance(1.0 / 60.0);
    }
    let fallen = s.snapshot();
    assert!(fallen.stopped(), "the big kick fells the walker");
    s.apply(Command::Seek {
        t_s: tl.events_s[1],
    });
    let back = s.snapshot();
    assert!(!back.stopped());
    s.apply(Command::Play);
    s.advance(0.2);
    assert!(s.snapshot().playing, "walks again after the rewind");
}

/// A system's named points after `dt_s` more seconds of motion.
fn points_after(s: &mut Session, dt_s: f64) -> Vec<(String, [f64; 2])> {
    s.simulate(dt_s);
    points(&s.snapshot())
}

#[test]
fn every_system_steps_kicks_rewinds_and_resets_alike() {
    for scenario in orbitscope::registry::scenarios() {
        let name = scenario.name();
        let mut s = session(name);
        // "step": to just before the first event, its jump held…
        s.apply(Command::StepOnce);
        let pre = s.snapshot();
        let tl = pre.timeline.clone().expect("a timeline");
        assert!(tl.held, "{name}: held at the event");
        assert_eq!(pre.events(), 0, "{name}");
        assert!(
            pre.status.text.starts_with("stopped at ")
                && pre.status.text.contains("just before it"),
            "{name}: {}",
            pre.status.text
        );
        // …then across it, at the same instant.
        s.apply(Command::StepOnce);
        let post = s.snapshot();
        assert_eq!(post.events(), 1, "{name}");
        assert!((post.t_s - pre.t_s).abs() < 1e-12, "{name}");
        assert!(!post.timeline.as_ref().unwrap().held, "{name}");
        assert!(
            post.status.text.contains(" (event 1): ")
                && post.status.text.ends_with("step again for the next one"),
            "{name}: {}",
            post.status.text
        );
        // A kick changes the motion from here on, and says what it changed.
        let mut plain = session(name);
        plain.apply(Command::StepOnce);
        plain.apply(Command::StepOnce);
        let axes = s.system().descriptor().perturbation;
        let mut dx = vec![0.0; axes.len()];
        dx[0] = axes[0].max / 20.0;
        s.apply(Command::Kick { dx: dx.clone() });
        let kicked = s.snapshot();
        assert!(
            kicked.status.text.starts_with("kicked: ") && kicked.status.text.contains(axes[0].name),
            "{name}: {}",
            kicked.status.text
        );
        let d = max_distance_m(&points_after(&mut s, 0.2), &points_after(&mut plain, 0.2));
        assert!(d > 1e-6, "{name}: the kick moved nothing ({d:.1e} m)");
        // Back to the recorded event: x(T−) again, the event not yet counted, the status
        // the step's.
        let e = pre.t_s;
        s.apply(Command::SeekEvent {
            t_s: e,
            after: false,
        });
        let again = s.snapshot();
        assert!((again.t_s - e).abs() < 1e-9, "{name}: {} vs {e}", again.t_s);
        assert_eq!(again.events(), 0, "{name}");
        assert!(again.timeline.as_ref().unwrap().held, "{name}");
        let d = max_distance_m(&points(&again), &points(&pre));
        assert!(d < 1e-9, "{name}: x(T−) is {d:.1e} m off");
        assert!(again.status.text.contains("just before it"), "{name}");
        // Reset: the start again, nothing recorded before it.
        s.apply(Command::Reset);
        let reset = s.snapshot();
        assert_eq!((reset.t_s, reset.events()), (0.0, 0), "{name}");
        let tl = reset.timeline.clone().unwrap();
        assert!(tl.events_s.is_empty() && !tl.held, "{name}: {tl:?}");
        assert!(!reset.stopped(), "{name}");
    }
}
