//! The scene's irradiance probes in the .glb: the baked set as the root extension
//! [`EXTENSION`] (docs/LUMEL_light_probes.md) with its arrays in the BIN chunk, each grid as a
//! Bevy irradiance volume KTX2 beside the .glb, and the placement requests no kept node
//! carries as empty nodes with `extras.lumel_probe_volume` / `extras.lumel_light_probe`.

use super::document::{extras_of, uri_encode, Builder};
use super::files::Files;
use crate::codec::irradiance_volume;
use crate::fs::output_set;
use crate::gltf::light_probes::{EXTENSION, POINT_KEY, VOLUME_KEY};
use crate::{Error, Result};
use gltf::json::{accessor, scene};
use lumel_scene::Scene;
use serde_json::{json, Map, Value};
use std::path::Path;

/// Writes `scene.light_probes` (when it holds a probe) as [`EXTENSION`] and its grids' Bevy
/// volumes into `files`.
pub(super) fn write(
    b: &mut Builder,
    scene: &Scene,
    files: &mut Files,
    (path, stem): (&Path, &str),
) -> Result<()> {
    let Some(lp) = scene.light_probes.as_ref().filter(|lp| !lp.probes.is_empty()) else {
        return Ok(());
    };
    use accessor::{ComponentType::F32, ComponentType::U8, Type};
    let f32s = |v: &mut dyn Iterator<Item = f32>| -> Vec<u8> { v.flat_map(f32::to_le_bytes).collect() };
    let n = lp.probes.len();
    let positions = f32s(&mut lp.probes.iter().flat_map(|p| p.position.to_array()));
    let positions = b.push_accessor(&positions, n, Type::Vec3, F32, None);
    let irradiance = f32s(&mut lp.probes.iter().flat_map(|p| p.sh.iter().flat_map(|c| c.to_array())));
    let irradiance = b.push_accessor(&irradiance, 9 * n, Type::Vec3, F32, None);
    let validity: Vec<u8> = lp.probes.iter().map(|p| p.valid as u8).collect();
    let validity = b.push_accessor(&validity, n, Type::Scalar, U8, None);
    let visibility = f32s(&mut lp.visibility.iter().flatten().copied());
    let visibility = b.push_accessor(&visibility, lp.visibility.len(), Type::Vec2, F32, None);
    let mut grids = Vec::new();
    for (k, g) in lp.grids.iter().enumerate() {
        let ktx2 = irradiance_volume::encode_ktx2(lp, g)
            .map_err(|e| Error::invalid(path, format!("light probe grid {k}: {e}")))?;
        let name = output_set::sidecar_name(stem, &format!("irradiance{k}"), "ktx2", &ktx2);
        grids.push(json!({
            "name": g.name, "min": g.min.to_array(), "max": g.max.to_array(),
            "counts": g.counts.to_array(), "first": g.first, "bevy": { "uri": uri_encode(&name) },
        }));
        files.hdr.push(name.clone());
        files.sidecars.push((name, ktx2));
    }
    let value = json!({
        "resolution": lp.resolution, "grids": grids, "firstPoint": lp.first_point,
        "positions": positions.value(), "irradiance": irradiance.value(),
        "validity": validity.value(), "visibility": visibility.value(),
    });
    b.root.extensions.get_or_insert_with(Default::default).others.insert(EXTENSION.into(), value);
    if !b.root.extensions_used.iter().any(|e| e == EXTENSION) {
        b.root.extensions_used.push(EXTENSION.into());
    }
    Ok(())
}

/// How many of the scene's kept nodes declare `key` in their extras (those requests travel on
/// the nodes themselves; the importer reads them before any other).
fn carried(scene: &Scene, key: &str) -> usize {
    let declares = |raw: &str| match serde_json::from_str::<Value>(raw) {
        Ok(v) => !matches!(v.get(key), None | Some(Value::Null) | Some(Value::Bool(false))),
        Err(_) => false,
    };
    scene.nodes.iter().filter(|n| n.extras.as_deref().is_some_and(declares)).count()
}

/// The probe volumes and hand-placed probes no written node carries (all of them when the
/// scene's nodes are not written) as empty nodes: a volume's translation its centre, its scale
/// half its size, so its cube [−1, 1]³ is the box.
pub(super) fn placement_nodes(b: &mut Builder, scene: &Scene, nodes_written: bool) {
    let skip = |key| if nodes_written { carried(scene, key) } else { 0 };
    for v in scene.probe_volumes.iter().skip(skip(VOLUME_KEY)) {
        let mut request = Map::new();
        if let Some(s) = v.spacing {
            request.insert("spacing".into(), json!(s));
        }
        let extras = Map::from_iter([(VOLUME_KEY.to_string(), Value::Object(request))]);
        b.root.push(scene::Node {
            name: Some(v.name.clone()),
            translation: Some(((v.min + v.max) * 0.5).to_array()),
            scale: Some(((v.max - v.min) * 0.5).to_array()),
            extras: extras_of(extras),
            ..Default::default()
        });
    }
    for p in scene.probe_points.iter().skip(skip(POINT_KEY)) {
        let extras = Map::from_iter([(POINT_KEY.to_string(), json!(true))]);
        b.root.push(scene::Node {
            name: Some(p.name.clone()),
            translation: Some(p.position.to_array()),
            extras: extras_of(extras),
            ..Default::default()
        });
    }
}
