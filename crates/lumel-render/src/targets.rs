//! The frame's render targets: the HDR colour and depth textures the passes share, and the
//! output (swapchain or offscreen) the tone map writes.

use crate::texture::extent;

/// Scene-referred HDR colour: radiance in cd/m², alpha = coverage.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The textures behind the frame's `Hdr` and `Depth` slots, sized to the frame.
pub struct FrameTargets {
    pub width: u32,
    pub height: u32,
    pub hdr: wgpu::Texture,
    pub hdr_view: wgpu::TextureView,
    pub depth: wgpu::Texture,
    pub depth_view: wgpu::TextureView,
}

impl FrameTargets {
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Self {
        let make = |label, format| {
            device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: extent(width, height),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT
                    | wgpu::TextureUsages::TEXTURE_BINDING
                    | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            })
        };
        let hdr = make("hdr", HDR_FORMAT);
        let depth = make("depth", DEPTH_FORMAT);
        Self {
            width,
            height,
            hdr_view: hdr.create_view(&Default::default()),
            depth_view: depth.create_view(&Default::default()),
            hdr,
            depth,
        }
    }
}

/// Where the frame's `Output` slot lives this frame.
pub struct OutputTarget<'a> {
    pub view: &'a wgpu::TextureView,
    pub format: wgpu::TextureFormat,
}
