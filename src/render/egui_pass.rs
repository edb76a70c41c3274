//! egui's meshes drawn with orbitscope's own pipeline (`shaders/egui.wgsl`), on the textures
//! egui-wgpu keeps.
//!
//! egui-wgpu's renderer uploads egui's textures and makes their bind groups; its pipeline's
//! fragment shader branches on a uniform (hardware or software texture filtering, dithering),
//! which the software rasterizer lavapipe runs 3–4 times slower per pixel and per triangle than
//! a plain `colour × textureSample` (measured with `examples/frame_stats`: the everything-on
//! frame's egui part 45 ms → 10 ms). This pass draws the same meshes with the same vertex
//! layout, blending and scissors through the plain shader; the texture bind groups are
//! egui-wgpu's own (the group-1 layout here has the same entries, which wgpu deduplicates into
//! the same layout). A paint callback primitive is skipped (orbitscope makes none).

use std::ops::Range;

use super::GrowBuffer;
use super::region_cache::{
    BandHash, CacheTexture, PxRect, RegionMesh, band_hashes, contains, cover_key, covers,
    dirty_spans, intersect, subtract_all, triangle_boxes, trim, union,
};

/// WGSL source.
pub const WGSL: &str = include_str!("../../shaders/egui.wgsl");

/// What the shader's group 0 holds.
#[repr(C)]
#[derive(Clone, Copy, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
struct Locals {
    screen_size_points: [f32; 2],
    pad: [f32; 2],
}

/// The egui pass: pipeline, uniforms and the frame's vertex and index data.
pub struct EguiPass {
    /// By [`Paint`]: the general one, the colour alone for triangles of the font atlas's
    /// white texel, and that without blending for opaque ones.
    pipelines: [wgpu::RenderPipeline; 3],
    locals: wgpu::Buffer,
    locals_bind_group: wgpu::BindGroup,
    last_locals: Option<Locals>,
    vertices: GrowBuffer,
    indices: GrowBuffer,
    /// Per mesh of the last upload: its byte ranges in the vertex and index buffers and its
    /// range in `runs`.
    slices: Vec<(Range<u64>, Range<u64>, Range<usize>)>,
    /// Consecutive triangles of a mesh drawn alike, in egui's order: their index range within
    /// the mesh and how they are painted.
    runs: Vec<(Range<u32>, Paint)>,
    /// The cached regions ([`region_cache`]): the texture, last frame's band hashes per
    /// region, this frame's regions taken from the cache (rectangle and primitives replaced),
    /// and the draws that bring the cache up to date.
    cache: CacheTexture,
    bands: Vec<(PxRect, Vec<BandHash>)>,
    cached: Vec<Cached>,
    cache_indices: GrowBuffer,
    cache_draws: Vec<CacheDraw>,
    cache_index_data: Vec<u32>,
    /// Per primitive: its triangles drawn directly when it belongs to a covered region
    /// (ranges of `direct_draws`, indices in `direct_indices`).
    direct: Vec<Option<Range<usize>>>,
    direct_draws: Vec<CacheDraw>,
    direct_index_data: Vec<u32>,
    direct_indices: GrowBuffer,
    /// The triangles of later meshes that reach a panel copied after the pass, drawn over
    /// the copy in a pass of their own (a panel's separator line, a menu over it).
    late_draws: Vec<CacheDraw>,
    late_index_data: Vec<u32>,
    late_indices: GrowBuffer,
    /// The last upload's copies are transfers after the frame's pass (every cached region's).
    transfer: bool,
    /// Rows of the cached regions drawn again in the last upload.
    rows_drawn: u32,
    /// Every triangle's pixels this frame (see [`triangle_boxes`]), and each primitive's
    /// range of them.
    boxes: Vec<Option<PxRect>>,
    box_ranges: Vec<Range<usize>>,
    /// [`covers`]' recent answers by [`cover_key`] (the window's look, its rectangle).
    cover_memo: std::cell::RefCell<Vec<(u64, bool)>>,
    /// Per primitive of the upload: its scissor and its mesh's index in `slices` (none for a
    /// callback).
    slots: Vec<(Option<PxRect>, Option<usize>)>,
    /// The target format (the cache is not used for an sRGB one: its copy would decode and
    /// encode every texel).
    format: wgpu::TextureFormat,
}

/// A region taken from the cache this frame: its rectangle, the primitives whose pixels in it
/// the copy stands for, and whether those primitives cover it (a window: the copy comes after
/// the frame's last primitive) or it lies on the clear colour (a panel: the copy replaces the
/// primitives).
struct Cached {
    rect: PxRect,
    range: Range<usize>,
    cover: bool,
}

/// A draw into the cache texture: the triangles `indices` (of the cache's index buffer) of
/// mesh `mesh` (its index in the upload; `None`: the clear-colour quad), clipped to
/// `scissor`.
struct CacheDraw {
    mesh: Option<usize>,
    texture: egui::TextureId,
    base_vertex: i32,
    scissor: PxRect,
    paint: Paint,
    indices: Range<u32>,
}

/// What the region cache did in a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CacheStats {
    /// Regions copied from the cache.
    pub regions: usize,
    /// Those of them covered by a window's fill.
    pub covered: usize,
    /// Their rows.
    pub rows: u32,
    /// The rows drawn again.
    pub rows_drawn: u32,
    /// Triangles drawn into the cache.
    pub triangles_drawn: usize,
    /// Draw calls into the cache.
    pub cache_draws: usize,
    /// Draw calls around the regions copied over the frame's primitives.
    pub direct_draws: usize,
    /// Regions copied by a transfer after the frame's pass.
    pub transfers: usize,
    /// Draw calls over those copies (later triangles reaching a panel).
    pub late_draws: usize,
}

/// What a frame's cached regions need: the rectangles offered (pixels), the scene's viewport
/// rectangles (no region may meet one), the clear colour under them and whether egui's
/// textures changed this frame.
pub struct CacheInput<'a> {
    /// Rectangles offered that egui alone paints over the clear colour (panels), pixels.
    pub regions: &'a [PxRect],
    /// Rectangles offered that a mesh paints over opaquely (the inside of windows), pixels.
    pub covered: &'a [PxRect],
    /// Where the scene draws, pixels.
    pub scene: &'a [PxRect],
    /// The target's clear colour.
    pub clear: [f32; 4],
    /// egui replaced or freed a texture this frame (every band is drawn again).
    pub textures_changed: bool,
    /// The font atlas (whose white texel the clear-colour quad uses) is uploaded.
    pub atlas_ready: bool,
    /// The target is a copy destination: the copies are transfers after the frame's pass
    /// (row copies, instead of a fragment shader's pass over every pixel).
    pub transfer: bool,
}

impl EguiPass {
    /// The pipeline for `format` targets.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("egui (orbitscope)"),
            source: wgpu::ShaderSource::Wgsl(WGSL.into()),
        });
        let locals_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("egui locals"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<Locals>() as u64),
                },
                count: None,
            }],
        });
        // The entries of egui-wgpu's texture bind group layout, one for one (texture, sampler,
        // the flags uniform): wgpu pools layouts by their entries, so egui-wgpu's bind groups
        // fit this pipeline.
        let texture_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("egui texture"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        multisampled: false,
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::D2,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 2,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(16),
                    },
                    count: None,
                },
            ],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("egui (orbitscope)"),
            bind_group_layouts: &[Some(&locals_layout), Some(&texture_layout)],
            immediate_size: 0,
        });
        let vertex_layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<egui::epaint::Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Uint32],
        };
        let make = |entry_point: &str, blend: bool| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("egui (orbitscope)"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(vertex_layout.clone())],
                },
                primitive: wgpu::PrimitiveState::default(),
                depth_stencil: None,
                multisample: wgpu::MultisampleState::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(entry_point),
                    compilation_options: Default::default(),
                    // egui's colours are premultiplied; the alpha channel as egui-wgpu blends it.
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: blend.then_some(wgpu::BlendState {
                            color: wgpu::BlendComponent {
                                src_factor: wgpu::BlendFactor::One,
                                dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
                                operation: wgpu::BlendOperation::Add,
                            },
                            alpha: wgpu::BlendComponent {
                                src_factor: wgpu::BlendFactor::OneMinusDstAlpha,
                                dst_factor: wgpu::BlendFactor::One,
                                operation: wgpu::BlendOperation::Add,
                            },
                        }),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let srgb = format.is_srgb();
        let solid_entry = if srgb {
            "fs_solid_linear"
        } else {
            "fs_solid_gamma"
        };
        let pipelines = [
            make(if srgb { "fs_linear" } else { "fs_gamma" }, true),
            make(solid_entry, true),
            make(solid_entry, false),
        ];
        let locals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("egui locals"),
            size: std::mem::size_of::<Locals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let locals_bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("egui locals"),
            layout: &locals_layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: locals.as_entire_binding(),
            }],
        });
        Self {
            pipelines,
            locals,
            locals_bind_group,
            last_locals: None,
            vertices: GrowBuffer::with_usage(device, "egui vertices", wgpu::BufferUsages::VERTEX),
            indices: GrowBuffer::with_usage(device, "egui indices", wgpu::BufferUsages::INDEX),
            slices: Vec::new(),
            runs: Vec::new(),
            cache: CacheTexture::new(device, format),
            bands: Vec::new(),
            cached: Vec::new(),
            cache_indices: GrowBuffer::with_usage(
                device,
                "egui cache indices",
                wgpu::BufferUsages::INDEX,
            ),
            cache_draws: Vec::new(),
            cache_index_data: Vec::new(),
            direct: Vec::new(),
            direct_draws: Vec::new(),
            direct_index_data: Vec::new(),
            direct_indices: GrowBuffer::with_usage(
                device,
                "egui direct indices",
                wgpu::BufferUsages::INDEX,
            ),
            late_draws: Vec::new(),
            late_index_data: Vec::new(),
            late_indices: GrowBuffer::with_usage(
                device,
                "egui late indices",
                wgpu::BufferUsages::INDEX,
            ),
            transfer: false,
            rows_drawn: 0,
            boxes: Vec::new(),
            box_ranges: Vec::new(),
            cover_memo: Default::default(),
            slots: Vec::new(),
            format,
        }
    }

    /// Uploads the screen size and every mesh's vertices and indices, and plans the cached
    /// regions of `cache` (what [`Self::record_cache`] and [`Self::record`] then draw).
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        primitives: &[egui::ClippedPrimitive],
        size_px: [u32; 2],
        pixels_per_point: f32,
        cache: &CacheInput<'_>,
    ) {
        let locals = Locals {
            screen_size_points: [
                size_px[0] as f32 / pixels_per_point,
                size_px[1] as f32 / pixels_per_point,
            ],
            pad: [0.0; 2],
        };
        if self.last_locals != Some(locals) {
            queue.write_buffer(&self.locals, 0, bytemuck::bytes_of(&locals));
            self.last_locals = Some(locals);
        }
        let meshes = || {
            primitives.iter().filter_map(|p| match &p.primitive {
                egui::epaint::Primitive::Mesh(mesh) => Some(mesh),
                egui::epaint::Primitive::Callback(_) => None,
            })
        };
        self.slices.clear();
        self.runs.clear();
        self.slots.clear();
        let mut k = 0;
        for p in primitives {
            let slot = matches!(p.primitive, egui::epaint::Primitive::Mesh(_)).then(|| {
                k += 1;
                k - 1
            });
            let clip = scissor(&p.clip_rect, pixels_per_point, size_px);
            self.slots.push((clip, slot));
        }
        let (mut v0, mut i0) = (0, 0);
        for mesh in meshes() {
            let v1 = v0 + std::mem::size_of_val(mesh.vertices.as_slice()) as u64;
            let i1 = i0 + std::mem::size_of_val(mesh.indices.as_slice()) as u64;
            let r0 = self.runs.len();
            solid_runs(mesh, &mut self.runs, pixels_per_point);
            self.slices.push((v0..v1, i0..i1, r0..self.runs.len()));
            (v0, i0) = (v1, i1);
        }
        // The clear-colour quad the cache's dirty bands start from, after the meshes.
        let fill_base = (v0 / std::mem::size_of::<egui::epaint::Vertex>() as u64) as i32;
        let fill = fill_quad(cache.clear, size_px, pixels_per_point);
        self.plan_cache(
            device,
            size_px,
            pixels_per_point,
            primitives,
            cache,
            fill_base,
        );
        // Vertices (20 bytes) and u32 indices keep every write 4-byte aligned, as wgpu asks.
        self.vertices.upload(
            device,
            queue,
            meshes()
                .map(|m| bytemuck::cast_slice(m.vertices.as_slice()))
                .chain(std::iter::once(bytemuck::cast_slice(fill.as_slice()))),
        );
        self.cache_indices.upload(
            device,
            queue,
            std::iter::once(bytemuck::cast_slice(self.cache_index_data.as_slice())),
        );
        self.direct_indices.upload(
            device,
            queue,
            std::iter::once(bytemuck::cast_slice(self.direct_index_data.as_slice())),
        );
        self.late_indices.upload(
            device,
            queue,
            std::iter::once(bytemuck::cast_slice(self.late_index_data.as_slice())),
        );
        self.indices.upload(
            device,
            queue,
            meshes().map(|m| bytemuck::cast_slice(m.indices.as_slice())),
        );
    }

    /// Plans this frame's cached regions: for each region `input` offers whose pixels depend
    /// on its meshes alone (see [`Self::region_range`] and [`Self::cover_range`]), the bands
    /// to draw again into the cache (the clear colour where needed, then the triangles that
    /// touch them, into `cache_draws`), the primitives the frame replaces by the copy, and the
    /// triangles drawn directly around a covered region.
    fn plan_cache(
        &mut self,
        device: &wgpu::Device,
        size_px: [u32; 2],
        ppp: f32,
        primitives: &[egui::ClippedPrimitive],
        input: &CacheInput<'_>,
        fill_base: i32,
    ) {
        self.cached.clear();
        self.cache_draws.clear();
        self.cache_index_data.clear();
        self.direct.clear();
        self.direct_draws.clear();
        self.direct_index_data.clear();
        self.late_draws.clear();
        self.late_index_data.clear();
        self.rows_drawn = 0;
        self.transfer = input.transfer;
        let offered = input.regions.len() + input.covered.len();
        if self.format.is_srgb() || offered == 0 || !input.atlas_ready {
            self.bands.clear();
            return;
        }
        let fresh = self.cache.ensure(device, self.format, size_px);
        let mut seed = BandHash(0x2545_f491_4f6c_dd1d);
        for c in input.clear {
            seed.mix(u64::from(c.to_bits()));
        }
        seed.mix(u64::from(ppp.to_bits()));
        seed.mix((u64::from(size_px[0]) << 32) | u64::from(size_px[1]));
        let mesh_of = |i: usize| match &primitives[i].primitive {
            egui::epaint::Primitive::Mesh(m) => Some(m),
            egui::epaint::Primitive::Callback(_) => None,
        };
        let vertex_base = |k: usize| {
            (self.slices[k].0.start / std::mem::size_of::<egui::epaint::Vertex>() as u64) as i32
        };
        // Every triangle's pixels, once.
        self.boxes.clear();
        self.box_ranges.clear();
        for (p, (clip, _)) in primitives.iter().zip(&self.slots) {
            let start = self.boxes.len();
            if let (egui::epaint::Primitive::Mesh(mesh), Some(clip)) = (&p.primitive, clip) {
                triangle_boxes(mesh, ppp, *clip, &mut self.boxes);
            }
            self.box_ranges.push(start..self.boxes.len());
        }
        let offers = input
            .regions
            .iter()
            .map(|r| (*r, false))
            .chain(input.covered.iter().map(|r| (*r, true)));
        let mut bands = Vec::with_capacity(offered);
        for (rect, cover) in offers {
            let found = if cover {
                self.cover_range(rect, primitives, ppp).map(|r| (rect, r))
            } else {
                self.region_range(rect, primitives, input)
            };
            let Some((rect, range)) = found else {
                continue;
            };
            if self
                .cached
                .iter()
                .any(|c| intersect(c.rect, rect).is_some())
            {
                continue;
            }
            let meshes: Vec<(usize, RegionMesh<'_>)> = range
                .clone()
                .filter_map(|i| {
                    let (Some(clip), Some(k)) = self.slots[i] else {
                        return None;
                    };
                    Some((
                        k,
                        RegionMesh {
                            mesh: mesh_of(i)?,
                            clip,
                            boxes: &self.boxes[self.box_ranges[i].clone()],
                        },
                    ))
                })
                .collect();
            let now = band_hashes(
                rect,
                meshes.iter().map(|(_, m)| m),
                seed.0 ^ u64::from(cover),
            );
            let previous = if fresh || input.textures_changed {
                None
            } else {
                self.bands
                    .iter()
                    .find(|(r, _)| *r == rect)
                    .map(|(_, b)| b.as_slice())
            };
            for span in dirty_spans(rect, &now, previous) {
                self.rows_drawn += span[3];
                if !cover {
                    let at = self.cache_index_data.len() as u32;
                    self.cache_index_data.extend([0, 1, 2, 0, 2, 3]);
                    self.cache_draws.push(CacheDraw {
                        mesh: None,
                        texture: egui::TextureId::default(),
                        base_vertex: fill_base,
                        scissor: span,
                        paint: Paint::Opaque,
                        indices: at..at + 6,
                    });
                }
                for (k, m) in &meshes {
                    let Some(clip) = intersect(m.clip, span) else {
                        continue;
                    };
                    push_clipped(
                        &mut self.cache_draws,
                        &mut self.cache_index_data,
                        (*k, m.mesh, vertex_base(*k), clip),
                        m.boxes,
                    );
                }
            }
            bands.push((rect, now));
            if input.transfer && !cover {
                // Later meshes' triangles over the panel, in order, over the copy.
                for j in range.end..primitives.len() {
                    let (Some(clip), Some(k), Some(mesh)) =
                        (self.slots[j].0, self.slots[j].1, mesh_of(j))
                    else {
                        continue;
                    };
                    let Some(clip) = intersect(clip, rect) else {
                        continue;
                    };
                    push_clipped(
                        &mut self.late_draws,
                        &mut self.late_index_data,
                        (k, mesh, vertex_base(k), clip),
                        &self.boxes[self.box_ranges[j].clone()],
                    );
                }
            }
            self.cached.push(Cached { rect, range, cover });
        }
        self.bands = bands;
        // A mesh that reaches a region copied over the frame's primitives (a covered one,
        // whose copy comes after the last primitive, or one copied after the pass) is drawn
        // directly, clipped to the parts of its clip rectangle outside every such region (one
        // piece after another, so that each pixel still sees its triangles in order); inside,
        // the copies give the pixels. This holds for a covered region's own meshes (the
        // window's frame and content reaching outside its inside) and for the meshes before
        // them (the window's shadow, the views' labels under it). Like the cache's, these
        // draws take the general pipeline (the same pixels, see [`Paint`]): few pixels each,
        // and lavapipe's cost per draw call is what counts (the everything-on frame: 75 draws
        // here with a run per pipeline, 22 this way).
        self.direct.resize(primitives.len(), None);
        for i in 0..primitives.len() {
            let (Some(clip), Some(k)) = self.slots[i] else {
                continue;
            };
            let Some(mesh) = mesh_of(i) else {
                continue;
            };
            if self.cached.iter().any(|c| !c.cover && c.range.contains(&i)) {
                // A panel's mesh: the copy stands for it.
                continue;
            }
            let over: Vec<PxRect> = self
                .cached
                .iter()
                .filter(|c| (c.cover || self.transfer) && intersect(c.rect, clip).is_some())
                .map(|c| c.rect)
                .collect();
            if over.is_empty() {
                continue;
            }
            let first = self.direct_draws.len();
            let boxes = &self.boxes[self.box_ranges[i].clone()];
            // The pixels of these regions that the mesh's triangles reaching out of them would
            // draw in vain.
            let hidden_px: u64 = boxes
                .iter()
                .flatten()
                .filter(|b| !over.iter().any(|r| contains(*r, **b)))
                .flat_map(|b| over.iter().filter_map(|r| intersect(*b, *r)))
                .map(|r| u64::from(r[2]) * u64::from(r[3]))
                .sum();
            if hidden_px <= PIECES_MIN_PX {
                // One draw in the mesh's own clip rectangle, less the triangles inside a
                // region (the copy overwrites whatever the others draw there).
                push_outside(
                    &mut self.direct_draws,
                    &mut self.direct_index_data,
                    (k, mesh, vertex_base(k), clip),
                    boxes,
                    &over,
                );
            } else {
                // Pieces of the clip rectangle where the mesh's triangles lie (a window's
                // frame: the ring around its inside, not strips across the screen).
                let Some(area) = boxes.iter().flatten().copied().reduce(union) else {
                    continue;
                };
                let Some(near) = intersect(clip, area) else {
                    continue;
                };
                for piece in subtract_all(near, &over) {
                    push_clipped(
                        &mut self.direct_draws,
                        &mut self.direct_index_data,
                        (k, mesh, vertex_base(k), piece),
                        boxes,
                    );
                }
            }
            self.direct[i] = Some(first..self.direct_draws.len());
        }
    }

    /// The meshes that decide every pixel of `rect` (a window's inside): from the first mesh
    /// whose opaque untextured triangles cover `rect` to the frame's last (whatever lies under
    /// `rect` before that mesh is painted over; later meshes are part of what the region
    /// shows). `None` when no mesh covers it.
    fn cover_range(
        &self,
        rect: PxRect,
        primitives: &[egui::ClippedPrimitive],
        ppp: f32,
    ) -> Option<Range<usize>> {
        let a = primitives
            .iter()
            .zip(&self.slots)
            .position(|(p, (clip, _))| {
                let egui::epaint::Primitive::Mesh(mesh) = &p.primitive else {
                    return false;
                };
                if !clip.is_some_and(|c| contains(c, rect)) {
                    return false;
                }
                // The scanline test once per window and look: the answer is kept by digest.
                let Some(key) = cover_key(mesh, rect, ppp) else {
                    return false;
                };
                let mut memo = self.cover_memo.borrow_mut();
                if let Some((_, yes)) = memo.iter().find(|(k, _)| *k == key) {
                    return *yes;
                }
                let yes = covers(mesh, rect, ppp);
                if memo.len() >= 16 {
                    memo.remove(0);
                }
                memo.push((key, yes));
                yes
            })?;
        Some(a..primitives.len())
    }

    /// The part of `rect` that only its own meshes paint, and those meshes: `rect` less the
    /// rows or columns at its edges that a triangle of an earlier mesh reaches (a panel's
    /// separator line; see [`trim`]), and the first run of consecutive meshes clipped inside
    /// that (the trimming stops at the first mesh clipped inside the rectangle trimmed so far,
    /// so every earlier mesh was checked against the final one). `None` when a scene viewport
    /// meets `rect`, when an earlier triangle reaches its middle, or when no mesh lies inside.
    fn region_range(
        &self,
        rect: PxRect,
        primitives: &[egui::ClippedPrimitive],
        input: &CacheInput<'_>,
    ) -> Option<(PxRect, Range<usize>)> {
        if input.scene.iter().any(|v| intersect(*v, rect).is_some()) {
            return None;
        }
        let mut rect = rect;
        // Each earlier mesh's triangles, trimmed away edge by edge; one in the middle refuses.
        for ((p, (clip, _)), boxes) in primitives.iter().zip(&self.slots).zip(&self.box_ranges) {
            let (egui::epaint::Primitive::Mesh(_), Some(clip)) = (&p.primitive, clip) else {
                continue;
            };
            if contains(rect, *clip) {
                // The region's own meshes start here.
                break;
            }
            if intersect(*clip, rect).is_none() {
                continue;
            }
            for px in &self.boxes[boxes.clone()] {
                let Some(px) = px.and_then(|px| intersect(px, rect)) else {
                    continue;
                };
                rect = trim(rect, px)?;
            }
        }
        let inside = |(clip, slot): &(Option<PxRect>, Option<usize>)| {
            slot.is_some() && clip.is_none_or(|c| contains(rect, c))
        };
        let a = self
            .slots
            .iter()
            .position(|s| s.1.is_some() && s.0.is_some_and(|c| contains(rect, c)))?;
        let b = a + self.slots[a..].iter().take_while(|s| inside(s)).count();
        Some((rect, a..b))
    }

    /// The rectangles whose pixels the cache's copies give after every primitive of the
    /// frame (the scene need not draw there).
    pub fn overwritten(&self) -> Vec<PxRect> {
        self.cached
            .iter()
            .filter(|c| c.cover || self.transfer)
            .map(|c| c.rect)
            .collect()
    }

    /// Copies the regions planned for after the frame's pass into `target` (the pass's
    /// target), then draws over them the later triangles that reach a panel among them.
    pub fn record_copies(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        egui: &egui_wgpu::Renderer,
    ) {
        if !self.transfer {
            return;
        }
        for c in &self.cached {
            self.cache.copy_to(encoder, target.texture(), c.rect);
        }
        if !self.late_draws.is_empty() {
            let mut pass = super::begin_pass(encoder, target, "egui over the copies", None);
            pass.set_bind_group(0, &self.locals_bind_group, &[]);
            self.draw_list(&mut pass, egui, &self.late_draws, &self.late_indices);
        }
    }

    /// What the region cache did in the last upload.
    pub fn cache_stats(&self) -> CacheStats {
        CacheStats {
            regions: self.cached.len(),
            covered: self.cached.iter().filter(|c| c.cover).count(),
            rows_drawn: self.rows_drawn,
            cache_draws: self.cache_draws.len(),
            direct_draws: self.direct_draws.len(),
            transfers: if self.transfer { self.cached.len() } else { 0 },
            late_draws: self.late_draws.len(),
            rows: self.cached.iter().map(|c| c.rect[3]).sum(),
            triangles_drawn: self
                .cache_draws
                .iter()
                .filter(|d| d.mesh.is_some())
                .map(|d| d.indices.len() / 3)
                .sum(),
        }
    }

    /// Brings the cached regions up to date (the draws [`Self::upload`] planned), before the
    /// frame's pass.
    pub fn record_cache(&self, encoder: &mut wgpu::CommandEncoder, egui: &egui_wgpu::Renderer) {
        let Some(view) = self.cache.view().filter(|_| !self.cache_draws.is_empty()) else {
            return;
        };
        let mut pass = super::begin_pass(encoder, view, "egui cache", None);
        pass.set_bind_group(0, &self.locals_bind_group, &[]);
        self.draw_list(&mut pass, egui, &self.cache_draws, &self.cache_indices);
    }

    /// Draws the uploaded meshes (the same `primitives` as [`Self::upload`]) in `pass`, each
    /// clipped to its rectangle, with the textures `egui` keeps; a cached region's pixels as
    /// the copy from the cache (a panel's in place of its meshes, a window's after the last
    /// primitive, over what its meshes drew directly), unless the copies are transfers after
    /// the pass ([`Self::record_copies`]).
    pub fn record(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        egui: &egui_wgpu::Renderer,
        primitives: &[egui::ClippedPrimitive],
        size_px: [u32; 2],
    ) {
        pass.set_viewport(0.0, 0.0, size_px[0] as f32, size_px[1] as f32, 0.0, 1.0);
        pass.set_bind_group(0, &self.locals_bind_group, &[]);
        let n = primitives.len().min(self.slots.len());
        let mut i = 0;
        while i < n {
            if let Some(c) = self.cached.iter().find(|c| !c.cover && c.range.start == i) {
                if !self.transfer {
                    self.cache.copy(pass, c.rect);
                    pass.set_bind_group(0, &self.locals_bind_group, &[]);
                }
                i = c.range.end;
                continue;
            }
            let p = &primitives[i];
            i += 1;
            let (egui::epaint::Primitive::Mesh(mesh), (Some([x, y, w, h]), Some(k))) =
                (&p.primitive, self.slots[i - 1])
            else {
                continue;
            };
            if let Some(Some(draws)) = self.direct.get(i - 1) {
                self.draw_list(
                    pass,
                    egui,
                    &self.direct_draws[draws.clone()],
                    &self.direct_indices,
                );
                continue;
            }
            let Some((vertices, indices, runs)) = self.slices.get(k) else {
                break;
            };
            let Some(texture) = egui.texture(&mesh.texture_id) else {
                continue;
            };
            pass.set_scissor_rect(x, y, w, h);
            pass.set_bind_group(1, &texture.bind_group, &[]);
            pass.set_vertex_buffer(0, self.vertices.buffer.slice(vertices.clone()));
            pass.set_index_buffer(
                self.indices.buffer.slice(indices.clone()),
                wgpu::IndexFormat::Uint32,
            );
            for (range, paint) in &self.runs[runs.clone()] {
                pass.set_pipeline(&self.pipelines[*paint as usize]);
                pass.draw_indexed(range.clone(), 0, 0..1);
            }
        }
        // The windows' insides, in egui's order (a later window over an earlier one), unless
        // copied after the pass.
        for c in self.cached.iter().filter(|c| c.cover && !self.transfer) {
            self.cache.copy(pass, c.rect);
        }
        pass.set_scissor_rect(0, 0, size_px[0], size_px[1]);
    }

    /// Draws `draws` (triangles of the whole vertex buffer, indices in `indices`) in `pass`.
    fn draw_list(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        egui: &egui_wgpu::Renderer,
        draws: &[CacheDraw],
        indices: &GrowBuffer,
    ) {
        if draws.is_empty() {
            return;
        }
        pass.set_vertex_buffer(0, self.vertices.buffer.slice(..));
        pass.set_index_buffer(indices.buffer.slice(..), wgpu::IndexFormat::Uint32);
        for d in draws {
            let Some(texture) = egui.texture(&d.texture) else {
                continue;
            };
            let [x, y, w, h] = d.scissor;
            pass.set_scissor_rect(x, y, w, h);
            pass.set_bind_group(1, &texture.bind_group, &[]);
            pass.set_pipeline(&self.pipelines[d.paint as usize]);
            pass.draw_indexed(d.indices.clone(), d.base_vertex, 0..1);
        }
    }
}

/// Appends triangle `t` of `mesh` (upload index `k`, first vertex `base_vertex`, clipped to
/// `scissor`) painted by `paint` to `draws` and its indices to `data`, extending the last
/// draw when it is the same mesh, clip and pipeline.
fn push_triangle(
    draws: &mut Vec<CacheDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    t: usize,
    paint: Paint,
) {
    let at = data.len() as u32;
    data.extend_from_slice(&mesh.indices[3 * t..3 * t + 3]);
    match draws.last_mut() {
        Some(d)
            if d.mesh == Some(k)
                && d.scissor == scissor
                && d.paint == paint
                && d.indices.end == at =>
        {
            d.indices.end = at + 3;
        }
        _ => draws.push(CacheDraw {
            mesh: Some(k),
            texture: mesh.texture_id,
            base_vertex,
            scissor,
            paint,
            indices: at..at + 3,
        }),
    }
}

/// Appends every triangle of `mesh` (as in [`push_triangle`]) whose pixels `boxes` meet its
/// `scissor`, in order, painted by the general pipeline.
fn push_clipped(
    draws: &mut Vec<CacheDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    boxes: &[Option<PxRect>],
) {
    for (t, px) in boxes.iter().enumerate() {
        if px.is_some_and(|px| intersect(px, scissor).is_some()) {
            push_triangle(
                draws,
                data,
                (k, mesh, base_vertex, scissor),
                t,
                Paint::Textured,
            );
        }
    }
}

/// Appends to `draws` (one draw, unless [`push_triangle`] splits it) the triangles of `mesh`
/// that may touch `scissor` and lie in none of the rectangles `inside` (see [`push_clipped`]).
fn push_outside(
    draws: &mut Vec<CacheDraw>,
    data: &mut Vec<u32>,
    (k, mesh, base_vertex, scissor): (usize, &egui::Mesh, i32, PxRect),
    boxes: &[Option<PxRect>],
    inside: &[PxRect],
) {
    for (t, px) in boxes.iter().enumerate() {
        let Some(px) = px.filter(|px| intersect(*px, scissor).is_some()) else {
            continue;
        };
        if inside.iter().any(|r| contains(*r, px)) {
            continue;
        }
        push_triangle(
            draws,
            data,
            (k, mesh, base_vertex, scissor),
            t,
            Paint::Textured,
        );
    }
}

/// A quad over the whole `size_px` target in the colour `clear` (8-bit, as a clear stores it),
/// on the font atlas's white texel.
fn fill_quad(clear: [f32; 4], size_px: [u32; 2], ppp: f32) -> [egui::epaint::Vertex; 4] {
    let c = clear.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8);
    let color = egui::Color32::from_rgba_premultiplied(c[0], c[1], c[2], c[3]);
    let (w, h) = (size_px[0] as f32 / ppp, size_px[1] as f32 / ppp);
    [(0.0, 0.0), (w, 0.0), (w, h), (0.0, h)].map(|(x, y)| egui::epaint::Vertex {
        pos: egui::pos2(x, y),
        uv: egui::epaint::WHITE_UV,
        color,
    })
}

/// How a run of egui's triangles is painted, from the most general: each pipeline paints the
/// triangles of the later kinds the same as its own, so a run may always be drawn as a more
/// general one.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Paint {
    /// Colour × texture sample, blended (egui-wgpu's own arithmetic).
    Textured = 0,
    /// Every vertex on the font atlas's white texel, where the sample is exactly 1 (the
    /// atlas's top-left texel is white and the sampler clamps): the colour alone, blended.
    Solid = 1,
    /// Solid and every vertex opaque (alpha 255: blended over anything, the colour itself):
    /// the colour alone, not blended (lavapipe does not read the target).
    Opaque = 2,
}

/// The area, px², from which a triangle gets the cheaper pipeline its vertices allow. Below it
/// the general one paints it: egui's feathering interleaves thin blended strips with the fill
/// of every shape, and a run of its own for each small piece cost lavapipe more per draw than
/// the cheaper pixels saved (the everything-on frame under callgrind: 167M instructions with
/// a run for every piece of two triangles or more, 123M this way; 1024 px² gives the same).
const MIN_AREA_PX2: f32 = 4096.0;

/// The pixels a mesh drawn directly may draw in vain inside the regions copied over it and
/// still be drawn whole (one draw in its clip rectangle, less its triangles inside a region);
/// above it the mesh is drawn piece by piece around the regions. lavapipe's cost per draw
/// (each piece runs the vertex shader and the set-up again) is a few thousand pixels' worth: a
/// window's fill (~230 000 px under its cached inside) goes in pieces, the views' labels
/// around the cached legends (a few hundred px of triangles crossing a box's edge) whole.
const PIECES_MIN_PX: u64 = 16_384;

/// Splits `mesh`'s triangles, in order, into runs by [`Paint`], appended to `runs`: runs of
/// consecutive large solid triangles painted the cheapest way all of them allow, the rest
/// with the general pipeline.
fn solid_runs(mesh: &egui::Mesh, runs: &mut Vec<(Range<u32>, Paint)>, pixels_per_point: f32) {
    let atlas = mesh.texture_id == egui::TextureId::default();
    let min_area = MIN_AREA_PX2 / (pixels_per_point * pixels_per_point);
    let paint = |t: usize| {
        let v = [0, 1, 2].map(|k| &mesh.vertices[mesh.indices[3 * t + k] as usize]);
        let (a, b) = (v[1].pos - v[0].pos, v[2].pos - v[0].pos);
        if !atlas
            || v.iter().any(|v| v.uv != egui::epaint::WHITE_UV)
            || 0.5 * (a.x * b.y - a.y * b.x).abs() < min_area
        {
            Paint::Textured
        } else if v.iter().all(|v| v.color.a() == 255) {
            Paint::Opaque
        } else {
            Paint::Solid
        }
    };
    let first = runs.len();
    for t in 0..mesh.indices.len() / 3 {
        let p = paint(t);
        let range = (3 * t) as u32..(3 * t + 3) as u32;
        let fresh = runs.len() == first;
        match runs.last_mut() {
            // A large solid triangle after an opaque one: the run becomes solid.
            Some((r, k))
                if !fresh && (*k == p || (*k > Paint::Textured && p > Paint::Textured)) =>
            {
                r.end = range.end;
                *k = (*k).min(p);
            }
            _ => runs.push((range, p)),
        }
    }
}

/// A clip rectangle in points as a scissor `[x, y, width, height]` in pixels of a `size_px`
/// target (rounded to the nearest pixel, clamped to the target), or `None` when empty.
fn scissor(clip: &egui::Rect, pixels_per_point: f32, size_px: [u32; 2]) -> Option<[u32; 4]> {
    let px = |v: f32, max: u32| ((pixels_per_point * v).round().max(0.0) as u32).min(max);
    let x0 = px(clip.min.x, size_px[0]);
    let y0 = px(clip.min.y, size_px[1]);
    let x1 = px(clip.max.x, size_px[0]).max(x0);
    let y1 = px(clip.max.y, size_px[1]).max(y0);
    (x1 > x0 && y1 > y0).then_some([x0, y0, x1 - x0, y1 - y0])
}

#[cfg(test)]
mod tests {
    use super::scissor;

    #[test]
    fn scissors_round_and_clamp_to_the_target() {
        let r = |x0, y0, x1, y1| egui::Rect::from_min_max(egui::pos2(x0, y0), egui::pos2(x1, y1));
        assert_eq!(
            scissor(&r(10.4, 20.6, 100.5, 50.0), 1.0, [800, 600]),
            Some([10, 21, 91, 29])
        );
        assert_eq!(
            scissor(&r(-5.0, -5.0, 1e6, 1e6), 2.0, [800, 600]),
            Some([0, 0, 800, 600])
        );
        assert_eq!(scissor(&r(900.0, 0.0, 1000.0, 10.0), 1.0, [800, 600]), None);
        assert_eq!(scissor(&r(10.0, 10.0, 10.2, 50.0), 1.0, [800, 600]), None);
        assert_eq!(
            scissor(&r(f32::NEG_INFINITY, 0.0, f32::INFINITY, 10.0), 1.0, [8, 6]),
            Some([0, 0, 8, 6])
        );
    }
}
