//! lumel's glTF `extras`: on materials `lumel_directional_lightmap` (bool),
//! `lumel_reflectivity` (Schlick F0, 0..=1) and `lumel_normal_scroll` ([[u, v], [u, v]], UV
//! units a second); on the scene `lumel_motions` ([{ "mesh", "pivot", "axis", "period" }]) and
//! `lumel_billboards` (docs/billboards.md).
//! Readers name the material or scene and the key of a bad value.

use crate::gltf::import::values::{read, read_array, ANY, NON_NEGATIVE, UNIT};
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{BillboardBlend, BillboardInstance, BillboardSet, Orientation, PlayMode};
use lumel_scene::{Material, Motion};
use serde_json::{json, Map, Value};

/// A bad value among lumel's glTF extras: the message names the material, scene or node, the
/// key and what it should be, but no file.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct ExtrasError(pub String);

impl From<String> for ExtrasError {
    fn from(message: String) -> Self {
        ExtrasError(message)
    }
}

/// The material extras lumel reads.
#[derive(Debug, Default)]
pub struct MaterialExtras {
    /// `lumel_directional_lightmap` ([`Material::directional_lightmap`]).
    pub directional_lightmap: bool,
    /// `lumel_reflectivity` ([`Material::reflectivity`]).
    pub reflectivity: f32,
    /// `lumel_normal_scroll` ([`Material::normal_scroll`]).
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

/// Material `index`'s extras from the document's JSON.
pub fn read_material(json: &Value, index: usize) -> Result<MaterialExtras, ExtrasError> {
    let e = &json["materials"][index]["extras"];
    let what = |key: &str| format!("/materials/{index}/extras/{key}");
    let mut out = MaterialExtras::default();
    match &e["lumel_directional_lightmap"] {
        Value::Null => {}
        Value::Bool(b) => out.directional_lightmap = *b,
        v => return Err(format!("{} {v} is not true or false", what("lumel_directional_lightmap")).into()),
    }
    if let Some(r) = read(&e["lumel_reflectivity"], &what("lumel_reflectivity"), &UNIT)? {
        out.reflectivity = r;
    }
    match &e["lumel_normal_scroll"] {
        Value::Null => {}
        v => {
            let at = what("lumel_normal_scroll");
            let pair = v.as_array().filter(|a| a.len() == 2);
            let pair = pair.ok_or_else(|| format!("{at}: {v} is not two [u, v] velocities"))?;
            let mut uv = [Vec2::ZERO; 2];
            for (k, (o, x)) in uv.iter_mut().zip(pair).enumerate() {
                let a = read_array::<2>(x, &format!("{at}/{k}"), &ANY, "a [u, v] velocity")?;
                *o = Vec2::from(a.ok_or_else(|| format!("{at}/{k}: null is not a [u, v] velocity"))?);
            }
            out.normal_scroll = Some(uv);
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
pub fn read_motions(json: &Value, index: usize) -> Result<Vec<Motion>, ExtrasError> {
    let v = &json["scenes"][index]["extras"]["lumel_motions"];
    if v.is_null() {
        return Ok(Vec::new());
    }
    let what = format!("/scenes/{index}/extras/lumel_motions");
    let list = v.as_array().ok_or_else(|| format!("{what}: {v} is not a list"))?;
    list.iter()
        .enumerate()
        .map(|(i, m)| {
            let at = |key: &str| format!("{what}/{i}/{key}");
            let bad = |key: &str, want: &str| format!("{}: {} is not {want}", at(key), m[key]);
            let mesh = m["mesh"].as_str().ok_or_else(|| bad("mesh", "a mesh name"))?.to_string();
            let three = |key: &str| {
                read_array::<3>(&m[key], &at(key), &ANY, "three numbers")?
                    .ok_or_else(|| bad(key, "three numbers"))
            };
            let pivot = three("pivot")?;
            let axis = Vec3::from(three("axis")?);
            if axis.length() <= 1e-6 {
                return Err(bad("axis", "a non-zero direction").into());
            }
            let period = read(&m["period"], &at("period"), &ANY)?
                .filter(|p| *p != 0.0)
                .ok_or_else(|| bad("period", "a non-zero number of seconds"))?;
            Ok(Motion { mesh, pivot: Vec3::from(pivot), axis: axis.normalize(), period })
        })
        .collect()
}

fn blend_json(b: BillboardBlend) -> Value {
    match b {
        BillboardBlend::AlphaTest(c) => json!({ "mode": "alpha-test", "cutoff": c }),
        other => json!({ "mode": other.name() }),
    }
}

/// The scene extras value for `sets` (`None` when there are none). The sheet is a glTF
/// texture index: scene textures are written as textures 0..n in order.
pub fn billboards(sets: &[BillboardSet]) -> Option<Value> {
    (!sets.is_empty()).then(|| {
        Value::Array(
            sets.iter()
                .map(|s| {
                    let orientation = match s.orientation {
                        Orientation::Spherical => json!("spherical"),
                        Orientation::Cylindrical(a) => json!({ "cylindrical": a.to_array() }),
                    };
                    let instances: Vec<Value> = s
                        .instances
                        .iter()
                        .map(|b| {
                            let mut v = json!([
                                b.position.x,
                                b.position.y,
                                b.position.z,
                                b.size.x,
                                b.size.y,
                                b.rotation,
                                b.start
                            ]);
                            if let (Some(l), Value::Array(a)) = (b.light, &mut v) {
                                a.extend(l.to_array().map(|c| json!(c)));
                            }
                            v
                        })
                        .collect();
                    json!({
                        "name": s.name, "sheet": s.sheet, "cols": s.cols, "rows": s.rows, "frames": s.frames,
                        "fps": s.fps, "play": s.play.name(), "blend_frames": s.blend_frames,
                        "orientation": orientation, "blend": blend_json(s.blend), "tint": s.tint.to_array(),
                        "lit": s.lit, "intensity": s.intensity, "soft_distance": s.soft_distance,
                        "cast_shadows": s.cast_shadows, "instances": instances,
                    })
                })
                .collect(),
        )
    })
}

/// Scene `index`'s `lumel_billboards`: sets whose instances are
/// `[x, y, z, width, height, rotation, start]` plus the baked light `[r, g, b]` when baked.
/// `sheet` is left as the glTF texture index (the importer maps and checks it).
pub fn read_billboards(json: &Value, index: usize) -> Result<Vec<BillboardSet>, ExtrasError> {
    let v = &json["scenes"][index]["extras"]["lumel_billboards"];
    if v.is_null() {
        return Ok(Vec::new());
    }
    let what = format!("/scenes/{index}/extras/lumel_billboards");
    let list = v.as_array().ok_or_else(|| format!("{what}: {v} is not a list"))?;
    list.iter()
        .enumerate()
        .map(|(i, s)| read_set(s, &format!("{what}/{i}")))
        .collect::<Result<_, _>>()
        .map_err(ExtrasError)
}

fn read_set(s: &Value, what: &str) -> Result<BillboardSet, String> {
    let bad = |key: &str, want: &str| format!("{what}/{key}: {} is not {want}", s[key]);
    let uint = |key: &str, default: u32| match &s[key] {
        Value::Null => Ok(default),
        v => v
            .as_u64()
            .filter(|n| *n <= u32::MAX as u64)
            .map(|n| n as u32)
            .ok_or_else(|| bad(key, "an integer")),
    };
    // fps, intensity and soft_distance: finite and ≥ 0.
    let num = |key: &str, default: f32| -> Result<f32, String> {
        Ok(read(&s[key], &format!("{what}/{key}"), &NON_NEGATIVE)?.unwrap_or(default))
    };
    let flag = |key: &str, default: bool| match &s[key] {
        Value::Null => Ok(default),
        v => v.as_bool().ok_or_else(|| bad(key, "true or false")),
    };
    let orientation = match &s["orientation"] {
        Value::Null => Orientation::Spherical,
        Value::String(o) if o == "spherical" => Orientation::Spherical,
        v => Orientation::Cylindrical(
            read_array::<3>(
                &v["cylindrical"],
                &format!("{what}/orientation/cylindrical"),
                &ANY,
                "[x, y, z]",
            )?
            .map(Vec3::from)
            .filter(|a| a.length() > 1e-6)
            .ok_or_else(|| bad("orientation", "\"spherical\" or {\"cylindrical\": [x, y, z]}"))?,
        ),
    };
    let blend = match s["blend"]["mode"].as_str() {
        None if s["blend"].is_null() => BillboardBlend::Alpha,
        Some("alpha-test") => BillboardBlend::AlphaTest(
            read(&s["blend"]["cutoff"], &format!("{what}/blend/cutoff"), &UNIT)?.unwrap_or(0.5),
        ),
        Some("alpha") => BillboardBlend::Alpha,
        Some("additive") => BillboardBlend::Additive,
        Some("premultiplied") => BillboardBlend::Premultiplied,
        _ => return Err(bad("blend", "{\"mode\": alpha-test | alpha | additive | premultiplied}")),
    };
    let play = match &s["play"] {
        Value::Null => PlayMode::Loop,
        v => {
            v.as_str().and_then(PlayMode::from_name).ok_or_else(|| bad("play", "loop, once or ping-pong"))?
        }
    };
    let tint = match &s["tint"] {
        Value::Null => Vec4::ONE,
        v => Vec4::from(
            read_array::<4>(v, &format!("{what}/tint"), &NON_NEGATIVE, "four numbers")?
                .ok_or_else(|| bad("tint", "four numbers"))?,
        ),
    };
    let list = s["instances"].as_array().ok_or_else(|| bad("instances", "a list"))?;
    let instances = list
        .iter()
        .enumerate()
        .map(|(k, b)| {
            let at = format!("{what}/instances/{k}");
            let a = b.as_array().filter(|a| a.len() == 7 || a.len() == 10).ok_or_else(|| {
                format!("{at}: {b} is not [x, y, z, width, height, rotation, start] (+ [r, g, b])")
            })?;
            let n = (a.iter().enumerate())
                .map(|(j, x)| {
                    let at = format!("{at}/{j}");
                    // The baked light (7..10) is radiance: ≥ 0.
                    let range = if j >= 7 { NON_NEGATIVE } else { ANY };
                    read(x, &at, &range)?.ok_or_else(|| format!("{at}: {x} is not a finite number"))
                })
                .collect::<Result<Vec<f32>, String>>()?;
            Ok(BillboardInstance {
                position: Vec3::new(n[0], n[1], n[2]),
                size: Vec2::new(n[3], n[4]),
                rotation: n[5],
                start: n[6],
                light: (n.len() == 10).then(|| Vec3::new(n[7], n[8], n[9])),
            })
        })
        .collect::<Result<Vec<_>, String>>()?;
    let set = BillboardSet {
        name: s["name"].as_str().unwrap_or("billboards").to_string(),
        sheet: s["sheet"].as_u64().ok_or_else(|| bad("sheet", "a texture index"))? as usize,
        cols: uint("cols", 1)?,
        rows: uint("rows", 1)?,
        frames: uint("frames", 1)?,
        fps: num("fps", 0.0)?,
        play,
        blend_frames: flag("blend_frames", false)?,
        orientation,
        blend,
        tint,
        lit: flag("lit", true)?,
        intensity: num("intensity", 1.0)?,
        soft_distance: num("soft_distance", 0.0)?,
        cast_shadows: flag("cast_shadows", false)?,
        instances,
    };
    set.validate(set.sheet + 1).map_err(|e| format!("{what}: {e}"))?;
    Ok(set)
}
