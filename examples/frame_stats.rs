//! Where an app frame's GPU time goes on the adapter at hand (lavapipe here): `cargo run
//! --release --example frame_stats [-- WxH]` composes the everything-on frame (the surface Z,
//! x⊥(t), the linearization window, the tour's caption) and prints egui's meshes (triangles,
//! textured triangles, covered pixels) and the time of the scene alone, the scene with each
//! egui mesh alone, the whole frame without and with the read-back. Medians of 30 frames.
//! With `FRAME_PNG=F`, the frame is also written to F; with `FRAME_NO_CACHE=1`, the region
//! cache is off (every frame drawn in full); with `FRAME_PROFILE=standard|software`, that
//! render profile instead of the adapter's.
//! `-- WxH N` renders N whole frames and prints nothing: under `valgrind --tool=callgrind`,
//! the count for N minus the count for 0, over N, is one frame's instructions (all threads).

use std::time::Instant;

use orbitscope::app::frame::snapshot_after;
use orbitscope::app::{OffscreenApp, UiModel};
use orbitscope::seam::{Command, SessionConfig};

/// Triangles, textured triangles and covered pixels (sum of triangle areas) of a mesh.
fn mesh_stats(m: &egui::Mesh) -> (usize, usize, f64) {
    let (mut tris, mut textured, mut area) = (0, 0, 0.0);
    for t in m.indices.chunks_exact(3) {
        let v = [t[0], t[1], t[2]].map(|i| &m.vertices[i as usize]);
        let (a, b) = (v[1].pos - v[0].pos, v[2].pos - v[0].pos);
        area += 0.5 * (a.x * b.y - a.y * b.x).abs() as f64;
        tris += 1;
        if v.iter().any(|v| v.uv != egui::epaint::WHITE_UV) {
            textured += 1;
        }
    }
    (tris, textured, area)
}

/// Median wall time of `n` calls, ms.
fn median_ms(n: usize, mut f: impl FnMut() -> anyhow::Result<()>) -> anyhow::Result<f64> {
    let mut ms = Vec::with_capacity(n);
    for _ in 0..n {
        let t0 = Instant::now();
        f()?;
        ms.push(t0.elapsed().as_secs_f64() * 1e3);
    }
    ms.sort_by(f64::total_cmp);
    Ok(ms[n / 2])
}

fn main() -> anyhow::Result<()> {
    let size = match std::env::args().nth(1) {
        Some(s) => {
            let (w, h) = s
                .split_once('x')
                .ok_or_else(|| anyhow::anyhow!("size WxH"))?;
            [w.parse()?, h.parse()?]
        }
        None => [1280, 800],
    };
    let profile = match std::env::var("FRAME_PROFILE").as_deref() {
        Ok("standard") => Some(orbitscope::render::RenderProfile::Standard),
        Ok("software") => Some(orbitscope::render::RenderProfile::Software),
        Ok(other) => anyhow::bail!("FRAME_PROFILE={other:?}: standard or software"),
        Err(_) => None,
    };
    let mut app = OffscreenApp::with_profile(size, profile)?;
    // FRAME_NO_CACHE=1: every frame drawn in full (the region cache off).
    app.set_cache_regions(std::env::var_os("FRAME_NO_CACHE").is_none());
    println!("adapter: {}", app.gpu.adapter_summary());
    let lin = snapshot_after(
        SessionConfig::default(),
        &[Command::ComputeLinearization],
        1.0,
    )?;
    let mut all = UiModel::new(Default::default(), 1.0);
    all.every_view_on()?;
    app.render(&mut all, &lin, 1.0)?;
    let mut frame = app.compose(&mut all, &lin, 1.0);
    if let Ok(path) = std::env::var("FRAME_PNG") {
        // The everything-on frame as a PNG (to see what is measured).
        let rgba = app.render_composed(&frame)?;
        orbitscope::render::offscreen::write_png(path.as_ref(), size, &rgba)?;
    }
    if let Some(n) = std::env::args().nth(2) {
        // `frame_stats WxH N`: N whole frames and nothing else (for callgrind: N minus 0).
        let part = std::env::var("FRAME_PART").unwrap_or_default();
        for _ in 0..n.parse::<usize>()? {
            let f = app.compose(&mut all, &lin, 1.0);
            match part.as_str() {
                "compose" => {}
                "scene" => app.render_parts(None, false).map(drop)?,
                "gpu" => app.render_parts(Some(&f), false).map(drop)?,
                p if p.starts_with("mesh") => {
                    let k: usize = p[4..].parse()?;
                    let mut f = f;
                    f.primitives = vec![f.primitives[k].clone()];
                    app.render_parts(Some(&f), false).map(drop)?
                }
                _ => app.render_composed(&f).map(drop)?,
            }
        }
        return Ok(());
    }
    app.render_composed(&frame)?;
    println!("region cache (a repeated frame): {:?}", app.cache_stats());
    println!(
        "backgrounds the clear stands for: {}",
        app.cleared_backgrounds()
    );
    let (v, t, l, p) = app.draw_list().counts();
    println!(
        "scene: {v} viewports, {t} triangles, {l} line segments ({} drawn, chains joined), {p} plane vertices",
        app.line_segments_drawn()
    );
    for vp in &app.draw_list().viewports {
        let r = vp.frame.unwrap_or(vp.rect);
        println!(
            "  viewport at ({:.0}, {:.0}) {:.0}x{:.0}: {} triangles, {} line segments, {} planes",
            r.x,
            r.y,
            r.w,
            r.h,
            vp.shapes.len() / 3,
            vp.lines.len(),
            vp.planes.len() / 6
        );
    }
    let n = 30;
    let scene = median_ms(n, || app.render_parts(None, false).map(drop))?;
    println!("scene alone: {scene:.2} ms");
    let prims = std::mem::take(&mut frame.primitives);
    frame.textures_delta = Default::default();
    let (mut tris, mut textured, mut area) = (0, 0, 0.0);
    for (i, prim) in prims.iter().enumerate() {
        let egui::epaint::Primitive::Mesh(m) = &prim.primitive else {
            continue;
        };
        let s = mesh_stats(m);
        (tris, textured, area) = (tris + s.0, textured + s.1, area + s.2);
        frame.primitives = vec![prim.clone()];
        let ms = median_ms(n, || app.render_parts(Some(&frame), false).map(drop))?;
        let r = prim.clip_rect;
        println!(
            "egui mesh {i}: {} triangles ({} textured), {:.0} px, clip [{:.0}, {:.0}]–[{:.0}, {:.0}]: scene + it {ms:.2} ms (+{:.2})",
            s.0,
            s.1,
            s.2,
            r.min.x,
            r.min.y,
            r.max.x,
            r.max.y,
            ms - scene
        );
    }
    let px = (size[0] * size[1]) as f64;
    println!(
        "egui: {tris} triangles ({textured} textured), {area:.0} px = {:.2} screens",
        area / px
    );
    frame.primitives = prims;
    let gpu = median_ms(n, || app.render_parts(Some(&frame), false).map(drop))?;
    let read = median_ms(n, || app.render_parts(Some(&frame), true).map(drop))?;
    let compose = median_ms(n, || {
        app.compose(&mut all, &lin, 1.0);
        Ok(())
    })?;
    println!(
        "scene + egui {gpu:.2} ms; with the read-back {read:.2} ms; the CPU half (compose) {compose:.2} ms"
    );
    Ok(())
}
