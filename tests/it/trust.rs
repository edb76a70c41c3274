//! Issue 33: hostile uses of the release binary. Every case ends with status 1 (a reported
//! error) or 2 (a usage error), one line on stderr that names the file or the option, no panic
//! or abort, and the user's existing files exactly as they were: no 0-byte file, no mixed
//! file, no temporary file left beside them.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("orbitscope-trust-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir
}

fn run(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .current_dir(dir)
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .output()
        .expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// The directory's files and their bytes.
fn contents(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| {
            let e = e.expect("entry");
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap_or_default(),
            )
        })
        .collect();
    v.sort();
    v
}

/// Each command fails with `status`, a single stderr line containing `says`, and leaves the
/// directory's files (`keep.*`, holding "precious") as they were.
#[test]
fn failing_commands_leave_existing_files_intact() {
    let dir = scratch("files");
    for f in ["keep.png", "keep.csv", "keep.svg", "keep.json", "keep.gif"] {
        std::fs::write(dir.join(f), "precious").unwrap();
    }
    let before = contents(&dir);
    let cases: &[(&[&str], i32, &str)] = &[
        (
            &["screenshot", "--time-s=-5", "--out", "keep.png"],
            1,
            "--time-s must lie in [0, 3600]",
        ),
        (
            &[
                "screenshot",
                "--out",
                "keep.png",
                "--svg",
                "keep.svg",
                "--svg-view",
                "3d",
            ],
            1,
            "not a 2-D plot",
        ),
        (
            &["screenshot", "--out", "keep.png", "--maximize", "nope"],
            1,
            "--maximize \"nope\": one of mechanism, phase, 3d, multipliers, bottom-right",
        ),
        (
            &["screenshot", "--out", "keep.png", "--svg", "keep.png"],
            1,
            "keep.png is already an output of this command",
        ),
        (
            &["simulate", "compass", "--steps", "0", "--csv", "keep.csv"],
            2,
            "'--steps <STEPS>': 0 is not in 1..=1000000",
        ),
        (
            &[
                "simulate",
                "compass",
                "--steps",
                "1000000000",
                "--csv",
                "keep.csv",
            ],
            2,
            "1000000000 is not in 1..=1000000",
        ),
        (
            &[
                "basin",
                "compass",
                "--max-steps",
                "1e12",
                "--csv",
                "keep.csv",
            ],
            2,
            "--max-steps",
        ),
        (
            &[
                "sweep",
                "compass",
                "--slope-deg",
                "1:2:3",
                "--transient",
                "1000000000000",
                "--csv",
                "keep.csv",
            ],
            2,
            "--transient",
        ),
        (
            &[
                "sweep",
                "compass",
                "--slope-deg",
                "1:2:3",
                "--keep",
                "1000000000000",
                "--png",
                "keep.png",
            ],
            2,
            "--keep",
        ),
        // The walk fails after the CSV was opened: the old table stays.
        (
            &[
                "simulate",
                "compass",
                "--steps",
                "5",
                "--perturb",
                "dq1=3",
                "--csv",
                "keep.csv",
            ],
            1,
            "the walk of 5 steps failed",
        ),
        (
            &["record", "--seconds", "0", "--out", "keep.gif"],
            1,
            "--seconds must lie in",
        ),
        (
            &["analyze", "--scenario", "/dev/zero"],
            1,
            "/dev/zero is larger than 16 MiB",
        ),
        (
            &["merge", "keep.json", "--csv", "keep.csv"],
            1,
            "keep.json: not an orbitscope partial file",
        ),
        (
            &["simulate", "compass", "--steps", "3", "--csv", "/dev/full"],
            1,
            "cannot write /dev/full",
        ),
        (
            &[
                "basin",
                "compass",
                "--grid",
                "4",
                "--csv",
                "no/such/dir/b.csv",
            ],
            1,
            "cannot write no/such/dir/b.csv",
        ),
    ];
    for (args, status, says) in cases {
        let (code, _, err) = run(&dir, args);
        assert_eq!(code, *status, "{args:?}: status {code}, stderr {err}");
        assert!(
            !err.contains("panicked") && !err.contains("memory allocation"),
            "{args:?}: {err}"
        );
        assert!(err.contains(says), "{args:?}: {err}");
        if *status == 1 {
            assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        }
        assert!(
            contents(&dir) == before,
            "{args:?} changed the directory: {:?}",
            contents(&dir)
                .iter()
                .map(|(n, b)| (n, b.len()))
                .collect::<Vec<_>>()
        );
    }
}

/// A failing standard output is a one-line error; a closed one ends the command quietly.
#[test]
fn standard_output_failures_are_errors_not_panics() {
    let dir = scratch("stdout");
    for args in [
        &["analyze", "compass", "--json"][..],
        &["analyze", "compass"][..],
        &["tour", "--dump"][..],
        &["scenario", "dump", "compass"][..],
    ] {
        let full = std::fs::File::create("/dev/full").expect("/dev/full");
        let out = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .current_dir(&dir)
            .args(args)
            .stdout(full)
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {err}");
        assert_eq!(
            err.trim_end(),
            "error: cannot write to standard output: No space left on device (os error 28)",
            "{args:?}"
        );
        // `| head -1`: the reader closes the pipe after one line.
        let mut child = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .current_dir(&dir)
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("runs");
        let mut stdout = child.stdout.take().expect("pipe");
        let mut first = [0u8; 1];
        std::io::Read::read_exact(&mut stdout, &mut first).expect("some output");
        drop(stdout);
        let out = child.wait_with_output().expect("ends");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.is_empty(), "{args:?}: {err}");
        assert!(
            matches!(out.status.code(), Some(0) | Some(141)),
            "{args:?}: {:?}",
            out.status
        );
    }
}

/// SIGINT in the middle of a basin: the old outputs stay whole and no temporary is left.
#[test]
fn an_interrupted_run_leaves_the_old_outputs() {
    let dir = scratch("sigint");
    for f in ["b.png", "b.csv", "b.svg"] {
        std::fs::write(dir.join(f), "precious").unwrap();
    }
    let before = contents(&dir);
    let child = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .current_dir(&dir)
        .args([
            "basin", "compass", "--grid", "400", "--png", "b.png", "--csv", "b.csv", "--svg",
            "b.svg",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("runs");
    std::thread::sleep(std::time::Duration::from_millis(1500));
    // SAFETY: kill(2) of our own child, which has not been waited for.
    unsafe { libc::kill(child.id() as i32, libc::SIGINT) };
    let out = child.wait_with_output().expect("ends");
    assert_eq!(out.status.code(), Some(130), "{:?}", out.status);
    assert!(contents(&dir) == before, "{:?}", contents(&dir));
}

/// Two runs writing the same CSV at once: the file is one run's table, whole.
#[test]
fn concurrent_runs_never_mix_a_file() {
    let dir = scratch("race");
    let spawn = |perturb: &str| {
        Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .current_dir(&dir)
            .args([
                "simulate",
                "compass",
                "--steps",
                "3000",
                "--perturb",
                perturb,
                "--csv",
                "same.csv",
            ])
            .stdout(Stdio::null())
            .spawn()
            .expect("runs")
    };
    for _ in 0..3 {
        let (a, b) = (spawn("q1=0"), spawn("dq2=0.0001"));
        assert!(a.wait_with_output().unwrap().status.success());
        assert!(b.wait_with_output().unwrap().status.success());
        let text = std::fs::read_to_string(dir.join("same.csv")).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3001, "a whole table of 3000 steps");
        assert!(
            lines.iter().all(|l| l.split(',').count() == 8),
            "a mixed row"
        );
        for (k, l) in lines[1..].iter().enumerate() {
            assert!(
                l.starts_with(&format!("{},", k + 1)),
                "rows out of order: {l}"
            );
        }
        let left: Vec<String> = contents(&dir).into_iter().map(|(n, _)| n).collect();
        assert_eq!(left, ["same.csv"], "a temporary was left");
    }
}

/// The smaller untruths of issue 33, each refused with a message that names the field.
#[test]
fn small_untruths_are_refused_by_name() {
    let dir = scratch("untruths");
    let links: String = (0..40)
        .map(|k| {
            format!(
                "[[linkage.link]]\nname = \"l{k}\"\nlength_m = 0.1\n{}\n",
                if k == 0 {
                    String::new()
                } else {
                    format!("parent = \"l{}\"", k - 1)
                }
            )
        })
        .collect();
    std::fs::write(
        dir.join("forty.toml"),
        format!(
            "[scenario]\nkind = \"compass-linkage\"\ndescription = \"forty links\"\n[linkage]\nslope_rad = 0.05\n{links}[linkage.strike]\nfoot = \"x\"\nrelabel = []\n"
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("none.toml"),
        "[scenario]\nkind = \"compass-linkage\"\ndescription = \"no links\"\n[linkage]\nslope_rad = 0.05\n",
    )
    .unwrap();
    let linkage = |name: &str, edit: &dyn Fn(String) -> String| {
        let (code, text, err) = run(&dir, &["scenario", "dump", "compass-linkage"]);
        assert_eq!(code, 0, "{err}");
        let edited = edit(text.clone());
        assert_ne!(edited, text, "{name}: the edit found its line");
        std::fs::write(dir.join(name), edited).unwrap();
    };
    linkage("neg-gravity.toml", &|t| {
        t.replace("gravity_m_s2 = 9.81", "gravity_m_s2 = -9.81")
    });
    linkage("huge-mass.toml", &|t| {
        t.replacen("mass_kg = 5.0", "mass_kg = 1e308", 1)
    });
    linkage("many-masses.toml", &|t| {
        let masses: Vec<String> = (0..65).map(|_| "[1.0, 0.1]".to_string()).collect();
        t.replacen(
            "point_masses = [[1.0, 10.0]]",
            &format!("point_masses = [{}]", masses.join(", ")),
            1,
        )
    });
    let cases: &[(&[&str], &str)] = &[
        (
            &[
                "simulate",
                "compass",
                "--steps",
                "3",
                "--perturb",
                "q1=0.01,q1=0.02",
            ],
            "q1 is given twice",
        ),
        (
            &[
                "screenshot",
                "--scenario",
                "toy",
                "--slope-deg",
                "3",
                "--out",
                "t.png",
            ],
            "toy scenario: the walker's options",
        ),
        (
            &[
                "screenshot",
                "--scenario",
                "devil-stick",
                "--leg-mass-kg",
                "3",
                "--out",
                "t.png",
            ],
            "devil-stick scenario: the walker's options",
        ),
        (
            &["analyze", "compass", "--leg-mass-kg", "5000"],
            "leg_mass_kg = 5000 is out of range: it must be in (0, 1000] kg",
        ),
        (
            &["analyze", "compass", "--gravity-m-s2", "2000"],
            "gravity_m_s2 = 2000 is out of range",
        ),
        (
            &["analyze", "compass", "--a-m=-1e-300"],
            "a_m = -1e-300 is out of range",
        ),
        (
            &["screenshot", "--scenario", "forty.toml", "--out", "t.png"],
            "linkage.link",
        ),
        (&["analyze", "--scenario", "forty.toml"], "1 to 3 links"),
        (
            &["analyze", "--scenario", "none.toml"],
            "missing field `link`",
        ),
        (
            &["analyze", "--scenario", "neg-gravity.toml"],
            "neg-gravity.toml:14: linkage.gravity_m_s2 = -9.81 is out of range",
        ),
        (
            &["analyze", "--scenario", "huge-mass.toml"],
            "mass_kg = 1e308 is out of range: it must be in [0, 1000] kg",
        ),
        (
            &["analyze", "--scenario", "many-masses.toml"],
            "65 point masses on link",
        ),
    ];
    for (args, says) in cases {
        let (code, _, err) = run(&dir, args);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(!dir.join("t.png").exists(), "{args:?} wrote its output");
    }
}

/// `analyze compass --slope-deg 20 --json` says the cycle is not physical and why; the
/// lecture's slope is a gait; `simulate` says so too.
#[test]
fn a_cycle_that_cannot_be_walked_is_not_called_a_gait() {
    let dir = scratch("physical");
    let json = |slope: &str| -> serde_json::Value {
        let (code, out, err) = run(
            &dir,
            &["analyze", "compass", "--slope-deg", slope, "--json"],
        );
        assert_eq!(code, 0, "{err}");
        serde_json::from_str(&out).expect("JSON")
    };
    let steep = json("20");
    assert_eq!(steep["physical"], false, "{steep}");
    let reasons = steep["validity"]["reasons"].to_string();
    assert!(reasons.contains("cannot lift off"), "{reasons}");
    assert!(reasons.contains("pull the stance foot"), "{reasons}");
    let v = steep["validity"]["liftoff_velocity_m_s"].as_f64().unwrap();
    assert!((v + 0.636).abs() < 1e-3, "{v}");
    let lecture = json("2.8648");
    assert_eq!(lecture["physical"], true, "{lecture}");
    assert!(lecture["validity"]["min_normal_force_n"].as_f64().unwrap() > 100.0);
    let (code, out, _) = run(
        &dir,
        &["simulate", "compass", "--slope-deg", "20", "--steps", "1"],
    );
    assert!(code == 0 || code == 1);
    assert!(out.contains("NOT PHYSICAL"), "{out}");
    let (_, out, _) = run(&dir, &["analyze", "compass", "--slope-deg", "20"]);
    assert!(out.contains("cycle (not a gait) is UNSTABLE"), "{out}");
}
