//! Issue 18: `--shard K/N` + `orbitscope merge` — the parts of a basin or a sweep run on
//! several machines, merged, give the single-machine run's outputs byte for byte; parts that
//! do not belong together are refused with a message that says why.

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
/// merged.EXT` (the shards write only their parts), merges the parts given in reverse order,
/// and compares every output byte for byte. Returns the scratch dir and the parts.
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
        let mut a = with_outputs("merged");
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
                !dir.join(format!("merged.{ext}")).exists(),
                "a shard wrote the final output"
            );
        }
        parts.push(part);
    }
    let mut merge = vec!["merge".to_string()];
    merge.extend(parts.iter().rev().cloned());
    let refs: Vec<&str> = merge.iter().map(String::as_str).collect();
    let (ok, _, err) = orbitscope(&dir, &refs);
    assert!(ok, "merge: {err}");
    for (_, ext) in outputs {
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
        "--max-steps 31",
    );
    // A part edited to hold another shard's rows.
    let mut edited = part.clone();
    edited["shard"]["index"] = 1.into();
    std::fs::write(dir.join("edited.json"), edited.to_string()).unwrap();
    refuse(
        &["merge", "edited.json", &parts[1], &parts[2], &parts[3]],
        "does not hold the items of shard 1/4",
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
