//! The wgpu renderer: one render pass per primitive kind, each a Rust file here and a WGSL file
//! in `shaders/`, all rendering into a `&wgpu::TextureView` so that the window and the offscreen
//! capture share one path.
//!
//! - [`shapes`]: filled triangles (view backgrounds, ground, legs, masses, markers); clears.
//! - [`lines`]: instanced thick segments (curves, axes, arrows), width in pixels.
//! - [`planes`]: translucent, alpha-blended planes (section tangent planes).
//! - egui, last, by the frame's [`RenderProfile`]: in the **standard** profile (every hardware
//!   adapter) egui-wgpu's own renderer draws it; in the **software** profile (a CPU adapter:
//!   lavapipe, llvmpipe) egui-wgpu keeps the textures, [`egui_pass`] draws the meshes with a
//!   plain pipeline, and regions only egui paints (the panels, the windows' insides) come from
//!   [`region_cache`], redrawn where they changed.
//!
//! The scene itself is built on the CPU by [`scene`] into a plain [`draw::DrawList`].

pub mod axes;
pub mod draw;
pub mod egui_pass;
pub mod lines;
pub mod offscreen;
pub mod planes;
pub mod region_cache;
pub mod scene;
pub mod shapes;

use glam::Mat4;

use draw::{DrawList, RectPx};

/// Colour format of every target (non-sRGB, as egui-wgpu expects).
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// Rendering failures.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// No GPU adapter (not even a software one) could be found.
    #[error(
        "no GPU adapter available ({0}); install a Vulkan driver (e.g. Debian's mesa-vulkan-drivers for the software rasterizer lavapipe)"
    )]
    NoAdapter(String),
    /// The adapter refused to create a device.
    #[error("could not create a GPU device: {0}")]
    Device(String),
    /// Reading the image back failed.
    #[error("reading the rendered image back failed: {0}")]
    Readback(String),
    /// A size of zero or beyond the adapter's limit.
    #[error("invalid image size {0}x{1} (each side must be 1..={2})")]
    Size(u32, u32, u32),
    /// A validation error raised by wgpu.
    #[error("GPU validation error: {0}")]
    Validation(String),
}

/// How a frame is drawn: chosen from the adapter ([`RenderProfile::for_adapter`]), or by the
/// user (`--render-profile`, the app's settings).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum RenderProfile {
    /// egui-wgpu's renderer and egui's normal look (shadows, rounded windows): every frame
    /// drawn in full, as a GPU does it best.
    Standard,
    /// For a software rasterizer: orbitscope's plain egui pipeline, the region cache and its
    /// transfers, and the flat look they rely on (no shadows, square windows).
    Software,
}

impl RenderProfile {
    /// The software profile on a CPU adapter, the standard one on any other.
    pub fn for_adapter(info: &wgpu::AdapterInfo) -> Self {
        if info.device_type == wgpu::DeviceType::Cpu {
            RenderProfile::Software
        } else {
            RenderProfile::Standard
        }
    }

    /// `user`'s choice, else the adapter's.
    pub fn choose(user: Option<RenderProfile>, info: &wgpu::AdapterInfo) -> Self {
        user.unwrap_or_else(|| Self::for_adapter(info))
    }

    /// Its name ("standard", "software").
    pub fn name(self) -> &'static str {
        match self {
            RenderProfile::Standard => "standard",
            RenderProfile::Software => "software",
        }
    }

    /// Whether egui is drawn flat (no shadows, square windows): the software profile's look,
    /// which its region cache relies on.
    pub fn flat_look(self) -> bool {
        self == RenderProfile::Software
    }
}

/// Instance, adapter, device and queue.
pub struct Gpu {
    /// The wgpu instance.
    pub instance: wgpu::Instance,
    /// The adapter in use.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// A device with no window (backends from `WGPU_BACKEND`, all by default).
    pub fn headless() -> Result<Self, RenderError> {
        let instance =
            wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
        Self::with_instance(instance, None)
    }

    /// A device on `instance`, compatible with `surface` when given.
    pub fn with_instance(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, RenderError> {
        keep_freed_heap();
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            force_fallback_adapter: false,
            compatible_surface: surface,
            ..Default::default()
        }))
        .map_err(|e| RenderError::NoAdapter(e.to_string()))?;
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("orbitscope"),
            required_features: wgpu::Features::empty(),
            required_limits: wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits()),
            ..Default::default()
        }))
        .map_err(|e| RenderError::Device(e.to_string()))?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// "name (backend, device type)".
    pub fn adapter_summary(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
    }

    /// "name (backend, device type), P profile".
    pub fn summary(&self, profile: RenderProfile) -> String {
        format!("{}, {} profile", self.adapter_summary(), profile.name())
    }
}

/// Keeps freed heap memory in the process instead of handing it back to the kernel at once.
///
/// lavapipe allocates and frees about 8 MB of binning memory per frame on its own threads;
/// glibc's malloc gave it back (`madvise(MADV_DONTNEED)`) after every frame, and the next
/// frame faulted in and zeroed those pages again — 18 % of the frame loop's CPU samples were
/// the kernel's page faults (perf), and frames took 15–21 ms against 10–15 ms with the
/// memory kept (the everything-on frame, `examples/frame_stats`). A trim threshold of 64 MiB
/// and a fixed mmap threshold of 32 MiB (glibc's largest; fixing the trim threshold would
/// otherwise pin it at 128 KiB and send those blocks to mmap/munmap every frame) stop that.
/// glibc only; elsewhere nothing.
fn keep_freed_heap() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    {
        static ONCE: std::sync::Once = std::sync::Once::new();
        ONCE.call_once(|| {
            // SAFETY: mallopt only sets allocator parameters; it is safe to call at any time.
            unsafe {
                libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
                libc::mallopt(libc::M_TRIM_THRESHOLD, 64 << 20);
            }
        });
    }
}

/// Per-viewport uniform block (matches `View` in the WGSL files).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
struct ViewUniform {
    view_proj: [[f32; 4]; 4],
    size_px: [f32; 2],
    _pad: [f32; 2],
}

/// Byte stride of one uniform entry (the dynamic-offset alignment every adapter accepts).
const UNIFORM_STRIDE: u64 = 256;

/// The uniform buffer shared by the passes: for viewport i, entry 2i is its view-projection and
/// entry 2i+1 the identity (clip-space drawing, used for backgrounds).
pub(crate) struct ViewUniforms {
    layout: wgpu::BindGroupLayout,
    buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    capacity: usize,
    staging: Vec<u8>,
}

impl ViewUniforms {
    fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<ViewUniform>() as u64
                    ),
                },
                count: None,
            }],
        });
        let (buffer, bind_group) = Self::allocate(device, &layout, 16);
        Self {
            layout,
            buffer,
            bind_group,
            capacity: 16,
            staging: Vec::new(),
        }
    }

    fn allocate(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        entries: usize,
    ) -> (wgpu::Buffer, wgpu::BindGroup) {
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("view uniforms"),
            size: UNIFORM_STRIDE * entries as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view uniforms"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &buffer,
                    offset: 0,
                    size: wgpu::BufferSize::new(std::mem::size_of::<ViewUniform>() as u64),
                }),
            }],
        });
        (buffer, bind_group)
    }

    fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, list: &DrawList) {
        let entries = 2 * list.viewports.len().max(1);
        if entries > self.capacity {
            self.capacity = entries.next_power_of_two();
            let (b, g) = Self::allocate(device, &self.layout, self.capacity);
            self.buffer = b;
            self.bind_group = g;
        }
        self.staging.clear();
        self.staging.resize(UNIFORM_STRIDE as usize * entries, 0);
        for (i, v) in list.viewports.iter().enumerate() {
            for (j, m) in [v.view_proj, Mat4::IDENTITY].into_iter().enumerate() {
                let u = ViewUniform {
                    view_proj: m.to_cols_array_2d(),
                    size_px: [v.rect.w, v.rect.h],
                    _pad: [0.0; 2],
                };
                let at = (2 * i + j) * UNIFORM_STRIDE as usize;
                self.staging[at..at + std::mem::size_of::<ViewUniform>()]
                    .copy_from_slice(bytemuck::bytes_of(&u));
            }
        }
        queue.write_buffer(&self.buffer, 0, &self.staging);
    }

    /// Dynamic offset of viewport `i` (`clip_space` for the identity entry).
    fn offset(i: usize, clip_space: bool) -> u32 {
        ((2 * i + usize::from(clip_space)) as u64 * UNIFORM_STRIDE) as u32
    }
}

/// The pixels `[x, y, width, height]` a view's `rect` clips to in a `target`-sized target (its
/// scissor), or `None` when nothing is visible.
pub(crate) fn view_scissor(rect: &RectPx, target: [u32; 2]) -> Option<[u32; 4]> {
    let x0 = rect.x.max(0.0).floor() as u32;
    let y0 = rect.y.max(0.0).floor() as u32;
    let x1 = ((rect.x + rect.w).ceil().max(0.0) as u32).min(target[0]);
    let y1 = ((rect.y + rect.h).ceil().max(0.0) as u32).min(target[1]);
    (x1 > x0 && y1 > y0 && rect.w > 0.0 && rect.h > 0.0).then_some([x0, y0, x1 - x0, y1 - y0])
}

/// The share of a viewport a rectangle overwritten after the pass must hide for the viewport
/// to be drawn piece by piece around it: each piece runs the viewport's vertex shading and
/// set-up again, which a small rectangle's pixels do not repay (a legend box over the 3-D
/// view's planes: the pieces cost lavapipe's queue thread 1.7 M instructions a frame, more
/// than the rasterizers saved).
const PIECES_MIN_SHARE: u64 = 4;

/// Draws with `draw` in the viewport of `rect`, clipped to it and the target, once per piece
/// of it outside the `hidden` rectangles (pixels the frame overwrites after its pass: the
/// region cache's copies) that hide at least 1/[`PIECES_MIN_SHARE`] of it, nothing when no
/// piece is left. Each pixel belongs to one piece, so it still sees its primitives in order;
/// what is drawn under the other hidden rectangles is overwritten.
pub(crate) fn draw_in_view(
    pass: &mut wgpu::RenderPass<'_>,
    rect: &RectPx,
    target: [u32; 2],
    hidden: &[region_cache::PxRect],
    mut draw: impl FnMut(&mut wgpu::RenderPass<'_>),
) {
    let Some(scissor) = view_scissor(rect, target) else {
        return;
    };
    pass.set_viewport(rect.x, rect.y, rect.w, rect.h, 0.0, 1.0);
    let area = |r: &region_cache::PxRect| u64::from(r[2]) * u64::from(r[3]);
    let worth: Vec<region_cache::PxRect> = hidden
        .iter()
        .filter_map(|h| region_cache::intersect(*h, scissor))
        .filter(|h| PIECES_MIN_SHARE * area(h) >= area(&scissor))
        .collect();
    if worth.is_empty() {
        let [x, y, w, h] = scissor;
        pass.set_scissor_rect(x, y, w, h);
        draw(pass);
        return;
    }
    for [x, y, w, h] in region_cache::subtract_all(scissor, &worth) {
        pass.set_scissor_rect(x, y, w, h);
        draw(pass);
    }
}

/// A vertex (or index) buffer that grows as needed.
pub(crate) struct GrowBuffer {
    buffer: wgpu::Buffer,
    capacity: u64,
    label: &'static str,
    usage: wgpu::BufferUsages,
}

impl GrowBuffer {
    fn new(device: &wgpu::Device, label: &'static str) -> Self {
        Self::with_usage(device, label, wgpu::BufferUsages::VERTEX)
    }

    /// A buffer for `usage` (copy destination added).
    fn with_usage(device: &wgpu::Device, label: &'static str, usage: wgpu::BufferUsages) -> Self {
        let capacity = 1 << 16;
        let usage = usage | wgpu::BufferUsages::COPY_DST;
        Self {
            buffer: Self::create(device, label, capacity, usage),
            capacity,
            label,
            usage,
        }
    }

    fn create(
        device: &wgpu::Device,
        label: &'static str,
        size: u64,
        usage: wgpu::BufferUsages,
    ) -> wgpu::Buffer {
        device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size,
            usage,
            mapped_at_creation: false,
        })
    }

    /// Uploads the concatenation of `chunks`.
    fn upload<'a>(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        chunks: impl Iterator<Item = &'a [u8]> + Clone,
    ) {
        let total: u64 = chunks.clone().map(|c| c.len() as u64).sum();
        if total > self.capacity {
            self.capacity = total.next_power_of_two();
            self.buffer = Self::create(device, self.label, self.capacity, self.usage);
        }
        let mut at = 0;
        for c in chunks {
            if !c.is_empty() {
                queue.write_buffer(&self.buffer, at, c);
            }
            at += c.len() as u64;
        }
    }
}

/// The scene passes' blending: straight alpha over what is drawn.
pub(crate) const BLEND: Option<wgpu::BlendState> = Some(wgpu::BlendState::ALPHA_BLENDING);

/// A single-sample 2-D texture of `size_px` and `format` for `usage` (a render target, the
/// region cache).
pub(crate) fn target_texture(
    device: &wgpu::Device,
    label: &str,
    size_px: [u32; 2],
    format: wgpu::TextureFormat,
    usage: wgpu::TextureUsages,
) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: size_px[0],
            height: size_px[1],
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage,
        view_formats: &[],
    })
}

/// A render pipeline with the shared uniform layout and one vertex buffer, blended by `blend`
/// (`None`: the fragment replaces the pixel).
pub(crate) fn pipeline(
    device: &wgpu::Device,
    label: &str,
    wgsl: &str,
    uniforms: &wgpu::BindGroupLayout,
    buffer: wgpu::VertexBufferLayout<'_>,
    format: wgpu::TextureFormat,
    blend: Option<wgpu::BlendState>,
) -> wgpu::RenderPipeline {
    let buffers = [Some(buffer)];
    let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some(label),
        source: wgpu::ShaderSource::Wgsl(wgsl.into()),
    });
    let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some(label),
        bind_group_layouts: &[Some(uniforms)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(label),
        layout: Some(&layout),
        vertex: wgpu::VertexState {
            module: &module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &buffers,
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: wgpu::MultisampleState::default(),
        fragment: Some(wgpu::FragmentState {
            module: &module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format,
                blend,
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// The egui part of a frame.
pub struct EguiFrame<'a> {
    /// Tessellated egui output.
    pub primitives: &'a [egui::ClippedPrimitive],
    /// Texture changes of this frame.
    pub textures_delta: &'a egui::TexturesDelta,
    /// Scale.
    pub pixels_per_point: f32,
    /// Rectangles (pixels `[x, y, width, height]`) that egui alone may paint over the clear
    /// colour, offered to [`region_cache`] (the renderer checks that nothing else does).
    pub cached_regions: &'a [[u32; 4]],
    /// Rectangles (pixels) that an egui mesh may paint over opaquely (the inside of a
    /// window), offered to [`region_cache`] likewise (the renderer checks the cover).
    pub covered_regions: &'a [[u32; 4]],
}

/// All passes of a frame.
pub struct Renderer {
    uniforms: ViewUniforms,
    shapes: shapes::ShapePass,
    lines: lines::LinePass,
    planes: planes::PlanePass,
    egui: egui_wgpu::Renderer,
    egui_pass: egui_pass::EguiPass,
    /// How egui is drawn: by egui-wgpu ([`RenderProfile::Standard`]) or by [`egui_pass`] with
    /// the region cache ([`RenderProfile::Software`]).
    profile: RenderProfile,
    /// Copy the region cache's pixels by transfers after the frame's pass where the target
    /// is a copy destination (the default), else by a fragment shader inside it.
    pub transfer_copies: bool,
    format: wgpu::TextureFormat,
}

impl Renderer {
    /// Pipelines for targets of `format`, drawing by `profile`.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, profile: RenderProfile) -> Self {
        let uniforms = ViewUniforms::new(device);
        Self {
            shapes: shapes::ShapePass::new(device, format, &uniforms.layout),
            lines: lines::LinePass::new(device, format, &uniforms.layout),
            planes: planes::PlanePass::new(device, format, &uniforms.layout),
            egui: egui_wgpu::Renderer::new(
                device,
                format,
                egui_wgpu::RendererOptions {
                    dithering: false,
                    ..Default::default()
                },
            ),
            egui_pass: egui_pass::EguiPass::new(device, format),
            profile,
            transfer_copies: true,
            uniforms,
            format,
        }
    }

    /// The profile frames are drawn by.
    pub fn profile(&self) -> RenderProfile {
        self.profile
    }

    /// Draws the next frames by `profile`; a change starts the region cache afresh (it did
    /// not see the frames drawn the other way).
    pub fn set_profile(&mut self, device: &wgpu::Device, profile: RenderProfile) {
        if profile != self.profile {
            self.egui_pass = egui_pass::EguiPass::new(device, self.format);
            self.profile = profile;
        }
    }

    /// Viewports whose background the last frame's clear stood for (see [`shapes`]).
    pub fn cleared_backgrounds(&self) -> usize {
        self.shapes.cleared_backgrounds()
    }

    /// Line segments drawn in the last frame (after joining, see [`lines`]).
    pub fn line_segments_drawn(&self) -> usize {
        self.lines.uploaded()
    }

    /// What the region cache did in the last frame.
    pub fn cache_stats(&self) -> region_cache::plan::CacheStats {
        self.egui_pass.cache_stats()
    }

    /// The target format the pipelines were built for.
    pub fn format(&self) -> wgpu::TextureFormat {
        self.format
    }

    /// Renders the scene and (optionally) egui into `target` of `size` px and submits.
    pub fn render(
        &mut self,
        gpu: &Gpu,
        target: &wgpu::TextureView,
        size: [u32; 2],
        scene: &DrawList,
        egui: Option<EguiFrame<'_>>,
    ) -> wgpu::SubmissionIndex {
        let (device, queue) = (&gpu.device, &gpu.queue);
        self.uniforms.upload(device, queue, scene);
        self.lines.upload(device, queue, scene);
        self.planes.upload(device, queue, scene);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("frame"),
        });
        // The software profile draws egui by its own pass with the region cache; the standard
        // one hands the meshes to egui-wgpu after the scene.
        let own_egui = egui.is_some() && self.profile == RenderProfile::Software;
        if let Some(e) = &egui {
            for (id, deltas) in &e.textures_delta.set {
                for delta in deltas {
                    self.egui.update_texture(device, queue, *id, delta);
                }
            }
        }
        if let Some(e) = egui.as_ref().filter(|_| own_egui) {
            let scene_px: Vec<[u32; 4]> = scene
                .viewports
                .iter()
                .flat_map(|v| [Some(v.rect), v.frame])
                .flatten()
                .filter_map(|r| view_scissor(&r, size))
                .collect();
            let cache = region_cache::plan::CacheInput {
                regions: e.cached_regions,
                covered: e.covered_regions,
                scene: &scene_px,
                clear: scene.clear,
                // A partial update (new glyphs in the atlas) writes only texels no triangle
                // sampled: egui's atlas keeps a texel of padding around every glyph.
                textures_changed: e
                    .textures_delta
                    .set
                    .iter()
                    .any(|(_, ds)| ds.iter().any(|d| d.pos.is_none()))
                    || !e.textures_delta.free.is_empty(),
                atlas_ready: self.egui.texture(&egui::TextureId::default()).is_some(),
                transfer: self.transfer_copies
                    && target
                        .texture()
                        .usage()
                        .contains(wgpu::TextureUsages::COPY_DST),
            };
            self.egui_pass.upload(
                device,
                queue,
                e.primitives,
                size,
                e.pixels_per_point,
                &cache,
            );
            self.egui_pass.record_cache(&mut encoder, &self.egui);
        }
        let mut extra = Vec::new();
        // The region cache's pixels copied after the pass: the scene need not draw there.
        let hidden = if own_egui {
            self.egui_pass.overwritten()
        } else {
            Vec::new()
        };
        self.shapes.upload(device, queue, scene, size, &hidden);
        {
            // One render pass for everything (the target loaded and stored once), cleared to
            // the colour the shapes pass asks (the views' common background, or the scene's).
            let clear = self.shapes.pass_clear().unwrap_or(scene.clear);
            let mut pass = begin_pass(&mut encoder, target, "frame", Some(clear));
            let bg = &self.uniforms.bind_group;
            self.shapes.record(&mut pass, size, &hidden, scene, bg);
            // The lines in full: thin, their pixels under the copies are few, and each piece
            // would run the vertex shader over every segment of the viewport again.
            self.lines.record(&mut pass, size, &[], scene, bg);
            self.planes.record(&mut pass, size, &hidden, scene, bg);
            if let Some(e) = egui.as_ref().filter(|_| own_egui) {
                self.egui_pass
                    .record(&mut pass, &self.egui, e.primitives, size);
            }
        }
        if own_egui {
            self.egui_pass
                .record_copies(&mut encoder, target, &self.egui);
        }
        if let Some(e) = egui.as_ref().filter(|_| !own_egui) {
            let screen = egui_wgpu::ScreenDescriptor {
                size_in_pixels: size,
                pixels_per_point: e.pixels_per_point,
            };
            extra = self
                .egui
                .update_buffers(device, queue, &mut encoder, e.primitives, &screen);
            let mut pass = begin_pass(&mut encoder, target, "egui-wgpu", None).forget_lifetime();
            self.egui.render(&mut pass, e.primitives, &screen);
        }
        extra.push(encoder.finish());
        let index = queue.submit(extra);
        if let Some(e) = &egui {
            for id in &e.textures_delta.free {
                self.egui.free_texture(id);
            }
        }
        index
    }
}

/// Records a pass that draws, in each visible viewport, that viewport's `count(i, v)` consecutive
/// items of `buffer` (the lines pass draws them as instances, the planes pass as vertices),
/// outside the `hidden` rectangles (see [`draw_in_view`]).
#[allow(clippy::too_many_arguments)]
pub(crate) fn record_items(
    pass: &mut wgpu::RenderPass<'_>,
    size: [u32; 2],
    hidden: &[region_cache::PxRect],
    list: &DrawList,
    uniforms: &wgpu::BindGroup,
    pipeline: &wgpu::RenderPipeline,
    buffer: &wgpu::Buffer,
    count: impl Fn(usize, &draw::ViewportDraw) -> u32,
    draw: impl Fn(&mut wgpu::RenderPass<'_>, std::ops::Range<u32>),
) {
    pass.set_pipeline(pipeline);
    pass.set_vertex_buffer(0, buffer.slice(..));
    let mut first = 0u32;
    for (i, v) in list.viewports.iter().enumerate() {
        let n = count(i, v);
        if n > 0 {
            pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(i, false)]);
            draw_in_view(pass, &v.rect, size, hidden, |pass| {
                draw(pass, first..first + n)
            });
        }
        first += n;
    }
}

/// Begins a pass on `target` (cleared to `clear` if given).
pub(crate) fn begin_pass<'e>(
    encoder: &'e mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    label: &str,
    clear: Option<draw::Rgba>,
) -> wgpu::RenderPass<'e> {
    let load = match clear {
        Some(c) => wgpu::LoadOp::Clear(wgpu::Color {
            r: c[0] as f64,
            g: c[1] as f64,
            b: c[2] as f64,
            a: c[3] as f64,
        }),
        None => wgpu::LoadOp::Load,
    };
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load,
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    })
}
