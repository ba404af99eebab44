//! Lightmap pages on the GPU in the form they came in: Rgba16Float (baked pages, EXR; AO in
//! alpha), BC6H blocks as they were stored (KTX2 pages, where the adapter has BC formats) or
//! RGBM bytes decoded in the shader; the last two keep AO in an R8 texture of its own. A
//! directional page's dominant directions ride beside it as Rgba8Snorm.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::passes::lightmap::interface::LightmapFetch;
use crate::texture::{check_size, extent, lightmap_texture, sampled_texture};
use lumel_io::codec::bc6h;
use lumel_scene::{EncodedPage, Lightmap, Scene};
use std::f32::consts::PI;

/// A lightmap page's views and how its material reads them.
pub(crate) struct PageViews {
    pub(crate) view: wgpu::TextureView,
    pub(crate) ao: Option<wgpu::TextureView>,
    /// The dominant-direction page of a directional lightmap.
    pub(crate) direction: Option<wgpu::TextureView>,
    /// Mixed lighting's shadowmask (Rgba8Unorm).
    pub(crate) shadowmask: Option<wgpu::TextureView>,
    pub(crate) fetch: LightmapFetch,
    pub(crate) uv_scale: [f32; 2],
    /// Factor on the material's multiplier (an RGBM page's range).
    pub(crate) scale: f32,
}

/// Uploads every page of `scene`, then the directional data of those that have it.
pub(crate) fn upload_pages(gpu: &Gpu, scene: &Scene) -> Result<Vec<PageViews>> {
    let view = |t: &wgpu::Texture| t.create_view(&Default::default());
    let mut pages: Vec<PageViews> = scene
        .lightmaps
        .iter()
        .enumerate()
        .map(|(i, lm)| {
            let t = upload_page(gpu, &format!("lightmap page {i}"), lm)?;
            Ok(PageViews {
                view: view(&t.texture),
                ao: t.ao.as_ref().map(view),
                direction: None,
                shadowmask: None,
                fetch: t.fetch,
                uv_scale: t.uv_scale,
                scale: page_scale(lm, t.fetch),
            })
        })
        .collect::<Result<_>>()?;
    for (i, (page, lm)) in pages.iter_mut().zip(&scene.lightmaps).enumerate() {
        page.direction =
            upload_direction(gpu, &format!("lightmap page {i} direction"), lm)?.map(|t| view(&t));
        page.shadowmask =
            upload_shadowmask(gpu, &format!("lightmap page {i} shadowmask"), lm)?.map(|t| view(&t));
    }
    Ok(pages)
}

/// The page of materials without a lightmap: 1×1, E = π, so that ρ·E/π = ρ (they show their
/// base colour).
pub(crate) fn unlit_page(gpu: &Gpu) -> wgpu::TextureView {
    lightmap_texture(gpu, "unlit lightmap", 1, 1, &[[PI; 3]], None).create_view(&Default::default())
}

/// A page's textures and how the shader reads them.
pub(crate) struct LightmapTexture {
    /// The page in its upload format.
    pub(crate) texture: wgpu::Texture,
    /// The AO channel, when the page has one and `texture` has no alpha for it.
    pub(crate) ao: Option<wgpu::Texture>,
    /// How the shader reads `texture`.
    pub(crate) fetch: LightmapFetch,
    /// UV1 scale onto `texture`: a BC6H texture is padded to whole 4×4 blocks (its extra texels
    /// repeat the edge), so the page covers (width / padded width, height / padded height).
    pub(crate) uv_scale: [f32; 2],
}

/// Uploads a page: BC6H as stored when it has blocks and the device has BC formats, RGBM as
/// stored when it has RGBM bytes, else its texels as Rgba16Float.
pub(crate) fn upload_page(gpu: &Gpu, label: &str, lm: &Lightmap) -> Result<LightmapTexture> {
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
pub(crate) fn page_scale(lm: &Lightmap, fetch: LightmapFetch) -> f32 {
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

/// Uploads a page's directional data (xyz dominant direction, w directionality) as
/// Rgba8Snorm, 4 bytes a texel (half the Rgba16Float irradiance); `None` when it has none.
pub(crate) fn upload_direction(gpu: &Gpu, label: &str, lm: &Lightmap) -> Result<Option<wgpu::Texture>> {
    let Some(dir) = &lm.direction else { return Ok(None) };
    if dir.len() != lm.texels.len() {
        return Err(RenderError::InvalidScene(format!(
            "lightmap {label} holds {} direction texels for {} texels",
            dir.len(),
            lm.texels.len()
        )));
    }
    let snorm = |v: f32| (if v.is_finite() { v.clamp(-1.0, 1.0) } else { 0.0 } * 127.0).round() as i8 as u8;
    let data: Vec<u8> = dir.iter().flat_map(|d| d.map(snorm)).collect();
    let size = extent(lm.width, lm.height);
    Ok(Some(sampled_texture(gpu, label, size, 1, wgpu::TextureFormat::Rgba8Snorm, &data)))
}

/// Uploads a page's shadowmask as Rgba8Unorm; `None` when it has none.
fn upload_shadowmask(gpu: &Gpu, label: &str, lm: &Lightmap) -> Result<Option<wgpu::Texture>> {
    let Some(mask) = &lm.shadowmask else { return Ok(None) };
    if mask.len() != lm.texels.len() {
        return Err(RenderError::InvalidScene(format!(
            "lightmap {label} holds {} shadowmask texels for {} texels",
            mask.len(),
            lm.texels.len()
        )));
    }
    let unorm = |v: f32| (if v.is_finite() { v.clamp(0.0, 1.0) } else { 1.0 } * 255.0).round() as u8;
    let data: Vec<u8> = mask.iter().flat_map(|m| m.map(unorm)).collect();
    let size = extent(lm.width, lm.height);
    Ok(Some(sampled_texture(gpu, label, size, 1, wgpu::TextureFormat::Rgba8Unorm, &data)))
}
