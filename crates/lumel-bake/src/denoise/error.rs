//! Why a denoiser cannot run.

/// Why a denoiser cannot run.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum DenoiserError {
    /// OIDN was asked for, but this lumel was built without the `oidn` cargo feature.
    #[error("the oidn denoiser was asked for, but lumel was built without the oidn feature")]
    NotBuilt,
    /// Open Image Denoise failed: no CPU device could be made (its device module did not load
    /// or the CPU is not supported), the `RTLightmap` filter is missing, or filtering failed.
    #[error("Open Image Denoise: {0}")]
    Oidn(String),
    /// A denoiser name that is neither `builtin` nor `oidn`.
    #[error("unknown denoiser '{0}' (available: builtin, oidn)")]
    Unknown(String),
}
