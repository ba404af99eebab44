//! What a read manifest holds, and how it applies to a scene and lights it as a preset.

use crate::{Error, Result};
use glam::{Vec2, Vec3};
use lumel_scene::{validate_layers, Light, MaskSource, MaterialLayer, Probe, Scene, Sky, Texture};
use std::path::PathBuf;

/// One `[[presets]]` entry.
#[derive(Clone, Debug)]
pub struct LightingPreset {
    /// `name`: what the preset is chosen by.
    pub name: String,
    /// `sky`: replaces the scene's (`Some(None)`: `sky = "none"`).
    pub sky: Option<Option<Sky>>,
    /// `lights_off`: names of the scene's (and the manifest's) lights this preset drops; `"*"`
    /// drops them all.
    pub lights_off: Vec<String>,
    /// `[[presets.lights]]`: lights only this preset has.
    pub lights: Vec<Light>,
    /// `[presets.emissive]`: material name → emitted radiance (cd/m²) replacing its own, so a
    /// lamp's glass can go dark by day and glow at night.
    pub emissive: Vec<(String, Vec3)>,
    /// Where the entry's `name` stands in the manifest (1-based): the line.
    pub line: usize,
    /// The column (1-based).
    pub column: usize,
}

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
    /// `[[probe_volume]]`: boxes the bake fills with irradiance probes, added to the scene's.
    pub probe_volumes: Vec<lumel_scene::ProbeVolume>,
    /// `[[light_probe]]`: irradiance probes placed by hand, added to the scene's.
    pub probe_points: Vec<lumel_scene::ProbePoint>,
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
    /// The layout's name as the manifest spells it (`"charts"`, `"grid"`).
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

impl Manifest {
    /// Appends the manifest's textures, layers, lights, probes and probe placement to `scene`. Fails on a material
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
        scene.probe_volumes.extend(self.probe_volumes.iter().cloned());
        scene.probe_points.extend(self.probe_points.iter().cloned());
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

impl Manifest {
    /// The preset `name` asks for: that one, or with `None` the first (none when the manifest
    /// has no presets). Fails on a name the manifest does not define, listing those it does.
    pub fn preset(&self, name: Option<&str>) -> Result<Option<&LightingPreset>> {
        let Some(name) = name else { return Ok(self.presets.first()) };
        if let Some(p) = self.presets.iter().find(|p| p.name == name) {
            return Ok(Some(p));
        }
        let names: Vec<String> = self.presets.iter().map(|p| format!("\"{}\"", p.name)).collect();
        let has = if names.is_empty() {
            "defines no presets".to_string()
        } else {
            format!("has {}", names.join(", "))
        };
        Err(Error::invalid(&self.path, format!("no preset named \"{name}\" (the manifest {has})")))
    }

    /// Lights `scene` (the manifest already applied) as preset `p`: its `lights_off` dropped,
    /// its lights added, its sky set. A name in `lights_off` that no light has is an error.
    pub fn apply_preset(&self, scene: &mut lumel_scene::Scene, p: &LightingPreset) -> Result<()> {
        let at = |msg: String| {
            Error::invalid(
                &self.path,
                format!("line {}, column {}: preset \"{}\": {msg}", p.line, p.column, p.name),
            )
        };
        for off in p.lights_off.iter().filter(|n| *n != "*") {
            if !scene.lights.iter().any(|l| &l.name == off) {
                let names: Vec<String> = scene.lights.iter().map(|l| format!("\"{}\"", l.name)).collect();
                return Err(at(format!(
                    "lights_off: no light named \"{off}\" (the scene has {})",
                    names.join(", ")
                )));
            }
        }
        if p.lights_off.iter().any(|n| n == "*") {
            scene.lights.clear();
        } else {
            scene.lights.retain(|l| !p.lights_off.contains(&l.name));
        }
        scene.lights.extend(p.lights.iter().cloned());
        for (name, radiance) in &p.emissive {
            let mut found = false;
            for m in scene.materials.iter_mut().filter(|m| &m.name == name) {
                m.emissive = *radiance;
                found = true;
            }
            if !found {
                return Err(at(format!("emissive: no material named \"{name}\"")));
            }
        }
        if let Some(sky) = &p.sky {
            scene.sky = sky.clone();
        }
        Ok(())
    }
}
