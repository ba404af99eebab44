//! GPU → CPU copies: buffers mapped and read, Rgba16Float textures read as [`HdrImage`]s, and
//! the offscreen colour target whose rows are padded to 256 bytes.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::hdr_image::HdrImage;
use crate::texture::extent;

/// Offscreen output format: the hardware does the sRGB encoding on store.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// A buffer that an 8-bit RGBA (or BGRA) texture of `width` × `height` is copied into, rows
/// padded to 256 bytes, and read back from as an image.
pub struct RgbaReadback {
    buffer: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
}

impl RgbaReadback {
    /// The buffer for a `width` × `height` texture.
    pub fn new(device: &wgpu::Device, label: &str, width: u32, height: u32) -> Self {
        let padded_row = padded_bytes_per_row(width);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self { buffer, width, height, padded_row }
    }

    /// The size it holds.
    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Records into `encoder` the copy of mip 0 of `texture` into the buffer.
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
            extent(self.width, self.height),
        );
    }

    /// Waits for the copy and returns the image as stored, rows unpadded.
    pub fn read(&self, gpu: &Gpu) -> Result<image::RgbaImage> {
        self.read_with(gpu, |texel, out| out.extend_from_slice(texel))
    }

    /// [`read`](Self::read) with alpha set opaque, and red and blue swapped when `bgra` (a
    /// swapchain's blue-first texels).
    pub fn read_opaque(&self, gpu: &Gpu, bgra: bool) -> Result<image::RgbaImage> {
        self.read_with(gpu, |p, out| {
            let [r, g, b] = if bgra { [p[2], p[1], p[0]] } else { [p[0], p[1], p[2]] };
            out.extend_from_slice(&[r, g, b, 255]);
        })
    }

    fn read_with(&self, gpu: &Gpu, texel: impl Fn(&[u8], &mut Vec<u8>)) -> Result<image::RgbaImage> {
        let data = map_read(gpu, &self.buffer)?;
        let row = self.width as usize * 4;
        let mut pixels = Vec::with_capacity(row * self.height as usize);
        for y in 0..self.height as usize {
            let start = y * self.padded_row as usize;
            data[start..start + row].chunks_exact(4).for_each(|p| texel(p, &mut pixels));
        }
        image::RgbaImage::from_raw(self.width, self.height, pixels)
            .ok_or_else(|| RenderError::Readback("short image buffer".into()))
    }
}

/// Colour texture plus its read-back buffer.
pub(crate) struct OffscreenTarget {
    pub(crate) texture: wgpu::Texture,
    pub(crate) view: wgpu::TextureView,
    pub(crate) readback: RgbaReadback,
}

impl OffscreenTarget {
    pub(crate) fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: extent(width, height),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let readback = RgbaReadback::new(device, "offscreen readback", width, height);
        Self { view: texture.create_view(&Default::default()), texture, readback }
    }
}

/// `bytes_per_row` of a texture→buffer copy of RGBA8 rows: rounded up to 256.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(align) * align
}

/// Records into `encoder` the copy of mip 0 of `texture` (Rgba16Float, `width` × `height`)
/// to a buffer, submits it and reads the pixels back.
pub(crate) fn read_rgba16f(
    gpu: &Gpu,
    texture: &wgpu::Texture,
    width: u32,
    height: u32,
    mut encoder: wgpu::CommandEncoder,
) -> Result<HdrImage> {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    let padded_row = (width * 8).div_ceil(align) * align;
    let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("rgba16f readback"),
        size: padded_row as u64 * height as u64,
        usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
        mapped_at_creation: false,
    });
    gpu.checked("rgba16f readback", || {
        encoder.copy_texture_to_buffer(
            texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &buffer,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(padded_row),
                    rows_per_image: Some(height),
                },
            },
            extent(width, height),
        );
        gpu.queue.submit([encoder.finish()]);
    })?;
    let bytes = map_read(gpu, &buffer)?;
    let mut pixels = Vec::with_capacity(width as usize * height as usize);
    for y in 0..height as usize {
        let row = &bytes[y * padded_row as usize..][..width as usize * 8];
        pixels.extend(row.chunks_exact(8).map(|p| {
            let c = |i: usize| half::f16::from_le_bytes([p[2 * i], p[2 * i + 1]]).to_f32();
            [c(0), c(1), c(2), c(3)]
        }));
    }
    Ok(HdrImage { width, height, pixels })
}

/// Waits for the GPU, maps `buffer` and copies it out.
pub fn map_read(gpu: &Gpu, buffer: &wgpu::Buffer) -> Result<Vec<u8>> {
    let slice = buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    gpu.wait_idle()?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let bytes = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?.to_vec();
    buffer.unmap();
    Ok(bytes)
}
