//! KTX2 lightmap pages: BC6H unsigned-float blocks, optionally Zstandard-supercompressed.
//!
//! BC6H keeps 4×4 texels in 16 bytes (1 byte a texel, an eighth of the renderer's Rgba16Float)
//! with a half-float range, so a page goes to the GPU as it is stored. Encoding is ctt over
//! Intel's ISPC BC6H kernel (slow preset); ctt also writes the KTX2 container (header, level
//! index, data format descriptor, supercompression scheme 2 = Zstandard). Reading uses the
//! `ktx2` crate for the container, `zstd` for the level and `bcdec_rs` for the blocks.
//!
//! One level, no mip chain: lightmaps are sampled at level 0 with a clamped LOD (the G.L grid
//! must not blur across cells), so lower levels would be dead weight. RGB only: BC6H has no
//! alpha, the AO channel stays in the glTF occlusion texture.

use super::CodecError;
use crate::{fs::atomic, Error, Result};
use lumel_scene::{EncodedPage, Lightmap, LightmapFilter};
use std::path::Path;

/// Bytes of one 4×4 BC6H block.
pub const BLOCK_BYTES: usize = 16;
/// Largest page [`decode_ktx2`] accepts (16k × 16k), as for EXR pages.
const MAX_TEXELS: u64 = 1 << 28;
/// The Zstandard level lumel writes: the files are written once and read often.
pub const ZSTD_LEVEL: i32 = 19;
/// The 12 bytes every KTX2 file starts with.
pub const MAGIC: [u8; 12] = [0xAB, b'K', b'T', b'X', b' ', b'2', b'0', 0xBB, b'\r', b'\n', 0x1A, b'\n'];

/// Without the `bc6h-encoder` feature lumel reads BC6H pages but cannot write them.
#[cfg(not(feature = "bc6h-encoder"))]
const NO_ENCODER: &str = "cannot encode BC6H: lumel-io was built without its bc6h-encoder feature";

/// [`encode_blocks`] without the encoder: an error.
#[cfg(not(feature = "bc6h-encoder"))]
pub fn encode_blocks(_lm: &Lightmap) -> std::result::Result<Vec<u8>, CodecError> {
    Err(CodecError(NO_ENCODER.into()))
}

/// [`ktx2_bytes`] without the encoder: an error.
#[cfg(not(feature = "bc6h-encoder"))]
pub fn ktx2_bytes(
    _w: u32,
    _h: u32,
    _blocks: &[u8],
    _zstd: Option<i32>,
) -> std::result::Result<Vec<u8>, CodecError> {
    Err(CodecError(NO_ENCODER.into()))
}

/// Bytes of the BC6H blocks of a `width` × `height` page.
pub fn blocks_len(width: u32, height: u32) -> usize {
    width.div_ceil(4) as usize * height.div_ceil(4) as usize * BLOCK_BYTES
}

/// Stops under the page's peak below which texels are raised before encoding: ISPC's BC6H
/// kernel breaks down on blocks whose half-float bit patterns lie more than about 25.5 stops
/// apart (a 2 klx texel beside a black one came back as 1 lx), so nothing goes in darker than
/// 2⁻²³ of the peak. That is 11 stops under the darkest exposure [`crate::codec::psnr`] shows.
pub const FLOOR_STOPS: i32 = 23;

/// BC6H (unsigned float) blocks of the page, rows of blocks top to bottom. Texels are first
/// rounded to half floats as the renderer uploads them (NaN becomes 0, values above 65504
/// clamp) and raised to 2^−[`FLOOR_STOPS`] of the page's peak; the partial blocks of an edge
/// repeat the edge texel.
#[cfg(feature = "bc6h-encoder")]
pub fn encode_blocks(lm: &Lightmap) -> std::result::Result<Vec<u8>, CodecError> {
    encode_bc6h_blocks(lm).map_err(CodecError)
}

#[cfg(feature = "bc6h-encoder")]
fn encode_bc6h_blocks(lm: &Lightmap) -> std::result::Result<Vec<u8>, String> {
    check(lm)?;
    let peak = crate::codec::hdr::page_intensity(lm).min(65504.0);
    let floor = peak * (-FLOOR_STOPS as f32).exp2();
    let half = |v: f32| half::f16::from_f32(if v.is_nan() { floor } else { v.clamp(floor, 65504.0) });
    let rgba: Vec<half::f16> =
        lm.texels.iter().flat_map(|t| [half(t[0]), half(t[1]), half(t[2]), half::f16::ONE]).collect();
    let bytes: &[u8] = bytemuck::cast_slice(&rgba);
    let image = image_ref(lm.width, lm.height, bytes, lm.width * 8, ktx2::Format::R16G16B16A16_SFLOAT);
    let settings = ctt::ConvertSettings {
        format: Some(ctt::TargetFormat::Compressed {
            format: ktx2::Format::BC6H_UFLOAT_BLOCK,
            encoder: ctt::encoders::Encoder::Auto,
        }),
        container: ctt::Container::Raw,
        quality: ctt::Quality::Slow,
        output_alpha: Some(ctt::AlphaMode::Opaque),
        allow_discarding_alpha: true,
        ..Default::default()
    };
    let out = ctt::convert(image, settings).map_err(|e| format!("cannot encode BC6H: {e}"))?;
    let ctt::PipelineOutput::Raw(img) = out else {
        return Err("cannot encode BC6H: the encoder returned a container".into());
    };
    let blocks = img.surfaces.into_iter().next().and_then(|l| l.into_iter().next()).map(|s| s.data);
    match blocks {
        Some(b) if b.len() == blocks_len(lm.width, lm.height) => Ok(b),
        Some(b) => Err(format!(
            "cannot encode BC6H: {} bytes of blocks, not {}",
            b.len(),
            blocks_len(lm.width, lm.height)
        )),
        None => Err("cannot encode BC6H: no surface came back".into()),
    }
}

/// A KTX2 file holding `blocks` (from [`encode_blocks`]) as its one level, Zstandard-compressed
/// at `zstd_level` when given.
#[cfg(feature = "bc6h-encoder")]
pub fn ktx2_bytes(
    width: u32,
    height: u32,
    blocks: &[u8],
    zstd_level: Option<i32>,
) -> std::result::Result<Vec<u8>, CodecError> {
    ktx2_container(width, height, blocks, zstd_level).map_err(CodecError)
}

#[cfg(feature = "bc6h-encoder")]
fn ktx2_container(
    width: u32,
    height: u32,
    blocks: &[u8],
    zstd_level: Option<i32>,
) -> std::result::Result<Vec<u8>, String> {
    if blocks.len() != blocks_len(width, height) || width == 0 || height == 0 {
        return Err(format!("{} bytes of BC6H blocks do not fill a {width}x{height} page", blocks.len()));
    }
    let stride = width.div_ceil(4) * BLOCK_BYTES as u32;
    let image = image_ref(width, height, blocks, stride, ktx2::Format::BC6H_UFLOAT_BLOCK);
    let container = match zstd_level {
        Some(level) => ctt::Container::ktx2_zstd(level),
        None => ctt::Container::ktx2(),
    };
    let settings = ctt::ConvertSettings { format: None, container, ..Default::default() };
    match ctt::convert(image, settings).map_err(|e| format!("cannot write KTX2: {e}"))? {
        ctt::PipelineOutput::Encoded(bytes) => Ok(bytes),
        ctt::PipelineOutput::Raw(_) => Err("cannot write KTX2: no container came back".into()),
    }
}

/// Writes the page as a BC6H KTX2 file (Zstandard at [`ZSTD_LEVEL`] when `zstd`), atomically;
/// reuses the page's own blocks when it was read from BC6H, so a round trip adds no loss.
pub fn write_ktx2(path: &Path, lm: &Lightmap, zstd: bool) -> Result<()> {
    let bytes = encode_ktx2(lm, zstd).map_err(|e| Error::invalid(path, e.0))?;
    atomic::write(path, &bytes).map_err(|e| Error::io(path, e))
}

/// [`write_ktx2`]'s bytes.
pub fn encode_ktx2(lm: &Lightmap, zstd: bool) -> std::result::Result<Vec<u8>, CodecError> {
    let fresh;
    let blocks = match &lm.encoded {
        Some(EncodedPage::Bc6h(b)) if b.len() == blocks_len(lm.width, lm.height) => b,
        _ => {
            fresh = encode_blocks(lm)?;
            &fresh
        }
    };
    ktx2_bytes(lm.width, lm.height, blocks, zstd.then_some(ZSTD_LEVEL))
}

/// Reads a BC6H KTX2 page.
pub fn read_ktx2(path: &Path) -> Result<Lightmap> {
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    decode_ktx2(&bytes).map_err(|e| Error::invalid(path, e.0))
}

/// The header of a BC6H KTX2 page, checked: (width, height).
fn header(reader: &ktx2::Reader<&[u8]>) -> std::result::Result<(u32, u32), String> {
    let h = reader.header();
    if h.format != Some(ktx2::Format::BC6H_UFLOAT_BLOCK) {
        return Err(format!("KTX2 format is {:?}; lumel's lightmap pages are BC6H_UFLOAT_BLOCK", h.format));
    }
    if h.pixel_depth > 1 || h.layer_count > 1 || h.face_count != 1 || h.pixel_height == 0 {
        return Err(format!(
            "KTX2 is not one 2D image (height {}, depth {}, layers {}, faces {})",
            h.pixel_height, h.pixel_depth, h.layer_count, h.face_count
        ));
    }
    let (w, h) = (h.pixel_width, h.pixel_height);
    if w as u64 * h as u64 > MAX_TEXELS {
        return Err(format!("KTX2 page {w}x{h} is too large"));
    }
    Ok((w, h))
}

/// The texel count a KTX2 page declares, from its header alone (for the memory budget).
pub fn ktx2_texels(bytes: &[u8]) -> std::result::Result<u64, CodecError> {
    crate::fs::sandbox::guarded("KTX2 decoder", || ktx2_header_texels(bytes)).map_err(CodecError)
}

fn ktx2_header_texels(bytes: &[u8]) -> std::result::Result<u64, String> {
    let reader = ktx2::Reader::new(bytes).map_err(|e| format!("not a valid KTX2 file: {e}"))?;
    let (w, h) = header(&reader)?;
    Ok(w as u64 * h as u64)
}

/// Decodes a BC6H KTX2 page: the blocks of level 0 kept as [`EncodedPage::Bc6h`], the texels
/// their decode. The error names no file.
pub fn decode_ktx2(bytes: &[u8]) -> std::result::Result<Lightmap, CodecError> {
    crate::fs::sandbox::guarded("KTX2 decoder", || decode_bc6h_ktx2(bytes)).map_err(CodecError)
}

fn decode_bc6h_ktx2(bytes: &[u8]) -> std::result::Result<Lightmap, String> {
    let reader = ktx2::Reader::new(bytes).map_err(|e| format!("not a valid KTX2 file: {e}"))?;
    let (w, h) = header(&reader)?;
    let expected = blocks_len(w, h);
    let level = reader.levels().next().ok_or("KTX2 has no level")?;
    if level.uncompressed_byte_length != expected as u64 {
        return Err(format!(
            "KTX2 level 0 declares {} bytes but a {w}x{h} BC6H page holds {expected}",
            level.uncompressed_byte_length
        ));
    }
    let blocks = match reader.header().supercompression_scheme {
        None => level.data.to_vec(),
        Some(ktx2::SupercompressionScheme::Zstandard) => zstd::bulk::decompress(level.data, expected)
            .map_err(|e| format!("KTX2 level 0 is not valid Zstandard data: {e}"))?,
        Some(other) => {
            return Err(format!("KTX2 supercompression {other:?} is not supported (none or Zstandard)"))
        }
    };
    if blocks.len() != expected {
        return Err(format!("KTX2 level 0 holds {} bytes, not {expected}", blocks.len()));
    }
    let texels = decode_blocks(w, h, &blocks);
    if let Some(t) = texels.iter().find(|t| !t.iter().all(|c| c.is_finite())) {
        return Err(format!("KTX2 holds a non-finite texel {t:?}"));
    }
    Ok(Lightmap {
        width: w,
        height: h,
        texels,
        filter: LightmapFilter::Nearest,
        ao: None,
        direction: None,
        encoded: Some(EncodedPage::Bc6h(blocks)),
        shadowmask: None,
    })
}

/// The texels of `width` × `height` BC6H unsigned-float blocks (`blocks_len` bytes).
pub fn decode_blocks(width: u32, height: u32, blocks: &[u8]) -> Vec<[f32; 3]> {
    let (w, h) = (width as usize, height as usize);
    let bw = w.div_ceil(4);
    let mut texels = vec![[0.0f32; 3]; w * h];
    let mut rgb = [0.0f32; 4 * 4 * 3];
    for (i, block) in blocks.chunks_exact(BLOCK_BYTES).enumerate() {
        let (bx, by) = (i % bw * 4, i / bw * 4);
        bcdec_rs::bc6h_float(block, &mut rgb, 4 * 3, false);
        for y in 0..4.min(h.saturating_sub(by)) {
            for x in 0..4.min(w - bx) {
                let k = (y * 4 + x) * 3;
                texels[(by + y) * w + bx + x] = [rgb[k], rgb[k + 1], rgb[k + 2]];
            }
        }
    }
    texels
}

#[cfg(feature = "bc6h-encoder")]
fn check(lm: &Lightmap) -> std::result::Result<(), String> {
    if lm.width == 0 || lm.height == 0 || lm.texels.len() != lm.width as usize * lm.height as usize {
        return Err(format!("lightmap is {}x{} but holds {} texels", lm.width, lm.height, lm.texels.len()));
    }
    Ok(())
}

#[cfg(feature = "bc6h-encoder")]
fn image_ref(width: u32, height: u32, data: &[u8], stride: u32, format: ktx2::Format) -> ctt::ImageRef<'_> {
    let surface = ctt::SurfaceRef { data, width, height, depth: 1, stride, slice_stride: 0 };
    ctt::ImageRef {
        surfaces: vec![vec![surface]],
        kind: ctt::TextureKind::Texture2D,
        desc: ctt::FormatDesc { format, color_space: ctt::ColorSpace::Linear, alpha: ctt::AlphaMode::Opaque },
    }
}
