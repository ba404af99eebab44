//! `lumel bake` gives the user's scene back: an arcade exported from Blender
//! (tests/fixtures/arcade.glb, tools/blender_arcade.py: nine named objects, six of them
//! instances of one column mesh under a turned parent, custom properties, a sun and two
//! point lights) comes out with every node's name, transform, parent and extras, each
//! object its own mesh; the column instances share their geometry and differ in TEXCOORD_1;
//! each primitive's lightmap region is its own; an instance in the wall's shadow is baked
//! darker than one in the sun. `--merge-batches` writes the paper's merged batches instead.

use glam::{Quat, Vec2, Vec3};
use serde_json::Value;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::process::Command;

fn fixture() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arcade.glb")
}

/// Bakes the arcade (coarse texels: the test checks structure, not light) into `dir`.
fn bake(dir: &Path, extra: &[&str]) -> PathBuf {
    let out = dir.join("arcade.glb");
    let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .arg("bake")
        .arg(fixture())
        .args(["-o", out.to_str().unwrap(), "--texels-per-metre", "8", "--lightmap-encoding", "exr"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "lumel bake: {}", String::from_utf8_lossy(&o.stderr));
    out
}

/// The JSON chunk of a .glb.
fn json(glb: &Path) -> Value {
    let bytes = std::fs::read(glb).unwrap();
    let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + n]).unwrap()
}

/// Per named node: (parent name, translation, rotation, scale, extras, mesh name).
type NodeFacts = (Option<String>, Vec3, Quat, Vec3, Value, Option<String>);

fn nodes(doc: &Value) -> BTreeMap<String, NodeFacts> {
    let list = doc["nodes"].as_array().unwrap();
    let mut parent = vec![None; list.len()];
    for (i, n) in list.iter().enumerate() {
        for c in n["children"].as_array().into_iter().flatten() {
            parent[c.as_u64().unwrap() as usize] = Some(i);
        }
    }
    let v3 = |v: &Value, d: Vec3| v.as_array().map_or(d, |a| Vec3::from_slice(&floats(a)));
    list.iter()
        .enumerate()
        .map(|(i, n)| {
            let rotation = n["rotation"].as_array().map_or(Quat::IDENTITY, |a| Quat::from_slice(&floats(a)));
            let mesh =
                n["mesh"].as_u64().map(|m| doc["meshes"][m as usize]["name"].as_str().unwrap().to_string());
            let facts = (
                parent[i].map(|p| list[p]["name"].as_str().unwrap().to_string()),
                v3(&n["translation"], Vec3::ZERO),
                rotation,
                v3(&n["scale"], Vec3::ONE),
                n["extras"].clone(),
                mesh,
            );
            (n["name"].as_str().unwrap().to_string(), facts)
        })
        .collect()
}

fn floats(a: &[Value]) -> Vec<f32> {
    a.iter().map(|v| v.as_f64().unwrap() as f32).collect()
}

#[test]
fn the_arcade_keeps_its_nodes_names_transforms_hierarchy_and_extras() {
    let dir = tempfile::tempdir().unwrap();
    let (input, output) = (json(&fixture()), json(&bake(dir.path(), &[])));
    let (want, got) = (nodes(&input), nodes(&output));
    assert_eq!(want.keys().collect::<Vec<_>>(), got.keys().collect::<Vec<_>>());
    for (name, (parent, t, r, s, extras, mesh)) in &want {
        let g = &got[name];
        assert_eq!(&g.0, parent, "{name}: parent");
        assert!(g.1.abs_diff_eq(*t, 1e-6) && g.3.abs_diff_eq(*s, 1e-6), "{name}: {:?} {:?}", g.1, g.3);
        assert!(g.2.abs_diff_eq(*r, 1e-6), "{name}: rotation {:?}, want {r:?}", g.2);
        assert_eq!(&g.5, mesh, "{name}: mesh");
        if !extras.is_null() {
            assert_eq!(&g.4, extras, "{name}: extras");
        }
    }
    assert_eq!(got["column3"].4["asset_id"], "col-3");
    assert_eq!(got["column0"].0.as_deref(), Some("colonnade"));
    // Every primitive keeps its attributes and gains TEXCOORD_1.
    for m in output["meshes"].as_array().unwrap() {
        for p in m["primitives"].as_array().unwrap() {
            for a in ["POSITION", "NORMAL", "TEXCOORD_0", "TEXCOORD_1"] {
                assert!(p["attributes"][a].is_u64(), "{}: no {a}", m["name"]);
            }
        }
    }
    // The lights are baked, so none is left active; each stays on its node, recorded.
    assert!(output["extensions"]["KHR_lights_punctual"].is_null());
    for lamp in ["Sun", "LampWest", "LampEast"] {
        assert!(got[lamp].4["lumel_baked_light"].is_object(), "{lamp}: {:?}", got[lamp].4);
    }
    let camera = output["nodes"].as_array().unwrap().iter().find(|n| n["name"] == "Camera").unwrap();
    assert!(camera["camera"].is_u64());
}

/// Each column node's primitive (the instances' JSON objects).
fn column_primitives(doc: &Value) -> Vec<(String, Value)> {
    let list = doc["nodes"].as_array().unwrap();
    (0..6)
        .map(|i| {
            let name = format!("column{i}");
            let n = list.iter().find(|n| n["name"] == name.as_str()).unwrap();
            let mesh = &doc["meshes"][n["mesh"].as_u64().unwrap() as usize];
            assert_eq!(mesh["primitives"].as_array().unwrap().len(), 1, "{name}");
            (name, mesh["primitives"][0].clone())
        })
        .collect()
}

#[test]
fn instances_share_their_geometry_and_have_a_lightmap_region_each() {
    let dir = tempfile::tempdir().unwrap();
    let doc = json(&bake(dir.path(), &[]));
    let columns = column_primitives(&doc);
    let first = &columns[0].1;
    let mut uv1 = HashSet::new();
    for (name, p) in &columns {
        for shared in ["POSITION", "NORMAL", "TEXCOORD_0"] {
            assert_eq!(p["attributes"][shared], first["attributes"][shared], "{name}: {shared}");
        }
        assert_eq!(p["indices"], first["indices"], "{name}: indices");
        assert!(uv1.insert(p["attributes"]["TEXCOORD_1"].as_u64().unwrap()), "{name}: TEXCOORD_1 shared");
    }
}

/// Per (page, node/primitive), the texel centres the primitive's TEXCOORD_1 triangles cover,
/// read back through lumel's importer.
fn regions(glb: &Path) -> BTreeMap<(usize, String), Vec<(u32, u32)>> {
    let scene = lumel_io::gltf::import::load(glb).unwrap();
    let mut out = BTreeMap::new();
    for m in &scene.meshes {
        let o = m.origin.unwrap();
        let page_index = scene.materials[m.material].lightmap.unwrap().page;
        let page = &scene.lightmaps[page_index];
        let uv = m.uv1.as_ref().unwrap();
        assert!(uv.iter().all(|p| (0.0..=1.0).contains(&p.x) && (0.0..=1.0).contains(&p.y)));
        let name = scene.nodes[o.node].name.clone().unwrap_or_default();
        out.insert(
            (page_index, format!("{name}/{}", o.primitive)),
            covered(uv, &m.indices, page.width, page.height),
        );
    }
    out
}

/// The texels whose centres lie inside a triangle of `uv` (in page units).
fn covered(uv: &[Vec2], ix: &[u32], w: u32, h: u32) -> Vec<(u32, u32)> {
    let size = Vec2::new(w as f32, h as f32);
    let mut out = Vec::new();
    for t in ix.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|i| uv[t[i] as usize] * size);
        let (lo, hi) = (a.min(b).min(c), a.max(b).max(c));
        for y in lo.y.floor() as u32..(hi.y.ceil() as u32).min(h) {
            for x in lo.x.floor() as u32..(hi.x.ceil() as u32).min(w) {
                let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                let e = |u: Vec2, v: Vec2| (v - u).perp_dot(p - u);
                let (e0, e1, e2) = (e(a, b), e(b, c), e(c, a));
                if (e0 >= 0.0 && e1 >= 0.0 && e2 >= 0.0) || (e0 <= 0.0 && e1 <= 0.0 && e2 <= 0.0) {
                    out.push((x, y));
                }
            }
        }
    }
    out
}

#[test]
fn no_texel_of_a_page_is_in_two_primitives_regions() {
    let dir = tempfile::tempdir().unwrap();
    let glb = bake(dir.path(), &[]);
    let regions = regions(&glb);
    assert_eq!(regions.len(), 9, "{:?}", regions.keys().collect::<Vec<_>>());
    let mut owner: BTreeMap<(usize, (u32, u32)), &str> = BTreeMap::new();
    for ((page, name), texels) in &regions {
        assert!(texels.len() > 20, "{name}: {} texels", texels.len());
        for &t in texels {
            if let Some(other) = owner.insert((*page, t), name).filter(|o| *o != name.as_str()) {
                panic!("texel {t:?} of page {page} is in {name} and in {other}");
            }
        }
    }
}

#[test]
fn an_instance_in_the_walls_shadow_is_baked_darker_than_one_in_the_sun() {
    let dir = tempfile::tempdir().unwrap();
    let scene = lumel_io::gltf::import::load(&bake(dir.path(), &[])).unwrap();
    let sun = scene.lights.iter().find(|l| l.kind == lumel_scene::LightKind::Directional).unwrap();
    // The mean irradiance over the faces the sun shines on.
    let mean = |node: &str| -> f32 {
        let n = scene.nodes.iter().position(|n| n.name.as_deref() == Some(node)).unwrap();
        let m = scene.meshes.iter().find(|m| m.origin.is_some_and(|o| o.node == n)).unwrap();
        let page = &scene.lightmaps[scene.materials[m.material].lightmap.unwrap().page];
        let uv = m.uv1.as_ref().unwrap();
        let lit: Vec<u32> = (m.indices.chunks_exact(3))
            .filter(|t| {
                let [a, b, c] = [0, 1, 2].map(|i| m.positions[t[i] as usize]);
                (b - a).cross(c - a).normalize().dot(-sun.direction) > 0.5
            })
            .flatten()
            .copied()
            .collect();
        assert!(lit.len() >= 3 * 4, "{node}: {} corners face the sun", lit.len());
        let texels = covered(uv, &lit, page.width, page.height);
        let sum: f32 = texels.iter().map(|&(x, y)| lumel_scene::color::luminance(page.get(x, y))).sum();
        sum / texels.len() as f32
    };
    let (shade, sun) = (mean("column0"), mean("column5"));
    assert!(sun > 2.0 * shade, "column5 {sun} lux, column0 {shade} lux");
}

#[test]
fn merge_batches_writes_one_mesh_per_batch_in_world_space() {
    let dir = tempfile::tempdir().unwrap();
    let doc = json(&bake(dir.path(), &["--merge-batches"]));
    let with_mesh: Vec<&Value> =
        doc["nodes"].as_array().unwrap().iter().filter(|n| n["mesh"].is_u64()).collect();
    // Two materials, one page each: two batches.
    assert_eq!(with_mesh.len(), 2);
    for n in with_mesh {
        assert!(n["translation"].is_null() && n["rotation"].is_null() && n["children"].is_null());
        assert!(n["name"].as_str().unwrap().contains('+'), "{n}");
    }
}

#[test]
fn obj_objects_and_groups_come_out_as_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("two.obj");
    let quad = |o: &str, x: f32, base: u32| {
        let v: String = [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)]
            .iter()
            .map(|(a, b)| format!("v {} 0 {}\n", x + a, b))
            .collect();
        format!(
            "{o}\n{v}vn 0 1 0\nf {0}//1 {2}//1 {1}//1\nf {0}//1 {3}//1 {2}//1\n",
            base,
            base + 1,
            base + 2,
            base + 3
        )
    };
    let text = format!("{}{}", quad("o floor_left", 0.0, 1), quad("g floor_right", 2.0, 5));
    std::fs::write(&obj, text).unwrap();
    let out = dir.path().join("two.glb");
    let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .arg("bake")
        .arg(&obj)
        .args(["-o", out.to_str().unwrap(), "--texels-per-metre", "8"])
        .output()
        .unwrap();
    assert!(o.status.success(), "lumel bake: {}", String::from_utf8_lossy(&o.stderr));
    let doc = json(&out);
    let named: Vec<(&str, bool)> = (doc["nodes"].as_array().unwrap().iter())
        .map(|n| (n["name"].as_str().unwrap(), n["mesh"].is_u64()))
        .collect();
    assert_eq!(named, [("floor_left", true), ("floor_right", true)]);
}

/// A mirrored instance: one mesh on two nodes, the second scaled by −1 along x. Each written
/// vertex must carry the lightmap UV its own batch gave that point.
#[test]
fn a_mirrored_instance_keeps_its_own_lightmap_uvs() {
    let dir = tempfile::tempdir().unwrap();
    let gltf = dir.path().join("mirror.gltf");
    // An L of three quads in the xz plane, facing up.
    let p: [[f32; 3]; 8] = [
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [0.0, 0.0, -1.0],
        [1.0, 0.0, -1.0],
        [2.0, 0.0, -1.0],
        [0.0, 0.0, -2.0],
        [1.0, 0.0, -2.0],
    ];
    let ix: [u16; 18] = [0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4, 3, 4, 7, 3, 7, 6];
    let mut bin: Vec<u8> = p.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
    bin.extend([0.0f32, 1.0, 0.0].repeat(8).iter().flat_map(|v| v.to_le_bytes()));
    bin.extend(ix.iter().flat_map(|v| v.to_le_bytes()));
    std::fs::write(dir.path().join("mirror.bin"), &bin).unwrap();
    let doc = serde_json::json!({
        "asset": { "version": "2.0" },
        "buffers": [{ "uri": "mirror.bin", "byteLength": bin.len() }],
        "bufferViews": [
            { "buffer": 0, "byteOffset": 0, "byteLength": 96 },
            { "buffer": 0, "byteOffset": 96, "byteLength": 96 },
            { "buffer": 0, "byteOffset": 192, "byteLength": 36 }
        ],
        "accessors": [
            { "bufferView": 0, "componentType": 5126, "count": 8, "type": "VEC3", "min": [0, 0, -2], "max": [2, 0, 0] },
            { "bufferView": 1, "componentType": 5126, "count": 8, "type": "VEC3" },
            { "bufferView": 2, "componentType": 5123, "count": 18, "type": "SCALAR" }
        ],
        "meshes": [{ "name": "Tile", "primitives": [{ "attributes": { "POSITION": 0, "NORMAL": 1 }, "indices": 2 }] }],
        "nodes": [
            { "name": "left", "mesh": 0, "translation": [-3, 0, 0] },
            { "name": "right", "mesh": 0, "translation": [3, 0, 0], "scale": [-1, 1, 1] }
        ],
        "scenes": [{ "nodes": [0, 1] }]
    });
    std::fs::write(&gltf, doc.to_string()).unwrap();
    let scene = lumel_io::gltf::import::load(&gltf).unwrap();
    let settings = lumel_atlas::AtlasSettings::Charts(lumel_atlas::ChartSettings {
        texel_size: Some(0.1),
        ..Default::default()
    });
    let atlas = lumel_atlas::layout(&scene, &settings).unwrap();
    let pages = atlas.pages.iter().map(|p| lumel_scene::Lightmap::new(p.width, p.height, p.filter)).collect();
    let baked = lumel_bake::baked_scene(&atlas, pages);
    let out = dir.path().join("mirror.glb");
    lumel_io::gltf::export::write_glb(&baked, &out).unwrap();
    let back = lumel_io::gltf::import::load(&out).unwrap();
    assert_eq!(back.meshes.len(), 2);
    for m in &back.meshes {
        let node = back.nodes[m.origin.unwrap().node].name.clone().unwrap();
        let uv1 = m.uv1.as_ref().unwrap();
        for (v, (p, uv)) in m.positions.iter().zip(uv1).enumerate() {
            // The batch vertices at this point (several where charts meet): one has this UV.
            let found = baked.meshes.iter().any(|b| {
                let buv = b.uv1.as_ref().unwrap();
                b.positions.iter().zip(buv).any(|(q, w)| q.distance(*p) < 1e-5 && w.distance(*uv) < 1e-6)
            });
            assert!(found, "{node}: vertex {v} at {p} has UV {uv}, which no batch vertex there has");
        }
    }
}
