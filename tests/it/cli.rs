//! The command line: JSON keys, exit codes and error messages.

use std::process::Command;

fn orbitscope(args: &[&str]) -> (i32, String, String) {
    orbitscope_without(args, &[])
}

/// `orbitscope` with the environment variables `unset` removed.
fn orbitscope_without(args: &[&str], unset: &[&str]) -> (i32, String, String) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_orbitscope"));
    cmd.args(args);
    for v in unset {
        cmd.env_remove(v);
    }
    let out = cmd.output().expect("binary runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn analyze_json_has_the_documented_keys() {
    let (code, out, err) = orbitscope(&["analyze", "compass", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    for key in [
        "slope_rad",
        "period_s",
        "fixed_point",
        "pre_impact",
        "field_at_start",
        "guard_normal",
        "cos_normal_field",
        "poincare_jacobian",
        "multipliers",
        "multipliers_fd",
        "contraction_per_step",
        "lecture_comparison",
    ] {
        assert!(v.get(key).is_some(), "missing key {key}");
    }
    assert_eq!(v["fixed_point"].as_array().unwrap().len(), 4);
    assert_eq!(v["poincare_jacobian"].as_array().unwrap().len(), 3);
    assert_eq!(v["multipliers"].as_array().unwrap().len(), 3);
    let te = v["period_s"].as_f64().unwrap();
    assert!((te - 0.7324).abs() < 5e-5);
}

#[test]
fn slope_options_are_honoured() {
    let (code, out, _) = orbitscope(&["analyze", "compass", "--slope-deg", "3", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!((v["slope_rad"].as_f64().unwrap() - 3f64.to_radians()).abs() < 1e-15);
    let (code, _, _) = orbitscope(&[
        "analyze",
        "compass",
        "--slope-deg",
        "3",
        "--slope-rad",
        "0.05",
    ]);
    assert_ne!(code, 0, "the two slope options conflict");
}

#[test]
fn invalid_arguments_give_one_clear_message() {
    for (args, needle) in [
        (
            vec!["analyze", "compass", "--leg-mass-kg", "-1"],
            "leg_mass_kg",
        ),
        (vec!["analyze", "compass", "--a-m", "0"], "a_m"),
        (vec!["analyze", "compass", "--b-m", "NaN"], "b_m"),
        (
            vec!["analyze", "compass", "--slope-deg", "-2"],
            "no gait found",
        ),
        (
            vec!["simulate", "compass", "--steps", "3", "--perturb", "q3=1"],
            "unknown state component",
        ),
        (
            vec!["simulate", "compass", "--steps", "3", "--perturb", "q1=abc"],
            "not a number",
        ),
    ] {
        let (code, _, err) = orbitscope(&args);
        assert_ne!(code, 0, "{args:?} should fail");
        assert!(err.contains(needle), "{args:?}: stderr was {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
}

#[test]
fn simulate_reports_steps_and_falls() {
    let dir = std::env::temp_dir().join(format!("orbitscope-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("walk.csv");
    let (code, out, err) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "30",
        "--perturb",
        "dq1=0.05,dq2=-0.05",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.lines().count() >= 32);
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 31);
    // The perturbed walker converges back to the gait.
    let last_dist: f64 = rows[30].split(',').next_back().unwrap().parse().unwrap();
    assert!(last_dist < 1e-5, "distance after 30 steps {last_dist}");

    let (code, _, err) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "20",
        "--perturb",
        "dq1=-0.6",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("in step 1") && err.contains("fall"), "{err}");

    let (code, _, err) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "2",
        "--csv",
        "/nonexistent-dir/x.csv",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("cannot write /nonexistent-dir/x.csv"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn analyze_compass_transverse_adds_vhc_transverse_and_sections() {
    let (code, out, err) = orbitscope(&["analyze", "compass", "--transverse", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    let samples = v["vhc"]["samples"].as_array().expect("vhc samples");
    assert!(samples.len() > 10);
    for key in ["phi", "dphi", "ddphi", "alpha", "beta", "gamma"] {
        assert!(samples[0].get(key).is_some(), "vhc sample lacks {key}");
    }
    let t = &v["transverse"];
    assert_eq!(t["a0"].as_array().unwrap().len(), 3);
    assert!(t["eigenvalues_vs_poincare"].as_f64().unwrap() < 1e-8);
    assert!(
        t["lecture_a0_comparison"]["explanation"]
            .as_str()
            .unwrap()
            .len()
            > 100
    );
    let sections = v["sections"].as_array().unwrap();
    assert_eq!(sections.len(), 4);
    for s in sections {
        assert!(s["max_difference"].as_f64().unwrap() < 1e-8, "{s}");
    }
}

#[test]
fn analyze_toy_finds_the_six_cycles() {
    let (code, out, err) = orbitscope(&["analyze", "toy", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let cycles = v["cycles"].as_array().unwrap();
    assert_eq!(cycles.len(), 6);
    for (n, c) in cycles.iter().enumerate() {
        let exact = 2.0 * std::f64::consts::PI * n as f64 + std::f64::consts::FRAC_PI_2;
        assert!((c["theta_dot_plus"].as_f64().unwrap() - exact).abs() < 1e-7);
    }
}

#[test]
fn sweep_reports_the_cascade_and_rejects_bad_ranges() {
    let (code, out, err) = orbitscope(&[
        "sweep",
        "compass",
        "--slope-deg",
        "4:5.1:23",
        "--keep",
        "4",
        "--transient",
        "40",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let pd: Vec<f64> = v["bifurcations"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|b| b["kind"] == "period doubling")
        .map(|b| b["slope_deg"].as_f64().unwrap())
        .collect();
    assert!(pd.len() >= 2, "{pd:?}");
    assert!((pd[0] - 4.3909).abs() < 1e-3);
    let periods: Vec<u64> = v["branches"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b["period"].as_u64().unwrap())
        .collect();
    assert!(periods.starts_with(&[1, 2, 4]), "{periods:?}");
    assert_eq!(v["brute_force"].as_array().unwrap().len(), 23);

    for (range, needle) in [
        ("5:4:10", "FROM < TO"),
        ("1:2:0", "N ≥ 2"),
        ("1:2", "FROM:TO:N"),
        ("a:2:5", "FROM:TO:N"),
        ("1:60:5", "(-45, 45)"),
    ] {
        let (code, _, err) = orbitscope(&["sweep", "compass", "--slope-deg", range]);
        assert_eq!(code, 1, "{range}");
        assert!(err.contains(needle), "{range}: {err}");
    }
    let (code, _, err) = orbitscope(&[
        "sweep",
        "compass",
        "--slope-deg",
        "1:2:3",
        "--csv",
        "/nonexistent-dir/s.csv",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("cannot write /nonexistent-dir/s.csv"), "{err}");
}

#[test]
fn basin_command_classifies_and_rejects_bad_options() {
    let dir = std::env::temp_dir().join(format!("orbitscope-basin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("b.csv");
    let (code, out, err) = orbitscope(&[
        "basin",
        "compass",
        "--grid",
        "12",
        "--max-steps",
        "30",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("converged"), "{out}");
    assert!(err.contains("early exit on"), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 12 * 12);
    // The command says when the early exit is off, and why: asked for, or (past the period
    // doubling, ψ = 5.2°) the gait is unstable and the exit's set-up refuses.
    let (code, _, err) = orbitscope(&["basin", "compass", "--grid", "4", "--no-early-exit"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("early exit off (--no-early-exit)"), "{err}");
    let (code, _, err) = orbitscope(&["basin", "compass", "--grid", "4", "--slope-deg", "5.2"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("early exit OFF") && err.contains("not stable"),
        "{err}"
    );
    assert!(text.contains(",converged,") && text.contains(",fell,"));
    for (args, needle) in [
        (vec!["--grid", "0"], "--grid"),
        (vec!["--max-steps", "0"], "--max-steps"),
        (vec!["--range-dq1", "-1"], "--range-dq1"),
        (vec!["--png", "/nonexistent-dir/b.png"], "cannot write"),
    ] {
        let mut a = vec!["basin", "compass"];
        a.extend(args.iter());
        let (code, _, err) = orbitscope(&a);
        // Count bounds are the parser's (a usage error, 2); the others the command's (1).
        let usage = args[1] == "0";
        assert_eq!(code, if usage { 2 } else { 1 }, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn basin_of_the_devil_stick_reports_two_routes_and_writes_its_picture() {
    let dir = std::env::temp_dir().join(format!("orbitscope-stick-basin-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, png) = (dir.join("s.csv"), dir.join("s.png"));
    let (code, out, err) = orbitscope(&[
        "basin",
        "devil-stick",
        "--grid",
        "7",
        "--max-steps",
        "20",
        "--csv",
        csv.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    // The two routes to the closed-loop multipliers, and how far apart they are.
    let gap: f64 = out
        .lines()
        .find(|l| l.contains("central differences"))
        .and_then(|l| l.split("max difference ").nth(1))
        .and_then(|t| t.trim_end_matches(')').parse().ok())
        .unwrap_or_else(|| panic!("{out}"));
    assert!(gap < 1e-6, "routes differ by {gap}: {out}");
    assert!(
        out.contains("variational + saltation") && out.contains("caught"),
        "{out}"
    );
    let text = std::fs::read_to_string(&csv).unwrap();
    assert_eq!(text.lines().count(), 1 + 7 * 7);
    assert!(
        text.starts_with("dphi_offset_rad_s,theta_offset_rad,fate,steps"),
        "{text}"
    );
    // The centre of the grid is the cycle itself.
    assert!(text.contains("\n0.0,0.0,converged,0\n"), "{text}");
    assert!(text.contains(",fell,"), "{text}");
    let decoder = png::Decoder::new(std::io::BufReader::new(std::fs::File::open(&png).unwrap()));
    let reader = decoder.read_info().expect("a PNG");
    assert_eq!((reader.info().width, reader.info().height), (1100, 800));
    for (args, needle) in [
        (vec!["--x", "dphi"], "COORD:HALF_RANGE"),
        (vec!["--x", "spin:1"], "unknown coordinate"),
        (vec!["--y", "dphi:1"], "different coordinates"),
        (vec!["--x", "r:9"], "half-range of r"),
        (vec!["--max-steps", "0"], "--max-steps"),
    ] {
        let mut a = vec!["basin", "devil-stick"];
        a.extend(args.iter());
        let (code, _, err) = orbitscope(&a);
        let usage = args[0] == "--max-steps";
        assert_eq!(code, if usage { 2 } else { 1 }, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn plan_compass_reports_a_closed_cycle_and_rejects_bad_bases() {
    let (code, out, err) = orbitscope(&["plan", "compass", "--vhc", "bezier:6", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert!(v["residual"].as_f64().unwrap() <= 1e-10);
    assert!(v["simulated_return_error"].as_f64().unwrap() < 1e-8);
    assert_eq!(v["arcs"][0]["coeffs"].as_array().unwrap().len(), 7);
    for (vhc, needle) in [
        ("foo:3", "unknown basis"),
        ("bezier", "bezier:6"),
        ("cheb:1", "degree"),
    ] {
        let (code, _, err) = orbitscope(&["plan", "compass", "--vhc", vhc]);
        assert_eq!(code, 1, "{vhc}");
        assert!(err.contains(needle), "{vhc}: {err}");
    }
}

#[test]
fn simulate_with_the_lqr_controller_contracts_and_without_it_does_not() {
    for (mode, needles) in [
        ("on", ["closed-loop rho", "measured contraction per step"]),
        ("off", ["closed-loop rho", "open loop"]),
    ] {
        let args = [
            "simulate",
            "compass",
            "--slope-deg",
            "4.6",
            "--steps",
            "10",
            "--controller",
            mode,
        ];
        let (code, out, err) = orbitscope(&args);
        assert_eq!(code, 0, "{err}");
        for n in needles {
            assert!(out.contains(n), "{mode}: {out}");
        }
    }
    for (args, needle) in [(vec!["--q", "1,2"], "--q"), (vec!["--r", "0"], "--r")] {
        let mut a = vec!["simulate", "compass", "--steps", "2", "--controller", "on"];
        a.extend(args.iter());
        let (code, _, err) = orbitscope(&a);
        assert_eq!(code, 1, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn devil_stick_analyze_json_and_simulate_exit_codes() {
    let (code, out, err) = orbitscope(&["analyze", "devil-stick", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for key in [
        "params",
        "shape",
        "period_s",
        "residual_max",
        "margin",
        "closed_loop_multipliers",
        "closed_loop_radius",
        "open_loop_multipliers",
        "gain_at_start",
        "evidence",
    ] {
        assert!(v.get(key).is_some(), "missing {key}");
    }
    assert!(v["residual_max"].as_f64().unwrap() <= 1e-10);
    assert!(v["margin"]["min_margin_rad"].as_f64().unwrap() > 0.0);
    assert!(v["closed_loop_radius"].as_f64().unwrap() < 1.0);
    // Controller on: the stick keeps turning (exit 0); off: it drops (exit ≠ 0, reason given).
    let (code, out, err) = orbitscope(&[
        "simulate",
        "devil-stick",
        "--periods",
        "4",
        "--perturb",
        "default",
        "--controller",
        "on",
    ]);
    assert_eq!(code, 0, "{out}{err}");
    assert!(out.contains("contraction per revolution"));
    let (code, _, err) = orbitscope(&[
        "simulate",
        "devil-stick",
        "--periods",
        "6",
        "--perturb",
        "default",
        "--controller",
        "off",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("dropped"), "{err}");
    // Bad input: one-line errors.
    let (code, _, err) = orbitscope(&[
        "simulate",
        "devil-stick",
        "--periods",
        "2",
        "--perturb",
        "spin=1",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("unknown perturbation 'spin'"), "{err}");
    let (code, _, err) = orbitscope(&["simulate", "devil-stick", "--periods", "2", "--r", "1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--r must be 2"), "{err}");
    // `--steps` as every system's simulate takes it (revolutions here), `--periods` the same.
    let (code, steps, err) = orbitscope(&["simulate", "devil-stick", "--steps", "2"]);
    assert_eq!(code, 0, "{err}");
    let (code, periods, err) = orbitscope(&["simulate", "devil-stick", "--periods", "2"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(steps, periods);
    let (code, _, err) = orbitscope(&["analyze", "devil-stick", "--scenario", "compass"]);
    assert_ne!(code, 0);
    assert!(
        err.contains("is a compass scenario, not a devil-stick one (try --scenario devil-stick)"),
        "{err}"
    );
}

#[test]
fn screenshot_of_the_devil_stick_with_a_perturbation() {
    let dir = std::env::temp_dir().join(format!("orbitscope-stick-shot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("stick.png");
    let (code, stdout, err) = orbitscope(&[
        "screenshot",
        "--scenario",
        "devil-stick",
        "--perturb",
        "default",
        "--time-s",
        "1.2",
        "--size",
        "640x400",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(stdout.contains("closed-loop"), "{stdout}");
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    // A bad perturbation name is a one-line error naming the known ones.
    let (code, _, err) = orbitscope(&[
        "screenshot",
        "--scenario",
        "devil-stick",
        "--perturb",
        "q1=0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("unknown perturbation 'q1'") && err.contains("dphi"),
        "{err}"
    );
    // The walker takes its own names.
    let (code, _, err) = orbitscope(&[
        "screenshot",
        "--perturb",
        "dphi=0.1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("q1, dq1, q2, dq2"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn screenshot_with_the_bifurcation_diagram() {
    let dir = std::env::temp_dir().join(format!("orbitscope-diagram-shot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("diagram.png");
    let (code, stdout, err) = orbitscope(&[
        "screenshot",
        "--diagram",
        "--size",
        "640x400",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stdout}{err}");
    assert!(
        stdout.contains("bifurcation diagram over 0.5°..6°") && stdout.contains("period doubling"),
        "{stdout}"
    );
    assert_eq!(&std::fs::read(&out).unwrap()[1..4], b"PNG");
    std::fs::remove_dir_all(&dir).ok();
}

/// Issue 13.6: the texts a new user reads.
#[test]
fn an_offscreen_render_succeeds_without_alarming_errors() {
    let out = std::env::temp_dir().join(format!("orbitscope-quiet-{}.png", std::process::id()));
    let (code, _, err) = orbitscope_without(
        &[
            "screenshot",
            "--size",
            "320x200",
            "--out",
            out.to_str().unwrap(),
        ],
        // Like a fresh headless machine: none of the test script's Mesa settings.
        &["XDG_RUNTIME_DIR", "NODEVICE_SELECT"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("error"), "stderr on success: {err}");
    std::fs::remove_file(&out).ok();
}

#[test]
fn the_lecture_comparison_is_made_only_where_the_lecture_applies() {
    let (code, out, err) = orbitscope(&["analyze", "compass", "--slope-deg", "20"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("not compared with the lecture"), "{out}");
    assert!(!out.contains("magnitude agrees"), "{out}");
    let (_, json, _) = orbitscope(&["analyze", "compass", "--slope-deg", "20", "--json"]);
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    assert_eq!(v["lecture_comparison"].as_array().map(Vec::len), Some(0));
    assert!(v["lecture_comparison_note"].is_string());
    // At the lecture's slope it is made, with notes computed from our numbers.
    let (_, out, _) = orbitscope(&["analyze", "compass"]);
    assert!(
        out.contains("m+ ") && out.contains("magnitude agrees"),
        "{out}"
    );
}

#[test]
fn errors_say_each_cause_once() {
    let (code, _, err) = orbitscope(&["analyze", "compass", "--slope-deg", "0"]);
    assert_eq!(code, 1);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(err.matches("hip reached the slope").count(), 1, "{err}");
}

#[test]
fn devil_stick_text_has_no_debug_formatting() {
    let (_, out, err) = orbitscope(&[
        "simulate",
        "devil-stick",
        "--periods",
        "1",
        "--perturb",
        "default",
    ]);
    assert!(!out.contains("StickPerturbation {"), "{out}");
    assert!(out.contains("δr = 0.005 m"), "{out}{err}");
    let (_, out, _) = orbitscope(&["analyze", "devil-stick"]);
    assert!(!out.contains("+ +") && !out.contains("+ -"), "{out}");
    assert!(!out.contains("dropped: revolution"), "{out}");
    assert_eq!(
        out.matches("dropped: ").count(),
        out.matches("open loop: growth").count(),
        "each drop said once: {out}"
    );
}

#[test]
fn help_texts_name_what_is_there() {
    // Every built-in is named where a scenario is asked for.
    for cmd in [
        &["scenario", "dump", "--help"][..],
        &["screenshot", "--help"][..],
    ] {
        let (_, out, _) = orbitscope(cmd);
        for b in orbitscope::registry::builtins() {
            assert!(
                out.contains(b.scenario.name()),
                "{cmd:?} lacks {:?}: {out}",
                b.scenario.name()
            );
        }
    }
    let (_, out, _) = orbitscope(&["plan", "compass", "--help"]);
    assert!(out.contains("2 (a limping gait"), "{out}");
    // Each verb lists the registered systems that answer it, and only those.
    let (_, out, _) = orbitscope(&["analyze", "--help"]);
    for system in ["compass", "devil-stick", "toy"] {
        assert!(out.contains(&format!("  {system} ")), "{out}");
    }
    let (_, out, _) = orbitscope(&["basin", "--help"]);
    assert!(
        out.contains("  compass ") && out.contains("  devil-stick "),
        "{out}"
    );
    assert!(!out.contains("  toy "), "{out}");
    // The stick is swept only in a named number; the toy names none.
    let (code, _, err) = orbitscope(&["sweep", "devil-stick"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("--param <NAME=FROM:TO:N>"), "{err}");
    let (code, _, err) = orbitscope(&["sweep", "toy"]);
    assert_eq!(code, 2, "{err}");
    assert!(err.contains("unrecognized subcommand 'toy'"), "{err}");
}

/// A scenario's name where a system's goes points to `--scenario`, and what it points to runs.
#[test]
fn a_scenario_named_as_a_system_points_to_scenario() {
    for (verb, name, system) in [
        ("analyze", "rimless-wheel", "linkage"),
        ("basin", "torso-biped", "linkage"),
        ("simulate", "compass-planned", "planned-compass"),
    ] {
        let (code, _, err) = orbitscope(&[verb, name]);
        assert_eq!(code, 1, "{err}");
        assert_eq!(
            err.trim(),
            format!(
                "error: {name} is a scenario (of the {system} system), not a system: `orbitscope {verb} --scenario {name}`"
            )
        );
    }
    let (code, out, err) = orbitscope(&["analyze", "--scenario", "rimless-wheel"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("rimless-wheel"), "{out}");
}

/// `scenario check` lets each registered system say what its file sets, and a section of
/// another system is refused with where it belongs.
#[test]
fn scenario_check_speaks_for_every_system() {
    for (name, says) in [
        ("compass", "walker: m = 5 kg"),
        ("compass-lqr", "controller: on, Q = diag([1.0, 10.0, 1.0])"),
        ("devil-stick", "stick: m = 0.2 kg, L = 0.7 m"),
        ("toy", "toy: next to the cycle n = 1"),
        ("compass-linkage", "linkage: 2 links on slope 0.05 rad"),
        ("rimless-wheel", "link 0 \"stance spoke\": 1 m, 0 kg"),
    ] {
        let (code, out, err) = orbitscope(&["scenario", "check", name]);
        assert_eq!(code, 0, "{name}: {err}");
        assert!(out.contains(says), "{name}: {out}");
    }
    let dir = std::env::temp_dir().join(format!("orbitscope-check-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("mixed.toml");
    std::fs::write(
        &file,
        "[scenario]\nkind = \"compass\"\n\n[stick]\nmass_kg = 0.3\n",
    )
    .unwrap();
    let (code, _, err) = orbitscope(&["scenario", "check", file.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(
        err.contains(":4:")
            && err.contains("unknown field `stick`")
            && err.contains("[stick] belongs to scenarios of kind \"devil-stick\""),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `screenshot --picture basin` computes the basin of the scenario's system first (the devil
/// stick's after its plan) and draws it in the bottom-right view.
#[test]
fn screenshot_draws_the_basin_picture_of_the_devil_stick() {
    let dir = std::env::temp_dir().join(format!("orbitscope-shot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = dir.join("b.png");
    let (code, stdout, err) = orbitscope_without(
        &[
            "screenshot",
            "--scenario",
            "devil-stick",
            "--picture",
            "basin",
            "--size",
            "640x400",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        stdout.contains("basin of the propeller cycle under the LQR: converged"),
        "{stdout}"
    );
    assert!(out.exists());
    // A picture the system does not have is refused, naming the ones it has.
    let (code, _, err) = orbitscope(&[
        "screenshot",
        "--scenario",
        "devil-stick",
        "--picture",
        "diagram",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("no picture \"diagram\" (its pictures: forces, basin)"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `analyze linkage`: the compass written as a linkage walks the compass's gait (period and
/// multipliers as `analyze compass` prints them), the rimless wheel rolls at its closed-form
/// rate with multiplier cos² 2α = 0.5; a bad name is refused.
#[test]
fn analyze_linkage_reproduces_the_compass_and_the_rimless_wheel() {
    let (code, out, err) = orbitscope(&["analyze", "linkage", "--scenario", "compass-linkage"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("step 0.7324148444 s"), "{out}");
    assert!(out.contains("-0.1580154772 +0.5602664076i"), "{out}");
    let (_, hand, _) = orbitscope(&["analyze", "compass"]);
    assert!(
        hand.contains("0.7324148444 s") && hand.contains("-0.1580154772 +0.5602664076i"),
        "{hand}"
    );
    let (code, out, err) = orbitscope(&[
        "analyze",
        "linkage",
        "--scenario",
        "rimless-wheel",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    // ω* = cot(2α) √(4 (g/l) sin α sin γ) with α = π/8, γ = 0.08.
    let a = std::f64::consts::PI / 8.0;
    let omega = (4.0 * 9.81 * a.sin() * 0.08f64.sin()).sqrt() / (2.0 * a).tan();
    assert!(
        (v["fixed_point"][1].as_f64().unwrap() + omega).abs() < 1e-10,
        "{v}"
    );
    assert!(
        (v["multipliers_variational"][0][0].as_f64().unwrap() - 0.5).abs() < 1e-10,
        "{v}"
    );
    // The standing fixed point: on two spokes, the stance spoke α − γ from the vertical.
    let st = &v["standing"];
    assert!(
        (st["angles_rad"][0].as_f64().unwrap() - (a - 0.08)).abs() < 1e-9,
        "{st}"
    );
    let lowest = st["foot_heights_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|h| h.as_f64().unwrap())
        .fold(f64::INFINITY, f64::min);
    assert!(lowest.abs() < 1e-9, "{st}");
    let (_, out, _) = orbitscope(&["analyze", "--scenario", "compass-linkage", "--json"]);
    let c: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        c["standing"]["none"].as_str().unwrap().contains("falls"),
        "the compass cannot stand: {c}"
    );
    let (code, _, err) = orbitscope(&["analyze", "linkage", "--scenario", "no-such-robot"]);
    assert_eq!(code, 1);
    assert!(err.contains("compass-linkage, rimless-wheel"), "{err}");
}

/// `orbitscope analyze --scenario NAME|FILE` (issue 15's "done when"): the system comes from
/// the scenario, for every built-in and for a user's linkage file; `--slope-rad` overrides the
/// file's slope; a verb the scenario's system does not answer says so.
#[test]
fn analyze_takes_any_scenario_and_the_system_comes_from_it() {
    for name in orbitscope::registry::builtins().map(|b| b.scenario.name()) {
        let (code, out, err) = orbitscope(&["analyze", "--scenario", name, "--json"]);
        assert_eq!(code, 0, "{name}: {err}");
        let v: serde_json::Value =
            serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{name}: {e}: {out}"));
        assert!(v.is_object(), "{name}: {v}");
    }
    // The same numbers as the system's own subcommand.
    let (_, routed, _) = orbitscope(&["analyze", "--scenario=compass-linkage", "--json"]);
    let (_, direct, _) = orbitscope(&[
        "analyze",
        "linkage",
        "--scenario",
        "compass-linkage",
        "--json",
    ]);
    assert_eq!(routed, direct);
    // A user's file of kind "linkage", its slope overridden.
    let dir = std::env::temp_dir().join(format!("orbitscope-route-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("wheel.toml");
    let text = orbitscope::scenario::builtin_text("rimless-wheel")
        .unwrap()
        .replace("kind = \"rimless-wheel\"", "kind = \"linkage\"");
    std::fs::write(&file, text).unwrap();
    let path = file.to_str().unwrap();
    let (code, out, err) = orbitscope(&[
        "analyze",
        "--scenario",
        path,
        "--slope-rad",
        "0.1",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(v["slope_rad"], 0.1);
    let a = std::f64::consts::PI / 8.0;
    let omega = (4.0 * 9.81 * a.sin() * 0.1f64.sin()).sqrt() / (2.0 * a).tan();
    assert!(
        (v["fixed_point"][1].as_f64().unwrap() + omega).abs() < 1e-10,
        "{v}"
    );
    std::fs::remove_dir_all(&dir).ok();
    // Clear errors.
    let (code, _, err) = orbitscope(&["plan", "--scenario", "devil-stick"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("`plan devil-stick` does not run on it: `analyze devil-stick` plans"),
        "{err}"
    );
    // A compass scenario is swept from its slope (a file's walker, not only the lecture's).
    let (code, out, err) = orbitscope(&["sweep", "--scenario", "compass", "--max-period", "1"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("Brute force: 9 slopes"), "{out}");
    // The table says the same, with the reason of every empty cell.
    let (code, table, err) = orbitscope(&["methods"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(table, orbitscope::cli::methods_text());
    let (code, _, err) = orbitscope(&["analyze", "--scenario", "/no/such/file.toml"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown scenario"), "{err}");
    let (code, _, err) = orbitscope(&["analyze", "--scenario", "toy", "--slope-rad", "0.1"]);
    assert_eq!(code, 2, "clap refuses an option the toy lacks: {err}");
}

/// A reader that stops early (`orbitscope … | head`) ends the process quietly: no panic.
#[test]
fn a_closed_stdout_is_not_a_panic() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .args(["sweep", "compass", "--slope-deg", "0.5:3:200"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("panicked"), "{err}");
}

/// `sweep linkage`: the generic continuation on the derived compass locates the period doubling
/// where `sweep compass` does; the rimless wheel's multiplier stays cos² 2α = 0.5 at every slope.
#[test]
fn sweep_linkage_doubles_the_compass_where_the_hand_written_one_does() {
    let (code, out, err) = orbitscope(&[
        "sweep",
        "linkage",
        "--scenario",
        "compass-linkage",
        "--slope-deg",
        "4:4.6:7",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("period doubling at ψ = 4.3908982°"), "{out}");
    let (_, hand, _) = orbitscope(&["sweep", "compass", "--slope-deg", "4:4.6:7"]);
    assert!(hand.contains("period doubling at ψ = 4.3908982°"), "{hand}");
    let (code, out, err) = orbitscope(&[
        "sweep",
        "linkage",
        "--scenario",
        "rimless-wheel",
        "--slope-deg",
        "4:8:5",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let points = v["points"].as_array().unwrap();
    assert_eq!(points.len(), 5);
    for p in points {
        assert!(
            (p["spectral_radius"].as_f64().unwrap() - 0.5).abs() < 1e-9,
            "{p}"
        );
    }
}

/// `simulate linkage`: the multipliers' third route, direct simulation — the rimless wheel's
/// distance to its rolling cycle halves per strike (cos² 2α = 0.5); the compass linkage walks
/// the hand-written compass's steps (the same strike times).
#[test]
fn simulate_linkage_contracts_at_the_multiplier() {
    let sim = |scenario: &str, steps: &str, perturb: &str| {
        orbitscope(&[
            "simulate",
            "linkage",
            "--scenario",
            scenario,
            "--steps",
            steps,
            "--perturb",
            perturb,
        ])
    };
    let (code, out, err) = sim("rimless-wheel", "8", "0.1");
    assert_eq!(code, 0, "{err}");
    let last = out.lines().last().unwrap();
    let ratio: f64 = last.split_whitespace().last().unwrap().parse().unwrap();
    assert!((ratio - 0.5).abs() < 1e-3, "{out}");
    let (code, out, err) = sim("compass-linkage", "12", "0,0.02,-0.05");
    assert_eq!(code, 0, "{err}");
    let (_, hand, _) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "12",
        "--perturb",
        "dq1=0.02,dq2=-0.05",
    ]);
    // The second column of the last row: the time of the 12th strike.
    let last_time = |text: &str| {
        text.lines()
            .last()
            .and_then(|l| l.split_whitespace().nth(1))
            .map(str::to_string)
    };
    assert_eq!(last_time(&out), last_time(&hand), "{out}\n{hand}");
    let (code, _, err) = orbitscope(&["simulate", "linkage", "--steps", "3", "--perturb", "1,2"]);
    assert_eq!(code, 1);
    assert!(err.contains("--perturb must be 3"), "{err}");
}

/// Issue 18: `simulate compass --tol` walks at the given tolerance (the peers' 1e-10) and
/// refuses one out of range; the default stays 1e-12.
#[test]
fn simulate_takes_a_tolerance_and_refuses_a_bad_one() {
    let last = |out: &str| -> Vec<f64> {
        out.lines()
            .last()
            .unwrap()
            .split_whitespace()
            .skip(3)
            .take(4)
            .map(|v| v.parse().unwrap())
            .collect()
    };
    let (code, fine, err) = orbitscope(&["simulate", "compass", "--steps", "20"]);
    assert_eq!(code, 0, "{err}");
    let (code, coarse, err) =
        orbitscope(&["simulate", "compass", "--steps", "20", "--tol", "1e-10"]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (last(&fine), last(&coarse));
    assert_eq!(a.len(), 4);
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-7, "{a:?} vs {b:?}");
    }
    let (code, _, err) = orbitscope(&["simulate", "compass", "--steps", "2", "--tol", "0.1"]);
    assert_ne!(code, 0);
    assert!(err.contains("--tol must lie in [1e-14, 1e-4]"), "{err}");
}

/// `orbitscope methods`: every cell it marks ✓ runs as `orbitscope VERB --scenario NAME`
/// (with small options: two steps, a 2 × 2 basin of two returns, the period-1 branch), and
/// every other cell's command line fails with the table's reason, before computing anything.
#[test]
fn every_cell_of_the_method_table_runs_or_says_why_not() {
    use orbitscope::cli::{Cell, methods};
    use orbitscope::verbs::Verb;
    let table = methods();
    assert_eq!(
        table.len(),
        orbitscope::registry::scenarios().count(),
        "a row per registered scenario"
    );
    let mut ran = 0;
    for (scenario, cells) in &table {
        let name = scenario.name();
        for (verb, cell) in Verb::ALL.into_iter().zip(cells) {
            let mut args = vec![verb.name(), "--scenario", name];
            args.extend_from_slice(match verb {
                Verb::Simulate => &["--steps", "2"][..],
                Verb::Basin => &["--grid", "2", "--max-steps", "2"][..],
                Verb::Sweep => &["--max-period", "1"][..],
                Verb::Analyze | Verb::Plan => &[][..],
            });
            let (code, out, err) = orbitscope(&args);
            match cell {
                Cell::RunsWith(how) => {
                    assert!(how.contains("--param"), "{how}");
                    // Without the option it fails and says so; with its first named number
                    // over two nearby values it runs.
                    assert_ne!(code, 0, "{args:?}: {out}");
                    assert!(err.contains("--param"), "{args:?}: {err}");
                    let sc = orbitscope::scenario::load(name).unwrap();
                    let (p, v) = sc.system.params(sc.kind, &sc.systems)[0].clone();
                    let range = format!("{p}={v}:{}:2", v + 1e-3 * v.abs().max(1.0));
                    let (code, out, err) =
                        orbitscope(&["sweep", "--scenario", name, "--param", &range]);
                    assert_eq!(code, 0, "{name} {range}: {err}");
                    assert!(out.contains("period_s"), "{out}");
                    ran += 1;
                }
                Cell::Runs => {
                    assert_eq!(code, 0, "{args:?} is marked ✓ but fails: {err}");
                    assert!(!out.trim().is_empty(), "{args:?} prints nothing");
                    ran += 1;
                }
                Cell::No(why) => {
                    assert_eq!(code, 1, "{args:?} is marked empty ({why}) but: {out}{err}");
                    assert!(
                        err.contains(why.as_str()) && err.lines().count() == 1,
                        "{args:?}: {err}"
                    );
                }
            }
        }
    }
    assert!(ran >= 30, "only {ran} cells run");
}

/// `simulate toy`: the resets at t = kπ (θ̈ + θ = 0 returns to θ = 0 after half a period), each
/// θ̇+ the closed-form map v sin v of the one before; above the cycle it creeps back, below it
/// drifts away (the semi-stability); the CSV holds every reset.
#[test]
fn the_toy_simulates_reset_by_reset_as_its_return_map_says() {
    let dir = std::env::temp_dir().join(format!("orbitscope-toy-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let csv = dir.join("toy.csv");
    for (dv, creeps_back) in [("0.05", true), ("-0.05", false)] {
        let perturb = format!("dv={dv}");
        let (code, out, err) = orbitscope(&[
            "simulate",
            "--scenario",
            "toy",
            "--steps",
            "8",
            "--perturb",
            &perturb,
            "--json",
            "--csv",
            csv.to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "{err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let resets = v["resets"].as_array().unwrap();
        assert_eq!(resets.len(), 8);
        let mut previous = v["v0_rad_s"].as_f64().unwrap();
        let mut last_distance = previous - v["v_star_rad_s"].as_f64().unwrap();
        for (k, r) in resets.iter().enumerate() {
            let t = r["t_s"].as_f64().unwrap();
            assert!(
                (t - (k + 1) as f64 * std::f64::consts::PI).abs() < 1e-9,
                "t = {t}"
            );
            let plus = r["v_plus_rad_s"].as_f64().unwrap();
            assert!((plus - previous * previous.sin()).abs() < 1e-10, "{r}");
            let d = r["distance_rad_s"].as_f64().unwrap();
            if creeps_back {
                assert!(
                    0.0 < d && d < last_distance,
                    "back to the cycle: {d} after {last_distance}"
                );
            } else {
                assert!(
                    d < last_distance && d < 0.0,
                    "away from the cycle: {d} after {last_distance}"
                );
            }
            previous = plus;
            last_distance = d;
        }
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(text.lines().count(), 9, "{text}");
        assert!(
            text.starts_with("reset,t_s,v_minus_rad_s,v_plus_rad_s"),
            "{text}"
        );
    }
    let (code, _, err) = orbitscope(&["simulate", "toy", "--steps", "2", "--perturb", "spin=1"]);
    assert_eq!(code, 1);
    assert!(err.contains("unknown name \"spin\""), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `simulate --scenario compass-planned|compass-limping`: the app's live walker, impact after
/// impact; after each full cycle x(0+) is closer to the cycle's start, by the closed loop's
/// spectral radius (found by central differences of the return map: a second route).
#[test]
fn the_planned_compass_walks_back_to_its_cycle_at_its_spectral_radius() {
    for (name, impacts, arcs) in [("compass-planned", 10, 1), ("compass-limping", 12, 2)] {
        let steps = impacts.to_string();
        let (code, out, err) = orbitscope(&[
            "simulate",
            "--scenario",
            name,
            "--steps",
            &steps,
            "--perturb",
            "dq1=0.01",
            "--json",
        ]);
        assert_eq!(code, 0, "{name}: {err}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        let rows = v["impacts"].as_array().unwrap();
        assert_eq!(rows.len(), impacts, "{name}");
        for (k, r) in rows.iter().enumerate() {
            assert_eq!(r["impact"].as_u64(), Some(k as u64 + 1), "{name}");
            assert_eq!(
                r["arc"].as_u64(),
                Some(((k + 1) % arcs) as u64 + 1),
                "{name}"
            );
        }
        let d: Vec<f64> = rows
            .iter()
            .filter_map(|r| r["distance_to_start"].as_f64())
            .collect();
        assert_eq!(
            d.len(),
            impacts / arcs,
            "{name}: one distance per full cycle"
        );
        let rho = v["spectral_radius"].as_f64().unwrap();
        let ratio = d[d.len() - 1] / d[d.len() - 2];
        assert!(
            rho < 1.0 && (ratio - rho).abs() < 0.01 * rho,
            "{name}: {ratio} vs ρ = {rho}"
        );
    }
}

/// A devil stick whose period leaves no propeller cycle (T = 6 s: the planning equations are
/// not defined next to the search's last point) is one clear error, not the SVD's panic.
#[test]
fn a_stick_with_no_propeller_cycle_is_a_clear_error() {
    let (code, text, err) = orbitscope(&["scenario", "dump", "devil-stick"]);
    assert_eq!(code, 0, "{err}");
    let dir = std::env::temp_dir().join(format!("orbitscope-stick6-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("stick6.toml");
    assert!(text.contains("period_s = 0.5"), "{text}");
    std::fs::write(&path, text.replace("period_s = 0.5", "period_s = 6.0")).unwrap();
    let (code, _, err) = orbitscope(&["analyze", "--scenario", path.to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(
        !err.contains("panicked") && err.lines().count() == 1,
        "{err}"
    );
    assert!(
        err.contains("no shape tried has a propeller cycle"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

/// `simulate compass --json`: the same steps as its CSV (one walk, two outputs), on the gait
/// from the gait itself, and a fall is the JSON's `failure`, exit status 1 and one line.
#[test]
fn simulate_compass_json_is_its_csv_and_says_a_fall() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("walk.csv");
    let (code, out, err) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "4",
        "--perturb",
        "dq1=0.01",
        "--json",
        "--csv",
        csv.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(v["failure"].is_null());
    let steps = v["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 4);
    let text = std::fs::read_to_string(&csv).unwrap();
    for (line, s) in text.lines().skip(1).zip(steps) {
        let cells: Vec<f64> = line.split(',').map(|c| c.parse().unwrap()).collect();
        assert_eq!(cells[1], s["t_s"].as_f64().unwrap());
        for k in 0..4 {
            assert_eq!(cells[3 + k], s["x_plus"][k].as_f64().unwrap());
        }
        assert_eq!(cells[7], s["distance_to_gait"].as_f64().unwrap());
    }
    let (code, out, _) = orbitscope(&["simulate", "compass", "--steps", "3", "--json"]);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    for s in v["steps"].as_array().unwrap() {
        assert!(s["distance_to_gait"].as_f64().unwrap() < 1e-10, "{s}");
    }
    let (code, out, err) = orbitscope(&[
        "simulate",
        "compass",
        "--steps",
        "3",
        "--perturb",
        "dq1=2",
        "--json",
    ]);
    assert_eq!(code, 1);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert!(
        v["failure"].as_str().unwrap().contains("fall"),
        "{}",
        v["failure"]
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// A command line that runs a live system (the planned compass's `simulate` steps the app's
/// driver) says why it stopped in one line, without the app's "press R to reset".
#[test]
fn a_live_failure_on_the_command_line_names_no_app_key() {
    let (code, _, err) = crate::common::orbitscope(&[
        "simulate",
        "--scenario",
        "compass-planned",
        "--steps",
        "20",
        "--perturb",
        "dq1=0.5,dq2=2",
    ]);
    assert_eq!(code, 1, "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("simulation stopped at step 1"), "{err}");
    assert!(!err.contains("press R"), "{err}");
}
