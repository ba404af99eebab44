//! Inputs the fuzzers (`fuzz/`) found crashing, hanging or exhausting memory, each loaded as
//! its fuzz target loads it: every one must now fail with a clear message, not a panic.
//! The inputs are in `tests/fixtures/fuzz/<target>/`.

use lumel_io::{gltf::import as gltf_import, obj, MemoryFiles};
use std::path::{Path, PathBuf};

/// The fuzz targets' memory budget (`fuzz/src/lib.rs`).
const MAX_MEMORY: u64 = 64 << 20;

fn fixture(target: &str, name: &str) -> (PathBuf, Vec<u8>) {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz").join(target).join(name);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    (path, bytes)
}

/// The files the fuzz targets' virtual folder holds (`fuzz/assets/`).
fn assets() -> MemoryFiles {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz/assets");
    let mut files = MemoryFiles::new();
    for e in std::fs::read_dir(&dir).unwrap().flatten() {
        files.insert(&e.file_name().to_string_lossy(), std::fs::read(e.path()).unwrap());
    }
    files
}

fn gltf_error(name: &str) -> String {
    let (path, bytes) = fixture("gltf", name);
    match gltf_import::load_from_memory(&path, &bytes, assets(), MAX_MEMORY) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e.to_string(),
    }
}

/// As the obj target: the OBJ up to the first NUL byte, the rest the library `m.mtl`.
fn obj_error(name: &str) -> String {
    let (path, bytes) = fixture("obj", name);
    let (obj, mtl) = match bytes.iter().position(|&b| b == 0) {
        Some(i) => (&bytes[..i], &bytes[i + 1..]),
        None => (&bytes[..], &[][..]),
    };
    let mut files = assets();
    files.insert("m.mtl", mtl.to_vec());
    match obj::load_from_memory(&path, obj, files, MAX_MEMORY) {
        Ok(_) => panic!("{name} loaded"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn an_image_without_uri_or_buffer_view_is_refused() {
    let e = gltf_error("image-without-source.gltf");
    assert!(e.contains("image-without-source.gltf: image 3 has neither a uri nor a bufferView"), "{e}");
}

#[test]
fn a_position_accessor_that_does_not_exist_is_refused() {
    // gltf-json's own check indexed the accessor list with it and panicked.
    let e = gltf_error("position-accessor-missing.gltf");
    let want = "meshes[0].primitives[0].attributes.POSITION: accessor 3 does not exist (0 accessors)";
    assert!(e.contains(want), "{e}");
}

#[test]
fn an_mtl_colour_without_three_values_is_refused() {
    // tobj unwrapped a short `Kd`/`Ka`/`Ks`/`Ke` and panicked.
    let e = obj_error("kd-without-values.objmtl");
    assert!(
        e.contains("kd-without-values.objmtl: material library \"m.mtl\": line 1: \"Kd\" has 0 values"),
        "{e}"
    );
}

#[test]
fn a_face_index_near_two_to_the_63_is_refused() {
    // tobj multiplied the index unchecked: an overflow (a panic with overflow checks, a
    // wrapped, wrong index without).
    let e = obj_error("normal-index-overflow.objmtl");
    let want = "line 2: face normal index 8888888888888888801 is out of range (1 defined)";
    assert!(e.contains(want), "{e}");
}

#[test]
fn a_jpeg_whose_dc_coefficient_overflows_is_refused() {
    // zune-jpeg multiplies the DC prediction by the quantiser unchecked; with overflow checks
    // on (debug builds, this test) that panics inside the decoder, which the loader turns into
    // an error. Without them the product wraps and the image decodes to noise.
    let (_, bytes) = fixture("texture", "jpeg-dc-overflow.jpg");
    match lumel_io::fs::sandbox::decode_image(&bytes, MAX_MEMORY) {
        Err(e) => assert!(
            e.0.contains(
                "cannot decode: the image decoder failed on this file (attempt to multiply with overflow)"
            ),
            "{e}"
        ),
        Ok(img) if cfg!(debug_assertions) => {
            panic!("decoded {}x{} with overflow checks on", img.width(), img.height())
        }
        Ok(_) => {}
    }
}

#[test]
fn a_jpeg_that_breaks_the_decoder_is_an_error_naming_the_gltf() {
    // The same JPEG as a glTF's image: the error names the file and the image.
    let (_, jpeg) = fixture("texture", "jpeg-dc-overflow.jpg");
    let mut files = assets();
    files.insert("bad.jpg", jpeg);
    let json = r#"{"asset":{"version":"2.0"},"images":[{"uri":"bad.jpg"}],"textures":[{"source":0}],
        "materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}]}"#;
    match gltf_import::load_from_memory(Path::new("scene.gltf"), json.as_bytes(), files, MAX_MEMORY) {
        Err(e) => assert!(e.to_string().contains("scene.gltf: image 0 (\"bad.jpg\"): cannot decode"), "{e}"),
        Ok(_) if cfg!(debug_assertions) => panic!("loaded with overflow checks on"),
        Ok(_) => {}
    }
}

#[test]
fn a_jpeg_that_trips_an_assertion_in_the_decoder_is_refused() {
    // zune-jpeg's AVX2 upsampler asserts on its scratch space, in release builds too; the
    // loader turns the panic into an error. (Without AVX2 another path decodes it.)
    let (_, bytes) = fixture("texture", "jpeg-upsampler-assert.jpg");
    #[cfg(target_arch = "x86_64")]
    let avx2 = std::is_x86_feature_detected!("avx2");
    #[cfg(not(target_arch = "x86_64"))]
    let avx2 = false;
    match lumel_io::fs::sandbox::decode_image(&bytes, MAX_MEMORY) {
        Err(e) => assert!(
            e.0.contains("cannot decode: the image decoder failed on this file (assertion failed"),
            "{e}"
        ),
        Ok(img) => assert!(!avx2, "decoded {}x{} on the AVX2 path", img.width(), img.height()),
    }
}

#[test]
fn an_exr_whose_decoder_block_exceeds_the_budget_is_refused_before_decoding() {
    // 840 bytes: a layer 2,424,830 × 2 texels (58 MB as f32 RGB, within the budget) in HTJ2K
    // blocks of 256 scan lines, for which the EXR decoder allocated 1.8 GB before failing.
    // The largest block (every channel of 256 lines as wide as the layer) is charged too.
    let (_, bytes) = fixture("environment", "htj2k-wide-block.exr");
    let cost = lumel_io::codec::hdr::exr_cost(&bytes).unwrap();
    assert_eq!(cost.texels, 2_424_830 * 2);
    assert_eq!(cost.block_bytes, 2_424_830 * 256 * 12);
    let e = lumel_io::sky::environment_from_memory(&bytes, Path::new("sky.exr"), 1.0, MAX_MEMORY)
        .unwrap_err()
        .to_string();
    assert!(e.contains("environment map of 4849660 texels") && e.contains("LoadOptions::max_memory"), "{e}");
}
