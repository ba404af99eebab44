//! Built-in scenes generated in code.
use crate::{Result, Scene, SceneError};

pub const NAMES: &[&str] = &["cornell", "cloister"];

pub fn load(name: &str) -> Result<Scene> {
    Err(SceneError::UnknownBuiltin(name.to_string(), NAMES.join(", ")))
}
