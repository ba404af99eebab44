//! The checks a scene passes before anything of it is written.

use crate::{Error, Result};
use lumel_scene::Scene;
use std::path::Path;

/// Rejects scenes the glTF file could not represent faithfully, before anything is written.
pub(super) fn validate(scene: &Scene, path: &Path) -> Result<()> {
    let bad = |m: String| Err(Error::invalid(path, m));
    for (i, m) in scene.meshes.iter().enumerate() {
        let what = format!("mesh {i} \"{}\"", m.name);
        let n = m.positions.len();
        if n == 0 || m.indices.is_empty() {
            return bad(format!("{what} is empty"));
        }
        for (attr, len) in [
            ("normals", m.normals.len()),
            ("uv0", m.uv0.len()),
            ("uv1", m.uv1.as_ref().map_or(n, Vec::len)),
            ("colors", m.colors.as_ref().map_or(n, Vec::len)),
            ("tangents", m.tangents.as_ref().map_or(n, Vec::len)),
        ] {
            if len != n {
                return bad(format!("{what}: {attr} has {len} entries but positions has {n}"));
            }
        }
        if let Some(&ix) = m.indices.iter().find(|&&ix| ix as usize >= n) {
            return bad(format!("{what}: index {ix} is out of range of {n} vertices"));
        }
        if !m.indices.len().is_multiple_of(3) {
            return bad(format!("{what}: index count {} is not a multiple of 3", m.indices.len()));
        }
        if m.material >= scene.materials.len() {
            return bad(format!(
                "{what}: material {} is out of range of {}",
                m.material,
                scene.materials.len()
            ));
        }
        if scene.materials[m.material].lightmap.is_some() && m.uv1.is_none() {
            let m = m.material;
            return bad(format!("{what}: material {m} has a lightmap but the mesh has no uv1"));
        }
        if !m.positions.iter().all(|p| p.is_finite()) {
            return bad(format!("{what} has a non-finite position"));
        }
        let unit = |t: &glam::Vec4| t.is_finite() && t.truncate().is_normalized() && t.w.abs() == 1.0;
        if m.tangents.as_ref().is_some_and(|t| !t.iter().all(unit)) {
            return bad(format!("{what} has a tangent that is not unit length with w = ±1"));
        }
        if m.colors.as_ref().is_some_and(|c| !c.iter().all(|v| v.is_finite())) {
            return bad(format!("{what} has a non-finite vertex colour"));
        }
    }
    for (i, m) in scene.materials.iter().enumerate() {
        for t in [&m.base_color_texture, &m.normal_texture, &m.emissive_texture].into_iter().flatten() {
            if t.texture >= scene.textures.len() {
                return bad(format!("material {i} \"{}\": texture {} is out of range", m.name, t.texture));
            }
        }
        if let Err(e) = m.validate_layers(scene.textures.len()) {
            return bad(format!("material {i} \"{}\" layers: {e}", m.name));
        }
        if let Some(lr) = m.lightmap.filter(|lr| lr.page >= scene.lightmaps.len()) {
            return bad(format!("material {i} \"{}\": lightmap page {} is out of range", m.name, lr.page));
        }
    }
    for (i, t) in scene.textures.iter().enumerate() {
        if t.width == 0 || t.height == 0 || t.rgba8.len() != t.width as usize * t.height as usize * 4 {
            return bad(format!(
                "texture {i} \"{}\" is {}x{} but holds {} bytes",
                t.name,
                t.width,
                t.height,
                t.rgba8.len()
            ));
        }
    }
    for (i, l) in scene.lights.iter().enumerate() {
        let ok = l.intensity.is_finite()
            && l.intensity >= 0.0
            && l.color.is_finite()
            && l.color.min_element() >= 0.0;
        if !ok
            || !l.position.is_finite()
            || !l.direction.is_finite()
            || l.range.is_some_and(|r| !(r.is_finite() && r > 0.0))
        {
            return bad(format!(
                "light {i} \"{}\": intensity {}, colour {}, position {}, direction {} or range {:?} is not finite and in range",
                l.name, l.intensity, l.color, l.position, l.direction, l.range
            ));
        }
    }
    for (i, lm) in scene.lightmaps.iter().enumerate() {
        if let Some((k, t)) =
            lm.texels.iter().enumerate().find(|(_, t)| !t.iter().all(|c| c.is_finite() && *c >= 0.0))
        {
            let (x, y) = (k as u32 % lm.width.max(1), k as u32 / lm.width.max(1));
            return bad(format!("lightmap {i}: texel ({x}, {y}) is {t:?}, not finite and ≥ 0"));
        }
        if lm.width == 0 || lm.height == 0 || lm.texels.len() != lm.width as usize * lm.height as usize {
            return bad(format!(
                "lightmap {i} is {}x{} but holds {} texels",
                lm.width,
                lm.height,
                lm.texels.len()
            ));
        }
        match &lm.direction {
            Some(d) if d.len() != lm.texels.len() => {
                return bad(format!(
                    "lightmap {i}: direction page holds {} texels, not {}",
                    d.len(),
                    lm.texels.len()
                ))
            }
            Some(d) if !d.iter().flatten().all(|c| c.is_finite()) => {
                return bad(format!("lightmap {i}: direction page has a non-finite texel"))
            }
            _ => {}
        }
    }
    for (i, v) in scene.probe_volumes.iter().enumerate() {
        if !(v.min.is_finite() && v.max.is_finite() && v.min.cmplt(v.max).all()) {
            return bad(format!(
                "probe volume {i} \"{}\": box {} .. {} is not finite with min < max",
                v.name, v.min, v.max
            ));
        }
        if v.spacing.is_some_and(|s| !(s.is_finite() && s > 0.0)) {
            return bad(format!("probe volume {i} \"{}\": spacing is not a positive number", v.name));
        }
    }
    if let Some(p) = scene.probe_points.iter().find(|p| !p.position.is_finite()) {
        return bad(format!("light probe \"{}\" has a non-finite position", p.name));
    }
    if let Some(lp) = scene.light_probes.as_ref().filter(|lp| !lp.probes.is_empty()) {
        crate::gltf::light_probes::check(lp)
            .map_err(|m| Error::invalid(path, format!("light probes: {m}")))?;
    }
    Ok(())
}

/// Fails when the serialised glTF JSON holds a `null`: serde writes a non-finite number as
/// `null`, and glTF has no `null` anywhere, so this is the last guard against NaN or infinity
/// reaching a file.
pub(super) fn finite_json(json: &[u8]) -> std::result::Result<(), String> {
    let v: serde_json::Value =
        serde_json::from_slice(json).map_err(|e| format!("the glTF JSON does not read back: {e}"))?;
    match null_at(&v, String::new()) {
        Some(at) => Err(format!("the glTF JSON would hold a non-finite number at {at}")),
        None => Ok(()),
    }
}

/// The JSON pointer of the first `null` in `v`.
fn null_at(v: &serde_json::Value, at: String) -> Option<String> {
    use serde_json::Value;
    match v {
        Value::Null => Some(if at.is_empty() { "/".into() } else { at }),
        Value::Array(a) => a.iter().enumerate().find_map(|(i, x)| null_at(x, format!("{at}/{i}"))),
        Value::Object(o) => o.iter().find_map(|(k, x)| null_at(x, format!("{at}/{k}"))),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_null_in_the_json_names_its_pointer() {
        assert!(super::finite_json(br#"{"a":[1,{"b":2}]}"#).is_ok());
        let e = super::finite_json(br#"{"a":[1,{"b":null}]}"#).unwrap_err();
        assert!(e.ends_with("at /a/1/b"), "{e}");
    }
}
