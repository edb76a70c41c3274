//! Outputs shown in the docs are what the binary prints: a block after a marker
//! `<!-- output of: orbitscope ARGS -->` (in README.md or docs/*.md) is run, and every line
//! of the block must be a line of its output (trimmed; a block may leave lines out, not change
//! them). A changed digit in the code makes this fail until the doc says the new number.

use crate::common;

const MARKER: &str = "<!-- output of: orbitscope ";

/// (file, line of the marker, the command's arguments, the block's lines) of every marked
/// block in the README and docs/.
fn marked_blocks() -> Vec<(String, usize, Vec<String>, Vec<String>)> {
    let root = env!("CARGO_MANIFEST_DIR");
    let mut files = vec![format!("{root}/README.md")];
    let mut docs: Vec<String> = std::fs::read_dir(format!("{root}/docs"))
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.path().display().to_string()))
        .filter(|p| p.ends_with(".md"))
        .collect();
    docs.sort();
    files.extend(docs);
    let mut out = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, l) in lines.iter().enumerate() {
            let Some(rest) = l.trim().strip_prefix(MARKER) else {
                continue;
            };
            let args: Vec<String> = rest
                .trim_end_matches("-->")
                .split_whitespace()
                .map(String::from)
                .collect();
            // The block: the indented (or fenced) lines after the marker and one blank line.
            let mut block = Vec::new();
            let mut k = i + 1;
            while k < lines.len() && lines[k].trim().is_empty() {
                k += 1;
            }
            let fenced = lines
                .get(k)
                .is_some_and(|l| l.trim_start().starts_with("```"));
            if fenced {
                k += 1;
                while k < lines.len() && !lines[k].trim_start().starts_with("```") {
                    block.push(lines[k].trim().to_string());
                    k += 1;
                }
            } else {
                while k < lines.len() && lines[k].starts_with("    ") {
                    block.push(lines[k].trim().to_string());
                    k += 1;
                }
            }
            block.retain(|l| !l.is_empty());
            out.push((f.clone(), i + 1, args, block));
        }
    }
    out
}

#[test]
fn every_marked_output_in_the_docs_is_what_the_binary_prints() {
    let blocks = marked_blocks();
    assert!(!blocks.is_empty(), "no marked output blocks");
    for (file, line, args, block) in &blocks {
        assert!(
            !block.is_empty(),
            "{file}:{line}: the marker has no block after it"
        );
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let (code, out, err) = common::orbitscope(&argv);
        assert_eq!(
            code,
            0,
            "{file}:{line}: orbitscope {}: {err}",
            args.join(" ")
        );
        let printed: Vec<&str> = out.lines().map(str::trim).collect();
        for shown in block {
            assert!(
                printed.contains(&shown.as_str()),
                "{file}:{line}: `orbitscope {}` does not print the line\n  {shown}\nit prints:\n{out}",
                args.join(" ")
            );
        }
    }
    eprintln!("{} marked output blocks checked", blocks.len());
}
