//! lumel's material and scene extras: reflectivity, animated normal maps and motions survive a
//! .glb round trip; bad values are errors naming the key.

mod common;

use glam::{Vec2, Vec3};
use lumel_io::gltf::export::write_glb;
use lumel_io::gltf::extras::{read_material, read_motions};
use lumel_io::gltf::import as gltf_import;
use lumel_scene::{
    BillboardBlend, BillboardInstance, BillboardSet, Material, Mesh, Motion, Orientation, PlayMode, Scene,
};
use serde_json::json;

fn scene() -> Scene {
    let tri = |name: &str| Mesh {
        name: name.into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Y],
        normals: vec![Vec3::Z; 3],
        uv0: vec![Vec2::ZERO; 3],
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let water = Material {
        name: "water".into(),
        reflectivity: 0.02,
        roughness: 0.05,
        normal_scroll: Some([Vec2::new(0.03, 0.01), Vec2::new(-0.02, 0.025)]),
        ..Default::default()
    };
    Scene {
        name: "extras".into(),
        meshes: vec![tri("pond"), tri("ball")],
        materials: vec![water],
        motions: vec![Motion {
            mesh: "ball".into(),
            pivot: Vec3::new(1.0, 0.0, 2.0),
            axis: Vec3::Y,
            period: -8.0,
        }],
        ..Default::default()
    }
}

#[test]
fn extras_round_trip_through_glb() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("extras.glb");
    let original = scene();
    write_glb(&original, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    let m = &back.materials[0];
    assert_eq!((m.reflectivity, m.normal_scroll), (0.02, original.materials[0].normal_scroll));
    assert_eq!(back.motions, original.motions);
}

#[test]
fn bad_extras_name_their_key() {
    let material = |e: serde_json::Value| json!({ "materials": [{ "extras": e }] });
    for (bad, key) in [
        (json!({ "lumel_reflectivity": 1.5 }), "lumel_reflectivity"),
        (json!({ "lumel_reflectivity": "shiny" }), "lumel_reflectivity"),
        (json!({ "lumel_normal_scroll": [[0, 1]] }), "lumel_normal_scroll"),
        (json!({ "lumel_normal_scroll": [[0, 1], [0, "x"]] }), "lumel_normal_scroll"),
        (json!({ "lumel_directional_lightmap": 1 }), "lumel_directional_lightmap"),
    ] {
        let e = read_material(&material(bad.clone()), 0).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains("/materials/0/extras/"), "{bad}: {e}");
    }
    let motions = |m: serde_json::Value| json!({ "scenes": [{ "extras": { "lumel_motions": m } }] });
    let good = json!([{ "mesh": "a", "pivot": [0, 0, 0], "axis": [0, 2, 0], "period": 3 }]);
    assert_eq!(read_motions(&motions(good), 0).unwrap()[0].axis, Vec3::Y);
    for (bad, key) in [
        (json!({}), "not a list"),
        (json!([{ "pivot": [0, 0, 0], "axis": [0, 1, 0], "period": 3 }]), "mesh"),
        (json!([{ "mesh": "a", "pivot": [0, 0], "axis": [0, 1, 0], "period": 3 }]), "pivot"),
        (json!([{ "mesh": "a", "pivot": [0, 0, 0], "axis": [0, 0, 0], "period": 3 }]), "axis"),
        (json!([{ "mesh": "a", "pivot": [0, 0, 0], "axis": [0, 1, 0], "period": 0 }]), "period"),
    ] {
        let e = read_motions(&motions(bad.clone()), 0).unwrap_err().to_string();
        assert!(e.contains(key), "{bad}: {e}");
    }
}

#[test]
fn a_motion_of_a_missing_mesh_is_an_error() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("orphan.glb");
    let mut s = scene();
    s.motions[0].mesh = "nothing".into();
    write_glb(&s, &path).unwrap();
    let e = gltf_import::load(&path).unwrap_err().to_string();
    assert!(e.contains("orphan.glb") && e.contains("nothing"), "{e}");
}

#[test]
fn billboards_round_trip_through_glb_with_their_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("smoke.glb");
    let mut s = scene();
    s.textures.push(lumel_builtin::flipbooks::smoke(8));
    let b = BillboardInstance {
        position: Vec3::new(1.0, 2.0, 3.0),
        size: Vec2::new(0.5, 0.7),
        rotation: 0.3,
        start: -1.5,
        light: None,
    };
    s.billboards.push(BillboardSet {
        name: "smoke".into(),
        sheet: 0,
        cols: 8,
        rows: 8,
        frames: 60,
        fps: 12.0,
        play: PlayMode::PingPong,
        blend_frames: true,
        orientation: Orientation::Cylindrical(Vec3::Y),
        blend: BillboardBlend::AlphaTest(0.4),
        tint: glam::Vec4::new(1.0, 0.9, 0.8, 0.7),
        lit: true,
        intensity: 3.0,
        soft_distance: 0.25,
        cast_shadows: true,
        instances: vec![b, BillboardInstance { light: Some(Vec3::new(10.0, 20.0, 30.0)), ..b }],
    });
    write_glb(&s, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.billboards, s.billboards);
    let sheet = &back.textures[back.billboards[0].sheet];
    assert_eq!((sheet.width, sheet.height, &sheet.rgba8), (64, 64, &s.textures[0].rgba8));
    // A bad set is an error naming the file and the key.
    let e = lumel_io::gltf::extras::read_billboards(&json!({ "scenes": [{ "extras": { "lumel_billboards": [{ "sheet": 0, "instances": [[0, 0, 0]] }] } }] }), 0)
        .unwrap_err()
        .to_string();
    assert!(e.contains("/scenes/0/extras/lumel_billboards/0/instances/0: [0,0,0] is not"), "{e}");
}

#[test]
fn a_light_marked_lumel_runtime_is_read_as_a_runtime_light() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("marked.gltf");
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": { "KHR_lights_punctual": { "lights": [
            { "type": "point", "intensity": 10.0, "extras": { "lumel_runtime": true } },
            { "type": "point", "intensity": 10.0 },
            { "type": "directional", "intensity": 10.0 },
            { "type": "point", "intensity": 10.0, "extras": { "lumel_runtime": 1 } }
        ] } },
        "nodes": [
            { "name": "a", "extensions": { "KHR_lights_punctual": { "light": 0 } } },
            { "name": "b", "extensions": { "KHR_lights_punctual": { "light": 1 } } },
            { "name": "c", "extensions": { "KHR_lights_punctual": { "light": 2 } }, "extras": { "lumel_runtime": true } }
        ],
        "scenes": [{ "nodes": [0, 1, 2] }]
    });
    std::fs::write(&path, doc.to_string()).unwrap();
    let scene = lumel_io::gltf::import::load(&path).unwrap();
    let marked: Vec<bool> = scene.lights.iter().map(|l| l.runtime.is_some()).collect();
    assert_eq!(marked, [true, false, true]);
    // Anything but a boolean is an error naming the place.
    let mut bad = doc.clone();
    bad["nodes"][1]["extensions"]["KHR_lights_punctual"]["light"] = serde_json::json!(3);
    std::fs::write(&path, bad.to_string()).unwrap();
    let e = lumel_io::gltf::import::load(&path).unwrap_err().to_string();
    assert!(e.contains("light 3 extras.lumel_runtime 1 is not true or false"), "{e}");
}

#[test]
fn lumel_extras_numbers_out_of_range_name_the_pointer_and_range() {
    let material = |e: serde_json::Value| json!({ "materials": [{ "extras": e }] });
    for (bad, want) in [
        (
            json!({ "lumel_reflectivity": 1e39 }),
            "/materials/0/extras/lumel_reflectivity: 1e+39 is not a finite number",
        ),
        (
            json!({ "lumel_reflectivity": -0.1 }),
            "/materials/0/extras/lumel_reflectivity: -0.1 is not in [0, 1]",
        ),
        (
            json!({ "lumel_normal_scroll": [[0, 1], [0, 1e39]] }),
            "/materials/0/extras/lumel_normal_scroll/1/1: 1e+39 is not a finite number",
        ),
    ] {
        let e = read_material(&material(bad.clone()), 0).unwrap_err().to_string();
        assert!(e.contains(want), "{bad}: {e}");
    }
    let motions = |m: serde_json::Value| json!({ "scenes": [{ "extras": { "lumel_motions": m } }] });
    let m = json!([{ "mesh": "a", "pivot": [0, 1e39, 0], "axis": [0, 1, 0], "period": 3 }]);
    let e = read_motions(&motions(m), 0).unwrap_err().to_string();
    assert!(e.contains("/scenes/0/extras/lumel_motions/0/pivot/1: 1e+39 is not a finite number"), "{e}");
    let m = json!([{ "mesh": "a", "pivot": [0, 0, 0], "axis": [0, 1, 0], "period": 1e39 }]);
    let e = read_motions(&motions(m), 0).unwrap_err().to_string();
    assert!(e.contains("/scenes/0/extras/lumel_motions/0/period: 1e+39 is not a finite number"), "{e}");

    let set = |s: serde_json::Value| json!({ "scenes": [{ "extras": { "lumel_billboards": [s] } }] });
    let at = "/scenes/0/extras/lumel_billboards/0";
    for (s, want) in [
        (json!({ "sheet": 0, "fps": -1, "instances": [] }), format!("{at}/fps: -1 is not in [0, ∞)")),
        (
            json!({ "sheet": 0, "intensity": 1e39, "instances": [] }),
            format!("{at}/intensity: 1e+39 is not a finite number"),
        ),
        (
            json!({ "sheet": 0, "tint": [1, 1, -1, 1], "instances": [] }),
            format!("{at}/tint/2: -1 is not in [0, ∞)"),
        ),
        (
            json!({ "sheet": 0, "blend": { "mode": "alpha-test", "cutoff": 2 }, "instances": [] }),
            format!("{at}/blend/cutoff: 2 is not in [0, 1]"),
        ),
        (
            json!({ "sheet": 0, "instances": [[0, 1e39, 0, 1, 1, 0, 0]] }),
            format!("{at}/instances/0/1: 1e+39 is not a finite number"),
        ),
        (
            json!({ "sheet": 0, "instances": [[0, 0, 0, 1, 1, 0, 0, 1, -2, 1]] }),
            format!("{at}/instances/0/8: -2 is not in [0, ∞)"),
        ),
    ] {
        let e = lumel_io::gltf::extras::read_billboards(&set(s.clone()), 0).unwrap_err().to_string();
        assert!(e.contains(&want), "{s}: {e}");
    }
}

#[test]
fn a_lumel_sky_that_is_not_finite_and_non_negative_names_its_pointer() {
    let dir = tempfile::tempdir().unwrap();
    for (sky, want) in [
        (
            json!({ "color": [1, 1e39, 0] }),
            "/scenes/0/extras/lumel_sky/color/1: 1e+39 is not a finite number",
        ),
        (json!({ "color": [1, -1, 0] }), "/scenes/0/extras/lumel_sky/color/1: -1 is not in [0, ∞)"),
        (
            json!({ "color": [1, 1, 1], "intensity": -2 }),
            "/scenes/0/extras/lumel_sky/intensity: -2 is not in [0, ∞)",
        ),
    ] {
        let mut d = common::wall();
        d.json["scenes"][0]["extras"] = json!({ "lumel_sky": sky });
        let path = d.write_glb(dir.path(), "sky");
        let text = common::err_text(gltf_import::load(&path), "sky.glb");
        assert!(text.contains(want), "{sky}: {text}");
    }
}
