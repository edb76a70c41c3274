//! Linkages in the app (issue 15.3): the built-in linkages are menu entries and a user's file of
//! kind "linkage" opens like any scenario; the live walker stays on its gait (second route: the
//! hand-written compass and the rimless wheel's closed form), a perturbation decays at the
//! spectral radius, the slope re-solves the gait, a wheel too slow to roll over falls with a
//! clear status, and the rendered mechanism is where its links are.

use crate::common;

use glam::Vec3;
use orbitscope::app::OffscreenApp;
use orbitscope::app::ui::UiModel;
use orbitscope::render::draw::project_to_px;
use orbitscope::seam::{Command, SessionConfig, StatusLevel};
use orbitscope::seam::{Scenario, SystemConfigs};
use orbitscope::shell::Session;
use orbitscope::systems::compass::gait::{GaitOptions, find_gait_cold};
use orbitscope::systems::compass::model::CompassParams;
use orbitscope::systems::linkage::rimless::RimlessWheel;
use orbitscope::systems::linkage::view::LINK_COLORS;
use orbitscope::systems::linkage::{COMPASS_LINKAGE, FILE, LinkageFrame, RIMLESS_WHEEL};

fn session(scenario: Scenario) -> Session {
    Session::new(SessionConfig {
        scenario,
        systems: SystemConfigs::default(),
        playing: true,
        ..SessionConfig::default()
    })
}

fn frame(s: &mut Session) -> LinkageFrame {
    s.snapshot()
        .frame::<LinkageFrame>()
        .expect("the linkage's frame")
        .clone()
}

/// Runs in the app's 60 Hz ticks for `t_s` seconds.
fn run_ticks(s: &mut Session, t_s: f64) {
    for _ in 0..(t_s * 60.0).round() as usize {
        s.advance(1.0 / 60.0);
    }
}

#[test]
fn the_compass_linkage_walks_the_hand_written_compass_gait() {
    let mut s = session(COMPASS_LINKAGE);
    let f = frame(&mut s);
    assert_eq!(f.dof, 2);
    let g = f.gait.clone().expect("the gait");
    // Second route: the hand-written compass at the same slope (its q2 is the swing link's
    // angle minus π).
    let hand = find_gait_cold(&CompassParams::default(), &GaitOptions::default()).unwrap();
    assert!((g.period_s - hand.period_s).abs() < 1e-9, "{}", g.period_s);
    let want = orbitscope::systems::linkage::compass::to_linkage(&hand.fixed_point);
    for k in 0..4 {
        assert!(
            (g.fixed_point[k] - want[k]).abs() < 1e-9,
            "x*(0+)[{k}] {} vs {}",
            g.fixed_point[k],
            want[k]
        );
    }
    assert!((g.spectral_radius - hand.spectral_radius()).abs() < 1e-8);
    assert!(g.routes_distance < 1e-5, "routes {}", g.routes_distance);

    run_ticks(&mut s, 8.0 * g.period_s + 0.05);
    let f = frame(&mut s);
    assert_eq!(f.strikes, 8, "{:?}", s.snapshot().status);
    assert!(!f.stopped);
    // On the gait: every strike lands back on x*(0+) to the live tolerance's accuracy.
    assert!(
        f.distances.iter().all(|d| *d < 1e-7),
        "distances {:?}",
        f.distances
    );
    // The contact walked down the slope, one step length per strike, on the slope line.
    let step_m = 2.0 * (g.fixed_point[0] + f.slope_rad).sin();
    let along = f.contact[0].hypot(f.contact[1]);
    assert!((along - 8.0 * step_m).abs() < 1e-6, "{along} vs {step_m}");
    assert!((f.contact[1] + f.contact[0] * f.slope_rad.tan()).abs() < 1e-9);
}

#[test]
fn a_perturbation_decays_at_the_spectral_radius_and_step_stops_at_the_strike() {
    let mut s = session(COMPASS_LINKAGE);
    s.apply(Command::SetPerturbation {
        dx: vec![0.0, 0.05, 0.0, -0.05],
    });
    s.apply(Command::Reset);
    s.apply(Command::Play);
    let g = frame(&mut s).gait.unwrap();
    run_ticks(&mut s, 16.0 * g.period_s);
    let f = frame(&mut s);
    assert!(f.strikes >= 14 && !f.stopped, "{:?}", s.snapshot().status);
    let d = &f.distances;
    assert!(d[0] > 0.04, "the start is off the gait: {}", d[0]);
    // Third route of the multipliers: the measured contraction per strike over 8 strikes
    // after the transient, against ρ (a complex pair modulates single ratios).
    let measured = (d[12] / d[4]).powf(1.0 / 8.0);
    assert!(
        (measured - g.spectral_radius).abs() < 0.05,
        "contraction {measured} vs ρ {}",
        g.spectral_radius
    );

    // "step": stop just before the next strike, then apply it.
    s.apply(Command::Reset);
    s.apply(Command::StepOnce);
    let before = frame(&mut s);
    assert_eq!(before.strikes, 0);
    s.apply(Command::StepOnce);
    let after = frame(&mut s);
    assert_eq!(after.strikes, 1);
    assert!(after.history.last().unwrap().after_strike);
}

#[test]
fn the_slope_re_solves_the_gait_a_slow_wheel_stands_and_a_kicked_walker_falls() {
    let mut s = session(COMPASS_LINKAGE);
    s.apply(Command::SetSlope { slope_rad: 0.06 });
    let f = frame(&mut s);
    let g = f.gait.expect("a gait at 0.06 rad");
    let hand = find_gait_cold(
        &CompassParams {
            slope_rad: 0.06,
            ..CompassParams::default()
        },
        &GaitOptions::default(),
    )
    .unwrap();
    assert!((g.period_s - hand.period_s).abs() < 1e-9);
    assert_eq!(f.slope_rad, 0.06);

    // The wheel: the rolling gait's closed form, then a start too slow to roll over the next
    // spoke: it rocks back onto the previous spoke, strike after strike, and stands.
    s.apply(Command::SetScenario(RIMLESS_WHEEL));
    let f = frame(&mut s);
    assert_eq!(f.dof, 1);
    assert_eq!(f.shapes.len(), 7, "the other spokes are drawn");
    let w = RimlessWheel::default();
    let g = f.gait.expect("the rolling gait");
    assert!((g.fixed_point[1] + w.rolling_rate_rad_s()).abs() < 1e-9);
    let c2 = (2.0 * w.half_angle_rad()).cos().powi(2);
    assert!((g.multipliers[0][0] - c2).abs() < 1e-9);
    s.apply(Command::SetPerturbation { dx: vec![0.0, 0.3] });
    s.apply(Command::Reset);
    s.apply(Command::Play);
    run_ticks(&mut s, 4.0);
    let snap = s.snapshot();
    let f = frame(&mut s);
    assert!(f.stopped && f.at_rest, "{:?}", snap.status);
    assert!(f.other_strikes >= 2, "it rocked back: {}", f.other_strikes);
    assert_eq!(snap.status.level, StatusLevel::Info);
    assert!(
        snap.status.text.contains("came to rest") && snap.status.text.contains("standing"),
        "status: {}",
        snap.status.text
    );
    // At rest on two spokes: the stance spoke at ±α from the slope normal, still.
    let a = w.half_angle_rad();
    let tilt = f.state[0] + w.slope_rad;
    assert!(
        (tilt.abs() - a).abs() < 1e-3,
        "stance spoke {tilt} rad from the normal, α = {a}"
    );
    assert!(f.state[1].abs() < 1e-3, "rate {}", f.state[1]);
    // It does not run on after coming to rest.
    let t = snap.t_s;
    run_ticks(&mut s, 0.5);
    assert_eq!(s.snapshot().t_s, t);

    // The compass linkage kicked hard falls, and says so.
    s.apply(Command::SetScenario(COMPASS_LINKAGE));
    s.apply(Command::Play);
    s.apply(Command::Kick {
        dx: vec![0.0, 1.5, 0.0, 0.0],
    });
    run_ticks(&mut s, 3.0);
    let snap = s.snapshot();
    assert!(frame(&mut s).stopped);
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(
        snap.status.text.contains("fell"),
        "status: {}",
        snap.status.text
    );
}

#[test]
fn a_users_linkage_file_opens_and_the_menu_switches_between_linkages() {
    let dir = std::env::temp_dir().join(format!("orbitscope-linkage-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("my-wheel.toml");
    let text = orbitscope::scenario::builtin_text("rimless-wheel")
        .unwrap()
        .replace("kind = \"rimless-wheel\"", "kind = \"linkage\"")
        .replace("slope_rad = 0.08", "slope_rad = 0.1");
    std::fs::write(&path, text).unwrap();
    let sc = orbitscope::scenario::load(path.to_str().unwrap()).unwrap();
    assert_eq!(sc.kind, FILE);
    assert_eq!(orbitscope::registry::system_of(sc.kind), "linkage");
    let mut s = Session::new(sc.session_config(true));
    let f = frame(&mut s);
    assert_eq!((f.dof, f.source.as_str(), f.slope_rad), (1, "linkage", 0.1));
    let w = RimlessWheel {
        slope_rad: 0.1,
        ..RimlessWheel::default()
    };
    assert!((f.gait.unwrap().fixed_point[1] + w.rolling_rate_rad_s()).abs() < 1e-9);
    run_ticks(&mut s, 3.0);
    assert!(frame(&mut s).strikes >= 2);

    // The menu: the compass linkage (two links), then the built-in wheel at its own slope.
    s.apply(Command::SetScenario(COMPASS_LINKAGE));
    assert_eq!(frame(&mut s).dof, 2);
    s.apply(Command::SetScenario(RIMLESS_WHEEL));
    let f = frame(&mut s);
    assert_eq!((f.dof, f.slope_rad), (1, 0.08));
    // And back to the compass and to the linkage.
    s.apply(Command::SetScenario(orbitscope::systems::compass::PASSIVE));
    assert!(s.snapshot().frame::<LinkageFrame>().is_none());
    s.apply(Command::SetScenario(RIMLESS_WHEEL));
    assert_eq!(frame(&mut s).dof, 1);
    // A pick from the menu starts from the scenario's own file: the built-in wheel's slope
    // changed here is back to its file's, and the user's file keeps its own.
    s.apply(Command::SetSlope { slope_rad: 0.09 });
    assert_eq!(frame(&mut s).slope_rad, 0.09);
    s.apply(Command::SetScenario(FILE));
    assert_eq!(frame(&mut s).slope_rad, 0.1);
    s.apply(Command::SetScenario(orbitscope::systems::compass::PASSIVE));
    s.apply(Command::SetScenario(RIMLESS_WHEEL));
    assert_eq!(frame(&mut s).slope_rad, 0.08);
    s.apply(Command::SetScenario(FILE));
    let f = frame(&mut s);
    assert_eq!((f.source.as_str(), f.slope_rad), ("linkage", 0.1));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn the_rendered_mechanism_is_where_its_links_are() {
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut s = session(COMPASS_LINKAGE);
    // Early in the step: the legs apart (they cross at mid-stance).
    run_ticks(&mut s, 0.1);
    let snap = s.snapshot();
    let f = snap.frame::<LinkageFrame>().unwrap().clone();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(COMPASS_LINKAGE, 1.0);
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    assert_eq!(views.len(), 5);
    assert_eq!(views[0].rect, layout.mechanism);
    let near = |x: f32, y: f32, c: [u8; 3]| {
        (-2..=2).any(|dx| {
            (-2..=2).any(|dy| {
                let p = common::pixel(&rgba, W, x + dx as f32, y + dy as f32);
                (0..3).all(|i| (p[i] as i32 - c[i] as i32).abs() <= 30)
            })
        })
    };
    // Each link's colour three quarters of the way along it (clear of the mass discs and of
    // the other link).
    for (k, l) in f.links.iter().enumerate() {
        let p = [
            0.25 * l.base[0] + 0.75 * l.tip[0],
            0.25 * l.base[1] + 0.75 * l.tip[1],
        ];
        let (x, y) = project_to_px(&views[0], Vec3::new(p[0] as f32, p[1] as f32, 0.0)).unwrap();
        assert!(
            near(x, y, common::rgb(LINK_COLORS[k])),
            "link {k} ({}) not drawn at ({x}, {y})",
            l.name
        );
    }
    // The phase portrait's current markers (black) at each link's (q − kπ, q̇).
    for k in 0..f.dof {
        let q = (f.state[2 * k] - f.angle_offsets_rad[k]) as f32;
        let (x, y) =
            project_to_px(&views[1], Vec3::new(q, f.state[2 * k + 1] as f32, 0.0)).unwrap();
        assert!(near(x, y, [10, 10, 10]), "link {k}'s marker");
    }
    // The multipliers' red discs where the gait puts them.
    let g = f.gait.unwrap();
    for m in &g.multipliers {
        let (x, y) = project_to_px(&views[3], Vec3::new(m[0] as f32, m[1] as f32, 0.0)).unwrap();
        assert!(
            near(
                x,
                y,
                common::rgb(orbitscope::render::scene::palette::MULTIPLIER)
            ) || near(x, y, common::rgb(orbitscope::render::scene::palette::FIELD)),
            "multiplier {m:?}"
        );
    }
}

/// The wheel's basin in the session (issue 15: the rolling and standing fixed points and the
/// basin between them, in the app): what `orbitscope basin linkage` computes, drawn bottom
/// right with the gait's cross at the post-strike state.
#[test]
fn the_wheels_basin_in_the_session_is_the_command_lines_and_is_drawn() {
    use orbitscope::render::scene::{BASIN_PICTURE, basin_box};
    use orbitscope::systems::linkage::basin::{basin, basin_plane};
    let mut s = session(RIMLESS_WHEEL);
    s.apply(Command::ComputeBasin { grid: 16 });
    assert!(s.snapshot().basin_pending);
    s.finish_jobs();
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    let live = snap.basin.clone().expect("a basin");
    let f = frame(&mut s);
    // Second route: the library's basin from a cold gait, on the same plane.
    let sc = orbitscope::systems::linkage::scenario::load("rimless-wheel").unwrap();
    let opts = orbitscope::methods::poincare::ReturnOptions {
        sim: orbitscope::dynamics::SimOptions::with_tol(1e-12),
        max_time_s: 20.0,
    };
    let (g, sys, section) =
        orbitscope::systems::linkage::gait::scenario_gait::<1, 2, 1>(&sc, None, &opts).unwrap();
    let gv = f.gait.unwrap();
    let plane = basin_plane(1, &gv.fixed_point, &gv.cycle, None);
    let fates = basin::<1, 2, 1>(
        &sys,
        &section,
        &g.fixed_point,
        &plane,
        16,
        30,
        1e-6,
        &orbitscope::methods::poincare::ReturnOptions {
            sim: orbitscope::dynamics::SimOptions::with_tol(orbitscope::systems::linkage::LIVE_TOL),
            max_time_s: 5.0 * gv.period_s,
        },
    );
    assert_eq!(live.counts, fates.counts());
    let [c, other, fell, _] = live.counts;
    assert!(c > 50 && other > 50 && fell == 0, "{:?}", live.counts);
    assert!((live.target[0] - gv.fixed_point[0]).abs() < 1e-12);

    // Drawn: the bottom-right view is the basin, with a cell of each class where it lies.
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(RIMLESS_WHEEL, 1.0);
    model.scene.picture = Some(BASIN_PICTURE);
    model.scene.layers.legends = false;
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    assert_eq!(views[4].frame, Some(layout.reduced));
    let [x0, x1, y0, y1] = basin_box(&live);
    let rows = live.cells.len();
    let cols = live.cells[0].len();
    let mut checked = 0;
    for (r, row) in live.cells.iter().enumerate().step_by(5) {
        for (k, &class) in row.iter().enumerate().step_by(5) {
            let x = x0 + (k as f32 + 0.5) * (x1 - x0) / cols as f32;
            let y = y0 + (r as f32 + 0.5) * (y1 - y0) / rows as f32;
            // (Not under the gait's cross.)
            let (tx, ty) = (live.target[0] as f32, live.target[1] as f32);
            if (x - tx).abs() < 0.05 * (x1 - x0) && (y - ty).abs() < 0.05 * (y1 - y0) {
                continue;
            }
            let (px, py) = project_to_px(&views[4], Vec3::new(x, y, 0.0)).unwrap();
            if common::on_grid_line(&views[4], px, py) {
                continue;
            }
            let want = common::rgb(orbitscope::render::scene::palette::BASIN[class as usize]);
            let got = common::pixel(&rgba, W, px, py);
            assert!(
                (0..3).all(|i| (got[i] as i32 - want[i] as i32).abs() <= 12),
                "cell ({r}, {k}) class {class}: {got:?} vs {want:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 9);
}

mod fuzz {
    use super::*;
    use proptest::prelude::*;

    /// A random byte edit of a built-in linkage file.
    fn edit(name: &str, pos: usize, len: usize, junk: &str) -> String {
        let mut text = orbitscope::scenario::builtin_text(name)
            .unwrap()
            .to_string();
        let p = pos.min(text.len());
        let p = (0..=p)
            .rev()
            .find(|i| text.is_char_boundary(*i))
            .unwrap_or(0);
        let end = (p + len).min(text.len());
        let end = (end..=text.len())
            .find(|i| text.is_char_boundary(*i))
            .unwrap_or(text.len());
        text.replace_range(p..end, junk);
        text
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 200, ..ProptestConfig::default() })]

        /// Random edits of the linkage files: an error naming the file and line, or a linkage
        /// that validates — never a panic.
        #[test]
        fn edited_linkage_files_never_panic(
            wheel in any::<bool>(),
            pos in 0usize..3000,
            len in 0usize..10,
            junk in "[ -~\\n]{0,10}",
        ) {
            let name = if wheel { "rimless-wheel" } else { "compass-linkage" };
            match orbitscope::scenario::parse("fuzz.toml", &edit(name, pos, len, &junk)) {
                Ok(s) => {
                    let c: orbitscope::systems::linkage::LinkageConfig = s.config();
                    if let Some((_, d)) = c.files.first() {
                        prop_assert!(d.linkage.validate().is_ok());
                    }
                }
                Err(e) => prop_assert!(e.to_string().starts_with("fuzz.toml"), "{}", e),
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

        /// Random slopes and perturbations of the live linkages: the session starts, runs,
        /// steps and resets without a panic; a failure is a stopped run with an error or a
        /// rest, never a NaN state shown as running.
        #[test]
        fn live_linkages_survive_random_slopes_and_kicks(
            wheel in any::<bool>(),
            slope_deg in -30.0f64..30.0,
            kick in prop::collection::vec(-1.0f64..1.0, 4),
        ) {
            let scenario = if wheel { RIMLESS_WHEEL } else { COMPASS_LINKAGE };
            let mut s = session(scenario);
            s.apply(Command::SetSlope { slope_rad: slope_deg.to_radians() });
            let n = frame(&mut s).state_dim();
            s.apply(Command::Kick { dx: kick[..n].to_vec() });
            s.apply(Command::Play);
            run_ticks(&mut s, 1.5);
            s.apply(Command::StepOnce);
            s.apply(Command::Reset);
            run_ticks(&mut s, 0.5);
            let f = frame(&mut s);
            let finite = f.state[..n].iter().all(|v| v.is_finite());
            prop_assert!(finite || f.stopped, "{:?} running with {:?}", s.snapshot().status, f.state);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

        /// The torso biped and the kneed walker under random slopes, kicks, pushes, the LQR
        /// switch and weights: no panic, and a failure is a stopped run with an error, never a
        /// NaN state shown as running.
        #[test]
        fn the_torso_biped_and_the_kneed_walker_survive_random_commands(
            kneed in any::<bool>(),
            slope_deg in -5.0f64..5.0,
            kick in prop::collection::vec(-1.0f64..1.0, 6),
            push in prop::collection::vec(-40.0f64..40.0, 2),
            lqr_off in any::<bool>(),
            q_i in 0.01f64..1000.0,
        ) {
            let scenario = if kneed {
                orbitscope::systems::kneed::KNEED_WALKER
            } else {
                orbitscope::systems::linkage::TORSO_BIPED
            };
            let mut s = session(scenario);
            s.apply(Command::Play);
            run_ticks(&mut s, 0.3);
            s.apply(Command::Kick { dx: kick.iter().map(|v| 0.2 * v).collect() });
            s.apply(Command::Push { impulse_ns: [push[0], push[1]] });
            s.apply(Command::SetController(!lqr_off));
            s.apply(Command::SetGains { q: vec![q_i, 100.0, 100.0, 1.0, 1.0], r: vec![0.01, 0.01] });
            run_ticks(&mut s, 1.0);
            s.apply(Command::StepOnce);
            s.apply(Command::SetSlope { slope_rad: slope_deg.to_radians() });
            s.apply(Command::Reset);
            s.apply(Command::Play);
            run_ticks(&mut s, 0.5);
            let f = frame(&mut s);
            let finite = f.state[..6].iter().all(|v| v.is_finite());
            prop_assert!(finite || f.stopped, "{:?} running with {:?}", s.snapshot().status, f.state);
        }
    }
}
