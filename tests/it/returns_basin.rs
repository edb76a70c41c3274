//! The basin of any system's return map (`crate::verbs::basin::run_returns`), shown on the
//! planned compass: every classified start walked again by `simulate` (the app's live driver,
//! a second route) has the same fate at the same step, and two shards merge to the single
//! run's picture byte for byte.

use crate::common::orbitscope;

fn json(args: &[&str]) -> serde_json::Value {
    let (code, out, err) = orbitscope(args);
    assert_eq!(code, 0, "{args:?}: {err}");
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("{args:?}: {e}: {out}"))
}

#[test]
fn each_start_of_the_planned_compass_basin_walks_to_the_same_fate_in_simulate() {
    let b = json(&[
        "basin",
        "--scenario",
        "compass-planned",
        "--grid",
        "5",
        "--max-steps",
        "30",
        "--json",
    ]);
    let xs: Vec<f64> = serde_json::from_value(b["x_offsets"].clone()).unwrap();
    let ys: Vec<f64> = serde_json::from_value(b["y_offsets"].clone()).unwrap();
    assert_eq!((xs[0], xs[4], ys[0], ys[4]), (-0.5, 0.5, -2.0, 2.0));
    let mut checked = [0; 2];
    for (i, row) in b["fates"].as_array().unwrap().iter().enumerate() {
        for (j, fate) in row.as_array().unwrap().iter().enumerate() {
            let (kind, k) = (
                fate[0].as_str().unwrap(),
                fate[1].as_u64().unwrap() as usize,
            );
            let perturb = format!("dq1={},dq2={}", xs[j], ys[i]);
            let steps = k.max(1).to_string();
            let args = [
                "simulate",
                "--scenario",
                "compass-planned",
                "--steps",
                &steps,
                "--perturb",
                &perturb,
                "--json",
            ];
            let (code, out, err) = orbitscope(&args);
            match kind {
                "converged" if k == 0 => assert_eq!((i, j), (2, 2), "only z* itself"),
                "converged" => {
                    assert_eq!(code, 0, "{perturb}: {err}");
                    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
                    let d: Vec<f64> = v["impacts"]
                        .as_array()
                        .unwrap()
                        .iter()
                        .map(|x| x["distance_to_start"].as_f64().unwrap())
                        .collect();
                    assert_eq!(d.len(), k);
                    assert!(d[k - 1] <= 1e-6 * 1.01, "{perturb}: {d:?}");
                    assert!(k == 1 || d[k - 2] > 1e-6 * 0.99, "{perturb}: {d:?}");
                    checked[0] += 1;
                }
                "fell" => {
                    assert_eq!(code, 1, "{perturb} fell in the basin: {out}");
                    assert!(
                        err.contains(&format!("at step {k}:")),
                        "{perturb} fell at step {k} in the basin: {err}"
                    );
                    checked[1] += 1;
                }
                other => panic!("{perturb}: {other}"),
            }
        }
    }
    assert!(
        checked[0] >= 10 && checked[1] >= 3,
        "converged and fallen starts both checked: {checked:?}"
    );
}

#[test]
fn two_shards_of_a_planned_basin_merge_to_the_single_run_byte_for_byte() {
    // (The PNG and the CSV: every basin of a slice writes both.)
    let dir = tempfile::tempdir().unwrap();
    let path = |n: &str| dir.path().join(n).to_str().unwrap().to_string();
    let common = [
        "basin",
        "--scenario",
        "compass-limping",
        "--grid",
        "6",
        "--max-steps",
        "20",
    ];
    let mut one = common.to_vec();
    let single = path("single.png");
    let single_csv = path("single.csv");
    one.extend(["--png", &single, "--csv", &single_csv]);
    let (code, _, err) = orbitscope(&one);
    assert_eq!(code, 0, "{err}");
    let mut parts = Vec::new();
    for k in 1..=2 {
        let part = path(&format!("part{k}.json"));
        let shard = format!("{k}/2");
        let mut args = common.to_vec();
        args.extend(["--shard", &shard, "--partial", &part]);
        let (code, out, err) = orbitscope(&args);
        assert_eq!(code, 0, "{err}");
        assert!(out.contains(&format!("shard {k}/2")), "{out}");
        parts.push(part);
    }
    let merged = path("merged.png");
    let merged_csv = path("merged.csv");
    let (code, _, err) = orbitscope(&[
        "merge",
        &parts[0],
        &parts[1],
        "--png",
        &merged,
        "--csv",
        &merged_csv,
    ]);
    assert_eq!(code, 0, "{err}");
    let csv = std::fs::read_to_string(&single_csv).unwrap();
    assert_eq!(
        csv.lines().count(),
        1 + 36,
        "a header and a row per start: {csv}"
    );
    assert!(
        csv.starts_with("δdq1 (rad/s),δdq2 (rad/s),fate,steps\n"),
        "{csv}"
    );
    assert_eq!(csv, std::fs::read_to_string(&merged_csv).unwrap());
    assert_eq!(
        std::fs::read(&single).unwrap(),
        std::fs::read(&merged).unwrap(),
        "the merged picture is the single run's"
    );
}

#[test]
fn a_bad_slice_is_one_line_before_any_work() {
    for (args, says) in [
        (
            &["--axes", "dq1,dq9"][..],
            "--axes: dq9 is not a coordinate of the section (it has q1 (rad), dq1 (rad/s), dq2 (rad/s))",
        ),
        (&["--axes", "dq1,dq1"][..], "two different coordinates"),
        (
            &["--half-range", "0,1"][..],
            "--half-range must be two numbers",
        ),
    ] {
        let mut all = vec!["basin", "--scenario", "compass-planned", "--grid", "2"];
        all.extend_from_slice(args);
        let (code, out, err) = orbitscope(&all);
        assert_eq!(code, 1, "{all:?}: {out}");
        assert!(err.contains(says), "{all:?}: {err}");
        assert_eq!(err.lines().count(), 1, "{err}");
    }
}

/// `basin … --json` has the same keys in every system (the compass adds its slope and the
/// cycle's physics, the stick its multipliers by two routes), and its fates are the ones its
/// CSV writes.
#[test]
fn basins_speak_the_same_json() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("compass.csv");
    let compass = json(&[
        "basin",
        "compass",
        "--grid",
        "4",
        "--max-steps",
        "10",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    let planned = json(&[
        "basin",
        "--scenario",
        "compass-planned",
        "--grid",
        "2",
        "--max-steps",
        "3",
        "--json",
    ]);
    let kneed = json(&[
        "basin",
        "kneed",
        "--grid",
        "2",
        "--max-steps",
        "3",
        "--json",
    ]);
    let stick = json(&[
        "basin",
        "devil-stick",
        "--grid",
        "2",
        "--max-steps",
        "3",
        "--json",
    ]);
    let keys = |v: &serde_json::Value| -> Vec<String> {
        let mut k: Vec<String> = v.as_object().unwrap().keys().cloned().collect();
        k.retain(|k| {
            ![
                "slope_rad",
                "physical",
                "unphysical",
                "multipliers_variational",
                "multipliers_finite_differences",
            ]
            .contains(&k.as_str())
        });
        k.sort();
        k
    };
    assert_eq!(keys(&compass), keys(&planned));
    assert_eq!(keys(&kneed), keys(&planned));
    assert_eq!(keys(&stick), keys(&planned));
    assert_eq!(
        stick["multipliers_variational"].as_array().unwrap().len(),
        5
    );
    assert_eq!(compass["physical"], true);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<String>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(String::from).collect())
        .collect();
    let fates: Vec<&serde_json::Value> = compass["fates"]
        .as_array()
        .unwrap()
        .iter()
        .flat_map(|r| r.as_array().unwrap())
        .collect();
    assert_eq!(rows.len(), 16);
    for (row, f) in rows.iter().zip(fates) {
        assert_eq!(row[2], f[0].as_str().unwrap(), "{row:?} {f}");
        assert_eq!(row[3], f[1].to_string(), "{row:?} {f}");
    }
    let c = &compass["counts"];
    let total: u64 = ["converged", "other_attractor", "fell", "undecided"]
        .iter()
        .map(|k| c[k].as_u64().unwrap())
        .sum();
    assert_eq!(total, 16);
}
