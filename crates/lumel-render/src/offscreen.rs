//! Offscreen rendering to an `image::RgbaImage`, and read-back of the linear HDR target
//! (scene radiance before exposure and tone map) as an [`HdrImage`].

use crate::error::{RenderError, Result};
use crate::frame::{OutputTarget, HDR_FORMAT};
use crate::stats::FrameStats;
use crate::{Gpu, RenderOptions, Renderer};
use lumel_scene::{Camera, Scene};

/// Offscreen output format: the hardware does the sRGB encoding on store.
pub const OFFSCREEN_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8UnormSrgb;

/// Renders one view of `scene` at `opts.time` (see [`Renderer::settle`]) with a fresh headless
/// device. To render several views, create a [`Renderer`] once and call
/// [`Renderer::render_image`].
pub fn render_offscreen(
    scene: &Scene,
    camera: &Camera,
    width: u32,
    height: u32,
    opts: &RenderOptions,
) -> Result<(image::RgbaImage, FrameStats)> {
    let mut r = Renderer::new(scene)?;
    r.settle(opts)?;
    r.render_image(camera, width, height, opts)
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

/// Scene-referred linear radiance (cd/m², linear Rec.709 RGB) and coverage (alpha: 0 where
/// nothing was drawn), rows top to bottom: what the HDR target holds before exposure.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrImage {
    pub width: u32,
    pub height: u32,
    pub pixels: Vec<[f32; 4]>,
}

impl HdrImage {
    /// An opaque image from RGB radiance (e.g. a reference render read from EXR).
    pub fn from_rgb(width: u32, height: u32, rgb: &[[f32; 3]]) -> Self {
        assert_eq!(rgb.len(), width as usize * height as usize, "HdrImage::from_rgb: wrong pixel count");
        Self { width, height, pixels: rgb.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect() }
    }

    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// RGB radiance of every pixel, rows top to bottom.
    pub fn rgb(&self) -> Vec<[f32; 3]> {
        self.pixels.iter().map(|p| [p[0], p[1], p[2]]).collect()
    }

    /// The mean of each `factor`×`factor` block (radiance and coverage): a box filter over each
    /// output pixel, as a path tracer's box reconstruction filter gives. The size must divide.
    pub fn downsample(&self, factor: u32) -> Self {
        assert!(
            factor > 0 && self.width.is_multiple_of(factor) && self.height.is_multiple_of(factor),
            "downsample: size"
        );
        if factor == 1 {
            return self.clone();
        }
        let (w, h) = (self.width / factor, self.height / factor);
        let n = (factor * factor) as f64;
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut s = [0.0f64; 4];
                for dy in 0..factor {
                    for dx in 0..factor {
                        let p = self.get(x * factor + dx, y * factor + dy);
                        (0..4).for_each(|c| s[c] += p[c] as f64);
                    }
                }
                pixels.push(s.map(|v| (v / n) as f32));
            }
        }
        Self { width: w, height: h, pixels }
    }

    /// Exposure, Khronos PBR Neutral and sRGB encoding on the CPU ([`crate::color`], which the
    /// tone map shader mirrors), opaque; pixels with no coverage are radiance 0 (black).
    pub fn tonemap(&self, exposure: f32) -> image::RgbaImage {
        image::RgbaImage::from_fn(self.width, self.height, |x, y| {
            let p = self.get(x, y);
            let [r, g, b] = crate::color::expected_srgb8([p[0], p[1], p[2]], exposure);
            image::Rgba([r, g, b, 255])
        })
    }
}

impl Renderer {
    /// Renders `camera`'s view like [`render_image`](Self::render_image) and also reads back
    /// the HDR target: the linear radiance the tone map pass read (half floats on the GPU).
    pub fn render_hdr(
        &mut self,
        camera: &Camera,
        width: u32,
        height: u32,
        opts: &RenderOptions,
    ) -> Result<(HdrImage, image::RgbaImage, FrameStats)> {
        let (image, stats) = self.render_image(camera, width, height, opts)?;
        let targets =
            self.targets.as_ref().ok_or_else(|| RenderError::Readback("no frame targets".into()))?;
        debug_assert_eq!(targets.hdr.format(), HDR_FORMAT);
        let gpu = self.gpu();
        let encoder = gpu
            .device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hdr readback") });
        let hdr = read_rgba16f(gpu, &targets.hdr, width, height, encoder)?;
        Ok((hdr, image, stats))
    }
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
            crate::texture::extent(width, height),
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

fn read_back(renderer: &Renderer, t: &OffscreenTarget) -> Result<image::RgbaImage> {
    let data = map_read(renderer.gpu(), &t.buffer)?;
    let row = t.width as usize * 4;
    let mut pixels = Vec::with_capacity(row * t.height as usize);
    for y in 0..t.height as usize {
        let start = y * t.padded_row as usize;
        pixels.extend_from_slice(&data[start..start + row]);
    }
    image::RgbaImage::from_raw(t.width, t.height, pixels)
        .ok_or_else(|| RenderError::Readback("short image buffer".into()))
}
