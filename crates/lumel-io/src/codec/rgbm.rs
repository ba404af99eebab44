//! RGBM lightmap pages: 8-bit RGBA where E = rgb · a · range, for viewers without float
//! textures (WebGL 1, some mobile GPUs).
//!
//! Per texel, with v = E / range (range = the page's largest value, so v ∈ [0, 1]):
//! a = ⌈max(v) · 255⌉ / 255 (at least 1/255) and rgb = v / a, the rgb bytes sRGB-encoded (they
//! are a colour in [0, 1], and the sRGB curve gives the dark end of each texel's range the finer
//! steps), a linear. Decoding is `srgb_to_linear(rgb) · a · range`: a GPU samples the texture
//! as sRGB (Rgba8UnormSrgb: rgb decoded, alpha not) and multiplies. lumel writes the PNG into
//! the .glb under the material extension `LUMEL_lightmap_rgbm` (docs/LUMEL_lightmap_rgbm.md).
//!
//! RGBD (rgb = v · d, a = d, decoded rgb / a) is measured beside RGBM by `lumel bench encodings`
//! and lost to it on lumel's pages (BENCHMARKS.md); [`encode_rgbd`] stays for that comparison.

use crate::codec::hdr::{linear_to_srgb, page_intensity, srgb_to_linear};
use image::{ExtendedColorType, ImageEncoder};
use lumel_scene::{EncodedPage, Lightmap, LightmapFilter};

/// The page as RGBM bytes and the range that scales them back to lux.
pub fn encode_rgbm(lm: &Lightmap) -> (Vec<u8>, f32) {
    encode_with(lm, |v| {
        let m = (v[0].max(v[1]).max(v[2]) * 255.0).ceil().clamp(1.0, 255.0);
        let a = m / 255.0;
        let s = |c: f32| byte(linear_to_srgb(c / a));
        [s(v[0]), s(v[1]), s(v[2]), m as u8]
    })
}

/// Texels of RGBM bytes: `srgb_to_linear(rgb / 255) · (a / 255) · range`.
pub fn decode_rgbm(rgba8: &[u8], range: f32) -> Vec<[f32; 3]> {
    decode_with(rgba8, |a| a as f32 / 255.0 * range)
}

/// Per texel, `texel(v)` of v = E / range ∈ [0, 1]³ (non-finite channels 0), with range the
/// page's largest value; and that range.
fn encode_with(lm: &Lightmap, texel: impl Fn([f32; 3]) -> [u8; 4]) -> (Vec<u8>, f32) {
    let range = page_intensity(lm);
    let rgba = lm
        .texels
        .iter()
        .flat_map(|t| texel(t.map(|c| if c.is_finite() { (c / range).clamp(0.0, 1.0) } else { 0.0 })))
        .collect();
    (rgba, range)
}

/// Per texel, `srgb_to_linear(rgb / 255) · scale(a)`.
fn decode_with(rgba8: &[u8], scale: impl Fn(u8) -> f32) -> Vec<[f32; 3]> {
    let lut: Vec<f32> = (0..=255u8).map(|b| srgb_to_linear(b as f32 / 255.0)).collect();
    rgba8
        .chunks_exact(4)
        .map(|p| {
            let s = scale(p[3]);
            [lut[p[0] as usize] * s, lut[p[1] as usize] * s, lut[p[2] as usize] * s]
        })
        .collect()
}

/// A value in [0, 1] as the nearest byte.
fn byte(v: f32) -> u8 {
    (v.clamp(0.0, 1.0) * 255.0).round() as u8
}

/// A page from RGBM bytes, keeping them as [`EncodedPage::Rgbm`] for the renderer.
pub fn rgbm_page(width: u32, height: u32, rgba8: Vec<u8>, range: f32, filter: LightmapFilter) -> Lightmap {
    let texels = decode_rgbm(&rgba8, range);
    Lightmap {
        width,
        height,
        texels,
        filter,
        ao: None,
        direction: None,
        encoded: Some(EncodedPage::Rgbm { rgba8, range }),
        shadowmask: None,
    }
}

/// The RGBM bytes as an RGBA8 PNG; `None` when they do not fill the page.
pub fn rgbm_png(width: u32, height: u32, rgba8: &[u8]) -> Option<Vec<u8>> {
    if rgba8.len() != width as usize * height as usize * 4 || width == 0 || height == 0 {
        return None;
    }
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(rgba8, width, height, ExtendedColorType::Rgba8)
        .ok()?;
    Some(png)
}

/// The page as RGBD bytes (d = ⌊255 / max(v)⌋ clamped to 1..=255, a = d / 255, rgb = sRGB(v · d))
/// and its range; decoded by [`decode_rgbd`].
pub fn encode_rgbd(lm: &Lightmap) -> (Vec<u8>, f32) {
    encode_with(lm, |v| {
        let max = v[0].max(v[1]).max(v[2]).max(1e-9);
        let d = (1.0 / max).floor().clamp(1.0, 255.0);
        let s = |c: f32| byte(linear_to_srgb(c * d));
        [s(v[0]), s(v[1]), s(v[2]), d.round() as u8]
    })
}

/// Texels of RGBD bytes: `srgb_to_linear(rgb / 255) / a · range` with a the byte itself.
pub fn decode_rgbd(rgba8: &[u8], range: f32) -> Vec<[f32; 3]> {
    decode_with(rgba8, |a| range / a.max(1) as f32)
}
