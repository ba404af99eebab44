//! Writes the fuzzers' small assets and seed inputs (`fuzz/README.md`):
//! `cargo run -p lumel-io --example fuzz_seeds -- fuzz`.
//!
//! `fuzz/assets/` holds the files the in-memory loaders may name (`a.bin`, `t.png`, `t.jpg`,
//! `l.exr`, `l.ktx2`, `d.exr`, `s.exr`, `s.hdr`); `fuzz/seeds/<target>/` a few valid inputs each: a
//! .glb as `write_glb` writes it (its sidecars renamed to the assets), the same as .gltf JSON
//! with external and data URIs, OBJ + MTL, a manifest using every table, the images.

use base64::Engine;
use glam::{Vec2, Vec3, Vec4};
use image::{ExtendedColorType, ImageEncoder};
use lumel_io::{codec::bc6h, codec::hdr, gltf::export as gltf_export};
use lumel_scene::*;
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

fn main() {
    let root = PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "fuzz".into()));
    let assets = root.join("assets");
    let corpus = |t: &str| {
        let d = root.join("seeds").join(t);
        std::fs::create_dir_all(&d).unwrap();
        d
    };
    std::fs::create_dir_all(&assets).unwrap();
    let write = |dir: &Path, name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes).unwrap();

    let page = page();
    let png = encode(&[255, 0, 0, 255, 0, 255, 0, 128, 0, 0, 255, 255, 255, 255, 255, 0], 2, 2);
    let jpg = jpeg();
    let lexr = hdr::encode_exr(&page, false).unwrap();
    let lktx2 = bc6h::encode_ktx2(&page, true).unwrap();
    let dexr = hdr::encode_direction_exr(Path::new("d.exr"), &page).unwrap();
    let sky = sky_map();
    let sexr = hdr::encode_exr(
        &Lightmap {
            width: 4,
            height: 2,
            texels: sky.texels.clone(),
            ..Lightmap::new(1, 1, LightmapFilter::Nearest)
        },
        false,
    )
    .unwrap();
    let shdr = radiance(&sky);

    // The .glb write_glb makes of a one-quad scene, its sidecars renamed to the assets.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("seed.glb");
    gltf_export::write_glb(&scene(&page, &sky), &out).unwrap();
    let (mut doc, bin) = split_glb(&std::fs::read(&out).unwrap());
    doc["materials"][0]["extras"]["lumel_lightmap_hdr"] = json!("l.exr");
    doc["materials"][0]["extras"]["lumel_lightmap_direction"]["uri"] = json!("d.exr");
    doc["scenes"][0]["extras"]["lumel_sky"]["uri"] = json!("s.exr");
    let glb = join_glb(&doc, &bin);

    for (name, bytes) in [
        ("a.bin", &bin),
        ("t.png", &png),
        ("t.jpg", &jpg),
        ("l.exr", &lexr),
        ("l.ktx2", &lktx2),
        ("d.exr", &dexr),
        ("s.exr", &sexr),
        ("s.hdr", &shdr),
    ] {
        write(&assets, name, bytes);
    }

    let gltf = corpus("gltf");
    write(&gltf, "scene.glb", &glb);
    // The same naming the default BC6H KTX2 page.
    let mut ktx2 = doc.clone();
    ktx2["materials"][0]["extras"]["lumel_lightmap_hdr"] = json!("l.ktx2");
    write(&gltf, "ktx2.glb", &join_glb(&ktx2, &bin));
    // The same as JSON: the buffer in a.bin, the base texture in t.png, the sky in s.hdr.
    let mut external = doc.clone();
    external["buffers"][0]["uri"] = json!("a.bin");
    external["images"][0] = json!({ "uri": "t.png" });
    external["scenes"][0]["extras"]["lumel_sky"]["uri"] = json!("s.hdr");
    write(&gltf, "external.gltf", &serde_json::to_vec(&external).unwrap());
    // And with the buffer as a data URI.
    let mut inline = doc.clone();
    let b64 = base64::engine::general_purpose::STANDARD.encode(&bin);
    inline["buffers"][0]["uri"] = json!(format!("data:application/octet-stream;base64,{b64}"));
    write(&gltf, "inline.gltf", &serde_json::to_vec(&inline).unwrap());

    let obj = corpus("obj");
    let quad = "mtllib m.mtl\no quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
                vn 0 0 1\nusemtl stone\nf 1/1/1 2/2/1 3/3/1 4/4/1\no tri\nv 0 0 1\nv 1 0 1\nv 0 1 1\n\
                usemtl glass\nf -3 -2 -1\n";
    let mtl = "newmtl stone\nKd 0.8 0.7 0.6\nmap_Kd -s 1 1 1 t.png\nmap_d t.jpg\n\
               newmtl glass\nKd 0.2 0.3 0.9\nd 0.5\nKe 1 1 1\nTr 0.25\n";
    write(&obj, "quad.objmtl", format!("{quad}\0{mtl}").as_bytes());
    write(&obj, "plain.objmtl", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");

    let manifest = corpus("manifest");
    write(&manifest, "full.toml", MANIFEST.as_bytes());
    write(&manifest, "min.toml", b"scene = \"builtin:cornell\"\nsky = [0.1, 0.2, 0.3]\n");

    let texture = corpus("texture");
    write(&texture, "t.png", &png);
    write(&texture, "t.jpg", &jpg);
    write(&texture, "s.hdr", &shdr);
    // The environment target reads its first byte as the format: 'e' EXR, else Radiance.
    let environment = corpus("environment");
    write(&environment, "s.exr", &[b"e".as_slice(), &sexr].concat());
    write(&environment, "s.hdr", &[b"h".as_slice(), &shdr].concat());
    let exr_page = corpus("exr_page");
    write(&exr_page, "l.exr", &lexr);
    write(&exr_page, "d.exr", &dexr);
    let ktx2_page = corpus("ktx2_page");
    write(&ktx2_page, "l.ktx2", &lktx2);
    write(&ktx2_page, "raw.ktx2", &bc6h::encode_ktx2(&page, false).unwrap());
    println!("wrote {} and {}", assets.display(), root.join("seeds").display());
}

const MANIFEST: &str = r#"scene = "scene.glb"
sky = "s.hdr"
sky_intensity = 2.0
[bake]
texel_size = 0.05
bounces = 1
samples = 2
indirect_samples = 2
ao_distance = 0.5
denoise = false
atlas = "grid"
max_page_size = 256
[[lights]]
type = "rect"
position = [0.0, 2.0, 0.0]
direction = [0.0, -1.0, 0.0]
right = [1.0, 0.0, 0.0]
width = 0.5
height = 0.25
intensity = 10
[[lights]]
type = "spot"
inner_cone_deg = 10
outer_cone_deg = 30
intensity = 5
color = [1.0, 0.5, 0.2]
[[materials]]
name = "stone"
directional_lightmap = true
reflectivity = 0.5
roughness = 0.3
normal_scroll = [[0.1, 0.0], [0.0, 0.1]]
[[materials.layers]]
op = "modulate"
texture = "t.png"
uv_scale = [2.0, 2.0]
uv_offset = [0.5, 0.0]
uv_rotation = 0.3
tex_coord = 1
stage = "lit"
mask = { source = "texture", texture = "t.jpg", channel = 1, invert = true }
[[materials.layers]]
op = "lerp-by-mask"
factor = [0.3, 0.2, 0.1, 1.0]
strength = 0.5
mask = { source = "height-band", min = 0.0, max = 1.0, falloff = 0.1, axis = [0.0, 1.0, 0.0] }
[[materials.layers]]
op = "add"
mask = { source = "vertex-color", channel = 2 }
[[probes]]
name = "p"
position = [0.0, 1.0, 0.0]
size = 16
box_min = [-1.0, 0.0, -1.0]
box_max = [1.0, 2.0, 1.0]
dynamic = true
faces_per_frame = 2
exclude = "quad"
[[motions]]
mesh = "quad"
pivot = [0.0, 0.0, 0.0]
axis = [0.0, 1.0, 0.0]
period = 4.0
[[billboards]]
sheet = "t.png"
cols = 2
rows = 1
frames = 2
fps = 10
play = "ping-pong"
orientation = "cylindrical"
blend = "additive"
lit = true
position = [0.0, 0.5, 0.0]
spread = [1.0, 0.0, 1.0]
count = 3
size = [0.5, 1.0]
size_jitter = 0.2
seed = 7
"#;

/// A 2×2 lightmap page with AO and a directional page.
fn page() -> Lightmap {
    let mut lm = Lightmap::new(2, 2, LightmapFilter::Bilinear);
    lm.texels = vec![[1.0, 2.0, 3.0], [0.5, 0.25, 0.0], [4.0, 4.0, 4.0], [0.0, 0.0, 0.0]];
    lm.ao = Some(vec![1.0, 0.5, 0.25, 0.0]);
    lm.direction =
        Some(vec![[0.0, 1.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.5], [0.0, 0.0, 1.0, 0.0], [0.0, 1.0, 0.0, 0.7]]);
    lm
}

fn sky_map() -> EnvironmentMap {
    let texels = (0..8).map(|i| [i as f32 * 0.5, 1.0, 2.0 - i as f32 * 0.25]).collect();
    EnvironmentMap { width: 4, height: 2, texels, intensity: 1.5 }
}

/// One lightmapped quad with a base texture, tangents and colours; a point light, a rect
/// light, a camera, a probe and a map sky.
fn scene(page: &Lightmap, sky: &EnvironmentMap) -> Scene {
    let quad = Mesh {
        name: "quad".into(),
        material: 0,
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y],
        normals: vec![Vec3::Z; 4],
        uv0: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        uv1: Some(vec![Vec2::splat(0.25), Vec2::new(0.75, 0.25), Vec2::splat(0.75), Vec2::new(0.25, 0.75)]),
        colors: Some(vec![
            Vec4::ONE,
            Vec4::new(1.0, 0.0, 0.0, 1.0),
            Vec4::ONE,
            Vec4::new(0.0, 0.0, 1.0, 0.5),
        ]),
        tangents: Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]),
        indices: vec![0, 1, 2, 0, 2, 3],
        texel_size: Some(0.5),
        ..Default::default()
    };
    let texture =
        Texture { name: "t".into(), width: 1, height: 1, srgb: true, rgba8: vec![200, 150, 100, 255] };
    let material = Material {
        name: "stone".into(),
        base_color_texture: Some(TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() }),
        lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }),
        emissive: Vec3::new(2.0, 0.0, 0.0),
        alpha_mode: AlphaMode::Mask(0.4),
        ..Default::default()
    };
    let point = Light {
        name: "lamp".into(),
        kind: LightKind::Point,
        color: Vec3::ONE,
        intensity: 10.0,
        range: Some(5.0),
        position: Vec3::new(0.5, 0.5, 1.0),
        direction: Vec3::NEG_Z,
        radius: 0.1,
        ..Default::default()
    };
    let rect = Light {
        name: "panel".into(),
        kind: LightKind::Rect { width: 0.5, height: 0.25, right: Vec3::X },
        position: Vec3::new(0.5, 0.5, 2.0),
        ..point.clone()
    };
    Scene {
        name: "seed".into(),
        meshes: vec![quad],
        materials: vec![material],
        textures: vec![texture],
        lights: vec![point, rect],
        cameras: vec![Camera::look_at("cam", Vec3::new(0.5, 0.5, 3.0), Vec3::new(0.5, 0.5, 0.0), 0.8)],
        lightmaps: vec![page.clone()],
        sky: Some(Sky::Map(sky.clone())),
        probes: vec![Probe { name: "probe".into(), size: 16, ..Default::default() }],
        ..Default::default()
    }
}

fn encode(rgba: &[u8], w: u32, h: u32) -> Vec<u8> {
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png).write_image(rgba, w, h, ExtendedColorType::Rgba8).unwrap();
    png
}

fn jpeg() -> Vec<u8> {
    let rgb: Vec<u8> = (0..64u32).flat_map(|i| [(i * 4) as u8, (255 - i * 4) as u8, 128]).collect();
    let mut jpg = Vec::new();
    image::codecs::jpeg::JpegEncoder::new_with_quality(&mut jpg, 50)
        .write_image(&rgb, 8, 8, ExtendedColorType::Rgb8)
        .unwrap();
    jpg
}

/// A Radiance `.hdr` of the map: header, then flat (uncompressed) RGBE pixels.
fn radiance(map: &EnvironmentMap) -> Vec<u8> {
    let mut out =
        format!("#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y {} +X {}\n", map.height, map.width).into_bytes();
    for t in &map.texels {
        let m = t[0].max(t[1]).max(t[2]);
        if m < 1e-32 {
            out.extend([0, 0, 0, 0]);
            continue;
        }
        let e = m.log2().floor() as i32 + 1;
        let scale = 256.0 / 2f32.powi(e);
        out.extend([(t[0] * scale) as u8, (t[1] * scale) as u8, (t[2] * scale) as u8, (e + 128) as u8]);
    }
    out
}

/// The JSON and BIN chunks of a GLB.
fn split_glb(b: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
    let at = 20 + json_len;
    let bin = if at < b.len() { b[at + 8..at + 8 + word(at)].to_vec() } else { Vec::new() };
    (json, bin)
}

fn join_glb(json: &Value, bin: &[u8]) -> Vec<u8> {
    let mut j = serde_json::to_vec(json).unwrap();
    j.resize(j.len().next_multiple_of(4), b' ');
    let total = 12 + 8 + j.len() + 8 + bin.len();
    let mut out = b"glTF".to_vec();
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((j.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(j);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}
