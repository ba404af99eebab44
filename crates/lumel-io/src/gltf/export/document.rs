//! The typed glTF document of an export ([`gltf::json::Root`]) and the BIN chunk its buffer
//! views point into: samplers, images and textures, accessors, and the materials, meshes,
//! lights, cameras, probes and nodes of a [`lumel_scene::Scene`] with lumel's extensions and extras.
//!
//! Extensions gltf-json has no type for (MOZ_lightmap, [`super::RGBM_EXTENSION`],
//! [`layers::EXTENSION`], KHR_texture_transform on a normal texture) go into the extension
//! objects' `others` as JSON values; `extras` are built from lumel's extras maps.

use crate::gltf::{extras, layers, probes};
use glam::{Mat3, Quat, Vec2, Vec3, Vec4};
use gltf::json::extensions::{self as ext, scene::khr_lights_punctual as punctual};
use gltf::json::validation::{Checked, USize64};
use gltf::json::{self, accessor, buffer, camera, material, mesh, scene, texture, Index};
use lumel_scene::{AlphaMode, LightKind, LightmapFilter, TextureRef, UvTransform};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;

const GENERATOR: &str = concat!("lumel-scene ", env!("CARGO_PKG_VERSION"));

/// The node extra that holds a light whose light is baked (KHR_lights_punctual's light object).
pub const BAKED_LIGHT: &str = "lumel_baked_light";

/// The material extension of an RGBM page: `{"index", "texCoord": 1, "range"}`.
pub const RGBM_EXTENSION: &str = "LUMEL_lightmap_rgbm";

/// A primitive's vertex attributes by semantic.
pub(super) type Attributes = BTreeMap<Checked<mesh::Semantic>, Index<accessor::Accessor>>;

/// The vertex attributes and triangles of one primitive, in the space of its node.
pub(super) struct Geometry<'a> {
    /// Positions (metres).
    pub positions: &'a [Vec3],
    /// Unit normals.
    pub normals: &'a [Vec3],
    /// TEXCOORD_0.
    pub uv0: &'a [Vec2],
    /// TANGENT, if any.
    pub tangents: Option<&'a [Vec4]>,
    /// COLOR_0, if any.
    pub colors: Option<&'a [Vec4]>,
    /// Three indices a triangle.
    pub indices: &'a [u32],
}

impl<'a> Geometry<'a> {
    /// Mesh `m`'s geometry, as it is.
    pub fn of(m: &'a lumel_scene::Mesh) -> Self {
        Geometry {
            positions: &m.positions,
            normals: &m.normals,
            uv0: &m.uv0,
            tangents: m.tangents.as_deref(),
            colors: m.colors.as_deref(),
            indices: &m.indices,
        }
    }
}

/// What a page adds to the materials that use it.
pub(super) struct PageHdr {
    /// The name of the page's file beside the .glb.
    pub file: Option<String>,
    /// The RGBM texture and its range.
    pub rgbm: Option<(Index<texture::Texture>, f32)>,
}

/// Percent-encodes everything but RFC 3986 unreserved characters.
pub(super) fn uri_encode(s: &str) -> String {
    s.bytes()
        .map(|c| match c {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => (c as char).to_string(),
            _ => format!("%{c:02X}"),
        })
        .collect()
}

/// What a lightmap page gives the materials that use it.
pub(super) struct Page {
    /// The MOZ_lightmap texture: the page as an 8-bit sRGB PNG.
    pub texture: Index<texture::Texture>,
    /// The AO channel as glTF's occlusion texture (red, linear), if the page has one.
    pub ao: Option<Index<texture::Texture>>,
    /// The MOZ_lightmap intensity the PNG is scaled by.
    pub intensity: f32,
    /// How the page is sampled (`extras.lumel_lightmap_filter`).
    pub filter: LightmapFilter,
    /// The page's HDR form ([`super::lightmaps`]).
    pub hdr: PageHdr,
    /// `extras.lumel_lightmap_direction` of a page with a directional lightmap.
    pub direction: Option<Value>,
    /// The page's shadowmask (an RGBA8 PNG, linear), for `extras.lumel_shadowmask`.
    pub shadowmask: Option<Index<texture::Texture>>,
}

/// The document being built and its BIN chunk.
#[derive(Default)]
pub(super) struct Builder {
    /// The glTF JSON.
    pub root: json::Root,
    /// The BIN chunk, every view 4-byte aligned.
    pub bin: Vec<u8>,
}

/// The glTF index `i`.
pub(super) fn index<T>(i: usize) -> Index<T> {
    Index::new(i as u32)
}

/// `extras` holding `map`, none when it is empty.
pub(super) fn extras_of(map: Map<String, Value>) -> json::Extras {
    // A JSON object always serialises, so `ok()` drops nothing.
    (!map.is_empty()).then(|| serde_json::value::to_raw_value(&map).ok()).flatten()
}

/// The little-endian bytes of `items`.
pub(super) fn bytes_of<const N: usize>(items: impl IntoIterator<Item = [f32; N]>) -> Vec<u8> {
    items.into_iter().flatten().flat_map(f32::to_le_bytes).collect()
}

impl Builder {
    /// A buffer view of `bytes`, appended to the BIN chunk at the next 4-byte boundary.
    pub(super) fn push_view(&mut self, bytes: &[u8], target: Option<buffer::Target>) -> Index<buffer::View> {
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        let view = buffer::View {
            buffer: Index::new(0),
            byte_length: USize64::from(bytes.len()),
            byte_offset: Some(USize64::from(self.bin.len())),
            byte_stride: None,
            name: None,
            target: target.map(Checked::Valid),
            extensions: None,
            extras: None,
        };
        self.bin.extend_from_slice(bytes);
        self.root.push(view)
    }

    /// An accessor of `count` elements of type `ty` over `bytes`, in a view of its own (bound as
    /// `target`, or read by an extension when `None`).
    pub(super) fn push_accessor(
        &mut self,
        bytes: &[u8],
        count: usize,
        ty: accessor::Type,
        component: accessor::ComponentType,
        target: Option<buffer::Target>,
    ) -> Index<accessor::Accessor> {
        let view = self.push_view(bytes, target);
        self.root.push(accessor::Accessor {
            buffer_view: Some(view),
            byte_offset: None,
            count: USize64::from(count),
            component_type: Checked::Valid(accessor::GenericComponentType(component)),
            extensions: None,
            extras: None,
            type_: Checked::Valid(ty),
            min: None,
            max: None,
            name: None,
            normalized: false,
            sparse: None,
        })
    }

    /// A sampler with `wrap` on both axes.
    pub fn push_sampler(
        &mut self,
        mag: texture::MagFilter,
        min: texture::MinFilter,
        wrap: texture::WrappingMode,
    ) -> Index<texture::Sampler> {
        self.root.push(texture::Sampler {
            mag_filter: Some(Checked::Valid(mag)),
            min_filter: Some(Checked::Valid(min)),
            wrap_s: Checked::Valid(wrap),
            wrap_t: Checked::Valid(wrap),
            ..Default::default()
        })
    }

    /// A texture (and its image, both named `name`) of the PNG `png`, stored in the BIN chunk.
    pub fn push_texture(
        &mut self,
        png: &[u8],
        name: &str,
        sampler: Index<texture::Sampler>,
    ) -> Index<texture::Texture> {
        let view = self.push_view(png, None);
        let source = self.root.push(json::Image {
            buffer_view: Some(view),
            mime_type: Some(json::image::MimeType("image/png".into())),
            name: Some(name.into()),
            uri: None,
            extensions: None,
            extras: None,
        });
        self.root.push(texture::Texture {
            name: Some(name.into()),
            sampler: Some(sampler),
            source,
            extensions: None,
            extras: None,
        })
    }

    /// Lists `extension` in `extensionsUsed` (once).
    fn add_used(&mut self, extension: &str) {
        if !self.root.extensions_used.iter().any(|e| e == extension) {
            self.root.extensions_used.push(extension.into());
        }
    }

    /// The `KHR_texture_transform` of `t` as extension `others`, none for the identity. A JSON
    /// value rather than gltf-json's type: normalTexture has no typed slot for it, and
    /// gltf-json 1.4.1 writes the typed extension's absent `texCoord` as `null`.
    fn texture_transform(&mut self, t: &TextureRef) -> Option<Map<String, Value>> {
        if t.transform == UvTransform::default() {
            return None;
        }
        self.add_used("KHR_texture_transform");
        let tt = &t.transform;
        let transform =
            json!({ "offset": tt.offset.to_array(), "rotation": tt.rotation, "scale": tt.scale.to_array() });
        Some(Map::from_iter([("KHR_texture_transform".to_string(), transform)]))
    }

    /// The textureInfo of `t`.
    fn texture_info(&mut self, t: &TextureRef) -> texture::Info {
        let extensions =
            self.texture_transform(t).map(|others| ext::texture::Info { others, ..Default::default() });
        texture::Info { index: index(t.texture), tex_coord: t.tex_coord, extensions, extras: None }
    }

    /// Material `m`, lit by `pages` when it has a lightmap.
    pub fn push_material(&mut self, m: &lumel_scene::Material, pages: &[Page]) {
        let mut mat = material::Material {
            name: Some(m.name.clone()),
            pbr_metallic_roughness: material::PbrMetallicRoughness {
                base_color_factor: material::PbrBaseColorFactor(
                    m.base_color.to_array().map(|c| c.clamp(0.0, 1.0)),
                ),
                base_color_texture: m.base_color_texture.as_ref().map(|t| self.texture_info(t)),
                metallic_factor: material::StrengthFactor(0.0),
                roughness_factor: material::StrengthFactor(m.roughness.clamp(0.0, 1.0)),
                ..Default::default()
            },
            double_sided: m.double_sided,
            ..Default::default()
        };
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask(cutoff) => {
                mat.alpha_mode = Checked::Valid(material::AlphaMode::Mask);
                mat.alpha_cutoff = Some(material::AlphaCutoff(cutoff));
            }
            AlphaMode::Blend => mat.alpha_mode = Checked::Valid(material::AlphaMode::Blend),
        }
        mat.normal_texture = m.normal_texture.as_ref().map(|t| material::NormalTexture {
            index: index(t.texture),
            scale: 1.0,
            tex_coord: t.tex_coord,
            extensions: self.texture_transform(t).map(|others| ext::material::NormalTexture { others }),
            extras: None,
        });
        mat.emissive_texture = m.emissive_texture.as_ref().map(|t| self.texture_info(t));
        let mut extensions = ext::material::Material::default();
        // emissiveFactor is limited to [0, 1]; brighter emission goes into the strength.
        let strength = m.emissive.max_element().max(1.0);
        mat.emissive_factor = material::EmissiveFactor((m.emissive / strength).to_array());
        if strength > 1.0 {
            let emissive_strength = ext::material::EmissiveStrengthFactor(strength);
            extensions.emissive_strength = Some(ext::material::EmissiveStrength { emissive_strength });
            self.add_used("KHR_materials_emissive_strength");
        }
        if !m.layers.is_empty() {
            let value = layers::to_json(&m.layers, &mut |t| self.texture_info(t));
            extensions.others.insert(layers::EXTENSION.into(), value);
            self.add_used(layers::EXTENSION);
        }
        let mut extras = match &m.lightmap {
            Some(lr) => self.lightmap(&mut mat, &mut extensions, lr, &pages[lr.page]),
            None => Map::new(),
        };
        extras.extend(extras::material(m));
        mat.extras = extras_of(extras);
        if extensions.emissive_strength.is_some() || !extensions.others.is_empty() {
            mat.extensions = Some(extensions);
        }
        self.root.push(mat);
    }

    /// Lights `mat` by lightmap `lr` on `page`: MOZ_lightmap, the AO page as occlusion texture
    /// and the RGBM page in `extensions`; the material extras it adds are returned.
    fn lightmap(
        &mut self,
        mat: &mut material::Material,
        extensions: &mut ext::material::Material,
        lr: &lumel_scene::LightmapRef,
        page: &Page,
    ) -> Map<String, Value> {
        let moz = json!({ "index": page.texture, "texCoord": 1, "intensity": page.intensity * lr.intensity });
        extensions.others.insert("MOZ_lightmap".into(), moz);
        self.add_used("MOZ_lightmap");
        mat.occlusion_texture = page.ao.map(|index| material::OcclusionTexture {
            index,
            strength: material::StrengthFactor(1.0),
            tex_coord: 1,
            extensions: None,
            extras: None,
        });
        let filter = if page.filter == LightmapFilter::Nearest { "nearest" } else { "bilinear" };
        let mut extras = Map::from_iter([("lumel_lightmap_filter".to_string(), json!(filter))]);
        if let Some(file) = &page.hdr.file {
            extras.insert("lumel_lightmap_hdr".into(), json!(uri_encode(file)));
            extras.insert("lumel_lightmap_scale".into(), json!(lr.intensity));
        }
        if let Some((texture, range)) = page.hdr.rgbm {
            let rgbm = json!({ "index": texture, "texCoord": 1, "range": range * lr.intensity });
            extensions.others.insert(RGBM_EXTENSION.into(), rgbm);
            self.add_used(RGBM_EXTENSION);
        }
        if let Some(d) = &page.direction {
            extras.insert("lumel_lightmap_direction".into(), d.clone());
        }
        if let Some(mask) = page.shadowmask {
            extras.insert("lumel_shadowmask".into(), json!({ "index": mask, "texCoord": 1 }));
        }
        extras
    }

    /// Mesh `m` as a glTF mesh of one triangle list and the node that holds it.
    pub fn push_mesh(&mut self, m: &lumel_scene::Mesh) {
        let primitive = self.push_primitive(&Geometry::of(m), m.uv1.as_deref(), m.material);
        let name = Some(m.name.clone());
        let mesh = self.push_gltf_mesh(name.clone(), vec![primitive]);
        self.root.push(scene::Node { name, mesh: Some(mesh), ..Default::default() });
    }

    /// A glTF mesh of `primitives`.
    pub fn push_gltf_mesh(
        &mut self,
        name: Option<String>,
        primitives: Vec<mesh::Primitive>,
    ) -> Index<mesh::Mesh> {
        self.root.push(mesh::Mesh { extensions: None, extras: None, name, primitives, weights: None })
    }

    /// A triangle-list primitive of `g` with lightmap UVs `uv1`, drawn with `material`.
    pub fn push_primitive(&mut self, g: &Geometry, uv1: Option<&[Vec2]>, material: usize) -> mesh::Primitive {
        let (attributes, indices) = self.push_geometry(g);
        self.primitive(attributes.clone(), indices, uv1, material)
    }

    /// A primitive on accessors already written ([`Self::push_geometry`]) plus its own
    /// TEXCOORD_1 of `uv1`: instances share all but their lightmap UVs.
    pub fn primitive(
        &mut self,
        mut attributes: Attributes,
        indices: Index<accessor::Accessor>,
        uv1: Option<&[Vec2]>,
        material: usize,
    ) -> mesh::Primitive {
        use accessor::{ComponentType::F32, Type};
        if let Some(uv1) = uv1 {
            let bytes = bytes_of(uv1.iter().map(|uv| uv.to_array()));
            let a = self.push_accessor(&bytes, uv1.len(), Type::Vec2, F32, Some(buffer::Target::ArrayBuffer));
            attributes.insert(Checked::Valid(mesh::Semantic::TexCoords(1)), a);
        }
        mesh::Primitive {
            attributes,
            extensions: None,
            extras: None,
            indices: Some(indices),
            material: Some(index(material)),
            mode: Checked::Valid(mesh::Mode::Triangles),
            targets: None,
        }
    }

    /// The accessors of `g`: its vertex attributes (all but TEXCOORD_1) and its indices.
    pub fn push_geometry(&mut self, g: &Geometry) -> (Attributes, Index<accessor::Accessor>) {
        use accessor::{ComponentType::F32, Type};
        use mesh::Semantic;
        let mut attributes = BTreeMap::new();
        let mut attribute = |b: &mut Self, semantic, bytes: Vec<u8>, count, ty| {
            let a = b.push_accessor(&bytes, count, ty, F32, Some(buffer::Target::ArrayBuffer));
            attributes.insert(Checked::Valid(semantic), a);
            a
        };
        let (lo, hi) = g
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let positions = bytes_of(g.positions.iter().map(|p| p.to_array()));
        let pos = attribute(self, Semantic::Positions, positions, g.positions.len(), Type::Vec3);
        let accessor = &mut self.root.accessors[pos.value()];
        accessor.min = Some(json!(lo.to_array()));
        accessor.max = Some(json!(hi.to_array()));
        let normals = bytes_of(g.normals.iter().map(|n| n.to_array()));
        attribute(self, Semantic::Normals, normals, g.normals.len(), Type::Vec3);
        let uv0 = bytes_of(g.uv0.iter().map(|uv| uv.to_array()));
        attribute(self, Semantic::TexCoords(0), uv0, g.uv0.len(), Type::Vec2);
        if let Some(tangents) = g.tangents {
            let bytes = bytes_of(tangents.iter().map(|t| t.to_array()));
            attribute(self, Semantic::Tangents, bytes, tangents.len(), Type::Vec4);
        }
        if let Some(colors) = g.colors {
            let bytes = bytes_of(colors.iter().map(|c| c.to_array()));
            attribute(self, Semantic::Colors(0), bytes, colors.len(), Type::Vec4);
        }
        let ix: Vec<u8> = g.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let (u32s, target) = (accessor::ComponentType::U32, buffer::Target::ElementArrayBuffer);
        let indices = self.push_accessor(&ix, g.indices.len(), Type::Scalar, u32s, Some(target));
        (attributes, indices)
    }

    /// Light `l` as a KHR_lights_punctual light and the node that places it, or an area light
    /// as a node whose extras describe it. A runtime light of mixed lighting stays active with
    /// its shadowmask channel in `extras.lumel_shadowmask_channel`. A `baked` light (its light
    /// is in the lightmaps) is not active: its node carries it as `extras.lumel_baked_light`, in KHR_lights_punctual's
    /// own form, so no viewer lights the scene a second time and lumel reads it back.
    pub fn push_light(&mut self, l: &lumel_scene::Light, baked: bool) {
        let node = self.light_node(l, baked);
        self.root.push(node);
    }

    /// The node [`Self::push_light`] pushes (its light registered when active).
    pub fn light_node(&mut self, l: &lumel_scene::Light, baked: bool) -> scene::Node {
        let baked = baked && l.runtime.is_none();
        let rotation = Quat::from_rotation_arc(Vec3::NEG_Z, l.direction.normalize_or(Vec3::NEG_Z));
        let (type_, spot) = match l.kind {
            LightKind::Point => (punctual::Type::Point, None),
            LightKind::Spot { inner_cone, outer_cone } => {
                // Within the spec's 0 ≤ inner < outer ≤ π/2 once written as f32.
                let outer_cone = outer_cone.min(crate::gltf::import::values::MAX_OUTER_CONE);
                let inner_cone = inner_cone.min(outer_cone * 0.999_999);
                let spot = punctual::Spot { inner_cone_angle: inner_cone, outer_cone_angle: outer_cone };
                (punctual::Type::Spot, Some(spot))
            }
            LightKind::Directional => (punctual::Type::Directional, None),
            LightKind::Rect { .. } | LightKind::Disk { .. } => return area_light_node(l, rotation),
        };
        let mut extras = Map::new();
        if l.radius > 0.0 {
            extras.insert("lumel_radius".into(), json!(l.radius));
        }
        if let Some(c) = l.runtime {
            extras.insert("lumel_shadowmask_channel".into(), json!(c));
        }
        let light = punctual::Light {
            color: l.color.to_array(),
            extensions: None,
            extras: extras_of(extras),
            intensity: l.intensity,
            name: Some(l.name.clone()),
            range: l.range,
            spot,
            type_: Checked::Valid(type_),
        };
        let mut node = scene::Node {
            name: Some(l.name.clone()),
            translation: Some(l.position.to_array()),
            rotation: Some(scene::UnitQuaternion(rotation.normalize().to_array())),
            ..Default::default()
        };
        if baked {
            let light = serde_json::to_value(&light).unwrap_or_default();
            node.extras = extras_of(Map::from_iter([(BAKED_LIGHT.to_string(), light)]));
        } else {
            self.add_used("KHR_lights_punctual");
            let khr_lights_punctual = Some(punctual::KhrLightsPunctual { light: self.root.push(light) });
            node.extensions = Some(ext::scene::Node { khr_lights_punctual, ..Default::default() });
        }
        node
    }

    /// Probe `p` as an empty node carrying `extras.lumel_probe` ([`probes::probe_node`]).
    pub fn push_probe(&mut self, p: &lumel_scene::model::Probe) {
        self.root.push(probe_node(p));
    }

    /// Camera `c` as a perspective camera and the node that places it.
    pub fn push_camera(&mut self, c: &lumel_scene::Camera) {
        let node = self.camera_node(c);
        self.root.push(node);
    }

    /// The node [`Self::push_camera`] pushes (its camera registered).
    pub fn camera_node(&mut self, c: &lumel_scene::Camera) -> scene::Node {
        let perspective = camera::Perspective {
            aspect_ratio: None,
            yfov: c.yfov,
            zfar: Some(c.zfar),
            znear: c.znear,
            extensions: None,
            extras: None,
        };
        let camera = self.root.push(camera::Camera {
            name: Some(c.name.clone()),
            orthographic: None,
            perspective: Some(perspective),
            type_: Checked::Valid(camera::Type::Perspective),
            extensions: None,
            extras: None,
        });
        scene::Node {
            name: Some(c.name.clone()),
            translation: Some(c.position.to_array()),
            rotation: Some(scene::UnitQuaternion(camera_rotation(c.forward, c.up).to_array())),
            camera: Some(camera),
            ..Default::default()
        }
    }

    /// The finished document and BIN chunk: the asset, one scene `name` of every root node
    /// with the scene `extras`, and the buffer the views lie in.
    pub fn finish(mut self, name: &str, extras: Map<String, Value>) -> (json::Root, Vec<u8>) {
        self.root.asset = json::Asset { generator: Some(GENERATOR.into()), ..Default::default() };
        let mut child = vec![false; self.root.nodes.len()];
        for c in self.root.nodes.iter().flat_map(|n| n.children.iter().flatten()) {
            child[c.value()] = true;
        }
        let nodes = (0..self.root.nodes.len()).filter(|&i| !child[i]).map(index).collect();
        let scene = self.root.push(json::Scene {
            extensions: None,
            extras: extras_of(extras),
            name: Some(name.into()),
            nodes,
        });
        self.root.scene = Some(scene);
        if !self.bin.is_empty() {
            let byte_length = USize64::from(self.bin.len());
            self.root.push(json::Buffer {
                byte_length,
                name: None,
                uri: None,
                extensions: None,
                extras: None,
            });
        }
        (self.root, self.bin)
    }
}

/// Node rotation whose −Z is `forward` and +Y is `up` made orthogonal to it.
fn camera_rotation(forward: Vec3, up: Vec3) -> Quat {
    let f = forward.normalize_or(Vec3::NEG_Z);
    let right = f.cross(up).try_normalize().unwrap_or_else(|| f.any_orthonormal_vector());
    let up = right.cross(f);
    Quat::from_mat3(&Mat3::from_cols(right, up, -f)).normalize()
}

/// Probe `p` as an empty node carrying `extras.lumel_probe` ([`probes::probe_extras`]).
pub(super) fn probe_node(p: &lumel_scene::model::Probe) -> scene::Node {
    let extras = Map::from_iter([("lumel_probe".to_string(), probes::probe_extras(p))]);
    scene::Node {
        name: Some(p.name.clone()),
        translation: Some(p.position.to_array()),
        extras: extras_of(extras),
        ..Default::default()
    }
}

/// An area light as a node whose extras describe it (glTF has no area lights): emits along
/// the node's −Z, a rectangle's width along its +X.
fn area_light_node(l: &lumel_scene::Light, rotation: Quat) -> scene::Node {
    let mut area = json!({ "color": l.color.to_array(), "luminance": l.intensity });
    let rotation = match l.kind {
        LightKind::Rect { width, height, right } => {
            area["type"] = json!("rect");
            area["width"] = json!(width);
            area["height"] = json!(height);
            // The node's −Z along the light's direction, its +X along `right`.
            let z = -l.direction.normalize_or(Vec3::NEG_Z);
            Quat::from_mat3(&Mat3::from_cols(right, z.cross(right), z))
        }
        LightKind::Disk { radius } => {
            area["type"] = json!("disk");
            area["radius"] = json!(radius);
            rotation
        }
        _ => rotation,
    };
    scene::Node {
        name: Some(l.name.clone()),
        translation: Some(l.position.to_array()),
        rotation: Some(scene::UnitQuaternion(rotation.normalize().to_array())),
        extras: extras_of(Map::from_iter([("lumel_area_light".to_string(), area)])),
        ..Default::default()
    }
}
