//! The layering: the numerical core (`dynamics`, `models`, `methods`), the seam, the live
//! engine, the shell, the scenario loader and the systems' numerical files (everything under `systems/` but a
//! system's `view.rs`/`panel.rs`/`cli.rs`) compile without any GPU or UI crate — nothing there names
//! egui, wgpu, winit or glam, nor the renderer or the app.

use std::path::Path;

/// Words that would pull a GPU or UI crate (or the layers that use them) into the core.
const FORBIDDEN: [&str; 6] = [
    "egui",
    "wgpu",
    "winit",
    "glam",
    "crate::render",
    "crate::app",
];

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let p = entry.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|e| e == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn the_numerical_core_and_the_live_simulation_use_no_gpu_or_ui_crate() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    for dir in [
        "dynamics", "models", "methods", "seam", "live", "shell", "systems",
    ] {
        rust_files(&root.join(dir), &mut files);
    }
    // A system's views, panels and command line are the UI side of its folder.
    files.retain(|f| {
        !f.file_name()
            .is_some_and(|n| n == "view.rs" || n == "panel.rs" || n == "cli.rs")
    });
    assert!(
        files.iter().any(|f| f.ends_with("systems/compass/live.rs")),
        "the systems' live parts are checked"
    );
    files.push(root.join("scenario.rs"));
    assert!(files.len() > 20, "found only {files:?}");
    let mut offences = Vec::new();
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        for (n, line) in text.lines().enumerate() {
            // Code only: doc and line comments may mention the layers they stay out of.
            let code = line.split("//").next().unwrap_or("");
            for word in FORBIDDEN {
                if code.contains(word) {
                    offences.push(format!("{}:{}: {}", f.display(), n + 1, line.trim()));
                }
            }
        }
    }
    assert!(
        offences.is_empty(),
        "GPU/UI names in the core:\n{}",
        offences.join("\n")
    );
}

/// The code of `f` without comments, line by line.
fn code_lines(f: &Path) -> Vec<(usize, String)> {
    std::fs::read_to_string(f)
        .unwrap()
        .lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.split("//").next().unwrap_or("").to_string()))
        .collect()
}

/// The lines of `files` whose code names one of `words`.
fn naming(files: &[std::path::PathBuf], words: &[&str]) -> Vec<String> {
    let mut out = Vec::new();
    for f in files {
        for (n, code) in code_lines(f) {
            if words.iter().any(|w| code.contains(w)) {
                out.push(format!("{}:{n}: {}", f.display(), code.trim()));
            }
        }
    }
    out
}

#[test]
fn nothing_below_the_app_reaches_up_into_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    // The app itself and the binary; the systems' panels draw with `crate::panel`.
    files.retain(|f| !f.starts_with(root.join("app")) && !f.ends_with("main.rs"));
    assert!(
        files.iter().any(|f| f.ends_with("systems/compass/cli.rs"))
            && files.iter().any(|f| f.ends_with("figure/plot.rs")),
        "the command lines and the figures are checked"
    );
    let up = naming(&files, &["crate::app"]);
    assert!(
        up.is_empty(),
        "imports of the app from below it:\n{}",
        up.join("\n")
    );
}

#[test]
fn the_renderer_and_the_figures_draw_plain_data() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root.join("render"), &mut files);
    rust_files(&root.join("figure"), &mut files);
    assert!(files.len() > 10, "found only {files:?}");
    let up = naming(
        &files,
        &["crate::app", "crate::systems", "crate::live", "crate::cli"],
    );
    assert!(
        up.is_empty(),
        "the renderer or a figure names a system, the live shell or the app:\n{}",
        up.join("\n")
    );
}

/// The `crate::NAME` paths the code of `files` names, with where.
fn crate_paths(files: &[std::path::PathBuf]) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for f in files {
        for (n, code) in code_lines(f) {
            let mut rest = code.as_str();
            while let Some(k) = rest.find("crate::") {
                rest = &rest[k + "crate::".len()..];
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                out.push((name, format!("{}:{n}", f.display())));
            }
        }
    }
    out
}

#[test]
fn the_core_imports_only_the_core_and_the_drawing_only_the_core() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let core = [
        "dynamics", "models", "methods", "table", "output", "input", "shard", "outln", "out",
    ];
    let mut files = Vec::new();
    for dir in ["dynamics", "models", "methods"] {
        rust_files(&root.join(dir), &mut files);
    }
    for file in ["table.rs", "output.rs", "input.rs", "shard.rs"] {
        files.push(root.join(file));
    }
    let bad: Vec<String> = crate_paths(&files)
        .into_iter()
        .filter(|(name, _)| !core.contains(&name.as_str()))
        .map(|(name, at)| format!("{at}: crate::{name}"))
        .collect();
    assert!(
        bad.is_empty(),
        "the core names a layer above it:\n{}",
        bad.join("\n")
    );
    let mut drawing = Vec::new();
    rust_files(&root.join("render"), &mut drawing);
    rust_files(&root.join("figure"), &mut drawing);
    let bad: Vec<String> = crate_paths(&drawing)
        .into_iter()
        .filter(|(name, _)| !core.contains(&name.as_str()) && name != "render" && name != "figure")
        .map(|(name, at)| format!("{at}: crate::{name}"))
        .collect();
    assert!(
        bad.is_empty(),
        "the renderer or a figure names a layer above them:\n{}",
        bad.join("\n")
    );
}

/// The unit of the module graph a file belongs to: its top-level module, or
/// `systems::NAME` for a system's folder.
fn unit_of(root: &Path, f: &Path) -> String {
    let rel = f.strip_prefix(root).unwrap();
    let parts: Vec<String> = rel
        .iter()
        .map(|p| p.to_string_lossy().trim_end_matches(".rs").to_string())
        .collect();
    match parts.as_slice() {
        [s, name, ..] if s == "systems" && name != "mod" => format!("systems::{name}"),
        [first, ..] => first.clone(),
        [] => String::new(),
    }
}

/// The units a `crate::` path names: `crate::a::b` names `a` (or `systems::b`), and a braced
/// list `crate::a::{b, c::d}` names each of its modules.
fn units_named(code: &str, systems: &[String]) -> Vec<String> {
    let unit = |a: &str, b: Option<&str>| match (a, b) {
        ("systems", Some(b)) if systems.iter().any(|s| s == b) => format!("systems::{b}"),
        _ => a.to_string(),
    };
    let ident = |s: &str| -> String {
        s.chars()
            .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
            .collect()
    };
    let mut out = Vec::new();
    let mut rest = code;
    while let Some(k) = rest.find("crate::") {
        rest = &rest[k + "crate::".len()..];
        if let Some(list) = rest.strip_prefix('{') {
            for item in list.split('}').next().unwrap_or("").split(',') {
                let item = item.trim();
                let a = ident(item);
                let b = item.strip_prefix(&format!("{a}::")).map(ident);
                out.push(unit(&a, b.as_deref()));
            }
            continue;
        }
        let a = ident(rest);
        let after = &rest[a.len()..];
        match after.strip_prefix("::{") {
            Some(list) => {
                for item in list.split('}').next().unwrap_or("").split(',') {
                    out.push(unit(&a, Some(&ident(item.trim()))));
                }
            }
            None => {
                let b = after.strip_prefix("::").map(ident);
                out.push(unit(&a, b.as_deref()));
            }
        }
    }
    out
}

#[test]
fn no_module_imports_one_of_its_importers() {
    use std::collections::{BTreeMap, BTreeSet};
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&root, &mut files);
    files.retain(|f| !f.ends_with("main.rs"));
    let systems: Vec<String> = std::fs::read_dir(root.join("systems"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().is_dir())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .collect();
    assert!(systems.len() >= 6, "found systems {systems:?}");
    // unit -> unit -> one file that makes the edge
    let mut edges: BTreeMap<String, BTreeMap<String, String>> = BTreeMap::new();
    for f in &files {
        let from = unit_of(&root, f);
        for (n, code) in code_lines(f) {
            for to in units_named(&code, &systems) {
                if !to.is_empty() && to != from {
                    edges
                        .entry(from.clone())
                        .or_default()
                        .entry(to)
                        .or_insert_with(|| format!("{}:{n}", f.display()));
                }
            }
        }
    }
    assert!(
        edges["registry"].contains_key("systems::compass"),
        "the scan sees the registry's systems: {:?}",
        edges["registry"]
    );
    // A circle: a unit that reaches itself again. Report each with its path.
    let mut circles = BTreeSet::new();
    for start in edges.keys() {
        let mut stack = vec![(start.clone(), vec![start.clone()])];
        let mut seen = BTreeSet::new();
        while let Some((u, path)) = stack.pop() {
            for (v, at) in edges.get(&u).into_iter().flatten() {
                if v == start {
                    let mut ring = path.clone();
                    ring.push(format!("{v} (at {at})"));
                    circles.insert(ring.join(" -> "));
                } else if seen.insert(v.clone()) {
                    let mut p = path.clone();
                    p.push(v.clone());
                    stack.push((v.clone(), p));
                }
            }
        }
    }
    assert!(
        circles.is_empty(),
        "modules that import one of their importers:\n{}",
        circles.into_iter().collect::<Vec<_>>().join("\n")
    );
}

#[test]
fn below_the_registry_nothing_names_it_or_what_stands_on_it() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    for dir in ["seam", "live", "systems", "panel", "verbs"] {
        rust_files(&root.join(dir), &mut files);
    }
    let up = naming(
        &files,
        &[
            "crate::registry",
            "crate::shell",
            "crate::cli::",
            "crate::scenario::",
            "crate::app",
        ],
    );
    assert!(
        up.is_empty(),
        "below the registry, a name of the registry or the shell above it:\n{}",
        up.join("\n")
    );
}
