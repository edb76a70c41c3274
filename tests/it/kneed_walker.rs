//! McGeer's walker with knees at Hsu Chen's parameters (issue 15's stretch) through the
//! command line: its gait through two impacts per step with a change in the number of degrees
//! of freedom, the multipliers by two routes, and a walk from an offset contracting at the
//! spectral radius (the third route).

use crate::common::orbitscope;

#[test]
fn analyze_kneed_finds_the_gait_and_a_walk_contracts_at_its_spectral_radius() {
    let (code, out, err) = orbitscope(&["analyze", "kneed", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["residual"].as_f64().unwrap() < 1e-11);
    assert!(v["routes_distance"].as_f64().unwrap() < 1e-6);
    let (knee, step) = (
        v["knee_strike_s"].as_f64().unwrap(),
        v["period_s"].as_f64().unwrap(),
    );
    assert!(0.0 < knee && knee < step, "{knee} {step}");
    let m: Vec<[f64; 2]> = serde_json::from_value(v["multipliers_variational"].clone()).unwrap();
    assert_eq!(m.len(), 3, "the post-heel-strike section has 3 coordinates");
    let rho = v["spectral_radius"].as_f64().unwrap();
    assert!(rho < 1.0, "{rho}");
    // The pre-knee-strike state has the knee free (mode 0) and straight; the pre-heel-strike
    // one is locked (mode 1).
    let pk: Vec<f64> = serde_json::from_value(v["pre_knee_strike"].clone()).unwrap();
    let ph: Vec<f64> = serde_json::from_value(v["pre_heel_strike"].clone()).unwrap();
    assert_eq!((pk[6], ph[6]), (0.0, 1.0));
    assert!(
        (pk[2] - pk[4]).abs() < 1e-9,
        "the knee straight at its strike"
    );
    // A small offset dies out at ρ per stride (geometric mean over strides 11..30: the
    // complex pair makes single ratios oscillate).
    let (code, out, err) = orbitscope(&[
        "simulate",
        "kneed",
        "--steps",
        "30",
        "--perturb",
        "0.001,0.005,-0.01",
    ]);
    assert_eq!(code, 0, "{err}");
    let d: Vec<f64> = out
        .lines()
        .filter_map(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            (f.len() == 5 && f[0].parse::<usize>().is_ok()).then(|| f[3].parse::<f64>().unwrap())
        })
        .collect();
    assert_eq!(d.len(), 30, "{out}");
    let rate = (d[29] / d[9]).powf(1.0 / 20.0);
    assert!((rate - rho).abs() < 0.03, "rate {rate} vs ρ {rho}: {d:?}");
    // Bad input: a slope out of range, no gait where the guess does not reach one.
    let (code, _, err) = orbitscope(&["analyze", "kneed", "--slope-rad", "-1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--slope-rad"), "{err}");
    let (code, _, err) = orbitscope(&["analyze", "kneed", "--slope-rad", "0.02"]);
    assert_ne!(code, 0);
    assert!(err.contains("no gait"), "{err}");
}

/// The kneed walker is a linkage file: its links, `[linkage.lock]` and the strike of the
/// straight legs; the walker built from it is Hsu Chen's (the same equations as the one built
/// from his parameters), and bad locks are refused with their line.
#[test]
fn the_kneed_walker_file_is_a_linkage_with_a_lock() {
    use orbitscope::systems::kneed::model::{KneedParams, KneedWalker};
    let sc = orbitscope::systems::linkage::scenario::load("kneed-walker").unwrap();
    assert_eq!(sc.lock, Some([1, 2]));
    let from_file = KneedWalker::from_scenario(&sc).unwrap();
    let from_params = KneedWalker::new(KneedParams::default()).unwrap();
    for (q, dq) in [
        ([0.19f64, 2.85, 2.80], [-1.1f64, 0.4, 2.0]),
        ([-0.05, 3.4, 3.2], [-0.7, 0.9, 8.0]),
    ] {
        let (a, b) = (
            from_file.free_model().dynamics(&q, &dq),
            from_params.free_model().dynamics(&q, &dq),
        );
        for r in 0..3 {
            assert!((a.bias[r] - b.bias[r]).abs() < 1e-14);
            assert!((a.gravity[r] - b.gravity[r]).abs() < 1e-14);
            for c in 0..3 {
                assert!((a.mass[r][c] - b.mass[r][c]).abs() < 1e-14);
            }
        }
        let (q2, dq2) = ([q[0], q[1]], [dq[0], dq[1]]);
        let (a, b) = (
            from_file.locked().model().dynamics(&q2, &dq2),
            from_params.locked().model().dynamics(&q2, &dq2),
        );
        for r in 0..2 {
            for c in 0..2 {
                assert!((a.mass[r][c] - b.mass[r][c]).abs() < 1e-14);
            }
        }
    }
    let base = orbitscope::scenario::builtin_text("kneed-walker").unwrap();
    let dir = std::env::temp_dir().join(format!("orbitscope-kneed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = |from: &str, to: &str, words: &str| {
        assert!(base.contains(from), "{from}");
        let path = dir.join("bad.toml");
        std::fs::write(&path, base.replace(from, to)).unwrap();
        let err = orbitscope::scenario::load(path.to_str().unwrap())
            .map(|_| ())
            .unwrap_err()
            .to_string();
        assert!(err.contains(words), "{words}: {err}");
        let line = base.lines().position(|l| l.starts_with(from)).unwrap() + 1;
        assert!(err.contains(&format!(":{line}:")), "line {line}: {err}");
    };
    bad(
        "links = [\"swing thigh\", \"swing shank\"]",
        "links = [\"stance leg\", \"swing thigh\"]",
        "linkage.lock.links",
    );
    bad(
        "relabel = [[\"swing thigh\", 180.0], [\"stance leg\", 180.0], [\"stance leg\", 180.0]]",
        "relabel = [[\"swing thigh\", 180.0], [\"stance leg\", 180.0], [\"stance leg\", 90.0]]",
        "the same pair as its parent's",
    );
    bad(
        "kind = \"kneed-walker\"",
        "kind = \"linkage\"",
        "kneed-walker",
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `basin kneed` classifies starts on the post-heel-strike section by walking them stride by
/// stride; every fate it reports is checked here by walking the same start with `simulate
/// kneed` (a converged start comes within 1e-6 of z* at exactly the stride the basin says; a
/// start that fell fails at its stride).
#[test]
fn the_kneed_basin_agrees_with_walking_each_start() {
    let (code, out, err) = orbitscope(&[
        "basin",
        "kneed",
        "--grid",
        "5",
        "--max-steps",
        "40",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let fates = v["fates"].as_array().unwrap();
    let xs: Vec<f64> = serde_json::from_value(v["x_offsets"].clone()).unwrap();
    let ys: Vec<f64> = serde_json::from_value(v["y_offsets"].clone()).unwrap();
    assert_eq!((fates.len(), xs.len(), ys.len()), (5, 5, 5));
    // The centre is the gait itself.
    assert_eq!(fates[2][2], serde_json::json!(["converged", 0]));
    let c = &v["counts"];
    let total: u64 = ["converged", "other_attractor", "fell", "undecided"]
        .iter()
        .map(|k| c[k].as_u64().unwrap())
        .sum();
    assert_eq!(total, 25);
    // The default slice reaches past the basin's edge: both fates are on it.
    assert!(c["converged"].as_u64().unwrap() > 1, "{c}");
    assert!(c["fell"].as_u64().unwrap() > 0, "{c}");
    let mut checked = [0, 0];
    for (row, y) in ys.iter().enumerate() {
        for (col, x) in xs.iter().enumerate() {
            let kind = fates[row][col][0].as_str().unwrap();
            let k = fates[row][col][1].as_u64().unwrap() as usize;
            if k == 0 || !(kind == "converged" || kind == "fell") {
                continue;
            }
            let perturb = format!("0,{x},{y}");
            let steps = k.to_string();
            let (code, out, err) = orbitscope(&[
                "simulate",
                "kneed",
                "--steps",
                &steps,
                "--perturb",
                &perturb,
            ]);
            if kind == "fell" {
                assert_ne!(code, 0, "{perturb}: the basin says it fell at stride {k}");
                assert!(
                    err.contains(&format!("stride {k} of the walk")),
                    "{perturb}: {err}"
                );
                checked[1] += 1;
                continue;
            }
            assert_eq!(code, 0, "{perturb}: {err}");
            let d: Vec<f64> = out
                .lines()
                .skip(2)
                .map(|l| l.split_whitespace().nth(3).unwrap().parse().unwrap())
                .collect();
            assert_eq!(d.len(), k);
            assert!(d[k - 1] <= 1e-6, "{perturb}: {d:?}");
            assert!(d[..k - 1].iter().all(|&e| e > 1e-6), "{perturb}: {d:?}");
            checked[0] += 1;
        }
    }
    assert!(checked[0] > 0 && checked[1] > 0, "{checked:?}");
}

/// Two shards of `basin kneed`, merged, write the single run's picture byte for byte.
#[test]
fn kneed_basin_shards_merge_to_the_single_run() {
    let dir = std::env::temp_dir().join(format!("orbitscope-kneed-shards-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = |n: &str| dir.join(n).to_string_lossy().into_owned();
    let (code, _, err) = orbitscope(&["basin", "kneed", "--grid", "8", "--png", &p("one.png")]);
    assert_eq!(code, 0, "{err}");
    for k in ["1/2", "2/2"] {
        let part = p(&format!("part{}.json", &k[..1]));
        let (code, _, err) = orbitscope(&[
            "basin",
            "kneed",
            "--grid",
            "8",
            "--shard",
            k,
            "--partial",
            &part,
        ]);
        assert_eq!(code, 0, "{err}");
    }
    let (code, _, err) = orbitscope(&[
        "merge",
        &p("part1.json"),
        &p("part2.json"),
        "--png",
        &p("merged.png"),
    ]);
    assert_eq!(code, 0, "{err}");
    let one = std::fs::read(p("one.png")).unwrap();
    assert!(one.len() > 1000);
    assert_eq!(one, std::fs::read(p("merged.png")).unwrap());
    std::fs::remove_dir_all(&dir).ok();
}

/// The leading multiplier (re, im) of `analyze kneed` at `slope_deg`, and the period.
fn analyzed_at(slope_deg: f64) -> ([f64; 2], f64, f64) {
    let rad = slope_deg.to_radians().to_string();
    let (code, out, err) = orbitscope(&["analyze", "kneed", "--json", "--slope-rad", &rad]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let m = &v["multipliers_variational"][0];
    (
        [m[0].as_f64().unwrap(), m[1].as_f64().unwrap()],
        v["period_s"].as_f64().unwrap(),
        v["spectral_radius"].as_f64().unwrap(),
    )
}

/// `sweep kneed` follows the gait in the slope: each point agrees with the gait `analyze
/// kneed` finds there by Newton from the file's guess, and the period doubling it locates
/// lies where analyze's leading multiplier crosses −1.
#[test]
fn sweep_kneed_follows_the_gait_and_locates_its_period_doubling() {
    let (code, out, err) = orbitscope(&["sweep", "kneed", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let pts = v["points"].as_array().unwrap();
    assert_eq!(pts.len(), 9);
    for p in [&pts[0], &pts[8]] {
        let slope = p["slope_deg"].as_f64().unwrap();
        let (_, period, rho) = analyzed_at(slope);
        assert!(
            (p["period_s"].as_f64().unwrap() - period).abs() < 1e-9,
            "{p} vs {period}"
        );
        assert!(
            (p["spectral_radius"].as_f64().unwrap() - rho).abs() < 1e-8,
            "{p} vs {rho}"
        );
    }
    let (code, out, err) = orbitscope(&[
        "sweep",
        "kneed",
        "--slope-deg",
        "6.0:6.2:11",
        "--max-period",
        "1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let pd = v["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|b| b["kind"] == "period doubling")
        .expect("a period doubling in 6.0°..6.2°")["slope_deg"]
        .as_f64()
        .unwrap();
    let (below, above) = (pd - 0.015, pd + 0.015);
    let (m_below, _, _) = analyzed_at(below);
    let (m_above, _, _) = analyzed_at(above);
    assert!(m_below[1] == 0.0 && m_above[1] == 0.0);
    assert!(
        m_below[0] > -1.0 && m_above[0] < -1.0,
        "{m_below:?} {m_above:?}"
    );
    // Where the line through analyze's two multipliers meets −1.
    let crossing = below + (above - below) * (-1.0 - m_below[0]) / (m_above[0] - m_below[0]);
    assert!(
        (crossing - pd).abs() < 2e-3,
        "crossing {crossing}° vs located {pd}°"
    );
}
