//! lumel-scene: the scene model, glTF 2.0 and OBJ import, glTF export, built-in scenes.
//!
//! Owns: the data every later stage reads. Must not depend on the atlas, baker or renderer.

pub mod atomic;
pub mod bc6h;
pub mod billboards;
pub mod builtin;
pub mod chart_outline;
pub mod directional;
pub mod error;
pub mod gltf_export;
pub mod gltf_extras;
pub mod gltf_import;
pub mod gltf_layers;
pub mod gltf_probes;
pub mod hdr;
pub mod hdr_psnr;
pub mod layers;
pub mod manifest;
pub mod model;
pub mod obj_import;
pub mod output_set;
pub mod rgbm;
pub mod sandbox;
pub mod sky;
pub mod tangents;

pub use billboards::*;
pub use directional::directional_irradiance;
pub use error::{Result, SceneError};
pub use layers::*;
pub use model::*;
pub use sandbox::{parse_size, LoadOptions, MemoryFiles, DEFAULT_MAX_MEMORY};
pub use sky::parse_sky;

use std::path::Path;

/// Loads a scene from a `.gltf`, `.glb` or `.obj` file, a built-in name (`builtin:cornell`),
/// or a `lumel.toml` manifest (its scene, with the manifest's layers and lights applied).
pub fn load(spec: &str) -> Result<Scene> {
    load_with(spec, &LoadOptions::default())
}

/// [`load`] with the folders a scene's URIs may reach besides its own and a memory budget. A
/// manifest with `[[presets]]` is lit as its first.
pub fn load_with(spec: &str, opts: &LoadOptions) -> Result<Scene> {
    load_preset(spec, opts, None)
}

/// [`load_with`] lit as the manifest's lighting preset `preset` (`None`: its first, if any).
/// Naming a preset of a scene that is not a manifest is an error.
pub fn load_preset(spec: &str, opts: &LoadOptions, preset: Option<&str>) -> Result<Scene> {
    let is_manifest = spec.to_ascii_lowercase().ends_with(".toml");
    if let (Some(name), false) = (preset, is_manifest) {
        return Err(SceneError::invalid(
            Path::new(spec),
            format!("preset \"{name}\": lighting presets come from a lumel.toml manifest's [[presets]]"),
        ));
    }
    if let Some(name) = spec.strip_prefix("builtin:") {
        return builtin::load(name);
    }
    let path = Path::new(spec);
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("gltf") | Some("glb") => gltf_import::load_with(path, opts),
        Some("obj") => obj_import::load_with(path, opts),
        Some("toml") => {
            let m = manifest::read_manifest_with(path, opts)?;
            let mut scene = load_with(&m.scene, opts)?;
            m.apply(&mut scene)?;
            if let Some(p) = m.preset(preset)? {
                m.apply_preset(&mut scene, p)?;
            }
            Ok(scene)
        }
        _ => Err(SceneError::invalid(path, "unsupported scene format (expected .gltf, .glb, .obj or .toml)")),
    }
}
