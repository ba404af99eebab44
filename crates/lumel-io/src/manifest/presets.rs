//! `[[presets]]`: named lightings of one scene (day, night). Each is the manifest's scene with
//! some lights taken away, some added, emissive materials changed and the sky replaced; the
//! geometry and atlas stay, so every preset bakes into the same layout and a viewer swaps only the lightmaps.

use super::raw::RawPreset;
use super::{line_column, Manifest, Reader};
use crate::{Error, Result};
use glam::Vec3;
use lumel_scene::{Light, Sky};
use toml::Spanned;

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

impl Reader<'_> {
    pub(super) fn presets(&self, raw: &[Spanned<RawPreset>]) -> Result<Vec<LightingPreset>> {
        let mut presets: Vec<LightingPreset> = Vec::with_capacity(raw.len());
        for p in raw {
            let p = p.get_ref();
            let name = p.name.get_ref().trim();
            if name.is_empty() {
                return Err(self.at(&p.name, "a preset needs a name"));
            }
            if presets.iter().any(|q| q.name == name) {
                return Err(self.at(&p.name, &format!("a second preset named \"{name}\"")));
            }
            let (line, column) = line_column(self.text, p.name.span().start);
            let mut emissive = Vec::new();
            if let Some(table) = &p.emissive {
                for (material, rgb) in table.get_ref() {
                    if !rgb.iter().all(|c| c.is_finite() && *c >= 0.0) {
                        let msg =
                            format!("emissive \"{material}\" must be three non-negative numbers (cd/m²)");
                        return Err(self.at(table, &msg));
                    }
                    emissive.push((material.clone(), Vec3::from(*rgb)));
                }
            }
            presets.push(LightingPreset {
                name: name.to_string(),
                sky: self.sky(&p.sky, &p.sky_intensity)?,
                lights_off: p.lights_off.iter().map(|l| l.get_ref().clone()).collect(),
                lights: p.lights.iter().enumerate().map(|(i, l)| self.light(i, l)).collect::<Result<_>>()?,
                emissive,
                line,
                column,
            });
        }
        Ok(presets)
    }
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
