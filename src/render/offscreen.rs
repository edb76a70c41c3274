//! Rendering with no window: a texture target, read back to RGBA bytes, written as PNG.

use std::path::Path;

use super::{Gpu, OFFSCREEN_FORMAT, RenderError};

/// An offscreen colour target with its read-back buffer.
pub struct Offscreen {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    size: [u32; 2],
    padded_row: u32,
    bgra: bool,
}

impl Offscreen {
    /// A `width × height` target in [`OFFSCREEN_FORMAT`].
    pub fn new(gpu: &Gpu, size: [u32; 2]) -> Result<Self, RenderError> {
        Self::with_format(gpu, size, OFFSCREEN_FORMAT)
    }

    /// A target in `format` (an 8-bit RGBA or BGRA format, e.g. a window surface's).
    pub fn with_format(
        gpu: &Gpu,
        size: [u32; 2],
        format: wgpu::TextureFormat,
    ) -> Result<Self, RenderError> {
        use wgpu::TextureFormat as F;
        let bgra = match format {
            F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
            F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
            other => {
                return Err(RenderError::Readback(format!(
                    "cannot read back a {other:?} target"
                )));
            }
        };
        let max = gpu.device.limits().max_texture_dimension_2d;
        if size[0] == 0 || size[1] == 0 || size[0] > max || size[1] > max {
            return Err(RenderError::Size(size[0], size[1], max));
        }
        // A copy destination too: the region cache's copies are transfers.
        let texture = super::target_texture(
            &gpu.device,
            "offscreen",
            size,
            format,
            wgpu::TextureUsages::RENDER_ATTACHMENT
                | wgpu::TextureUsages::COPY_SRC
                | wgpu::TextureUsages::COPY_DST,
        );
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (4 * size[0]).div_ceil(align) * align;
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: padded_row as u64 * size[1] as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Ok(Self {
            texture,
            view,
            readback,
            size,
            padded_row,
            bgra,
        })
    }

    /// The view to render into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// Size, px.
    pub fn size(&self) -> [u32; 2] {
        self.size
    }

    /// Copies the target to memory: tightly packed RGBA8, rows top to bottom.
    pub fn read_rgba(&self, gpu: &Gpu) -> Result<Vec<u8>, RenderError> {
        let mut encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor {
                label: Some("readback"),
            });
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &self.texture,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.size[1]),
                },
            },
            wgpu::Extent3d {
                width: self.size[0],
                height: self.size[1],
                depth_or_array_layers: 1,
            },
        );
        gpu.queue.submit([encoder.finish()]);
        let slice = self.readback.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        gpu.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        rx.recv()
            .map_err(|e| RenderError::Readback(e.to_string()))?
            .map_err(|e| RenderError::Readback(e.to_string()))?;
        let row = 4 * self.size[0] as usize;
        let mut out = Vec::with_capacity(row * self.size[1] as usize);
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| RenderError::Readback(e.to_string()))?;
            for r in data.chunks(self.padded_row as usize) {
                out.extend_from_slice(&r[..row]);
            }
        }
        self.readback.unmap();
        if self.bgra {
            for px in out.chunks_exact_mut(4) {
                px.swap(0, 2);
            }
        }
        Ok(out)
    }
}

/// Why a PNG could not be written.
#[derive(Debug, thiserror::Error)]
pub enum PngError {
    /// The file could not be created or put in place.
    #[error(transparent)]
    Output(#[from] crate::output::OutputError),
    /// The encoder failed.
    #[error("cannot encode {path} as PNG: {source}")]
    Encode {
        /// The path.
        path: String,
        /// The cause.
        source: png::EncodingError,
    },
}

/// Writes tightly packed RGBA8 pixels as a PNG file.
pub fn write_png(path: &Path, size: [u32; 2], rgba: &[u8]) -> Result<(), PngError> {
    let name = path.display().to_string();
    let mut file = crate::output::OutFile::create(path).map_err(PngError::Output)?;
    let mut enc = png::Encoder::new(&mut file, size[0], size[1]);
    enc.set_color(png::ColorType::Rgba);
    enc.set_depth(png::BitDepth::Eight);
    let encode = |source| PngError::Encode {
        path: name.clone(),
        source,
    };
    let mut w = enc.write_header().map_err(encode)?;
    w.write_image_data(rgba).map_err(encode)?;
    w.finish().map_err(encode)?;
    file.commit().map_err(PngError::Output)
}
