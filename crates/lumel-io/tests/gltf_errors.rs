//! Broken glTF inputs: each gives an error naming the file and the problem, never a panic.

mod common;

use common::{err_text, glb_bytes, wall};
use lumel_io::gltf::import::load;
use serde_json::json;

fn assert_has(text: &str, part: &str) {
    assert!(text.contains(part), "expected \"{part}\" in: {text}");
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    let text = err_text(load(&dir.path().join("nowhere.gltf")), "nowhere.gltf");
    assert_has(&text, "cannot read file");
}

#[test]
fn malformed_json() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.gltf");
    std::fs::write(&path, b"{ \"asset\": { \"version\": \"2.0\" }, ").unwrap();
    let text = err_text(load(&path), "scene.gltf");
    assert_has(&text, "malformed JSON");
    assert_has(&text, "line 1");
}

#[test]
fn invalid_gltf_reference() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["nodes"][0]["mesh"] = json!(7);
    let text = err_text(load(&d.write_external(dir.path(), "scene")), "scene.gltf");
    assert_has(&text, "invalid glTF");
    assert_has(&text, "nodes[0].mesh");
}

#[test]
fn truncated_glb() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_glb(dir.path(), "scene");
    let bytes = std::fs::read(&path).unwrap();
    std::fs::write(&path, &bytes[..bytes.len() / 2]).unwrap();
    let text = err_text(load(&path), "scene.glb");
    assert_has(
        &text,
        &format!("truncated GLB: header declares {} bytes but the file has {}", bytes.len(), bytes.len() / 2),
    );
}

#[test]
fn glb_shorter_than_its_header() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("scene.glb");
    std::fs::write(&path, b"glTF\x02\0").unwrap();
    assert_has(&err_text(load(&path), "scene.glb"), "truncated GLB: 6 bytes, the header needs 12");
}

#[test]
fn bad_glb_magic() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_glb(dir.path(), "scene");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[3] = b'X';
    std::fs::write(&path, bytes).unwrap();
    assert_has(&err_text(load(&path), "scene.glb"), "bad GLB magic");
}

#[test]
fn wrong_glb_version() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_glb(dir.path(), "scene");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[4] = 1;
    std::fs::write(&path, bytes).unwrap();
    assert_has(&err_text(load(&path), "scene.glb"), "unsupported GLB version 1 (expected 2)");
}

#[test]
fn glb_chunk_longer_than_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_glb(dir.path(), "scene");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes[12..16].copy_from_slice(&100_000u32.to_le_bytes());
    std::fs::write(&path, bytes).unwrap();
    assert_has(&err_text(load(&path), "scene.glb"), "GLB chunk 0 at byte 12 declares 100000 bytes but only");
}

#[test]
fn glb_buffer_without_bin_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let d = wall();
    let mut json = d.json.clone();
    json["buffers"] = json!([{ "byteLength": d.bin.len() }]);
    // No BIN chunk at all: an empty buffer writes none.
    let bytes = glb_bytes(&json, &[]);
    let path = dir.path().join("scene.glb");
    std::fs::write(&path, bytes).unwrap();
    assert_has(&err_text(load(&path), "scene.glb"), "buffer 0 has no uri and the file has no GLB BIN chunk");
}

#[test]
fn missing_bin_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_external(dir.path(), "scene");
    std::fs::remove_file(dir.path().join("scene.bin")).unwrap();
    assert_has(&err_text(load(&path), "scene.gltf"), "buffer 0: cannot read \"scene.bin\"");
}

#[test]
fn buffer_shorter_than_byte_length() {
    let dir = tempfile::tempdir().unwrap();
    let d = wall();
    let path = d.write_external(dir.path(), "scene");
    std::fs::write(dir.path().join("scene.bin"), &d.bin[..40]).unwrap();
    let text = err_text(load(&path), "scene.gltf");
    assert_has(
        &text,
        &format!("buffer 0 (\"scene.bin\") has 40 bytes but declares byteLength {}", d.bin.len()),
    );
}

#[test]
fn bad_base64_data_uri() {
    let dir = tempfile::tempdir().unwrap();
    let path = wall().write_data_uri(dir.path(), "scene");
    let text = std::fs::read_to_string(&path).unwrap().replace(";base64,", ";base64,@@@");
    std::fs::write(&path, text).unwrap();
    assert_has(&err_text(load(&path), "scene.gltf"), "buffer 0: data URI is not valid base64");
}

#[test]
fn buffer_view_out_of_buffer() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["bufferViews"][1]["byteLength"] = json!(5000);
    let text = err_text(load(&d.write_external(dir.path(), "scene")), "scene.gltf");
    assert_has(&text, "buffer view 1 spans bytes 48..5048 but buffer 0 has");
}

#[test]
fn accessor_out_of_its_view() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["accessors"][0]["count"] = json!(100);
    let text = err_text(load(&d.write_external(dir.path(), "scene")), "scene.gltf");
    assert_has(
        &text,
        "accessor 0 (POSITION of mesh \"wall\" primitive 0) reads bytes 0..1200 but buffer view 0 has 48",
    );
}

#[test]
fn accessor_with_wrong_type() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["accessors"][1]["type"] = json!("VEC2");
    let text = err_text(load(&d.write_external(dir.path(), "scene")), "scene.gltf");
    assert_has(&text, "accessor 1 (NORMAL of mesh \"wall\" primitive 0) has type Vec2, expected Vec3");
}

#[test]
fn index_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = common::Doc::new();
    let m = d.mesh("wall", &[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], None, &[0, 1, 7]);
    d.node(json!({ "mesh": m }), true);
    let text = err_text(load(&d.write_glb(dir.path(), "scene")), "scene.glb");
    assert_has(&text, "accessor 1 (indices of mesh \"wall\" primitive 0): index 7 at position 2 is out of range of 3 vertices");
}

#[test]
fn index_count_not_a_multiple_of_three() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = common::Doc::new();
    let m = d.mesh("wall", &[[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], None, &[0, 1, 2, 0]);
    d.node(json!({ "mesh": m }), true);
    let text = err_text(load(&d.write_glb(dir.path(), "scene")), "scene.glb");
    assert_has(&text, "mesh \"wall\" primitive 0: index count 4 is not a multiple of 3");
}

#[test]
fn nan_position() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = common::Doc::new();
    let m = d.mesh("wall", &[[0.0; 3], [f32::NAN, 0.0, 0.0], [0.0, 1.0, 0.0]], None, &[0, 1, 2]);
    d.node(json!({ "mesh": m }), true);
    let text = err_text(load(&d.write_glb(dir.path(), "scene")), "scene.glb");
    assert_has(
        &text,
        "accessor 0 (POSITION of mesh \"wall\" primitive 0): vertex 1 is not finite (NaN, 0, 0)",
    );
}

#[test]
fn infinite_world_position() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["nodes"][0]["scale"] = json!([3e38, 3e38, 3e38]);
    d.json["nodes"][0]["translation"] = json!([3e38, 0.0, 0.0]);
    let text = err_text(load(&d.write_glb(dir.path(), "scene")), "scene.glb");
    assert_has(&text, "mesh \"wall\" primitive 0 in world space: vertex 1 is not finite");
}

#[test]
fn node_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["nodes"][0]["children"] = json!([0]);
    let text = err_text(load(&d.write_glb(dir.path(), "scene")), "scene.glb");
    assert_has(&text, "node 0 is reached twice");
}

fn textured_wall(uri: &str) -> common::Doc {
    let mut d = wall();
    d.json["images"] = json!([{ "uri": uri }]);
    d.json["textures"] = json!([{ "source": 0 }]);
    d.json["materials"] = json!([{ "pbrMetallicRoughness": { "baseColorTexture": { "index": 0 } } }]);
    d.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    d
}

#[test]
fn missing_texture_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = textured_wall("textures/brick.png").write_external(dir.path(), "scene");
    assert_has(&err_text(load(&path), "scene.gltf"), "image 0: cannot read \"textures/brick.png\"");
}

#[test]
fn undecodable_texture() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("brick.png"), b"\x89PNG\r\n\x1a\nnot really").unwrap();
    let path = textured_wall("brick.png").write_external(dir.path(), "scene");
    assert_has(&err_text(load(&path), "scene.gltf"), "image 0 (\"brick.png\"): cannot decode");
}

#[test]
fn texture_with_escaped_uri_loads() {
    let dir = tempfile::tempdir().unwrap();
    let img = image::RgbaImage::from_pixel(3, 2, image::Rgba([10, 20, 30, 255]));
    img.save(dir.path().join("old brick.png")).unwrap();
    let scene = load(&textured_wall("old%20brick.png").write_external(dir.path(), "scene")).unwrap();
    let t = &scene.textures[0];
    assert_eq!((t.width, t.height, t.srgb), (3, 2, true));
    assert_eq!(&t.rgba8[..4], &[10, 20, 30, 255]);
}
