//! The manifest as TOML gives it, before checks: spans kept for the error messages.

use serde::de::{self, Deserializer, MapAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawManifest {
    pub(super) scene: Spanned<String>,
    /// `"none"`, `[r, g, b]` (cd/m²) or an equirectangular `.hdr`/`.exr` beside the manifest.
    pub(super) sky: Option<Spanned<toml::Value>>,
    pub(super) sky_intensity: Option<Spanned<f32>>,
    pub(super) bake: Option<RawBake>,
    #[serde(default)]
    pub(super) lights: Vec<Spanned<RawLight>>,
    #[serde(default)]
    pub(super) materials: Vec<RawMaterial>,
    #[serde(default)]
    pub(super) probes: Vec<Spanned<RawProbe>>,
    #[serde(default)]
    pub(super) motions: Vec<Spanned<RawMotion>>,
    #[serde(default)]
    pub(super) billboards: Vec<Spanned<RawBillboards>>,
    #[serde(default)]
    pub(super) presets: Vec<Spanned<RawPreset>>,
    #[serde(default)]
    pub(super) probe_volume: Vec<Spanned<RawProbeVolume>>,
    #[serde(default)]
    pub(super) light_probe: Vec<Spanned<RawLightProbe>>,
}

/// One `[[probe_volume]]` table: a box the bake fills with irradiance probes.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProbeVolume {
    pub(super) name: Option<String>,
    pub(super) min: Spanned<[f32; 3]>,
    pub(super) max: Spanned<[f32; 3]>,
    pub(super) spacing: Option<Spanned<f32>>,
}

/// One `[[light_probe]]` table: an irradiance probe placed by hand.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLightProbe {
    pub(super) name: Option<String>,
    pub(super) position: Spanned<[f32; 3]>,
}

/// One `[[presets]]` table: a lighting of the scene (day, night) baked on demand.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawPreset {
    pub(super) name: Spanned<String>,
    pub(super) sky: Option<Spanned<toml::Value>>,
    pub(super) sky_intensity: Option<Spanned<f32>>,
    #[serde(default)]
    pub(super) lights_off: Vec<Spanned<String>>,
    #[serde(default)]
    pub(super) lights: Vec<Spanned<RawLight>>,
    /// Material name → emitted radiance (cd/m²) replacing the material's.
    pub(super) emissive: Option<Spanned<std::collections::BTreeMap<String, [f32; 3]>>>,
}

/// One `[[billboards]]` table: an emitter of one sprite sheet.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBillboards {
    pub(super) name: Option<String>,
    pub(super) sheet: Spanned<String>,
    pub(super) cols: Option<u32>,
    pub(super) rows: Option<u32>,
    pub(super) frames: Option<u32>,
    pub(super) fps: Option<f32>,
    pub(super) play: Option<String>,
    pub(super) blend_frames: Option<bool>,
    pub(super) orientation: Option<String>,
    pub(super) axis: Option<[f32; 3]>,
    pub(super) blend: Option<String>,
    pub(super) cutoff: Option<f32>,
    pub(super) tint: Option<[f32; 4]>,
    pub(super) lit: Option<bool>,
    pub(super) intensity: Option<f32>,
    pub(super) soft_distance: Option<f32>,
    pub(super) cast_shadows: Option<bool>,
    pub(super) position: [f32; 3],
    pub(super) spread: Option<[f32; 3]>,
    pub(super) count: Option<u32>,
    pub(super) size: Option<[f32; 2]>,
    pub(super) size_jitter: Option<f32>,
    pub(super) rotation_jitter: Option<f32>,
    pub(super) start_jitter: Option<f32>,
    pub(super) seed: Option<u32>,
}

/// One `[[motions]]` table: a mesh turning about an axis.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMotion {
    pub(super) mesh: String,
    pub(super) pivot: [f32; 3],
    pub(super) axis: [f32; 3],
    pub(super) period: f32,
}

/// One `[[probes]]` table: a reflection probe.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProbe {
    pub(super) name: Option<String>,
    pub(super) position: [f32; 3],
    pub(super) size: Option<u32>,
    pub(super) box_min: Option<[f32; 3]>,
    pub(super) box_max: Option<[f32; 3]>,
    #[serde(default)]
    pub(super) dynamic: bool,
    pub(super) faces_per_frame: Option<u32>,
    #[serde(default)]
    pub(super) on_change: bool,
    pub(super) exclude: Option<String>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawBake {
    pub(super) texel_size: Option<Spanned<f32>>,
    pub(super) texels_per_metre: Option<Spanned<f32>>,
    pub(super) bounces: Option<u32>,
    pub(super) samples: Option<Spanned<u32>>,
    pub(super) indirect_samples: Option<Spanned<u32>>,
    pub(super) ao_distance: Option<Spanned<f32>>,
    pub(super) denoise: Option<bool>,
    pub(super) denoiser: Option<Spanned<String>>,
    pub(super) atlas: Option<Spanned<String>>,
    pub(super) max_page_size: Option<Spanned<u32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLight {
    #[serde(rename = "type")]
    pub(super) kind: Spanned<String>,
    pub(super) name: Option<String>,
    pub(super) position: Option<[f32; 3]>,
    pub(super) direction: Option<Spanned<[f32; 3]>>,
    pub(super) color: Option<[f32; 3]>,
    pub(super) intensity: Spanned<f32>,
    pub(super) range: Option<f32>,
    pub(super) radius: Option<f32>,
    pub(super) width: Option<f32>,
    pub(super) height: Option<f32>,
    pub(super) right: Option<Spanned<[f32; 3]>>,
    pub(super) inner_cone_deg: Option<f32>,
    pub(super) outer_cone_deg: Option<f32>,
    /// Mixed lighting: the light is one `--bake indirect` leaves to the runtime.
    pub(super) runtime: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawMaterial {
    pub(super) name: Spanned<String>,
    pub(super) directional_lightmap: Option<bool>,
    pub(super) reflectivity: Option<Spanned<f32>>,
    pub(super) roughness: Option<Spanned<f32>>,
    pub(super) normal_scroll: Option<Spanned<[[f32; 2]; 2]>>,
    #[serde(default)]
    pub(super) layers: Vec<Spanned<RawLayer>>,
}

/// One `[[materials.layers]]` table.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawLayer {
    pub(super) op: Spanned<String>,
    pub(super) texture: Option<Spanned<String>>,
    pub(super) tex_coord: Option<Spanned<u32>>,
    pub(super) uv_scale: Option<[f32; 2]>,
    pub(super) uv_offset: Option<[f32; 2]>,
    pub(super) uv_rotation: Option<f32>,
    pub(super) factor: Option<Spanned<Vec<f32>>>,
    pub(super) mask: Option<Spanned<RawMask>>,
    pub(super) strength: Option<Spanned<f32>>,
    pub(super) stage: Option<Spanned<String>>,
}

/// `mask = "ao"` or `mask = { source = "ao", invert = true }`.
pub(super) enum RawMask {
    Name(String),
    Table(Box<MaskTable>),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct MaskTable {
    pub(super) source: Spanned<String>,
    #[serde(default)]
    pub(super) invert: bool,
    pub(super) texture: Option<Spanned<String>>,
    pub(super) channel: Option<Spanned<u8>>,
    pub(super) tex_coord: Option<Spanned<u32>>,
    pub(super) uv_scale: Option<[f32; 2]>,
    pub(super) uv_offset: Option<[f32; 2]>,
    pub(super) uv_rotation: Option<f32>,
    pub(super) axis: Option<Spanned<[f32; 3]>>,
    pub(super) min: Option<f32>,
    pub(super) max: Option<f32>,
    pub(super) falloff: Option<f32>,
}

impl<'de> Deserialize<'de> for RawMask {
    fn deserialize<D: Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = RawMask;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("a mask source name or a table with a `source`")
            }
            fn visit_str<E: de::Error>(self, s: &str) -> std::result::Result<RawMask, E> {
                Ok(RawMask::Name(s.to_string()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> std::result::Result<RawMask, A::Error> {
                MaskTable::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|t| RawMask::Table(Box::new(t)))
            }
        }
        d.deserialize_any(V)
    }
}
