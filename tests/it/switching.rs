//! Scenario switches start clean and reuse what was computed (issue 35): every built-in saves
//! the configuration it was started from (so a switch back to it finds it kept); a pick from
//! the menu starts from the scenario's own file, with a fresh status and playing; loading a
//! configuration shown before resumes its system instead of planning again.

use orbitscope::seam::{Command, SessionConfig, Snapshot, StatusLevel, SystemConfigs, SystemFrame};
use orbitscope::shell::Session;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::{ACTUATED, PASSIVE};

#[test]
fn every_built_in_saves_the_configuration_it_was_started_from() {
    for b in orbitscope::registry::builtins() {
        let name = b.scenario.name();
        let loaded = orbitscope::scenario::load(name).unwrap();
        let mut s = Session::new(loaded.session_config(true));
        s.finish_jobs();
        let mut saved = SystemConfigs::default();
        s.system().save(&mut saved);
        assert!(
            saved.agree_with(&loaded.systems),
            "{name} saves {saved:?}, started from {:?}",
            loaded.systems
        );
    }
}

/// The built-in scenario `name`'s session, playing.
fn playing(name: &str) -> SessionConfig {
    orbitscope::scenario::load(name)
        .unwrap()
        .session_config(true)
}

/// Kicked hard and simulated for 10 s: it falls (an error in the status).
fn knock_over(s: &mut Session) {
    s.apply(Command::Kick {
        dx: vec![0.0, 0.0, 3.0, 0.0],
    });
    for _ in 0..200 {
        s.simulate(0.05);
    }
    let snap = s.snapshot();
    assert_eq!(
        snap.status.level,
        StatusLevel::Error,
        "{}",
        snap.status.text
    );
}

/// Playing, walking and no error said.
fn walking(snap: &Snapshot) {
    assert_ne!(
        snap.status.level,
        StatusLevel::Error,
        "{}",
        snap.status.text
    );
    assert!(snap.playing, "a pick from the menu plays");
    assert!(!SystemFrame::stopped(snap.walker()));
}

#[test]
fn a_pick_from_the_menu_starts_clean_from_the_scenarios_own_file() {
    let compass = orbitscope::scenario::load("compass").unwrap();
    let mut s = Session::new(compass.session_config(false));
    // The actuated walker from the menu: its file's slope (4.6°), not the passive one's.
    s.apply(Command::SetScenario(ACTUATED));
    let snap = s.snapshot();
    walking(&snap);
    assert!((snap.walker().params.slope_rad.to_degrees() - 4.6).abs() < 1e-12);
    // Knocked over, then picked again: the same configuration, so the same walker (its
    // design kept), restarted with no word of the fall.
    knock_over(&mut s);
    s.apply(Command::SetScenario(ACTUATED));
    let snap = s.snapshot();
    walking(&snap);
    assert_eq!((snap.t_s, snap.walker().gait_solves), (0.0, 1));
    // Knocked over again, an offset set, then the passive walker: its own slope, no word of
    // the fall, no leftover offset.
    knock_over(&mut s);
    s.apply(Command::SetPerturbation {
        dx: vec![0.0, 0.0, 0.1, 0.0],
    });
    s.apply(Command::SetScenario(PASSIVE));
    let snap = s.snapshot();
    walking(&snap);
    assert!((snap.walker().params.slope_rad - 0.05).abs() < 1e-15);
    assert_eq!(snap.walker().perturbation, [0.0; 4]);
    // Back to the actuated walker: its file again.
    s.apply(Command::SetScenario(ACTUATED));
    let snap = s.snapshot();
    walking(&snap);
    assert!((snap.walker().params.slope_rad.to_degrees() - 4.6).abs() < 1e-12);
}

#[test]
fn loading_a_configuration_shown_before_resumes_it_without_planning_again() {
    let planned = playing("compass-planned");
    let compass = playing("compass");
    let mut s = Session::new(planned.clone());
    s.finish_jobs();
    let plan = s
        .snapshot()
        .frame::<orbitscope::systems::planned::PlannedFrame>()
        .unwrap()
        .plan
        .clone()
        .unwrap();
    s.apply(Command::Load(Box::new(compass)));
    s.simulate(1.0);
    s.apply(Command::Load(Box::new(planned)));
    // No wait: the plan is there at once, the very one computed before, and the walk restarts.
    let snap = s.snapshot();
    let f = snap
        .frame::<orbitscope::systems::planned::PlannedFrame>()
        .unwrap();
    assert!(!f.planning);
    assert!(std::sync::Arc::ptr_eq(f.plan.as_ref().unwrap(), &plan));
    assert_eq!(snap.t_s, 0.0);
    assert!(snap.playing);
}

#[test]
fn a_prepared_configuration_is_planned_before_it_is_shown() {
    let limping = playing("compass-limping");
    let stick = playing("devil-stick");
    let mut s = Session::new(playing("compass"));
    // Without preparing, the limping cycle is planned when it is shown ...
    let mut fresh = Session::new(s.config());
    fresh.apply(Command::Load(Box::new(limping.clone())));
    assert!(fresh.snapshot().preparing);
    // ... prepared (twice: once is enough), it is planned while the compass walks, and the
    // snapshot counts the plans ready (the tour's band shows the count while some are not).
    assert_eq!(s.snapshot().prepared, None, "nothing prepared yet");
    s.apply(Command::Prepare(vec![
        limping.clone(),
        stick.clone(),
        limping.clone(),
    ]));
    let snap = s.snapshot();
    assert_eq!(snap.scenario, PASSIVE);
    let [ready, total] = snap.prepared.expect("a Prepare's progress");
    assert_eq!(total, 2, "two configurations, one of them asked twice");
    assert!(ready <= total);
    assert_eq!(
        orbitscope::app::ui::preparing_line(&snap).is_some(),
        ready < total
    );
    s.finish_all_jobs();
    // A plan arriving is news: the worker publishes the new count even while paused.
    assert!(
        s.take_news() || ready == total,
        "the count changed unpublished"
    );
    assert!(!s.take_news(), "news once");
    let snap = s.snapshot();
    assert_eq!(snap.prepared, Some([2, 2]), "every plan ready");
    assert_eq!(orbitscope::app::ui::preparing_line(&snap), None);
    let mut halfway = snap.clone();
    halfway.prepared = Some([1, 2]);
    assert_eq!(
        orbitscope::app::ui::preparing_line(&halfway).as_deref(),
        Some("planning the tour: 1 of 2 systems ready…")
    );
    for c in [limping, stick] {
        s.apply(Command::Load(Box::new(c.clone())));
        let snap = s.snapshot();
        assert_eq!(snap.scenario, c.scenario);
        assert!(!snap.preparing, "{} was not prepared", c.scenario.name());
        assert_ne!(
            snap.status.level,
            StatusLevel::Error,
            "{}",
            snap.status.text
        );
        assert!(snap.playing && !snap.system.stopped());
    }
}
