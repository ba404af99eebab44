//! Why a sharded or checkpointed bake failed.

use crate::BakeError;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
/// Why a sharded or checkpointed bake failed.
pub enum ShardError {
    /// A part or state file that cannot be read or written, or does not belong.
    #[error("{path}: {message}")]
    File {
        /// The file.
        path: String,
        /// What is wrong with it.
        message: String,
    },
    /// A problem with the set of parts as a whole (a missing shard).
    #[error("{0}")]
    Set(String),
    /// The bake itself failed.
    #[error(transparent)]
    Bake(#[from] BakeError),
}

impl ShardError {
    /// A [`ShardError::File`] about `path`.
    pub fn file(path: &Path, message: impl Into<String>) -> Self {
        Self::File { path: path.display().to_string(), message: message.into() }
    }
}
