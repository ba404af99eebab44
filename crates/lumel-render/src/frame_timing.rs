//! Frame times for benchmarks: frames rendered into an offscreen sRGB target, each timed from
//! recording to GPU idle (so the GPU work is in the figure, not just the submit).

use crate::error::Result;
use crate::options::RenderOptions;
use crate::renderer::Renderer;
use crate::targets::OutputTarget;
use crate::texture::extent;
use lumel_scene::Camera;
use std::time::Instant;

/// Milliseconds of each of `frames` frames after `warmup` untimed ones; `each` runs before
/// every frame (e.g. to move an object).
pub fn frame_times(
    r: &mut Renderer,
    camera: &Camera,
    (width, height): (u32, u32),
    opts: &RenderOptions,
    warmup: usize,
    frames: usize,
    mut each: impl FnMut(&mut Renderer, usize) -> Result<()>,
) -> Result<Vec<f64>> {
    let format = wgpu::TextureFormat::Rgba8UnormSrgb;
    let texture = r.gpu().device.create_texture(&wgpu::TextureDescriptor {
        label: Some("frame timing"),
        size: extent(width, height),
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
        view_formats: &[],
    });
    let view = texture.create_view(&Default::default());
    let output = OutputTarget { view: &view, format };
    let mut ms = Vec::with_capacity(frames);
    for i in 0..warmup + frames {
        let t = Instant::now();
        each(r, i)?;
        r.render_to(camera, &output, width, height, opts)?;
        r.gpu().wait_idle()?;
        if i >= warmup {
            ms.push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    Ok(ms)
}
