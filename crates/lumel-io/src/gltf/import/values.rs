//! The numbers of a glTF file checked against the spec's ranges where they are read: an
//! error names the JSON pointer, the value and the range. The `gltf` crate reads them as f32,
//! so a value that overflows (`1e39`) counts as not finite.

use serde_json::Value;
use std::ops::RangeInclusive;

/// `v` (absent: `None`) as a finite f32 within `range`, else the error for pointer `at`.
pub(crate) fn read(v: &Value, at: &str, range: &RangeInclusive<f64>) -> Result<Option<f32>, String> {
    number(v, at, range)?;
    Ok(v.as_f64().map(|x| x as f32))
}

/// Array `v` of `N` numbers each within `range` (absent: `None`), else the error for pointer
/// `at` (`what`: the shape it should have, when it is not an array of `N`).
pub(crate) fn read_array<const N: usize>(
    v: &Value,
    at: &str,
    range: &RangeInclusive<f64>,
    what: &str,
) -> Result<Option<[f32; N]>, String> {
    if v.is_null() {
        return Ok(None);
    }
    let a = v.as_array().filter(|a| a.len() == N).ok_or_else(|| format!("{at}: {v} is not {what}"))?;
    let mut out = [0.0; N];
    for (k, (o, x)) in out.iter_mut().zip(a).enumerate() {
        let at = format!("{at}/{k}");
        *o = read(x, &at, range)?.ok_or_else(|| format!("{at}: {x} is not a finite number"))?;
    }
    Ok(Some(out))
}

/// `v` (absent: fine) as a finite f32 within `range`, else the error for pointer `at`.
fn number(v: &Value, at: &str, range: &RangeInclusive<f64>) -> Result<(), String> {
    if v.is_null() {
        return Ok(());
    }
    match v.as_f64().filter(|x| (*x as f32).is_finite()) {
        Some(x) if range.contains(&x) => Ok(()),
        Some(_) if *range.end() == f64::MAX => Err(format!("{at}: {v} is not in [{}, ∞)", range.start())),
        Some(_) => Err(format!("{at}: {v} is not in [{}, {}]", range.start(), range.end())),
        None => Err(format!("{at}: {v} is not a finite number")),
    }
}

/// Every element of array `v` (absent: fine) by [`number`].
fn numbers(v: &Value, at: &str, range: &RangeInclusive<f64>) -> Result<(), String> {
    for (k, x) in v.as_array().into_iter().flatten().enumerate() {
        number(x, &format!("{at}/{k}"), range)?;
    }
    Ok(())
}

/// The widest spot cone lumel keeps and writes: the largest f32 not above π/2 (π/2 itself
/// rounds up to 1.5707964 in f32, which the spec's range and the glTF-Validator refuse).
pub(crate) const MAX_OUTER_CONE: f32 = 1.570_796_2;

/// How far above π/2 a read cone may lie and still count as π/2 (an exporter's f32 rounding).
pub(crate) const CONE_ROUNDING: f64 = 1e-6;

/// [0, 1].
pub(crate) const UNIT: RangeInclusive<f64> = 0.0..=1.0;
/// Any finite number.
pub(crate) const ANY: RangeInclusive<f64> = f64::MIN..=f64::MAX;
/// A finite number ≥ 0.
pub(crate) const NON_NEGATIVE: RangeInclusive<f64> = 0.0..=f64::MAX;

/// A texture reference's numbers: its KHR_texture_transform finite.
fn texture_info(v: &Value, at: &str) -> Result<(), String> {
    let t = &v["extensions"]["KHR_texture_transform"];
    let at = format!("{at}/extensions/KHR_texture_transform");
    numbers(&t["offset"], &format!("{at}/offset"), &ANY)?;
    numbers(&t["scale"], &format!("{at}/scale"), &ANY)?;
    number(&t["rotation"], &format!("{at}/rotation"), &ANY)
}

/// Material `index`'s factors: base colour, metallic, roughness, emissive and occlusion
/// strength in [0, 1], emissive strength and alpha cutoff finite and ≥ 0, normal scale and
/// texture transforms finite.
pub fn check_material(json: &Value, index: usize) -> Result<(), String> {
    let m = &json["materials"][index];
    let at = format!("/materials/{index}");
    let pbr = &m["pbrMetallicRoughness"];
    let p = format!("{at}/pbrMetallicRoughness");
    numbers(&pbr["baseColorFactor"], &format!("{p}/baseColorFactor"), &UNIT)?;
    number(&pbr["metallicFactor"], &format!("{p}/metallicFactor"), &UNIT)?;
    number(&pbr["roughnessFactor"], &format!("{p}/roughnessFactor"), &UNIT)?;
    numbers(&m["emissiveFactor"], &format!("{at}/emissiveFactor"), &UNIT)?;
    number(&m["alphaCutoff"], &format!("{at}/alphaCutoff"), &NON_NEGATIVE)?;
    let strength = &m["extensions"]["KHR_materials_emissive_strength"]["emissiveStrength"];
    number(
        strength,
        &format!("{at}/extensions/KHR_materials_emissive_strength/emissiveStrength"),
        &NON_NEGATIVE,
    )?;
    number(&m["normalTexture"]["scale"], &format!("{at}/normalTexture/scale"), &ANY)?;
    number(&m["occlusionTexture"]["strength"], &format!("{at}/occlusionTexture/strength"), &UNIT)?;
    for (v, key) in [
        (&pbr["baseColorTexture"], format!("{p}/baseColorTexture")),
        (&pbr["metallicRoughnessTexture"], format!("{p}/metallicRoughnessTexture")),
        (&m["normalTexture"], format!("{at}/normalTexture")),
        (&m["occlusionTexture"], format!("{at}/occlusionTexture")),
        (&m["emissiveTexture"], format!("{at}/emissiveTexture")),
    ] {
        texture_info(v, &key)?;
    }
    Ok(())
}

/// How far from 1 a rotation's length may be: the spec asks for a unit quaternion, and
/// exporters round (the glTF-Validator allows 5e-6); lumel normalises what it keeps.
const UNIT_QUATERNION: f64 = 1e-3;

/// Node `index`'s transform: translation, rotation, scale and matrix finite, and the rotation
/// a unit quaternion.
pub fn check_node(json: &Value, index: usize) -> Result<(), String> {
    let n = &json["nodes"][index];
    for key in ["translation", "rotation", "scale", "matrix"] {
        numbers(&n[key], &format!("/nodes/{index}/{key}"), &ANY)?;
    }
    if let Some(q) = n["rotation"].as_array() {
        let length = q.iter().filter_map(Value::as_f64).map(|x| x * x).sum::<f64>().sqrt();
        if (length - 1.0).abs() > UNIT_QUATERNION {
            return Err(format!(
                "/nodes/{index}/rotation: {} has length {length:.6}, not a unit quaternion",
                n["rotation"]
            ));
        }
    }
    Ok(())
}

/// Camera `index`'s perspective: `yfov` in (0, π), `znear` > 0, `zfar` (when given) above
/// `znear` and `aspectRatio` (when given) > 0, as the spec asks.
pub fn check_camera(json: &Value, index: usize) -> Result<(), String> {
    let p = &json["cameras"][index]["perspective"];
    let at = format!("/cameras/{index}/perspective");
    let positive = |key: &str, hi: f64| -> Result<Option<f64>, String> {
        let v = &p[key];
        match v.as_f64() {
            None if v.is_null() => Ok(None),
            Some(x) if x > 0.0 && x < hi && (x as f32).is_finite() && (x as f32) > 0.0 => Ok(Some(x)),
            _ if hi < f64::MAX => Err(format!("{at}/{key}: {v} is not in (0, {hi})")),
            _ => Err(format!("{at}/{key}: {v} is not a finite number > 0")),
        }
    };
    positive("yfov", std::f64::consts::PI)?;
    positive("aspectRatio", f64::MAX)?;
    let near = positive("znear", f64::MAX)?;
    if let (Some(near), Some(far)) = (near, positive("zfar", f64::MAX)?) {
        if far <= near {
            return Err(format!("{at}/zfar: {far} is not above znear ({near})"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn out_of_range_numbers_name_their_pointer() {
        let doc = |m: Value| json!({ "materials": [m], "nodes": [{ "translation": [0, 1e39, 0] }] });
        let ok =
            doc(json!({ "pbrMetallicRoughness": { "baseColorFactor": [1, 0.5, 0, 1] }, "alphaCutoff": 0.5 }));
        assert!(check_material(&ok, 0).is_ok());
        for (m, want) in [
            (json!({ "pbrMetallicRoughness": { "baseColorFactor": [1, 2, 0, 1] } }), "/materials/0/pbrMetallicRoughness/baseColorFactor/1: 2 is not in [0, 1]"),
            (json!({ "emissiveFactor": [0, -1, 0] }), "/materials/0/emissiveFactor/1: -1 is not in [0, 1]"),
            (json!({ "alphaCutoff": -0.5 }), "/materials/0/alphaCutoff: -0.5 is not in [0, "),
            (json!({ "extensions": { "KHR_materials_emissive_strength": { "emissiveStrength": 1e40 } } }), "emissiveStrength: 1e+40 is not a finite number"),
            (json!({ "emissiveTexture": { "index": 0, "extensions": { "KHR_texture_transform": { "scale": [1, 1e39] } } } }), "/materials/0/emissiveTexture/extensions/KHR_texture_transform/scale/1: 1e+39 is not a finite number"),
        ] {
            let e = check_material(&doc(m.clone()), 0).unwrap_err();
            assert!(e.starts_with(want) || e.contains(want), "{m}: {e}");
        }
        let e = check_node(&doc(json!({})), 0).unwrap_err();
        assert_eq!(e, "/nodes/0/translation/1: 1e+39 is not a finite number");
        let e = check_node(&json!({ "nodes": [{ "rotation": [0, 0, 0, 0] }] }), 0).unwrap_err();
        assert_eq!(e, "/nodes/0/rotation: [0,0,0,0] has length 0.000000, not a unit quaternion");
        assert!(check_node(&json!({ "nodes": [{ "rotation": [0, 0.6, 0, 0.8] }] }), 0).is_ok());
        let camera = |p: Value| check_camera(&json!({ "cameras": [{ "perspective": p }] }), 0);
        assert!(camera(json!({ "yfov": 0.8, "znear": 0.1, "zfar": 100 })).is_ok());
        assert!(camera(json!({ "yfov": 0.8, "znear": 0.1 })).is_ok());
        for (p, want) in [
            (json!({ "yfov": 0, "znear": 0.1 }), "/cameras/0/perspective/yfov: 0 is not in (0, 3.14159"),
            (json!({ "yfov": 4, "znear": 0.1 }), "/cameras/0/perspective/yfov: 4 is not in (0, 3.14159"),
            (
                json!({ "yfov": 1, "znear": -1 }),
                "/cameras/0/perspective/znear: -1 is not a finite number > 0",
            ),
            (
                json!({ "yfov": 1, "znear": 1, "zfar": 0.5 }),
                "/cameras/0/perspective/zfar: 0.5 is not above znear (1)",
            ),
            (
                json!({ "yfov": 1, "znear": 1, "aspectRatio": 1e39 }),
                "aspectRatio: 1e+39 is not a finite number > 0",
            ),
        ] {
            let e = camera(p.clone()).unwrap_err();
            assert!(e.starts_with(want) || e.contains(want), "{p}: {e}");
        }
    }
}
