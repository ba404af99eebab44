//! lumel's glTF `extras`: on materials `lumel_directional_lightmap` (bool),
//! `lumel_reflectivity` (Schlick F0, 0..=1) and `lumel_normal_scroll` ([[u, v], [u, v]], UV
//! units a second); on the scene `lumel_motions` ([{ "mesh", "pivot", "axis", "period" }]).
//! Readers name the material or scene and the key of a bad value.

use crate::model::{Material, Motion};
use glam::{Vec2, Vec3};
use serde_json::{json, Map, Value};

/// The material extras lumel reads.
#[derive(Debug, Default)]
pub struct MaterialExtras {
    pub directional_lightmap: bool,
    pub reflectivity: f32,
    pub normal_scroll: Option<[Vec2; 2]>,
}

/// The extras of `m` worth writing (empty when all are defaults).
pub fn material(m: &Material) -> Map<String, Value> {
    let mut o = Map::new();
    if m.directional_lightmap {
        o.insert("lumel_directional_lightmap".into(), json!(true));
    }
    if m.reflectivity > 0.0 {
        o.insert("lumel_reflectivity".into(), json!(m.reflectivity));
    }
    if let Some([a, b]) = m.normal_scroll {
        o.insert("lumel_normal_scroll".into(), json!([a.to_array(), b.to_array()]));
    }
    o
}

fn numbers<const N: usize>(v: &Value) -> Option<[f32; N]> {
    let a = v.as_array().filter(|a| a.len() == N)?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x.as_f64().filter(|x| x.is_finite())? as f32;
    }
    Some(out)
}

/// Material `index`'s extras from the document's JSON.
pub fn read_material(json: &Value, index: usize) -> Result<MaterialExtras, String> {
    let e = &json["materials"][index]["extras"];
    let what = |key: &str| format!("material {index} extras.{key}");
    let mut out = MaterialExtras::default();
    match &e["lumel_directional_lightmap"] {
        Value::Null => {}
        Value::Bool(b) => out.directional_lightmap = *b,
        v => return Err(format!("{} {v} is not true or false", what("lumel_directional_lightmap"))),
    }
    match &e["lumel_reflectivity"] {
        Value::Null => {}
        v => {
            out.reflectivity = v
                .as_f64()
                .filter(|r| (0.0..=1.0).contains(r))
                .ok_or_else(|| format!("{} {v} is not a number in 0..=1", what("lumel_reflectivity")))?
                as f32
        }
    }
    match &e["lumel_normal_scroll"] {
        Value::Null => {}
        v => {
            let pair = v
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some([numbers::<2>(&a[0])?, numbers(&a[1])?]));
            let [a, b] = pair
                .ok_or_else(|| format!("{} {v} is not two [u, v] velocities", what("lumel_normal_scroll")))?;
            out.normal_scroll = Some([Vec2::from(a), Vec2::from(b)]);
        }
    }
    Ok(out)
}

/// The scene extras value for `motions` (`None` when there are none).
pub fn motions(motions: &[Motion]) -> Option<Value> {
    (!motions.is_empty()).then(|| {
        Value::Array(
            motions
                .iter()
                .map(|m| {
                    json!({ "mesh": m.mesh, "pivot": m.pivot.to_array(), "axis": m.axis.to_array(), "period": m.period })
                })
                .collect(),
        )
    })
}

/// Scene `index`'s `lumel_motions`.
pub fn read_motions(json: &Value, index: usize) -> Result<Vec<Motion>, String> {
    let v = &json["scenes"][index]["extras"]["lumel_motions"];
    if v.is_null() {
        return Ok(Vec::new());
    }
    let what = format!("scene {index} extras.lumel_motions");
    let list = v.as_array().ok_or_else(|| format!("{what} is not a list"))?;
    list.iter()
        .enumerate()
        .map(|(i, m)| {
            let bad = |key: &str, want: &str| format!("{what}[{i}].{key} {} is not {want}", m[key]);
            let mesh = m["mesh"].as_str().ok_or_else(|| bad("mesh", "a mesh name"))?.to_string();
            let pivot = numbers::<3>(&m["pivot"]).ok_or_else(|| bad("pivot", "three numbers"))?;
            let axis = numbers::<3>(&m["axis"])
                .map(Vec3::from)
                .filter(|a| a.length() > 1e-6)
                .ok_or_else(|| bad("axis", "a non-zero direction"))?;
            let period = m["period"]
                .as_f64()
                .filter(|p| p.is_finite() && *p != 0.0)
                .ok_or_else(|| bad("period", "a non-zero number of seconds"))?;
            Ok(Motion { mesh, pivot: Vec3::from(pivot), axis: axis.normalize(), period: period as f32 })
        })
        .collect()
}
