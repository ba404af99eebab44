//! The `lumel.toml` reader on arbitrary text, its textures and sky in the assets, then the
//! manifest applied to a small scene (material "stone", mesh "quad").
#![no_main]

use glam::{Vec2, Vec3};
use libfuzzer_sys::fuzz_target;
use lumel_scene::{Material, Mesh, Scene};
use std::path::Path;
use std::sync::OnceLock;

static FILES: OnceLock<lumel_io::MemoryFiles> = OnceLock::new();
static SCENE: OnceLock<Scene> = OnceLock::new();

fn scene() -> Scene {
    let quad = Mesh {
        name: "quad".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z; 3],
        uv0: vec![Vec2::ZERO; 3],
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let stone = Material { name: "stone".into(), ..Default::default() };
    Scene { meshes: vec![quad], materials: vec![stone], ..Default::default() }
}

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let Ok(text) = std::str::from_utf8(data) else { return };
    let mut files = FILES.get_or_init(lumel_fuzz::assets).clone();
    files.insert("scene.glb", Vec::new());
    let path = Path::new("lumel.toml");
    if let Ok(m) = lumel_io::manifest::read_manifest_from_memory(path, text, files, lumel_fuzz::MAX_MEMORY)
    {
        let mut s = SCENE.get_or_init(scene).clone();
        let _ = m.apply(&mut s);
    }
});
