//! Light values out of KHR_lights_punctual's ranges are import errors naming the file, the
//! JSON pointer, the value and the range: an intensity that overflows f32, a negative one, a
//! colour outside [0, 1], a range of 0, spot cones out of order.

mod common;

use common::{err_text, wall};
use serde_json::{json, Value};

fn with_light(light: Value) -> common::Doc {
    let mut d = wall();
    d.json["extensionsUsed"] = json!(["KHR_lights_punctual"]);
    d.json["extensions"] = json!({ "KHR_lights_punctual": { "lights": [light] } });
    d.node(json!({ "name": "lamp", "translation": [0, 2, 0], "extensions": { "KHR_lights_punctual": { "light": 0 } } }), true);
    d
}

#[test]
fn light_values_out_of_range_name_the_pointer() {
    let dir = tempfile::tempdir().unwrap();
    let at = "/extensions/KHR_lights_punctual/lights/0";
    for (light, want) in [
        (
            json!({ "type": "point", "intensity": 1e39 }),
            format!("{at}/intensity: 1e+39 is not a finite number"),
        ),
        (json!({ "type": "point", "intensity": -5 }), format!("{at}/intensity: -5 is negative")),
        (json!({ "type": "point", "color": [1, 2, 0] }), format!("{at}/color/1: 2 is not in [0, 1]")),
        (json!({ "type": "point", "range": 0 }), format!("{at}/range: 0 is not > 0")),
        (
            json!({ "type": "spot", "spot": { "innerConeAngle": 0.8, "outerConeAngle": 0.5 } }),
            format!("{at}/spot: innerConeAngle 0.8 and outerConeAngle 0.5 are not 0 ≤ inner < outer ≤ π/2"),
        ),
    ] {
        let path = with_light(light.clone()).write_glb(dir.path(), "lamp");
        let text = err_text(lumel_io::gltf::import::load(&path), "lamp.glb");
        assert!(text.contains(&want), "{light}: {text}");
    }
    // In range: loads, with the light.
    let ok = with_light(json!({ "type": "spot", "intensity": 0, "spot": { "outerConeAngle": 1.5 } }));
    let scene = lumel_io::gltf::import::load(&ok.write_glb(dir.path(), "ok")).unwrap();
    assert_eq!(scene.lights.len(), 1);
}

#[test]
fn a_page_or_light_that_is_not_finite_and_non_negative_is_never_written() {
    use glam::{Vec2, Vec3};
    use lumel_scene::*;
    let scene = || Scene {
        name: "values".into(),
        meshes: vec![Mesh {
            name: "floor".into(),
            positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
            normals: vec![Vec3::Y; 3],
            uv0: vec![Vec2::ZERO; 3],
            uv1: Some(vec![Vec2::splat(0.1), Vec2::new(0.9, 0.1), Vec2::new(0.1, 0.9)]),
            indices: vec![0, 2, 1],
            ..Default::default()
        }],
        materials: vec![Material {
            lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }),
            ..Default::default()
        }],
        lightmaps: vec![common::baked_like_page()],
        ..Default::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    lumel_io::gltf::export::write_glb(&scene(), &out).unwrap();
    let before = common::names(dir.path());
    let mut negative = scene();
    negative.lightmaps[0].texels[7] = [0.5, -5.0, 0.5];
    let mut infinite = scene();
    infinite.lightmaps[0].texels[0] = [f32::INFINITY, 0.0, 0.0];
    let mut light = scene();
    light.lights.push(Light { name: "sun".into(), intensity: f32::INFINITY, ..Default::default() });
    for (what, s, want) in [
        ("a negative texel", negative, "lightmap 0: texel (7, 0) is [0.5, -5.0, 0.5], not finite and ≥ 0"),
        ("an infinite texel", infinite, "lightmap 0: texel (0, 0) is [inf, 0.0, 0.0]"),
        ("an infinite light", light, "light 0 \"sun\": intensity inf"),
    ] {
        let e = lumel_io::gltf::export::write_glb(&s, &out).unwrap_err().to_string();
        assert!(e.contains("out.glb") && e.contains(want), "{what}: {e}");
        assert_eq!(common::names(dir.path()), before, "{what}: the previous set stays as it was");
    }
}

#[test]
fn material_and_transform_values_out_of_range_name_the_pointer() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.json["materials"] = json!([{ "pbrMetallicRoughness": { "baseColorFactor": [0.5, 0.5, 1.5, 1] } }]);
    d.json["meshes"][0]["primitives"][0]["material"] = json!(0);
    let text = err_text(lumel_io::gltf::import::load(&d.write_glb(dir.path(), "paint")), "paint.glb");
    assert!(
        text.contains("/materials/0/pbrMetallicRoughness/baseColorFactor/2: 1.5 is not in [0, 1]"),
        "{text}"
    );
    let mut d = wall();
    d.json["nodes"][0]["scale"] = json!([1, 1e39, 1]);
    let text = err_text(lumel_io::gltf::import::load(&d.write_glb(dir.path(), "huge")), "huge.glb");
    assert!(text.contains("/nodes/0/scale/1: 1e+39 is not a finite number"), "{text}");
}
