//! Read-back of the presented swapchain image (before the overlay is drawn on it), for the
//! viewer's scripted screenshots: what the window shows, not a second offscreen render.

use lumel_render::readback::{map_read, padded_bytes_per_row};
use lumel_render::Gpu;
use lumel_render::{RenderError, Result};

pub(crate) struct SwapchainCapture {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
    /// The swapchain stores blue first.
    bgra: bool,
}

impl SwapchainCapture {
    /// `None` for formats other than 8-bit RGBA/BGRA.
    pub fn new(device: &wgpu::Device, width: u32, height: u32, format: wgpu::TextureFormat) -> Option<Self> {
        use wgpu::TextureFormat as F;
        let bgra = match format {
            F::Rgba8Unorm | F::Rgba8UnormSrgb => false,
            F::Bgra8Unorm | F::Bgra8UnormSrgb => true,
            _ => return None,
        };
        let padded_row = padded_bytes_per_row(width);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("swapchain readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Some(Self { buffer, width, height, padded_row, bgra })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: Some(self.height),
                },
            },
            lumel_render::texture::extent(self.width, self.height),
        );
    }

    /// Waits for the copy and returns the image, alpha set opaque.
    pub fn read(&self, gpu: &Gpu) -> Result<image::RgbaImage> {
        let data = map_read(gpu, &self.buffer)?;
        let row = self.width as usize * 4;
        let mut pixels = Vec::with_capacity(row * self.height as usize);
        for y in 0..self.height as usize {
            let start = y * self.padded_row as usize;
            for p in data[start..start + row].chunks_exact(4) {
                let [r, g, b] = if self.bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] };
                pixels.extend_from_slice(&[r, g, b, 255]);
            }
        }
        image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Readback("short swapchain buffer".into()))
    }
}
