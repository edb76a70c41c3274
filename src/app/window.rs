//! The winit window: event loop, surface, egui-winit input, and the worker's wake-ups.

use std::path::PathBuf;
use std::sync::{Arc, Mutex};

use anyhow::Context as _;
use winit::application::ApplicationHandler;
use winit::event::WindowEvent;
use winit::event_loop::{ActiveEventLoop, EventLoop, EventLoopProxy};
use winit::window::{Window, WindowId};

use super::AppOptions;
use super::frame::compose;
use super::record::LiveRecording;
use super::ui::{UiAction, UiModel};
use super::write_history_csv;
use crate::render::draw::DrawList;
use crate::render::offscreen::{Offscreen, write_png};
use crate::render::{EguiFrame, Gpu, RenderProfile, Renderer};
use crate::seam::{Command, SessionConfig, Snapshot, Status};
use crate::shell::{WorkerError, WorkerHandle};

/// The session configuration of a scenario (built-in name or TOML file).
pub fn open_scenario(name_or_path: &str) -> anyhow::Result<SessionConfig> {
    Ok(crate::scenario::load(name_or_path)?.session_config(true))
}

/// The window's title for a scenario.
fn window_title(scenario: crate::seam::Scenario) -> String {
    format!("orbitscope — {}", scenario.name())
}

/// Wake-up sent by the worker.
#[derive(Debug, Clone, Copy)]
struct Wake;

struct WindowState {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    gpu: Gpu,
    renderer: Renderer,
    egui: egui_winit::State,
    draw: DrawList,
    last_primitives: Vec<egui::ClippedPrimitive>,
    last_ppp: f32,
    /// The layout of the last frame (the views' rectangles, for the SVG export).
    last_layout: Option<crate::render::scene::Layout>,
    /// The title the window has now (it follows the scenario the views show).
    title: String,
}

struct App {
    opts: AppOptions,
    proxy: EventLoopProxy<Wake>,
    window: Option<WindowState>,
    worker: Option<WorkerHandle>,
    ui: UiModel,
    snapshot: Option<Snapshot>,
    frames: u64,
    screenshots: u32,
    /// SVG exports so far (numbers the files).
    svgs: u32,
    /// The live recording ("record GIF"), while it runs or its encoder finishes.
    recording: Option<LiveRecording>,
    /// Recordings so far (numbers the files).
    recordings: u32,
    fatal: Option<anyhow::Error>,
    probe: Option<super::probe::ProbeWriter>,
    /// Actions done with the first frame (a tour step's requests).
    startup: Vec<UiAction>,
}

/// Opens the window and runs until it is closed.
pub fn run_app(opts: AppOptions) -> anyhow::Result<()> {
    let event_loop = EventLoop::<Wake>::with_user_event()
        .build()
        .context("cannot open a window (no display? set DISPLAY or WAYLAND_DISPLAY, or use `orbitscope screenshot`)")?;
    let proxy = event_loop.create_proxy();
    let mut ui = UiModel::from_config(&opts.config);
    let mut startup = Vec::new();
    if let Some(t) = &opts.tour {
        // The session starts as the step's; its view options and requests follow, and the
        // tour's other configurations are prepared.
        startup = super::tour::start(t.clone(), &mut ui);
        startup.retain(|a| !matches!(a, UiAction::Load(_)));
    }
    let probe = opts.probe.as_deref().map(super::probe::ProbeWriter::new);
    let mut app = App {
        opts,
        proxy,
        window: None,
        worker: None,
        ui,
        snapshot: None,
        frames: 0,
        screenshots: 0,
        svgs: 0,
        recording: None,
        recordings: 0,
        fatal: None,
        probe,
        startup,
    };
    event_loop.run_app(&mut app).context("event loop failed")?;
    drop(app.worker.take());
    match app.fatal.take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

impl App {
    fn spawn_worker(&mut self) -> anyhow::Result<()> {
        let proxy = Mutex::new(self.proxy.clone());
        let waker: crate::shell::Waker = Arc::new(move || {
            if let Ok(p) = proxy.lock() {
                let _ = p.send_event(Wake);
            }
        });
        self.worker = Some(
            WorkerHandle::spawn(self.opts.config.clone(), waker)
                .context("cannot start the simulation thread")?,
        );
        self.ui.worker_gone = false;
        Ok(())
    }

    fn create_window(&mut self, event_loop: &ActiveEventLoop) -> anyhow::Result<()> {
        let title = window_title(self.opts.config.scenario);
        let attrs = Window::default_attributes()
            .with_title(&title)
            .with_inner_size(winit::dpi::LogicalSize::new(1280.0, 800.0));
        let window = Arc::new(
            event_loop
                .create_window(attrs)
                .context("cannot create the window")?,
        );
        // With the display: the GL backend (EGL) needs it to make a surface for the window.
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
                Box::new(event_loop.owned_display_handle()),
            ));
        let surface = instance
            .create_surface(window.clone())
            .context("cannot create a drawing surface for the window")?;
        let gpu = Gpu::with_instance(instance, Some(&surface))?;
        let size = window.inner_size();
        let caps = surface.get_capabilities(&gpu.adapter);
        // egui-wgpu and our shaders write gamma-space colours: prefer a non-sRGB format.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| !f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .context("the surface supports no format")?;
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .context("the window surface is not supported by the adapter")?;
        config.format = format;
        // A copy destination too where the surface allows: the region cache's pixels then
        // arrive by transfers after the frame's pass.
        config.usage =
            wgpu::TextureUsages::RENDER_ATTACHMENT | (caps.usages & wgpu::TextureUsages::COPY_DST);
        config.present_mode = wgpu::PresentMode::AutoVsync;
        config.view_formats = vec![];
        surface.configure(&gpu.device, &config);
        gpu.device.on_uncaptured_error(Arc::new(|e| {
            eprintln!("warning: GPU error: {e}");
        }));
        let profile = RenderProfile::choose(self.opts.render_profile, &gpu.adapter.get_info());
        self.ui.render_profile = profile;
        self.ui.render_profile_choice = self.opts.render_profile;
        self.ui.adapter_profile = RenderProfile::for_adapter(&gpu.adapter.get_info());
        eprintln!("drawing on {}", gpu.summary(profile));
        let renderer = Renderer::new(&gpu.device, format, profile);
        let ctx = egui::Context::default();
        crate::figure::fonts::install(&ctx);
        if self.probe.is_some() {
            // The probe lists the widgets from egui's accessibility tree.
            ctx.enable_accesskit();
        }
        let egui = egui_winit::State::new(
            ctx,
            egui::ViewportId::ROOT,
            &window,
            Some(window.scale_factor() as f32),
            window.theme(),
            Some(gpu.device.limits().max_texture_dimension_2d as usize),
        );
        self.window = Some(WindowState {
            window,
            surface,
            config,
            gpu,
            renderer,
            egui,
            draw: DrawList::default(),
            last_primitives: Vec::new(),
            last_ppp: 1.0,
            last_layout: None,
            title,
        });
        Ok(())
    }

    fn poll_worker(&mut self) {
        let Some(worker) = &self.worker else { return };
        match worker.latest() {
            Ok(Some(s)) => {
                if self
                    .snapshot
                    .as_ref()
                    .is_none_or(|old| old.status != s.status)
                {
                    self.ui.notice = None;
                }
                self.snapshot = Some(s);
            }
            Ok(None) => {}
            Err(WorkerError::Gone) | Err(WorkerError::Busy) => {
                if !self.ui.worker_gone {
                    self.ui.worker_gone = true;
                    self.ui.notice = Some(Status::error(
                        "the simulation worker stopped; use \"restart simulation worker\"",
                    ));
                }
            }
        }
    }

    /// Draws one frame; returns the actions the UI produced.
    fn redraw(&mut self, event_loop: &ActiveEventLoop) {
        self.poll_worker();
        let Some(mut w) = self.window.take() else {
            return;
        };
        // The title names the system the views show (the snapshot's, not the menu's).
        if let Some(s) = &self.snapshot {
            let title = window_title(s.scenario);
            if title != w.title {
                w.window.set_title(&title);
                w.title = title;
            }
        }
        let mut actions = std::mem::take(&mut self.startup);
        actions.extend(self.draw_frame(&mut w));
        self.window = Some(w);
        let shot = actions.contains(&UiAction::Screenshot);
        self.handle(actions);
        self.frames += 1;
        let exiting = self
            .opts
            .exit_after_frames
            .is_some_and(|n| self.frames >= n);
        if shot || (exiting && self.opts.screenshot_out.is_some()) {
            let path = self.next_screenshot_path();
            let result = self.window.as_mut().map(|w| save_screenshot(w, &path));
            self.ui.notice = Some(match result {
                Some(Ok(())) => Status::info(format!("screenshot saved to {}", path.display())),
                Some(Err(e)) => {
                    if exiting {
                        self.fatal = Some(anyhow::anyhow!("{e:#}"));
                    }
                    Status::error(format!("{e:#}"))
                }
                None => Status::error("no window"),
            });
        }
        self.record_frame();
        if exiting {
            event_loop.exit();
        }
    }

    /// The live recording's share of a frame: the presented frame's pixels when one is due,
    /// the end of the recording when its encoder is done.
    fn record_frame(&mut self) {
        let Some(rec) = self.recording.as_mut() else {
            self.ui.recording_s = None;
            return;
        };
        if rec.wants_frame()
            && let Some(w) = self.window.as_mut()
        {
            match read_back(w) {
                Ok((rgba, size)) => rec.push(rgba, size),
                Err(e) => {
                    rec.stop();
                    self.ui.notice = Some(Status::error(format!("recording stopped: {e:#}")));
                }
            }
        }
        self.ui.recording_s = rec.taking_frames().then(|| rec.elapsed_s());
        if let Some(done) = rec.finished() {
            let (path, sent, dropped) = (rec.path.clone(), rec.sent, rec.dropped);
            self.recording = None;
            self.ui.recording_s = None;
            self.ui.notice = Some(match done {
                Ok(n) => Status::info(format!(
                    "recorded {n} frames to {}{}",
                    path.display(),
                    if dropped > 0 {
                        format!(
                            " ({dropped} of {} dropped: the encoder was behind)",
                            sent + dropped
                        )
                    } else {
                        String::new()
                    }
                )),
                Err(e) => Status::error(format!("recording failed: {e:#}")),
            });
        }
        // Frames keep coming while recording (a paused session repaints rarely otherwise).
        if let Some(w) = &self.window {
            w.window.request_redraw();
        }
    }

    /// Runs the UI, builds the scene and presents it.
    fn draw_frame(&mut self, w: &mut WindowState) -> Vec<UiAction> {
        let raw = w.egui.take_egui_input(&w.window);
        let ppp = w.window.scale_factor() as f32;
        let size = [w.config.width, w.config.height];
        let ctx = w.egui.egui_ctx().clone();
        let frame = compose(
            &ctx,
            raw,
            &mut self.ui,
            self.snapshot.as_ref(),
            size,
            ppp,
            &mut w.draw,
        );
        // The window's scale times egui's zoom.
        let ppp = frame.pixels_per_point;
        let widgets = match (&self.probe, &frame.platform_output.accesskit_update) {
            (Some(_), Some(update)) => super::probe::widgets(update, ppp),
            _ => Vec::new(),
        };
        w.egui
            .handle_platform_output(&w.window, frame.platform_output.clone());
        let texture = match w.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t)
            | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                w.surface.configure(&w.gpu.device, &w.config);
                w.window.request_redraw();
                return frame.actions;
            }
            _ => {
                w.window.request_redraw();
                return frame.actions;
            }
        };
        let view = texture
            .texture
            .create_view(&wgpu::TextureViewDescriptor::default());
        w.renderer.render(
            &w.gpu,
            &view,
            size,
            &w.draw,
            Some(EguiFrame {
                primitives: &frame.primitives,
                textures_delta: &frame.textures_delta,
                pixels_per_point: ppp,
                cached_regions: &frame.layout.panels(),
                covered_regions: &frame.covered,
            }),
        );
        w.window.pre_present_notify();
        w.gpu.queue.present(texture);
        w.last_primitives = frame.primitives;
        w.last_ppp = ppp;
        w.last_layout = Some(frame.layout);
        if let Some(p) = &self.probe {
            let report = super::probe::frame_report(
                self.frames + 1,
                &super::probe::UiFacts {
                    title: &w.title,
                    ui_scenario: self.ui.scenario.name(),
                    tour: self
                        .ui
                        .tour
                        .as_ref()
                        .map(|t| (t.index, t.step().spec.title.as_str())),
                    notice: self.ui.notice.as_ref().map(|n| n.text.as_str()),
                    render: {
                        let c = w.renderer.cache_stats();
                        super::probe::RenderFacts {
                            surface_copy_dst: w
                                .config
                                .usage
                                .contains(wgpu::TextureUsages::COPY_DST),
                            cached_regions: c.regions,
                            transferred: c.transfers,
                            profile: Some(w.renderer.profile()),
                        }
                    },
                    windows_px: &frame.windows,
                },
                self.snapshot.as_ref(),
                &w.draw,
                &widgets,
            );
            if let Err(e) = p.write(&report) {
                eprintln!("warning: cannot write the probe file: {e}");
            }
        }
        if frame.repaint || self.opts.exit_after_frames.is_some() {
            w.window.request_redraw();
        }
        frame.actions
    }

    /// Restarts the worker's session with `config`; false (and a notice) if it is busy.
    fn load(&mut self, config: crate::seam::SessionConfig) -> bool {
        self.opts.config = config.clone();
        if let Some(w) = &self.worker
            && let Err(e) = w.send(Command::Load(Box::new(config)))
        {
            self.ui.notice = Some(Status::warning(e.to_string()));
            return false;
        }
        true
    }

    fn handle(&mut self, actions: Vec<UiAction>) {
        for a in actions {
            match a {
                UiAction::Command(cmd) => {
                    if let Some(w) = &self.worker
                        && let Err(e) = w.send(cmd)
                    {
                        self.ui.notice = Some(Status::warning(e.to_string()));
                        self.ui.worker_gone |= e == WorkerError::Gone;
                    }
                }
                UiAction::Screenshot => {} // after the frame is presented
                UiAction::SetRenderProfile(choice) => {
                    if let Some(w) = self.window.as_mut() {
                        let p = RenderProfile::choose(choice, &w.gpu.adapter.get_info());
                        w.renderer.set_profile(&w.gpu.device, p);
                        self.ui.render_profile = p;
                        self.ui.notice =
                            Some(Status::info(format!("drawing on {}", w.gpu.summary(p))));
                    }
                }
                UiAction::Record => match self.recording.as_mut() {
                    Some(rec) => rec.stop(),
                    None => {
                        self.recordings += 1;
                        let path = PathBuf::from(format!("orbitscope-rec-{}.gif", self.recordings));
                        let size = self
                            .window
                            .as_ref()
                            .map_or([0, 0], |w| [w.config.width, w.config.height]);
                        match LiveRecording::start(path, size) {
                            Ok(r) => {
                                self.ui.notice = Some(Status::info(format!(
                                    "recording the window to {} (click again to stop)",
                                    r.path.display()
                                )));
                                self.recording = Some(r);
                            }
                            Err(e) => self.ui.notice = Some(Status::error(format!("{e:#}"))),
                        }
                    }
                },
                UiAction::SaveSvg => {
                    self.svgs += 1;
                    let n = self.svgs;
                    self.ui.notice = Some(match self.window.as_ref() {
                        Some(w) => match save_view_svgs(w, n) {
                            Ok(files) if files.is_empty() => {
                                Status::warning("no 2-D view is shown to write as SVG")
                            }
                            Ok(files) => {
                                Status::info(format!("views saved as SVG: {}", files.join(", ")))
                            }
                            Err(e) => Status::error(format!("{e:#}")),
                        },
                        None => Status::error("no window"),
                    });
                }
                UiAction::ExportCsv => {
                    if let Some(s) = &self.snapshot {
                        let path = PathBuf::from(format!("orbitscope-trajectory-{}.csv", s.seq));
                        self.ui.notice = Some(match write_history_csv(&path, s) {
                            Ok(()) => {
                                Status::info(format!("trajectory saved to {}", path.display()))
                            }
                            Err(e) => Status::error(format!("{e:#}")),
                        });
                    }
                }
                UiAction::OpenScenario(path) => match open_scenario(&path) {
                    Ok(config) => {
                        // The panels show the file's settings; view options stay as they are.
                        let fresh = UiModel::from_config(&config);
                        self.ui.scenario = fresh.scenario;
                        self.ui.values = fresh.values;
                        if self.load(config) {
                            self.ui.notice = Some(Status::info(format!("opened {path}")));
                            // A computed picture (the walker's diagram, a basin) belongs to
                            // the system it was computed for: compute it for the new one.
                            let views = crate::app::views::views_of(self.ui.scenario);
                            if let Some(c) =
                                self.ui.scene.picture.and_then(|p| views.picture_request(p))
                                && let Some(w) = &self.worker
                            {
                                let _ = w.send(c);
                            }
                        }
                    }
                    Err(e) => self.ui.notice = Some(Status::error(format!("{e:#}"))),
                },
                UiAction::Load(config) => {
                    // (A tour step: the model already shows its settings.)
                    if self.load(*config) {
                        self.ui.notice = None;
                    }
                }
                UiAction::RestartWorker => {
                    if let Err(e) = self.spawn_worker() {
                        self.ui.notice = Some(Status::error(format!("{e:#}")));
                    }
                }
                UiAction::ToggleFullscreen => {
                    if let Some(w) = &self.window {
                        let full = w.window.fullscreen().is_some();
                        w.window.set_fullscreen(
                            (!full).then_some(winit::window::Fullscreen::Borderless(None)),
                        );
                    }
                }
            }
        }
    }

    fn next_screenshot_path(&mut self) -> PathBuf {
        self.screenshots += 1;
        match &self.opts.screenshot_out {
            Some(p) if self.screenshots == 1 => p.clone(),
            _ => PathBuf::from(format!("orbitscope-{}.png", self.screenshots)),
        }
    }
}

/// Writes every 2-D view of the last frame as `orbitscope-N-VIEW.svg` in the working
/// directory; returns the files written.
fn save_view_svgs(w: &WindowState, n: u32) -> anyhow::Result<Vec<String>> {
    let Some(layout) = &w.last_layout else {
        return Ok(Vec::new());
    };
    let mut files = Vec::new();
    for view in crate::figure::svg::plot_view_names(&w.draw, layout) {
        let path = PathBuf::from(format!("orbitscope-{n}-{view}.svg"));
        let doc = crate::figure::svg::frame_view_svg(&w.draw, layout, view)?;
        crate::figure::svg::write_svg(&doc, &path)?;
        files.push(path.display().to_string());
    }
    Ok(files)
}

/// Renders the last frame again into an offscreen target of the surface's format and saves it.
fn save_screenshot(w: &mut WindowState, path: &std::path::Path) -> anyhow::Result<()> {
    crate::output::check_writable([path])?;
    let (rgba, size) = read_back(w)?;
    write_png(path, size, &rgba)?;
    Ok(())
}

/// The last frame rendered again into an offscreen target of the surface's format: its RGBA
/// pixels and size.
fn read_back(w: &mut WindowState) -> anyhow::Result<(Vec<u8>, [u32; 2])> {
    let size = [w.config.width, w.config.height];
    let target = Offscreen::with_format(&w.gpu, size, w.config.format)?;
    // The egui textures are already on the GPU: render with no texture changes.
    let delta = egui::TexturesDelta::default();
    w.renderer.render(
        &w.gpu,
        target.view(),
        size,
        &w.draw,
        Some(EguiFrame {
            primitives: &w.last_primitives,
            textures_delta: &delta,
            pixels_per_point: w.last_ppp,
            // Drawn in full (the window's frames keep the cache's state).
            cached_regions: &[],
            covered_regions: &[],
        }),
    );
    let rgba = target.read_rgba(&w.gpu)?;
    Ok((rgba, size))
}

impl ApplicationHandler<Wake> for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        if let Err(e) = self.create_window(event_loop) {
            self.fatal = Some(e);
            event_loop.exit();
            return;
        }
        if self.worker.is_none()
            && let Err(e) = self.spawn_worker()
        {
            self.ui.notice = Some(Status::error(format!("{e:#}")));
        }
        if let Some(w) = &self.window {
            w.window.request_redraw();
        }
    }

    fn user_event(&mut self, _event_loop: &ActiveEventLoop, _event: Wake) {
        if let Some(w) = &self.window {
            w.window.request_redraw();
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(w) = self.window.as_mut() else {
            return;
        };
        let response = w.egui.on_window_event(&w.window, &event);
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) => {
                w.config.width = size.width.max(1);
                w.config.height = size.height.max(1);
                w.surface.configure(&w.gpu.device, &w.config);
                w.window.request_redraw();
            }
            WindowEvent::RedrawRequested => self.redraw(event_loop),
            _ => {
                if response.repaint {
                    w.window.request_redraw();
                }
            }
        }
    }
}
