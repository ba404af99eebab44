//! glTF materials and textures; their lightmaps are read in `lightmap.rs`.

use super::buffers::{percent_decode, read_uri, view_bytes};
use crate::fs::sandbox::Sandbox;
use crate::gltf::layers as gltf_layers;
use crate::{codec::hdr, Error, Result};
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{AlphaMode, Material, Scene};
use lumel_scene::{MaterialLayer, Texture, TextureRef, UvTransform};
use serde_json::Value;
use std::collections::HashMap;
use std::path::Path;

/// Where a lightmap page came from, so materials sharing one share the page.
#[derive(PartialEq, Eq, Hash)]
pub(super) enum PageKey {
    /// The file beside the .glb (EXR or KTX2), bilinear.
    Hdr(String, bool),
    /// An RGBM texture, its range's bits, bilinear.
    Rgbm(usize, u32, bool),
    /// The MOZ_lightmap texture, its intensity's bits, bilinear.
    Png(usize, u32, bool),
}

pub(super) struct MaterialImporter<'a> {
    pub path: &'a Path,
    pub(super) sandbox: &'a Sandbox,
    pub dir: &'a Path,
    pub doc: &'a gltf::Document,
    pub json: &'a Value,
    pub buffers: &'a [Vec<u8>],
    images: HashMap<usize, image::RgbaImage>,
    textures: HashMap<(usize, bool), usize>,
    pub(super) pages: HashMap<PageKey, usize>,
    /// Materials whose MOZ_lightmap reads TEXCOORD_0 instead of TEXCOORD_1.
    pub lightmap_on_uv0: Vec<bool>,
}

impl<'a> MaterialImporter<'a> {
    pub fn new(
        path: &'a Path,
        sandbox: &'a Sandbox,
        dir: &'a Path,
        doc: &'a gltf::Document,
        json: &'a Value,
        buffers: &'a [Vec<u8>],
    ) -> Self {
        Self {
            path,
            sandbox,
            dir,
            doc,
            json,
            buffers,
            images: HashMap::new(),
            textures: HashMap::new(),
            pages: HashMap::new(),
            lightmap_on_uv0: Vec::new(),
        }
    }

    pub(super) fn bad(&self, m: String) -> Error {
        Error::invalid(self.path, m)
    }

    /// Reads an EXR file a lumel extra names (inside the sandbox) and charges its texels
    /// (`texel` bytes each) and the decoder's largest block to the budget before they are
    /// decoded.
    pub(super) fn read_exr(&self, uri: &str, what: &str, texel: u64) -> Result<Vec<u8>> {
        let bytes = self
            .sandbox
            .read(self.dir, uri, &percent_decode(uri))
            .map_err(|e| self.bad(format!("{what}: {e}")))?;
        let cost = hdr::exr_cost(&bytes).map_err(|e| self.bad(format!("{what} \"{uri}\": {e}")))?;
        let page = format!("{what} \"{uri}\" ({} texels)", cost.texels);
        self.sandbox.charge(cost.bytes(texel), &page).map_err(|e| self.bad(e.into()))?;
        Ok(bytes)
    }

    /// Converts every material in file order, so glTF material i is `scene.materials[i]`.
    pub fn load_all(&mut self, scene: &mut Scene) -> Result<()> {
        for m in self.doc.materials() {
            super::values::check_material(self.json, m.index().unwrap_or(0))
                .map_err(|e| Error::invalid(self.path, e))?;
            let material = self.material(scene, &m)?;
            scene.materials.push(material);
        }
        Ok(())
    }

    fn material(&mut self, scene: &mut Scene, m: &gltf::Material) -> Result<Material> {
        let index = m.index().unwrap_or(0);
        let pbr = m.pbr_metallic_roughness();
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => Some(self.texture_ref(scene, &info, true)?),
            None => None,
        };
        let normal_texture = match m.normal_texture() {
            Some(n) => {
                let texture = self.texture(scene, &n.texture(), false)?;
                Some(TextureRef { texture, tex_coord: n.tex_coord(), transform: UvTransform::default() })
            }
            None => None,
        };
        let emissive_texture = match m.emissive_texture() {
            Some(info) => Some(self.texture_ref(scene, &info, true)?),
            None => None,
        };
        let alpha_mode = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => AlphaMode::Mask(m.alpha_cutoff().unwrap_or(0.5)),
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let emissive = Vec3::from(m.emissive_factor()) * m.emissive_strength().unwrap_or(1.0);
        let lightmap = self.lightmap(scene, index)?;
        // lumel's AO channel: an occlusion texture on the lightmap's UVs, the page's size.
        if let (Some(lr), Some(occ)) = (lightmap, m.occlusion_texture()) {
            let page = &scene.lightmaps[lr.page];
            let img = self.image(&occ.texture().source())?;
            if occ.tex_coord() == 1 && img.dimensions() == (page.width, page.height) {
                let ao = img.pixels().map(|p| p[0] as f32 / 255.0).collect();
                scene.lightmaps[lr.page].ao = Some(ao);
            }
        }
        let name = m.name().map_or_else(|| format!("material{index}"), str::to_string);
        let layers = self.layers(scene, index, &name)?;
        let extras = crate::gltf::extras::read_material(self.json, index).map_err(|e| self.bad(e.0))?;
        Ok(Material {
            name,
            base_color: Vec4::from(pbr.base_color_factor()),
            base_color_texture,
            alpha_mode,
            double_sided: m.double_sided(),
            normal_texture,
            emissive,
            emissive_texture,
            lightmap,
            directional_lightmap: extras.directional_lightmap,
            layers,
            // metallicFactor defaults to 1 in glTF: mapping it would turn every file into
            // mirrors, so reflectivity is lumel's own extra.
            reflectivity: extras.reflectivity,
            roughness: pbr.roughness_factor().clamp(0.0, 1.0),
            normal_scroll: extras.normal_scroll,
        })
    }

    /// The material's `LUMEL_material_layers` stack, empty without the extension.
    fn layers(&mut self, scene: &mut Scene, index: usize, name: &str) -> Result<Vec<MaterialLayer>> {
        let json = self.json;
        let ext = &json["materials"][index]["extensions"][gltf_layers::EXTENSION];
        if ext.is_null() {
            return Ok(Vec::new());
        }
        let doc = self.doc;
        let n = doc.textures().len();
        let mut texture = |i: usize, srgb: bool| -> std::result::Result<usize, String> {
            let t =
                doc.textures().nth(i).ok_or_else(|| format!("index {i} is out of range of {n} textures"))?;
            self.texture(scene, &t, srgb).map_err(|e| match e {
                Error::Invalid { message, .. } => message,
                e => e.to_string(),
            })
        };
        let what = format!("material {index} \"{name}\" {}", gltf_layers::EXTENSION);
        let layers =
            gltf_layers::from_json(ext, &mut texture).map_err(|e| self.bad(format!("{what}: {e}")))?;
        lumel_scene::validate_layers(&layers, scene.textures.len())
            .map_err(|e| self.bad(format!("{what}: {e}")))?;
        Ok(layers)
    }

    fn texture_ref(
        &mut self,
        scene: &mut Scene,
        info: &gltf::texture::Info,
        srgb: bool,
    ) -> Result<TextureRef> {
        let texture = self.texture(scene, &info.texture(), srgb)?;
        let (transform, tex_coord) = match info.texture_transform() {
            Some(t) => (
                UvTransform {
                    offset: Vec2::from(t.offset()),
                    rotation: t.rotation(),
                    scale: Vec2::from(t.scale()),
                },
                t.tex_coord().unwrap_or(info.tex_coord()),
            ),
            None => (UvTransform::default(), info.tex_coord()),
        };
        Ok(TextureRef { texture, tex_coord, transform })
    }

    /// Index in `scene.textures` of glTF texture number `index` (a billboard sheet: sRGB).
    pub fn texture_index(&mut self, scene: &mut Scene, index: usize, srgb: bool) -> Result<usize> {
        let doc = self.doc;
        let n = doc.textures().len();
        let t = doc
            .textures()
            .nth(index)
            .ok_or_else(|| self.bad(format!("texture {index} does not exist ({n} textures)")))?;
        self.texture(scene, &t, srgb)
    }

    /// Index in `scene.textures` of glTF texture `t`, decoding its image once per colour space.
    fn texture(&mut self, scene: &mut Scene, t: &gltf::Texture, srgb: bool) -> Result<usize> {
        if let Some(&i) = self.textures.get(&(t.index(), srgb)) {
            return Ok(i);
        }
        let image = t.source();
        let rgba = self.image(&image)?;
        let name =
            image.name().or(t.name()).map_or_else(|| format!("image{}", image.index()), str::to_string);
        scene.textures.push(Texture {
            name,
            width: rgba.width(),
            height: rgba.height(),
            srgb,
            rgba8: rgba.as_raw().clone(),
        });
        let i = scene.textures.len() - 1;
        self.textures.insert((t.index(), srgb), i);
        Ok(i)
    }

    pub(super) fn image(&mut self, image: &gltf::Image) -> Result<&image::RgbaImage> {
        let i = image.index();
        if !self.images.contains_key(&i) {
            // Not `image.source()`: it panics on an image with neither a uri nor a buffer
            // view, and on a buffer view without a mimeType.
            let raw = &self.doc.as_json().images[i];
            let (bytes, what) = match (&raw.buffer_view, &raw.uri) {
                (Some(v), None) => {
                    let view = self.doc.views().nth(v.value()).ok_or_else(|| {
                        self.bad(format!("image {i}: buffer view {} does not exist", v.value()))
                    })?;
                    (
                        view_bytes(self.buffers, &view).to_vec(),
                        format!("image {i} (buffer view {})", v.value()),
                    )
                }
                (None, Some(uri)) => {
                    let bytes = read_uri(self.path, self.sandbox, self.dir, uri, &format!("image {i}"))?;
                    let what = if uri.starts_with("data:") {
                        format!("image {i} (data URI)")
                    } else {
                        format!("image {i} (\"{uri}\")")
                    };
                    (bytes, what)
                }
                (Some(_), Some(_)) => {
                    return Err(self.bad(format!("image {i} has both a uri and a bufferView")))
                }
                (None, None) => return Err(self.bad(format!("image {i} has neither a uri nor a bufferView"))),
            };
            let decoded = self.sandbox.decode_image(&bytes).map_err(|e| self.bad(format!("{what}: {e}")))?;
            self.images.insert(i, decoded.to_rgba8());
        }
        Ok(&self.images[&i])
    }
}
