//! Errors of scene loading and writing. Each names the file and the problem.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    // Not `source`: the message already says it, and a source would be printed twice.
    #[error("{path}: {error}")]
    Io { path: PathBuf, error: std::io::Error },
    #[error("{path}: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("unknown built-in scene '{0}' (available: {1})")]
    UnknownBuiltin(String, String),
}

impl SceneError {
    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        SceneError::Invalid { path: path.to_path_buf(), message: message.into() }
    }

    pub fn io(path: &Path, source: std::io::Error) -> Self {
        SceneError::Io { path: path.to_path_buf(), error: source }
    }
}

pub type Result<T> = std::result::Result<T, SceneError>;
