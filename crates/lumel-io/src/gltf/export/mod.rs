//! glTF 2.0 binary export with TEXCOORD_1 (and TANGENT, COLOR_0 where meshes have them) and
//! MOZ_lightmap.
//!
//! Each lightmap page travels twice: as an 8-bit PNG + intensity inside the .glb (what any
//! MOZ_lightmap viewer shows) and in the HDR encoding of [`ExportOptions`] ([`lightmaps`]):
//! BC6H KTX2 or EXR beside it, named in the material's extras so [`crate::gltf::import`]
//! reads the HDR values back, or RGBM inside it. A directional page
//! ([`lumel_scene::Lightmap::direction`]) travels the same way: an RGBA f32 EXR (RGB the unit
//! direction, A the directionality k) and an RGBA8 PNG (RGB = d·½ + ½, A = k), both named in
//! the material's `extras.lumel_lightmap_direction` = `{uri, index, texCoord: 1}`.

use crate::{codec::hdr, fs::output_set, gltf::layers, Error, Result};
use glam::{Mat3, Quat, Vec2, Vec3};
use image::{ExtendedColorType, ImageEncoder};
use lumel_scene::{AlphaMode, LightKind, Lightmap, LightmapFilter, Scene, Sky, TextureRef, UvTransform};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use validate::validate;

mod validate;

mod lightmaps;
pub use lightmaps::{ExportOptions, LightmapEncoding, RGBM_EXTENSION};

const ARRAY_BUFFER: u32 = 34962;
const ELEMENT_ARRAY_BUFFER: u32 = 34963;
const NEAREST: u32 = 9728;
const LINEAR: u32 = 9729;
const LINEAR_MIPMAP_LINEAR: u32 = 9987;
const REPEAT: u32 = 10497;
const CLAMP_TO_EDGE: u32 = 33071;
const GENERATOR: &str = concat!("lumel-scene ", env!("CARGO_PKG_VERSION"));

/// What [`write_glb`] wrote.
#[derive(Clone, Debug)]
pub struct ExportReport {
    /// Bytes written over all files.
    pub bytes: u64,
    /// The .glb first, then the files beside it (lightmap pages, their direction pages, then
    /// the sky map if any).
    pub files: Vec<PathBuf>,
}

/// [`write_glb_with`] in the default encoding (BC6H KTX2 pages).
pub fn write_glb(scene: &Scene, path: &Path) -> Result<ExportReport> {
    write_glb_with(scene, path, &ExportOptions::default())
}

/// Writes `scene` as one .glb plus, per lightmap page, its HDR file beside it in the encoding
/// `opts` asks for (`<stem>.lightmap<i>.<hash>.ktx2` or `.exr`; none for RGBM, inside the
/// .glb, or PNG), a `<stem>.lightmap<i>.dir.<hash>.exr` for a page with a directional
/// lightmap and `<stem>.sky.<hash>.exr` for an environment-map sky (`<hash>` is the file's
/// content hash), as one set ([`output_set`]): an interrupted export leaves the previous set
/// or the new one, whole.
pub fn write_glb_with(scene: &Scene, path: &Path, opts: &ExportOptions) -> Result<ExportReport> {
    write_glb_observed(scene, path, opts, &mut |_| {})
}

/// [`write_glb_with`], calling `observe` at each stage of writing the set.
pub fn write_glb_observed(
    scene: &Scene,
    path: &Path,
    opts: &ExportOptions,
    observe: &mut dyn FnMut(output_set::Stage),
) -> Result<ExportReport> {
    validate(scene, path)?;
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
    let dir = path.parent().unwrap_or(Path::new(""));
    let mut b = Builder::default();
    let mut used: Vec<&str> = Vec::new();

    // Scene textures are glTF textures 0..n, lightmap pages follow.
    let base_sampler = b.push_sampler(LINEAR, LINEAR_MIPMAP_LINEAR, REPEAT);
    for t in &scene.textures {
        let png = encode_png(&t.rgba8, t.width, t.height, ExtendedColorType::Rgba8)
            .map_err(|e| Error::invalid(path, format!("texture \"{}\": cannot encode PNG: {e}", t.name)))?;
        b.push_texture(&png, &t.name, base_sampler);
    }
    let mut page_textures = Vec::new();
    let mut page_ao = Vec::new();
    let mut page_intensity = Vec::new();
    let mut page_direction = Vec::new();
    let mut page_hdr = Vec::new();
    let mut direction_files = Vec::new();
    let mut exr_files = Vec::new();
    // (name, bytes) of every sidecar, written with the .glb as one set.
    let mut sidecars: Vec<output_set::Sidecar> = Vec::new();
    for (i, lm) in scene.lightmaps.iter().enumerate() {
        let (png, intensity) = hdr::encode_lightmap_png(lm);
        let f = if lm.filter == LightmapFilter::Nearest { NEAREST } else { LINEAR };
        let sampler = b.push_sampler(f, f, CLAMP_TO_EDGE);
        page_textures.push(b.push_texture(&png, &format!("lightmap{i}"), sampler));
        // The AO channel as glTF's occlusion texture (red, linear), on the lightmap's UVs.
        let ao = match &lm.ao {
            Some(ao) => {
                let grey: Vec<u8> = ao.iter().map(|a| (a.clamp(0.0, 1.0) * 255.0).round() as u8).collect();
                let png = encode_png(&grey, lm.width, lm.height, ExtendedColorType::L8)
                    .map_err(|e| Error::invalid(path, format!("lightmap {i} AO: cannot encode PNG: {e}")))?;
                Some(b.push_texture(&png, &format!("ao{i}"), sampler))
            }
            None => None,
        };
        page_ao.push(ao);
        page_intensity.push(intensity);
        let (page, sidecar) =
            lightmaps::encode_page(opts.lightmap_encoding, lm, i, (path, &stem), &mut b, sampler)?;
        if let Some((name, bytes)) = sidecar {
            exr_files.push(name.clone());
            sidecars.push((name, bytes));
        }
        page_hdr.push(page);
        // The directional lightmap: exact RGBA EXR beside the .glb, RGBA8 PNG inside it.
        let direction = match hdr::direction_rgba8(lm) {
            Some(rgba) => {
                let png = encode_png(&rgba, lm.width, lm.height, ExtendedColorType::Rgba8).map_err(|e| {
                    Error::invalid(path, format!("lightmap {i} direction: cannot encode PNG: {e}"))
                })?;
                let texture = b.push_texture(&png, &format!("lightmap{i}.dir"), sampler);
                let exr = hdr::encode_direction_exr(path, lm)?;
                let name = output_set::sidecar_name(&stem, &format!("lightmap{i}.dir"), "exr", &exr);
                direction_files.push(name.clone());
                sidecars.push((name.clone(), exr));
                Some(json!({ "uri": uri_encode(&name), "index": texture, "texCoord": 1 }))
            }
            None => None,
        };
        page_direction.push(direction);
    }
    exr_files.extend(direction_files);

    let mut materials = Vec::new();
    for m in &scene.materials {
        let mut pbr = json!({
            "baseColorFactor": m.base_color.to_array().map(|c| c.clamp(0.0, 1.0)),
            "metallicFactor": 0.0,
            "roughnessFactor": m.roughness.clamp(0.0, 1.0),
        });
        if let Some(t) = &m.base_color_texture {
            pbr["baseColorTexture"] = texture_info(t, &mut used);
        }
        let mut mat = json!({ "name": m.name, "pbrMetallicRoughness": pbr, "doubleSided": m.double_sided });
        match m.alpha_mode {
            AlphaMode::Opaque => {}
            AlphaMode::Mask(cutoff) => {
                mat["alphaMode"] = json!("MASK");
                mat["alphaCutoff"] = json!(cutoff);
            }
            AlphaMode::Blend => mat["alphaMode"] = json!("BLEND"),
        }
        if let Some(t) = &m.normal_texture {
            mat["normalTexture"] = texture_info(t, &mut used);
        }
        if let Some(t) = &m.emissive_texture {
            mat["emissiveTexture"] = texture_info(t, &mut used);
        }
        let mut extensions = Map::new();
        // emissiveFactor is limited to [0, 1]; brighter emission goes into the strength.
        let strength = m.emissive.max_element().max(1.0);
        if m.emissive != Vec3::ZERO {
            mat["emissiveFactor"] = json!((m.emissive / strength).to_array());
        }
        if strength > 1.0 {
            extensions
                .insert("KHR_materials_emissive_strength".into(), json!({ "emissiveStrength": strength }));
            add_used(&mut used, "KHR_materials_emissive_strength");
        }
        if !m.layers.is_empty() {
            let ext = layers::to_json(&m.layers, &mut |t| texture_info(t, &mut used));
            extensions.insert(layers::EXTENSION.into(), ext);
            add_used(&mut used, layers::EXTENSION);
        }
        if let Some(lr) = &m.lightmap {
            let lm = &scene.lightmaps[lr.page];
            extensions.insert(
                "MOZ_lightmap".into(),
                json!({
                    "index": page_textures[lr.page],
                    "texCoord": 1,
                    "intensity": page_intensity[lr.page] * lr.intensity,
                }),
            );
            add_used(&mut used, "MOZ_lightmap");
            if let Some(ao) = page_ao[lr.page] {
                mat["occlusionTexture"] = json!({ "index": ao, "texCoord": 1 });
            }
            let filter = if lm.filter == LightmapFilter::Nearest { "nearest" } else { "bilinear" };
            mat["extras"] = json!({ "lumel_lightmap_filter": filter });
            let page = &page_hdr[lr.page];
            if let Some(file) = &page.file {
                mat["extras"]["lumel_lightmap_hdr"] = json!(uri_encode(file));
                mat["extras"]["lumel_lightmap_scale"] = json!(lr.intensity);
            }
            if let Some((texture, range)) = page.rgbm {
                let ext = json!({ "index": texture, "texCoord": 1, "range": range * lr.intensity });
                extensions.insert(RGBM_EXTENSION.into(), ext);
                add_used(&mut used, RGBM_EXTENSION);
            }
            if let Some(d) = &page_direction[lr.page] {
                mat["extras"]["lumel_lightmap_direction"] = d.clone();
            }
        }
        let extras = crate::gltf::extras::material(m);
        if !extras.is_empty() {
            if mat["extras"].is_null() {
                mat["extras"] = json!({});
            }
            if let Value::Object(o) = &mut mat["extras"] {
                o.extend(extras);
            }
        }
        if !extensions.is_empty() {
            mat["extensions"] = Value::Object(extensions);
        }
        materials.push(mat);
    }

    let mut nodes = Vec::new();
    let mut meshes = Vec::new();
    for m in &scene.meshes {
        let mut attributes = Map::new();
        let (lo, hi) = m
            .positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let pos = b.push_accessor(bytes_of3(&m.positions), m.positions.len(), "VEC3", 5126, ARRAY_BUFFER);
        b.accessors[pos]["min"] = json!(lo.to_array());
        b.accessors[pos]["max"] = json!(hi.to_array());
        attributes.insert("POSITION".into(), json!(pos));
        let normal = b.push_accessor(bytes_of3(&m.normals), m.normals.len(), "VEC3", 5126, ARRAY_BUFFER);
        attributes.insert("NORMAL".into(), json!(normal));
        let uv0 = b.push_accessor(bytes_of2(&m.uv0), m.uv0.len(), "VEC2", 5126, ARRAY_BUFFER);
        attributes.insert("TEXCOORD_0".into(), json!(uv0));
        if let Some(uv1) = &m.uv1 {
            let a = b.push_accessor(bytes_of2(uv1), uv1.len(), "VEC2", 5126, ARRAY_BUFFER);
            attributes.insert("TEXCOORD_1".into(), json!(a));
        }
        if let Some(tangents) = &m.tangents {
            let bytes = tangents.iter().flat_map(|t| t.to_array()).flat_map(f32::to_le_bytes).collect();
            let a = b.push_accessor(bytes, tangents.len(), "VEC4", 5126, ARRAY_BUFFER);
            attributes.insert("TANGENT".into(), json!(a));
        }
        if let Some(colors) = &m.colors {
            let bytes = colors.iter().flat_map(|c| c.to_array()).flat_map(f32::to_le_bytes).collect();
            let a = b.push_accessor(bytes, colors.len(), "VEC4", 5126, ARRAY_BUFFER);
            attributes.insert("COLOR_0".into(), json!(a));
        }
        let ix: Vec<u8> = m.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
        let indices = b.push_accessor(ix, m.indices.len(), "SCALAR", 5125, ELEMENT_ARRAY_BUFFER);
        meshes.push(json!({
            "name": m.name,
            "primitives": [{
                "attributes": attributes, "indices": indices, "material": m.material, "mode": 4,
            }],
        }));
        nodes.push(json!({ "name": m.name, "mesh": meshes.len() - 1 }));
    }

    let mut lights = Vec::new();
    for l in &scene.lights {
        let rotation = Quat::from_rotation_arc(Vec3::NEG_Z, l.direction.normalize_or(Vec3::NEG_Z));
        let kind = match l.kind {
            LightKind::Point => "point",
            LightKind::Spot { .. } => "spot",
            LightKind::Directional => "directional",
            LightKind::Rect { .. } | LightKind::Disk { .. } => {
                nodes.push(area_light_node(l, rotation));
                continue;
            }
        };
        let mut light = json!({ "name": l.name, "color": l.color.to_array(), "intensity": l.intensity });
        light["type"] = json!(kind);
        if let LightKind::Spot { inner_cone, outer_cone } = l.kind {
            light["spot"] = json!({ "innerConeAngle": inner_cone, "outerConeAngle": outer_cone });
        }
        if let Some(r) = l.range {
            light["range"] = json!(r);
        }
        if l.radius > 0.0 {
            light["extras"] = json!({ "lumel_radius": l.radius });
        }
        lights.push(light);
        nodes.push(json!({
            "name": l.name,
            "translation": l.position.to_array(),
            "rotation": rotation.normalize().to_array(),
            "extensions": { "KHR_lights_punctual": { "light": lights.len() - 1 } },
        }));
    }
    if !lights.is_empty() {
        add_used(&mut used, "KHR_lights_punctual");
    }

    nodes.extend(scene.probes.iter().map(crate::gltf::probes::probe_node));

    let mut cameras = Vec::new();
    for c in &scene.cameras {
        cameras.push(json!({
            "name": c.name,
            "type": "perspective",
            "perspective": { "yfov": c.yfov, "znear": c.znear, "zfar": c.zfar },
        }));
        nodes.push(json!({
            "name": c.name,
            "translation": c.position.to_array(),
            "rotation": camera_rotation(c.forward, c.up).to_array(),
            "camera": cameras.len() - 1,
        }));
    }

    let mut gltf_scene = json!({ "name": scene.name, "nodes": (0..nodes.len()).collect::<Vec<_>>() });
    match &scene.sky {
        None => {}
        Some(Sky::Uniform(l)) => gltf_scene["extras"] = json!({ "lumel_sky": { "color": l.to_array() } }),
        Some(Sky::Map(map)) => {
            let page = Lightmap {
                width: map.width,
                height: map.height,
                texels: map.texels.clone(),
                ..Lightmap::new(1, 1, LightmapFilter::Bilinear)
            };
            let exr = hdr::encode_exr(&page, false).map_err(|e| Error::invalid(path, format!("sky: {e}")))?;
            let name = output_set::sidecar_name(&stem, "sky", "exr", &exr);
            gltf_scene["extras"] =
                json!({ "lumel_sky": { "uri": uri_encode(&name), "intensity": map.intensity } });
            exr_files.push(name.clone());
            sidecars.push((name, exr));
        }
    }
    for (key, value) in [
        ("lumel_motions", crate::gltf::extras::motions(&scene.motions)),
        ("lumel_billboards", crate::gltf::extras::billboards(&scene.billboards)),
    ] {
        if let Some(v) = value {
            if gltf_scene["extras"].is_null() {
                gltf_scene["extras"] = json!({});
            }
            gltf_scene["extras"][key] = v;
        }
    }
    let mut root = json!({
        "asset": { "version": "2.0", "generator": GENERATOR },
        "scene": 0,
        "scenes": [gltf_scene],
        "nodes": nodes,
    });
    let sets: [(&str, Vec<Value>); 8] = [
        ("meshes", meshes),
        ("materials", materials),
        ("cameras", cameras),
        ("accessors", std::mem::take(&mut b.accessors)),
        ("bufferViews", std::mem::take(&mut b.views)),
        ("images", std::mem::take(&mut b.images)),
        ("textures", std::mem::take(&mut b.textures)),
        ("samplers", std::mem::take(&mut b.samplers)),
    ];
    for (key, list) in sets {
        if !list.is_empty() {
            root[key] = Value::Array(list);
        }
    }
    if !b.bin.is_empty() {
        root["buffers"] = json!([{ "byteLength": b.bin.len() }]);
    }
    if !lights.is_empty() {
        root["extensions"] = json!({ "KHR_lights_punctual": { "lights": lights } });
    }
    if !used.is_empty() {
        root["extensionsUsed"] = json!(used);
    }

    let glb = assemble_glb(&root, &b.bin);
    if glb.len() > u32::MAX as usize {
        return Err(Error::invalid(path, format!("{} bytes exceed the 4 GiB a GLB can hold", glb.len())));
    }
    output_set::write(path, &glb, &sidecars, observe).map_err(|e| Error::io(path, e))?;
    let files = std::iter::once(path.to_path_buf()).chain(exr_files.iter().map(|n| dir.join(n))).collect();
    let bytes = glb.len() as u64 + sidecars.iter().map(|(_, b)| b.len() as u64).sum::<u64>();
    Ok(ExportReport { bytes, files })
}

#[derive(Default)]
struct Builder {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
    samplers: Vec<Value>,
}

impl Builder {
    fn push_view(&mut self, bytes: &[u8], target: Option<u32>) -> usize {
        self.bin.resize(self.bin.len().next_multiple_of(4), 0);
        let mut view = json!({ "buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len() });
        if let Some(t) = target {
            view["target"] = json!(t);
        }
        self.bin.extend_from_slice(bytes);
        self.views.push(view);
        self.views.len() - 1
    }

    fn push_accessor(
        &mut self,
        bytes: Vec<u8>,
        count: usize,
        ty: &str,
        component: u32,
        target: u32,
    ) -> usize {
        let view = self.push_view(&bytes, Some(target));
        self.accessors
            .push(json!({ "bufferView": view, "componentType": component, "count": count, "type": ty }));
        self.accessors.len() - 1
    }

    fn push_sampler(&mut self, mag: u32, min: u32, wrap: u32) -> usize {
        self.samplers.push(json!({ "magFilter": mag, "minFilter": min, "wrapS": wrap, "wrapT": wrap }));
        self.samplers.len() - 1
    }

    fn push_texture(&mut self, png: &[u8], name: &str, sampler: usize) -> usize {
        let view = self.push_view(png, None);
        self.images.push(json!({ "name": name, "bufferView": view, "mimeType": "image/png" }));
        self.textures.push(json!({ "name": name, "source": self.images.len() - 1, "sampler": sampler }));
        self.textures.len() - 1
    }
}

fn add_used<'s>(used: &mut Vec<&'s str>, ext: &'s str) {
    if !used.contains(&ext) {
        used.push(ext);
    }
}

fn texture_info(t: &TextureRef, used: &mut Vec<&str>) -> Value {
    let mut info = json!({ "index": t.texture, "texCoord": t.tex_coord });
    if t.transform != UvTransform::default() {
        let tt = &t.transform;
        info["extensions"] = json!({ "KHR_texture_transform": {
            "offset": tt.offset.to_array(), "rotation": tt.rotation, "scale": tt.scale.to_array(),
        }});
        add_used(used, "KHR_texture_transform");
    }
    info
}

/// Node rotation whose −Z is `forward` and +Y is `up` made orthogonal to it.
fn camera_rotation(forward: Vec3, up: Vec3) -> Quat {
    let f = forward.normalize_or(Vec3::NEG_Z);
    let right = f.cross(up).try_normalize().unwrap_or_else(|| f.any_orthonormal_vector());
    let up = right.cross(f);
    Quat::from_mat3(&Mat3::from_cols(right, up, -f)).normalize()
}

fn bytes_of3(v: &[Vec3]) -> Vec<u8> {
    v.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect()
}

fn bytes_of2(v: &[Vec2]) -> Vec<u8> {
    v.iter().flat_map(|p| p.to_array()).flat_map(f32::to_le_bytes).collect()
}

fn encode_png(pixels: &[u8], w: u32, h: u32, ty: ExtendedColorType) -> image::ImageResult<Vec<u8>> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png).write_image(pixels, w, h, ty)?;
    Ok(png)
}

/// Percent-encodes everything but RFC 3986 unreserved characters.
fn uri_encode(s: &str) -> String {
    s.bytes()
        .map(|c| match c {
            b'A'..=b'Z' | b'a'..=b'z' | b'0'..=b'9' | b'-' | b'.' | b'_' | b'~' => (c as char).to_string(),
            _ => format!("%{c:02X}"),
        })
        .collect()
}

/// GLB 2.0 container: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
fn assemble_glb(root: &Value, bin: &[u8]) -> Vec<u8> {
    let mut json = serde_json::to_vec(root).unwrap_or_default();
    json.resize(json.len().next_multiple_of(4), b' ');
    let mut bin = bin.to_vec();
    bin.resize(bin.len().next_multiple_of(4), 0);
    let total = 12 + 8 + json.len() + if bin.is_empty() { 0 } else { 8 + bin.len() };
    let mut out = Vec::with_capacity(total);
    out.extend_from_slice(b"glTF");
    out.extend_from_slice(&2u32.to_le_bytes());
    out.extend_from_slice(&(total as u32).to_le_bytes());
    out.extend_from_slice(&(json.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&json);
    if !bin.is_empty() {
        out.extend_from_slice(&(bin.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&bin);
    }
    out
}

/// An area light as a node whose extras describe it (glTF has no area lights): emits along
/// the node's −Z, a rectangle's width along its +X.
fn area_light_node(l: &lumel_scene::Light, rotation: Quat) -> serde_json::Value {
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
    json!({
        "name": l.name,
        "translation": l.position.to_array(),
        "rotation": rotation.normalize().to_array(),
        "extras": { "lumel_area_light": area },
    })
}
