//! How each lightmap page's HDR values travel with the .glb (`lumel bake --lightmap-encoding`).
//!
//! Every encoding keeps the 8-bit sRGB PNG + intensity of MOZ_lightmap inside the .glb, which
//! any MOZ_lightmap viewer shows; the encoding adds the HDR page: a file beside the .glb named
//! in the material's `extras.lumel_lightmap_hdr` (EXR or BC6H KTX2, with the material's
//! multiplier in `extras.lumel_lightmap_scale`), or an RGBM PNG inside it under the material
//! extension `LUMEL_lightmap_rgbm` ([spec](../../../../docs/LUMEL_lightmap_rgbm.md)).

use super::document::{Builder, PageHdr};
use crate::{codec::bc6h, codec::hdr, codec::rgbm, fs::output_set, Error, Result};
use gltf::json::{texture, Index};
use lumel_scene::Lightmap;
use std::path::Path;

/// The HDR form of the lightmap pages a .glb carries.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LightmapEncoding {
    /// RGB 32-bit float OpenEXR beside the .glb: exact, for interchange.
    Exr,
    /// RGB 16-bit half OpenEXR beside the .glb: exactly the renderer's Rgba16Float page.
    ExrHalf,
    /// BC6H (unsigned float) KTX2 with Zstandard supercompression beside the .glb: 1 byte a
    /// texel on the GPU, uploaded as it is stored. lumel's default, chosen by the figures in
    /// BENCHMARKS.md.
    #[default]
    Ktx2,
    /// RGBM RGBA8 PNG inside the .glb (`LUMEL_lightmap_rgbm`), for WebGL viewers: one file.
    Rgbm,
    /// Nothing but the MOZ_lightmap sRGB PNG + intensity (8 bits, shadows quantised).
    Png,
}

impl LightmapEncoding {
    /// Every encoding.
    pub const ALL: [Self; 5] = [Self::Exr, Self::ExrHalf, Self::Ktx2, Self::Rgbm, Self::Png];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::Exr => "exr",
            Self::ExrHalf => "exr-half",
            Self::Ktx2 => "ktx2",
            Self::Rgbm => "rgbm",
            Self::Png => "png",
        }
    }

    /// The encoding named `name` ([`Self::name`]).
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|e| e.name() == name)
    }

    /// The extension of the page file beside the .glb, if the encoding writes one.
    pub fn sidecar_extension(self) -> Option<&'static str> {
        match self {
            Self::Exr | Self::ExrHalf => Some("exr"),
            Self::Ktx2 => Some("ktx2"),
            Self::Rgbm | Self::Png => None,
        }
    }
}

/// Encodes page `i` in `encoding`: a file beside the .glb (named
/// `<stem>.lightmap<i>.<hash>.<ext>`, [`output_set::sidecar_name`]; returned with its bytes,
/// for the set) or a texture in `b`.
pub(super) fn encode_page(
    encoding: LightmapEncoding,
    lm: &Lightmap,
    i: usize,
    (glb, stem): (&Path, &str),
    b: &mut Builder,
    sampler: Index<texture::Sampler>,
) -> Result<(PageHdr, Option<output_set::Sidecar>)> {
    let bytes = match encoding {
        LightmapEncoding::Exr => Some(hdr::encode_exr(lm, false)),
        LightmapEncoding::ExrHalf => Some(hdr::encode_exr(lm, true)),
        LightmapEncoding::Ktx2 => Some(bc6h::encode_ktx2(lm, true)),
        LightmapEncoding::Rgbm | LightmapEncoding::Png => None,
    };
    let sidecar = match (bytes, encoding.sidecar_extension()) {
        (Some(bytes), Some(ext)) => {
            let bytes = bytes.map_err(|e| Error::invalid(glb, format!("lightmap {i}: {e}")))?;
            Some((output_set::sidecar_name(stem, &format!("lightmap{i}"), ext, &bytes), bytes))
        }
        _ => None,
    };
    let mut page = PageHdr { file: sidecar.as_ref().map(|(name, _)| name.clone()), rgbm: None };
    if encoding == LightmapEncoding::Rgbm {
        let (rgba, range) = match &lm.encoded {
            Some(lumel_scene::EncodedPage::Rgbm { rgba8, range }) => (rgba8.clone(), *range),
            _ => rgbm::encode_rgbm(lm),
        };
        let png = rgbm::rgbm_png(lm.width, lm.height, &rgba)
            .ok_or_else(|| Error::invalid(glb, format!("lightmap {i}: cannot encode the RGBM PNG")))?;
        page.rgbm = Some((b.push_texture(&png, &format!("lightmap{i}.rgbm"), sampler), range));
    }
    Ok((page, sidecar))
}
