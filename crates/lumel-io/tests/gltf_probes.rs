//! Reflection probes survive write_glb → load as `extras.lumel_probe` nodes; bad extras are
//! errors, not panics.

use glam::{Vec2, Vec3};
use lumel_io::gltf::export::write_glb;
use lumel_io::gltf::import as gltf_import;
use lumel_io::gltf::probes::probe_from_node;
use lumel_scene::*;
use serde_json::json;

fn scene() -> Scene {
    let quad = Mesh {
        name: "ball".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z; 3],
        uv0: vec![Vec2::ZERO; 3],
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let fixed = Probe {
        name: "hall".into(),
        position: Vec3::new(1.0, 2.0, 3.0),
        size: 64,
        box_extent: Some((Vec3::new(-4.0, 0.0, -2.0), Vec3::new(5.0, 3.0, 4.0))),
        exclude: Some("ball".into()),
        ..Default::default()
    };
    let live = Probe { name: "live".into(), dynamic: true, faces_per_frame: 2, ..Default::default() };
    let on_change = Probe { name: "lazy".into(), dynamic: true, on_change: true, ..Default::default() };
    Scene {
        name: "probes".into(),
        meshes: vec![quad],
        materials: vec![Material { roughness: 0.25, ..Default::default() }],
        probes: vec![fixed, live, on_change],
        ..Default::default()
    }
}

#[test]
fn probes_round_trip_through_glb() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("probes.glb");
    let original = scene();
    write_glb(&original, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.probes, original.probes);
    assert_eq!(back.materials[0].roughness, 0.25);
}

#[test]
fn probe_extras_are_checked() {
    let doc = |p: serde_json::Value| json!({ "nodes": [{ "extras": { "lumel_probe": p } }] });
    let at = glam::Mat4::from_translation(Vec3::X);
    let p = probe_from_node(&doc(json!({})), 0, "p", at).unwrap().unwrap();
    assert_eq!((p.position, p.size, p.dynamic, p.faces_per_frame), (Vec3::X, 128, false, 6));
    let boxed = doc(json!({ "box_min": [-1, -1, -1], "box_max": [1, 1, 1] }));
    let b = probe_from_node(&boxed, 0, "p", at).unwrap().unwrap().box_extent.unwrap();
    assert_eq!(b, (Vec3::new(0.0, -1.0, -1.0), Vec3::new(2.0, 1.0, 1.0)));
    for bad in [
        json!(3),
        json!({ "size": 0 }),
        json!({ "size": -5 }),
        json!({ "faces_per_frame": 7 }),
        json!({ "box_min": [0, 0, 0] }),
        json!({ "box_min": [1, 1, 1], "box_max": [0, 0, 0] }),
        json!({ "box_min": [0, "a", 0], "box_max": [1, 1, 1] }),
        json!({ "dynamic": "yes" }),
        json!({ "exclude": 4 }),
        json!({ "on_change": true }),
        json!({ "dynamic": true, "on_change": 1 }),
    ] {
        assert!(probe_from_node(&doc(bad.clone()), 0, "p", at).is_err(), "{bad} accepted");
    }
    assert!(probe_from_node(&json!({ "nodes": [{}] }), 0, "p", at).unwrap().is_none());
}
