//! A material's lightmap page: MOZ_lightmap, and the HDR forms lumel writes beside it
//! (`extras.lumel_lightmap_hdr`: an EXR or BC6H KTX2 file; `LUMEL_lightmap_rgbm`: an RGBM
//! texture); the exact form is read when there is one, the 8-bit PNG otherwise.

use super::materials::{MaterialImporter, PageKey};
use crate::gltf::export::RGBM_EXTENSION;
use crate::{codec::bc6h, codec::hdr, codec::rgbm, Result};
use lumel_scene::{Lightmap, LightmapFilter, LightmapRef, Scene};
use serde_json::Value;

impl MaterialImporter<'_> {
    /// MOZ_lightmap of material `index`, with the lumel extras that point at its HDR page.
    pub(super) fn lightmap(&mut self, scene: &mut Scene, index: usize) -> Result<Option<LightmapRef>> {
        let raw = &self.json["materials"][index];
        let ext = &raw["extensions"]["MOZ_lightmap"];
        if ext.is_null() {
            self.lightmap_on_uv0.push(false);
            return Ok(None);
        }
        let what = format!("material {index} MOZ_lightmap");
        let texture =
            ext["index"].as_u64().ok_or_else(|| self.bad(format!("{what} has no texture \"index\"")))?
                as usize;
        let Some(gltf_texture) = self.doc.textures().nth(texture) else {
            let n = self.doc.textures().len();
            return Err(self.bad(format!("{what} index {texture} is out of range of {n} textures")));
        };
        let tex_coord = ext["texCoord"].as_u64().unwrap_or(1);
        if tex_coord > 1 {
            return Err(self.bad(format!("{what} texCoord {tex_coord} is not 0 or 1")));
        }
        self.lightmap_on_uv0.push(tex_coord == 0);
        let intensity = self.number(&ext["intensity"], &format!("{what} intensity"))?.unwrap_or(1.0);
        let extras = &raw["extras"];
        let filter = match extras["lumel_lightmap_filter"].as_str() {
            None | Some("nearest") => LightmapFilter::Nearest,
            Some("bilinear") => LightmapFilter::Bilinear,
            Some(other) => {
                let m = format!("material {index} extras.lumel_lightmap_filter \"{other}\"");
                return Err(self.bad(format!("{m} is not \"nearest\" or \"bilinear\"")));
            }
        };
        let bilinear = filter == LightmapFilter::Bilinear;
        if let Some(uri) = extras["lumel_lightmap_hdr"].as_str() {
            let key = PageKey::Hdr(uri.to_string(), bilinear);
            let page = match self.pages.get(&key) {
                Some(&p) => p,
                None => {
                    let mut lm = self.hdr_page(uri, &format!("material {index} lightmap HDR page"))?;
                    lm.filter = filter;
                    self.push_page(scene, key, lm)
                }
            };
            self.page_extras(scene, index, page)?;
            let scale = self.number(
                &extras["lumel_lightmap_scale"],
                &format!("material {index} extras.lumel_lightmap_scale"),
            )?;
            // Files from before the scale was written: the exporter folded the page's PNG
            // scale into `intensity`; undo it.
            let scale = scale.unwrap_or_else(|| intensity / hdr::page_intensity(&scene.lightmaps[page]));
            return Ok(Some(LightmapRef { page, intensity: scale }));
        }
        let rgbm = &raw["extensions"][RGBM_EXTENSION];
        if !rgbm.is_null() {
            let page = self.rgbm_page(scene, index, rgbm, filter)?;
            self.page_extras(scene, index, page)?;
            return Ok(Some(LightmapRef { page, intensity: 1.0 }));
        }
        let key = PageKey::Png(texture, intensity.to_bits(), bilinear);
        let page = match self.pages.get(&key) {
            Some(&page) => page,
            None => {
                let rgba = self.image(&gltf_texture.source())?;
                let (w, h) = (rgba.width(), rgba.height());
                let lm = hdr::decode_lightmap_rgba8(w, h, rgba.as_raw(), intensity, filter);
                self.push_page(scene, key, lm)
            }
        };
        self.page_extras(scene, index, page)?;
        Ok(Some(LightmapRef { page, intensity: 1.0 }))
    }

    fn push_page(&mut self, scene: &mut Scene, key: PageKey, lm: Lightmap) -> usize {
        scene.lightmaps.push(lm);
        self.pages.insert(key, scene.lightmaps.len() - 1);
        scene.lightmaps.len() - 1
    }

    /// A finite non-negative number, `None` when absent.
    fn number(&self, v: &Value, what: &str) -> Result<Option<f32>> {
        if v.is_null() {
            return Ok(None);
        }
        match v.as_f64().map(|x| x as f32) {
            Some(x) if x.is_finite() && x >= 0.0 => Ok(Some(x)),
            _ => Err(self.bad(format!("{what} {v} is not a finite non-negative number"))),
        }
    }

    /// The page file `uri` names: BC6H KTX2 (`.ktx2`) or OpenEXR (anything else).
    fn hdr_page(&self, uri: &str, what: &str) -> Result<Lightmap> {
        let bytes = self.read_page_file(uri, what)?;
        let decoded = if is_ktx2(uri) { bc6h::decode_ktx2(&bytes) } else { hdr::decode_exr(&bytes) };
        decoded.map_err(|e| self.bad(format!("{what} \"{uri}\": {e}")))
    }

    /// Reads the file and charges its decoded size to the budget: 12 bytes a texel for EXR,
    /// 13 for KTX2 (the texels and their blocks).
    fn read_page_file(&self, uri: &str, what: &str) -> Result<Vec<u8>> {
        if !is_ktx2(uri) {
            return self.read_exr(uri, what, 12);
        }
        let bytes = self
            .sandbox
            .read(self.dir, uri, &super::buffers::percent_decode(uri))
            .map_err(|e| self.bad(format!("{what}: {e}")))?;
        let n = bc6h::ktx2_texels(&bytes).map_err(|e| self.bad(format!("{what} \"{uri}\": {e}")))?;
        let page = format!("{what} \"{uri}\" ({n} texels)");
        self.sandbox.charge(n.saturating_mul(13), &page).map_err(|e| self.bad(e.into()))?;
        Ok(bytes)
    }

    /// The page of a `LUMEL_lightmap_rgbm` extension: `{index, texCoord: 1, range}`.
    fn rgbm_page(
        &mut self,
        scene: &mut Scene,
        index: usize,
        ext: &Value,
        filter: LightmapFilter,
    ) -> Result<usize> {
        let what = format!("material {index} {RGBM_EXTENSION}");
        let texture =
            ext["index"].as_u64().ok_or_else(|| self.bad(format!("{what} has no texture \"index\"")))?;
        let range = match self.number(&ext["range"], &format!("{what} range"))? {
            Some(r) if r > 0.0 => r,
            _ => return Err(self.bad(format!("{what} needs a positive \"range\""))),
        };
        if ext["texCoord"].as_u64().unwrap_or(1) != 1 {
            return Err(self.bad(format!("{what} texCoord {} is not 1", ext["texCoord"])));
        }
        let key = PageKey::Rgbm(texture as usize, range.to_bits(), filter == LightmapFilter::Bilinear);
        if let Some(&p) = self.pages.get(&key) {
            return Ok(p);
        }
        let Some(t) = self.doc.textures().nth(texture as usize) else {
            return Err(self.bad(format!(
                "{what} index {texture} is out of range of {} textures",
                self.doc.textures().len()
            )));
        };
        let rgba = self.image(&t.source())?;
        let lm = rgbm::rgbm_page(rgba.width(), rgba.height(), rgba.as_raw().clone(), range, filter);
        Ok(self.push_page(scene, key, lm))
    }

    /// What material `index`'s extras add to its page: its directional lightmap and its
    /// shadowmask.
    fn page_extras(&mut self, scene: &mut Scene, index: usize, page: usize) -> Result<()> {
        self.direction(scene, index, page)?;
        self.shadowmask(scene, index, page)
    }

    /// The shadowmask of material `index`'s page, from `extras.lumel_shadowmask` =
    /// `{index, texCoord: 1}`: an RGBA8 texture, linear, one runtime light a channel.
    fn shadowmask(&mut self, scene: &mut Scene, index: usize, page: usize) -> Result<()> {
        let d = &self.json["materials"][index]["extras"]["lumel_shadowmask"];
        if d.is_null() || scene.lightmaps[page].shadowmask.is_some() {
            return Ok(());
        }
        let what = format!("material {index} extras.lumel_shadowmask");
        let texture =
            d["index"].as_u64().ok_or_else(|| self.bad(format!("{what} has no texture \"index\"")))?;
        let Some(t) = self.doc.textures().nth(texture as usize) else {
            return Err(self.bad(format!("{what}: texture {texture} is out of range")));
        };
        let rgba = self.image(&t.source())?;
        let lm = &mut scene.lightmaps[page];
        if (rgba.width(), rgba.height()) != (lm.width, lm.height) {
            let (w, h) = (rgba.width(), rgba.height());
            return Err(self.bad(format!("{what} is {w}x{h} but the lightmap is {}x{}", lm.width, lm.height)));
        }
        let mask = rgba.as_raw().chunks_exact(4).map(|p| [0, 1, 2, 3].map(|c| p[c] as f32 / 255.0)).collect();
        lm.shadowmask = Some(mask);
        Ok(())
    }

    /// The directional lightmap of material `index`'s page, from `extras.lumel_lightmap_direction`:
    /// its EXR (exact) when it names one, else its 8-bit texture.
    fn direction(&mut self, scene: &mut Scene, index: usize, page: usize) -> Result<()> {
        let d = &self.json["materials"][index]["extras"]["lumel_lightmap_direction"];
        if d.is_null() || scene.lightmaps[page].direction.is_some() {
            return Ok(());
        }
        let what = format!("material {index} extras.lumel_lightmap_direction");
        let (w, h, texels) = if let Some(uri) = d["uri"].as_str() {
            let bytes = self.read_exr(uri, &what, 16)?;
            hdr::decode_direction_exr(&bytes).map_err(|e| self.bad(format!("{what} \"{uri}\": {e}")))?
        } else if let Some(texture) = d["index"].as_u64() {
            let Some(t) = self.doc.textures().nth(texture as usize) else {
                return Err(self.bad(format!("{what}: texture {texture} is out of range")));
            };
            let rgba = self.image(&t.source())?;
            (rgba.width(), rgba.height(), hdr::decode_direction_rgba8(rgba.as_raw()))
        } else {
            return Err(self.bad(format!("{what} has neither \"uri\" nor \"index\"")));
        };
        let lm = &mut scene.lightmaps[page];
        if (w, h) != (lm.width, lm.height) {
            return Err(self.bad(format!("{what} is {w}x{h} but the lightmap is {}x{}", lm.width, lm.height)));
        }
        lm.direction = Some(texels);
        Ok(())
    }
}

/// Whether a page URI names a KTX2 file.
fn is_ktx2(uri: &str) -> bool {
    super::buffers::percent_decode(uri).to_ascii_lowercase().ends_with(".ktx2")
}
