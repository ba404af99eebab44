//! Reflection probes in glTF: an (empty) node with `extras.lumel_probe`
//! `{ "size": 128, "box_min": [x, y, z], "box_max": [x, y, z], "dynamic": false,
//! "faces_per_frame": 6, "on_change": false, "exclude": "mesh name" }`, every key optional. The probe sits at the
//! node's world origin; the box is given in the node's frame and becomes the world AABB of
//! its corners. See docs/probes.md.

use super::extras::ExtrasError;
use glam::{Mat4, Vec3};
use lumel_scene::model::Probe;
use serde_json::{json, Value};

/// The probe of node `index`, if its extras declare one.
pub fn probe_from_node(
    json: &Value,
    index: usize,
    name: &str,
    world: Mat4,
) -> Result<Option<Probe>, ExtrasError> {
    let p = &json["nodes"][index]["extras"]["lumel_probe"];
    if p.is_null() {
        return Ok(None);
    }
    let what = format!("node {index} extras.lumel_probe");
    if !p.is_object() {
        return Err(format!("{what} is not an object").into());
    }
    let uint = |key: &str, default: u32, max: u32| match &p[key] {
        Value::Null => Ok(default),
        v => v
            .as_u64()
            .filter(|n| (1..=max as u64).contains(n))
            .map(|n| n as u32)
            .ok_or_else(|| format!("{what}.{key} {v} is not an integer in 1..={max}")),
    };
    let vec3 = |key: &str| match p[key].as_array() {
        None if p[key].is_null() => Ok(None),
        Some(a) if a.len() == 3 && a.iter().all(|v| v.as_f64().is_some_and(f64::is_finite)) => {
            Ok(Some(Vec3::from_array([0, 1, 2].map(|i| a[i].as_f64().unwrap_or(0.0) as f32))))
        }
        _ => Err(format!("{what}.{key} is not three numbers")),
    };
    let box_extent = match (vec3("box_min")?, vec3("box_max")?) {
        (None, None) => None,
        (Some(lo), Some(hi)) if lo.cmplt(hi).all() => {
            let corners = (0..8).map(|k| {
                let c = Vec3::new(
                    if k & 1 == 0 { lo.x } else { hi.x },
                    if k & 2 == 0 { lo.y } else { hi.y },
                    if k & 4 == 0 { lo.z } else { hi.z },
                );
                world.transform_point3(c)
            });
            let (a, b) = corners.fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(a, b), c| (a.min(c), b.max(c)));
            Some((a, b))
        }
        _ => return Err(format!("{what}: box_min and box_max must both be given, min < max").into()),
    };
    let flag = |key: &str| match &p[key] {
        Value::Null => Ok(false),
        v => v.as_bool().ok_or_else(|| format!("{what}.{key} {v} is not a boolean")),
    };
    let (dynamic, on_change) = (flag("dynamic")?, flag("on_change")?);
    if on_change && !dynamic {
        return Err(format!("{what}.on_change needs \"dynamic\": true").into());
    }
    let exclude = match &p["exclude"] {
        Value::Null => None,
        v => Some(v.as_str().ok_or_else(|| format!("{what}.exclude {v} is not a mesh name"))?.to_string()),
    };
    Ok(Some(Probe {
        name: name.to_string(),
        position: world.w_axis.truncate(),
        size: uint("size", 128, 4096)?,
        box_extent,
        dynamic,
        faces_per_frame: uint("faces_per_frame", 6, 6)?,
        on_change,
        exclude,
    }))
}

/// An empty node carrying `p` (translation = position, the box relative to it).
pub fn probe_node(p: &Probe) -> Value {
    let extras = json!({ "lumel_probe": probe_extras(p) });
    json!({ "name": p.name, "translation": p.position.to_array(), "extras": extras })
}

/// The `lumel_probe` extras object of `p`'s node ([`probe_node`]).
pub(crate) fn probe_extras(p: &Probe) -> Value {
    let mut extras =
        json!({ "size": p.size, "dynamic": p.dynamic, "faces_per_frame": p.faces_per_frame.clamp(1, 6) });
    if p.on_change {
        extras["on_change"] = json!(true);
    }
    if let Some((lo, hi)) = p.box_extent {
        extras["box_min"] = json!((lo - p.position).to_array());
        extras["box_max"] = json!((hi - p.position).to_array());
    }
    if let Some(e) = &p.exclude {
        extras["exclude"] = json!(e);
    }
    extras
}
