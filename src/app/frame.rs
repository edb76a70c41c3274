//! One frame of the app, shared by the window and the offscreen capture: run the egui UI, build
//! the scene from the snapshot, and (offscreen) render and read back.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context as _, bail};

use super::ui::{UiAction, UiModel, draw_ui};
use crate::render::draw::{DrawList, RectPx};
use crate::render::offscreen::{Offscreen, write_png};
use crate::render::scene::Layout;
use crate::render::{EguiFrame, Gpu, OFFSCREEN_FORMAT, RenderProfile, Renderer};
use crate::seam::{SessionConfig, Snapshot};
use crate::shell::Session;

/// The CPU side of a frame.
pub struct ComposedFrame {
    /// egui's output (shapes already tessellated into `primitives`).
    pub primitives: Vec<egui::ClippedPrimitive>,
    /// egui texture changes.
    pub textures_delta: egui::TexturesDelta,
    /// What the user asked for.
    pub actions: Vec<UiAction>,
    /// egui wants another frame soon.
    pub repaint: bool,
    /// Platform output (cursor, clipboard) for the window.
    pub platform_output: egui::PlatformOutput,
    /// The layout used.
    pub layout: Layout,
    /// The pixels per point the frame was laid out and tessellated with (the window's
    /// scale times egui's zoom).
    pub pixels_per_point: f32,
    /// What egui paints opaquely over everything before it, pixels `[x, y, width, height]`,
    /// offered to the renderer's region cache as covered regions: the insides of the open
    /// windows (each window's rectangle less its frame), then the views' legend boxes
    /// (opaque, on whole pixels). A region that meets an earlier one is not used.
    pub covered: Vec<[u32; 4]>,
    /// The visible windows' rectangles, pixels (without their shadows).
    pub windows: Vec<RectPx>,
}

/// Runs the UI and builds the scene into `draw`.
pub fn compose(
    ctx: &egui::Context,
    raw: egui::RawInput,
    model: &mut UiModel,
    snap: Option<&Snapshot>,
    size_px: [u32; 2],
    pixels_per_point: f32,
    draw: &mut DrawList,
) -> ComposedFrame {
    // egui's zoom (Ctrl +/−, the panel's A−/A+) scales the panels, the views' text and
    // margins alike.
    let pixels_per_point = pixels_per_point * ctx.zoom_factor();
    let band_pt = if model.tour.is_some() {
        crate::render::scene::CAPTION_BAND_PT
    } else {
        0.0
    };
    let layout = Layout::with_caption_band(size_px[0], size_px[1], pixels_per_point, band_pt)
        .maximize(model.maximized);
    // egui may run the UI more than once in a frame (a pass whose layout changed is discarded
    // and redone — opening the devil stick's panels does it). Only the first pass sees the
    // input events, so the actions of every pass are kept: keeping only the last pass's lost
    // the scenario menu's command while the menu itself had switched.
    let mut actions = Vec::new();
    let out = ctx.run_ui(raw, |ui| {
        actions.extend(draw_ui(ui, model, snap, &layout, draw));
    });
    if model.presenter {
        // The presenter theme: light panels (the renderer's clear colour is their background)
        // and thicker lines.
        draw.clear = crate::render::scene::palette::PRESENTER_CLEAR;
        for v in &mut draw.viewports {
            for l in &mut v.lines {
                l.width_px *= 1.6;
            }
        }
    }
    let repaint = out
        .viewport_output
        .get(&egui::ViewportId::ROOT)
        .is_some_and(|v| v.repaint_delay.is_zero());
    let windows = window_rects(ctx, out.pixels_per_point);
    let mut covered = window_insides(ctx, &windows, out.pixels_per_point, size_px);
    covered.extend(draw.legends.iter().filter_map(|r| inside_px(r, size_px)));
    let primitives = ctx.tessellate(out.shapes, out.pixels_per_point);
    ComposedFrame {
        primitives,
        textures_delta: out.textures_delta,
        actions,
        repaint,
        platform_output: out.platform_output,
        layout,
        pixels_per_point: out.pixels_per_point,
        covered,
        windows,
    }
}

/// The visible windows' rectangles (egui's middle layer), pixels.
fn window_rects(ctx: &egui::Context, ppp: f32) -> Vec<RectPx> {
    ctx.memory(|m| {
        m.layer_ids()
            .filter(|l| l.order == egui::Order::Middle && m.areas().is_visible(l))
            .filter_map(|l| m.area_rect(l.id))
            .map(|r| super::ui::to_px(r, ppp))
            .collect()
    })
}

/// The insides of the `windows` (pixels), within the `size_px` target: each window's
/// rectangle less a margin of its corner radius and stroke.
fn window_insides(
    ctx: &egui::Context,
    windows: &[RectPx],
    ppp: f32,
    size_px: [u32; 2],
) -> Vec<[u32; 4]> {
    let style = ctx.global_style();
    let r = style.visuals.window_corner_radius;
    let margin = ppp
        * (f32::from(r.nw.max(r.ne).max(r.sw).max(r.se)) + style.visuals.window_stroke.width + 2.0);
    windows
        .iter()
        .map(|w| RectPx {
            x: w.x + margin,
            y: w.y + margin,
            w: w.w - 2.0 * margin,
            h: w.h - 2.0 * margin,
        })
        .filter_map(|r| inside_px(&r, size_px))
        .collect()
}

/// The whole pixels inside `r`, within a `size_px` target.
fn inside_px(r: &RectPx, size_px: [u32; 2]) -> Option<[u32; 4]> {
    // A rounding error's worth of slack: a box on whole pixels keeps its edge pixels.
    let e = 1e-3;
    let x0 = (r.x - e).ceil().max(0.0) as u32;
    let y0 = (r.y - e).ceil().max(0.0) as u32;
    let x1 = ((r.x + r.w + e).floor().max(0.0) as u32).min(size_px[0]);
    let y1 = ((r.y + r.h + e).floor().max(0.0) as u32).min(size_px[1]);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
}

/// A windowless renderer for screenshots, tests and benchmarks.
pub struct OffscreenApp {
    /// The GPU.
    pub gpu: Gpu,
    renderer: Renderer,
    target: Offscreen,
    ctx: egui::Context,
    draw: DrawList,
    /// Offer the panels to the renderer's region cache (the default; off: every frame
    /// drawn in full, the tests' other route).
    cache_regions: bool,
    /// The UI's look by this profile instead of the renderer's (the tests compare the two
    /// pipelines under one look).
    look: Option<RenderProfile>,
    /// The adapter's own profile (what the UI's "automatic" picks), found once.
    adapter_profile: RenderProfile,
}

impl OffscreenApp {
    /// A renderer for `size` px images, drawing by the adapter's profile.
    pub fn new(size: [u32; 2]) -> anyhow::Result<Self> {
        Self::with_profile(size, None)
    }

    /// A renderer for `size` px images, drawing by `profile` (`None`: the adapter's).
    pub fn with_profile(size: [u32; 2], profile: Option<RenderProfile>) -> anyhow::Result<Self> {
        let gpu = Gpu::headless()?;
        let target = Offscreen::new(&gpu, size)?;
        let adapter_profile = RenderProfile::for_adapter(&gpu.adapter.get_info());
        let profile = profile.unwrap_or(adapter_profile);
        let renderer = Renderer::new(&gpu.device, OFFSCREEN_FORMAT, profile);
        Ok(Self {
            gpu,
            renderer,
            target,
            ctx: {
                let ctx = egui::Context::default();
                crate::figure::fonts::install(&ctx);
                // A capture is one frame: windows appear at once, with no fade-in.
                ctx.all_styles_mut(|s| s.animation_time = 0.0);
                ctx
            },
            draw: DrawList::default(),
            cache_regions: true,
            look: None,
            adapter_profile,
        })
    }

    /// Draws the next frames by `profile` (the UI's look follows it).
    pub fn set_profile(&mut self, profile: RenderProfile) {
        self.renderer.set_profile(&self.gpu.device, profile);
    }

    /// The profile frames are drawn by.
    pub fn profile(&self) -> RenderProfile {
        self.renderer.profile()
    }

    /// Draws the UI with `look`'s look (flat or egui's) whatever the profile (`None`: the
    /// profile's own).
    pub fn set_look(&mut self, look: Option<RenderProfile>) {
        self.look = look;
    }

    /// "adapter (backend, device type), P profile", for messages.
    pub fn device_summary(&self) -> String {
        self.gpu.summary(self.profile())
    }

    /// In the software profile: offers the panels to the renderer's region cache (`true`, the
    /// default) or draws every frame in full (`false`).
    pub fn set_cache_regions(&mut self, on: bool) {
        self.cache_regions = on;
    }

    /// Copies the region cache's pixels by transfers after the frame's pass (`true`, the
    /// default: the target is a copy destination) or by a fragment shader inside it.
    pub fn set_transfer_copies(&mut self, on: bool) {
        self.renderer.transfer_copies = on;
    }

    /// Viewports whose background the renderer's clear stood for in the last frame.
    pub fn cleared_backgrounds(&self) -> usize {
        self.renderer.cleared_backgrounds()
    }

    /// Line segments the renderer drew in the last frame (chains joined).
    pub fn line_segments_drawn(&self) -> usize {
        self.renderer.line_segments_drawn()
    }

    /// What the renderer's region cache did in the last frame.
    pub fn cache_stats(&self) -> crate::render::region_cache::plan::CacheStats {
        self.renderer.cache_stats()
    }

    /// The scene of the last frame.
    pub fn draw_list(&self) -> &DrawList {
        &self.draw
    }

    /// Renders one frame (UI at 1 px per point) and returns its RGBA pixels and the layout.
    /// The UI runs twice (egui settles its layout in the second pass), so the image depends
    /// only on the snapshot, the model and the time.
    pub fn render(
        &mut self,
        model: &mut UiModel,
        snap: &Snapshot,
        time_s: f64,
    ) -> anyhow::Result<(Vec<u8>, Layout)> {
        let mut textures = egui::TexturesDelta::default();
        let first = self.compose(model, snap, time_s);
        textures.append(first.textures_delta);
        let mut frame = self.compose(model, snap, time_s);
        textures.append(std::mem::take(&mut frame.textures_delta));
        frame.textures_delta = textures;
        let rgba = self.render_composed(&frame)?;
        Ok((rgba, frame.layout))
    }

    /// The CPU half of a frame: UI, tessellation and scene (kept for [`Self::render_composed`]).
    pub fn compose(&mut self, model: &mut UiModel, snap: &Snapshot, time_s: f64) -> ComposedFrame {
        let size = self.target.size();
        // Offscreen frames are a function of the snapshot: no wall-clock numbers.
        model.show_timings = false;
        model.render_profile = self.look.unwrap_or(self.profile());
        model.adapter_profile = self.adapter_profile;
        compose(
            &self.ctx,
            crate::figure::quiet_input(size, 1.0, time_s),
            model,
            Some(snap),
            size,
            1.0,
            &mut self.draw,
        )
    }

    /// The GPU half: renders the last composed scene and `frame`'s egui output, reads it back.
    pub fn render_composed(&mut self, frame: &ComposedFrame) -> anyhow::Result<Vec<u8>> {
        self.render_parts(Some(frame), true)
    }

    /// The GPU half in parts (for the benchmarks' breakdown): the scene, egui if given, and
    /// the read-back if asked (else only a wait for the GPU). Returns the pixels read back.
    pub fn render_parts(
        &mut self,
        frame: Option<&ComposedFrame>,
        read_back: bool,
    ) -> anyhow::Result<Vec<u8>> {
        let size = self.target.size();
        let scope = self
            .gpu
            .device
            .push_error_scope(wgpu::ErrorFilter::Validation);
        let panels = frame.map(|f| f.layout.panels());
        self.renderer.render(
            &self.gpu,
            self.target.view(),
            size,
            &self.draw,
            frame.zip(panels.as_ref()).map(|(frame, panels)| EguiFrame {
                primitives: &frame.primitives,
                textures_delta: &frame.textures_delta,
                pixels_per_point: 1.0,
                cached_regions: if self.cache_regions { panels } else { &[] },
                covered_regions: if self.cache_regions {
                    &frame.covered
                } else {
                    &[]
                },
            }),
        );
        if let Some(e) = pollster::block_on(scope.pop()) {
            bail!("GPU validation error: {e}");
        }
        if read_back {
            Ok(self.target.read_rgba(&self.gpu)?)
        } else {
            self.gpu
                .device
                .poll(wgpu::PollType::wait_indefinitely())
                .map_err(|e| anyhow::anyhow!("GPU wait failed: {e}"))?;
            Ok(Vec::new())
        }
    }
}

/// The sides an offscreen frame may have, px.
pub const SIZE_RANGE_PX: std::ops::RangeInclusive<u32> = 16..=8192;

/// One frame to render offscreen: what `orbitscope screenshot` and the Python package's
/// `render` draw.
#[derive(Clone, Debug)]
pub struct FrameOptions {
    /// The session (scenario, walker, slope).
    pub config: SessionConfig,
    /// Simulated time of the frame, s.
    pub time_s: f64,
    /// Image size, px.
    pub size: [u32; 2],
    /// The bottom-right view's picture by name (computed first), e.g. the walker's
    /// bifurcation diagram or the basin; `None`: the system's default picture.
    pub picture: Option<String>,
    /// One view filling the frame (a name of [`crate::render::scene::VIEW_NAMES`]), as the
    /// app's double click on a view; `None`: every view.
    pub maximize: Option<String>,
    /// The render profile (`None`: the adapter's).
    pub render_profile: Option<RenderProfile>,
}

/// What `orbitscope screenshot` renders and writes.
#[derive(Clone, Debug)]
pub struct CaptureOptions {
    /// The frame.
    pub frame: FrameOptions,
    /// Output file.
    pub out: PathBuf,
    /// Also write this 2-D view (a name of [`crate::render::scene::VIEW_NAMES`]) as SVG to the
    /// path.
    pub svg: Option<(String, PathBuf)>,
}

/// The index in [`crate::render::scene::VIEW_NAMES`] of the view `name` (`what` names the
/// option in the error).
fn view_index(what: &str, name: &str) -> anyhow::Result<usize> {
    let names = crate::render::scene::VIEW_NAMES;
    names
        .iter()
        .position(|n| *n == name)
        .with_context(|| format!("{what} {name:?}: one of {}", names.join(", ")))
}

/// What a capture did.
pub struct CaptureReport {
    /// The adapter used and the render profile.
    pub adapter: String,
    /// The snapshot rendered.
    pub snapshot: Snapshot,
    /// Where the views were.
    pub layout: Layout,
    /// Rendering and read-back time, ms.
    pub render_ms: f64,
}

/// The session state at `time_s`, advanced in the app's 60 Hz ticks (deterministic).
pub fn snapshot_at(config: SessionConfig, time_s: f64) -> anyhow::Result<Snapshot> {
    snapshot_after(config, &[], time_s)
}

/// [`snapshot_at`] after applying `commands` to the fresh session.
pub fn snapshot_after(
    config: SessionConfig,
    commands: &[crate::seam::Command],
    time_s: f64,
) -> anyhow::Result<Snapshot> {
    let mut session = Session::new(SessionConfig {
        playing: true,
        ..config
    });
    advance_to(&mut session, commands, time_s)
}

/// The snapshot of `session` after `commands` and `time_s` simulated seconds: the system's
/// own start-up work first (the devil stick plans its cycle on a thread), so that the commands
/// act on it as on a session a user waited for, and what they start waited for too.
pub fn advance_to(
    session: &mut Session,
    commands: &[crate::seam::Command],
    time_s: f64,
) -> anyhow::Result<Snapshot> {
    if !time_s.is_finite() || !(0.0..=3600.0).contains(&time_s) {
        bail!("--time-s must lie in [0, 3600] s, got {time_s}");
    }
    session.finish_jobs();
    for c in commands {
        session.apply(c.clone());
    }
    session.finish_jobs();
    let dt = 1.0 / 60.0;
    while session.t_s() < time_s - 1e-9 {
        let before = session.t_s();
        session.simulate((time_s - session.t_s()).min(dt));
        if session.t_s() <= before {
            break; // fell or failed: the status says so
        }
    }
    Ok(session.snapshot())
}

/// Renders the frame of `o` offscreen: its RGBA pixels (row by row, `o.size`), what was
/// drawn, and the SVG of the 2-D view `svg_view` if one is asked for (an error, before any
/// rendering, names a view or picture that does not exist).
pub fn render_frame(
    o: &FrameOptions,
    svg_view: Option<&str>,
) -> anyhow::Result<(Vec<u8>, CaptureReport, Option<svg::Document>)> {
    if let Some(view) = svg_view {
        view_index("--svg-view", view)?;
    }
    let maximized = o
        .maximize
        .as_deref()
        .map(|v| view_index("--maximize", v))
        .transpose()?;
    let views = crate::app::views::views_of(o.config.scenario);
    let picture = match o.picture.as_deref() {
        None => None,
        Some(name) => Some(views.picture(name).with_context(|| {
            let have: Vec<&str> = views.pictures().iter().map(|p| p.name).collect();
            format!(
                "the {} scenario has no picture {name:?} (its pictures: {})",
                o.config.scenario.name(),
                if have.is_empty() {
                    "none".to_string()
                } else {
                    have.join(", ")
                }
            )
        })?),
    };
    let commands: Vec<_> = picture
        .and_then(|p| p.request.clone())
        .into_iter()
        .collect();
    let snapshot = snapshot_after(o.config.clone(), &commands, o.time_s)?;
    let started = Instant::now();
    let mut app = OffscreenApp::with_profile(o.size, o.render_profile)?;
    let mut model = UiModel::from_config(&o.config);
    model.scene.picture = picture.map(|p| p.name);
    model.maximized = maximized;
    let (rgba, layout) = app.render(&mut model, &snapshot, o.time_s)?;
    let render_ms = started.elapsed().as_secs_f64() * 1e3;
    let svg = svg_view
        .map(|view| crate::figure::svg::frame_view_svg(app.draw_list(), &layout, view))
        .transpose()?;
    Ok((
        rgba,
        CaptureReport {
            adapter: app.device_summary(),
            snapshot,
            layout,
            render_ms,
        },
        svg,
    ))
}

/// Renders the frame of `opts` and writes it as PNG (and its SVG view): both files whole or
/// not at all, none when the frame cannot be made.
pub fn capture(opts: &CaptureOptions) -> anyhow::Result<CaptureReport> {
    crate::output::check_writable(
        std::iter::once(opts.out.as_path()).chain(opts.svg.as_ref().map(|(_, p)| p.as_path())),
    )?;
    let (rgba, report, svg) =
        render_frame(&opts.frame, opts.svg.as_ref().map(|(v, _)| v.as_str()))?;
    write_png(&opts.out, opts.frame.size, &rgba)?;
    if let (Some(doc), Some((_, path))) = (svg, &opts.svg) {
        crate::figure::svg::write_svg(&doc, path)?;
    }
    Ok(report)
}
