//! Filled triangles (`shaders/shapes.wgsl`): view backgrounds, the ground, the walker's legs and
//! masses, markers. This pass clears the target.
//!
//! An opaque background costs the software rasterizer ~25 instructions a pixel (the
//! everything-on frame: ~11 M of ~75 M for ~0.43 MP), a clear almost nothing. So where the
//! views that share the largest opaque background colour lie on whole pixels and overlap no
//! other view, the frame is cleared to that colour, their backgrounds are not drawn, and the
//! rest of the target (less the rectangles the region cache overwrites after the pass) gets
//! the scene's clear colour from quads of one draw — the same pixels.

use super::draw::{DrawList, Rgba, ShapeVertex};
use super::region_cache::{PxRect, intersect, subtract_all};
use super::{BLEND, GrowBuffer, ViewUniforms, draw_in_view, pipeline};

/// WGSL source.
pub const WGSL: &str = include_str!("../../shaders/shapes.wgsl");

/// Clip-space quad for backgrounds (two triangles), colour patched per viewport.
const BACKGROUND: [[f32; 2]; 6] = [
    [-1., -1.],
    [1., -1.],
    [1., 1.],
    [-1., -1.],
    [1., 1.],
    [-1., 1.],
];

/// The pass.
pub struct ShapePass {
    pipeline: wgpu::RenderPipeline,
    /// The same without blending, for opaque view backgrounds (the same pixels: an opaque
    /// colour blended over anything is itself; lavapipe skips reading the target).
    opaque: wgpu::RenderPipeline,
    vertices: GrowBuffer,
    backgrounds: Vec<ShapeVertex>,
    /// The pass's clear colour when it stands for backgrounds, the viewports whose background
    /// it stands for, and the vertices of the quads of the scene's clear colour around them
    /// (after the backgrounds in the buffer).
    clear: Option<Rgba>,
    cleared: Vec<bool>,
    fill_vertices: u32,
}

impl ShapePass {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        uniforms: &wgpu::BindGroupLayout,
    ) -> Self {
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];
        let layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<ShapeVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attrs,
        };
        Self {
            pipeline: pipeline(
                device,
                "shapes",
                WGSL,
                uniforms,
                layout.clone(),
                format,
                BLEND,
            ),
            opaque: pipeline(
                device,
                "opaque shapes",
                WGSL,
                uniforms,
                layout,
                format,
                None,
            ),
            vertices: GrowBuffer::new(device, "shape vertices"),
            backgrounds: Vec::new(),
            clear: None,
            cleared: Vec::new(),
            fill_vertices: 0,
        }
    }

    /// Viewports whose background the last frame's clear stood for.
    pub(crate) fn cleared_backgrounds(&self) -> usize {
        self.cleared.iter().filter(|c| **c).count()
    }

    /// The colour the frame's pass must clear to (None: the scene's own clear colour).
    pub(crate) fn pass_clear(&self) -> Option<Rgba> {
        self.clear
    }

    /// Decides which backgrounds the pass's clear stands for (see the module's docs): the
    /// opaque colour whose views (on whole pixels, inside `size`, meeting no other viewport)
    /// cover the most pixels, when they cover more than the quads of the scene's clear colour
    /// needed around them (the target less those views and the `hidden` rectangles); appends
    /// those quads to `self.backgrounds`.
    fn plan_clear(&mut self, list: &DrawList, size: [u32; 2], hidden: &[PxRect]) {
        self.clear = None;
        self.cleared.clear();
        self.cleared.resize(list.viewports.len(), false);
        self.fill_vertices = 0;
        let whole = |v: &super::draw::ViewportDraw| {
            let r = v.frame.unwrap_or(v.rect);
            let px = [r.x, r.y, r.w, r.h];
            (px.iter().all(|c| c.fract() == 0.0 && *c >= 0.0)
                && r.x + r.w <= size[0] as f32
                && r.y + r.h <= size[1] as f32
                && r.w > 0.0
                && r.h > 0.0)
                .then_some([r.x as u32, r.y as u32, r.w as u32, r.h as u32])
        };
        let rects: Vec<Option<PxRect>> = list.viewports.iter().map(whole).collect();
        let lone = |i: usize| {
            let Some(r) = rects[i] else { return false };
            list.viewports.iter().enumerate().all(|(j, w)| {
                j == i
                    || [Some(w.rect), w.frame].into_iter().flatten().all(|o| {
                        super::view_scissor(&o, size).is_none_or(|o| intersect(o, r).is_none())
                    })
            })
        };
        let candidates: Vec<(usize, Rgba, PxRect)> = (0..list.viewports.len())
            .filter_map(|i| {
                let bg = list.viewports[i].background.filter(|c| c[3] >= 1.0)?;
                (bg != list.clear && lone(i)).then_some((i, bg, rects[i]?))
            })
            .collect();
        let area = |r: &PxRect| u64::from(r[2]) * u64::from(r[3]);
        let Some((colour, views_px)) = candidates
            .iter()
            .map(|(_, c, _)| {
                let px: u64 = candidates
                    .iter()
                    .filter(|(_, d, _)| d == c)
                    .map(|(_, _, r)| area(r))
                    .sum();
                (*c, px)
            })
            .max_by_key(|(_, px)| *px)
        else {
            return;
        };
        let mut cut: Vec<PxRect> = candidates
            .iter()
            .filter(|(_, c, _)| *c == colour)
            .map(|(_, _, r)| *r)
            .collect();
        cut.extend_from_slice(hidden);
        let fills = subtract_all([0, 0, size[0], size[1]], &cut);
        if fills.iter().map(area).sum::<u64>() >= views_px {
            return;
        }
        for (i, c, _) in &candidates {
            if *c == colour {
                self.cleared[*i] = true;
            }
        }
        self.clear = Some(colour);
        let (w, h) = (size[0] as f32, size[1] as f32);
        for [x, y, rw, rh] in fills {
            let (x0, x1) = (2.0 * x as f32 / w - 1.0, 2.0 * (x + rw) as f32 / w - 1.0);
            let (y0, y1) = (1.0 - 2.0 * y as f32 / h, 1.0 - 2.0 * (y + rh) as f32 / h);
            let v = |x: f32, y: f32| ShapeVertex {
                pos: [x, y, 0.5],
                color: list.clear,
            };
            self.backgrounds.extend_from_slice(&[
                v(x0, y0),
                v(x1, y0),
                v(x1, y1),
                v(x0, y0),
                v(x1, y1),
                v(x0, y1),
            ]);
            self.fill_vertices += 6;
        }
    }

    /// Uploads the backgrounds, the quads of the clear colour (see [`Self::plan_clear`]) and
    /// the shapes of `list` for a target of `size` px whose `hidden` rectangles the frame
    /// overwrites after its pass.
    pub(crate) fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        list: &DrawList,
        size: [u32; 2],
        hidden: &[PxRect],
    ) {
        self.backgrounds.clear();
        for v in &list.viewports {
            let color = v.background.unwrap_or([0.0; 4]);
            self.backgrounds
                .extend(BACKGROUND.iter().map(|p| ShapeVertex {
                    pos: [p[0], p[1], 0.5],
                    color,
                }));
        }
        self.plan_clear(list, size, hidden);
        let bgs: &[u8] = bytemuck::cast_slice(&self.backgrounds);
        let chunks = std::iter::once(bgs).chain(
            list.viewports
                .iter()
                .map(|v| bytemuck::cast_slice(&v.shapes)),
        );
        self.vertices.upload(device, queue, chunks);
    }

    pub(crate) fn record(
        &self,
        pass: &mut wgpu::RenderPass<'_>,
        size: [u32; 2],
        hidden: &[PxRect],
        list: &DrawList,
        uniforms: &wgpu::BindGroup,
    ) {
        pass.set_vertex_buffer(0, self.vertices.buffer.slice(..));
        let fills = (6 * list.viewports.len()) as u32;
        if self.fill_vertices > 0 {
            // The scene's clear colour around the views the pass's clear stands for.
            pass.set_viewport(0.0, 0.0, size[0] as f32, size[1] as f32, 0.0, 1.0);
            pass.set_scissor_rect(0, 0, size[0], size[1]);
            pass.set_pipeline(&self.opaque);
            pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(0, true)]);
            pass.draw(fills..fills + self.fill_vertices, 0..1);
        }
        let mut first = fills + self.fill_vertices;
        for (i, v) in list.viewports.iter().enumerate() {
            let n = v.shapes.len() as u32;
            // The background fills the view's whole rectangle (with the axes' margin).
            if let Some(bg) = v.background.filter(|_| !self.cleared[i]) {
                pass.set_pipeline(if bg[3] >= 1.0 {
                    &self.opaque
                } else {
                    &self.pipeline
                });
                pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(i, true)]);
                let b = 6 * i as u32;
                draw_in_view(pass, &v.frame.unwrap_or(v.rect), size, hidden, |pass| {
                    pass.draw(b..b + 6, 0..1)
                });
            }
            if n > 0 {
                pass.set_pipeline(&self.pipeline);
                pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(i, false)]);
                draw_in_view(pass, &v.rect, size, hidden, |pass| {
                    pass.draw(first..first + n, 0..1)
                });
            }
            first += n;
        }
    }
}
