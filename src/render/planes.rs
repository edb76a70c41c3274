//! Translucent planes (`shaders/planes.wgsl`): the tangent planes of the Poincaré sections Γ±
//! and the moving section S(τ), alpha-blended over the curves, with a rim and a faint grid.

use super::draw::{DrawList, PlaneVertex};
use super::{GrowBuffer, ViewUniforms, begin_pass, pipeline, set_view};

/// WGSL source.
pub const WGSL: &str = include_str!("../../shaders/planes.wgsl");

/// The pass.
pub struct PlanePass {
    pipeline: wgpu::RenderPipeline,
    vertices: GrowBuffer,
}

impl PlanePass {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        uniforms: &wgpu::BindGroupLayout,
    ) -> Self {
        let attrs = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4, 2 => Float32x2];
        let layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<PlaneVertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &attrs,
        };
        Self {
            pipeline: pipeline(
                device,
                "planes",
                WGSL,
                uniforms,
                &[Some(layout)],
                format,
                wgpu::BlendState::ALPHA_BLENDING,
            ),
            vertices: GrowBuffer::new(device, "plane vertices"),
        }
    }

    pub(crate) fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, list: &DrawList) {
        let chunks = list
            .viewports
            .iter()
            .map(|v| bytemuck::cast_slice(&v.planes));
        self.vertices.upload(device, queue, chunks);
    }

    pub(crate) fn record(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        target: &wgpu::TextureView,
        size: [u32; 2],
        list: &DrawList,
        uniforms: &wgpu::BindGroup,
    ) {
        let mut pass = begin_pass(encoder, target, "planes", None);
        pass.set_pipeline(&self.pipeline);
        pass.set_vertex_buffer(0, self.vertices.buffer.slice(..));
        let mut first = 0u32;
        for (i, v) in list.viewports.iter().enumerate() {
            let n = v.planes.len() as u32;
            if n > 0 && set_view(&mut pass, &v.rect, size) {
                pass.set_bind_group(0, uniforms, &[ViewUniforms::offset(i, false)]);
                pass.draw(first..first + n, 0..1);
            }
            first += n;
        }
    }
}
