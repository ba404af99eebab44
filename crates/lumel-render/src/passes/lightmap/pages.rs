//! A lightmap page on the GPU in the form it came in: Rgba16Float (baked pages, EXR; AO in
//! alpha), BC6H blocks as they were stored (KTX2 pages, where the adapter has BC formats) or
//! RGBM bytes decoded in the shader; the last two keep AO in an R8 texture of its own.

use crate::error::{RenderError, Result};
use crate::passes::lightmap::material_shader::LightmapFetch;
use crate::texture::{check_size, extent, lightmap_texture, sampled_texture};
use crate::Gpu;
use lumel_io::codec::bc6h;
use lumel_scene::{EncodedPage, Lightmap};

/// A page's textures and how the shader reads them.
pub struct LightmapTexture {
    pub texture: wgpu::Texture,
    /// The AO channel, when the page has one and `texture` has no alpha for it.
    pub ao: Option<wgpu::Texture>,
    pub fetch: LightmapFetch,
    /// UV1 scale onto `texture`: a BC6H texture is padded to whole 4×4 blocks (its extra texels
    /// repeat the edge), so the page covers (width / padded width, height / padded height).
    pub uv_scale: [f32; 2],
}

/// Uploads a page: BC6H as stored when it has blocks and the device has BC formats, RGBM as
/// stored when it has RGBM bytes, else its texels as Rgba16Float.
pub fn upload_page(gpu: &Gpu, label: &str, lm: &Lightmap) -> Result<LightmapTexture> {
    let (w, h) = (lm.width, lm.height);
    if w == 0 || h == 0 || lm.texels.len() != (w * h) as usize {
        return Err(RenderError::InvalidScene(format!(
            "lightmap {label} is {w}×{h} but holds {} texels",
            lm.texels.len()
        )));
    }
    check_size(gpu, &format!("lightmap {label}"), w.next_multiple_of(4), h.next_multiple_of(4))?;
    let ao = lm.ao.as_deref().filter(|a| a.len() == lm.texels.len());
    let ao_texture = || ao.map(|a| ao_page(gpu, label, w, h, a));
    let texture = |size, format, data: &[u8]| sampled_texture(gpu, label, size, 1, format, data);
    match &lm.encoded {
        Some(EncodedPage::Bc6h(blocks)) if gpu.bc_textures && blocks.len() == bc6h::blocks_len(w, h) => {
            let (pw, ph) = (w.next_multiple_of(4), h.next_multiple_of(4));
            Ok(LightmapTexture {
                texture: texture(extent(pw, ph), wgpu::TextureFormat::Bc6hRgbUfloat, blocks),
                ao: ao_texture(),
                fetch: LightmapFetch::Bc6h { ao: ao.is_some() },
                uv_scale: [w as f32 / pw as f32, h as f32 / ph as f32],
            })
        }
        Some(EncodedPage::Rgbm { rgba8, .. }) if rgba8.len() == lm.texels.len() * 4 => Ok(LightmapTexture {
            // sRGB rgb decoded by the sampler, alpha linear: E = rgb · a (· range in the uniform).
            texture: texture(extent(w, h), wgpu::TextureFormat::Rgba8UnormSrgb, rgba8),
            ao: ao_texture(),
            fetch: LightmapFetch::Rgbm { ao: ao.is_some() },
            uv_scale: [1.0, 1.0],
        }),
        _ => Ok(LightmapTexture {
            texture: lightmap_texture(gpu, label, w, h, &lm.texels, ao),
            ao: None,
            fetch: LightmapFetch::Float,
            uv_scale: [1.0, 1.0],
        }),
    }
}

/// The factor the shader applies on top of the material's multiplier: an RGBM page's range.
pub fn page_scale(lm: &Lightmap, fetch: LightmapFetch) -> f32 {
    match (&lm.encoded, fetch) {
        (Some(EncodedPage::Rgbm { range, .. }), LightmapFetch::Rgbm { .. }) => *range,
        _ => 1.0,
    }
}

fn ao_page(gpu: &Gpu, label: &str, w: u32, h: u32, ao: &[f32]) -> wgpu::Texture {
    let data: Vec<u8> = ao.iter().map(|a| (a.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
    let label = format!("{label} AO");
    sampled_texture(gpu, &label, extent(w, h), 1, wgpu::TextureFormat::R8Unorm, &data)
}
