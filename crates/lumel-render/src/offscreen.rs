//! Offscreen rendering to an `image::RgbaImage`, and read-back of the linear HDR target
//! (scene radiance before exposure and tone map) as an [`HdrImage`].

use crate::error::{RenderError, Result};
use crate::hdr_image::HdrImage;
use crate::options::RenderOptions;
use crate::readback::{read_rgba16f, OffscreenTarget, OFFSCREEN_FORMAT};
use crate::renderer::Renderer;
use crate::stats::FrameStats;
use crate::targets::{OutputTarget, HDR_FORMAT};
use lumel_scene::{Camera, Scene};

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
            Some(t) if t.readback.size() == (width, height) => t,
            _ => OffscreenTarget::new(&self.gpu().device, width, height),
        };
        let output = OutputTarget { view: &target.view, format: OFFSCREEN_FORMAT };
        let result = self.render_with(camera, &output, width, height, opts, |encoder| {
            target.readback.record(encoder, &target.texture)
        });
        let image = result.and_then(|stats| Ok((target.readback.read(self.gpu())?, stats)));
        self.offscreen = Some(target);
        image
    }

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
