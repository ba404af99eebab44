//! Read-back of the presented swapchain image (before the overlay is drawn on it), for the
//! viewer's scripted screenshots: what the window shows, not a second offscreen render.

use lumel_render::readback::RgbaReadback;
use lumel_render::{Gpu, Result};

pub(crate) struct SwapchainCapture {
    readback: RgbaReadback,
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
        Some(Self { readback: RgbaReadback::new(device, "swapchain readback", width, height), bgra })
    }

    pub fn record(&self, encoder: &mut wgpu::CommandEncoder, texture: &wgpu::Texture) {
        self.readback.record(encoder, texture);
    }

    /// Waits for the copy and returns the image, alpha set opaque.
    pub fn read(&self, gpu: &Gpu) -> Result<image::RgbaImage> {
        self.readback.read_opaque(gpu, self.bgra)
    }
}
