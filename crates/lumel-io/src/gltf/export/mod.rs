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
//! Baked irradiance probes travel as the root extension `LUMEL_light_probes`, each grid also
//! as a Bevy irradiance volume KTX2 beside the .glb ([`crate::gltf::light_probes`]).

use crate::{codec::hdr, fs::output_set, Error, Result};
use document::{uri_encode, Builder, Page};
use files::Files;
use gltf::json::texture::{MagFilter, MinFilter, WrappingMode};
use image::{ExtendedColorType, ImageEncoder};
use lumel_scene::{Lightmap, LightmapFilter, Scene, Sky};
use serde_json::{json, Map, Value};
use std::path::{Path, PathBuf};
use validate::validate;

mod document;
mod validate;

mod files;
mod light_probes;
mod lightmaps;
mod nodes;
pub use document::{BAKED_LIGHT, RGBM_EXTENSION};
pub use lightmaps::LightmapEncoding;

/// Settings of [`write_glb_with`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExportOptions {
    /// How the lightmap pages are stored.
    pub lightmap_encoding: LightmapEncoding,
    /// Writes one mesh per draw batch, in world space (the paper's merged G.L batches),
    /// rather than the scene's own nodes, each with its own meshes.
    pub merge_batches: bool,
}

/// What [`write_glb`] wrote.
#[derive(Clone, Debug)]
pub struct ExportReport {
    /// Bytes written over all files.
    pub bytes: u64,
    /// The .glb first, then the files beside it (lightmap pages, their direction pages, the
    /// sky map if any, then the Bevy irradiance volume of each probe grid).
    pub files: Vec<PathBuf>,
}

/// [`write_glb_with`] in the default encoding (BC6H KTX2 pages).
pub fn write_glb(scene: &Scene, path: &Path) -> Result<ExportReport> {
    write_glb_with(scene, path, &ExportOptions::default())
}

/// Writes `scene` as one .glb plus, per lightmap page, its HDR file beside it in the encoding
/// `opts` asks for (`<stem>.lightmap<i>.<hash>.ktx2` or `.exr`; none for RGBM, inside the
/// .glb, or PNG), a `<stem>.lightmap<i>.dir.<hash>.exr` for a page with a directional
/// lightmap, `<stem>.sky.<hash>.exr` for an environment-map sky and
/// `<stem>.irradiance<k>.<hash>.ktx2` for grid k of the baked light probes (a Bevy irradiance
/// volume, [`crate::codec::irradiance_volume`]; `<hash>` is the file's content hash), as one
/// set ([`output_set`]): an interrupted export leaves the previous set or the new one, whole.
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
    let mut files = Files::default();

    // Scene textures are glTF textures 0..n, lightmap pages follow.
    let base_sampler = b.push_sampler(MagFilter::Linear, MinFilter::LinearMipmapLinear, WrappingMode::Repeat);
    for t in &scene.textures {
        let png = encode_png(&t.rgba8, t.width, t.height, ExtendedColorType::Rgba8)
            .map_err(|e| Error::invalid(path, format!("texture \"{}\": cannot encode PNG: {e}", t.name)))?;
        b.push_texture(&png, &t.name, base_sampler);
    }
    let mut pages = Vec::new();
    for (i, lm) in scene.lightmaps.iter().enumerate() {
        pages.push(encode_page(&mut b, &mut files, lm, i, (path, &stem), opts)?);
    }
    files.hdr.append(&mut files.direction);

    for m in &scene.materials {
        b.push_material(m, &pages);
    }
    // A baked light is in the lightmaps: left active, every viewer would light it twice.
    let baked = !scene.lightmaps.is_empty();
    let placed = if opts.merge_batches {
        scene.meshes.iter().for_each(|m| b.push_mesh(m));
        nodes::Placed::default()
    } else {
        nodes::write(&mut b, scene, baked)
    };
    let loose = |flags: &[bool], i: usize| !flags.get(i).copied().unwrap_or(false);
    for (_, l) in scene.lights.iter().enumerate().filter(|(i, _)| loose(&placed.lights, *i)) {
        b.push_light(l, baked);
    }
    for (_, p) in scene.probes.iter().enumerate().filter(|(i, _)| loose(&placed.probes, *i)) {
        b.push_probe(p);
    }
    for (_, c) in scene.cameras.iter().enumerate().filter(|(i, _)| loose(&placed.cameras, *i)) {
        b.push_camera(c);
    }
    light_probes::placement_nodes(&mut b, scene, !opts.merge_batches);
    let extras = scene_extras(scene, &mut files, (path, &stem))?;
    light_probes::write(&mut b, scene, &mut files, (path, &stem))?;
    let (root, bin) = b.finish(&scene.name, extras);

    let json = gltf::json::serialize::to_vec(&root)
        .map_err(|e| Error::invalid(path, format!("cannot serialise the glTF JSON: {e}")))?;
    validate::finite_json(&json).map_err(|m| Error::invalid(path, m))?;
    let glb = assemble_glb(json, &bin);
    if glb.len() > u32::MAX as usize {
        return Err(Error::invalid(path, format!("{} bytes exceed the 4 GiB a GLB can hold", glb.len())));
    }
    let sidecars = files.sidecars;
    output_set::write(path, &glb, &sidecars, observe).map_err(|e| Error::io(path, e))?;
    let files = std::iter::once(path.to_path_buf()).chain(files.hdr.iter().map(|n| dir.join(n))).collect();
    let bytes = glb.len() as u64 + sidecars.iter().map(|(_, b)| b.len() as u64).sum::<u64>();
    Ok(ExportReport { bytes, files })
}

/// Lightmap page `i` as textures in `b` (the MOZ_lightmap PNG, its AO and direction pages,
/// the RGBM page) and files beside the .glb (its HDR and direction pages).
fn encode_page(
    b: &mut Builder,
    files: &mut Files,
    lm: &Lightmap,
    i: usize,
    (path, stem): (&Path, &str),
    opts: &ExportOptions,
) -> Result<Page> {
    let (png, intensity) = hdr::encode_lightmap_png(lm);
    let sampler = match lm.filter {
        LightmapFilter::Nearest => {
            b.push_sampler(MagFilter::Nearest, MinFilter::Nearest, WrappingMode::ClampToEdge)
        }
        _ => b.push_sampler(MagFilter::Linear, MinFilter::Linear, WrappingMode::ClampToEdge),
    };
    let texture = b.push_texture(&png, &format!("lightmap{i}"), sampler);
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
    let (hdr, sidecar) = lightmaps::encode_page(opts.lightmap_encoding, lm, i, (path, stem), b, sampler)?;
    if let Some((name, bytes)) = sidecar {
        files.hdr.push(name.clone());
        files.sidecars.push((name, bytes));
    }
    // The directional lightmap: exact RGBA EXR beside the .glb, RGBA8 PNG inside it.
    let direction = match hdr::direction_rgba8(lm) {
        Some(rgba) => {
            let png = encode_png(&rgba, lm.width, lm.height, ExtendedColorType::Rgba8).map_err(|e| {
                Error::invalid(path, format!("lightmap {i} direction: cannot encode PNG: {e}"))
            })?;
            let texture = b.push_texture(&png, &format!("lightmap{i}.dir"), sampler);
            let exr = hdr::encode_direction_exr(path, lm)?;
            let name = output_set::sidecar_name(stem, &format!("lightmap{i}.dir"), "exr", &exr);
            files.direction.push(name.clone());
            files.sidecars.push((name.clone(), exr));
            Some(json!({ "uri": uri_encode(&name), "index": texture, "texCoord": 1 }))
        }
        None => None,
    };
    // Mixed lighting's shadowmask: the runtime lights' visibility, RGBA8, linear.
    let shadowmask = match &lm.shadowmask {
        Some(mask) => {
            let bytes: Vec<u8> =
                mask.iter().flat_map(|m| m.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8)).collect();
            let png = encode_png(&bytes, lm.width, lm.height, ExtendedColorType::Rgba8).map_err(|e| {
                Error::invalid(path, format!("lightmap {i} shadowmask: cannot encode PNG: {e}"))
            })?;
            Some(b.push_texture(&png, &format!("shadowmask{i}"), sampler))
        }
        None => None,
    };
    Ok(Page { texture, ao, intensity, filter: lm.filter, hdr, direction, shadowmask })
}

/// The scene extras: `lumel_sky` (an environment map as an EXR beside the .glb, added to
/// `files`), `lumel_motions` and `lumel_billboards`.
fn scene_extras(scene: &Scene, files: &mut Files, (path, stem): (&Path, &str)) -> Result<Map<String, Value>> {
    let mut extras = Map::new();
    match &scene.sky {
        None => {}
        Some(Sky::Uniform(l)) => {
            extras.insert("lumel_sky".into(), json!({ "color": l.to_array() }));
        }
        Some(Sky::Map(map)) => {
            let page = Lightmap {
                width: map.width,
                height: map.height,
                texels: map.texels.clone(),
                ..Lightmap::new(1, 1, LightmapFilter::Bilinear)
            };
            let exr = hdr::encode_exr(&page, false).map_err(|e| Error::invalid(path, format!("sky: {e}")))?;
            let name = output_set::sidecar_name(stem, "sky", "exr", &exr);
            extras
                .insert("lumel_sky".into(), json!({ "uri": uri_encode(&name), "intensity": map.intensity }));
            files.hdr.push(name.clone());
            files.sidecars.push((name, exr));
        }
    }
    for (key, value) in [
        ("lumel_motions", crate::gltf::extras::motions(&scene.motions)),
        ("lumel_billboards", crate::gltf::extras::billboards(&scene.billboards)),
    ] {
        if let Some(v) = value {
            extras.insert(key.into(), v);
        }
    }
    Ok(extras)
}

fn encode_png(pixels: &[u8], w: u32, h: u32, ty: ExtendedColorType) -> image::ImageResult<Vec<u8>> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png).write_image(pixels, w, h, ty)?;
    Ok(png)
}

/// A GLB 2.0 container of glTF JSON `json` and buffer `bin`: the header, the JSON chunk
/// padded with spaces, the BIN chunk (when `bin` is not empty) padded with zeros.
///
/// ```
/// let glb = lumel_io::gltf::export::assemble_glb(br#"{"asset":{"version":"2.0"}}"#.to_vec(), &[1, 2]);
/// assert_eq!((&glb[..4], glb.len()), (&b"glTF"[..], 12 + 8 + 28 + 8 + 4));
/// ```
pub fn assemble_glb(mut json: Vec<u8>, bin: &[u8]) -> Vec<u8> {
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
