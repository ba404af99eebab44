//! Offscreen rendering to an `image::RgbaImage`.

use crate::error::{RenderError, Result};
use crate::frame::OutputTarget;
use crate::stats::FrameStats;
use crate::{RenderOptions, Renderer};
use lumel_scene::{Camera, Scene};

/// Offscreen output format: the hardware does the sRGB encoding on store.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Renders one view of `scene` with a fresh headless device. To render several views,
/// create a [`Renderer`] once and call [`Renderer::render_image`].
pub fn render_offscreen(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    opts: &RenderOptions,
) -> Result<(image::RgbaImage, FrameStats)> {
    Renderer::new(scene)?.render_image(camera, width, height, opts)
}

/// Colour texture plus a readback buffer whose rows are padded to 256 bytes.
pub(crate) struct OffscreenTarget {
    width: u32,
    height: u32,
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    buffer: wgpu::Buffer,
    padded_row: u32,
}

impl OffscreenTarget {
    fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("offscreen"),
            size: crate::texture::extent(width, height),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: OFFSCREEN_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let padded_row = padded_bytes_per_row(width);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("offscreen readback"),
            size: padded_row as u64 * height as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        Self { width, height, view: texture.create_view(&Default::default()), texture, buffer, padded_row }
    }
}

/// `bytes_per_row` of a texture→buffer copy of RGBA8 rows: rounded up to 256.
pub fn padded_bytes_per_row(width: u32) -> u32 {
    let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
    (width * 4).div_ceil(align) * align
}

impl Renderer {
    /// Renders `camera`'s view at `width`×`height` and reads it back.
    pub fn render_image(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        opts: &RenderOptions,
    ) -> Result<(image::RgbaImage, FrameStats)> {
        let max = self.gpu().device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize { width, height, max });
        }
        let target = match self.offscreen.take() {
            Some(t) if (t.width, t.height) == (width, height) => t,
            _ => OffscreenTarget::new(&self.gpu().device, width, height),
        };
        let output = OutputTarget { view: &target.view, format: OFFSCREEN_FORMAT };
        let result = self.render_with(camera, &output, width, height, opts, |encoder| {
            encoder.copy_texture_to_buffer(
                wgpu::TexelCopyTextureInfo {
                    texture: &target.texture,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyBufferInfo {
                    buffer: &target.buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(target.padded_row),
                        rows_per_image: Some(height),
                    },
                },
                target.texture.size(),
            );
        });
        let image = result.and_then(|stats| Ok((read_back(self, &target)?, stats)));
        self.offscreen = Some(target);
        image
    }
}

fn read_back(renderer: &Renderer, t: &OffscreenTarget) -> Result<image::RgbaImage> {
    let slice = t.buffer.slice(..);
    let (tx, rx) = std::sync::mpsc::channel();
    slice.map_async(wgpu::MapMode::Read, move |r| {
        let _ = tx.send(r);
    });
    renderer.gpu().wait_idle()?;
    rx.recv()
        .map_err(|e| RenderError::Readback(e.to_string()))?
        .map_err(|e| RenderError::Readback(e.to_string()))?;
    let row = t.width as usize * 4;
    let mut pixels = Vec::with_capacity(row * t.height as usize);
    {
        let data = slice.get_mapped_range().map_err(|e| RenderError::Readback(e.to_string()))?;
        for y in 0..t.height as usize {
            let start = y * t.padded_row as usize;
            pixels.extend_from_slice(&data[start..start + row]);
        }
    }
    t.buffer.unmap();
    image::RgbaImage::from_raw(t.width, t.height, pixels)
        .ok_or_else(|| RenderError::Readback("short image buffer".into()))
}
