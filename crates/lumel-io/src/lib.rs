//! lumel-io: lumel's files. glTF 2.0 and OBJ + MTL import, binary glTF export with the baked
//! lightmaps, the `lumel.toml` manifest, lightmap codecs (EXR, BC6H KTX2, RGBM, PNG) and the
//! file safety every loader goes through (a sandbox of reachable folders and a memory budget,
//! atomic writes, output sets published by one rename).
//!
//! Owns: turning files into a [`Scene`] and a baked [`Scene`] into files. Depends on the
//! model (`lumel-scene`) and the built-in scenes a manifest may name (`lumel-builtin`),
//! never on the atlas, the baker or the renderer.
//!
//! ```
//! let scene = lumel_io::load("builtin:cornell")?;
//! assert!(scene.triangle_count() > 0);
//! # Ok::<(), lumel_io::Error>(())
//! ```

#![warn(missing_docs)]

pub mod codec;
pub mod error;
pub mod fs;
pub mod gltf;
pub mod manifest;
pub mod obj;
pub mod sky;

pub use error::{Error, Result};
pub use fs::sandbox::{parse_size, LoadOptions, MemoryFiles, DEFAULT_MAX_MEMORY};
pub use sky::parse_sky;

use lumel_scene::Scene;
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
        return Err(Error::invalid(
            Path::new(spec),
            format!("preset \"{name}\": lighting presets come from a lumel.toml manifest's [[presets]]"),
        ));
    }
    if let Some(name) = spec.strip_prefix("builtin:") {
        return lumel_builtin::load(name).map_err(Error::from);
    }
    let path = Path::new(spec);
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("gltf") | Some("glb") => self::gltf::import::load_with(path, opts),
        Some("obj") => obj::load_with(path, opts),
        Some("toml") => {
            let m = manifest::read_manifest_with(path, opts)?;
            let mut scene = load_with(&m.scene, opts)?;
            m.apply(&mut scene)?;
            if let Some(p) = m.preset(preset)? {
                m.apply_preset(&mut scene, p)?;
            }
            Ok(scene)
        }
        _ => Err(Error::invalid(path, "unsupported scene format (expected .gltf, .glb, .obj or .toml)")),
    }
}
