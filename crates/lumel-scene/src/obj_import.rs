//! Wavefront OBJ + MTL import.
use crate::{Result, Scene, SceneError};
use std::path::Path;

pub fn load(path: &Path) -> Result<Scene> {
    Err(SceneError::invalid(path, "OBJ import not yet built"))
}
