//! The files an open project is expected to have (issue 39): the two licenses the package
//! declares, a citation whose version and licenses are the package's, and a contributing guide
//! that names the test command the README gives.

use std::path::Path;

fn read(name: &str) -> String {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    std::fs::read_to_string(&p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn the_licenses_and_the_citation_match_the_package() {
    assert_eq!(env!("CARGO_PKG_LICENSE"), "MIT OR Apache-2.0");
    assert!(read("LICENSE-MIT").contains("Permission is hereby granted, free of charge"));
    let apache = read("LICENSE-APACHE");
    assert!(apache.contains("Apache License") && apache.contains("Version 2.0, January 2004"));
    let cff = read("CITATION.cff");
    assert!(cff.starts_with("# ") && cff.contains("cff-version: 1.2.0"));
    assert!(
        cff.contains(&format!("version: \"{}\"", env!("CARGO_PKG_VERSION"))),
        "CITATION.cff's version is not the package's {}",
        env!("CARGO_PKG_VERSION")
    );
    for l in ["  - MIT", "  - Apache-2.0"] {
        assert!(cff.contains(l), "CITATION.cff lists the licenses ({l})");
    }
}

#[test]
fn the_contributing_guide_gives_the_readmes_test_command() {
    let guide = read("CONTRIBUTING.md");
    assert!(read("README.md").contains("./scripts/test.sh"));
    assert!(guide.contains("./scripts/test.sh"));
    for bench in ["walker", "devil_stick", "render", "tour"] {
        assert!(
            Path::new(env!("CARGO_MANIFEST_DIR"))
                .join(format!("benches/{bench}.rs"))
                .exists(),
            "CONTRIBUTING.md names the bench {bench}"
        );
    }
}
