//! Errors of scene loading and writing. Each names the file and the problem.

use std::path::{Path, PathBuf};

/// A file lumel could not read or write, or a built-in name it does not know.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The operating system refused a read or write.
    // Not `source`: the message already says it, and a source would be printed twice.
    #[error("{path}: {error}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the system said.
        error: std::io::Error,
    },
    /// The file's content is wrong: the message names the place in it and the problem.
    #[error("{path}: {message}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// Where in the file and what is wrong.
        message: String,
    },
    /// A `builtin:` name that is not a built-in scene.
    #[error(transparent)]
    UnknownBuiltin(#[from] lumel_builtin::UnknownBuiltin),
}

impl Error {
    /// An [`Error::Invalid`] about `path`.
    pub fn invalid(path: &Path, message: impl Into<String>) -> Self {
        Error::Invalid { path: path.to_path_buf(), message: message.into() }
    }

    /// An [`Error::Io`] about `path`.
    pub fn io(path: &Path, source: std::io::Error) -> Self {
        Error::Io { path: path.to_path_buf(), error: source }
    }
}

/// The result of a file operation.
pub type Result<T> = std::result::Result<T, Error>;
