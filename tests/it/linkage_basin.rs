//! Basins of linkage gaits (issue 15): the rimless wheel's rolling and standing fixed points
//! and the boundary between them on its post-strike section, against the closed form of the
//! least rate that vaults the hub over the new foot; the compass linkage's basin against the
//! hand-written compass's, cell by cell; the command's picture and its errors.

use nalgebra::Vector2;
use orbitscope::dynamics::SimOptions;
use orbitscope::methods::basin::Fate;
use orbitscope::methods::poincare::{ReturnOptions, Section};
use orbitscope::systems::compass::basin::{BasinOptions, basin as compass_basin};
use orbitscope::systems::compass::model::CompassParams;
use orbitscope::systems::linkage::basin::{BasinPlane, basin, classify_state};
use orbitscope::systems::linkage::gait::scenario_gait;
use orbitscope::systems::linkage::rimless::RimlessWheel;
use orbitscope::systems::linkage::scenario::load;
use std::process::Command;

fn opts(max_time_s: f64) -> ReturnOptions {
    ReturnOptions {
        sim: SimOptions::with_tol(1e-10),
        max_time_s,
    }
}

#[test]
fn the_wheel_rolls_above_the_vaulting_rate_and_comes_to_rest_below_it() {
    let sc = load("rimless-wheel").unwrap();
    let (g, sys, section) = scenario_gait::<1, 2, 1>(&sc, None, &opts(20.0)).unwrap();
    let z_star = section.coords(&g.fixed_point);
    let w = RimlessWheel::default();
    let q = w.post_strike_angle_rad();
    assert!((g.fixed_point[0] - q).abs() < 1e-12);
    // Both fixed points exist on this slope: the rolling rate exceeds the vaulting one.
    let (omega, omega_min) = (w.rolling_rate_rad_s(), w.min_rolling_rate_rad_s());
    assert!(omega > omega_min, "{omega} vs {omega_min}");
    let fate = |rate: f64| {
        classify_state(
            &sys,
            &section,
            &z_star,
            &Vector2::new(q, -rate),
            60,
            1e-6,
            &opts(5.0),
        )
    };
    // Just faster than √(2 (g/l)(1 − cos(α − γ))): over the top, then rolling.
    assert!(
        matches!(fate(omega_min * (1.0 + 1e-4)), Fate::Converged(_)),
        "{:?}",
        fate(omega_min * (1.0 + 1e-4))
    );
    assert!(matches!(fate(2.0 * omega), Fate::Converged(_)));
    // Just slower: it rocks back onto the previous spoke and settles standing.
    for r in [omega_min * (1.0 - 1e-4), 0.5 * omega_min, 0.0] {
        assert!(matches!(fate(r), Fate::Rest(_)), "rate {r}: {:?}", fate(r));
    }
}

#[test]
fn the_compass_linkage_basin_is_the_hand_written_compass_basin() {
    let grid = 16;
    let p = CompassParams::default();
    let hand = compass_basin(
        &p,
        &BasinOptions {
            grid,
            ..BasinOptions::default()
        },
    )
    .unwrap();
    let sc = load("compass-linkage").unwrap();
    let (g, sys, section) = scenario_gait::<2, 4, 3>(&sc, None, &opts(20.0)).unwrap();
    // The same slice: the linkage's section coordinates are the compass's (q1, q̇1, q̇2).
    let plane = BasinPlane::Section {
        axes: [1, 2],
        half_range: [0.4, 1.5],
    };
    let linkage = basin::<2, 4, 3>(
        &sys,
        &section,
        &g.fixed_point,
        &plane,
        grid,
        50,
        1e-6,
        &opts(3.0),
    );
    assert_eq!(linkage.x_offsets, hand.dq1);
    assert_eq!(linkage.y_offsets, hand.dq2);
    let mut same_class = 0;
    for (a, b) in linkage
        .fates
        .iter()
        .flatten()
        .zip(hand.fates.iter().flatten())
    {
        match (a, b) {
            // Steps to converge within one (a start that reaches 1e-6 right at a strike).
            (Fate::Converged(i), Fate::Converged(j)) => {
                assert!(i.abs_diff(*j) <= 1, "{a:?} vs {b:?}");
                same_class += 1;
            }
            (Fate::Fell(i), Fate::Fell(j)) => {
                assert!(i.abs_diff(*j) <= 1, "{a:?} vs {b:?}");
                same_class += 1;
            }
            _ => {}
        }
    }
    assert_eq!(same_class, grid * grid, "every cell has the same fate");
    let converged = hand
        .fates
        .iter()
        .flatten()
        .filter(|f| matches!(f, Fate::Converged(_)))
        .count();
    assert!(
        converged > 20 && converged < grid * grid - 20,
        "{converged}"
    );
}

#[test]
fn basin_linkage_writes_the_wheels_picture_and_refuses_bad_options() {
    let dir = std::env::temp_dir().join(format!("orbitscope-lbasin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("wheel.png");
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(["basin", "--scenario", "rimless-wheel", "--grid", "24"])
        .args(["--max-steps", "30", "--json", "--png"])
        .arg(&png)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let c = &v["counts"];
    let n = |k: &str| c[k].as_u64().unwrap();
    assert_eq!(
        n("converged") + n("other_attractor") + n("fell") + n("undecided"),
        24 * 24
    );
    // Rolling and standing both, nothing falls (the backward spoke catches every rock-back).
    assert!(n("converged") > 100 && n("other_attractor") > 100, "{c}");
    assert_eq!(n("fell"), 0, "{c}");
    let fates = v["fates"].as_array().unwrap();
    assert!(
        fates
            .iter()
            .flat_map(|r| r.as_array().unwrap())
            .any(|f| f[0] == "rest")
    );
    // The axes are the stance's angle and rate, the post-strike angle at the right edge.
    let x = v["x_offsets"].as_array().unwrap();
    let w = RimlessWheel::default();
    assert!((x[x.len() - 1].as_f64().unwrap() - w.post_strike_angle_rad()).abs() < 1e-12);
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let reader = decoder.read_info().expect("a PNG");
    assert_eq!((reader.info().width, reader.info().height), (1100, 800));
    std::fs::remove_dir_all(&dir).ok();

    let run = |args: &[&str]| {
        let o = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .args(args)
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (code, err) = run(&["basin", "linkage", "--grid", "0"]);
    assert_eq!(code, Some(2), "a usage error");
    assert!(err.contains("0 is not in 1..=1024"), "{err}");
    let (code, err) = run(&["basin", "linkage", "--half-range", "0.4"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("--half-range must be two numbers"), "{err}");
}
