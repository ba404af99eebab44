//! The error of the model's checks.

/// Why part of a scene cannot be used: the message names the value and what is wrong with it.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ValidationError(pub String);

impl From<&str> for ValidationError {
    fn from(message: &str) -> Self {
        ValidationError(message.to_string())
    }
}

impl From<String> for ValidationError {
    fn from(message: String) -> Self {
        ValidationError(message)
    }
}
