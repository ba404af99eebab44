//! Lights beyond KHR_lights_punctual, from lumel's extras: a punctual light's
//! `extras.lumel_radius` (soft shadows), a node's `extras.lumel_baked_light` (a punctual light
//! whose light is in the lightmaps) and a node's `extras.lumel_area_light`
//! (`{"type": "rect", "width", "height"}` or `{"type": "disk", "radius"}`, with `color` and
//! `luminance` in cd/m²), emitting along the node's −Z, a rectangle's width along its +X.

use glam::{Mat4, Vec3};
use lumel_scene::{Light, LightKind};
use serde_json::Value;

/// Checks the numbers of KHR light `index` against the extension's ranges: intensity finite
/// and ≥ 0, colour channels in [0, 1], range finite and > 0, spot cones 0 ≤ inner < outer ≤
/// π/2. The error names the JSON pointer, the value and the range.
pub fn check_punctual(json: &Value, index: usize) -> Result<(), String> {
    let at = format!("/extensions/KHR_lights_punctual/lights/{index}");
    let light = &json["extensions"]["KHR_lights_punctual"]["lights"][index];
    let number = |v: &Value, key: &str| -> Result<Option<f64>, String> {
        match v {
            Value::Null => Ok(None),
            v => match v.as_f64().filter(|x| (*x as f32).is_finite()) {
                Some(x) => Ok(Some(x)),
                None => Err(format!("{at}/{key}: {v} is not a finite number")),
            },
        }
    };
    if let Some(x) = number(&light["intensity"], "intensity")?.filter(|x| *x < 0.0) {
        return Err(format!("{at}/intensity: {x} is negative (expected ≥ 0 candela or lux)"));
    }
    if let Some(x) = number(&light["range"], "range")?.filter(|x| *x <= 0.0) {
        return Err(format!("{at}/range: {x} is not > 0 metres"));
    }
    if let Some(c) = light["color"].as_array() {
        for (k, v) in c.iter().enumerate() {
            let key = format!("color/{k}");
            if number(v, &key)?.is_none_or(|x| !(0.0..=1.0).contains(&x)) {
                return Err(format!("{at}/{key}: {v} is not in [0, 1]"));
            }
        }
    }
    let spot = &light["spot"];
    let inner = number(&spot["innerConeAngle"], "spot/innerConeAngle")?.unwrap_or(0.0);
    let outer =
        number(&spot["outerConeAngle"], "spot/outerConeAngle")?.unwrap_or(std::f64::consts::FRAC_PI_4);
    let widest = std::f64::consts::FRAC_PI_2 + super::values::CONE_ROUNDING;
    if spot.is_object() && !(0.0 <= inner && inner < outer && outer <= widest) {
        return Err(format!(
            "{at}/spot: innerConeAngle {inner} and outerConeAngle {outer} are not 0 ≤ inner < outer ≤ π/2"
        ));
    }
    Ok(())
}

/// `extras.lumel_radius` of KHR light `index`: metres, or radians for a directional light.
pub fn punctual_radius(json: &Value, index: usize) -> Result<f32, String> {
    let v = &json["extensions"]["KHR_lights_punctual"]["lights"][index]["extras"]["lumel_radius"];
    let at = format!("/extensions/KHR_lights_punctual/lights/{index}/extras/lumel_radius");
    Ok(super::values::read(v, &at, &super::values::NON_NEGATIVE)?.unwrap_or(0.0))
}

/// `extras.lumel_shadowmask_channel` of KHR light `index`: the shadowmask channel (0..4) of a
/// runtime light of mixed lighting, `None` for a light that is not one.
/// Also `Some` (channel 0, until a bake assigns one) for a light marked `extras.lumel_runtime:
/// true` on the light or on its node `node`: one `--bake indirect` leaves to the runtime.
pub fn shadowmask_channel(json: &Value, index: usize, node: usize) -> Result<Option<u8>, String> {
    let extras = &json["extensions"]["KHR_lights_punctual"]["lights"][index]["extras"];
    let v = &extras["lumel_shadowmask_channel"];
    let marked = |e: &Value, what: &str| match &e["lumel_runtime"] {
        Value::Null => Ok(false),
        Value::Bool(b) => Ok(*b),
        other => Err(format!("{what} extras.lumel_runtime {other} is not true or false")),
    };
    let marked = marked(extras, &format!("light {index}"))?
        | marked(&json["nodes"][node]["extras"], &format!("node {node}"))?;
    match v {
        Value::Null => Ok(marked.then_some(0)),
        _ => match v.as_u64() {
            Some(c) if c < 4 => Ok(Some(c as u8)),
            _ => Err(format!("light {index} extras.lumel_shadowmask_channel {v} is not 0, 1, 2 or 3")),
        },
    }
}

/// The area light of node `index`, if its extras declare one.
pub fn area_light(json: &Value, index: usize, name: &str, world: Mat4) -> Result<Option<Light>, String> {
    let a = &json["nodes"][index]["extras"]["lumel_area_light"];
    if a.is_null() {
        return Ok(None);
    }
    let what = format!("/nodes/{index}/extras/lumel_area_light");
    // Sizes and luminance: finite and ≥ 0 (a size of 0 is a point).
    let num = |key: &str| -> Result<f32, String> {
        let at = format!("{what}/{key}");
        let x = super::values::read(&a[key], &at, &super::values::NON_NEGATIVE)?;
        x.ok_or_else(|| format!("{at}: null is not a finite number ≥ 0"))
    };
    let x = world.transform_vector3(Vec3::X);
    let y = world.transform_vector3(Vec3::Y);
    let kind = match a["type"].as_str() {
        Some("rect") => LightKind::Rect {
            width: num("width")? * x.length(),
            height: num("height")? * y.length(),
            right: x.normalize_or(Vec3::X),
        },
        Some("disk") => LightKind::Disk { radius: num("radius")? * x.length() },
        other => return Err(format!("{what}/type: {other:?} is not \"rect\" or \"disk\"")),
    };
    let color = color(&a["color"], &what)?;
    Ok(Some(Light {
        name: name.to_string(),
        kind,
        color,
        intensity: num("luminance")?,
        position: world.w_axis.truncate(),
        direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
        ..Default::default()
    }))
}

/// The light of node `index` whose light is baked, if its extras carry one
/// (`extras.lumel_baked_light`: a KHR_lights_punctual light object, written by lumel's export so
/// viewers do not light the scene twice).
pub fn baked_light(json: &Value, index: usize, name: &str, world: Mat4) -> Result<Option<Light>, String> {
    let l = &json["nodes"][index]["extras"][crate::gltf::export::BAKED_LIGHT];
    if l.is_null() {
        return Ok(None);
    }
    let what = format!("/nodes/{index}/extras/{}", crate::gltf::export::BAKED_LIGHT);
    let num = |v: &Value, key: &str| positive(v).ok_or_else(|| format!("{what}/{key}: {v} is not in [0, ∞)"));
    let kind = match l["type"].as_str() {
        Some("point") => LightKind::Point,
        Some("directional") => LightKind::Directional,
        Some("spot") => {
            let spot = &l["spot"];
            let inner = if spot["innerConeAngle"].is_null() {
                0.0
            } else {
                num(&spot["innerConeAngle"], "spot/innerConeAngle")?
            };
            let outer = if spot["outerConeAngle"].is_null() {
                std::f32::consts::FRAC_PI_4
            } else {
                num(&spot["outerConeAngle"], "spot/outerConeAngle")?
            };
            let outer = outer.min(super::values::MAX_OUTER_CONE);
            LightKind::Spot { inner_cone: inner.min(outer), outer_cone: outer }
        }
        other => return Err(format!("{what}/type: {other:?} is not \"point\", \"spot\" or \"directional\"")),
    };
    let color = color(&l["color"], &what)?;
    let intensity = if l["intensity"].is_null() { 1.0 } else { num(&l["intensity"], "intensity")? };
    let range = if l["range"].is_null() { None } else { Some(num(&l["range"], "range")?) };
    let radius = &l["extras"]["lumel_radius"];
    let radius = if radius.is_null() { 0.0 } else { num(radius, "extras/lumel_radius")? };
    Ok(Some(Light {
        name: l["name"].as_str().unwrap_or(name).to_string(),
        kind,
        color,
        intensity,
        range,
        position: world.w_axis.truncate(),
        direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
        radius,
        ..Default::default()
    }))
}

/// A light's `color`: white when absent, else three non-negative numbers.
fn color(v: &Value, what: &str) -> Result<Vec3, String> {
    let at = format!("{what}/color");
    let c = super::values::read_array::<3>(v, &at, &super::values::NON_NEGATIVE, "three numbers ≥ 0")?;
    Ok(c.map_or(Vec3::ONE, Vec3::from))
}

/// `v` as a finite f32 ≥ 0 (one beyond f32, `1e39`, is not finite).
fn positive(v: &Value) -> Option<f32> {
    v.as_f64().map(|x| x as f32).filter(|x| x.is_finite() && *x >= 0.0)
}
