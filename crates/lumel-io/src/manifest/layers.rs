//! A manifest's material layers: their operation, stage, factor, mask and textures.

use super::numbers::{FINITE, NON_NEGATIVE};
use super::raw::{MaskTable, RawLayer, RawMask};
use super::reader::{Reader, BUILTIN_TEXTURE_SIZE};
use crate::gltf::layers::MASK_SOURCES;
use crate::Result;
use glam::{Vec2, Vec3, Vec4};
use lumel_builtin::weathering;
use lumel_scene::{
    LayerMask, LayerOp, LayerStage, MaskSource, MaterialLayer, Texture, TextureRef, UvTransform,
};
use std::collections::HashMap;
use std::path::Path;
use toml::Spanned;

/// The manifest's textures so far.
#[derive(Default)]
pub(super) struct Loaded {
    pub(super) textures: Vec<Texture>,
    /// (source, sRGB) → index in `textures`.
    cache: HashMap<(String, bool), usize>,
}

impl Reader<'_> {
    /// Layer `key` (`materials[i].layers[k]`): its numbers finite, a height band's falloff ≥ 0.
    pub(super) fn layer(
        &self,
        key: &str,
        s: &Spanned<RawLayer>,
        textures: &mut Loaded,
    ) -> Result<MaterialLayer> {
        let l = s.get_ref();
        let op = LayerOp::from_name(l.op.get_ref()).ok_or_else(|| {
            let names: Vec<&str> = LayerOp::ALL.iter().map(|o| o.name()).collect();
            self.at(
                &l.op,
                &format!("unknown operation \"{}\" (expected {})", l.op.get_ref(), names.join(", ")),
            )
        })?;
        let stage = match &l.stage {
            None => LayerStage::Surface,
            Some(st) => LayerStage::from_name(st.get_ref()).ok_or_else(|| {
                self.at(st, &format!("unknown stage \"{}\" (expected surface or lit)", st.get_ref()))
            })?,
        };
        let factor = match &l.factor {
            None => Vec4::ONE,
            Some(f) => {
                let [r, g, b, a] = match *f.get_ref().as_slice() {
                    [r, g, b] => [r, g, b, 1.0],
                    [r, g, b, a] => [r, g, b, a],
                    _ => return Err(self.at(f, &format!("{key}.factor is not 3 or 4 finite numbers"))),
                };
                Vec4::from(self.numbers(f.span(), &format!("{key}.factor"), [r, g, b, a], FINITE)?)
            }
        };
        let strength = self.spanned(&l.strength, &format!("{key}.strength"), FINITE)?.unwrap_or(1.0);
        let binding = Binding {
            tex_coord: &l.tex_coord,
            scale: l.uv_scale,
            offset: l.uv_offset,
            rotation: l.uv_rotation,
        };
        let texture = match &l.texture {
            Some(t) => Some(self.texture_ref(key, t, &binding, true, textures)?),
            None => None,
        };
        let mask = match &l.mask {
            None => LayerMask::default(),
            Some(m) => self.mask(&format!("{key}.mask"), m, textures)?,
        };
        Ok(MaterialLayer { op, texture, factor, mask, strength, stage })
    }

    fn mask(&self, key: &str, s: &Spanned<RawMask>, textures: &mut Loaded) -> Result<LayerMask> {
        let (source, t) = match s.get_ref() {
            RawMask::Name(n) => (n.as_str(), None),
            RawMask::Table(t) => (t.source.get_ref().as_str(), Some(t.as_ref())),
        };
        let channel = |t: Option<&MaskTable>| -> Result<u8> {
            let c = t
                .and_then(|t| t.channel.as_ref())
                .ok_or_else(|| self.at(s, &format!("{source} mask needs a channel")))?;
            match *c.get_ref() {
                c @ 0..=3 => Ok(c),
                other => Err(self.at(c, &format!("channel {other} is not 0, 1, 2 or 3"))),
            }
        };
        let source = match source {
            "one" => MaskSource::One,
            "layer-alpha" => MaskSource::LayerAlpha,
            "ao" => MaskSource::Ao,
            "vertex-color" => MaskSource::VertexColor { channel: channel(t)? },
            "texture" => {
                let Some((m, tt)) = t.and_then(|m| Some((m, m.texture.as_ref()?))) else {
                    return Err(self.at(s, "texture mask needs a texture"));
                };
                let binding = Binding {
                    tex_coord: &m.tex_coord,
                    scale: m.uv_scale,
                    offset: m.uv_offset,
                    rotation: m.uv_rotation,
                };
                let texture = self.texture_ref(key, tt, &binding, false, textures)?;
                MaskSource::Texture { texture, channel: channel(t)? }
            }
            "height-band" => {
                let m = t.ok_or_else(|| self.at(s, "height-band mask needs min and max"))?;
                let axis = match &m.axis {
                    None => Vec3::Y,
                    Some(a) => {
                        let v = Vec3::from_array(*a.get_ref());
                        v.is_finite()
                            .then(|| v.try_normalize())
                            .flatten()
                            .ok_or_else(|| self.at(a, "axis is zero or not finite"))?
                    }
                };
                let (Some(min), Some(max)) = (m.min, m.max) else {
                    return Err(self.at(s, "height-band mask needs min and max"));
                };
                let span = s.span();
                let min = self.number(span.clone(), &format!("{key}.min"), min, FINITE)?;
                let max = self.number(span.clone(), &format!("{key}.max"), max, FINITE)?;
                let falloff = m.falloff.unwrap_or(0.0);
                let falloff = self.number(span, &format!("{key}.falloff"), falloff, NON_NEGATIVE)?;
                if min > max {
                    let msg = format!("{key}: height-band needs min ≤ max (min {min}, max {max})");
                    return Err(self.at(s, &msg));
                }
                MaskSource::HeightBand { axis, min, max, falloff }
            }
            other => {
                let msg = format!("unknown mask source \"{other}\" (expected {})", MASK_SOURCES.join(", "));
                return Err(match t {
                    Some(t) => self.at(&t.source, &msg),
                    None => self.at(s, &msg),
                });
            }
        };
        Ok(LayerMask { source, invert: t.is_some_and(|t| t.invert) })
    }

    fn texture_ref(
        &self,
        key: &str,
        name: &Spanned<String>,
        b: &Binding,
        srgb: bool,
        textures: &mut Loaded,
    ) -> Result<TextureRef> {
        let texture = self.texture(name, srgb, textures)?;
        let tex_coord = match b.tex_coord {
            None => 0,
            Some(c) if *c.get_ref() <= 1 => *c.get_ref(),
            Some(c) => return Err(self.at(c, &format!("tex_coord {} is not 0 or 1", c.get_ref()))),
        };
        let at = name.span();
        let transform = UvTransform {
            offset: self
                .within(&at, &format!("{key}.uv_offset"), b.offset, FINITE)?
                .map_or(Vec2::ZERO, Vec2::from),
            rotation: self.scalar(&at, &format!("{key}.uv_rotation"), b.rotation, FINITE)?.unwrap_or(0.0),
            scale: self
                .within(&at, &format!("{key}.uv_scale"), b.scale, FINITE)?
                .map_or(Vec2::ONE, Vec2::from),
        };
        Ok(TextureRef { texture, tex_coord, transform })
    }

    /// Index of a texture in `textures`, loaded once per file (or built-in) and colour space.
    pub(super) fn texture(&self, name: &Spanned<String>, srgb: bool, loaded: &mut Loaded) -> Result<usize> {
        let spec = name.get_ref();
        let key = match spec.strip_prefix("builtin:") {
            Some(_) => spec.clone(),
            None => self.dir.join(spec).to_string_lossy().into_owned(),
        };
        if let Some(&i) = loaded.cache.get(&(key.clone(), srgb)) {
            return Ok(i);
        }
        let mut texture = match spec.strip_prefix("builtin:") {
            Some(b) => weathering::texture(b, BUILTIN_TEXTURE_SIZE).ok_or_else(|| {
                self.at(
                    name,
                    &format!(
                        "unknown built-in texture \"{b}\" (available: {})",
                        weathering::TEXTURES.join(", ")
                    ),
                )
            })?,
            None => {
                let img = (self.sandbox.read(self.dir, spec, spec))
                    .and_then(|b| self.sandbox.decode_image(&b))
                    .map_err(|e| self.at(name, &format!("texture \"{spec}\": {e}")))?;
                let rgba = img.to_rgba8();
                let stem = Path::new(spec)
                    .file_stem()
                    .map_or_else(|| spec.clone(), |s| s.to_string_lossy().into_owned());
                Texture {
                    name: stem,
                    width: rgba.width(),
                    height: rgba.height(),
                    srgb,
                    rgba8: rgba.into_raw(),
                }
            }
        };
        // A built-in's bytes are sRGB-encoded colour; as a mask they are read as they are.
        texture.srgb = srgb;
        loaded.textures.push(texture);
        loaded.cache.insert((key, srgb), loaded.textures.len() - 1);
        Ok(loaded.textures.len() - 1)
    }
}

struct Binding<'a> {
    tex_coord: &'a Option<Spanned<u32>>,
    scale: Option<[f32; 2]>,
    offset: Option<[f32; 2]>,
    rotation: Option<f32>,
}
