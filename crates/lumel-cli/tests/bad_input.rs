//! Bad input through the `lumel` binary: a clear error naming the file, exit ≠ 0, no output.

use std::path::Path;
use std::process::Command;

fn lumel(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    (out.status.success(), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Runs `lumel bake <input> -o out.glb` and checks the failure is clean.
fn assert_bake_fails(dir: &Path, input: &Path, expect: &[&str]) {
    assert_bake_fails_with(dir, input, &[], expect)
}

/// [`assert_bake_fails`] with more arguments.
fn assert_bake_fails_with(dir: &Path, input: &Path, extra: &[&str], expect: &[&str]) {
    let out = dir.join("out.glb");
    let mut args = vec!["bake", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "-q"];
    args.extend(extra);
    let (ok, err) = lumel(&args);
    assert!(!ok, "bake of {} should fail", input.display());
    let name = input.file_name().unwrap().to_str().unwrap();
    assert!(err.contains(name), "error should name {name}: {err}");
    for e in expect {
        assert!(err.to_lowercase().contains(&e.to_lowercase()), "error should say '{e}': {err}");
    }
    assert!(!err.contains("panicked"), "{err}");
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.file_name()).collect();
    assert!(!out.exists(), "no output file may be left: {left:?}");
    assert!(
        !left.iter().any(|n| {
            let n = n.to_string_lossy();
            n.contains("out.glb") || n.ends_with(".exr") || n.ends_with(".ktx2")
        }),
        "no partial output may be left: {left:?}"
    );
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> std::path::PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A one-triangle glTF whose POSITION accessor reads from `data`.
fn gltf_json(data_uri: &str, pos_count: u32, index_max: u32) -> String {
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}},"indices":1}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":{pos_count},"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":5125,"count":3,"type":"SCALAR","max":[{index_max}],"min":[0]}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":12}}],
"buffers":[{{"byteLength":48,"uri":"{data_uri}"}}]}}"#
    )
}

fn triangle_buffer(first: [f32; 3], index_max: u32) -> Vec<u8> {
    let mut b = Vec::new();
    for v in [first, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            b.extend(c.to_le_bytes());
        }
    }
    for i in [0u32, 1, index_max] {
        b.extend(i.to_le_bytes());
    }
    b
}

#[test]
fn missing_file() {
    let dir = tempfile::tempdir().unwrap();
    assert_bake_fails(dir.path(), &dir.path().join("nowhere.gltf"), &[]);
}

#[test]
fn malformed_json() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "broken.gltf", b"{\"asset\": {\"version\": \"2.0\"");
    assert_bake_fails(dir.path(), &p, &[]);
}

#[test]
fn truncated_glb() {
    let dir = tempfile::tempdir().unwrap();
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(1000u32.to_le_bytes());
    glb.extend(b"\x10\x00\x00\x00JSON{\"asset\"");
    let p = write(dir.path(), "short.glb", &glb);
    assert_bake_fails(dir.path(), &p, &[]);
}

#[test]
fn accessor_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.bin", &triangle_buffer([0.0; 3], 2));
    let p = write(dir.path(), "accessor.gltf", gltf_json("tri.bin", 30, 2).as_bytes());
    assert_bake_fails(dir.path(), &p, &["accessor"]);
}

#[test]
fn index_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.bin", &triangle_buffer([0.0; 3], 7));
    let p = write(dir.path(), "index.gltf", gltf_json("tri.bin", 3, 7).as_bytes());
    assert_bake_fails(dir.path(), &p, &["index"]);
}

#[test]
fn nan_position() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.bin", &triangle_buffer([f32::NAN, 0.0, 0.0], 2));
    let p = write(dir.path(), "nan.gltf", gltf_json("tri.bin", 3, 2).as_bytes());
    assert_bake_fails(dir.path(), &p, &["nan"]);
}

#[test]
fn missing_buffer_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "nobin.gltf", gltf_json("absent.bin", 3, 2).as_bytes());
    assert_bake_fails(dir.path(), &p, &["absent.bin"]);
}

#[test]
fn missing_texture() {
    let dir = tempfile::tempdir().unwrap();
    write(dir.path(), "tri.bin", &triangle_buffer([0.0; 3], 2));
    let json = gltf_json("tri.bin", 3, 2).replace(
        r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1}]}],"#,
        r#""meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1,"material":0}]}],
"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
"textures":[{"source":0}],"images":[{"uri":"stone.png"}],"#,
    );
    let p = write(dir.path(), "notex.gltf", json.as_bytes());
    assert_bake_fails(dir.path(), &p, &["stone.png"]);
}

#[test]
fn obj_index_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(dir.path(), "bad.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    assert_bake_fails(dir.path(), &p, &[]);
}

#[test]
fn unknown_builtin_and_bad_flags() {
    let (ok, err) = lumel(&["info", "builtin:atlantis"]);
    assert!(!ok && err.contains("atlantis") && err.contains("cloister"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let args = ["render", "builtin:cornell", "--size", "0x5", "-o", out.to_str().unwrap()];
    let (ok, err) = lumel(&args);
    assert!(!ok && err.contains("size"), "{err}");
    assert!(!out.exists());
}

/// A file name whose format a command does not write is refused before any work, naming the
/// file and the formats it takes, and nothing is written.
#[test]
fn output_names_must_say_the_format_written() {
    let dir = tempfile::tempdir().unwrap();
    let at = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let cases: [(&[&str], &str, &str); 6] = [
        (&["render", "builtin:cornell", "-o"], "x.jpg", ".png or .exr"),
        (&["bake", "builtin:cornell", "-q", "-o"], "x.gltf", ".glb"),
        (&["bake", "builtin:cornell", "-q", "--resume", "-o"], "y.gltf", ".glb"),
        (&["view", "builtin:cornell", "--frames", "1", "--screenshot"], "shot.exr", ".png"),
        (&["compare", "builtin:cornell", "--reference", "ref.exr", "--diff"], "diff.jpg", ".png"),
        (&["compare", "builtin:cornell", "--reference", "ref.exr", "--hdr-output"], "l.png", ".exr"),
    ];
    for (args, name, want) in cases {
        let (ok, err) = lumel(&[args, &[at(name).as_str()]].concat());
        assert!(!ok && err.contains(name) && err.contains(want), "{args:?} {name}: {err}");
        assert!(std::fs::read_dir(dir.path()).unwrap().next().is_none(), "{args:?} {name}: wrote something");
    }
}

#[test]
fn a_bad_sky_map_names_its_file_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let sky = write(dir.path(), "dusk.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X");
    let scene = write(dir.path(), "room.obj", b"v 0 0 0\nv 1 0 0\nv 0 0 1\nf 1 3 2\n");
    let out = dir.path().join("out.glb");
    let args =
        ["bake", scene.to_str().unwrap(), "--sky", sky.to_str().unwrap(), "-q", "-o", out.to_str().unwrap()];
    let (ok, err) = lumel(&args);
    assert!(!ok && err.contains("--sky") && err.contains("dusk.hdr") && !err.contains("panicked"), "{err}");
    assert!(!out.exists());
    let out = dir.path().join("x.png");
    let args = ["render", "builtin:cornell", "--ao-strength", "1.5", "-o", out.to_str().unwrap()];
    let (ok, err) = lumel(&args);
    assert!(!ok && err.contains("--ao-strength"), "{err}");
    assert!(!out.exists());
}

#[test]
fn a_texel_size_too_small_for_the_scene_is_refused() {
    let (ok, err) = lumel(&["info", "builtin:cornell", "--texel-size", "0.00001"]);
    assert!(!ok && err.contains("--texel-size") && err.contains("texels"), "{err}");
}

/// A 1 m quad named "Floor" whose two triangles lie on each other in TEXCOORD_1.
fn overlapping_uv1_gltf(dir: &Path) -> std::path::PathBuf {
    let mut b = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]] {
        b.extend(v.iter().flat_map(|c| c.to_le_bytes()));
    }
    for uv in [[0.1f32, 0.1], [0.9, 0.1], [0.9, 0.9], [0.9, 0.1]] {
        b.extend(uv.iter().flat_map(|c| c.to_le_bytes()));
    }
    for i in [0u32, 1, 2, 0, 2, 3] {
        b.extend(i.to_le_bytes());
    }
    write(dir, "floor.bin", &b);
    let json = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
"meshes":[{"name":"Floor","primitives":[{"attributes":{"POSITION":0,"TEXCOORD_1":1},"indices":2}]}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
{"bufferView":2,"componentType":5125,"count":6,"type":"SCALAR"}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
{"buffer":0,"byteOffset":80,"byteLength":24}],
"buffers":[{"byteLength":104,"uri":"floor.bin"}]}"#;
    write(dir, "overlap.gltf", json.as_bytes())
}

#[test]
fn overlapping_texcoord_1_is_refused_with_uv2_from_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = overlapping_uv1_gltf(dir.path());
    assert_bake_fails_with(dir.path(), &p, &["--uv2", "from-file"], &["overlap", "'Floor'", "TEXCOORD_1"]);
    // Render refuses it the same way before opening a GPU.
    let png = dir.path().join("x.png");
    let (ok, err) =
        lumel(&["render", p.to_str().unwrap(), "--uv2", "from-file", "-o", png.to_str().unwrap()]);
    assert!(!ok && err.contains("overlap.gltf") && err.contains("overlap"), "{err}");
    assert!(!png.exists());
}

#[test]
fn overlapping_texcoord_1_falls_back_to_charts_with_a_warning() {
    let dir = tempfile::tempdir().unwrap();
    let p = overlapping_uv1_gltf(dir.path());
    let out = dir.path().join("out.glb");
    let args = ["bake", p.to_str().unwrap(), "--uv2", "from-file", "--uv2-invalid", "fallback", "-q"];
    let (ok, err) = lumel(&[&args[..], &["-o", out.to_str().unwrap()]].concat());
    assert!(ok, "{err}");
    assert!(err.contains("warning:") && err.contains("overlap.gltf") && err.contains("TEXCOORD_1"), "{err}");
    assert!(out.exists());
    // The default (generated UV2) never reads TEXCOORD_1.
    let (ok, err) = lumel(&["bake", p.to_str().unwrap(), "-q", "-o", out.to_str().unwrap()]);
    assert!(ok && !err.contains("TEXCOORD_1"), "{err}");
    let (ok, err) = lumel(&["info", p.to_str().unwrap(), "--uv2", "sideways"]);
    assert!(!ok && err.contains("from-file"), "{err}");
}

/// Without the `oidn` feature, `--denoiser oidn` is refused before the scene is read;
/// `--no-denoise` does not ask for it.
#[cfg(not(feature = "oidn"))]
#[test]
fn the_oidn_denoiser_without_the_feature_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let out = out.to_str().unwrap();
    let (ok, err) = lumel(&["bake", "builtin:cornell", "-o", out, "-q", "--denoiser", "oidn"]);
    assert!(!ok, "a bake with --denoiser oidn succeeded without the feature");
    assert!(err.contains("--denoiser oidn") && err.contains("built without the oidn feature"), "{err}");
    assert!(!err.contains("panicked") && !Path::new(out).exists(), "{err}");
}
