//! The simulation worker: it answers commands, survives failing analyses and panics, and the
//! session reports falls.

use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Duration;

use orbitscope::seam::{Command, SessionConfig, Snapshot, StatusLevel};
use orbitscope::shell::{Session, WorkerError, WorkerHandle};
use orbitscope::systems::SnapshotFrames;

const WAIT: Duration = Duration::from_secs(20);

fn spawn() -> (WorkerHandle, Arc<AtomicUsize>) {
    let wakes = Arc::new(AtomicUsize::new(0));
    let w = wakes.clone();
    let handle = WorkerHandle::spawn(
        SessionConfig::default(),
        Arc::new(move || {
            w.fetch_add(1, Ordering::Relaxed);
        }),
    )
    .expect("thread starts");
    (handle, wakes)
}

fn slope_is(s: &Snapshot, deg: f64) -> bool {
    (s.walker().params.slope_rad - deg.to_radians()).abs() < 1e-12
}

#[test]
fn worker_answers_a_slope_change_with_the_new_gait() {
    let (w, wakes) = spawn();
    let first = w
        .wait_for(WAIT, |s| s.walker().gait.is_some())
        .unwrap()
        .expect("first gait");
    assert!((first.walker().gait.as_ref().unwrap().period_s - 0.7324148).abs() < 1e-6);
    w.send(Command::SetSlope {
        slope_rad: 3f64.to_radians(),
    })
    .unwrap();
    let s = w
        .wait_for(WAIT, |s| slope_is(s, 3.0))
        .unwrap()
        .expect("snapshot at 3°");
    let g = s.walker().gait.as_ref().expect("a gait at 3°");
    assert!((g.slope_rad - 3f64.to_radians()).abs() < 1e-15);
    assert!(g.spectral_radius < 1.0);
    assert_eq!(s.status.level, StatusLevel::Info);
    // Running: time advances and the UI gets woken up.
    let later = w
        .wait_for(WAIT, |x| x.t_s > s.t_s + 0.1)
        .unwrap()
        .expect("time runs");
    assert!(later.events() <= 10);
    assert!(wakes.load(Ordering::Relaxed) >= 3);
}

#[test]
fn worker_survives_a_slope_without_gait_and_a_panic() {
    let (w, _) = spawn();
    w.wait_for(WAIT, |s| s.walker().gait.is_some())
        .unwrap()
        .unwrap();
    // Uphill: a passive walker has no gait; an error in the status, not a crash.
    w.send(Command::SetSlope {
        slope_rad: (-3f64).to_radians(),
    })
    .unwrap();
    let s = w
        .wait_for(WAIT, |s| s.status.text.contains("no gait"))
        .unwrap()
        .expect("answer at -3°");
    // The last good gait, its slope and the walker are kept.
    assert_eq!(s.status.level, StatusLevel::Error);
    assert!(
        s.status.text.contains("kept the gait at ψ = 2.865°"),
        "{}",
        s.status.text
    );
    assert!(slope_is(&s, 0.05f64.to_degrees()));
    assert!(s.walker().gait.is_some() && !s.stopped());
    // An invalid slope is refused with a message.
    w.send(Command::SetSlope {
        slope_rad: f64::NAN,
    })
    .unwrap();
    let s = w
        .wait_for(WAIT, |s| s.status.text.contains("slope not changed"))
        .unwrap()
        .expect("refusal");
    assert!(slope_is(&s, 0.05f64.to_degrees()));
    // A panic inside the session: reported, and the worker keeps answering.
    w.send(Command::DebugPanic).unwrap();
    let s = w
        .wait_for(WAIT, |s| s.status.text.contains("internal error"))
        .unwrap()
        .expect("panic reported");
    assert_eq!(s.status.level, StatusLevel::Error);
    w.send(Command::SetSlope {
        slope_rad: 2f64.to_radians(),
    })
    .unwrap();
    let s = w
        .wait_for(WAIT, |s| slope_is(s, 2.0) && s.walker().gait.is_some())
        .unwrap()
        .expect("back to work after the panic");
    assert!(w.is_alive());
    assert_eq!(s.status.level, StatusLevel::Info);
}

#[test]
fn a_dropped_worker_stops_and_a_restart_works() {
    let (mut w, _) = spawn();
    w.send(Command::Shutdown).unwrap();
    let gone = w.wait_for(WAIT, |_| false);
    assert!(matches!(gone, Err(WorkerError::Gone)));
    let t0 = std::time::Instant::now();
    while w.is_alive() && t0.elapsed() < WAIT {
        std::thread::sleep(Duration::from_millis(5));
    }
    assert!(!w.is_alive());
    assert_eq!(w.send(Command::Play), Err(WorkerError::Gone));
    w.restart().unwrap();
    assert!(
        w.wait_for(WAIT, |s| s.walker().gait.is_some())
            .unwrap()
            .is_some()
    );
}

#[test]
fn session_reports_a_fall_and_recovers_on_reset() {
    let mut s = Session::new(SessionConfig::default());
    s.apply(Command::SetPerturbation {
        dx: vec![0.0, -0.8, 0.0, 0.0],
    });
    s.apply(Command::Reset);
    for _ in 0..600 {
        s.advance(1.0 / 60.0);
    }
    let snap = s.snapshot();
    assert!(snap.stopped(), "{:?}", snap.status);
    assert!(!snap.playing);
    assert!(
        snap.status.text.contains("fell at step"),
        "{}",
        snap.status.text
    );
    // Playing a fallen walker does nothing; a reset with no perturbation walks again.
    s.apply(Command::Play);
    assert!(!s.snapshot().playing);
    s.apply(Command::SetPerturbation { dx: vec![0.0; 4] });
    s.apply(Command::Reset);
    s.apply(Command::Play);
    for _ in 0..120 {
        s.advance(1.0 / 60.0);
    }
    let snap = s.snapshot();
    assert!(!snap.stopped() && snap.events() >= 2, "{:?}", snap.status);
}

#[test]
fn session_steps_impacts_and_footprints_follow_the_gait() {
    let mut s = Session::new(SessionConfig {
        playing: false,
        ..Default::default()
    });
    let te = s.snapshot().walker().gait.clone().unwrap().period_s;
    let x_pre = s.snapshot().walker().gait.clone().unwrap().pre_impact;
    let x0 = s.snapshot().walker().state;
    for k in 1..=3 {
        // The first press stops exactly at the k-th impact, before the jump: x*(Te−), on the
        // ground with both feet, the step not yet counted.
        s.apply(Command::StepOnce);
        let snap = s.snapshot();
        assert_eq!(snap.events(), k - 1);
        assert!(!snap.playing);
        assert!((snap.t_s - k as f64 * te).abs() < 1e-8, "t = {}", snap.t_s);
        for (i, (a, b)) in snap.walker().state.iter().zip(x_pre).enumerate() {
            assert!((a - b).abs() < 1e-7, "pre-impact component {i}: {a} vs {b}");
        }
        assert!(
            snap.status.text.contains("just before it"),
            "{:?}",
            snap.status
        );
        let p = snap.walker().pose;
        assert!(
            (p.swing_foot[1]
                - (-(p.swing_foot[0] - p.stance_foot[0]) * 0.05f64.tan() + p.stance_foot[1]))
                .abs()
                < 1e-9,
            "the swing foot is on the slope at the impact"
        );
        // The second applies the impact map at the same instant: x*(0+).
        s.apply(Command::StepOnce);
        let snap = s.snapshot();
        assert_eq!(snap.events(), k);
        assert!((snap.t_s - k as f64 * te).abs() < 1e-8, "t = {}", snap.t_s);
        for (i, (a, b)) in snap.walker().state.iter().zip(x0).enumerate() {
            assert!((a - b).abs() < 1e-7, "post-impact component {i}");
        }
        let after = snap
            .walker()
            .history
            .iter()
            .rev()
            .find(|h| h.after_impact)
            .unwrap();
        assert!((after.t_s - k as f64 * te).abs() < 1e-8);
        for (i, (a, b)) in after.x.iter().zip(x0).enumerate() {
            assert!((a - b).abs() < 1e-7, "component {i}");
        }
        // Footprints: one step length apart along the slope, on the slope line.
        let f = &snap.walker().footprints;
        let (a, b) = (f[f.len() - 2], f[f.len() - 1]);
        let step_len = ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2)).sqrt();
        let expected = 2.0 * (0.5 * (x0[0] - x0[2])).sin(); // 2 l sin(half inter-leg angle), l = 1
        assert!(
            (step_len - expected).abs() < 1e-7,
            "{step_len} vs {expected}"
        );
        let slope = -(b[1] - a[1]) / (b[0] - a[0]);
        assert!((slope - 0.05f64.tan()).abs() < 1e-7);
    }
}

#[test]
fn actuated_scenario_holds_the_unstable_gait_only_with_the_controller() {
    let params = orbitscope::systems::compass::model::CompassParams::default()
        .with_slope_rad(4.6f64.to_radians());
    let run = |on: bool| -> f64 {
        let mut s = Session::new(SessionConfig {
            scenario: orbitscope::systems::compass::ACTUATED,
            systems: orbitscope::seam::SystemConfigs::default().with(
                orbitscope::systems::compass::CompassConfig {
                    params,
                    ..Default::default()
                },
            ),
            ..SessionConfig::default()
        });
        let c = s
            .snapshot()
            .walker()
            .controller
            .expect("controller designed");
        assert!(c.open_loop_radius > 1.0 && c.closed_loop_radius < 0.5);
        s.apply(Command::SetController(on));
        s.apply(Command::SetPerturbation {
            dx: vec![0.0, 0.02, 0.0, -0.05],
        });
        s.apply(Command::Reset);
        for _ in 0..600 {
            s.advance(1.0 / 60.0);
        }
        let snap = s.snapshot();
        assert!(!snap.stopped(), "{:?}", snap.status);
        let z = snap.walker().gait.as_ref().unwrap().fixed_point;
        let last = snap
            .walker()
            .history
            .iter()
            .rev()
            .find(|h| h.after_impact)
            .unwrap();
        (last.x[0] - z[0])
            .abs()
            .max((last.x[1] - z[1]).abs())
            .max((last.x[3] - z[3]).abs())
    };
    let on = run(true);
    let off = run(false);
    assert!(
        on < 1e-6,
        "with the LQR the walker is back on the gait: {on:e}"
    );
    assert!(off > 1e-3, "without it the unstable gait is left: {off:e}");
}

/// A UI that stalls (a minimized window draws no frames) finds the newest snapshot when it
/// looks again, not an old one: the answer to the last command is what it shows.
#[test]
fn a_stalled_ui_reads_the_newest_snapshot() {
    let (w, wakes) = spawn();
    w.wait_for(WAIT, |s| s.walker().gait.is_some())
        .unwrap()
        .unwrap();
    w.send(Command::Pause).unwrap();
    w.wait_for(WAIT, |s| !s.playing).unwrap().unwrap();
    // Eight answered commands while nobody reads (each waits for the worker's wake-up, so
    // that every one is its own batch and gets its own snapshot).
    for k in 1..=8 {
        let before = wakes.load(Ordering::Relaxed);
        w.send(Command::SetSpeed(0.1 * k as f64)).unwrap();
        let t = std::time::Instant::now();
        while wakes.load(Ordering::Relaxed) == before && t.elapsed() < WAIT {
            std::thread::sleep(Duration::from_millis(2));
        }
    }
    let s = w.latest().unwrap().expect("a snapshot");
    assert!(
        (s.speed - 0.8).abs() < 1e-12,
        "the UI sees speed {}",
        s.speed
    );
    assert!(!s.playing);
    // Nothing newer is pending: a paused worker publishes nothing more.
    std::thread::sleep(Duration::from_millis(100));
    assert!(w.latest().unwrap().is_none());
}
