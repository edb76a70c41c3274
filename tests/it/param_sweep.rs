//! `orbitscope sweep --scenario NAME --param NAME=FROM:TO:N`: every value solved as `analyze`
//! solves it, the located crossings where the systems' own continuations and the literature put
//! them, the planned systems re-planned along the range, and bad input refused in one line
//! before any work.

use crate::common::orbitscope;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = orbitscope(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

/// Multipliers as (re, im) pairs, by decreasing modulus and then imaginary part (a complex
/// pair's order is not the same in every report).
fn sorted(v: &serde_json::Value) -> Vec<[f64; 2]> {
    let mut m: Vec<[f64; 2]> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
        .collect();
    m.sort_by(|a, b| {
        b[0].hypot(b[1])
            .total_cmp(&a[0].hypot(a[1]))
            .then(b[1].total_cmp(&a[1]))
    });
    m
}

fn assert_close(a: &[[f64; 2]], b: &[[f64; 2]], tol: f64, what: &str) {
    assert_eq!(a.len(), b.len(), "{what}: {a:?} vs {b:?}");
    for (x, y) in a.iter().zip(b) {
        let d = (x[0] - y[0]).hypot(x[1] - y[1]);
        assert!(d < tol, "{what}: {a:?} vs {b:?}");
    }
}

fn crossings(v: &serde_json::Value, kind: &str) -> Vec<f64> {
    v["crossings"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|c| c["kind"] == kind)
        .map(|c| c["at"].as_f64().unwrap())
        .collect()
}

/// The compass over its slope: each value is the cycle `analyze` finds at that slope (period
/// and multipliers), and the period doubling lies where the compass's own pseudo-arclength
/// continuation (`sweep compass --slope-deg`) locates it.
#[test]
fn each_value_is_the_cycle_analyze_finds_and_the_crossing_is_the_continuations() {
    let v = json(&[
        "sweep",
        "--scenario",
        "compass",
        "--param",
        "walker.slope_rad=0.07:0.08:3",
        "--json",
    ]);
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 3);
    for p in points {
        let slope = p["value"].as_f64().unwrap();
        let a = json(&[
            "analyze",
            "--scenario",
            "compass",
            "--slope-rad",
            &slope.to_string(),
            "--json",
        ]);
        let c = &p["cycle"];
        let dt = (c["period_s"].as_f64().unwrap() - a["period_s"].as_f64().unwrap()).abs();
        assert!(dt < 1e-12, "slope {slope}: period differs by {dt}");
        assert_close(
            &sorted(&c["multipliers"]),
            &sorted(&a["multipliers"]),
            1e-9,
            &format!("slope {slope}"),
        );
        assert_eq!(c["unphysical"], serde_json::json!([]), "{c}");
    }
    let ours = crossings(&v, "period doubling");
    assert_eq!(ours.len(), 1, "{}", v["crossings"]);
    let own = json(&[
        "sweep",
        "compass",
        "--slope-deg",
        "4:4.6:4",
        "--max-period",
        "1",
        "--json",
    ]);
    let theirs: Vec<f64> = own["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "period doubling")
        .map(|b| b["slope_rad"].as_f64().unwrap())
        .collect();
    assert_eq!(theirs.len(), 1);
    assert!(
        (ours[0] - theirs[0]).abs() < 1e-8,
        "bisection {} vs continuation {}",
        ours[0],
        theirs[0]
    );
    // The leading multiplier there is −1.
    let c = &v["crossings"][0];
    assert!(
        (c["leading"][0].as_f64().unwrap() + 1.0).abs() < 1e-6,
        "{c}"
    );
}

/// Garcia et al.'s simplest walker: its period-one gait is stable up to γ = 0.0151 (the paper);
/// the sweep over `linkage.slope_rad` puts the period doubling there, where the linkage's own
/// continuation does too.
#[test]
fn the_simplest_walker_doubles_its_period_where_the_paper_and_the_continuation_say() {
    let v = json(&[
        "sweep",
        "--scenario",
        "simplest-walker",
        "--param",
        "linkage.slope_rad=0.012:0.018:4",
        "--json",
    ]);
    let ours = crossings(&v, "period doubling");
    assert_eq!(ours.len(), 1, "{}", v["crossings"]);
    assert!((ours[0] - 0.0151).abs() < 1e-4, "{ours:?}");
    let own = json(&[
        "sweep",
        "--scenario",
        "simplest-walker",
        "--slope-deg",
        "0.7:1.0:7",
        "--max-period",
        "1",
        "--json",
    ]);
    let theirs: Vec<f64> = own["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "period doubling")
        .map(|b| b["slope_rad"].as_f64().unwrap())
        .collect();
    assert_eq!(theirs.len(), 1, "{}", own["bifurcations"]);
    assert!((ours[0] - theirs[0]).abs() < 1e-8, "{ours:?} vs {theirs:?}");
}

/// The planned systems are swept by planning again at each value: the devil stick over its
/// hand radius and the planned compass over its slope give, at the file's value, what
/// `analyze` reports (the stick's closed-loop return map, the planned compass's multipliers),
/// and where the planner finds no cycle the point says why and the edge is located.
#[test]
fn planned_cycles_are_planned_again_at_each_value() {
    let v = json(&[
        "sweep",
        "--scenario",
        "devil-stick",
        "--param",
        "stick.hand_radius_m=0.01:0.03:2",
        "--json",
    ]);
    let a = json(&["analyze", "--scenario", "devil-stick", "--json"]);
    let p = &v["points"][0];
    assert_eq!(p["value"], 0.01);
    assert_close(
        &sorted(&p["cycle"]["multipliers"]),
        &sorted(&a["return_map"]["variational"]),
        1e-9,
        "stick",
    );
    let dt = (p["cycle"]["period_s"].as_f64().unwrap() - a["period_s"].as_f64().unwrap()).abs();
    assert!(dt < 1e-12, "{dt}");
    assert_eq!(p["cycle"]["unphysical"], serde_json::json!([]));
    let lost = &v["points"][1];
    assert!(lost["cycle"].is_null(), "{lost}");
    assert!(
        lost["error"].as_str().unwrap().contains("no shape tried"),
        "{lost}"
    );
    let edge = crossings(&v, "cycle lost");
    assert_eq!(edge.len(), 1);
    assert!(0.01 < edge[0] && edge[0] < 0.03, "{edge:?}");

    let v = json(&[
        "sweep",
        "--scenario",
        "compass-planned",
        "--param",
        "walker.slope_rad=0.05:0.06:2",
        "--json",
    ]);
    let a = json(&["analyze", "--scenario", "compass-planned", "--json"]);
    let p = &v["points"][0]["cycle"];
    assert_close(
        &sorted(&p["multipliers"]),
        &sorted(&a["multipliers"]),
        1e-9,
        "planned compass",
    );
    assert!(
        p["unphysical"].is_null(),
        "the planned compass's forces are not checked, and it says so"
    );
}

/// Bad input is one line on stderr before any work, and a CSV is written whole or not at all.
#[test]
fn a_bad_param_is_one_line_before_any_work() {
    let cases: [(&[&str], &str); 6] = [
        (
            &["--scenario", "compass", "--param", "walker.slope=0:1:3"],
            "walker.slope is not a parameter of compass scenarios (they have walker.slope_rad,",
        ),
        (
            &[
                "--scenario",
                "compass",
                "--param",
                "walker.slope_rad=0.05:2:3",
            ],
            "must be in (-pi/4, pi/4) rad",
        ),
        (
            &[
                "--scenario",
                "compass",
                "--param",
                "walker.slope_rad=0.05:0.06",
            ],
            "--param must look like NAME=FROM:TO:N",
        ),
        (
            &[
                "--scenario",
                "compass",
                "--param",
                "walker.slope_rad=0.05:0.05:3",
            ],
            "two different finite ends",
        ),
        (
            &[
                "--scenario",
                "compass",
                "--param",
                "walker.slope_rad=0.05:0.06:3",
                "--max-period",
                "2",
            ],
            "--max-period is not an option of a sweep over a named number",
        ),
        (
            &[
                "--scenario",
                "devil-stick",
                "--param",
                "walker.slope_rad=0.05:0.06:3",
            ],
            "walker.slope_rad is not a parameter of devil-stick scenarios (they have stick.mass_kg,",
        ),
    ];
    for (args, says) in cases {
        let mut all = vec!["sweep"];
        all.extend_from_slice(args);
        let started = std::time::Instant::now();
        let (code, out, err) = orbitscope(&all);
        assert_eq!(code, 1, "{all:?}: {out}{err}");
        assert!(err.contains(says), "{all:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(out.is_empty(), "{out}");
        assert!(started.elapsed().as_secs_f64() < 5.0);
    }
    // Without --param a system that follows its cycle only in a named number says how.
    let (code, _, err) = orbitscope(&["sweep", "--scenario", "devil-stick"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--param <NAME=FROM:TO:N>"), "{err}");
    let (code, _, err) = orbitscope(&["sweep", "--scenario", "torso-biped"]);
    assert_eq!(code, 1);
    assert!(err.contains("follow it with --param"), "{err}");
    // The CSV: one row per value; an unwritable path fails first and a file already there is
    // not touched by a failing run.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("sweep.csv");
    let (code, _, err) = orbitscope(&[
        "sweep",
        "--scenario",
        "compass",
        "--param",
        "walker.slope_rad=0.07:0.08:3",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 4, "{text}");
    assert!(rows[0].starts_with("walker.slope_rad,period_s,spectral_radius"));
    let (code, _, err) = orbitscope(&[
        "sweep",
        "--scenario",
        "compass",
        "--param",
        "walker.slope=0.07:0.08:3",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(std::fs::read_to_string(&csv).unwrap(), text);
    let (code, _, err) = orbitscope(&[
        "sweep",
        "--scenario",
        "compass",
        "--param",
        "walker.slope_rad=0.07:0.08:3",
        "--csv",
        "/no/such/dir/sweep.csv",
    ]);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
}
