//! Every WGSL file in `shaders/` parses and validates with naga (the compiler inside wgpu).

#[test]
fn all_shaders_validate() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("shaders");
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("wgsl") {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let module = naga::front::wgsl::parse_str(&src)
            .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&src)));
        naga::valid::Validator::new(
            naga::valid::ValidationFlags::all(),
            naga::valid::Capabilities::empty(),
        )
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
        let entry_points: &[&str] = if path.ends_with("egui.wgsl") {
            &[
                "vs_main",
                "fs_gamma",
                "fs_linear",
                "fs_solid_gamma",
                "fs_solid_linear",
            ]
        } else if path.ends_with("region_cache.wgsl") {
            &["vs_full", "fs_copy"]
        } else {
            &["vs_main", "fs_main"]
        };
        for &ep in entry_points {
            assert!(
                module.entry_points.iter().any(|e| e.name == ep),
                "{} lacks {ep}",
                path.display()
            );
        }
        n += 1;
    }
    assert_eq!(n, 5, "lines, shapes, planes, egui, region_cache");
    // The shaders the passes compile are these files.
    assert_eq!(
        orbitscope::render::lines::WGSL,
        std::fs::read_to_string(dir.join("lines.wgsl")).unwrap()
    );
    assert_eq!(
        orbitscope::render::egui_pass::WGSL,
        std::fs::read_to_string(dir.join("egui.wgsl")).unwrap()
    );
    assert_eq!(
        orbitscope::render::region_cache::WGSL,
        std::fs::read_to_string(dir.join("region_cache.wgsl")).unwrap()
    );
}
