//! Bounded fuzzing of the command line: random argument lists built from the real vocabulary
//! and hostile values. Every run must end (no hang), with status 0, 1 (a reported error) or 2
//! (a usage error), and never panic. `PROPTEST_CASES` raises the number of runs.

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;

const HEADS: [&[&str]; 9] = [
    &["analyze", "compass"],
    &["analyze", "toy"],
    &["simulate", "compass"],
    &["plan", "compass"],
    &["scenario", "check"],
    &["scenario", "dump"],
    &["basin", "compass", "--grid", "4", "--max-steps", "5"],
    &["sweep", "compass", "--keep", "2", "--transient", "2"],
    &["frobnicate"],
];

const VALUES: [&str; 12] = [
    "nan", "inf", "-1", "0", "0.05", "3", "1e308", "abc", "-0", "4.6", "", "1,2,3",
];

const FLAGS: [&str; 18] = [
    "--slope-deg",
    "--slope-rad",
    "--leg-mass-kg",
    "--hip-mass-kg",
    "--a-m",
    "--gravity-m-s2",
    "--steps",
    "--perturb",
    "--vhc",
    "--jumps",
    "--controller",
    "--q",
    "--r",
    "--scenario",
    "--grid",
    "--step-rad",
    "--max-steps",
    "--range-dq1",
];

fn arg_list() -> impl Strategy<Value = Vec<String>> {
    let head = prop::sample::select(HEADS.to_vec());
    let pair = (
        prop::sample::select(FLAGS.to_vec()),
        prop::sample::select(VALUES.to_vec()),
    )
        .prop_map(|(f, v)| vec![f.to_string(), v.to_string()]);
    let special = prop::sample::select(vec![
        vec!["--json".to_string()],
        vec!["--transverse".to_string()],
        vec!["--controller".to_string(), "on".to_string()],
        vec!["--steps".to_string(), "7".to_string()],
        vec!["--vhc".to_string(), "cheb:9".to_string()],
        vec!["--vhc".to_string(), "bezier:4".to_string()],
        vec!["--scenario".to_string(), "compass-lqr".to_string()],
        vec!["--slope-deg".to_string(), "2:3:3".to_string()],
        vec!["--perturb".to_string(), "q1=0.01,dq2=-0.05".to_string()],
        vec!["compass".to_string()],
        vec!["toy".to_string()],
    ]);
    let tail = prop::collection::vec(prop_oneof![pair, special], 0..4);
    (head, tail).prop_map(|(h, t)| {
        let mut v: Vec<String> = h.iter().map(|s| s.to_string()).collect();
        v.extend(t.into_iter().flatten());
        v
    })
}

fn run(args: &[String]) -> (i32, String) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(args)
        .env("NODEVICE_SELECT", "1")
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("binary starts");
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let mut err = String::new();
            use std::io::Read;
            if let Some(mut e) = child.stderr.take() {
                let _ = e.read_to_string(&mut err);
            }
            return (status.code().unwrap_or(-1), err);
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            panic!("orbitscope {args:?} did not finish within 60 s");
        }
        std::thread::sleep(Duration::from_millis(5));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    #[test]
    fn random_command_lines_end_with_a_clean_status(args in arg_list()) {
        let (code, err) = run(&args);
        prop_assert!([0, 1, 2].contains(&code), "{args:?} exited with {code}: {err}");
        prop_assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
        if code == 1 {
            prop_assert!(err.starts_with("error: "), "{args:?}: {err}");
        }
    }
}
