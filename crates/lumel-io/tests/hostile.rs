//! Hostile scene files: URIs that try to leave the scene's folder, and counts that declare more
//! than the file holds or the memory budget allows. Each fails fast with a message naming the
//! file and the URI or object, never a panic.

mod common;

use common::{err_text, wall, Doc};
use lumel_io::{gltf::import as gltf_import, obj, LoadOptions};
use serde_json::json;
use std::path::{Path, PathBuf};

fn assert_has(text: &str, part: &str) {
    assert!(text.contains(part), "expected \"{part}\" in: {text}");
}

fn textured_wall(uri: &str) -> Doc {
    let mut d = wall();
    d.json["images"] = json!([{ "uri": uri }]);
    d.json["textures"] = json!([{ "source": 0 }]);
    d.json["materials"] = json!([{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }]);
    d.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    d
}

/// `root/scene/` holds the scene; `root/secret/brick.png` is a real image outside it.
fn layout() -> (tempfile::TempDir, PathBuf, PathBuf) {
    let root = tempfile::tempdir().unwrap();
    let (scene, secret) = (root.path().join("scene"), root.path().join("secret"));
    std::fs::create_dir_all(&scene).unwrap();
    std::fs::create_dir_all(&secret).unwrap();
    let img = image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 100, 50, 255]));
    img.save(secret.join("brick.png")).unwrap();
    img.save(scene.join("inside.png")).unwrap();
    (root, scene, secret)
}

fn allow(dir: &Path) -> LoadOptions {
    LoadOptions { allow_dirs: vec![dir.to_path_buf()], ..Default::default() }
}

#[test]
fn parent_escape_is_refused_unless_allowed() {
    let (_root, scene, secret) = layout();
    let path = textured_wall("../secret/brick.png").write_external(&scene, "scene");
    let text = err_text(gltf_import::load(&path), "scene.gltf");
    assert_has(&text, "image 0: \"../secret/brick.png\" leaves the scene's folder; refused");
    assert_has(&text, "LoadOptions::allow_dirs");
    let s = gltf_import::load_with(&path, &allow(&secret)).unwrap();
    assert_eq!(&s.textures[0].rgba8[..4], &[200, 100, 50, 255]);
}

#[test]
fn percent_encoded_escape_is_refused() {
    let (_root, scene, _) = layout();
    let path = textured_wall("%2e%2e/secret/brick.png").write_external(&scene, "scene");
    assert_has(&err_text(gltf_import::load(&path), "scene.gltf"), "leaves the scene's folder");
}

#[test]
fn dot_dot_that_comes_back_inside_loads() {
    let (_root, scene, _) = layout();
    let path = textured_wall("../scene/inside.png").write_external(&scene, "scene");
    assert_eq!(gltf_import::load(&path).unwrap().textures[0].width, 2);
}

#[test]
fn absolute_path_and_file_uri_are_refused() {
    let (_root, scene, secret) = layout();
    let abs = secret.join("brick.png").to_string_lossy().into_owned();
    let path = textured_wall(&abs).write_external(&scene, "scene");
    let text = err_text(gltf_import::load_with(&path, &allow(&secret)), "scene.gltf");
    assert_has(&text, &format!("image 0: \"{abs}\" is an absolute path"));
    let uri = format!("file://{abs}");
    let path = textured_wall(&uri).write_external(&scene, "scene");
    let text = err_text(gltf_import::load_with(&path, &allow(&secret)), "scene.gltf");
    assert_has(&text, &format!("image 0: \"{uri}\": file: URIs are refused"));
}

#[test]
fn network_uris_are_refused() {
    let (_root, scene, _) = layout();
    let mut json = wall().json;
    json["buffers"] = json!([{ "byteLength": 120, "uri": "https://example.com/x.bin" }]);
    let path = scene.join("net.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    let text = err_text(gltf_import::load(&path), "net.gltf");
    assert_has(&text, "\"https://example.com/x.bin\": network URIs are refused");
}

#[cfg(unix)]
#[test]
fn symlink_out_of_the_folder_is_refused() {
    let (_root, scene, secret) = layout();
    std::os::unix::fs::symlink(secret.join("brick.png"), scene.join("link.png")).unwrap();
    let path = textured_wall("link.png").write_external(&scene, "scene");
    let text = err_text(gltf_import::load(&path), "scene.gltf");
    assert_has(&text, "\"link.png\" leads out of the scene's folder through a symbolic link");
    assert!(gltf_import::load_with(&path, &allow(&secret)).is_ok());
}

#[test]
fn buffer_and_lumel_extras_are_contained() {
    let (_root, scene, secret) = layout();
    std::fs::write(secret.join("data.bin"), wall().bin).unwrap();
    let d = wall();
    let mut json = d.json.clone();
    json["buffers"] = json!([{ "byteLength": d.bin.len(), "uri": "../secret/data.bin" }]);
    let path = scene.join("buf.gltf");
    std::fs::write(&path, serde_json::to_vec(&json).unwrap()).unwrap();
    assert_has(&err_text(gltf_import::load(&path), "buf.gltf"), "buffer 0: \"../secret/data.bin\" leaves");

    let mut d = wall();
    d.json["scenes"][0]["extras"] = json!({ "lumel_sky": { "uri": "../secret/sky.exr" } });
    let path = d.write_external(&scene, "sky");
    let text = err_text(gltf_import::load(&path), "sky.gltf");
    assert_has(&text, "/scenes/0/extras/lumel_sky: \"../secret/sky.exr\" leaves the scene's folder");

    let mut d = textured_wall("inside.png");
    d.json["materials"][0]["extensions"] = json!({ "MOZ_lightmap": { "index": 0, "texCoord": 1 } });
    d.json["materials"][0]["extras"] = json!({ "lumel_lightmap_hdr": "/etc/lightmap.exr" });
    let path = d.write_external(&scene, "lm");
    let text = err_text(gltf_import::load(&path), "lm.gltf");
    assert_has(&text, "lightmap HDR page: \"/etc/lightmap.exr\" is an absolute path");
}

#[test]
fn obj_mtllib_and_maps_are_contained() {
    let (_root, scene, secret) = layout();
    std::fs::write(secret.join("evil.mtl"), "newmtl m\nKd 1 1 1\n").unwrap();
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    let path = scene.join("lib.obj");
    std::fs::write(&path, format!("mtllib ../secret/evil.mtl\nusemtl m\n{obj}")).unwrap();
    let text = err_text(obj::load(&path), "lib.obj");
    assert_has(&text, "material library: \"../secret/evil.mtl\" leaves the scene's folder");
    assert!(obj::load_with(&path, &allow(&secret)).is_ok());

    std::fs::write(scene.join("m.mtl"), "newmtl m\nmap_Kd ..\\secret\\brick.png\n").unwrap();
    let path = scene.join("map.obj");
    std::fs::write(&path, format!("mtllib m.mtl\nusemtl m\n{obj}")).unwrap();
    let text = err_text(obj::load(&path), "map.obj");
    assert_has(&text, "material \"m\" map_Kd: \"../secret/brick.png\" leaves the scene's folder");
    let s = obj::load_with(&path, &allow(&secret)).unwrap();
    assert_eq!(&s.textures[0].rgba8[..4], &[200, 100, 50, 255]);
}

#[test]
fn manifest_textures_are_contained() {
    let (_root, scene, _) = layout();
    let glb = wall().write_glb(&scene, "room");
    let toml = format!(
        "scene = \"{}\"\n[[materials]]\nname = \"default\"\n[[materials.layers]]\nop = \"modulate\"\ntexture = \"../secret/brick.png\"\n",
        glb.file_name().unwrap().to_string_lossy()
    );
    let path = scene.join("lumel.toml");
    std::fs::write(&path, toml).unwrap();
    let text = match lumel_io::load(path.to_str().unwrap()) {
        Ok(_) => panic!("a manifest texture outside its folder should be refused"),
        Err(e) => e.to_string(),
    };
    assert_has(&text, "lumel.toml");
    assert_has(&text, "texture \"../secret/brick.png\": \"../secret/brick.png\" leaves the scene's folder");
}

/// A 1 KB file declaring four billion vertices: refused before anything is allocated.
#[test]
fn four_billion_vertices_in_a_tiny_file() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["accessors"][0]["count"] = json!(4_000_000_000u64);
    let path = d.write_glb(dir.path(), "huge");
    assert!(std::fs::metadata(&path).unwrap().len() < 1024);
    let text = err_text(gltf_import::load(&path), "huge.glb");
    assert_has(&text, "accessor 0 (POSITION of mesh \"wall\" primitive 0) reads bytes 0..48000000000");

    // A sparse accessor without a buffer view is zeros but one element: all the file
    // declares is its count, which the budget refuses.
    d.json["accessors"][0].as_object_mut().unwrap().remove("bufferView");
    d.json["accessors"][0]["count"] = json!(1 << 24);
    d.json["accessors"][0]["sparse"] = json!({ "count": 1,
        "indices": { "bufferView": 2, "componentType": 5125 }, "values": { "bufferView": 0 } });
    let path = d.write_glb(dir.path(), "zeros");
    let opts = LoadOptions { max_memory: 64 << 20, ..Default::default() };
    let text = err_text(gltf_import::load_with(&path, &opts), "zeros.glb");
    assert_has(&text, "accessor 0 (POSITION of mesh \"wall\" primitive 0): 16777216 elements of 12 bytes");
    assert_has(&text, "memory budget of 64.0 MiB (LoadOptions::max_memory");
}

/// A PNG whose header declares 60000 × 60000 texels (14 GB decoded) in a few dozen bytes.
fn huge_png() -> Vec<u8> {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = Vec::new();
    ihdr.extend_from_slice(&60000u32.to_be_bytes());
    ihdr.extend_from_slice(&60000u32.to_be_bytes());
    ihdr.extend_from_slice(&[8, 6, 0, 0, 0]);
    png.extend_from_slice(&13u32.to_be_bytes());
    let mut chunk = b"IHDR".to_vec();
    chunk.extend_from_slice(&ihdr);
    png.extend_from_slice(&chunk);
    png.extend_from_slice(&crc32(&chunk).to_be_bytes());
    let idat = b"IDAT\x78\x9c\x03\x00\x00\x00\x00\x01";
    png.extend_from_slice(&8u32.to_be_bytes());
    png.extend_from_slice(idat);
    png.extend_from_slice(&crc32(idat).to_be_bytes());
    png.extend_from_slice(&0u32.to_be_bytes());
    png.extend_from_slice(b"IEND");
    png.extend_from_slice(&crc32(b"IEND").to_be_bytes());
    png
}

fn crc32(bytes: &[u8]) -> u32 {
    let mut c = 0xFFFF_FFFFu32;
    for &b in bytes {
        c ^= b as u32;
        for _ in 0..8 {
            c = if c & 1 != 0 { 0xEDB8_8320 ^ (c >> 1) } else { c >> 1 };
        }
    }
    !c
}

#[test]
fn image_dimensions_are_checked_before_decoding() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("huge.png"), huge_png()).unwrap();
    let path = textured_wall("huge.png").write_external(dir.path(), "scene");
    let text = err_text(gltf_import::load(&path), "scene.gltf");
    assert_has(
        &text,
        "image 0 (\"huge.png\"): a 60000x60000 image would take the scene past its memory budget",
    );

    let obj = dir.path().join("huge.obj");
    std::fs::write(dir.path().join("m.mtl"), "newmtl m\nmap_Kd huge.png\n").unwrap();
    std::fs::write(&obj, "mtllib m.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    let text = err_text(obj::load(&obj), "huge.obj");
    assert_has(&text, "material \"m\" map_Kd: \"huge.png\": a 60000x60000 image would take");
}

#[test]
fn the_budget_counts_the_files_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = wall();
    let path = d.write_external(dir.path(), "scene");
    let file = std::fs::metadata(&path).unwrap().len();
    let opts = LoadOptions { max_memory: file + 8, ..Default::default() };
    let text = err_text(gltf_import::load_with(&path, &opts), "scene.gltf");
    assert_has(&text, &format!("buffer 0: \"scene.bin\" ({} bytes) would take", d.bin.len()));
    let opts = LoadOptions { max_memory: 1 << 20, ..Default::default() };
    assert_eq!(gltf_import::load_with(&path, &opts).unwrap().meshes.len(), 1);
}

/// A manifest's billboard counts are charged like any declared size: a few lines asking for
/// millions of instances fail on the budget, not on the machine's memory.
#[test]
fn billboard_counts_are_charged_to_the_budget() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("sheet.png"), one_pixel_png()).unwrap();
    let entry = "[[billboards]]\nsheet = \"sheet.png\"\nposition = [0.0, 0.0, 0.0]\ncount = 1000000\n";
    let path = dir.path().join("lumel.toml");
    std::fs::write(&path, format!("scene = \"builtin:cornell\"\n{}", entry.repeat(3))).unwrap();
    let opts = LoadOptions { max_memory: 64 << 20, ..Default::default() };
    let e = lumel_io::manifest::read_manifest_with(&path, &opts).unwrap_err().to_string();
    assert_has(&e, "lumel.toml: line ");
    assert_has(
        &e,
        "billboards[1]: 1000000 billboard instances would take the scene past its memory budget of 64.0 MiB",
    );
    // One entry fits.
    std::fs::write(&path, format!("scene = \"builtin:cornell\"\n{entry}")).unwrap();
    let m = lumel_io::manifest::read_manifest_with(&path, &opts).unwrap();
    assert_eq!(m.billboards[0].instances.len(), 1_000_000);
}

/// A 1×1 RGBA PNG.
fn one_pixel_png() -> Vec<u8> {
    use image::ImageEncoder;
    let mut png = Vec::new();
    image::codecs::png::PngEncoder::new(&mut png)
        .write_image(&[255, 255, 255, 255], 1, 1, image::ExtendedColorType::Rgba8)
        .unwrap();
    png
}
