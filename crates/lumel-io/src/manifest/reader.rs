//! Reading the raw TOML into checked values, each error at its line and column.

use super::contents::{AtlasLayout, BakeOverrides};
use super::raw::{RawBake, RawLight};
use crate::fs::sandbox::Sandbox;
use crate::{Error, Result};
use glam::Vec3;
use lumel_scene::{Light, LightKind, Sky};
use std::ops::Range;
use std::path::Path;
use toml::Spanned;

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

    /// An optional number in [0, 1].
    pub(super) fn unit(&self, v: &Option<Spanned<f32>>, key: &str) -> Result<Option<f32>> {
        match v {
            Some(x) if !(0.0..=1.0).contains(x.get_ref()) => {
                Err(self.at(x, &format!("{key} {} is not a number from 0 to 1", x.get_ref())))
            }
            Some(x) => Ok(Some(*x.get_ref())),
            None => Ok(None),
        }
    }

    pub(super) fn sky(
        &self,
        sky: &Option<Spanned<toml::Value>>,
        intensity: &Option<Spanned<f32>>,
    ) -> Result<Option<Option<Sky>>> {
        let k = match intensity {
            Some(k) if !(k.get_ref().is_finite() && *k.get_ref() >= 0.0) => {
                return Err(self.at(k, &format!("sky_intensity {} is not a non-negative number", k.get_ref())))
            }
            Some(k) => *k.get_ref(),
            None => 1.0,
        };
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
                match c {
                    Some(c) if c.len() == 3 && c.iter().all(|x| x.is_finite() && *x >= 0.0) => {
                        Some(Sky::Uniform(Vec3::from_slice(&c) * k))
                    }
                    _ => return Err(self.at(v, "sky colour must be three non-negative numbers (cd/m²)")),
                }
            }
            _ => return Err(self.at(v, "sky must be \"none\", [r, g, b] or the path of an .hdr/.exr map")),
        };
        Ok(Some(sky))
    }

    pub(super) fn bake(&self, b: &RawBake) -> Result<BakeOverrides> {
        let positive = |v: &Option<Spanned<f32>>, key: &str| -> Result<Option<f32>> {
            match v {
                Some(x) if !(x.get_ref().is_finite() && *x.get_ref() > 0.0) => {
                    Err(self.at(x, &format!("{key} {} is not a positive number", x.get_ref())))
                }
                _ => Ok(v.as_ref().map(|x| *x.get_ref())),
            }
        };
        let at_least = |v: &Option<Spanned<u32>>, key: &str, min: u32| -> Result<Option<u32>> {
            match v {
                Some(x) if *x.get_ref() < min => {
                    Err(self.at(x, &format!("{key} {} is below {min}", x.get_ref())))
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
            texel_size: positive(&b.texel_size, "texel_size")?,
            texels_per_metre: positive(&b.texels_per_metre, "texels_per_metre")?,
            bounces: b.bounces,
            samples: at_least(&b.samples, "samples", 1)?,
            indirect_samples: at_least(&b.indirect_samples, "indirect_samples", 1)?,
            ao_distance: positive(&b.ao_distance, "ao_distance")?,
            denoise: b.denoise,
            denoiser,
            atlas,
            max_page_size: at_least(&b.max_page_size, "max_page_size", 4)?,
        })
    }

    pub(super) fn light(&self, i: usize, s: &Spanned<RawLight>) -> Result<Light> {
        let l = s.get_ref();
        let finite3 = |v: [f32; 3]| Vec3::from_array(v).is_finite();
        let all = [
            l.position,
            l.color,
            l.direction.as_ref().map(|d| *d.get_ref()),
            l.right.as_ref().map(|d| *d.get_ref()),
        ];
        let scalars = [
            l.range,
            l.radius,
            l.width,
            l.height,
            l.inner_cone_deg,
            l.outer_cone_deg,
            Some(*l.intensity.get_ref()),
        ];
        if !all.into_iter().flatten().all(finite3) || !scalars.into_iter().flatten().all(f32::is_finite) {
            return Err(self.at(s, "light has a non-finite number"));
        }
        if *l.intensity.get_ref() < 0.0 {
            return Err(self.at(&l.intensity, "intensity is negative"));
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
            "spot" => LightKind::Spot {
                inner_cone: l.inner_cone_deg.unwrap_or(0.0).to_radians(),
                outer_cone: l.outer_cone_deg.unwrap_or(45.0).to_radians(),
            },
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
}
