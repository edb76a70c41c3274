//! The files an open project is expected to have (issue 39): the two licenses the package
//! declares, a citation whose version and licenses are the package's, and a contributing guide
//! that names the test command the README gives; the README's commands and the docs' links.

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

/// Every command of the README's "What you can do" runs as shown (an `app` command's options
/// are checked by its `--help`: the window tests run the app itself).
#[test]
fn the_readmes_commands_run_as_shown() {
    let readme = read("README.md");
    let section = readme
        .split("## What you can do")
        .nth(1)
        .and_then(|s| s.split("\n## ").next())
        .expect("the README has a \"What you can do\" section");
    let commands: Vec<&str> = section
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("orbitscope "))
        .map(|l| l.split("  #").next().unwrap_or(l).trim())
        .collect();
    assert!(commands.len() >= 10, "{commands:?}");
    let dir = std::env::temp_dir().join(format!("orbitscope-readme-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for c in commands {
        let mut args: Vec<&str> = c.split_whitespace().collect();
        if args[0] == "app" {
            args.push("--help");
        }
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_orbitscope"))
            .args(&args)
            .current_dir(&dir)
            .output()
            .unwrap();
        assert!(
            o.status.success(),
            "orbitscope {c}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(!o.stdout.is_empty(), "orbitscope {c} printed nothing");
    }
    std::fs::remove_dir_all(&dir).ok();
}

/// Every relative link of the README, the docs and the guides names a file that exists.
#[test]
fn the_docs_links_lead_somewhere() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![
        root.join("README.md"),
        root.join("CONTRIBUTING.md"),
        root.join("CHANGELOG.md"),
        root.join("python/README.md"),
    ];
    for e in std::fs::read_dir(root.join("docs")).unwrap() {
        files.push(e.unwrap().path());
    }
    let mut checked = 0;
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        for part in text.split("](").skip(1) {
            let target = part.split(')').next().unwrap_or("");
            let target = target.split('#').next().unwrap_or("");
            if target.is_empty() || target.contains("://") {
                continue;
            }
            let p = f.parent().unwrap().join(target);
            assert!(
                p.exists(),
                "{}: the link {target} leads nowhere",
                f.display()
            );
            checked += 1;
        }
    }
    assert!(checked >= 15, "{checked} links");
}

/// `orbitscope --help` points to the guides, and each one it names is there.
#[test]
fn the_help_points_to_guides_that_exist() {
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_orbitscope"))
        .arg("--help")
        .output()
        .unwrap();
    let help = String::from_utf8_lossy(&o.stdout);
    let named: Vec<&str> = help
        .split(|c: char| c.is_whitespace() || c == ',')
        .filter(|w| w.ends_with(".md"))
        .collect();
    assert!(named.len() >= 4, "{help}");
    for name in named {
        assert!(
            Path::new(env!("CARGO_MANIFEST_DIR")).join(name).exists(),
            "--help names {name}"
        );
    }
}
