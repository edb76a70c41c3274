//! Translucent planes (`shaders/planes.wgsl`): the tangent planes of the Poincaré sections Γ±
//! and the moving section S(τ), alpha-blended over the curves, with a rim and a faint grid.

use super::draw::{DrawList, PlaneVertex};
use super::region_cache::PxRect;
use super::{BLEND, GrowBuffer, pipeline, record_items};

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
            pipeline: pipeline(device, "planes", WGSL, uniforms, layout, format, BLEND),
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
        pass: &mut wgpu::RenderPass<'_>,
        size: [u32; 2],
        hidden: &[PxRect],
        list: &DrawList,
        uniforms: &wgpu::BindGroup,
    ) {
        record_items(
            pass,
            size,
            hidden,
            list,
            uniforms,
            &self.pipeline,
            &self.vertices.buffer,
            |_, v| v.planes.len() as u32,
            |pass, r| pass.draw(r, 0..1),
        );
    }
}
