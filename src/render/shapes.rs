//! Filled triangles (`shaders/shapes.wgsl`): view backgrounds, the ground, the walker's legs and
//! masses, markers. This pass clears the target.

use super::draw::{DrawList, ShapeVertex};
use super::region_cache::PxRect;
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
        }
    }

    pub(crate) fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, list: &DrawList) {
        self.backgrounds.clear();
        for v in &list.viewports {
            let color = v.background.unwrap_or([0.0; 4]);
            self.backgrounds
                .extend(BACKGROUND.iter().map(|p| ShapeVertex {
                    pos: [p[0], p[1], 0.5],
                    color,
                }));
        }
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
        let mut first = (6 * list.viewports.len()) as u32;
        for (i, v) in list.viewports.iter().enumerate() {
            let n = v.shapes.len() as u32;
            // The background fills the view's whole rectangle (with the axes' margin).
            if let Some(bg) = v.background {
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
