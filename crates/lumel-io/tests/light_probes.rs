//! Irradiance light probes: placement from glTF extras and the manifest, the baked set through
//! `LUMEL_light_probes` (write_glb → import, exact), and damaged extensions as errors naming
//! the JSON place.

mod common;

use common::{err_text, glb_bytes, triangle_scene, wall};
use glam::{Mat4, Quat, UVec3, Vec3};
use lumel_io::gltf::export::write_glb;
use lumel_io::gltf::import as gltf_import;
use lumel_io::gltf::light_probes::{point_from_node, volume_from_node};
use lumel_scene::light_probes::{LightProbe, LightProbes, ProbeGrid};
use lumel_scene::*;
use serde_json::{json, Value};
use std::path::Path;

fn near(a: Vec3, b: Vec3) -> bool {
    a.distance(b) < 1e-5
}

#[test]
fn a_volume_node_is_the_world_box_of_its_cube() {
    let mut d = wall();
    let rotation = Quat::from_rotation_y(std::f32::consts::FRAC_PI_4);
    let volume = d.node(
        json!({ "name": "hall", "translation": [1, 2, 3], "rotation": rotation.to_array(),
                "scale": [2, 1, 0.5], "extras": { "lumel_probe_volume": { "spacing": 0.5 } } }),
        false,
    );
    let point = d.node(
        json!({ "name": "desk", "translation": [0, 1, 0], "extras": { "lumel_light_probe": true } }),
        false,
    );
    let empty = d.node(json!({ "name": "other", "extras": { "lumel_light_probe": {} } }), false);
    let off = d.node(json!({ "extras": { "lumel_light_probe": false, "lumel_probe_volume": false } }), false);
    d.node(
        json!({ "name": "room", "translation": [10, 0, 0], "children": [volume, point, empty, off] }),
        true,
    );
    let dir = tempfile::tempdir().unwrap();
    let scene = gltf_import::load(&d.write_glb(dir.path(), "placed")).unwrap();

    assert_eq!(scene.probe_volumes.len(), 1);
    let v = &scene.probe_volumes[0];
    assert_eq!((v.name.as_str(), v.spacing), ("hall", Some(0.5)));
    // 45° about y: x and z each reach 2·cos 45° + 0.5·sin 45° from the centre (11, 2, 3).
    let r = 2.5 * std::f32::consts::FRAC_1_SQRT_2;
    assert!(near(v.min, Vec3::new(11.0 - r, 1.0, 3.0 - r)), "{}", v.min);
    assert!(near(v.max, Vec3::new(11.0 + r, 3.0, 3.0 + r)), "{}", v.max);
    let points: Vec<(&str, Vec3)> =
        scene.probe_points.iter().map(|p| (p.name.as_str(), p.position)).collect();
    assert_eq!(points, [("desk", Vec3::new(10.0, 1.0, 0.0)), ("other", Vec3::new(10.0, 0.0, 0.0))]);
}

#[test]
fn bad_placement_extras_name_the_node_and_key() {
    let doc = |extras: Value| json!({ "nodes": [{}, { "extras": extras }] });
    let at = Mat4::IDENTITY;
    let v = volume_from_node(&doc(json!({ "lumel_probe_volume": true })), 1, "v", at).unwrap().unwrap();
    assert_eq!((v.min, v.max, v.spacing), (Vec3::NEG_ONE, Vec3::ONE, None));
    for (bad, key) in [
        (json!(3), "extras.lumel_probe_volume"),
        (json!("yes"), "extras.lumel_probe_volume"),
        (json!([1]), "extras.lumel_probe_volume"),
        (json!({ "spacing": 0 }), "extras.lumel_probe_volume.spacing"),
        (json!({ "spacing": -1.5 }), "extras.lumel_probe_volume.spacing"),
        (json!({ "spacing": "1" }), "extras.lumel_probe_volume.spacing"),
    ] {
        let e = volume_from_node(&doc(json!({ "lumel_probe_volume": bad })), 1, "v", at).unwrap_err().0;
        assert!(e.starts_with(&format!("node 1 {key}")), "{e}");
    }
    let flat = Mat4::from_scale(Vec3::new(1.0, 0.0, 1.0));
    let e = volume_from_node(&doc(json!({ "lumel_probe_volume": {} })), 1, "v", flat).unwrap_err().0;
    assert!(e.contains("node 1 extras.lumel_probe_volume") && e.contains("zero size"), "{e}");
    for bad in [json!(1), json!("here"), json!([0, 0, 0])] {
        let e = point_from_node(&doc(json!({ "lumel_light_probe": bad })), 1, "p", at).unwrap_err().0;
        assert!(e.starts_with("node 1 extras.lumel_light_probe"), "{e}");
    }

    // Through the importer: the file and the node.
    let dir = tempfile::tempdir().unwrap();
    let mut d = wall();
    d.node(json!({ "extras": { "lumel_probe_volume": { "spacing": 0 } } }), true);
    let text = err_text(gltf_import::load(&d.write_glb(dir.path(), "spacing")), "spacing.glb");
    assert!(text.contains("node 1 extras.lumel_probe_volume.spacing 0"), "{text}");
    let mut d = wall();
    d.node(json!({ "scale": [1, 1, 0], "extras": { "lumel_probe_volume": {} } }), true);
    let text = err_text(gltf_import::load(&d.write_glb(dir.path(), "flat")), "flat.glb");
    assert!(text.contains("node 1 extras.lumel_probe_volume") && text.contains("zero size"), "{text}");
    let mut d = wall();
    d.node(json!({ "extras": { "lumel_light_probe": 2 } }), true);
    let text = err_text(gltf_import::load(&d.write_glb(dir.path(), "point")), "point.glb");
    assert!(text.contains("node 1 extras.lumel_light_probe 2"), "{text}");
}

/// Values no two probes share and no decimal prints exactly.
fn odd(i: usize, k: usize) -> f32 {
    ((i * 37 + k * 11) as f32 * 0.173_205_08).sin() * 3.0 + 1.0 / 3.0
}

/// Two grids (2×1×1 and 1×2×2) and two hand-placed probes, probe 3 invalid, 2×2 visibility.
fn baked() -> LightProbes {
    let grids = vec![
        ProbeGrid {
            name: "hall".into(),
            min: Vec3::new(-2.0, 0.0, -1.0),
            max: Vec3::new(2.0, 3.0, 1.0),
            counts: UVec3::new(2, 1, 1),
            first: 0,
        },
        ProbeGrid {
            name: "stair".into(),
            min: Vec3::new(0.25, 0.1, 0.3),
            max: Vec3::new(1.75, 4.2, 2.9),
            counts: UVec3::new(1, 2, 2),
            first: 2,
        },
    ];
    let probes = (0..8)
        .map(|i| LightProbe {
            position: Vec3::new(odd(i, 0), odd(i, 1), odd(i, 2)),
            sh: std::array::from_fn(|k| Vec3::new(odd(i, 3 * k + 3), odd(i, 3 * k + 4), odd(i, 3 * k + 5))),
            valid: i != 3,
        })
        .collect();
    let visibility = (0..8 * 4).map(|t| [odd(t, 40).abs(), odd(t, 41).abs()]).collect();
    LightProbes { grids, probes, first_point: 6, resolution: 2, visibility }
}

#[test]
fn light_probes_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("baked.glb");
    let mut scene = triangle_scene("probes");
    scene.light_probes = Some(baked());
    let report = write_glb(&scene, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    let (a, b) = (back.light_probes.as_ref().unwrap(), scene.light_probes.as_ref().unwrap());
    assert_eq!(a, b);
    let bits = |lp: &LightProbes| -> Vec<u32> {
        let sh = lp.probes.iter().flat_map(|p| p.sh.iter().flat_map(|c| c.to_array()));
        sh.chain(lp.visibility.iter().flatten().copied()).map(f32::to_bits).collect()
    };
    assert_eq!(bits(a), bits(b), "bit for bit");

    let json = glb_json(&std::fs::read(&path).unwrap()).0;
    let used: Vec<&str> =
        json["extensionsUsed"].as_array().unwrap().iter().filter_map(Value::as_str).collect();
    assert!(used.contains(&"LUMEL_light_probes"), "{used:?}");
    let required = json["extensionsRequired"].as_array().map_or(0, |r| r.len());
    assert_eq!(required, 0);
    let e = &json["extensions"]["LUMEL_light_probes"];
    assert_eq!((e["resolution"].clone(), e["firstPoint"].clone()), (json!(2), json!(6)));
    assert_eq!(e["grids"][1]["counts"], json!([1, 2, 2]));
    // One Bevy volume per grid beside the .glb, named in its grid's entry, listed in the report.
    for k in 0..2 {
        let uri = e["grids"][k]["bevy"]["uri"].as_str().unwrap();
        assert!(uri.starts_with(&format!("baked.irradiance{k}.")) && uri.ends_with(".ktx2"), "{uri}");
        assert!(dir.path().join(uri).is_file());
        assert!(report.files.contains(&dir.path().join(uri)));
    }
    // The accessors' alignment: every view 4-byte aligned.
    for v in json["bufferViews"].as_array().unwrap() {
        assert_eq!(v["byteOffset"].as_u64().unwrap_or(0) % 4, 0);
    }

    // A re-export without probes takes the volumes of the previous set away.
    scene.light_probes = None;
    write_glb(&scene, &path).unwrap();
    assert!(gltf_import::load(&path).unwrap().light_probes.is_none());
    let left: Vec<String> =
        common::names(dir.path()).into_iter().filter(|n| n.contains("irradiance")).collect();
    assert!(left.is_empty(), "{left:?}");
}

#[test]
fn placement_requests_survive_an_export() {
    let dir = tempfile::tempdir().unwrap();
    let mut scene = triangle_scene("probes");
    scene.probe_volumes = vec![ProbeVolume {
        name: "room".into(),
        min: Vec3::new(-1.0, 0.0, -2.0),
        max: Vec3::new(3.0, 2.5, 2.0),
        spacing: Some(0.75),
    }];
    scene.probe_points = vec![ProbePoint { name: "corner".into(), position: Vec3::new(0.5, 1.0, -1.5) }];
    let path = dir.path().join("placed.glb");
    write_glb(&scene, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.probe_points, scene.probe_points);
    let (v, w) = (&back.probe_volumes[0], &scene.probe_volumes[0]);
    assert!(near(v.min, w.min) && near(v.max, w.max), "{v:?}");
    assert_eq!((v.name.as_str(), v.spacing), ("room", Some(0.75)));
    // Read back and written again: the nodes carry them, nothing is doubled.
    let again = dir.path().join("again.glb");
    write_glb(&back, &again).unwrap();
    let twice = gltf_import::load(&again).unwrap();
    assert_eq!((twice.probe_volumes.len(), twice.probe_points.len()), (1, 1));
}

/// The JSON and BIN chunks of a GLB.
fn glb_json(b: &[u8]) -> (Value, Vec<u8>) {
    let word = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let json = serde_json::from_slice(&b[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin = if b.len() > bin_at { b[bin_at + 8..bin_at + 8 + word(bin_at)].to_vec() } else { Vec::new() };
    (json, bin)
}

/// The error loading `baked.glb` with its JSON changed by `damage`.
fn damaged(dir: &Path, name: &str, damage: impl FnOnce(&mut Value, &mut Vec<u8>)) -> String {
    let mut scene = triangle_scene("probes");
    scene.light_probes = Some(baked());
    let good = dir.join("good.glb");
    write_glb(&scene, &good).unwrap();
    let (mut json, mut bin) = glb_json(&std::fs::read(&good).unwrap());
    damage(&mut json, &mut bin);
    let path = dir.join(name);
    std::fs::write(&path, glb_bytes(&json, &bin)).unwrap();
    err_text(gltf_import::load(&path), name)
}

/// The extension, taken out of the document.
fn ext(j: &mut Value) -> Value {
    j["extensions"]["LUMEL_light_probes"].take()
}

/// The extension with `key` set to `v`.
fn set(j: &mut Value, key: &str, v: Value) {
    let mut e = ext(j);
    e[key] = v;
    j["extensions"]["LUMEL_light_probes"] = e;
}

/// A change to a good file's JSON and BIN chunks.
type Damage = Box<dyn FnOnce(&mut Value, &mut Vec<u8>)>;

#[test]
fn a_damaged_extension_names_the_place() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let cases: Vec<(&str, Damage, &[&str])> = vec![
        ("res0.glb", Box::new(|j, _| set(j, "resolution", json!(0))), &[".resolution: 0"]),
        ("res65.glb", Box::new(|j, _| set(j, "resolution", json!(65))), &[".resolution: 65"]),
        (
            "count.glb",
            Box::new(|j, _| {
                let positions = j["extensions"]["LUMEL_light_probes"]["positions"].clone();
                set(j, "irradiance", positions)
            }),
            &[".irradiance: accessor", "has 8 elements, expected 72"],
        ),
        (
            "type.glb",
            Box::new(|j, _| {
                let positions = j["extensions"]["LUMEL_light_probes"]["positions"].clone();
                set(j, "validity", positions)
            }),
            &[".validity: accessor", "has type Vec3 F32, expected Scalar U8"],
        ),
        (
            "missing.glb",
            Box::new(|j, _| set(j, "visibility", json!(999))),
            &[".visibility: accessor 999 does not exist"],
        ),
        (
            "counts.glb",
            Box::new(|j, _| {
                let mut e = ext(j);
                e["grids"][1]["counts"] = json!([1, 2, 3]);
                j["extensions"]["LUMEL_light_probes"] = e;
            }),
            &[".firstPoint: 6 is not 8"],
        ),
        (
            "first.glb",
            Box::new(|j, _| {
                let mut e = ext(j);
                e["grids"][1]["first"] = json!(1);
                j["extensions"]["LUMEL_light_probes"] = e;
            }),
            &[".grids[1].first 1 is not 2"],
        ),
        (
            "box.glb",
            Box::new(|j, _| {
                let mut e = ext(j);
                e["grids"][0]["max"] = json!([2, -1, 1]);
                j["extensions"]["LUMEL_light_probes"] = e;
            }),
            &[".grids[0]: min"],
        ),
        (
            "nan.glb",
            Box::new(|j, bin| {
                let a = j["extensions"]["LUMEL_light_probes"]["positions"].as_u64().unwrap() as usize;
                let view = j["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
                let at = j["bufferViews"][view]["byteOffset"].as_u64().unwrap_or(0) as usize;
                bin[at + 12 * 5 + 4..at + 12 * 5 + 8].copy_from_slice(&f32::NAN.to_le_bytes());
            }),
            &[".positions: element 5 is not finite"],
        ),
        (
            "valid.glb",
            Box::new(|j, bin| {
                let a = j["extensions"]["LUMEL_light_probes"]["validity"].as_u64().unwrap() as usize;
                let view = j["accessors"][a]["bufferView"].as_u64().unwrap() as usize;
                let at = j["bufferViews"][view]["byteOffset"].as_u64().unwrap_or(0) as usize;
                bin[at + 2] = 7;
            }),
            &[".validity: element 2 is 7"],
        ),
        (
            "object.glb",
            Box::new(|j, _| j["extensions"]["LUMEL_light_probes"] = json!([1])),
            &["is not an object"],
        ),
    ];
    for (name, damage, wanted) in cases {
        let text = damaged(d, name, damage);
        assert!(text.contains("extensions.LUMEL_light_probes"), "{name}: {text}");
        for w in wanted {
            assert!(text.contains(w), "{name}: expected \"{w}\" in: {text}");
        }
    }
}

#[test]
fn an_inconsistent_set_is_refused_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.glb");
    let mut scene = triangle_scene("probes");
    let mut lp = baked();
    lp.visibility.pop();
    scene.light_probes = Some(lp);
    let e = write_glb(&scene, &path).unwrap_err().to_string();
    assert!(e.contains("light probes: visibility holds 31 texels"), "{e}");
    let mut lp = baked();
    lp.grids[1].first = 3;
    scene.light_probes = Some(lp);
    let e = write_glb(&scene, &path).unwrap_err().to_string();
    assert!(e.contains("grid 1 \"stair\" starts at probe 3"), "{e}");
    assert!(!path.exists());
}

const ROOM: &str = r#"scene = "room.glb"

[[probe_volume]]
name = "hall"
min = [-1, 0, -1]
max = [1, 2.5, 1]
spacing = 0.5

[[probe_volume]]
min = [2, 0, 2]
max = [3, 1, 3]

[[light_probe]]
name = "desk"
position = [0.5, 1, 0.25]

[[light_probe]]
position = [2, 0.5, 2]
"#;

#[test]
fn manifest_places_probes() {
    let dir = tempfile::tempdir().unwrap();
    write_glb(&triangle_scene("probes"), &dir.path().join("room.glb")).unwrap();
    let toml = dir.path().join("lumel.toml");
    std::fs::write(&toml, ROOM).unwrap();
    let scene = lumel_io::load(toml.to_str().unwrap()).unwrap();
    assert_eq!(
        scene.probe_volumes,
        [
            ProbeVolume {
                name: "hall".into(),
                min: Vec3::new(-1.0, 0.0, -1.0),
                max: Vec3::new(1.0, 2.5, 1.0),
                spacing: Some(0.5)
            },
            ProbeVolume {
                name: "manifest probe volume 1".into(),
                min: Vec3::new(2.0, 0.0, 2.0),
                max: Vec3::new(3.0, 1.0, 3.0),
                spacing: None
            },
        ]
    );
    assert_eq!(
        scene.probe_points,
        [
            ProbePoint { name: "desk".into(), position: Vec3::new(0.5, 1.0, 0.25) },
            ProbePoint { name: "manifest light probe 1".into(), position: Vec3::new(2.0, 0.5, 2.0) },
        ]
    );

    for (text, wanted) in [
        ("[[probe_volume]]\nmin = [0, 0, 0]\nmax = [1, 0, 1]\n", "line 5, column 7: probe_volume[0]: min"),
        (
            "[[probe_volume]]\nmin = [0, 0, 0]\nmax = [1, 1, 1]\nspacing = 0\n",
            "line 6, column 11: probe_volume[0].spacing 0 is not a finite number > 0",
        ),
        (
            "[[probe_volume]]\nmin = [0, nan, 0]\nmax = [1, 1, 1]\n",
            "line 4, column 7: probe_volume[0].min[1] NaN is not a finite number",
        ),
        ("[[probe_volume]]\nmin = [0, 0, 0]\n", "missing field `max`"),
        (
            "[[light_probe]]\nposition = [0, inf, 0]\n",
            "line 4, column 12: light_probe[0].position[1] inf is not a finite number",
        ),
        ("[[light_probe]]\nposition = [0, 0, 0]\nsize = 3\n", "unknown field `size`"),
    ] {
        std::fs::write(&toml, format!("scene = \"room.glb\"\n\n{text}")).unwrap();
        let e = lumel_io::load(toml.to_str().unwrap()).unwrap_err().to_string();
        assert!(e.contains("lumel.toml") && e.contains(wanted), "expected \"{wanted}\" in: {e}");
    }
}

#[test]
fn a_probe_lit_node_names_its_meshes_and_a_bad_flag_is_an_error() {
    let mut d = wall();
    let quad = [[0.0, 0.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 1.0], [0.0, 1.0, 1.0]];
    let m = d.mesh("crate", &quad, Some(&[[0.0, 0.0, 1.0]; 4]), &[0, 1, 2, 0, 2, 3]);
    d.node(json!({ "name": "crate", "mesh": m, "extras": { "lumel_probe_lit": true } }), true);
    let dir = tempfile::tempdir().unwrap();
    let scene = gltf_import::load(&d.write_glb(dir.path(), "lit")).unwrap();
    assert_eq!(scene.probe_lit, ["crate"]);
    assert!(scene.is_probe_lit("crate") && !scene.is_probe_lit("wall"));

    let mut d = wall();
    d.node(json!({ "name": "odd", "extras": { "lumel_probe_lit": "yes" } }), true);
    let e = err_text(gltf_import::load(&d.write_glb(dir.path(), "odd")), "odd.glb");
    assert!(e.contains("extras.lumel_probe_lit") && e.contains("not true or false"), "{e}");
}
