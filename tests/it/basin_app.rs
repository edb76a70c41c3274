//! The basin in the app: the session computes, on a thread of its own, what `orbitscope basin`
//! computes (the walker's slice of Γ+, the devil stick's closed loop on φ = 0), refuses what it
//! cannot, and the bottom-right view draws each cell's class where the data put it.

use crate::common;

use glam::Vec3;
use orbitscope::app::OffscreenApp;
use orbitscope::app::ui::UiModel;
use orbitscope::methods::basin::{BasinPicture, Slice, SliceFates};
use orbitscope::render::draw::project_to_px;
use orbitscope::render::scene::{basin_box, palette};
use orbitscope::seam::{Command, SessionConfig, StatusLevel};
use orbitscope::shell::Session;
use orbitscope::systems::compass::basin::{BasinOptions, FATE_WORDS, basin};
use orbitscope::systems::compass::model::CompassParams;
use orbitscope::systems::devil_stick::control::{closed_loop_basin, design};
use orbitscope::systems::devil_stick::scenario::StickScenario;

#[test]
fn the_walkers_basin_in_the_session_is_the_command_lines() {
    let mut s = Session::new(SessionConfig::default());
    s.apply(Command::ComputeBasin { grid: 12 });
    assert!(s.snapshot().basin_pending);
    s.finish_jobs();
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Info, "{:?}", snap.status);
    assert!(
        snap.status.text.contains("basin of the gait"),
        "{}",
        snap.status.text
    );
    let live = snap.basin.clone().expect("a basin");
    // Second route: the command line's computation from a cold gait at the same slope.
    let b = basin(
        &CompassParams::default(),
        &BasinOptions {
            grid: 12,
            ..BasinOptions::default()
        },
    )
    .unwrap();
    let direct = BasinPicture::new(
        &SliceFates {
            x_offsets: b.dq1.clone(),
            y_offsets: b.dq2.clone(),
            fates: b.fates.clone(),
        },
        live.x_label.clone(),
        live.y_label.clone(),
        FATE_WORDS,
        0.0,
    );
    assert_eq!(live.cells, direct.cells);
    assert_eq!(live.counts, direct.counts);
    assert_eq!(live.names, direct.names);
    assert_eq!(live.x_range, [-0.4, 0.4]);
    // Refused: a grid out of range, and the toy (no basin in its app: its section has one
    // coordinate), each with its reason.
    s.apply(Command::ComputeBasin { grid: 1 });
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(snap.status.text.contains("2..=256"), "{}", snap.status.text);
    s.apply(Command::SetScenario(orbitscope::systems::toy::SCENARIO));
    s.apply(Command::ComputeBasin { grid: 8 });
    let snap = s.snapshot();
    assert_eq!(snap.status.level, StatusLevel::Error);
    assert!(
        snap.status.text.starts_with("basin not computed: "),
        "{}",
        snap.status.text
    );
    assert!(snap.basin.is_none() && !snap.basin_pending);
}

#[test]
fn the_sticks_basin_in_the_session_is_its_closed_loops() {
    let mut s = Session::new(SessionConfig {
        scenario: orbitscope::systems::devil_stick::SCENARIO,
        playing: false,
        ..SessionConfig::default()
    });
    s.finish_jobs();
    s.apply(Command::ComputeBasin { grid: 7 });
    s.finish_jobs();
    let snap = s.snapshot();
    let live = snap.basin.clone().expect("a basin");
    let sc = StickScenario::default();
    let ctrl = design(&sc.params, &sc.spec, sc.weights).unwrap();
    let direct = closed_loop_basin(
        &ctrl,
        &Slice {
            axes: [4, 1],
            half_range: [1.5, 0.3],
            grid: 7,
        },
        50,
        1e-6,
    );
    assert_eq!(live.counts, direct.counts());
    assert!(
        live.counts[0] > 0 && live.counts[2] > 0,
        "{:?}",
        live.counts
    );
}

#[test]
fn the_basin_view_colours_each_cell_by_its_class() {
    const W: u32 = 1280;
    const H: u32 = 720;
    let mut s = Session::new(SessionConfig {
        playing: false,
        ..SessionConfig::default()
    });
    s.apply(Command::ComputeBasin { grid: 16 });
    s.finish_jobs();
    let snap = s.snapshot();
    let b = snap.basin.clone().unwrap();
    let mut app = OffscreenApp::new([W, H]).expect("a GPU adapter (lavapipe in CI)");
    let mut model = UiModel::new(orbitscope::systems::compass::PASSIVE, 1.0);
    model.scene.picture = Some(orbitscope::render::scene::BASIN_PICTURE);
    // The legend (a corner of the cells) is checked elsewhere.
    model.scene.layers.legends = false;
    let (rgba, layout) = app.render(&mut model, &snap, snap.t_s).expect("render");
    let views = app.draw_list().viewports.clone();
    let v = &views[4];
    assert_eq!(v.frame, Some(layout.reduced));
    let [x0, x1, y0, y1] = basin_box(&b);
    let (rows, cols) = (b.cells.len(), b.cells[0].len());
    let mut checked = 0;
    for r in (0..rows).step_by(3) {
        for c in (0..cols).step_by(3) {
            // The cell's centre, away from the cross at the origin.
            let x = x0 + (c as f32 + 0.5) * (x1 - x0) / cols as f32;
            let y = y0 + (r as f32 + 0.5) * (y1 - y0) / rows as f32;
            if x.abs() < 0.1 * (x1 - x0) && y.abs() < 0.1 * (y1 - y0) {
                continue;
            }
            let (px, py) = project_to_px(v, Vec3::new(x, y, 0.0)).unwrap();
            // The grid lines at the ticks run over the cells.
            if common::on_grid_line(v, px.round(), py.round()) {
                continue;
            }
            let got = common::pixel(&rgba, W, px.round(), py.round());
            let want = common::rgb(palette::BASIN[b.cells[r][c] as usize]);
            assert!(
                (0..3).all(|k| (got[k] as i32 - want[k] as i32).abs() <= 3),
                "cell ({r}, {c}) class {}: {got:?} vs {want:?}",
                b.cells[r][c]
            );
            checked += 1;
        }
    }
    assert!(checked >= 20, "{checked} cells checked");
}

/// The app's basin of every return map the app draws one of — the kneed walker's gait, the
/// planned compass's cycle, the limp's — is what `orbitscope basin --scenario NAME` classifies
/// there (the same slice, the same budget), cell for cell: the live cycle is the command line's.
#[test]
fn the_kneed_and_planned_app_basins_are_the_command_lines() {
    use orbitscope::systems::{kneed, planned};
    for (scenario, grid, returns) in [
        (
            kneed::KNEED_WALKER,
            6,
            orbitscope::systems::linkage::APP_BASIN_STRIKES,
        ),
        (planned::ONE_JUMP, 4, 50),
        (planned::TWO_JUMPS, 3, 50),
    ] {
        let name = scenario.name();
        let mut s = Session::new(SessionConfig {
            scenario,
            playing: false,
            ..SessionConfig::default()
        });
        s.finish_jobs();
        s.apply(Command::ComputeBasin { grid });
        assert!(s.snapshot().basin_pending, "{name}");
        s.finish_jobs();
        let snap = s.snapshot();
        assert_eq!(
            snap.status.level,
            StatusLevel::Info,
            "{name}: {:?}",
            snap.status
        );
        let live = snap.basin.clone().expect("a basin");
        let (grid_s, returns_s) = (grid.to_string(), returns.to_string());
        let (code, out, err) = common::orbitscope(&[
            "basin",
            "--scenario",
            name,
            "--grid",
            &grid_s,
            "--max-steps",
            &returns_s,
            "--json",
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let kind = |f: &serde_json::Value| match f[0].as_str().unwrap() {
            "converged" => 0,
            "other" | "periodic" | "rest" => 1,
            "fell" => 2,
            _ => 3,
        };
        let cli: Vec<Vec<u8>> = v["fates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|row| row.as_array().unwrap().iter().map(kind).collect())
            .collect();
        let app: Vec<Vec<u8>> = live
            .cells
            .iter()
            .map(|row| {
                row.iter()
                    .map(|&c| match c {
                        0..=2 => 0,
                        3 => 1,
                        4 | 5 => 2,
                        _ => 3,
                    })
                    .collect()
            })
            .collect();
        assert_eq!(app, cli, "{name}");
        let c = &v["counts"];
        assert_eq!(
            live.counts,
            ["converged", "other_attractor", "fell", "undecided"]
                .map(|k| c[k].as_u64().unwrap() as usize),
            "{name}"
        );
        // Both kinds of start occur: the slice is not all one fate.
        assert!(
            live.counts[0] > 0 && live.counts[2] > 0,
            "{name}: {:?}",
            live.counts
        );
        assert_eq!(
            [live.x_range, live.y_range],
            [0, 1].map(|k| {
                let o = v[["x_offsets", "y_offsets"][k]].as_array().unwrap();
                [o[0].as_f64().unwrap(), o[o.len() - 1].as_f64().unwrap()]
            }),
            "{name}"
        );
    }
}
