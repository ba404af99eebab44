//! glTF 2.0 import (.gltf with external files or data URIs, .glb).
use crate::{Result, Scene, SceneError};
use std::path::Path;

pub fn load(path: &Path) -> Result<Scene> {
    Err(SceneError::invalid(path, "glTF import not yet built"))
}
