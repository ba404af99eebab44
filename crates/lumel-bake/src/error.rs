//! Why a bake failed.

use lumel_atlas::AtlasError;

/// Why a bake failed.
#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    /// The scene could not be laid out in lightmap pages.
    #[error(transparent)]
    Atlas(#[from] AtlasError),
    /// The worker threads could not be started.
    #[error("could not start {threads} bake threads: {message}")]
    Threads {
        /// Threads asked for (0: every core).
        threads: usize,
        /// What the system said.
        message: String,
    },
    /// The bake does not fit its memory budget ([`Resources::max_memory`](crate::Resources)).
    #[error(transparent)]
    Memory(#[from] crate::memory::OverBudget),
    /// The denoiser asked for cannot run (a build without it, or its library failed).
    #[error(transparent)]
    Denoiser(#[from] crate::denoise::DenoiserError),
}
