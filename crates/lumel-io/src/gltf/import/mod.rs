//! glTF 2.0 import (.gltf with external files or data URIs, .glb).
//!
//! Buffers and images are resolved here rather than by `gltf::import`, so every failure names
//! the file and the exact object (accessor, view, image) at fault.

mod buffers;
pub(crate) mod geometry;
mod light_probes;
mod lightmap;
mod lights;
mod materials;
mod sky;
pub(crate) mod values;

pub(crate) use buffers::percent_decode;

use crate::fs::sandbox::{LoadOptions, MemoryFiles, Sandbox};
use crate::{Error, Result};
use buffers::Accessors;
use geometry::{check_finite, check_indices, drop_degenerate, finish_normals, flip_winding, rgba_colors};
use glam::{Mat3, Mat4, Quat, Vec2, Vec3, Vec4};
use gltf::accessor::Dimensions;
use gltf::mesh::Mode;
use gltf::Semantic;
use lumel_scene::{Camera, Light, LightKind, Material, Mesh, Scene};
use std::path::Path;

/// glTF cameras may have an infinite far plane; the renderer needs a finite one.
const INFINITE_ZFAR: f32 = 1000.0;

/// Texel sizes a file may ask for, metres: from a hundredth of a millimetre to a kilometre.
const TEXEL_SIZES: std::ops::RangeInclusive<f64> = 1e-5..=1e3;

/// Loads a `.gltf` or `.glb` file into a world-space [`Scene`], its URIs confined to its folder.
pub fn load(path: &Path) -> Result<Scene> {
    load_with(path, &LoadOptions::default())
}

/// [`load`] with the folders its URIs may reach and a memory budget.
pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    let bytes = std::fs::read(path).map_err(|e| Error::invalid(path, format!("cannot read file: {e}")))?;
    let sandbox = Sandbox::new(path, opts).map_err(|m| Error::invalid(path, m))?;
    let dir = path.parent().unwrap_or(Path::new(""));
    load_bytes(path, &bytes, &sandbox, dir)
}

/// Loads a `.gltf` or `.glb` from its bytes, its URIs (buffers, images, lumel's EXR pages and
/// sky) resolved in `files` rather than on disk; `name` is for messages and the format.
pub fn load_from_memory(name: &Path, bytes: &[u8], files: MemoryFiles, max_memory: u64) -> Result<Scene> {
    load_bytes(name, bytes, &Sandbox::in_memory(files, max_memory), Path::new(""))
}

fn load_bytes(path: &Path, bytes: &[u8], sandbox: &Sandbox, dir: &Path) -> Result<Scene> {
    let size = format!("the file ({})", crate::fs::sandbox::bytes_text(bytes.len() as u64));
    sandbox.charge(bytes.len() as u64, &size).map_err(|m| Error::invalid(path, m))?;
    let is_glb_name = path.extension().is_some_and(|e| e.eq_ignore_ascii_case("glb"));
    let (json_bytes, bin) = if bytes.starts_with(b"glTF") || is_glb_name {
        buffers::split_glb(path, bytes)?
    } else {
        (bytes, None)
    };
    let json: serde_json::Value = serde_json::from_slice(json_bytes)
        .map_err(|e| Error::invalid(path, format!("malformed JSON: {e}")))?;
    let doc = parse_document(json_bytes).map_err(|m| Error::invalid(path, m))?;
    let buffers = buffers::load_buffers(&doc, path, sandbox, dir, bin)?;
    buffers::check_views(&doc, path)?;

    let mut scene = Scene {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        source: Some(path.to_path_buf()),
        ..Default::default()
    };
    let mut mats = materials::MaterialImporter::new(path, sandbox, dir, &doc, &json, &buffers);
    mats.load_all(&mut scene)?;
    let mut walk = Walk {
        path,
        accessors: Accessors { path, buffers: &buffers, sandbox },
        json: &json,
        lightmap_on_uv0: &mats.lightmap_on_uv0,
        default_material: None,
        skipped_primitives: 0,
    };
    walk.nodes(&doc, &mut scene)?;
    if let Some(index) = doc.default_scene().or_else(|| doc.scenes().next()).map(|s| s.index()) {
        scene.sky = sky::scene_sky(&json, index, sandbox, dir).map_err(|m| Error::invalid(path, m))?;
        scene.motions =
            crate::gltf::extras::read_motions(&json, index).map_err(|e| Error::invalid(path, e.0))?;
        if let Some(m) = scene.motions.iter().find(|m| !scene.meshes.iter().any(|x| x.name == m.mesh)) {
            return Err(Error::invalid(path, format!("lumel_motions: no mesh named \"{}\"", m.mesh)));
        }
    }
    scene.skipped_primitives = walk.skipped_primitives;
    if let Some(index) = doc.default_scene().or_else(|| doc.scenes().next()).map(|s| s.index()) {
        let mut sets =
            crate::gltf::extras::read_billboards(&json, index).map_err(|e| Error::invalid(path, e.0))?;
        for (i, set) in sets.iter_mut().enumerate() {
            set.sheet = mats.texture_index(&mut scene, set.sheet, true)?;
            set.validate(scene.textures.len())
                .map_err(|e| Error::invalid(path, format!("lumel_billboards[{i}]: {e}")))?;
        }
        scene.billboards = sets;
    }
    let accessors = Accessors { path, buffers: &buffers, sandbox };
    scene.light_probes = light_probes::read(&json, &doc, &accessors)?;
    scene.degenerate_triangles = drop_degenerate(&mut scene);
    lumel_scene::tangents::generate_missing(&mut scene);
    Ok(scene)
}

/// Parses and validates the glTF JSON. Missing POSITION min/max (required by the spec, often
/// omitted by exporters) is tolerated: the bounds are recomputed from the data anyway.
fn parse_document(json: &[u8]) -> std::result::Result<gltf::Document, String> {
    use gltf::json::validation::{Error, Validate};
    let root: gltf::json::Root =
        gltf::json::deserialize::from_slice(json).map_err(|e| format!("invalid glTF: {e}"))?;
    // gltf-json's check of POSITION's bounds indexes the accessor unchecked: out of range, it
    // panics, so that index is checked first.
    for (i, mesh) in root.meshes.iter().enumerate() {
        for (j, prim) in mesh.primitives.iter().enumerate() {
            let pos = prim.attributes.get(&gltf::json::validation::Checked::Valid(Semantic::Positions));
            if let Some(a) = pos.filter(|a| a.value() >= root.accessors.len()) {
                let n = root.accessors.len();
                return Err(format!(
                    "invalid glTF: meshes[{i}].primitives[{j}].attributes.POSITION: accessor {} does not exist ({n} accessors)",
                    a.value()
                ));
            }
        }
    }
    let mut errors = Vec::new();
    root.validate(&root, gltf::json::Path::new, &mut |path, error| {
        let p = path();
        let bounds = p.as_str().ends_with(".min") || p.as_str().ends_with(".max");
        if !(bounds && matches!(error, Error::Missing)) {
            errors.push(format!("{p}: {error}"));
        }
    });
    if !errors.is_empty() {
        let more = errors.len().saturating_sub(5);
        let more = if more > 0 { format!(" (and {more} more)") } else { String::new() };
        return Err(format!("invalid glTF: {}{more}", errors[..errors.len().min(5)].join("; ")));
    }
    Ok(gltf::Document::from_json_without_validation(root))
}

struct Walk<'a> {
    path: &'a Path,
    accessors: Accessors<'a>,
    json: &'a serde_json::Value,
    lightmap_on_uv0: &'a [bool],
    default_material: Option<usize>,
    /// Points and lines: nothing to bake.
    skipped_primitives: usize,
}

impl Walk<'_> {
    /// Visits the default scene (or the first, or every root node) depth first.
    fn nodes(&mut self, doc: &gltf::Document, scene: &mut Scene) -> Result<()> {
        let roots: Vec<gltf::Node> = match doc.default_scene().or_else(|| doc.scenes().next()) {
            Some(s) => s.nodes().collect(),
            None => {
                let mut child = vec![false; doc.nodes().len()];
                doc.nodes().flat_map(|n| n.children()).for_each(|c| child[c.index()] = true);
                doc.nodes().filter(|n| !child[n.index()]).collect()
            }
        };
        let mut visited = vec![false; doc.nodes().len()];
        let mut stack: Vec<(gltf::Node, Mat4, Option<usize>)> =
            roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY, None)).collect();
        while let Some((node, parent, parent_index)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(Error::invalid(
                    self.path,
                    format!("node {} is reached twice (the node hierarchy must be trees)", node.index()),
                ));
            }
            values::check_node(self.json, node.index()).map_err(|m| Error::invalid(self.path, m))?;
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            if !world.is_finite() {
                return Err(Error::invalid(
                    self.path,
                    format!(
                        "node {}: its world transform (its parents' times its own) is not finite",
                        node.index()
                    ),
                ));
            }
            let (translation, rotation, scale) = node.transform().decomposed();
            let extras = &self.json["nodes"][node.index()]["extras"];
            scene.nodes.push(lumel_scene::Node {
                name: node.name().map(str::to_string),
                parent: parent_index,
                translation: Vec3::from(translation),
                rotation: Quat::from_array(rotation),
                scale: Vec3::from(scale),
                mesh: node.mesh().map(|m| m.index()),
                mesh_name: node.mesh().and_then(|m| m.name().map(str::to_string)),
                extras: (!extras.is_null()).then(|| extras.to_string()),
                ..Default::default()
            });
            let at = scene.nodes.len() - 1;
            self.node(&node, world, at, scene)?;
            let children = node.children().collect::<Vec<_>>().into_iter().rev();
            stack.extend(children.map(|c| (c, world, Some(at))));
        }
        Ok(())
    }

    /// Reads node `node` (placed at `world`, kept as `scene.nodes[at]`): its mesh's
    /// primitives, light, camera, reflection probe and irradiance probe placement.
    fn node(&mut self, node: &gltf::Node, world: Mat4, at: usize, scene: &mut Scene) -> Result<()> {
        let node_name = node.name().map_or_else(|| format!("node{}", node.index()), str::to_string);
        let position = world.w_axis.truncate();
        let first_mesh = scene.meshes.len();
        if let Some(mesh) = node.mesh() {
            let many = mesh.primitives().len() > 1;
            for prim in mesh.primitives() {
                let mut name = mesh.name().map_or_else(|| node_name.clone(), str::to_string);
                if many {
                    name = format!("{name}.{}", prim.index());
                }
                if let Some(mut m) = self.primitive(&mesh, &prim, name, world, scene)? {
                    m.texel_size = self.texel_size(node.index(), mesh.index(), prim.material().index())?;
                    m.origin = Some(lumel_scene::Origin { node: at, primitive: prim.index() });
                    scene.meshes.push(m);
                }
            }
        }
        let lights = scene.lights.len();
        if let Some(light) = node.light() {
            let kind = match light.kind() {
                gltf::khr_lights_punctual::Kind::Point => LightKind::Point,
                gltf::khr_lights_punctual::Kind::Directional => LightKind::Directional,
                gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } => {
                    LightKind::Spot { inner_cone: inner_cone_angle, outer_cone: outer_cone_angle }
                }
            };
            lights::check_punctual(self.json, light.index()).map_err(|m| Error::invalid(self.path, m))?;
            scene.lights.push(Light {
                name: light.name().map_or_else(|| node_name.clone(), str::to_string),
                kind,
                color: Vec3::from(light.color()),
                intensity: light.intensity(),
                range: light.range(),
                position,
                direction: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
                radius: lights::punctual_radius(self.json, light.index())
                    .map_err(|m| Error::invalid(self.path, m))?,
                runtime: lights::shadowmask_channel(self.json, light.index(), node.index())
                    .map_err(|m| Error::invalid(self.path, m))?,
            });
        }
        let baked = lights::baked_light(self.json, node.index(), &node_name, world);
        if let Some(light) = baked.map_err(|m| Error::invalid(self.path, m))? {
            scene.lights.push(light);
        }
        let area = lights::area_light(self.json, node.index(), &node_name, world);
        if let Some(light) = area.map_err(|m| Error::invalid(self.path, m))? {
            scene.lights.push(light);
        }
        if scene.lights.len() > lights {
            scene.nodes[at].light = Some(lights);
        }
        let probe = crate::gltf::probes::probe_from_node(self.json, node.index(), &node_name, world);
        if let Some(probe) = probe.map_err(|e| Error::invalid(self.path, e.0))? {
            scene.nodes[at].probe = Some(scene.probes.len());
            scene.probes.push(probe);
        }
        if crate::gltf::light_probes::probe_lit(self.json, node.index())
            .map_err(|e| Error::invalid(self.path, e.0))?
        {
            let names = scene.meshes[first_mesh..].iter().map(|m| m.name.clone()).collect::<Vec<_>>();
            scene.probe_lit.extend(names);
        }
        let volume = crate::gltf::light_probes::volume_from_node(self.json, node.index(), &node_name, world);
        scene.probe_volumes.extend(volume.map_err(|e| Error::invalid(self.path, e.0))?);
        let point = crate::gltf::light_probes::point_from_node(self.json, node.index(), &node_name, world);
        scene.probe_points.extend(point.map_err(|e| Error::invalid(self.path, e.0))?);
        if let Some(camera) = node.camera() {
            values::check_camera(self.json, camera.index()).map_err(|m| Error::invalid(self.path, m))?;
            if let gltf::camera::Projection::Perspective(p) = camera.projection() {
                scene.nodes[at].camera = Some(scene.cameras.len());
                scene.cameras.push(Camera {
                    name: camera.name().map_or_else(|| node_name.clone(), str::to_string),
                    position,
                    forward: world.transform_vector3(Vec3::NEG_Z).normalize_or(Vec3::NEG_Z),
                    up: world.transform_vector3(Vec3::Y).normalize_or(Vec3::Y),
                    yfov: p.yfov(),
                    znear: p.znear(),
                    zfar: p.zfar().unwrap_or(INFINITE_ZFAR),
                });
            }
        }
        Ok(())
    }

    /// The lightmap texel size override of a primitive: `extras.lumel_texel_size` of its node,
    /// else of its mesh, else of its material.
    fn texel_size(&self, node: usize, mesh: usize, material: Option<usize>) -> Result<Option<f32>> {
        let j = self.json;
        let mut places = vec![
            (&j["nodes"][node], format!("nodes/{node}")),
            (&j["meshes"][mesh], format!("meshes/{mesh}")),
        ];
        if let Some(m) = material {
            places.push((&j["materials"][m], format!("materials/{m}")));
        }
        for (value, what) in places {
            let v = &value["extras"]["lumel_texel_size"];
            if v.is_null() {
                continue;
            }
            return match v.as_f64() {
                Some(t) if TEXEL_SIZES.contains(&t) => Ok(Some(t as f32)),
                _ => Err(Error::invalid(
                    self.path,
                    format!(
                        "/{what}/extras/lumel_texel_size: {v} is not a texel size in [{}, {}] metres",
                        TEXEL_SIZES.start(),
                        TEXEL_SIZES.end()
                    ),
                )),
            };
        }
        Ok(None)
    }

    fn primitive(
        &mut self,
        mesh: &gltf::Mesh,
        prim: &gltf::Primitive,
        name: String,
        world: Mat4,
        scene: &mut Scene,
    ) -> Result<Option<Mesh>> {
        let mesh_label = match mesh.name() {
            Some(n) => format!("mesh \"{n}\" primitive {}", prim.index()),
            None => format!("mesh {} primitive {}", mesh.index(), prim.index()),
        };
        if matches!(prim.mode(), Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip) {
            self.skipped_primitives += 1;
            return Ok(None);
        }
        let acc = &self.accessors;
        let pos_acc = prim
            .get(&Semantic::Positions)
            .ok_or_else(|| Error::invalid(self.path, format!("{mesh_label} has no POSITION attribute")))?;
        let label = |s: &str| format!("{s} of {mesh_label}");
        let positions = vec3s(&acc.floats(&pos_acc, &label("POSITION"), Dimensions::Vec3)?);
        check_finite(
            self.path,
            &format!("accessor {} ({})", pos_acc.index(), label("POSITION")),
            &positions,
        )?;
        let n = positions.len();
        let attr = |sem: Semantic, dims: Dimensions, what: &str| -> Result<Option<Vec<f32>>> {
            let Some(a) = prim.get(&sem) else {
                return Ok(None);
            };
            let v = acc.floats(&a, &label(what), dims)?;
            if v.len() != n * dims.multiplicity() {
                return Err(Error::invalid(
                    self.path,
                    format!(
                        "accessor {} ({}) has {} elements but POSITION has {n}",
                        a.index(),
                        label(what),
                        a.count()
                    ),
                ));
            }
            if let Some(i) = v.iter().position(|c| !c.is_finite()) {
                let msg = format!(
                    "accessor {} ({}): element {} is not finite",
                    a.index(),
                    label(what),
                    i / dims.multiplicity()
                );
                return Err(Error::invalid(self.path, msg));
            }
            Ok(Some(v))
        };
        let normals = attr(Semantic::Normals, Dimensions::Vec3, "NORMAL")?.map(|v| vec3s(&v));
        let uv0 = attr(Semantic::TexCoords(0), Dimensions::Vec2, "TEXCOORD_0")?.map(|v| vec2s(&v));
        let mut uv1 = attr(Semantic::TexCoords(1), Dimensions::Vec2, "TEXCOORD_1")?.map(|v| vec2s(&v));
        let tangents = attr(Semantic::Tangents, Dimensions::Vec4, "TANGENT")?;
        let colors = match prim.get(&Semantic::Colors(0)).map(|a| a.dimensions()) {
            None => None,
            Some(dims @ (Dimensions::Vec3 | Dimensions::Vec4)) => {
                attr(Semantic::Colors(0), dims, "COLOR_0")?.map(|v| rgba_colors(&v, dims.multiplicity()))
            }
            Some(dims) => {
                let m = format!("{} has type {dims:?}, expected VEC3 or VEC4", label("COLOR_0"));
                return Err(Error::invalid(self.path, m));
            }
        };
        let mut indices = match prim.indices() {
            Some(ia) => {
                let what = format!("accessor {} ({})", ia.index(), label("indices"));
                let ix = acc.indices(&ia, &label("indices"))?;
                if let Some(i) = ix.iter().position(|&v| v as usize >= n) {
                    let msg =
                        format!("{what}: index {} at position {i} is out of range of {n} vertices", ix[i]);
                    return Err(Error::invalid(self.path, msg));
                }
                ix
            }
            None => (0..n as u32).collect(),
        };
        indices = match prim.mode() {
            Mode::TriangleStrip => strip_to_list(&indices),
            Mode::TriangleFan => fan_to_list(&indices),
            _ => indices,
        };
        check_indices(self.path, &mesh_label, &indices, n)?;

        let world_positions: Vec<Vec3> = positions.iter().map(|&p| world.transform_point3(p)).collect();
        check_finite(self.path, &format!("{mesh_label} in world space"), &world_positions)?;
        let linear = Mat3::from_mat4(world);
        if linear.determinant() < 0.0 {
            flip_winding(&mut indices);
        }
        let normal_matrix = linear.inverse().transpose();
        let normals = match normals {
            Some(ns) if normal_matrix.is_finite() => ns.iter().map(|&v| normal_matrix * v).collect(),
            _ => Vec::new(),
        };
        let tangents = match tangents {
            Some(t) => Some(
                world_tangents(&t, linear)
                    .map_err(|m| Error::invalid(self.path, format!("{}: {m}", label("TANGENT"))))?,
            ),
            None => None,
        };
        let material = match prim.material().index() {
            Some(i) => i,
            None => *self.default_material.get_or_insert_with(|| {
                scene.materials.push(Material { name: "default".into(), ..Default::default() });
                scene.materials.len() - 1
            }),
        };
        let uv0 = uv0.unwrap_or_else(|| vec![Vec2::ZERO; n]);
        if self.lightmap_on_uv0.get(material).copied().unwrap_or(false) {
            uv1 = Some(uv0.clone());
        }
        let mut out = Mesh {
            name,
            material,
            positions: world_positions,
            normals,
            uv0,
            uv1,
            colors,
            tangents,
            indices,
            texel_size: None,
            ..Default::default()
        };
        finish_normals(&mut out);
        Ok(Some(out))
    }
}

/// TANGENT values (xyz unit, w = ±1) taken to world space by `linear`: xyz as a direction, w
/// flipped by a mirroring transform so the bitangent cross(n, t)·w keeps its direction.
fn world_tangents(v: &[f32], linear: Mat3) -> std::result::Result<Vec<Vec4>, String> {
    let mirror = if linear.determinant() < 0.0 { -1.0 } else { 1.0 };
    v.chunks_exact(4)
        .enumerate()
        .map(|(i, t)| {
            let xyz = Vec3::from_slice(&t[..3]);
            if (xyz.length() - 1.0).abs() > 0.01 || (t[3].abs() - 1.0).abs() > 0.01 {
                return Err(format!(
                    "element {i} ({}, {}, {}, {}) is not a unit vector with w = ±1",
                    t[0], t[1], t[2], t[3]
                ));
            }
            let w = (linear * xyz).try_normalize().ok_or(format!("element {i} vanishes in world space"))?;
            Ok(w.extend(t[3].signum() * mirror))
        })
        .collect()
}

fn vec3s(v: &[f32]) -> Vec<Vec3> {
    v.chunks_exact(3).map(Vec3::from_slice).collect()
}

fn vec2s(v: &[f32]) -> Vec<Vec2> {
    v.chunks_exact(2).map(Vec2::from_slice).collect()
}

/// Triangle strip to list, alternating winding so every triangle keeps the strip's facing.
fn strip_to_list(ix: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for (k, w) in ix.windows(3).enumerate() {
        if k % 2 == 0 {
            out.extend([w[0], w[1], w[2]]);
        } else {
            out.extend([w[1], w[0], w[2]]);
        }
    }
    out
}

fn fan_to_list(ix: &[u32]) -> Vec<u32> {
    let mut out = Vec::new();
    for w in ix.get(1..).unwrap_or(&[]).windows(2) {
        out.extend([ix[0], w[0], w[1]]);
    }
    out
}
