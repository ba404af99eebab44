//! The frame's render targets: the HDR colour and depth textures the passes share, and the
//! output (swapchain or offscreen) the tone map writes.

use crate::texture::extent;

/// Scene-referred HDR colour: radiance in cd/m², alpha = coverage.
pub const HDR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba16Float;
/// Scene depth: 0 near, 1 far (cleared to 1, compared with `Less`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

/// The textures behind the frame's `Hdr` and `Depth` slots, sized to the frame.
pub struct FrameTargets {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// [`HDR_FORMAT`] colour (also sampled and copied out).
    pub hdr: wgpu::Texture,
    /// The view passes attach or bind.
    pub hdr_view: wgpu::TextureView,
    /// [`DEPTH_FORMAT`] depth (also sampled, by the billboard pass).
    pub depth: wgpu::Texture,
    /// The view passes attach.
    pub depth_view: wgpu::TextureView,
}

impl FrameTargets {
    /// Both targets at `width` × `height`.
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
    /// The view the tone map draws into.
    pub view: &'a wgpu::TextureView,
    /// Its format; a non-sRGB format gets the sRGB encoding in the shader.
    pub format: wgpu::TextureFormat,
}
