//! Lightmap page codecs: EXR and Radiance HDR ([`hdr`]), BC6H in KTX2 ([`bc6h`]; writing
//! it needs the `bc6h-encoder` feature), RGBM/RGBD in 8-bit PNG ([`rgbm`]), and the PSNR figures that compare them
//! ([`psnr`]), and baked probe grids as Bevy irradiance volumes ([`irradiance_volume`]).

pub mod bc6h;
pub mod hdr;
pub mod irradiance_volume;
pub mod psnr;
pub mod rgbm;

/// Why a lightmap page could not be encoded or decoded: a message naming no file (the
/// `read_*` and `write_*` functions add it, as an [`Error::Invalid`](crate::Error::Invalid)).
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct CodecError(pub String);
