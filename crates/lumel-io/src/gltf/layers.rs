//! The `LUMEL_material_layers` glTF material extension (docs/LUMEL_material_layers.md):
//! `{ "layers": [ { "op", "texture", "factor", "mask", "strength", "stage" } ] }`, textures as
//! glTF textureInfo objects (`index`, `texCoord`, KHR_texture_transform).

use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{
    LayerMask, LayerOp, LayerStage, MaskSource, MaterialLayer, TextureRef, UvTransform, MAX_LAYERS,
};
use serde_json::{json, Map, Value};

/// The extension's name.
pub const EXTENSION: &str = "LUMEL_material_layers";

/// The mask source names, as [`MaskSource::name`] gives them.
pub const MASK_SOURCES: [&str; 6] = ["one", "layer-alpha", "texture", "vertex-color", "ao", "height-band"];

/// The extension object for `layers`; `texture_info` gives the textureInfo of a texture.
pub(crate) fn to_json(
    layers: &[MaterialLayer],
    texture_info: &mut dyn FnMut(&TextureRef) -> gltf::json::texture::Info,
) -> Value {
    let list: Vec<Value> = layers
        .iter()
        .map(|l| {
            let mut o = json!({
                "op": l.op.name(),
                "factor": l.factor.to_array(),
                "strength": l.strength,
                "stage": l.stage.name(),
            });
            if let Some(t) = &l.texture {
                o["texture"] = json!(texture_info(t));
            }
            let mut mask = json!({ "source": l.mask.source.name() });
            if l.mask.invert {
                mask["invert"] = json!(true);
            }
            match &l.mask.source {
                MaskSource::Texture { texture, channel } => {
                    mask["texture"] = json!(texture_info(texture));
                    mask["channel"] = json!(channel);
                }
                MaskSource::VertexColor { channel } => mask["channel"] = json!(channel),
                MaskSource::HeightBand { axis, min, max, falloff } => {
                    mask["axis"] = json!(axis.to_array());
                    mask["min"] = json!(min);
                    mask["max"] = json!(max);
                    mask["falloff"] = json!(falloff);
                }
                MaskSource::One | MaskSource::LayerAlpha | MaskSource::Ao => {}
            }
            o["mask"] = mask;
            o
        })
        .collect();
    json!({ "layers": list })
}

/// Reads the extension object. `texture(index, srgb)` turns a glTF texture index into a
/// scene texture (colour textures are sRGB, mask textures linear) or says why it cannot.
pub(crate) fn from_json(
    ext: &Value,
    texture: &mut dyn FnMut(usize, bool) -> Result<usize, String>,
) -> Result<Vec<MaterialLayer>, String> {
    let list = ext.get("layers").ok_or("has no \"layers\" array")?;
    let list = list.as_array().ok_or_else(|| format!("\"layers\" is {}, not an array", kind(list)))?;
    if list.len() > MAX_LAYERS {
        return Err(format!("has {} layers, more than the {MAX_LAYERS} allowed", list.len()));
    }
    let mut out = Vec::new();
    for (i, v) in list.iter().enumerate() {
        out.push(layer(v, texture).map_err(|e| format!("layer {i}: {e}"))?);
    }
    Ok(out)
}

fn layer(
    v: &Value,
    texture: &mut dyn FnMut(usize, bool) -> Result<usize, String>,
) -> Result<MaterialLayer, String> {
    let o = object(v, "the layer")?;
    let op = string(o, "op")?.ok_or("has no \"op\"")?;
    let op = LayerOp::from_name(op).ok_or_else(|| {
        let names: Vec<&str> = LayerOp::ALL.iter().map(|o| o.name()).collect();
        format!("unknown op \"{op}\" (expected one of {})", names.join(", "))
    })?;
    let stage = match string(o, "stage")? {
        None => LayerStage::Surface,
        Some(s) => LayerStage::from_name(s)
            .ok_or_else(|| format!("unknown stage \"{s}\" (expected surface or lit)"))?,
    };
    let factor = match o.get("factor") {
        None => Vec4::ONE,
        Some(f) => Vec4::from_array(numbers::<4>(f, "factor")?),
    };
    let strength = number(o, "strength")?.unwrap_or(1.0);
    let tex = match o.get("texture") {
        None => None,
        Some(t) => Some(texture_info(t, "texture", true, texture)?),
    };
    let mask = match o.get("mask") {
        None => LayerMask::default(),
        Some(m) => mask(m, texture)?,
    };
    Ok(MaterialLayer { op, texture: tex, factor, mask, strength, stage })
}

fn mask(
    v: &Value,
    texture: &mut dyn FnMut(usize, bool) -> Result<usize, String>,
) -> Result<LayerMask, String> {
    let o = object(v, "\"mask\"")?;
    let invert = match o.get("invert") {
        None => false,
        Some(b) => b.as_bool().ok_or_else(|| format!("mask \"invert\" is {}, not a boolean", kind(b)))?,
    };
    let channel = || -> Result<u8, String> {
        let c = o.get("channel").ok_or("mask has no \"channel\"")?;
        match c.as_u64() {
            Some(c @ 0..=3) => Ok(c as u8),
            _ => Err(format!("mask channel {c} is not 0, 1, 2 or 3")),
        }
    };
    let source = string(o, "source")?.unwrap_or("one");
    let source = match source {
        "one" => MaskSource::One,
        "layer-alpha" => MaskSource::LayerAlpha,
        "ao" => MaskSource::Ao,
        "vertex-color" => MaskSource::VertexColor { channel: channel()? },
        "texture" => {
            let t = o.get("texture").ok_or("texture mask has no \"texture\"")?;
            let texture = texture_info(t, "mask texture", false, texture)?;
            MaskSource::Texture { texture, channel: channel()? }
        }
        "height-band" => {
            let axis = o.get("axis").ok_or("height-band mask has no \"axis\"")?;
            let axis = Vec3::from_array(numbers::<3>(axis, "axis")?);
            let need = |k: &str| number(o, k)?.ok_or_else(|| format!("height-band mask has no \"{k}\""));
            let (min, max) = (need("min")?, need("max")?);
            let falloff = number(o, "falloff")?.unwrap_or(0.0);
            if falloff < 0.0 || min > max {
                let (a, b, c) = (min, max, falloff);
                return Err(format!(
                    "height-band mask needs min ≤ max and falloff ≥ 0 (min {a}, max {b}, falloff {c})"
                ));
            }
            MaskSource::HeightBand { axis, min, max, falloff }
        }
        other => {
            return Err(format!("unknown mask source \"{other}\" (expected {})", MASK_SOURCES.join(", ")))
        }
    };
    Ok(LayerMask { source, invert })
}

/// A textureInfo: `index`, `texCoord`, KHR_texture_transform (whose texCoord wins).
fn texture_info(
    v: &Value,
    what: &str,
    srgb: bool,
    texture: &mut dyn FnMut(usize, bool) -> Result<usize, String>,
) -> Result<TextureRef, String> {
    let o = object(v, what)?;
    let index = o.get("index").ok_or_else(|| format!("{what} has no \"index\""))?;
    let index = index.as_u64().ok_or_else(|| format!("{what} index {index} is not a texture index"))?;
    let index = texture(index as usize, srgb).map_err(|e| format!("{what}: {e}"))?;
    let mut tex_coord = tex_coord(o.get("texCoord"), what)?;
    let mut transform = UvTransform::default();
    if let Some(tt) = o.get("extensions").and_then(|e| e.get("KHR_texture_transform")) {
        let tt = object(tt, "KHR_texture_transform")?;
        if let Some(v) = tt.get("offset") {
            transform.offset = Vec2::from_array(numbers::<2>(v, "offset")?);
        }
        if let Some(v) = tt.get("scale") {
            transform.scale = Vec2::from_array(numbers::<2>(v, "scale")?);
        }
        transform.rotation = number(tt, "rotation")?.unwrap_or(0.0);
        if tt.contains_key("texCoord") {
            tex_coord = self::tex_coord(tt.get("texCoord"), what)?;
        }
    }
    Ok(TextureRef { texture: index, tex_coord, transform })
}

fn tex_coord(v: Option<&Value>, what: &str) -> Result<u32, String> {
    match v {
        None => Ok(0),
        Some(v) => match v.as_u64() {
            Some(c @ 0..=1) => Ok(c as u32),
            _ => Err(format!("{what} texCoord {v} is not 0 or 1")),
        },
    }
}

fn object<'v>(v: &'v Value, what: &str) -> Result<&'v Map<String, Value>, String> {
    v.as_object().ok_or_else(|| format!("{what} is {}, not an object", kind(v)))
}

fn string<'v>(o: &'v Map<String, Value>, key: &str) -> Result<Option<&'v str>, String> {
    match o.get(key) {
        None => Ok(None),
        Some(v) => v.as_str().map(Some).ok_or_else(|| format!("\"{key}\" is {}, not a string", kind(v))),
    }
}

/// A finite number that fits an f32.
fn number(o: &Map<String, Value>, key: &str) -> Result<Option<f32>, String> {
    match o.get(key) {
        None => Ok(None),
        Some(v) => match v.as_f64().map(|x| x as f32) {
            Some(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(format!("\"{key}\" is {v}, not a finite number")),
        },
    }
}

fn numbers<const N: usize>(v: &Value, key: &str) -> Result<[f32; N], String> {
    let bad = || format!("\"{key}\" is {v}, not an array of {N} finite numbers");
    let a = v.as_array().filter(|a| a.len() == N).ok_or_else(bad)?;
    let mut out = [0.0; N];
    for (o, x) in out.iter_mut().zip(a) {
        *o = x.as_f64().map(|x| x as f32).filter(|x| x.is_finite()).ok_or_else(bad)?;
    }
    Ok(out)
}

fn kind(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}
