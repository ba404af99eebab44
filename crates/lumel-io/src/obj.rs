//! Wavefront OBJ + MTL import.
//!
//! OBJ texture coordinates have their origin at the bottom left; glTF's (and ours) at the top
//! left, so `v` is flipped to `1 - v` on the way in.

use crate::fs::sandbox::{guarded, LoadOptions, MemoryFiles, Sandbox};
use crate::gltf::import::geometry::{check_indices, drop_degenerate, finish_normals};
use crate::{Error, Result};
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{AlphaMode, Material, Mesh, Scene, Texture, TextureRef, UvTransform};
use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};

/// Loads an `.obj` file and the `.mtl` libraries it names (inside its folder).
pub fn load(path: &Path) -> Result<Scene> {
    load_with(path, &LoadOptions::default())
}

/// [`load`] with the folders its libraries and textures may come from and a memory budget.
pub fn load_with(path: &Path, opts: &LoadOptions) -> Result<Scene> {
    let bad = |m: String| Error::invalid(path, m);
    let text = std::fs::read(path).map_err(|e| bad(format!("cannot read file: {e}")))?;
    let sandbox = Sandbox::new(path, opts).map_err(|e| bad(e.into()))?;
    load_bytes(path, &text, &sandbox, path.parent().unwrap_or(Path::new("")))
}

/// Loads an OBJ from its bytes, its `mtllib` and `map_*` files resolved in `files` rather
/// than on disk; `name` is for messages.
pub fn load_from_memory(name: &Path, bytes: &[u8], files: MemoryFiles, max_memory: u64) -> Result<Scene> {
    load_bytes(name, bytes, &Sandbox::in_memory(files, max_memory), Path::new(""))
}

fn load_bytes(path: &Path, text: &[u8], sandbox: &Sandbox, dir: &Path) -> Result<Scene> {
    let bad = |m: String| Error::invalid(path, m);
    // Parsed, a line of text becomes at most a few times its size in vertices and indices.
    sandbox.charge((text.len() as u64).saturating_mul(4), "the parsed file").map_err(|e| bad(e.into()))?;
    check_finite_lines(path, text)?;
    check_face_indices(path, text)?;

    // tobj merges libraries; remember which file each material came from and the first failure.
    let libraries: RefCell<Vec<(PathBuf, usize)>> = RefCell::new(Vec::new());
    let mtl_error: RefCell<Option<String>> = RefCell::new(None);
    let loader = |name: &Path| {
        let fail = |m: String, e: tobj::LoadError| {
            mtl_error.borrow_mut().get_or_insert(m);
            Err(e)
        };
        let uri = name.to_string_lossy().replace('\\', "/");
        let read = sandbox.resolve(dir, &uri, &uri).and_then(|f| Ok((sandbox.read_resolved(&f, &uri)?, f)));
        let (bytes, file) = match read {
            Ok(b) => b,
            Err(e) => {
                let m = format!("material library: {e}");
                return fail(m, tobj::LoadError::OpenFileFailed);
            }
        };
        if let Err(m) = check_mtl(&bytes) {
            return fail(format!("material library \"{uri}\": {m}"), tobj::LoadError::MaterialParseError);
        }
        let parsed = guarded("MTL parser", || {
            tobj::load_mtl_buf(&mut std::io::Cursor::new(bytes)).map_err(|e| e.to_string())
        });
        match parsed {
            Ok((mats, map)) => {
                libraries.borrow_mut().push((file, mats.len()));
                Ok((mats, map))
            }
            Err(e) => fail(
                format!("material library \"{}\": {e}", name.display()),
                tobj::LoadError::MaterialParseError,
            ),
        }
    };
    let options = tobj::LoadOptions { triangulate: true, single_index: false, ..Default::default() };
    let (models, materials) = guarded("OBJ parser", || {
        tobj::load_obj_buf(&mut std::io::Cursor::new(text), &options, loader)
            .map_err(|e| describe_obj_error(text, e))
    })
    .map_err(bad)?;
    if let Some(m) = mtl_error.into_inner() {
        return Err(bad(m));
    }
    let materials = materials.map_err(|e| bad(format!("material library: {e}")))?;

    let mut scene = Scene {
        name: path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(),
        source: Some(path.to_path_buf()),
        ..Default::default()
    };
    let mut textures = TextureCache { path, sandbox, files: HashMap::new() };
    let mut first = 0;
    for (file, count) in libraries.into_inner() {
        let mtl_dir = file.parent().unwrap_or(Path::new("")).to_path_buf();
        for m in materials.iter().skip(first).take(count) {
            let material = convert_material(&mut textures, &mut scene, &mtl_dir, m)?;
            scene.materials.push(material);
        }
        first += count;
    }
    let mut default_material = None;
    let mut node_of: HashMap<&str, (usize, usize)> = HashMap::new();
    for model in &models {
        let material = match model.mesh.material_id.filter(|&i| i < scene.materials.len()) {
            Some(i) => i,
            None => *default_material.get_or_insert_with(|| {
                scene.materials.push(Material { name: "default".into(), ..Default::default() });
                scene.materials.len() - 1
            }),
        };
        // Each object or group is a node; tobj splits one by material into models of its name.
        let node = *node_of.entry(model.name.as_str()).or_insert_with(|| {
            let (name, mesh) = (Some(model.name.clone()), Some(scene.nodes.len()));
            let mesh_name = name.clone();
            scene.nodes.push(lumel_scene::Node { name, mesh, mesh_name, ..Default::default() });
            (scene.nodes.len() - 1, 0)
        });
        let (node, primitive) = node;
        node_of.insert(model.name.as_str(), (node, primitive + 1));
        let mut mesh = convert_mesh(path, model, material)?;
        mesh.origin = Some(lumel_scene::Origin { node, primitive });
        scene.meshes.push(mesh);
    }
    scene.degenerate_triangles = drop_degenerate(&mut scene);
    Ok(scene)
}

/// One vertex per distinct (position, uv, normal) index triple of the faces.
fn convert_mesh(path: &Path, model: &tobj::Model, material: usize) -> Result<Mesh> {
    let m = &model.mesh;
    let label = format!("object \"{}\"", model.name);
    let corners = m.indices.len();
    let has_uv = m.texcoord_indices.len() == corners && !m.texcoords.is_empty();
    let has_n = m.normal_indices.len() == corners && !m.normals.is_empty();
    let (np, nt, nn) = (m.positions.len() / 3, m.texcoords.len() / 2, m.normals.len() / 3);
    let mut out = Mesh { name: model.name.clone(), material, ..Default::default() };
    let mut uv1 = Vec::new();
    let mut seen: HashMap<(u32, u32, u32), u32> = HashMap::new();
    for k in 0..corners {
        let p = m.indices[k];
        let t = if has_uv { m.texcoord_indices[k] } else { u32::MAX };
        let n = if has_n { m.normal_indices[k] } else { u32::MAX };
        let range = |i: u32, len: usize, what: &str| {
            if i != u32::MAX && i as usize >= len {
                Err(Error::invalid(path, format!("{label}: {what} index {i} is out of range of {len}")))
            } else {
                Ok(())
            }
        };
        range(p, np, "position")?;
        range(t, nt, "texcoord")?;
        range(n, nn, "normal")?;
        let next = out.positions.len() as u32;
        let v = *seen.entry((p, t, n)).or_insert_with(|| {
            let (p, t, n) = (p as usize, t as usize, n as usize);
            out.positions.push(Vec3::from_slice(&m.positions[3 * p..3 * p + 3]));
            uv1.push(if has_uv {
                Vec2::new(m.texcoords[2 * t], 1.0 - m.texcoords[2 * t + 1])
            } else {
                Vec2::ZERO
            });
            if has_n {
                out.normals.push(Vec3::from_slice(&m.normals[3 * n..3 * n + 3]));
            }
            next
        });
        out.indices.push(v);
    }
    out.uv0 = uv1;
    check_indices(path, &label, &out.indices, out.positions.len())?;
    finish_normals(&mut out);
    Ok(out)
}

struct TextureCache<'a> {
    path: &'a Path,
    sandbox: &'a Sandbox,
    files: HashMap<(PathBuf, Option<PathBuf>), usize>,
}

impl TextureCache<'_> {
    fn read(&self, material: &str, key: &str, file: &Path, name: &str) -> Result<image::DynamicImage> {
        let what = format!("material \"{material}\" {key}");
        let bad = |m: String| Error::invalid(self.path, format!("{what}: {m}"));
        let real = self.sandbox.resolve(file, name, name).map_err(|e| bad(e.into()))?;
        let bytes = self.sandbox.read_resolved(&real, name).map_err(|e| bad(e.into()))?;
        self.sandbox.decode_image(&bytes).map_err(|e| bad(format!("\"{name}\": {e}")))
    }

    /// Base colour texture from `map_Kd`, with `map_d` (if any) moved into its alpha channel.
    fn base(
        &mut self,
        scene: &mut Scene,
        material: &str,
        kd: Option<(PathBuf, String)>,
        d: Option<(PathBuf, String)>,
    ) -> Result<usize> {
        let file = |t: &(PathBuf, String)| t.0.join(&t.1);
        let key = (kd.as_ref().map(file).unwrap_or_default(), d.as_ref().map(file));
        if let Some(&i) = self.files.get(&key) {
            return Ok(i);
        }
        let mut rgba = match &kd {
            Some((file, name)) => self.read(material, "map_Kd", file, name)?.to_rgba8(),
            None => image::RgbaImage::from_pixel(1, 1, image::Rgba([255; 4])),
        };
        if let Some((file, name)) = &d {
            let mut mask = self.read(material, "map_d", file, name)?.to_luma8();
            if kd.is_none() {
                rgba = image::RgbaImage::from_pixel(mask.width(), mask.height(), image::Rgba([255; 4]));
            }
            if mask.dimensions() != rgba.dimensions() {
                mask = image::imageops::resize(
                    &mask,
                    rgba.width(),
                    rgba.height(),
                    image::imageops::FilterType::Triangle,
                );
            }
            for (px, a) in rgba.pixels_mut().zip(mask.pixels()) {
                px.0[3] = a.0[0];
            }
        }
        let name = kd.as_ref().or(d.as_ref()).map(|k| k.1.to_string()).unwrap_or_default();
        scene.textures.push(Texture {
            name,
            width: rgba.width(),
            height: rgba.height(),
            srgb: true,
            rgba8: rgba.into_raw(),
        });
        self.files.insert(key, scene.textures.len() - 1);
        Ok(scene.textures.len() - 1)
    }
}

/// The file name of a texture statement, skipping `-option value` flags before it, with the
/// folder it is relative to.
fn texture_file(dir: &Path, statement: &str) -> (PathBuf, String) {
    let name = match statement.starts_with('-') {
        true => statement.split_whitespace().last().unwrap_or(statement),
        false => statement,
    };
    (dir.to_path_buf(), name.replace('\\', "/"))
}

fn convert_material(
    cache: &mut TextureCache,
    scene: &mut Scene,
    dir: &Path,
    m: &tobj::Material,
) -> Result<Material> {
    let rgb = Vec3::from(m.diffuse.unwrap_or([1.0; 3]));
    let tr = m.unknown_param.get("Tr").and_then(|t| t.trim().parse::<f32>().ok());
    let alpha = m.dissolve.or(tr.map(|t| 1.0 - t)).unwrap_or(1.0).clamp(0.0, 1.0);
    let kd = m.diffuse_texture.as_deref().map(|s| texture_file(dir, s));
    let d = m.dissolve_texture.as_deref().map(|s| texture_file(dir, s));
    let alpha_mode = match (&d, alpha < 1.0) {
        (Some(_), _) => AlphaMode::Mask(0.5),
        (None, true) => AlphaMode::Blend,
        (None, false) => AlphaMode::Opaque,
    };
    let base_color_texture = if kd.is_some() || d.is_some() {
        let texture = cache.base(scene, &m.name, kd, d)?;
        Some(TextureRef { texture, tex_coord: 0, transform: UvTransform::default() })
    } else {
        None
    };
    Ok(Material {
        name: m.name.clone(),
        base_color: Vec4::new(rgb.x, rgb.y, rgb.z, alpha),
        base_color_texture,
        alpha_mode,
        emissive: Vec3::from(m.emissive.unwrap_or([0.0; 3])),
        ..Default::default()
    })
}

/// Rejects the MTL lines tobj cannot read safely, a colour (`Ka`, `Kd`, `Ks`, `Ke`) with
/// fewer than three numbers makes it panic, and numbers out of their range: `Kd` in [0, 1];
/// `Ka`, `Ks`, `Ke` and `Ns` finite and ≥ 0; `d` and `Tr` in [0, 1]; `Ni` finite. The error
/// names the line, the key, the value and the range.
fn check_mtl(text: &[u8]) -> std::result::Result<(), String> {
    const UNIT: (f32, f32, &str) = (0.0, 1.0, "in [0, 1]");
    const NON_NEGATIVE: (f32, f32, &str) = (0.0, f32::MAX, "a finite number ≥ 0");
    const FINITE: (f32, f32, &str) = (f32::MIN, f32::MAX, "a finite number");
    for (no, line) in String::from_utf8_lossy(text).lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(key) = words.next() else { continue };
        let values: Vec<&str> = words.collect();
        let (count, (lo, hi, range)) = match key {
            "Kd" => (3, UNIT),
            "Ka" | "Ks" | "Ke" => (3, NON_NEGATIVE),
            "d" | "Tr" => (1, UNIT),
            "Ns" => (1, NON_NEGATIVE),
            "Ni" => (1, FINITE),
            _ => continue,
        };
        if count == 3 && values.len() < 3 {
            return Err(format!("line {}: \"{key}\" has {} values, expected r g b", no + 1, values.len()));
        }
        // tobj reads the first `count` words as numbers (a word that is none fails there).
        for w in values.iter().take(count) {
            if let Ok(x) = w.parse::<f32>() {
                if !(x.is_finite() && (lo..=hi).contains(&x)) {
                    return Err(format!("line {}: \"{key}\" value \"{w}\" is not {range}", no + 1));
                }
            }
        }
    }
    Ok(())
}

/// Rejects NaN or infinite numbers on `v`, `vt` and `vn` lines, naming the line.
fn check_finite_lines(path: &Path, text: &[u8]) -> Result<()> {
    for (no, line) in String::from_utf8_lossy(text).lines().enumerate() {
        let mut words = line.split_whitespace();
        let Some(key @ ("v" | "vt" | "vn")) = words.next() else {
            continue;
        };
        for w in words {
            if w.parse::<f32>().is_ok_and(|x| !x.is_finite()) {
                return Err(Error::invalid(
                    path,
                    format!(
                        "line {}: \"{key}\" has a non-finite value \"{w}\" (expected a finite number)",
                        no + 1
                    ),
                ));
            }
        }
    }
    Ok(())
}

/// tobj reports out-of-range face indices without a place; find the first offending face line.
fn describe_obj_error(text: &[u8], e: tobj::LoadError) -> String {
    use tobj::LoadError::*;
    let slot = match e {
        FaceVertexOutOfBounds => 0,
        FaceTexCoordOutOfBounds => 1,
        FaceNormalOutOfBounds => 2,
        other => return format!("cannot parse OBJ: {other}"),
    };
    face_index_problem(&String::from_utf8_lossy(text), &[slot])
        .unwrap_or_else(|| format!("cannot parse OBJ: {e}"))
}

/// Refuses face and line indices outside the elements the file defines, before tobj sees
/// them: it multiplies them unchecked (an index near 2⁶³ overflows).
fn check_face_indices(path: &Path, text: &[u8]) -> Result<()> {
    match face_index_problem(&String::from_utf8_lossy(text), &[0, 1, 2]) {
        Some(m) => Err(Error::invalid(path, m)),
        None => Ok(()),
    }
}

/// The first `f` or `l` corner whose vertex, texcoord or normal index (the `slots` of
/// `v/vt/vn`) is not one the file defines: 1..=count, or negative, counting back from the last
/// one defined so far.
fn face_index_problem(text: &str, slots: &[usize]) -> Option<String> {
    const WHAT: [&str; 3] = ["vertex", "texcoord", "normal"];
    let mut totals = [0i64; 3];
    for line in text.lines() {
        match line.split_whitespace().next() {
            Some("v") => totals[0] += 1,
            Some("vt") => totals[1] += 1,
            Some("vn") => totals[2] += 1,
            _ => {}
        }
    }
    let mut seen = [0i64; 3];
    for (no, line) in text.lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => seen[0] += 1,
            Some("vt") => seen[1] += 1,
            Some("vn") => seen[2] += 1,
            Some("f" | "l") => {
                for corner in words {
                    for &slot in slots {
                        let Some(Ok(i)) =
                            corner.split('/').nth(slot).filter(|s| !s.is_empty()).map(str::parse::<i64>)
                        else {
                            continue;
                        };
                        let resolved = if i < 0 { seen[slot] + i + 1 } else { i };
                        if resolved < 1 || resolved > totals[slot] {
                            return Some(format!(
                                "line {}: face {} index {i} is out of range ({} defined)",
                                no + 1,
                                WHAT[slot],
                                totals[slot]
                            ));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    None
}
