//! Thick line segments (`shaders/lines.wgsl`): curves, axes, arrows. One instance per segment,
//! expanded in the vertex shader to a quad of a constant pixel width.

use super::draw::{DrawList, LineInstance};
use super::region_cache::PxRect;
use super::{BLEND, GrowBuffer, pipeline, record_items};

/// WGSL source.
pub const WGSL: &str = include_str!("../../shaders/lines.wgsl");

/// The pass.
pub struct LinePass {
    pipeline: wgpu::RenderPipeline,
    instances: GrowBuffer,
}

impl LinePass {
    pub(crate) fn new(
        device: &wgpu::Device,
        format: wgpu::TextureFormat,
        uniforms: &wgpu::BindGroupLayout,
    ) -> Self {
        let attrs = wgpu::vertex_attr_array![
            0 => Float32x3, 1 => Float32, 2 => Float32x3, 3 => Float32x4
        ];
        let mut attrs = attrs;
        // Skip the padding float between `b` and `color`.
        attrs[3].offset = 32;
        let layout = wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<LineInstance>() as u64,
            step_mode: wgpu::VertexStepMode::Instance,
            attributes: &attrs,
        };
        Self {
            pipeline: pipeline(device, "lines", WGSL, uniforms, layout, format, BLEND),
            instances: GrowBuffer::new(device, "line instances"),
        }
    }

    pub(crate) fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, list: &DrawList) {
        let chunks = list
            .viewports
            .iter()
            .map(|v| bytemuck::cast_slice(&v.lines));
        self.instances.upload(device, queue, chunks);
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
            &self.instances.buffer,
            |v| v.lines.len() as u32,
            |pass, r| pass.draw(0..6, r),
        );
    }
}
