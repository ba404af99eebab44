//! Reading the raw TOML into checked values, each error at its line and column.

use super::contents::{AtlasLayout, BakeOverrides};
use super::numbers::{Legal, FINITE, NON_NEGATIVE, POSITIVE, UNIT};
use super::raw::{RawBake, RawLight};
use crate::fs::sandbox::Sandbox;
use crate::{Error, Result};
use glam::Vec3;
use lumel_scene::{Light, LightKind, Sky};
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

/// The texel sizes `[bake] texel_size` may give (metres), as glTF's `lumel_texel_size`.
const TEXEL_SIZE: Legal = Legal::between(1e-5, 1000.0, "in [1e-5, 1000] metres per texel");
/// Their inverses, for `texels_per_metre`.
const TEXELS_PER_METRE: Legal = Legal::between(1e-3, 1e5, "in [0.001, 100000] texels per metre");
/// The most samples per texel `samples` and `indirect_samples` may ask for.
const MAX_SAMPLES: u32 = 65_536;
/// The page sides (texels) `max_page_size` may give.
const MIN_PAGE_SIZE: u32 = 16;
const MAX_PAGE_SIZE: u32 = 16_384;

/// Texels per side of `builtin:NAME` textures.
pub const BUILTIN_TEXTURE_SIZE: u32 = 256;

/// 1-based line and column (in characters) of byte `offset` of `text`.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let mut offset = offset.min(text.len());
    while !text.is_char_boundary(offset) {
        offset -= 1;
    }
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

pub(super) struct Reader<'a> {
    pub(super) path: &'a Path,
    pub(super) text: &'a str,
    pub(super) dir: &'a Path,
    pub(super) sandbox: &'a Sandbox,
}

impl Reader<'_> {
    pub(super) fn error(&self, span: Option<Range<usize>>, msg: &str) -> Error {
        let msg = msg.trim_end();
        match span {
            Some(s) => {
                let (line, column) = line_column(self.text, s.start);
                Error::invalid(self.path, format!("line {line}, column {column}: {msg}"))
            }
            None => Error::invalid(self.path, msg),
        }
    }

    pub(super) fn at<T>(&self, v: &Spanned<T>, msg: &str) -> Error {
        self.error(Some(v.span()), msg)
    }

    pub(super) fn scene(&self, s: &Spanned<String>) -> Result<String> {
        let spec = s.get_ref();
        if spec.starts_with("builtin:") {
            return Ok(spec.clone());
        }
        let file = self.dir.join(spec);
        if file.extension().is_some_and(|e| e.eq_ignore_ascii_case("toml")) {
            return Err(self.at(s, "the scene cannot be another manifest"));
        }
        if !self.sandbox.user_file_exists(&file) {
            return Err(self.at(s, &format!("scene \"{spec}\": no such file {}", file.display())));
        }
        Ok(file.to_string_lossy().into_owned())
    }

    /// `at`'s `sky` and `sky_intensity` (`at`: `""` or `presets[k].`): the intensity finite and
    /// ≥ 0, a colour three finite numbers ≥ 0 (cd/m²).
    pub(super) fn sky(
        &self,
        at: &str,
        sky: &Option<Spanned<toml::Value>>,
        intensity: &Option<Spanned<f32>>,
    ) -> Result<Option<Option<Sky>>> {
        let k = self.spanned(intensity, &format!("{at}sky_intensity"), NON_NEGATIVE)?.unwrap_or(1.0);
        let Some(v) = sky else { return Ok(None) };
        let sky = match v.get_ref() {
            toml::Value::String(s) if s == "none" => None,
            toml::Value::String(s) => {
                let map = (self.sandbox.read(self.dir, s, s).map_err(String::from))
                    .and_then(|b| crate::sky::decode_environment(&b, Path::new(s), k, self.sandbox))
                    .map_err(|e| self.at(v, &format!("sky \"{s}\": {e}")))?;
                Some(Sky::Map(map))
            }
            toml::Value::Array(a) => {
                let c: Option<Vec<f32>> = a
                    .iter()
                    .map(|x| x.as_float().or(x.as_integer().map(|i| i as f64)))
                    .map(|x| x.map(|x| x as f32))
                    .collect();
                match c.as_deref() {
                    Some(&[r, g, b]) => {
                        let c = self.numbers(v.span(), &format!("{at}sky"), [r, g, b], NON_NEGATIVE)?;
                        Some(Sky::Uniform(Vec3::from_array(c) * k))
                    }
                    _ => return Err(self.at(v, "sky colour must be three non-negative numbers (cd/m²)")),
                }
            }
            _ => return Err(self.at(v, "sky must be \"none\", [r, g, b] or the path of an .hdr/.exr map")),
        };
        Ok(Some(sky))
    }

    pub(super) fn bake(&self, b: &RawBake) -> Result<BakeOverrides> {
        let count = |v: &Option<Spanned<u32>>, key: &str, lo: u32, hi: u32| -> Result<Option<u32>> {
            match v {
                Some(x) if !(lo..=hi).contains(x.get_ref()) => {
                    Err(self.at(x, &format!("bake.{key} {} is not in [{lo}, {hi}]", x.get_ref())))
                }
                _ => Ok(v.as_ref().map(|x| *x.get_ref())),
            }
        };
        if let (Some(_), Some(d)) = (&b.texel_size, &b.texels_per_metre) {
            return Err(self.at(d, "texels_per_metre and texel_size both set: give one"));
        }
        let atlas = match &b.atlas {
            None => None,
            Some(a) => Some(match a.get_ref().as_str() {
                "charts" => AtlasLayout::Charts,
                "grid" => AtlasLayout::Grid,
                other => {
                    return Err(self.at(a, &format!("unknown atlas \"{other}\" (expected charts or grid)")))
                }
            }),
        };
        let denoiser = match &b.denoiser {
            Some(d) if !matches!(d.get_ref().as_str(), "builtin" | "oidn") => {
                let other = d.get_ref();
                return Err(self.at(d, &format!("unknown denoiser \"{other}\" (expected builtin or oidn)")));
            }
            d => d.as_ref().map(|d| d.get_ref().clone()),
        };
        Ok(BakeOverrides {
            texel_size: self.spanned(&b.texel_size, "bake.texel_size", TEXEL_SIZE)?,
            texels_per_metre: self.spanned(&b.texels_per_metre, "bake.texels_per_metre", TEXELS_PER_METRE)?,
            bounces: b.bounces,
            samples: count(&b.samples, "samples", 1, MAX_SAMPLES)?,
            indirect_samples: count(&b.indirect_samples, "indirect_samples", 1, MAX_SAMPLES)?,
            ao_distance: self.spanned(&b.ao_distance, "bake.ao_distance", POSITIVE)?,
            denoise: b.denoise,
            denoiser,
            atlas,
            max_page_size: count(&b.max_page_size, "max_page_size", MIN_PAGE_SIZE, MAX_PAGE_SIZE)?,
        })
    }

    /// Light `key` (`lights[i]` or `presets[k].lights[i]`), its numbers in range: position and
    /// direction finite, colour in [0, 1], intensity finite and ≥ 0, range > 0, radius ≥ 0,
    /// width and height > 0, cones 0 ≤ inner_cone_deg < outer_cone_deg ≤ 90.
    pub(super) fn light(&self, key: &str, i: usize, s: &Spanned<RawLight>) -> Result<Light> {
        let l = s.get_ref();
        let at = s.span();
        let k = |name: &str| format!("{key}.{name}");
        self.within(&at, &k("position"), l.position, FINITE)?;
        for (v, name) in [(&l.direction, "direction"), (&l.right, "right")] {
            if let Some(v) = v {
                self.numbers(v.span(), &k(name), *v.get_ref(), FINITE)?;
            }
        }
        self.within(&at, &k("color"), l.color, UNIT)?;
        self.number(l.intensity.span(), &k("intensity"), *l.intensity.get_ref(), NON_NEGATIVE)?;
        self.scalar(&at, &k("range"), l.range, POSITIVE)?;
        self.scalar(&at, &k("radius"), l.radius, NON_NEGATIVE)?;
        self.scalar(&at, &k("width"), l.width, POSITIVE)?;
        self.scalar(&at, &k("height"), l.height, POSITIVE)?;
        let cone = Legal::between(0.0, 90.0, "in [0, 90] degrees");
        let inner = self.scalar(&at, &k("inner_cone_deg"), l.inner_cone_deg, cone)?.unwrap_or(0.0);
        let outer = self.scalar(&at, &k("outer_cone_deg"), l.outer_cone_deg, cone)?.unwrap_or(45.0);
        if inner >= outer {
            let msg = format!("{key}: inner_cone_deg {inner} is not below outer_cone_deg {outer}");
            return Err(self.error(Some(at), &msg));
        }
        let direction = match &l.direction {
            None => Vec3::NEG_Y,
            Some(d) => Vec3::from_array(*d.get_ref())
                .try_normalize()
                .ok_or_else(|| self.at(d, "direction is zero"))?,
        };
        let need = |v: Option<f32>, key: &str| {
            v.filter(|x| *x > 0.0)
                .ok_or_else(|| self.at(s, &format!("{} light needs a positive {key}", l.kind.get_ref())))
        };
        let kind = match l.kind.get_ref().as_str() {
            "point" => LightKind::Point,
            "directional" => LightKind::Directional,
            "spot" => LightKind::Spot { inner_cone: inner.to_radians(), outer_cone: outer.to_radians() },
            "rect" => {
                let right = match &l.right {
                    Some(r) => {
                        let r = Vec3::from_array(*r.get_ref());
                        r.reject_from(direction)
                            .try_normalize()
                            .ok_or_else(|| self.at(s, "right is parallel to direction"))?
                    }
                    None => direction.any_orthonormal_vector(),
                };
                LightKind::Rect { width: need(l.width, "width")?, height: need(l.height, "height")?, right }
            }
            "disk" => LightKind::Disk { radius: need(l.radius, "radius")? },
            other => {
                let msg = format!(
                    "unknown light type \"{other}\" (expected point, spot, directional, rect or disk)"
                );
                return Err(self.at(&l.kind, &msg));
            }
        };
        Ok(Light {
            name: l.name.clone().unwrap_or_else(|| format!("manifest light {i}")),
            kind,
            color: l.color.map_or(Vec3::ONE, Vec3::from_array),
            intensity: *l.intensity.get_ref(),
            range: l.range,
            position: l.position.map_or(Vec3::ZERO, Vec3::from_array),
            direction,
            radius: if matches!(kind, LightKind::Disk { .. }) { 0.0 } else { l.radius.unwrap_or(0.0) },
            // Marked for the runtime; the bake assigns the shadowmask channel.
            runtime: l.runtime.unwrap_or(false).then_some(0),
        })
    }

    /// `x`, the value of `key` at `span`, when `legal` admits it.
    pub(super) fn number(&self, span: Range<usize>, key: &str, x: f32, legal: Legal) -> Result<f32> {
        if legal.admits(x) {
            return Ok(x);
        }
        Err(self.error(Some(span), &format!("{key} {x} is not {}", legal.says)))
    }

    /// Each of `v`, the value of `key` at `span`, by [`Reader::number`] (`key[k]`).
    pub(super) fn numbers<const N: usize>(
        &self,
        span: Range<usize>,
        key: &str,
        v: [f32; N],
        legal: Legal,
    ) -> Result<[f32; N]> {
        for (k, x) in v.iter().enumerate() {
            self.number(span.clone(), &format!("{key}[{k}]"), *x, legal)?;
        }
        Ok(v)
    }

    /// An optional number with its own span, by [`Reader::number`].
    pub(super) fn spanned(&self, v: &Option<Spanned<f32>>, key: &str, legal: Legal) -> Result<Option<f32>> {
        v.as_ref().map(|x| self.number(x.span(), key, *x.get_ref(), legal)).transpose()
    }

    /// An optional number or array placed at `span` (its table's), by [`Reader::numbers`].
    pub(super) fn within<const N: usize>(
        &self,
        span: &Range<usize>,
        key: &str,
        v: Option<[f32; N]>,
        legal: Legal,
    ) -> Result<Option<[f32; N]>> {
        v.map(|v| self.numbers(span.clone(), key, v, legal)).transpose()
    }

    /// An optional scalar placed at `span` (its table's), by [`Reader::number`].
    pub(super) fn scalar(
        &self,
        span: &Range<usize>,
        key: &str,
        v: Option<f32>,
        legal: Legal,
    ) -> Result<Option<f32>> {
        v.map(|x| self.number(span.clone(), key, x, legal)).transpose()
    }
}
