//! `[[presets]]`: named lightings of one scene (day, night). Each is the manifest's scene with
//! some lights taken away, some added, emissive materials changed and the sky replaced; the
//! geometry and atlas stay, so every preset bakes into the same layout and a viewer swaps only the lightmaps.

use super::contents::LightingPreset;
use super::numbers::NON_NEGATIVE;
use super::raw::RawPreset;
use super::reader::{line_column, Reader};
use crate::Result;
use glam::Vec3;
use toml::Spanned;

impl Reader<'_> {
    pub(super) fn presets(&self, raw: &[Spanned<RawPreset>]) -> Result<Vec<LightingPreset>> {
        let mut presets: Vec<LightingPreset> = Vec::with_capacity(raw.len());
        for (k, p) in raw.iter().enumerate() {
            let p = p.get_ref();
            let at = format!("presets[{k}]");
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
                    let key = format!("{at}.emissive.\"{material}\"");
                    let rgb = self.numbers(table.span(), &key, *rgb, NON_NEGATIVE)?;
                    emissive.push((material.clone(), Vec3::from(rgb)));
                }
            }
            presets.push(LightingPreset {
                name: name.to_string(),
                sky: self.sky(&format!("{at}."), &p.sky, &p.sky_intensity)?,
                lights_off: p.lights_off.iter().map(|l| l.get_ref().clone()).collect(),
                lights: (p.lights.iter().enumerate())
                    .map(|(i, l)| self.light(&format!("{at}.lights[{i}]"), i, l))
                    .collect::<Result<_>>()?,
                emissive,
                line,
                column,
            });
        }
        Ok(presets)
    }
}
