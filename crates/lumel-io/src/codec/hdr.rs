//! HDR lightmap files: exact OpenEXR pages, and the 8-bit PNG + intensity encoding that
//! glTF viewers read through MOZ_lightmap.
//!
//! PNG encoding of a page: `intensity` = largest channel value on the page (1 if the page is
//! black); each byte = sRGB-encode(E / intensity). Decoding is
//! `srgb_to_linear(byte / 255) · intensity`, so the brightest texel survives exactly and the
//! sRGB curve spends the 8 bits where the eye sees them.

use super::CodecError;
use crate::{fs::atomic, Error, Result};
use image::{ExtendedColorType, ImageEncoder};
use lumel_scene::{Lightmap, LightmapFilter};
use std::path::Path;

/// Largest page `read_exr` accepts (16k × 16k).
const MAX_TEXELS: usize = 1 << 28;

/// EXR files at least this large are decompressed on several threads; smaller ones hold
/// too few blocks to repay the thread pool's hand-offs.
const PARALLEL_FROM: usize = 1 << 20;

pub use lumel_scene::color::{linear_to_srgb, srgb_to_linear};

/// Fails unless the page holds exactly `width * height` texels.
fn check_page(path: &Path, lm: &Lightmap) -> Result<()> {
    let expected = lm.width as usize * lm.height as usize;
    if lm.width == 0 || lm.height == 0 || lm.texels.len() != expected {
        return Err(Error::invalid(
            path,
            format!("lightmap is {}x{} but holds {} texels", lm.width, lm.height, lm.texels.len()),
        ));
    }
    Ok(())
}

/// Writes the page as an RGB 32-bit float OpenEXR file (ZIP, lossless), atomically.
pub fn write_exr(path: &Path, lm: &Lightmap) -> Result<()> {
    write_exr_as(path, lm, false)
}

/// Writes the page as an RGB OpenEXR file (ZIP), 16-bit half floats when `half` (what the
/// renderer's Rgba16Float page holds: negatives and NaN 0, clamped at 65504), else 32-bit.
pub fn write_exr_as(path: &Path, lm: &Lightmap, half: bool) -> Result<()> {
    let bytes = encode_exr(lm, half).map_err(|e| Error::invalid(path, e.0))?;
    atomic::write(path, &bytes).map_err(|e| Error::io(path, e))
}

/// [`write_exr_as`]'s bytes.
pub fn encode_exr(lm: &Lightmap, half: bool) -> std::result::Result<Vec<u8>, CodecError> {
    use exr::prelude::{Encoding, Image, SpecificChannels, Vec2, WritableImage};
    if lm.width == 0 || lm.height == 0 || lm.texels.len() != lm.width as usize * lm.height as usize {
        return Err(CodecError(format!(
            "lightmap is {}x{} but holds {} texels",
            lm.width,
            lm.height,
            lm.texels.len()
        )));
    }
    let w = lm.width as usize;
    let size = (w, lm.height as usize);
    let mut bytes = std::io::Cursor::new(Vec::new());
    let written = if half {
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let t = crate::codec::psnr::to_f16(lm.texels[y * w + x]).map(half::f16::from_f32);
            (t[0], t[1], t[2])
        });
        Image::from_encoded_channels(size, Encoding::SMALL_LOSSLESS, channels).write().to_buffered(&mut bytes)
    } else {
        let channels = SpecificChannels::rgb(|Vec2(x, y): Vec2<usize>| {
            let t = lm.texels[y * w + x];
            (t[0], t[1], t[2])
        });
        Image::from_encoded_channels(size, Encoding::SMALL_LOSSLESS, channels).write().to_buffered(&mut bytes)
    };
    written.map_err(|e| CodecError(format!("cannot encode EXR: {e}")))?;
    Ok(bytes.into_inner())
}

/// Reads the R, G and B channels of the first layer of an OpenEXR file.
/// The filter is [`LightmapFilter::Nearest`]; callers override it from their metadata.
pub fn read_exr(path: &Path) -> Result<Lightmap> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_exr(&bytes).map_err(|e| Error::invalid(path, e.0))
}

/// What decoding an EXR file costs, declared by its headers alone ([`exr_cost`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ExrCost {
    /// Texels of its largest layer.
    pub texels: u64,
    /// Bytes of the largest block the decoder holds at once: every channel of a tile or of a
    /// run of scan lines as wide as the layer (256 lines for DWAB and HTJ2K).
    pub block_bytes: u64,
}

impl ExrCost {
    /// The bytes to charge when each texel decodes to `per_texel` bytes.
    pub fn bytes(&self, per_texel: u64) -> u64 {
        self.texels.saturating_mul(per_texel).saturating_add(self.block_bytes)
    }
}

/// The decoding cost an EXR file declares, from its headers alone, over every layer (the
/// decoder reads the first layer with RGB channels, not necessarily the first).
pub fn exr_cost(bytes: &[u8]) -> std::result::Result<ExrCost, CodecError> {
    crate::fs::sandbox::guarded("EXR decoder", || exr_header_cost(bytes)).map_err(CodecError)
}

fn exr_header_cost(bytes: &[u8]) -> std::result::Result<ExrCost, String> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false)
        .map_err(|e| format!("cannot decode EXR: {e}"))?;
    if meta.headers.is_empty() {
        return Err("cannot decode EXR: it has no layer".into());
    }
    let mut cost = ExrCost { texels: 0, block_bytes: 0 };
    for h in &meta.headers {
        let texels = h.layer_size.width() as u64 * h.layer_size.height() as u64;
        let block = h.max_block_pixel_size();
        let block_bytes =
            (block.width() as u64 * block.height() as u64).saturating_mul(h.channels.bytes_per_pixel as u64);
        cost.texels = cost.texels.max(texels);
        cost.block_bytes = cost.block_bytes.max(block_bytes);
    }
    Ok(cost)
}

/// Decodes EXR bytes; the error names no file.
pub fn decode_exr(bytes: &[u8]) -> std::result::Result<Lightmap, CodecError> {
    crate::fs::sandbox::guarded("EXR decoder", || decode_rgb_exr(bytes)).map_err(CodecError)
}

fn decode_rgb_exr(bytes: &[u8]) -> std::result::Result<Lightmap, String> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    let reader = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |size, _| {
                // A page too large to hold stays empty and is rejected below.
                let n = size.width().checked_mul(size.height()).filter(|&n| n <= MAX_TEXELS);
                Lightmap {
                    width: size.width().try_into().unwrap_or(u32::MAX),
                    height: size.height().try_into().unwrap_or(u32::MAX),
                    texels: vec![[0.0; 3]; n.unwrap_or(0)],
                    filter: LightmapFilter::Nearest,
                    ao: None,
                    direction: None,
                    encoded: None,
                    shadowmask: None,
                }
            },
            |lm: &mut Lightmap, pos, (r, g, b): (f32, f32, f32)| {
                let i = pos.y() * lm.width as usize + pos.x();
                if let Some(t) = lm.texels.get_mut(i) {
                    *t = [r, g, b];
                }
            },
        )
        .first_valid_layer()
        .all_attributes();
    let reader = if bytes.len() < PARALLEL_FROM { reader.non_parallel() } else { reader };
    let image =
        reader.from_buffered(std::io::Cursor::new(bytes)).map_err(|e| format!("cannot decode EXR: {e}"))?;
    let lm = image.layer_data.channel_data.pixels;
    if lm.texels.len() != lm.width as usize * lm.height as usize || lm.texels.is_empty() {
        return Err(format!("EXR page {}x{} is empty or too large", lm.width, lm.height));
    }
    if let Some(t) = lm.texels.iter().find(|t| !t.iter().all(|c| c.is_finite())) {
        return Err(format!("EXR holds a non-finite texel {t:?}"));
    }
    Ok(lm)
}

/// The `intensity` [`encode_lightmap_png`] divides by: the largest channel value on the page,
/// 1 when the page is black.
pub fn page_intensity(lm: &Lightmap) -> f32 {
    let max = lm.texels.iter().flatten().copied().filter(|c| c.is_finite()).fold(0.0f32, f32::max);
    if max > 0.0 {
        max
    } else {
        1.0
    }
}

/// Encodes the page as an sRGB RGB8 PNG plus the intensity that scales it back to lux.
/// A malformed page (texel count not `width * height`) encodes as an empty PNG buffer.
pub fn encode_lightmap_png(lm: &Lightmap) -> (Vec<u8>, f32) {
    let intensity = page_intensity(lm);
    let png = srgb8(lm, |c| c / intensity).map_or(Vec::new(), |img| rgb8_png(&img));
    (png, intensity)
}

/// Inverse of [`encode_lightmap_png`] on decoded RGBA8 (or RGB8) pixels.
pub fn decode_lightmap_rgba8(
    width: u32,
    height: u32,
    rgba8: &[u8],
    intensity: f32,
    filter: LightmapFilter,
) -> Lightmap {
    // White decodes to exactly `intensity`, so the page maximum survives the trip.
    let lut: Vec<f32> = (0..=255u8)
        .map(|b| match b {
            255 => intensity,
            _ => srgb_to_linear(b as f32 / 255.0) * intensity,
        })
        .collect();
    let mut lm = Lightmap::new(width, height, filter);
    for (t, px) in lm.texels.iter_mut().zip(rgba8.chunks_exact(4)) {
        *t = [lut[px[0] as usize], lut[px[1] as usize], lut[px[2] as usize]];
    }
    lm
}

/// Preview PNG of a page. Exposure maps the 99th percentile of the per-texel max channel to
/// white and clamps above it: a few hot texels (light sources seen in the map) would
/// otherwise darken the whole preview; no tone curve, so mid-tones stay proportional.
pub fn tonemap_png(lm: &Lightmap) -> Vec<u8> {
    tonemap_rgb8(lm).map_or(Vec::new(), |img| rgb8_png(&img))
}

/// The pixels of [`tonemap_png`]; `None` for a page without texels.
pub fn tonemap_rgb8(lm: &Lightmap) -> Option<image::RgbImage> {
    let mut peaks: Vec<f32> =
        lm.texels.iter().map(|t| t[0].max(t[1]).max(t[2])).filter(|c| c.is_finite()).collect();
    let white = if peaks.is_empty() {
        1.0
    } else {
        let k = ((peaks.len() as f64 * 0.99).ceil() as usize).clamp(1, peaks.len()) - 1;
        let (_, p99, _) = peaks.select_nth_unstable_by(k, f32::total_cmp);
        if *p99 > 0.0 {
            *p99
        } else {
            1.0
        }
    };
    srgb8(lm, |c| c / white)
}

/// `scale(c)` per channel through the sRGB curve; `None` for a page without texels.
fn srgb8(lm: &Lightmap, scale: impl Fn(f32) -> f32) -> Option<image::RgbImage> {
    let expected = lm.width as usize * lm.height as usize;
    if lm.width == 0 || lm.height == 0 || lm.texels.len() != expected {
        return None;
    }
    let rgb: Vec<u8> = lm
        .texels
        .iter()
        .flatten()
        .map(|&c| {
            let v = if c.is_finite() { scale(c) } else { 0.0 };
            (linear_to_srgb(v) * 255.0).round() as u8
        })
        .collect();
    image::RgbImage::from_raw(lm.width, lm.height, rgb)
}

/// An RGB8 image as PNG bytes (empty if the encoder fails).
fn rgb8_png(img: &image::RgbImage) -> Vec<u8> {
    let mut png = Vec::new();
    let encoder = image::codecs::png::PngEncoder::new(&mut png);
    match encoder.write_image(img.as_raw(), img.width(), img.height(), ExtendedColorType::Rgb8) {
        Ok(()) => png,
        Err(_) => Vec::new(),
    }
}

/// Writes a page's directional lightmap ([`Lightmap::direction`]) as an RGBA 32-bit float
/// OpenEXR file: RGB the unit dominant direction (world space), A the directionality k.
pub fn write_direction_exr(path: &Path, lm: &Lightmap) -> Result<()> {
    let bytes = encode_direction_exr(path, lm)?;
    atomic::write(path, &bytes).map_err(|e| Error::io(path, e))
}

/// The bytes [`write_direction_exr`] writes; `path` is for messages.
pub fn encode_direction_exr(path: &Path, lm: &Lightmap) -> Result<Vec<u8>> {
    use exr::prelude::{Encoding, Image, SpecificChannels, Vec2, WritableImage};
    let dir = checked_direction(path, lm)?;
    let w = lm.width as usize;
    let channels = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
        let d = dir[y * w + x];
        (d[0], d[1], d[2], d[3])
    });
    let image = Image::from_encoded_channels((w, lm.height as usize), Encoding::SMALL_LOSSLESS, channels);
    let mut bytes = std::io::Cursor::new(Vec::new());
    image
        .write()
        .to_buffered(&mut bytes)
        .map_err(|e| Error::invalid(path, format!("cannot encode direction EXR: {e}")))?;
    Ok(bytes.into_inner())
}

/// The page's direction texels, if it has them and they fit the page.
fn checked_direction<'a>(path: &Path, lm: &'a Lightmap) -> Result<&'a [[f32; 4]]> {
    check_page(path, lm)?;
    match &lm.direction {
        Some(d) if d.len() == lm.texels.len() => Ok(d),
        Some(d) => Err(Error::invalid(
            path,
            format!("lightmap is {}x{} but its direction page holds {} texels", lm.width, lm.height, d.len()),
        )),
        None => Err(Error::invalid(path, "lightmap has no direction page")),
    }
}

/// Decodes a direction EXR (RGBA; A = 1 when absent): (width, height, texels). The error
/// names no file.
pub fn decode_direction_exr(bytes: &[u8]) -> std::result::Result<(u32, u32, Vec<[f32; 4]>), CodecError> {
    crate::fs::sandbox::guarded("EXR decoder", || decode_rgba_exr(bytes)).map_err(CodecError)
}

fn decode_rgba_exr(bytes: &[u8]) -> std::result::Result<(u32, u32, Vec<[f32; 4]>), String> {
    use exr::prelude::{read, ReadChannels, ReadLayers};
    type Page = (usize, usize, Vec<[f32; 4]>);
    let reader = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgba_channels(
            |size, _| {
                let n = size.width().checked_mul(size.height()).filter(|&n| n <= MAX_TEXELS);
                (size.width(), size.height(), vec![[0.0; 4]; n.unwrap_or(0)])
            },
            |page: &mut Page, pos, (r, g, b, a): (f32, f32, f32, f32)| {
                if let Some(t) = page.2.get_mut(pos.y() * page.0 + pos.x()) {
                    *t = [r, g, b, a];
                }
            },
        )
        .first_valid_layer()
        .all_attributes();
    let reader = if bytes.len() < PARALLEL_FROM { reader.non_parallel() } else { reader };
    let image =
        reader.from_buffered(std::io::Cursor::new(bytes)).map_err(|e| format!("cannot decode EXR: {e}"))?;
    let (w, h, texels) = image.layer_data.channel_data.pixels;
    if texels.is_empty() || texels.len() != w * h {
        return Err(format!("EXR page {w}x{h} is empty or too large"));
    }
    if let Some(t) = texels.iter().find(|t| !t.iter().all(|c| c.is_finite())) {
        return Err(format!("EXR holds a non-finite texel {t:?}"));
    }
    Ok((w as u32, h as u32, texels))
}

/// The direction page as linear RGBA8 (what viewers sample): RGB = direction · ½ + ½,
/// A = k; `None` when the page has none.
pub fn direction_rgba8(lm: &Lightmap) -> Option<Vec<u8>> {
    let byte = |v: f32| (v.clamp(0.0, 1.0) * 255.0).round() as u8;
    let dir = lm.direction.as_ref()?;
    Some(
        dir.iter()
            .flat_map(|d| {
                [byte(d[0] * 0.5 + 0.5), byte(d[1] * 0.5 + 0.5), byte(d[2] * 0.5 + 0.5), byte(d[3])]
            })
            .collect(),
    )
}

/// Inverse of [`direction_rgba8`]: directions renormalised (a zero one is +Z), k = A / 255.
pub fn decode_direction_rgba8(rgba8: &[u8]) -> Vec<[f32; 4]> {
    rgba8
        .chunks_exact(4)
        .map(|p| {
            let d = glam::Vec3::from([p[0], p[1], p[2]].map(|b| b as f32 / 255.0 * 2.0 - 1.0));
            d.try_normalize().unwrap_or(glam::Vec3::Z).extend(p[3] as f32 / 255.0).to_array()
        })
        .collect()
}
