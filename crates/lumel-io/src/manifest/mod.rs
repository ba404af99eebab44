//! `lumel.toml`: a glTF (or OBJ, or built-in) scene plus material layers, lights and bake
//! settings, without editing the glTF (docs/manifest.md has the keys and an example).
//!
//! Every error names the manifest and the line and column of the offending value.

use crate::fs::sandbox::{LoadOptions, MemoryFiles, Sandbox};
use crate::{Error, Result};
use glam::Vec2;
use lumel_scene::MAX_LAYERS;
use numbers::{FINITE, UNIT};
use raw::RawManifest;
use reader::Reader;
use std::path::Path;

mod contents;
mod emitters;
mod layers;
mod light_probes;
mod moving;
mod numbers;
mod presets;
mod raw;
mod reader;

pub use contents::{AtlasLayout, BakeOverrides, LightingPreset, Manifest, MaterialLayers};
use layers::Loaded;
pub use reader::{line_column, BUILTIN_TEXTURE_SIZE};

/// Reads and checks a manifest, loading the textures it names.
pub fn read_manifest(path: impl AsRef<Path>) -> Result<Manifest> {
    read_manifest_with(path.as_ref(), &LoadOptions::default())
}

/// [`read_manifest`] with its textures and sky confined to its folder (or allowed ones) and a
/// memory budget. Its `scene` is the user's choice, like a command-line argument.
pub fn read_manifest_with(path: &Path, opts: &LoadOptions) -> Result<Manifest> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let sandbox = Sandbox::new(path, opts).map_err(|m| Error::invalid(path, m))?;
    read_text(path, &text, &sandbox, path.parent().unwrap_or(Path::new("")))
}

/// Reads a manifest from its text, its textures, sky and `scene` looked up in `files` rather
/// than on disk; `name` is for messages.
pub fn read_manifest_from_memory(
    name: &Path,
    text: &str,
    files: MemoryFiles,
    max_memory: u64,
) -> Result<Manifest> {
    read_text(name, text, &Sandbox::in_memory(files, max_memory), Path::new(""))
}

fn read_text(path: &Path, text: &str, sandbox: &Sandbox, dir: &Path) -> Result<Manifest> {
    let r = Reader { path, text, dir, sandbox };
    let raw: RawManifest = toml::from_str(text).map_err(|e| r.error(e.span(), e.message()))?;
    let mut textures = Loaded::default();
    let scene = r.scene(&raw.scene)?;
    let bake = match &raw.bake {
        Some(b) => r.bake(b)?,
        None => BakeOverrides::default(),
    };
    let lights = raw
        .lights
        .iter()
        .enumerate()
        .map(|(i, l)| r.light(&format!("lights[{i}]"), i, l))
        .collect::<Result<Vec<_>>>()?;
    let mut materials = Vec::new();
    for (i, m) in raw.materials.iter().enumerate() {
        if let Some(extra) = m.layers.get(MAX_LAYERS) {
            let msg = format!(
                "material \"{}\" has {} layers, more than the {MAX_LAYERS} allowed",
                m.name.get_ref(),
                m.layers.len()
            );
            return Err(r.error(Some(extra.span()), &msg));
        }
        let layers = (m.layers.iter().enumerate())
            .map(|(k, l)| r.layer(&format!("materials[{i}].layers[{k}]"), l, &mut textures))
            .collect::<Result<Vec<_>>>()?;
        let (line, column) = line_column(text, m.name.span().start);
        let directional_lightmap = m.directional_lightmap;
        let reflectivity = r.spanned(&m.reflectivity, &format!("materials[{i}].reflectivity"), UNIT)?;
        let roughness = r.spanned(&m.roughness, &format!("materials[{i}].roughness"), UNIT)?;
        let normal_scroll = match &m.normal_scroll {
            Some(v) => {
                let [a, b] = *v.get_ref();
                let key = format!("materials[{i}].normal_scroll");
                r.numbers(v.span(), &format!("{key}[0]"), a, FINITE)?;
                r.numbers(v.span(), &format!("{key}[1]"), b, FINITE)?;
                Some([Vec2::from(a), Vec2::from(b)])
            }
            None => None,
        };
        materials.push(MaterialLayers {
            name: m.name.get_ref().clone(),
            layers,
            directional_lightmap,
            reflectivity,
            roughness,
            normal_scroll,
            line,
            column,
        });
    }
    let sky = r.sky("", &raw.sky, &raw.sky_intensity)?;
    let probes = raw.probes.iter().enumerate().map(|(i, p)| r.probe(i, p)).collect::<Result<Vec<_>>>()?;
    let motions = raw.motions.iter().enumerate().map(|(i, m)| r.motion(i, m)).collect::<Result<Vec<_>>>()?;
    let billboards = raw
        .billboards
        .iter()
        .enumerate()
        .map(|(i, b)| r.billboards(i, b, &mut textures))
        .collect::<Result<Vec<_>>>()?;
    let presets = r.presets(&raw.presets)?;
    let probe_volumes =
        raw.probe_volume.iter().enumerate().map(|(i, v)| r.probe_volume(i, v)).collect::<Result<Vec<_>>>()?;
    let probe_points =
        raw.light_probe.iter().enumerate().map(|(i, p)| r.light_probe(i, p)).collect::<Result<Vec<_>>>()?;
    Ok(Manifest {
        path: path.to_path_buf(),
        scene,
        bake,
        lights,
        materials,
        textures: textures.textures,
        sky,
        probes,
        motions,
        billboards,
        presets,
        probe_volumes,
        probe_points,
    })
}
