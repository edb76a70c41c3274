//! Issue 18: `--shard K/N` + `orbitscope merge` — the parts of a basin or a sweep run on
//! several machines, merged, give the single-machine run's outputs byte for byte; parts that
//! do not belong together, are edited or truncated, are refused with a message that says why
//! and names the part; a part's stored command writes nothing (merge's outputs are its own).

use std::path::{Path, PathBuf};
use std::process::Command;

fn orbitscope(dir: &Path, args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orbitscope-shard-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

/// Runs `command` with `--OPT one.EXT` for each output, then as `n` shards with `--OPT
/// shard.EXT` (the shards write only their parts), merges the parts given in reverse order
/// with `--OPT merged.EXT`, and compares every output byte for byte; `shard.EXT`, named by
/// the command stored in every part, is never written. Returns the scratch dir and the parts.
fn shards_merge_to_one_run(
    name: &str,
    command: &[&str],
    outputs: &[(&str, &str)],
    n: usize,
) -> (PathBuf, Vec<String>) {
    let dir = scratch(name);
    let with_outputs = |stem: &str| -> Vec<String> {
        let mut a: Vec<String> = command.iter().map(|s| s.to_string()).collect();
        for (opt, ext) in outputs {
            a.push(opt.to_string());
            a.push(format!("{stem}.{ext}"));
        }
        a
    };
    let one = with_outputs("one");
    let refs: Vec<&str> = one.iter().map(String::as_str).collect();
    let (ok, _, err) = orbitscope(&dir, &refs);
    assert!(ok, "{err}");
    let mut parts = Vec::new();
    for k in 1..=n {
        let mut a = with_outputs("shard");
        let part = format!("part-{k}.json");
        a.extend([
            "--shard".into(),
            format!("{k}/{n}"),
            "--partial".into(),
            part.clone(),
        ]);
        let refs: Vec<&str> = a.iter().map(String::as_str).collect();
        let (ok, out, err) = orbitscope(&dir, &refs);
        assert!(ok, "shard {k}: {err}");
        assert!(out.contains(&format!("shard {k}/{n}")), "{out}");
        for (_, ext) in outputs {
            assert!(
                !dir.join(format!("shard.{ext}")).exists(),
                "a shard wrote the final output"
            );
        }
        parts.push(part);
    }
    let mut merge = vec!["merge".to_string()];
    merge.extend(parts.iter().rev().cloned());
    for (opt, ext) in outputs {
        merge.push(opt.to_string());
        merge.push(format!("merged.{ext}"));
    }
    let refs: Vec<&str> = merge.iter().map(String::as_str).collect();
    let (ok, _, err) = orbitscope(&dir, &refs);
    assert!(ok, "merge: {err}");
    for (_, ext) in outputs {
        assert!(
            !dir.join(format!("shard.{ext}")).exists(),
            "merge wrote the output named in the parts"
        );
        let a = std::fs::read(dir.join(format!("one.{ext}"))).expect("one run's output");
        let b = std::fs::read(dir.join(format!("merged.{ext}"))).expect("merged output");
        assert!(a.len() > 100, "{ext}: {} bytes", a.len());
        assert!(a == b, "{name}: merged.{ext} differs from the single run's");
    }
    (dir, parts)
}

#[test]
fn four_compass_basin_shards_merge_to_the_single_run_byte_for_byte() {
    let (dir, parts) = shards_merge_to_one_run(
        "basin",
        &["basin", "compass", "--grid", "20", "--max-steps", "30"],
        &[("--csv", "csv"), ("--png", "png"), ("--svg", "svg")],
        4,
    );
    // Each part holds its interleaved rows (20 rows: 5 each) and the command without the
    // shard options.
    let part: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join(&parts[1])).unwrap()).unwrap();
    let rows: Vec<u64> = part["items"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i[0].as_u64().unwrap())
        .collect();
    assert_eq!(rows, [1, 5, 9, 13, 17]);
    assert_eq!(part["total"], 20);
    let command = part["command"].as_array().unwrap();
    assert!(!command.iter().any(|a| a == "--shard" || a == "--partial"));

    // Parts that do not make one computation.
    let refuse = |args: &[&str], why: &str| {
        let (ok, _, err) = orbitscope(&dir, args);
        assert!(!ok && err.contains(why), "{args:?}: {err}");
    };
    refuse(
        &["merge", &parts[0], &parts[1], &parts[2]],
        "missing shard 4/4",
    );
    refuse(
        &["merge", &parts[0], &parts[0], &parts[1], &parts[2]],
        "shard 1/4 twice",
    );
    refuse(&["merge", "nowhere.json"], "nowhere.json: cannot read");
    std::fs::write(dir.join("junk.json"), "{\"format\": 3}").unwrap();
    refuse(&["merge", "junk.json"], "not an orbitscope partial file");
    // Another command's part.
    let (ok, _, err) = orbitscope(
        &dir,
        &[
            "basin",
            "compass",
            "--grid",
            "20",
            "--max-steps",
            "31",
            "--shard",
            "4/4",
            "--partial",
            "other.json",
        ],
    );
    assert!(ok, "{err}");
    refuse(
        &["merge", &parts[0], &parts[1], &parts[2], "other.json"],
        "--max-steps 30 in part-1.json, --max-steps 31 in other.json",
    );
    // The same computation with its options in another order merges.
    let (ok, _, err) = orbitscope(
        &dir,
        &[
            "basin",
            "compass",
            "--max-steps",
            "30",
            "--shard",
            "4/4",
            "--grid",
            "20",
            "--partial",
            "reordered.json",
        ],
    );
    assert!(ok, "{err}");
    let (ok, _, err) = orbitscope(
        &dir,
        &["merge", &parts[0], &parts[1], &parts[2], "reordered.json"],
    );
    assert!(ok, "{err}");
    // Edited parts: another shard's index, one fate, a truncated file — each refused by name
    // before anything is written.
    let mut edited = part.clone();
    edited["shard"]["index"] = 1.into();
    std::fs::write(dir.join("edited.json"), edited.to_string()).unwrap();
    let merge_to = |first: &str| {
        vec![
            "merge".to_string(),
            first.to_string(),
            parts[1].clone(),
            parts[2].clone(),
            parts[3].clone(),
            "--csv".into(),
            "tampered.csv".into(),
        ]
    };
    let refuse_merge = |first: &str, why: &str| {
        let args = merge_to(first);
        let refs: Vec<&str> = args.iter().map(String::as_str).collect();
        refuse(&refs, why);
        assert!(
            !dir.join("tampered.csv").exists(),
            "{first}: wrote an output"
        );
    };
    refuse_merge("edited.json", "edited.json: edited or damaged");
    let text = std::fs::read_to_string(dir.join(&parts[0])).unwrap();
    let fate = text.replacen("{\"Fell\":1}", "{\"Converged\":3}", 1);
    assert_ne!(fate, text, "the part holds a fall at the first return");
    std::fs::write(dir.join("fate.json"), fate).unwrap();
    refuse_merge("fate.json", "fate.json: edited or damaged");
    std::fs::write(dir.join("cut.json"), &text[..text.len() / 2]).unwrap();
    refuse_merge("cut.json", "cut.json: not an orbitscope partial file");
    // Edits that keep the digest right (recomputed, as a deliberate editor would) are still
    // caught by the items' checks: a row of 10 cells, a count beyond the budget, a total of
    // 1e12 items (refused without allocating for them).
    let resealed = |name: &str, edit: &dyn Fn(&mut serde_json::Value)| {
        let mut p: serde_json::Value = serde_json::from_str(&text).unwrap();
        edit(&mut p);
        seal(&mut p);
        std::fs::write(dir.join(name), p.to_string()).unwrap();
    };
    resealed("short-row.json", &|p| {
        p["items"][0][1].as_array_mut().unwrap().truncate(10)
    });
    refuse_merge(
        "short-row.json",
        "short-row.json: item 0: a row of 10 cells, the grid has 20",
    );
    resealed("budget.json", &|p| {
        p["items"][1][1][0] = serde_json::json!({"Converged": 31})
    });
    refuse_merge(
        "budget.json",
        "budget.json: item 4: cell 0: Converged(31) is impossible",
    );
    resealed("total.json", &|p| p["total"] = 1_000_000_000_000u64.into());
    refuse_merge("total.json", "total.json is 1/4 of 1000000000000");
    // Outputs merge takes are those of the computation.
    refuse(
        &[
            "merge",
            &parts[0],
            &parts[1],
            &parts[2],
            &parts[3],
            "--csv",
            "/nonexistent/m.csv",
        ],
        "cannot write /nonexistent/m.csv",
    );
    // More shards than rows.
    refuse(
        &[
            "basin",
            "compass",
            "--grid",
            "20",
            "--shard",
            "1/21",
            "--partial",
            "p.json",
        ],
        "N must be at most the 20 items",
    );
    // The options themselves.
    refuse(
        &["basin", "compass", "--shard", "5/4", "--partial", "p.json"],
        "K/N",
    );
    refuse(&["basin", "compass", "--shard", "1/4"], "go together");
    refuse(
        &[
            "basin",
            "compass",
            "--shard",
            "1/2",
            "--partial",
            "/nonexistent/p.json",
        ],
        "cannot write /nonexistent/p.json",
    );
}

/// Recomputes a part's digest as orbitscope does: SHA-256 of the compact JSON of
/// `[version, command, {"index", "count"}, total, items]`.
fn seal(p: &mut serde_json::Value) {
    use sha2::Digest;
    let text = format!(
        "[{},{},{{\"index\":{},\"count\":{}}},{},{}]",
        p["version"],
        p["command"],
        p["shard"]["index"],
        p["shard"]["count"],
        p["total"],
        p["items"]
    );
    let hex: String = sha2::Sha256::digest(text.as_bytes())
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    p["digest"] = hex.into();
}

#[test]
fn sweep_shards_split_the_brute_force_slopes_and_merge_to_the_single_run() {
    shards_merge_to_one_run(
        "sweep",
        &[
            "sweep",
            "compass",
            "--slope-deg",
            "2:4.8:9",
            "--transient",
            "30",
            "--keep",
            "8",
        ],
        &[("--csv", "csv"), ("--svg", "svg")],
        3,
    );
}

#[test]
fn devil_stick_and_linkage_basins_shard_too() {
    shards_merge_to_one_run(
        "stick",
        &["basin", "devil-stick", "--grid", "6", "--max-steps", "10"],
        &[("--csv", "csv")],
        2,
    );
    shards_merge_to_one_run(
        "wheel",
        &[
            "basin",
            "--scenario",
            "rimless-wheel",
            "--grid",
            "12",
            "--max-steps",
            "20",
        ],
        &[("--svg", "svg")],
        3,
    );
}
