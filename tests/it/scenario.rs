//! Scenario files: the built-ins parse and round-trip, every error names the file, the line,
//! the field, the value and the allowed range; random edits of a valid file never panic.

use orbitscope::scenario::{builtin_text, load, parse};
use orbitscope::seam::ScenarioError;
use proptest::prelude::*;

#[test]
fn builtins_parse_and_match_their_defaults() {
    let names: Vec<_> = orbitscope::registry::builtins()
        .map(|b| b.scenario.name())
        .collect();
    // The menu is the registry's, in its order (no list of names here): the compass first
    // (what the app opens), no name twice, each built-in file of the kind its entry names.
    assert_eq!(names.first(), Some(&"compass"), "{names:?}");
    let mut unique = names.clone();
    unique.sort_unstable();
    unique.dedup();
    assert_eq!(unique.len(), names.len(), "{names:?}");
    for b in orbitscope::registry::builtins() {
        let (name, text) = (b.scenario.name(), b.toml);
        let s = parse(name, text).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(s.kind, b.scenario, "{name}");
        assert_eq!(load(name).unwrap(), s);
    }
    let c = load("compass").unwrap();
    assert_eq!(c.kind, orbitscope::systems::compass::PASSIVE);
    assert_eq!(
        c.config::<orbitscope::systems::compass::CompassConfig>()
            .params,
        orbitscope::systems::compass::model::CompassParams::default()
    );
    let a = load("compass-lqr").unwrap();
    assert_eq!(a.kind, orbitscope::systems::compass::ACTUATED);
    assert!(
        (a.config::<orbitscope::systems::compass::CompassConfig>()
            .params
            .slope_rad
            - 4.6f64.to_radians())
        .abs()
            < 1e-15
    );
    let ac: orbitscope::systems::compass::CompassConfig = a.config();
    assert_eq!(ac.lqr_weights.q, [1.0, 10.0, 1.0]);
    assert!(ac.controller_on);
    assert_eq!(
        load("toy").unwrap().kind,
        orbitscope::systems::toy::SCENARIO
    );
    // The planned compass's files say what its defaults are.
    for (name, kind) in [
        ("compass-planned", orbitscope::systems::planned::ONE_JUMP),
        ("compass-limping", orbitscope::systems::planned::TWO_JUMPS),
    ] {
        let p = load(name).unwrap();
        assert_eq!(p.kind, kind);
        assert_eq!(
            p.config::<orbitscope::systems::planned::PlannedConfig>(),
            orbitscope::systems::planned::PlannedConfig::default()
        );
    }
    let e = err("[scenario]\nkind = \"compass-limping\"\n[plan]\nstep_rad = 0.9\n");
    assert!(e.contains("step_rad") && e.contains("(0.02, 0.6)"), "{e}");
    let e = err("[scenario]\nkind = \"compass-planned\"\n[plan]\nvhc = \"spline:3\"\n");
    assert!(e.contains("vhc") && e.contains("bezier:K"), "{e}");
}

fn err(text: &str) -> String {
    match parse("my.toml", text) {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn errors_name_file_line_field_value_and_range() {
    let base = builtin_text("compass").unwrap();
    // Unknown field, with a suggestion.
    let e = err(&base.replace("leg_mass_kg = 5.0", "leg_mas_kg = 5.0"));
    assert!(e.starts_with("my.toml:13:"), "{e}");
    assert!(
        e.contains("unknown field `leg_mas_kg`") && e.contains("did you mean `leg_mass_kg`"),
        "{e}"
    );
    // Out of range.
    let e = err(&base.replace("hip_mass_kg = 10.0", "hip_mass_kg = -3.0"));
    assert_eq!(
        e,
        "my.toml:15: walker.hip_mass_kg = -3 is out of range: it must be in [0, 1000] kg"
    );
    let e = err(&base.replace("slope_rad = 0.05", "slope_rad = 1.0"));
    assert!(
        e.starts_with("my.toml:24: walker.slope_rad = 1 is out of range"),
        "{e}"
    );
    // Wrong type.
    let e = err(&base.replace("a_m = 0.5", "a_m = \"half\""));
    assert!(e.starts_with("my.toml:17:"), "{e}");
    // Unknown kind, both slopes, controller ranges.
    assert!(err("[scenario]\nkind = \"walker\"\n").contains("scenario.kind = \"walker\""));
    assert!(
        err("[scenario]\nkind = \"compass\"\n[walker]\nslope_rad = 0.1\nslope_deg = 3\n")
            .contains("walker.slope_deg")
    );
    let e = err("[scenario]\nkind = \"compass-lqr\"\n[controller]\nr = 0\n");
    assert_eq!(
        e,
        "my.toml:4: controller.r = 0 is out of range: it must be > 0"
    );
    assert!(
        err("[scenario]\nkind = \"compass-lqr\"\n[controller]\nq = [1, -1, 1]\n")
            .contains("controller.q")
    );
    // Syntax error and a missing section.
    assert!(err("[scenario\nkind = 3").starts_with("my.toml:1:"));
    assert!(err("[walker]\na_m = 1.0\n").contains("scenario"));
    // Files.
    match load("/nonexistent/dir/s.toml") {
        Err(ScenarioError::Unknown { name, .. }) => assert_eq!(name, "/nonexistent/dir/s.toml"),
        other => panic!("{other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// Random byte edits of a valid file: an error or a valid scenario, never a panic.
    #[test]
    fn edited_files_never_panic(pos in 0usize..800, len in 0usize..12, junk in "[ -~\\n]{0,12}") {
        let base = builtin_text("compass-lqr").unwrap();
        let mut text: String = base.chars().collect();
        let p = pos.min(text.len());
        let p = (0..=p).rev().find(|i| text.is_char_boundary(*i)).unwrap_or(0);
        let end = (p + len).min(text.len());
        let end = (end..=text.len()).find(|i| text.is_char_boundary(*i)).unwrap_or(text.len());
        text.replace_range(p..end, &junk);
        if let Ok(s) = parse("fuzz.toml", &text) {
            prop_assert!(s.config::<orbitscope::systems::compass::CompassConfig>().params.validate().is_ok());
        }
    }

    /// Random walker values: accepted exactly when the walker validates, with a message naming
    /// the field otherwise.
    #[test]
    fn random_values_are_validated(m in -10.0f64..20.0, mh in -10.0f64..30.0, a in -1.0f64..2.0, psi in -1.0f64..1.0) {
        let text = format!("[scenario]\nkind = \"compass\"\n[walker]\nleg_mass_kg = {m}\nhip_mass_kg = {mh}\na_m = {a}\nslope_rad = {psi}\n");
        let p = orbitscope::systems::compass::model::CompassParams { leg_mass_kg: m, hip_mass_kg: mh, a_m: a, slope_rad: psi, ..Default::default() };
        match parse("r.toml", &text) {
            Ok(s) => prop_assert!(p.validate().is_ok() && s.config::<orbitscope::systems::compass::CompassConfig>().params == p),
            Err(e) => {
                prop_assert!(p.validate().is_err());
                prop_assert!(e.to_string().starts_with("r.toml:"), "{}", e);
            }
        }
    }
}

#[test]
fn devil_stick_scenario_loads_and_its_errors_name_the_field() {
    let sc = orbitscope::scenario::load("devil-stick").unwrap();
    assert_eq!(sc.kind, orbitscope::systems::devil_stick::SCENARIO);
    assert_eq!(
        sc.config::<orbitscope::systems::devil_stick::StickConfig>()
            .scenario
            .params
            .friction_coeff,
        0.6
    );
    assert_eq!(
        sc.config::<orbitscope::systems::devil_stick::StickConfig>()
            .scenario
            .weights
            .r,
        [1.0, 1.0]
    );
    let err = |text: &str| {
        orbitscope::scenario::parse("s.toml", text)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let head = "[scenario]\nkind = \"devil-stick\"\n";
    assert!(
        err(&format!("{head}[stick]\nmass_kg = -1\n")).contains("s.toml:4: stick.mass_kg = -1")
    );
    assert!(err(&format!("{head}[controller]\nq = [1, 2, 3]\n")).contains("five numbers"));
    assert!(err(&format!("{head}[controller]\nr = 1\n")).contains("two numbers"));
    assert!(err(&format!("{head}[propeller]\nperiod_s = 0\n")).contains("propeller.period_s"));
    assert!(
        err(&format!("{head}[stick]\nfriction_coef = 0.5\n"))
            .contains("did you mean `friction_coeff`")
    );
}

/// The toy's [toy] section: its values arrive, and a bad one is refused with its place.
#[test]
fn toy_section_is_validated() {
    let text = "[scenario]\nkind = \"toy\"\n[toy]\ncycle = 2\nperturbation_rad_s = -0.1\n";
    let s = parse("t.toml", text).unwrap();
    assert_eq!(
        s.config::<orbitscope::systems::toy::ToySettings>().cycle_n,
        2
    );
    assert_eq!(
        s.config::<orbitscope::systems::toy::ToySettings>()
            .perturbation_rad_s,
        -0.1
    );
    for (bad, says) in [
        ("cycle = 9", "cycle"),
        ("cycle = -1", "cycle"),
        ("perturbation_rad_s = 3.0", "perturbation_rad_s"),
        ("spin = 1", "spin"),
    ] {
        let text = format!("[scenario]\nkind = \"toy\"\n[toy]\n{bad}\n");
        let e = parse("t.toml", &text).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("t.toml"), "{bad}: {e}");
    }
    let e = parse(
        "c.toml",
        "[scenario]\nkind = \"compass\"\n[toy]\ncycle = 1\n",
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("toy"), "{e}");
}

#[test]
fn a_scenario_names_its_numbers_and_its_system_sets_them() {
    use orbitscope::systems::compass::CompassConfig;
    let sc = orbitscope::scenario::load("compass").unwrap();
    let names: Vec<String> = sc
        .system
        .params(sc.kind, &sc.systems)
        .iter()
        .map(|p| p.0.clone())
        .collect();
    assert_eq!(
        names,
        [
            "walker.slope_rad",
            "walker.leg_mass_kg",
            "walker.hip_mass_kg",
            "walker.a_m",
            "walker.b_m",
            "walker.gravity_m_s2"
        ]
    );
    let file = sc.config::<CompassConfig>().params;
    assert!(
        sc.system
            .params(sc.kind, &sc.systems)
            .contains(&("walker.slope_rad".to_string(), file.slope_rad))
    );
    let mut c = sc.systems.clone();
    sc.system
        .set_params(
            sc.kind,
            &[("walker.slope_rad", 0.06), ("walker.leg_mass_kg", 6.0)],
            &mut c,
        )
        .unwrap();
    let p = c.get::<CompassConfig>().params;
    assert_eq!((p.slope_rad, p.leg_mass_kg), (0.06, 6.0));
    assert_eq!(p.hip_mass_kg, file.hip_mass_kg);
    // An unknown name and a value out of range are errors that leave the configuration alone.
    let before = c.clone();
    let e = sc
        .system
        .set_params(sc.kind, &[("walker.slope", 0.06)], &mut c)
        .unwrap_err();
    assert!(
        e.starts_with(
            "walker.slope is not a parameter of compass scenarios (they have walker.slope_rad, "
        ),
        "{e}"
    );
    let e = sc
        .system
        .set_params(
            sc.kind,
            &[("walker.slope_rad", 0.07), ("walker.leg_mass_kg", -1.0)],
            &mut c,
        )
        .unwrap_err();
    assert!(e.starts_with("invalid walker parameters"), "{e}");
    assert_eq!(c, before);
    // The planned compass has the walker's and its plan's step angle.
    let planned = orbitscope::scenario::load("compass-planned").unwrap();
    let planned_names: Vec<String> = planned
        .system
        .params(planned.kind, &planned.systems)
        .iter()
        .map(|p| p.0.clone())
        .collect();
    assert_eq!(planned_names[..6], names[..]);
    assert_eq!(planned_names[6..], ["plan.step_rad"]);
    // The stick names its file's numbers; a value out of its range is refused with the file
    // reader's words, and the configuration is left as it was.
    let stick = orbitscope::scenario::load("devil-stick").unwrap();
    let stick_names: Vec<String> = stick
        .system
        .params(stick.kind, &stick.systems)
        .into_iter()
        .map(|p| p.0)
        .collect();
    for n in [
        "stick.hand_radius_m",
        "stick.friction_coeff",
        "propeller.period_s",
    ] {
        assert!(stick_names.iter().any(|s| s == n), "{n} in {stick_names:?}");
    }
    let mut s = stick.systems.clone();
    let e = stick
        .system
        .set_params(stick.kind, &[("stick.hand_radius_m", 0.8)], &mut s)
        .unwrap_err();
    assert_eq!(
        e,
        "stick.hand_radius_m = 0.8 must be > 0 m and shorter than the stick"
    );
    assert!(s == stick.systems);
    // Reading a number and setting it back leaves every system's configuration as it was.
    for b in orbitscope::registry::builtins() {
        let sc = orbitscope::scenario::load(b.scenario.name()).unwrap();
        let params = sc.system.params(sc.kind, &sc.systems);
        let values: Vec<(&str, f64)> = params.iter().map(|(n, v)| (n.as_str(), *v)).collect();
        let mut c = sc.systems.clone();
        sc.system.set_params(sc.kind, &values, &mut c).unwrap();
        assert_eq!(
            sc.system.params(sc.kind, &c),
            params,
            "{}",
            b.scenario.name()
        );
    }
}
