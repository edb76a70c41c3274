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
use super::region_cache::plan::{CacheInput, CacheStats, MeshDraw, Paint};
use super::region_cache::plan::{MeshSlots, Plan, Slot};
use super::region_cache::{CacheTexture, PxRect};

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
    /// The cached regions ([`super::region_cache`]): the texture, the frame's plan, and the
    /// index buffers of its draws (into the cache, around the copies, over a copied panel).
    cache: CacheTexture,
    plan: Plan,
    cache_indices: GrowBuffer,
    direct_indices: GrowBuffer,
    late_indices: GrowBuffer,
    /// Per primitive of the upload: its scissor and its mesh's index in `slices` (none for a
    /// callback).
    slots: Vec<Slot>,
    /// Per mesh of the upload: its first vertex.
    vertex_bases: Vec<i32>,
    /// The target format (the cache is not used for an sRGB one: its copy would decode and
    /// encode every texel).
    format: wgpu::TextureFormat,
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
            plan: Plan::default(),
            cache_indices: GrowBuffer::with_usage(
                device,
                "egui cache indices",
                wgpu::BufferUsages::INDEX,
            ),
            direct_indices: GrowBuffer::with_usage(
                device,
                "egui direct indices",
                wgpu::BufferUsages::INDEX,
            ),
            late_indices: GrowBuffer::with_usage(
                device,
                "egui late indices",
                wgpu::BufferUsages::INDEX,
            ),
            vertex_bases: Vec::new(),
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
        self.vertex_bases.clear();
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
            self.vertex_bases
                .push((v0 / std::mem::size_of::<egui::epaint::Vertex>() as u64) as i32);
            (v0, i0) = (v1, i1);
        }
        // The clear-colour quad the cache's dirty bands start from, after the meshes.
        let fill_base = (v0 / std::mem::size_of::<egui::epaint::Vertex>() as u64) as i32;
        let fill = fill_quad(cache.clear, size_px, pixels_per_point);
        self.plan.plan(
            &mut self.cache,
            device,
            self.format,
            size_px,
            pixels_per_point,
            primitives,
            &MeshSlots {
                slots: &self.slots,
                vertex_bases: &self.vertex_bases,
                fill_base,
            },
            cache,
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
            std::iter::once(bytemuck::cast_slice(self.plan.cache_index_data.as_slice())),
        );
        self.direct_indices.upload(
            device,
            queue,
            std::iter::once(bytemuck::cast_slice(self.plan.direct_index_data.as_slice())),
        );
        self.late_indices.upload(
            device,
            queue,
            std::iter::once(bytemuck::cast_slice(self.plan.late_index_data.as_slice())),
        );
        self.indices.upload(
            device,
            queue,
            meshes().map(|m| bytemuck::cast_slice(m.indices.as_slice())),
        );
    }

    /// The rectangles whose pixels the cache's copies give after every primitive of the
    /// frame (the scene need not draw there).
    pub fn overwritten(&self) -> Vec<PxRect> {
        self.plan.overwritten()
    }

    /// What the region cache did in the last upload.
    pub fn cache_stats(&self) -> CacheStats {
        self.plan.stats()
    }

    /// Copies the regions planned for after the frame's pass into `target` (the pass's
    /// target), then draws over them the later triangles that reach a panel among them.
    pub fn record_copies(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        egui: &egui_wgpu::Renderer,
    ) {
        if !self.plan.transfer {
            return;
        }
        for c in &self.plan.cached {
            self.cache.copy_to(encoder, target.texture(), c.rect);
        }
        if !self.plan.late_draws.is_empty() {
            let mut pass = super::begin_pass(encoder, target, "egui over the copies", None);
            pass.set_bind_group(0, &self.locals_bind_group, &[]);
            self.draw_list(&mut pass, egui, &self.plan.late_draws, &self.late_indices);
        }
    }

    /// Brings the cached regions up to date (the draws [`Self::upload`] planned), before the
    /// frame's pass.
    pub fn record_cache(&self, encoder: &mut wgpu::CommandEncoder, egui: &egui_wgpu::Renderer) {
        let Some(view) = self
            .cache
            .view()
            .filter(|_| !self.plan.cache_draws.is_empty())
        else {
            return;
        };
        let mut pass = super::begin_pass(encoder, view, "egui cache", None);
        pass.set_bind_group(0, &self.locals_bind_group, &[]);
        self.draw_list(&mut pass, egui, &self.plan.cache_draws, &self.cache_indices);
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
            if let Some(c) = self
                .plan
                .cached
                .iter()
                .find(|c| !c.cover && c.range.start == i)
            {
                if !self.plan.transfer {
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
            if let Some(Some(draws)) = self.plan.direct.get(i - 1) {
                self.draw_list(
                    pass,
                    egui,
                    &self.plan.direct_draws[draws.clone()],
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
        for c in self
            .plan
            .cached
            .iter()
            .filter(|c| c.cover && !self.plan.transfer)
        {
            self.cache.copy(pass, c.rect);
        }
        pass.set_scissor_rect(0, 0, size_px[0], size_px[1]);
    }

    /// Draws `draws` (triangles of the whole vertex buffer, indices in `indices`) in `pass`.
    fn draw_list(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        egui: &egui_wgpu::Renderer,
        draws: &[MeshDraw],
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

/// The area, px², from which a triangle gets the cheaper pipeline its vertices allow. Below it
/// the general one paints it: egui's feathering interleaves thin blended strips with the fill
/// of every shape, and a run of its own for each small piece cost lavapipe more per draw than
/// the cheaper pixels saved (the everything-on frame under callgrind: 167M instructions with
/// a run for every piece of two triangles or more, 123M this way; 1024 px² gives the same).
const MIN_AREA_PX2: f32 = 4096.0;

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
