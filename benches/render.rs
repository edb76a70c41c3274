//! Benchmarks of the app's frame on this machine's adapter (lavapipe on the CI machines).
//!
//! - `frame/compose_1280x720`: the CPU half — egui UI pass, tessellation and the scene build.
//! - `frame/gpu_1280x720`: the GPU half — upload, the shapes/lines/planes/egui passes and the
//!   read-back of 1280×720 RGBA.
//! - `frame/gpu_no_readback_1280x720`, `frame/gpu_scene_only_1280x720`: the breakdown — the
//!   same without the read-back, and the scene passes alone (no egui, no read-back).
//! - `frame/full_1280x720`: both, i.e. one offscreen frame in steady state.
//! - `scene/build`: the scene alone (snapshot → draw list).
//! - `record/gif_encode_1280x720`: one rendered frame quantized (at the recorder's speed) and
//!   LZW-encoded into a GIF frame (the encoder's share of `orbitscope record`'s per-frame cost;
//!   the render's share is `frame/full_1280x720`).
//! - `record/compass_1s_30fps_1280x720`: `orbitscope record` end to end, 30 frames (issue 17's
//!   goal is 5 s × 30 fps ≤ 30 s: five of these).
//! - `worker/slope_to_gait`: latency from sending a slope change to the worker until the
//!   snapshot with the re-solved gait (warm start, 0.1° away) is in the UI's hands.

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

use orbitscope::app::views::build_scene;
use orbitscope::app::{OffscreenApp, UiModel, snapshot_at};
use orbitscope::render::draw::DrawList;
use orbitscope::render::scene::{Layout, SceneOptions};
use orbitscope::seam::{Command, SessionConfig};
use orbitscope::shell::WorkerHandle;
use orbitscope::systems::SnapshotFrames;

fn worker_latency(c: &mut Criterion) {
    let config = SessionConfig {
        playing: false,
        ..Default::default()
    };
    let worker = WorkerHandle::spawn(config, std::sync::Arc::new(|| {})).expect("worker");
    let wait = std::time::Duration::from_secs(10);
    worker
        .wait_for(wait, |s| s.walker().gait.is_some())
        .expect("alive")
        .expect("first gait");
    let mut k = 0u64;
    c.bench_function("worker/slope_to_gait", |b| {
        b.iter(|| {
            k += 1;
            let slope_rad = if k.is_multiple_of(2) { 2.9f64 } else { 3.0 }.to_radians();
            worker.send(Command::SetSlope { slope_rad }).expect("sent");
            let s = worker
                .wait_for(wait, |s| {
                    s.walker()
                        .gait
                        .as_ref()
                        .is_some_and(|g| g.slope_rad == slope_rad)
                })
                .expect("alive")
                .expect("new gait");
            black_box(s.seq)
        })
    });
}

fn benches(c: &mut Criterion) {
    worker_latency(c);
    let snap = snapshot_at(SessionConfig::default(), 1.0).expect("snapshot");
    let mut app = match OffscreenApp::new([1280, 720]) {
        Ok(a) => a,
        Err(e) => {
            eprintln!("no adapter, render benchmarks skipped: {e:#}");
            return;
        }
    };
    eprintln!("adapter: {}", app.gpu.adapter_summary());
    let mut model = UiModel::new(Default::default(), 1.0);
    app.render(&mut model, &snap, 1.0).expect("first frame");
    let (v, t, l, p) = app.draw_list().counts();
    eprintln!("scene: {v} viewports, {t} triangles, {l} line segments, {p} planes");

    let mut g = c.benchmark_group("frame");
    g.sample_size(30);
    g.bench_function("compose_1280x720", |b| {
        b.iter(|| black_box(app.compose(&mut model, &snap, 1.0)))
    });
    let frame = app.compose(&mut model, &snap, 1.0);
    g.bench_function("gpu_1280x720", |b| {
        b.iter(|| black_box(app.render_composed(&frame).expect("render")))
    });
    g.bench_function("gpu_no_readback_1280x720", |b| {
        b.iter(|| black_box(app.render_parts(Some(&frame), false).expect("render")))
    });
    g.bench_function("gpu_scene_only_1280x720", |b| {
        b.iter(|| black_box(app.render_parts(None, false).expect("render")))
    });
    g.bench_function("full_1280x720", |b| {
        b.iter(|| {
            let f = app.compose(&mut model, &snap, 1.0);
            black_box(app.render_composed(&f).expect("render"))
        })
    });
    // Everything on at once: the surface Z in 3-D, x⊥(t) bottom right, the linearization
    // window and the tour's caption.
    let lin = orbitscope::app::frame::snapshot_after(
        SessionConfig::default(),
        &[Command::ComputeLinearization],
        1.0,
    )
    .expect("snapshot");
    let mut all = UiModel::new(Default::default(), 1.0);
    all.every_view_on().expect("the tour");
    app.render(&mut all, &lin, 1.0).expect("first frame");
    g.bench_function("full_everything_on_1280x720", |b| {
        b.iter(|| {
            let f = app.compose(&mut all, &lin, 1.0);
            black_box(app.render_composed(&f).expect("render"))
        })
    });
    g.finish();
    // Where the everything-on frame's time goes: the default frame plus one of its parts at a
    // time (same snapshot with the linearization computed).
    let mut g = c.benchmark_group("frame_part");
    g.sample_size(20);
    type Part = (&'static str, fn(&mut UiModel));
    let parts: [Part; 5] = [
        ("none", |_| {}),
        ("z_surface", |m| m.scene.layers.z_surface = true),
        ("transverse_picture", |m| {
            m.scene.picture = Some(orbitscope::systems::compass::view::TRANSVERSE_PICTURE)
        }),
        ("linearization_window", |m| m.show_linearization = true),
        ("tour_caption", |m| {
            m.tour = Some(orbitscope::app::tour::TourState {
                tour: std::sync::Arc::new(orbitscope::app::tour::load(None).expect("the tour")),
                index: 0,
            })
        }),
    ];
    for (name, set) in parts {
        let mut m = UiModel::new(Default::default(), 1.0);
        set(&mut m);
        app.render(&mut m, &lin, 1.0).expect("first frame");
        g.bench_function(name, |b| {
            b.iter(|| {
                let f = app.compose(&mut m, &lin, 1.0);
                black_box(app.render_composed(&f).expect("render"))
            })
        });
        // Its CPU half alone (egui pass, tessellation, scene).
        g.bench_function(format!("{name}/compose"), |b| {
            b.iter(|| black_box(app.compose(&mut m, &lin, 1.0)))
        });
    }
    g.finish();

    let (rgba, _) = app.render(&mut model, &snap, 1.0).expect("a frame");
    let mut g = c.benchmark_group("record");
    g.sample_size(10);
    g.bench_function("gif_encode_1280x720", |b| {
        b.iter(|| {
            let mut px = rgba.clone();
            black_box(gif::Frame::from_rgba_speed(
                1280,
                720,
                &mut px,
                orbitscope::app::record::GIF_SPEED,
            ))
        })
    });
    let out = std::env::temp_dir().join(format!("orbitscope-bench-{}.gif", std::process::id()));
    g.bench_function("compass_1s_30fps_1280x720", |b| {
        b.iter(|| {
            black_box(
                orbitscope::app::record::record(&orbitscope::app::record::RecordOptions::new(
                    SessionConfig::default(),
                    1.0,
                    30,
                    [1280, 720],
                    out.clone(),
                ))
                .expect("recorded"),
            )
        })
    });
    g.finish();
    std::fs::remove_file(&out).ok();

    let layout = Layout::new(1280, 720, 1.0);
    let opts = SceneOptions::default();
    let mut draw = DrawList::default();
    c.bench_function("scene/build", |b| {
        b.iter(|| {
            build_scene(Some(black_box(&snap)), &opts, &layout, &mut draw);
            black_box(draw.viewports.len())
        })
    });
}

criterion_group!(render, benches);
criterion_main!(render);
