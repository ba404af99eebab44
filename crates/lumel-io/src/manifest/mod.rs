//! `lumel.toml`: a glTF (or OBJ, or built-in) scene plus material layers, lights and bake
//! settings, without editing the glTF (docs/manifest.md has the keys and an example).
//!
//! Every error names the manifest and the line and column of the offending value.

use crate::fs::sandbox::{LoadOptions, MemoryFiles, Sandbox};
use crate::{Error, Result};
use glam::{Vec2, Vec3};
use lumel_scene::{
    validate_layers, Light, LightKind, MaskSource, MaterialLayer, Probe, Scene, Sky, Texture, MAX_LAYERS,
};
use raw::{RawBake, RawLight, RawManifest};
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

mod emitters;
mod layers;
mod moving;
mod presets;
mod raw;

use layers::Loaded;
pub use presets::LightingPreset;

/// Texels per side of `builtin:NAME` textures.
pub const BUILTIN_TEXTURE_SIZE: u32 = 256;

/// A read manifest. Layer texture indices are into [`Manifest::textures`] until
/// [`Manifest::apply`] appends those to the scene's.
#[derive(Clone, Debug)]
pub struct Manifest {
    /// The manifest file.
    pub path: PathBuf,
    /// The scene to load: a path resolved against the manifest's folder, or `builtin:NAME`.
    pub scene: String,
    /// `[bake]`: bake settings the manifest sets.
    pub bake: BakeOverrides,
    /// `[[lights]]`: lights added to the scene's.
    pub lights: Vec<Light>,
    /// `[[materials]]`: layers and settings for the scene's materials, by name.
    pub materials: Vec<MaterialLayers>,
    /// Textures the manifest's layers and billboards name, in first-use order.
    pub textures: Vec<Texture>,
    /// `sky`: replaces the scene's sky (`Some(None)`: `sky = "none"`).
    pub sky: Option<Option<Sky>>,
    /// `[[probes]]`: reflection probes added to the scene's.
    pub probes: Vec<Probe>,
    /// `[[motions]]`: meshes that move at run time, added to the scene's.
    pub motions: Vec<lumel_scene::Motion>,
    /// `[[billboards]]`: emitters, their sheets indexed into [`Manifest::textures`].
    pub billboards: Vec<lumel_scene::BillboardSet>,
    /// `[[presets]]`: lightings of the scene; the first is the default.
    pub presets: Vec<LightingPreset>,
}

/// `[bake]`: each set key overrides the bake flag of the same name the command line left out.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BakeOverrides {
    /// `texel_size`: metres per lightmap texel.
    pub texel_size: Option<f32>,
    /// `texels_per_metre`: lightmap texels per metre (the inverse of `texel_size`).
    pub texels_per_metre: Option<f32>,
    /// `bounces`: most diffuse bounces after direct light (the bake stops once a bounce adds
    /// next to nothing).
    pub bounces: Option<u32>,
    /// `samples`: direct-light sample points per texel.
    pub samples: Option<u32>,
    /// `indirect_samples`: gather rays per texel for each bounce.
    pub indirect_samples: Option<u32>,
    /// `ao_distance`: bake ambient occlusion with occluders up to this many metres.
    pub ao_distance: Option<f32>,
    /// `denoise`: whether the bake is denoised.
    pub denoise: Option<bool>,
    /// `denoiser`: which filter denoises, `"builtin"` or `"oidn"` (checked here).
    pub denoiser: Option<String>,
    /// `atlas`: the UV2 layout.
    pub atlas: Option<AtlasLayout>,
    /// `max_page_size`: largest lightmap page side, texels.
    pub max_page_size: Option<u32>,
}

/// A manifest's `atlas` value: which UV2 layout the bake uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AtlasLayout {
    /// `charts`: chart atlases.
    Charts,
    /// `grid`: the paper's G.L grid.
    Grid,
}

impl AtlasLayout {
    /// The `--atlas` value.
    pub fn name(self) -> &'static str {
        match self {
            AtlasLayout::Charts => "charts",
            AtlasLayout::Grid => "grid",
        }
    }
}

/// One `[[materials]]` entry: layers appended to every scene material of that name.
#[derive(Clone, Debug)]
pub struct MaterialLayers {
    /// The scene material's name.
    pub name: String,
    /// `[[materials.layers]]`: appended to the material's own.
    pub layers: Vec<MaterialLayer>,
    /// `directional_lightmap`: when set, replaces the material's own choice.
    pub directional_lightmap: Option<bool>,
    /// `reflectivity` (Schlick F0) and `roughness` for reflection probes, when set.
    pub reflectivity: Option<f32>,
    /// `roughness`, 0 sharp .. 1 the blurriest probe mip.
    pub roughness: Option<f32>,
    /// `normal_scroll = [[u, v], [u, v]]`: an animated normal map, when set.
    pub normal_scroll: Option<[Vec2; 2]>,
    /// Where the entry's `name` stands in the manifest (1-based): the line.
    pub line: usize,
    /// The column (1-based).
    pub column: usize,
}

/// Reads and checks a manifest, loading the textures it names.
pub fn read_manifest(path: impl AsRef<Path>) -> Result<Manifest> {
    read_manifest_with(path.as_ref(), &LoadOptions::default())
}

/// [`read_manifest`] with its textures and sky confined to its folder (or allowed ones) and a
/// memory budget. Its `scene` is the user's choice, like a command-line argument.
pub fn read_manifest_with(path: &Path, opts: &LoadOptions) -> Result<Manifest> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let sandbox = Sandbox::new(path, opts).map_err(|m| Error::invalid(path, m))?;
    read_text(path, &text, &sandbox, path.parent().unwrap_or(Path::new("")))
}

/// Reads a manifest from its text, its textures, sky and `scene` looked up in `files` rather
/// than on disk; `name` is for messages.
pub fn read_manifest_from_memory(
    name: &Path,
    text: &str,
    files: MemoryFiles,
    max_memory: u64,
) -> Result<Manifest> {
    read_text(name, text, &Sandbox::in_memory(files, max_memory), Path::new(""))
}

fn read_text(path: &Path, text: &str, sandbox: &Sandbox, dir: &Path) -> Result<Manifest> {
    let r = Reader { path, text, dir, sandbox };
    let raw: RawManifest = toml::from_str(text).map_err(|e| r.error(e.span(), e.message()))?;
    let mut textures = Loaded::default();
    let scene = r.scene(&raw.scene)?;
    let bake = match &raw.bake {
        Some(b) => r.bake(b)?,
        None => BakeOverrides::default(),
    };
    let lights = raw.lights.iter().enumerate().map(|(i, l)| r.light(i, l)).collect::<Result<Vec<_>>>()?;
    let mut materials = Vec::new();
    for m in &raw.materials {
        if let Some(extra) = m.layers.get(MAX_LAYERS) {
            let msg = format!(
                "material \"{}\" has {} layers, more than the {MAX_LAYERS} allowed",
                m.name.get_ref(),
                m.layers.len()
            );
            return Err(r.error(Some(extra.span()), &msg));
        }
        let layers = m.layers.iter().map(|l| r.layer(l, &mut textures)).collect::<Result<Vec<_>>>()?;
        let (line, column) = line_column(text, m.name.span().start);
        let directional_lightmap = m.directional_lightmap;
        let reflectivity = r.unit(&m.reflectivity, "reflectivity")?;
        let roughness = r.unit(&m.roughness, "roughness")?;
        let normal_scroll = match &m.normal_scroll {
            Some(v) if v.get_ref().iter().flatten().any(|x| !x.is_finite()) => {
                return Err(r.at(v, "normal_scroll is not finite"))
            }
            v => v.as_ref().map(|v| v.get_ref().map(Vec2::from)),
        };
        materials.push(MaterialLayers {
            name: m.name.get_ref().clone(),
            layers,
            directional_lightmap,
            reflectivity,
            roughness,
            normal_scroll,
            line,
            column,
        });
    }
    let sky = r.sky(&raw.sky, &raw.sky_intensity)?;
    let probes = raw.probes.iter().enumerate().map(|(i, p)| r.probe(i, p)).collect::<Result<Vec<_>>>()?;
    let motions = raw.motions.iter().enumerate().map(|(i, m)| r.motion(i, m)).collect::<Result<Vec<_>>>()?;
    let billboards = raw
        .billboards
        .iter()
        .enumerate()
        .map(|(i, b)| r.billboards(i, b, &mut textures))
        .collect::<Result<Vec<_>>>()?;
    let presets = r.presets(&raw.presets)?;
    Ok(Manifest {
        path: path.to_path_buf(),
        scene,
        bake,
        lights,
        materials,
        textures: textures.textures,
        sky,
        probes,
        motions,
        billboards,
        presets,
    })
}

impl Manifest {
    /// Appends the manifest's textures, layers and lights to `scene`. Fails on a material
    /// name the scene does not have, or on a stack that grows past [`MAX_LAYERS`].
    pub fn apply(&self, scene: &mut Scene) -> Result<()> {
        let at = |m: &MaterialLayers, msg: String| {
            Error::invalid(&self.path, format!("line {}, column {}: {msg}", m.line, m.column))
        };
        for m in &self.materials {
            if !scene.materials.iter().any(|s| s.name == m.name) {
                let names: Vec<String> = scene.materials.iter().map(|s| format!("\"{}\"", s.name)).collect();
                return Err(at(
                    m,
                    format!("no material named \"{}\" in the scene (it has {})", m.name, names.join(", ")),
                ));
            }
        }
        let offset = scene.textures.len();
        scene.textures.extend(self.textures.iter().cloned());
        for m in &self.materials {
            let shifted = m.layers.iter().map(|l| shift_textures(l, offset));
            for mat in scene.materials.iter_mut().filter(|s| s.name == m.name) {
                mat.layers.extend(shifted.clone());
                if let Some(d) = m.directional_lightmap {
                    mat.directional_lightmap = d;
                }
                if let Some(r) = m.reflectivity {
                    mat.reflectivity = r;
                }
                if let Some(r) = m.roughness {
                    mat.roughness = r;
                }
                if m.normal_scroll.is_some() {
                    mat.normal_scroll = m.normal_scroll;
                }
                validate_layers(&mat.layers, scene.textures.len())
                    .map_err(|e| at(m, format!("material \"{}\": {e}", m.name)))?;
            }
        }
        scene.lights.extend(self.lights.iter().cloned());
        if let Some(sky) = &self.sky {
            scene.sky = sky.clone();
        }
        scene.probes.extend(self.probes.iter().cloned());
        if let Some(m) = self.motions.iter().find(|m| !scene.meshes.iter().any(|x| x.name == m.mesh)) {
            return Err(Error::invalid(
                &self.path,
                format!("[[motions]]: no mesh named \"{}\" in the scene", m.mesh),
            ));
        }
        scene.motions.extend(self.motions.iter().cloned());
        scene.billboards.extend(
            self.billboards
                .iter()
                .map(|b| lumel_scene::BillboardSet { sheet: b.sheet + offset, ..b.clone() }),
        );
        Ok(())
    }
}

fn shift_textures(l: &MaterialLayer, offset: usize) -> MaterialLayer {
    let mut l = *l;
    if let Some(t) = &mut l.texture {
        t.texture += offset;
    }
    if let MaskSource::Texture { texture, .. } = &mut l.mask.source {
        texture.texture += offset;
    }
    l
}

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

struct Reader<'a> {
    path: &'a Path,
    text: &'a str,
    dir: &'a Path,
    sandbox: &'a Sandbox,
}

impl Reader<'_> {
    fn error(&self, span: Option<Range<usize>>, msg: &str) -> Error {
        let msg = msg.trim_end();
        match span {
            Some(s) => {
                let (line, column) = line_column(self.text, s.start);
                Error::invalid(self.path, format!("line {line}, column {column}: {msg}"))
            }
            None => Error::invalid(self.path, msg),
        }
    }

    fn at<T>(&self, v: &Spanned<T>, msg: &str) -> Error {
        self.error(Some(v.span()), msg)
    }

    fn scene(&self, s: &Spanned<String>) -> Result<String> {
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
    fn unit(&self, v: &Option<Spanned<f32>>, key: &str) -> Result<Option<f32>> {
        match v {
            Some(x) if !(0.0..=1.0).contains(x.get_ref()) => {
                Err(self.at(x, &format!("{key} {} is not a number from 0 to 1", x.get_ref())))
            }
            Some(x) => Ok(Some(*x.get_ref())),
            None => Ok(None),
        }
    }

    fn sky(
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
                let map = (self.sandbox.read(self.dir, s, s))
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

    fn bake(&self, b: &RawBake) -> Result<BakeOverrides> {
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

    fn light(&self, i: usize, s: &Spanned<RawLight>) -> Result<Light> {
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
        })
    }
}
