//! The egui panels driven as a user would (egui_kittest): moving the slope slider sends the
//! command, and the worker answers with the gait at the new slope.

use std::sync::Arc;
use std::time::Duration;

use egui_kittest::kittest::Queryable;
use orbitscope::app::ui::{UiAction, UiModel};
use orbitscope::seam::{Command, SessionConfig, Snapshot};
use orbitscope::shell::WorkerHandle;
use orbitscope::systems::SnapshotFrames;
use orbitscope::systems::compass::panel::{SLOPE_LABEL, SLOPE_RANGE_DEG};

use crate::common;

fn harness(snap: Option<Snapshot>) -> egui_kittest::Harness<'static, common::UiState> {
    common::harness(UiModel::new(Default::default(), 1.0), snap)
}

#[test]
fn moving_the_slope_slider_sends_the_command_and_the_gait_arrives() {
    let worker = WorkerHandle::spawn(SessionConfig::default(), Arc::new(|| {})).unwrap();
    let first = worker
        .wait_for(Duration::from_secs(20), |s| s.walker().gait.is_some())
        .unwrap()
        .unwrap();
    let mut h = harness(Some(first));
    h.run();
    h.state_mut().actions.clear();

    // A click in the middle of the slider's rail moves it to the middle of its range.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, SLOPE_LABEL);
    slider.click();
    h.run();
    let slope_rad = *slopes_sent(&h.state().actions)
        .first()
        .expect("the slider sent SetSlope");
    let (lo, hi) = (*SLOPE_RANGE_DEG.start(), *SLOPE_RANGE_DEG.end());
    let mid = 0.5 * (lo + hi);
    assert!(
        (slope_rad.to_degrees() - mid).abs() < 0.05 * (hi - lo),
        "slider at {}°, expected about {mid}°",
        slope_rad.to_degrees()
    );
    assert!(
        (h.state()
            .model
            .setting_value("compass", "slope_deg")
            .unwrap()
            - slope_rad.to_degrees())
        .abs()
            < 1e-12
    );

    // The command reaches the worker, and the new gait comes back.
    worker.send(Command::SetSlope { slope_rad }).unwrap();
    let snap = worker
        .wait_for(Duration::from_secs(20), |s| {
            s.walker()
                .gait
                .as_ref()
                .is_some_and(|g| (g.slope_rad - slope_rad).abs() < 1e-15)
        })
        .unwrap()
        .expect("gait at the new slope");
    let period = snap.walker().gait.as_ref().unwrap().period_s;
    h.state_mut().snap = Some(snap);
    h.run();
    // The numbers panel shows it.
    let shown = format!("Te = {period:.6} s");
    assert!(h.query_by_label(&shown).is_some(), "panel lacks {shown:?}");
}

#[test]
fn keyboard_shortcuts_map_to_actions() {
    let mut h = harness(None);
    h.run();
    h.state_mut().actions.clear();
    h.key_press(egui::Key::Space);
    h.key_press(egui::Key::R);
    h.key_press(egui::Key::S);
    h.run();
    let a = &h.state().actions;
    assert!(a.contains(&UiAction::Command(Command::TogglePlay)), "{a:?}");
    assert!(a.contains(&UiAction::Command(Command::Reset)), "{a:?}");
    assert!(a.contains(&UiAction::Screenshot), "{a:?}");
    h.key_press(egui::Key::H);
    h.run();
    assert!(h.state().model.show_help);
    assert!(h.query_by_label_contains("space: play / pause").is_some());
}

#[test]
fn perturbation_and_kick_send_the_vector() {
    let mut h = harness(None);
    h.run();
    h.state_mut()
        .model
        .values(&orbitscope::systems::compass::DESCRIPTOR)
        .perturbation = vec![0.01, 0.0, 0.0, -0.02];
    h.state_mut().actions.clear();
    h.get_by_label("kick").click();
    h.run();
    assert!(
        h.state()
            .actions
            .contains(&UiAction::Command(Command::Kick {
                dx: vec![0.01, 0.0, 0.0, -0.02]
            })),
        "{:?}",
        h.state().actions
    );
}

#[test]
fn gains_panel_of_the_actuated_scenario_sends_gains_and_switches() {
    let mut h = harness(None);
    h.state_mut().model.scenario = orbitscope::systems::compass::ACTUATED;
    h.run();
    h.state_mut().actions.clear();
    h.get_by_role_and_label(egui::accesskit::Role::Slider, "R on torque")
        .click();
    h.run();
    let r = h
        .state()
        .actions
        .iter()
        .find_map(|a| match a {
            UiAction::Command(Command::SetGains { r, .. }) => Some(r[0]),
            _ => None,
        })
        .expect("SetGains sent");
    // The click moved R away from the default 0.1, within the slider's range.
    assert!(
        (0.001..=100.0).contains(&r) && (r - 0.1).abs() > 1e-3,
        "R = {r}"
    );
    assert_eq!(
        h.state_mut()
            .model
            .values(&orbitscope::systems::compass::DESCRIPTOR)
            .r[0],
        r
    );
    h.get_by_label("controller on").click();
    h.run();
    assert!(
        h.state()
            .actions
            .contains(&UiAction::Command(Command::SetController(false))),
        "{:?}",
        h.state().actions
    );
}

#[test]
fn open_field_sends_the_scenario_and_the_session_loads_it() {
    let mut h = harness(None);
    h.run();
    h.state_mut().model.scenario_path = "compass-lqr".into();
    h.state_mut().actions.clear();
    h.get_by_label("open").click();
    h.run();
    assert!(
        h.state()
            .actions
            .contains(&UiAction::OpenScenario("compass-lqr".into())),
        "{:?}",
        h.state().actions
    );
    // What the window does with it: the configuration, then the worker's Load command.
    let config = orbitscope::app::window::open_scenario("compass-lqr").unwrap();
    assert_eq!(config.scenario, orbitscope::systems::compass::ACTUATED);
    let mut s = orbitscope::shell::Session::new(SessionConfig::default());
    s.apply(Command::Load(Box::new(config)));
    let snap = s.snapshot();
    assert!((snap.walker().params.slope_rad - 4.6f64.to_radians()).abs() < 1e-15);
    assert!(snap.walker().controller.is_some() && snap.walker().gait.is_some());
    // The toy opens too (issue 14), with its [toy] section.
    let toy = orbitscope::app::window::open_scenario("toy").unwrap();
    assert_eq!(toy.scenario, orbitscope::systems::toy::SCENARIO);
    assert_eq!(
        toy.systems.get::<orbitscope::systems::toy::ToySettings>(),
        orbitscope::systems::toy::ToySettings::default()
    );
    assert!(orbitscope::app::window::open_scenario("/no/such/file.toml").is_err());
}

/// The panels' symbols are drawn, not dropped: with the app's fonts every character of q̇1,
/// φ̇, x⊥ and r̈ — the combining marks included — comes out as a glyph with ink (egui drops a
/// mark that its base letter's font lacks; a missing glyph would be tofu or nothing).
#[test]
fn the_lecture_symbols_have_glyphs() {
    let ctx = egui::Context::default();
    orbitscope::figure::fonts::install(&ctx);
    let _ = ctx.run_ui(Default::default(), |_| {});
    for text in [
        "δq̇1",
        "φ̇",
        "x⊥",
        "r̈",
        "Γ±",
        "qₖ",
        "vₖ",
        "ρᵏ",
        "Re λ",
        "−1e−3",
        "→",
        "ψ",
        "θ",
        "μ",
    ] {
        let galley = ctx.fonts_mut(|f| {
            f.layout_no_wrap(
                text.into(),
                egui::FontId::proportional(14.0),
                egui::Color32::WHITE,
            )
        });
        let inked = galley
            .rows
            .iter()
            .flat_map(|r| r.glyphs.iter())
            .filter(|g| g.uv_rect.size.x > 0.0 && g.uv_rect.size.y > 0.0)
            .count();
        assert_eq!(
            inked,
            text.chars().filter(|c| !c.is_whitespace()).count(),
            "{text:?}: a character without ink"
        );
    }
}

/// Why the app writes dθ/dt and not θ̇: egui draws a letter with a combining dot as its
/// precomposed glyph where the font has one (ṙ, ẏ), else overlays the mark where the font puts
/// it, for x-height letters, without the font's mark positioning. Over q and φ the dot then
/// shows above the letter; over the tall θ it touches the letter's top stroke and merges
/// with it.
#[test]
fn a_combining_dot_shows_over_short_letters_and_hides_in_theta() {
    let ctx = egui::Context::default();
    orbitscope::figure::fonts::install(&ctx);
    let _ = ctx.run_ui(Default::default(), |_| {});
    // The top of a text's ink, px (y down).
    let top = |text: &str| {
        let galley = ctx.fonts_mut(|f| {
            f.layout_no_wrap(
                text.into(),
                egui::FontId::proportional(28.0),
                egui::Color32::WHITE,
            )
        });
        galley.rows[0]
            .glyphs
            .iter()
            .filter(|g| g.uv_rect.size.y > 0.0)
            .map(|g| g.pos.y + g.uv_rect.offset.y)
            .fold(f32::INFINITY, f32::min)
    };
    for (base, marked) in [
        ("q", "q\u{307}"),
        ("φ", "φ\u{307}"),
        ("r", "r\u{307}"),
        ("r", "r\u{308}"),
        ("y", "y\u{307}"),
    ] {
        assert!(
            top(marked) < top(base) - 2.0,
            "{marked:?}: no mark above the letter ({} vs {})",
            top(marked),
            top(base)
        );
    }
    // Over θ the dot's box reaches into the letter's: the dot touches θ's top stroke, and at
    // the panels' 13 pt the two merge into one blot.
    let galley = ctx.fonts_mut(|f| {
        f.layout_no_wrap(
            "θ\u{307}".into(),
            egui::FontId::proportional(28.0),
            egui::Color32::WHITE,
        )
    });
    let g = &galley.rows[0].glyphs;
    let mark_bottom = g[1].pos.y + g[1].uv_rect.offset.y + g[1].uv_rect.size.y;
    assert!(
        mark_bottom > top("θ"),
        "the dot ends at {mark_bottom}, above θ's top at {}: it would show",
        top("θ")
    );
}

#[test]
fn the_help_explains_every_view_and_picture_of_every_scenario() {
    use orbitscope::app::ui::VIEW_PLACES;
    use orbitscope::app::views::views_of;
    for scenario in orbitscope::registry::scenarios() {
        let mut model = UiModel::new(scenario, 1.0);
        model.show_help = true;
        let mut h = common::harness(model, None);
        h.run();
        for place in VIEW_PLACES {
            assert!(
                h.query_by_label_contains(&format!("{place} —")).is_some(),
                "{}: the help says nothing about the view at {place}",
                scenario.name()
            );
        }
        for p in views_of(scenario).pictures() {
            assert!(
                h.query_by_label(&format!("{}:", p.label)).is_some(),
                "{}: the help says nothing about the picture {:?}",
                scenario.name(),
                p.label
            );
        }
        assert!(h.query_by_label_contains("time scrubber").is_some());
    }
}

/// Issue 33: a slope beyond the slider's range (from the command line or a file: 12.5°, the
/// slider goes to 10°) is shown as it is, and drawing the panel sends no command that would
/// move the walker to the slider's end (the title said 12.5°, the panel 10.000 before).
#[test]
fn a_slope_beyond_the_sliders_range_is_shown_as_it_is() {
    let mut config = SessionConfig::default();
    config
        .systems
        .update(|c: &mut orbitscope::systems::compass::CompassConfig| {
            c.params.slope_rad = 12.5f64.to_radians()
        });
    let mut h = common::harness(UiModel::from_config(&config), None);
    h.run();
    h.run();
    let shown = h
        .state()
        .model
        .setting_value("compass", "slope_deg")
        .unwrap();
    assert!((shown - 12.5).abs() < 1e-9, "the panel holds {shown}°");
    // The slider's own value, as the accessibility tree (a screen reader) reads it.
    let slider = h.get_by_role_and_label(egui::accesskit::Role::Slider, SLOPE_LABEL);
    let value = egui_kittest::kittest::NodeT::accesskit_node(&slider).numeric_value();
    assert_eq!(value, Some(12.5), "the slider reads {value:?}");
    assert!(
        !h.state()
            .actions
            .iter()
            .any(|a| matches!(a, UiAction::Command(Command::SetSlope { .. }))),
        "drawing the panel moved the slope: {:?}",
        h.state().actions
    );
}

/// The slope field keeps the unit typed (issue 35): "0.06 rad" is sent as exactly 0.06 rad,
/// "2.865" as 2.865°; the lecture comparison then says what `analyze` says at that slope.
#[test]
fn the_slope_field_takes_radians_and_degrees_exactly_as_typed() {
    use orbitscope::systems::compass::panel::{SLOPE_LABEL, parse_slope};
    assert_eq!(parse_slope("0.05 rad"), Some((0.05, true)));
    assert_eq!(parse_slope(" 2.865° "), Some((2.865, false)));
    assert_eq!(parse_slope("2.865 deg"), Some((2.865, false)));
    assert_eq!(parse_slope("2.865"), Some((2.865, false)));
    assert_eq!(parse_slope("fast"), None);
    assert_eq!(parse_slope("inf rad"), None);
    // (Not the slope shown, 0.05 rad: typing it again changes nothing.)
    for (typed, want_rad) in [("0.06 rad", 0.06), ("2.865", 2.865f64.to_radians())] {
        let mut h = common::harness(UiModel::new(Default::default(), 1.0), None);
        h.run();
        // The slider's value field (a spin button of the slider's label), focused as by the
        // keyboard or a screen reader: its text is edited — cleared, then typed.
        let spin = egui::accesskit::Role::SpinButton;
        h.get_by_role_and_label(spin, SLOPE_LABEL).focus();
        h.run();
        for _ in 0..12 {
            h.key_press(egui::Key::Backspace);
        }
        h.run();
        let edited = h.get_by_role_and_label(spin, SLOPE_LABEL);
        assert_eq!(
            egui_kittest::kittest::NodeT::accesskit_node(&edited)
                .value()
                .as_deref(),
            Some("")
        );
        edited.type_text(typed);
        h.run();
        h.key_press(egui::Key::Enter);
        h.run();
        let sent = slopes_sent(&h.state().actions);
        assert_eq!(
            sent.last(),
            Some(&want_rad),
            "typed {typed:?}: sent {sent:?}"
        );
    }
    // The slope row of the lecture comparison: the slope as the lecture prints it (to 0.01°)
    // — 0.05 rad (2.8648°, what `analyze compass` uses) prints as 2.86° and differs; 2.865°
    // and 2.87° print as 2.87° and agree. The same rule for the app and the command line.
    for (slope_rad, agrees) in [
        (0.05, false),
        (2.865f64.to_radians(), true),
        (2.87f64.to_radians(), true),
    ] {
        let p =
            orbitscope::systems::compass::model::CompassParams::default().with_slope_rad(slope_rad);
        let r = orbitscope::systems::compass::report::analyze_compass(&p).unwrap();
        let row = r
            .lecture_comparison
            .iter()
            .find(|i| i.quantity == "slope ψ")
            .unwrap();
        assert_eq!(row.agrees, agrees, "{slope_rad} rad: {row:?}");
    }
}

/// The slopes the UI's actions sent (SetSlope), in order.
fn slopes_sent(actions: &[UiAction]) -> Vec<f64> {
    actions
        .iter()
        .filter_map(|a| match a {
            UiAction::Command(Command::SetSlope { slope_rad }) => Some(*slope_rad),
            _ => None,
        })
        .collect()
}
