//! The command-line reference, `docs/reference.md`, is the binary's own help: every command's
//! `--help` and every system's under a verb, in the order `orbitscope --help` lists them. This
//! test writes it from the binary and fails when the committed file differs (a changed option,
//! default or help text); `scripts/docs.sh` regenerates it.

use crate::common;

const REFERENCE: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/reference.md");

/// The names listed under `heading` ("Commands:", "Systems:") in a help text, `help` left out.
fn listed(help: &str, heading: &str) -> Vec<String> {
    help.lines()
        .skip_while(|l| l.trim() != heading)
        .skip(1)
        .take_while(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .filter(|n| *n != "help")
        .map(String::from)
        .collect()
}

/// `orbitscope ARGS --help`, which must succeed.
fn help(args: &[&str]) -> String {
    let mut all = args.to_vec();
    all.push("--help");
    let (code, out, err) = common::orbitscope(&all);
    assert_eq!(code, 0, "orbitscope {}: {err}", all.join(" "));
    out
}

/// The reference as the binary prints it.
fn reference() -> String {
    let mut doc = String::from(
        "# Command-line reference\n\n\
         Every command's `--help`, as the binary prints it (written by\n\
         `tests/it/cli_reference.rs`, which fails when this file is stale; `scripts/docs.sh`\n\
         writes it again). The guide to what the commands are for is [cli.md](cli.md).\n",
    );
    let mut section = |title: &str, args: &[&str]| {
        doc.push_str(&format!("\n## `{title}`\n\n```text\n"));
        doc.push_str(help(args).trim_end());
        doc.push_str("\n```\n");
    };
    let root = help(&[]);
    section("orbitscope", &[]);
    let commands = listed(&root, "Commands:");
    assert!(commands.len() >= 10, "{commands:?}");
    for c in &commands {
        section(&format!("orbitscope {c}"), &[c]);
        let text = help(&[c]);
        let mut subs = listed(&text, "Systems:");
        subs.extend(listed(&text, "Commands:"));
        for s in subs {
            section(&format!("orbitscope {c} {s}"), &[c, &s]);
        }
    }
    doc
}

#[test]
fn the_cli_reference_is_the_binarys_own_help() {
    let now = reference();
    // Every verb's systems are in it (the registry's, not a list written here).
    for verb in ["analyze", "simulate", "sweep", "basin"] {
        assert!(
            now.contains(&format!("## `orbitscope {verb} compass`")),
            "{verb}"
        );
    }
    if std::env::var_os("ORBITSCOPE_UPDATE_DOCS").is_some() {
        std::fs::write(REFERENCE, &now).expect("docs/reference.md written");
        return;
    }
    let committed = std::fs::read_to_string(REFERENCE).unwrap_or_default();
    if committed != now {
        let first = committed
            .lines()
            .zip(now.lines())
            .position(|(a, b)| a != b)
            .unwrap_or(committed.lines().count().min(now.lines().count()));
        panic!(
            "docs/reference.md is stale from line {} on (committed: {:?}, the binary: {:?}); run scripts/docs.sh",
            first + 1,
            committed.lines().nth(first),
            now.lines().nth(first)
        );
    }
}
