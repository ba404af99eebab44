//! Errors of scene loading and writing. Each names the file and the problem.

use std::path::{Path, PathBuf};

#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },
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
        SceneError::Io { path: path.to_path_buf(), source }
    }
}

pub type Result<T> = std::result::Result<T, SceneError>;
