//! Writes a scene exactly as lumel loads it, as JSON, for other renderers (the Mitsuba
//! reference of `tools/mitsuba_cornell.py`):
//! `cargo run --release -p lumel-io --example dump_scene -- builtin:cornell scene.json`.
//!
//! Units and conventions are lumel's: metres, right-handed, y up; linear RGB; `base_color`
//! is the diffuse reflectance ρ, `emissive` the emitted radiance (cd/m²); point lights in
//! candela; area lights (rect, disk) in cd/m²; each mesh's `normals` per vertex (the side a
//! face lights and is lit from), three `indices` per triangle.

use lumel_scene::{LightKind, Scene};
use serde_json::{json, Value};

fn v3(v: glam::Vec3) -> Value {
    json!([v.x, v.y, v.z])
}

fn dump(scene: &Scene) -> Value {
    let meshes: Vec<Value> = scene
        .meshes
        .iter()
        .map(|m| {
            json!({
                "name": m.name,
                "material": m.material,
                "positions": m.positions.iter().flat_map(|p| p.to_array()).collect::<Vec<_>>(),
                "normals": m.normals.iter().flat_map(|n| n.to_array()).collect::<Vec<_>>(),
                "indices": m.indices,
            })
        })
        .collect();
    let materials: Vec<Value> = scene
        .materials
        .iter()
        .map(|m| {
            json!({
                "name": m.name,
                "base_color": m.base_color.to_array(),
                "emissive": v3(m.emissive),
                "double_sided": m.double_sided,
                "textured": m.base_color_texture.is_some() || m.emissive_texture.is_some(),
            })
        })
        .collect();
    let lights: Vec<Value> = scene
        .lights
        .iter()
        .map(|l| {
            let mut j = json!({
                "name": l.name,
                "color": v3(l.color),
                "intensity": l.intensity,
                "position": v3(l.position),
                "direction": v3(l.direction),
                "radius": l.radius,
                "range": l.range,
            });
            let kind = match l.kind {
                LightKind::Point => json!({"kind": "point"}),
                LightKind::Spot { inner_cone, outer_cone } => {
                    json!({"kind": "spot", "inner_cone": inner_cone, "outer_cone": outer_cone})
                }
                LightKind::Directional => json!({"kind": "directional"}),
                LightKind::Rect { width, height, right } => {
                    json!({"kind": "rect", "width": width, "height": height, "right": v3(right)})
                }
                LightKind::Disk { radius } => json!({"kind": "disk", "disk_radius": radius}),
            };
            j.as_object_mut().unwrap().extend(kind.as_object().unwrap().clone());
            j
        })
        .collect();
    let cameras: Vec<Value> = scene
        .cameras
        .iter()
        .map(|c| {
            json!({
                "name": c.name,
                "position": v3(c.position),
                "forward": v3(c.forward),
                "up": v3(c.up),
                "yfov": c.yfov,
                "znear": c.znear,
                "zfar": c.zfar,
            })
        })
        .collect();
    json!({
        "scene": scene.name,
        "units": "metres; radiance cd/m2; point intensity cd; linear RGB",
        "meshes": meshes,
        "materials": materials,
        "lights": lights,
        "cameras": cameras,
        "sky": scene.sky.is_some(),
    })
}

fn main() {
    let mut args = std::env::args().skip(1);
    let (Some(spec), Some(out)) = (args.next(), args.next()) else {
        eprintln!("usage: dump_scene <scene: file or builtin:NAME> <out.json>");
        std::process::exit(2);
    };
    let scene = lumel_io::load(&spec).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(1);
    });
    let text = serde_json::to_string(&dump(&scene)).expect("JSON");
    lumel_io::fs::atomic::write(std::path::Path::new(&out), text.as_bytes()).unwrap_or_else(|e| {
        eprintln!("error: {out}: {e}");
        std::process::exit(1);
    });
    eprintln!(
        "wrote {out}: {} meshes, {} triangles, {} materials, {} lights, {} cameras",
        scene.meshes.len(),
        scene.triangle_count(),
        scene.materials.len(),
        scene.lights.len(),
        scene.cameras.len()
    );
}
