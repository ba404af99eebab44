//! `lumel bake lumel.toml`: the manifest's scene, layers and lights are baked, and its
//! `[bake]` keys stand in for the flags the command line leaves out.

use glam::{Vec2, Vec3};
use lumel_io::gltf::export as gltf_export;
use lumel_scene::{Material, Mesh, Scene};
use std::path::Path;
use std::process::Command;

const MANIFEST: &str = r#"scene = "floor.glb"

[bake]
atlas = "grid"
bounces = 0
samples = 1
ao_distance = 0.5

[[lights]]
type = "point"
position = [0, 1, 0]
intensity = 10

[[materials]]
name = "floor"

[[materials.layers]]
op = "modulate"
factor = [0.3, 0.3, 0.3]
mask = { source = "ao", invert = true }
"#;

/// Bakes the manifest with `extra` flags; the report's vertex count and the written scene.
fn bake(dir: &Path, extra: &[&str]) -> (u64, Scene) {
    let out = dir.join("out.glb");
    let manifest = dir.join("lumel.toml");
    let mut args = vec!["bake", manifest.to_str().unwrap(), "-o", out.to_str().unwrap(), "--json"];
    args.extend(extra);
    let run = Command::new(env!("CARGO_BIN_EXE_lumel")).args(&args).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let report: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    (report["vertices_out"].as_u64().unwrap(), lumel_io::load(out.to_str().unwrap()).unwrap())
}

#[test]
fn bake_takes_the_manifest_settings_unless_a_flag_is_given() {
    let dir = tempfile::tempdir().unwrap();
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, 1.0), Vec3::Z],
        normals: vec![Vec3::Y; 4],
        uv0: vec![Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y],
        indices: vec![0, 2, 1, 0, 3, 2],
        ..Default::default()
    };
    let scene = Scene {
        name: "floor".into(),
        meshes: vec![floor],
        materials: vec![Material { name: "floor".into(), ..Default::default() }],
        ..Default::default()
    };
    gltf_export::write_glb(&scene, &dir.path().join("floor.glb")).unwrap();
    std::fs::write(dir.path().join("lumel.toml"), MANIFEST).unwrap();

    // atlas = "grid" clones every vertex: 6 for two triangles.
    let (vertices, baked) = bake(dir.path(), &[]);
    assert_eq!(vertices, 6);
    assert_eq!(baked.lights.len(), 1);
    assert_eq!(baked.materials[0].layers.len(), 1);
    assert!(baked.lightmaps.iter().all(|l| l.ao.is_some()), "ao_distance from the manifest");
    // A flag on the command line wins: charts keep the quad's 4 vertices.
    let (vertices, _) = bake(dir.path(), &["--atlas", "charts"]);
    assert_eq!(vertices, 4);
}

#[test]
fn a_manifest_adds_layers_and_a_light_to_a_blender_export_that_bakes_and_renders() {
    // The fixture is Blender 5.0's own glTF export (tools/blender_room_fixture.py).
    let dir = tempfile::tempdir().unwrap();
    let fixture = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blender-room.glb");
    std::fs::copy(&fixture, dir.path().join("room.glb")).unwrap();
    let manifest = r#"scene = "room.glb"

[bake]
texel_size = 0.1
bounces = 1
samples = 1
indirect_samples = 4
ao_distance = 0.5

[[lights]]
type = "point"
name = "brazier"
position = [1.0, 1.2, 1.0]
color = [1.0, 0.6, 0.3]
intensity = 30

[[materials]]
name = "Stone"

[[materials.layers]]
op = "replace-by-alpha"
texture = "builtin:ice"
uv_scale = [2.0, 2.0]

[[materials.layers]]
op = "modulate"
factor = [0.35, 0.3, 0.25]
mask = { source = "ao", invert = true }

[[materials]]
name = "Bronze"

[[materials.layers]]
op = "lerp-by-mask"
texture = "builtin:rust"
mask = { source = "height-band", min = 0.7, max = 1.0, falloff = 0.1 }
"#;
    std::fs::write(dir.path().join("lumel.toml"), manifest).unwrap();
    let (_, baked) = bake(dir.path(), &["-q"]);
    let layers = |name: &str| baked.materials.iter().find(|m| m.name == name).map(|m| m.layers.len());
    assert_eq!((layers("Stone"), layers("Bronze"), layers("Plaster")), (Some(2), Some(1), Some(0)));
    assert!(baked.lights.iter().any(|l| l.name == "brazier"), "{:?}", baked.lights);
    assert!(baked.lights.len() >= 2, "Blender's sun and the brazier");
    assert!(baked.lightmaps.iter().all(|l| l.ao.is_some()));

    let shot = dir.path().join("shot.png");
    let out = dir.path().join("out.glb");
    let run = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .args(["render", out.to_str().unwrap(), "--size", "160x120", "-o", shot.to_str().unwrap()])
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let img = image::open(&shot).unwrap().to_rgb8();
    let lum: Vec<f32> = img.pixels().map(|p| p.0.iter().map(|&c| c as f32).sum::<f32>() / 3.0).collect();
    let mean = lum.iter().sum::<f32>() / lum.len() as f32;
    let var = lum.iter().map(|l| (l - mean).powi(2)).sum::<f32>() / lum.len() as f32;
    assert!(mean > 10.0 && var.sqrt() > 10.0, "an empty or flat render: mean {mean}, σ {}", var.sqrt());
}
