//! .gltf files with an external .bin, a data URI and GLB, all with a transformed node tree.

mod common;

use common::Doc;
use glam::{Mat3, Mat4, Quat, Vec3};
use lumel_io::gltf::import as gltf_import;
use lumel_scene::Scene;
use serde_json::json;

/// Slanted triangle in the plane x + y = 1, normal (1, 1, 0)/√2.
const RAMP: [[f32; 3]; 3] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 1.0, 1.0]];

/// parent: T(1,2,3)·S(2,1,1) → child: T(0,0,5)·R_y(90°) → mirror: S(-1,1,1), all holding "ramp".
fn tree() -> (Doc, [Mat4; 3]) {
    let mut d = Doc::new();
    let n = std::f32::consts::FRAC_1_SQRT_2;
    let m = d.mesh("ramp", &RAMP, Some(&[[n, n, 0.0]; 3]), &[0, 1, 2]);
    let rot = Quat::from_rotation_y(std::f32::consts::FRAC_PI_2);
    let mirror = d.node(json!({ "name": "mirror", "mesh": m, "scale": [-1.0, 1.0, 1.0] }), false);
    let child = d.node(
        json!({ "name": "child", "mesh": m, "translation": [0.0, 0.0, 5.0],
                "rotation": rot.to_array(), "children": [mirror] }),
        false,
    );
    d.node(
        json!({ "name": "parent", "mesh": m, "translation": [1.0, 2.0, 3.0], "scale": [2.0, 1.0, 1.0],
                "children": [child] }),
        true,
    );
    let parent = Mat4::from_scale_rotation_translation(
        Vec3::new(2.0, 1.0, 1.0),
        Quat::IDENTITY,
        Vec3::new(1.0, 2.0, 3.0),
    );
    let child = parent * Mat4::from_rotation_translation(rot, Vec3::new(0.0, 0.0, 5.0));
    let mirror = child * Mat4::from_scale(Vec3::new(-1.0, 1.0, 1.0));
    (d, [parent, child, mirror])
}

fn close(a: Vec3, b: Vec3) -> bool {
    (a - b).abs().max_element() < 1e-5
}

fn check_tree(scene: &Scene, worlds: &[Mat4; 3]) {
    assert_eq!(scene.meshes.len(), 3);
    assert_eq!(scene.triangle_count(), 3);
    // Hand-checked parent values: (1,0,0) → (3,2,3); normal (1,1,0) under S(2,1,1) → (1,2,0)/√5.
    assert!(close(scene.meshes[0].positions[0], Vec3::new(3.0, 2.0, 3.0)));
    assert!(close(scene.meshes[0].normals[0], Vec3::new(1.0, 2.0, 0.0) / 5f32.sqrt()));
    for (mesh, world) in scene.meshes.iter().zip(worlds) {
        let nm = Mat3::from_mat4(*world).inverse().transpose();
        let n = (nm * Vec3::new(1.0, 1.0, 0.0)).normalize();
        for (k, p) in RAMP.iter().enumerate() {
            assert!(close(mesh.positions[k], world.transform_point3(Vec3::from(*p))), "{}", mesh.name);
            assert!(close(mesh.normals[k], n), "{}: {} vs {n}", mesh.name, mesh.normals[k]);
            assert!((mesh.normals[k].length() - 1.0).abs() < 1e-6);
        }
        // Winding must still agree with the shading normal, also under the mirror.
        let i = &mesh.indices;
        let p = |j: usize| mesh.positions[i[j] as usize];
        let face = (p(1) - p(0)).cross(p(2) - p(0));
        assert!(face.dot(n) > 0.0, "{} is inside out", mesh.name);
    }
    assert_eq!(scene.meshes[2].indices, vec![0, 2, 1], "mirror flips the winding");
}

#[test]
fn external_bin_applies_node_transforms() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, worlds) = tree();
    let path = doc.write_external(dir.path(), "scene");
    let scene = gltf_import::load(&path).unwrap();
    assert_eq!(scene.name, "scene");
    assert_eq!(scene.source.as_deref(), Some(path.as_path()));
    check_tree(&scene, &worlds);
    // One material-less primitive gets the appended default material.
    assert_eq!(scene.materials.len(), 1);
    assert!(scene.meshes.iter().all(|m| m.material == 0));
    assert!(scene.meshes.iter().all(|m| m.uv1.is_none() && m.uv0.len() == 3));
}

#[test]
fn data_uri_and_glb_load_the_same_tree() {
    let dir = tempfile::tempdir().unwrap();
    let (doc, worlds) = tree();
    check_tree(&gltf_import::load(&doc.write_data_uri(dir.path(), "inline")).unwrap(), &worlds);
    check_tree(&gltf_import::load(&doc.write_glb(dir.path(), "packed")).unwrap(), &worlds);
}

#[test]
fn missing_normals_are_area_weighted() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Doc::new();
    // Two triangles sharing vertex 0: a large one facing +Z and a small one facing +X.
    let p = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]];
    let m = d.mesh("fold", &p, None, &[0, 1, 2, 0, 3, 4]);
    d.node(json!({ "mesh": m }), true);
    let scene = gltf_import::load(&d.write_external(dir.path(), "fold")).unwrap();
    let n = scene.meshes[0].normals[0];
    // Weights are twice the areas: 16 for +Z, 1 for +X.
    assert!(close(n, Vec3::new(1.0, 0.0, 16.0).normalize()), "{n}");
    assert!(close(scene.meshes[0].normals[1], Vec3::Z));
}

#[test]
fn non_indexed_and_line_primitives() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Doc::new();
    let p = d.positions(&RAMP);
    d.json["meshes"] = json!([{ "name": "mix", "primitives": [
        { "attributes": { "POSITION": p } },
        { "attributes": { "POSITION": p }, "mode": 1 },
    ]}]);
    d.node(json!({ "mesh": 0 }), true);
    let scene = gltf_import::load(&d.write_glb(dir.path(), "mix")).unwrap();
    assert_eq!(scene.meshes.len(), 1);
    assert_eq!(scene.meshes[0].indices, vec![0, 1, 2]);
    assert_eq!(scene.meshes[0].name, "mix.0");
    assert_eq!(scene.skipped_primitives, 1);
}

#[test]
fn zero_area_triangles_are_dropped_and_counted() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Doc::new();
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [2.0, 0.0, 0.0]];
    // Triangle 2 repeats a corner, triangle 3 is collinear: both have zero area.
    let m = d.mesh("sliver", &p, None, &[0, 1, 2, 0, 0, 2, 0, 1, 3]);
    d.node(json!({ "mesh": m }), true);
    let scene = gltf_import::load(&d.write_external(dir.path(), "sliver")).unwrap();
    assert_eq!(scene.triangle_count(), 1);
    assert_eq!(scene.degenerate_triangles, 2);
    assert_eq!(scene.meshes[0].indices, vec![0, 1, 2]);
}

#[test]
fn sparse_positions_and_strided_normalised_uvs() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Doc::new();
    // POSITION: no buffer view (zeros), all three vertices given sparsely, indices as u8.
    let iv = d.view(&[2, 0, 1]);
    let values: Vec<u8> =
        [RAMP[2], RAMP[0], RAMP[1]].iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    let vv = d.view(&values);
    // TEXCOORD_0: normalised u16 pairs, 8 bytes apart (4 bytes of padding each).
    let uv: Vec<u8> = [[0u16, 65535], [65535, 0], [32768, 16384]]
        .iter()
        .flat_map(|[u, v]| [u.to_le_bytes(), v.to_le_bytes(), [0xAA; 2], [0xBB; 2]].concat())
        .collect();
    let tv = d.view(&uv);
    d.json["bufferViews"][tv]["byteStride"] = json!(8);
    d.json["accessors"] = json!([
        { "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 1],
          "sparse": { "count": 3, "indices": { "bufferView": iv, "componentType": 5121 },
                      "values": { "bufferView": vv } } },
        { "bufferView": tv, "componentType": 5123, "normalized": true, "count": 3, "type": "VEC2" },
    ]);
    d.json["meshes"] = json!([{ "primitives": [{ "attributes": { "POSITION": 0, "TEXCOORD_0": 1 } }] }]);
    d.node(json!({ "mesh": 0 }), true);
    let scene = gltf_import::load(&d.write_glb(dir.path(), "sparse")).unwrap();
    let m = &scene.meshes[0];
    for (p, q) in m.positions.iter().zip(RAMP) {
        assert_eq!(*p, Vec3::from(q));
    }
    assert_eq!(m.uv0[0], glam::Vec2::new(0.0, 1.0));
    assert_eq!(m.uv0[1], glam::Vec2::new(1.0, 0.0));
    assert!((m.uv0[2] - glam::Vec2::new(0.5, 0.25)).abs().max_element() < 1e-4);
}

#[test]
fn position_bounds_are_optional() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = common::wall();
    let acc = d.json["accessors"][0].as_object_mut().unwrap();
    acc.remove("min");
    acc.remove("max");
    let scene = gltf_import::load(&d.write_glb(dir.path(), "nobounds")).unwrap();
    assert_eq!(scene.triangle_count(), 2);
    assert_eq!(scene.bounds(), Some((Vec3::ZERO, Vec3::new(1.0, 1.0, 0.0))));
}

#[test]
fn texel_size_extras_of_node_mesh_and_material_in_that_order() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = Doc::new();
    let m = d.mesh("ramp", &RAMP, None, &[0, 1, 2]);
    d.json["meshes"][m]["primitives"][0]["material"] = json!(0);
    d.json["materials"] = json!([{ "name": "stone", "extras": { "lumel_texel_size": 0.2 } }]);
    d.node(json!({ "name": "plain", "mesh": m }), true);
    d.node(json!({ "name": "own", "mesh": m, "extras": { "lumel_texel_size": 0.05 } }), true);
    let path = d.write_glb(dir.path(), "extras");
    let sizes: Vec<_> = gltf_import::load(&path).unwrap().meshes.iter().map(|m| m.texel_size).collect();
    assert_eq!(sizes, [Some(0.2), Some(0.05)]);

    d.json["meshes"][m]["extras"] = json!({ "lumel_texel_size": 0.1 });
    let path = d.write_glb(dir.path(), "extras");
    let sizes: Vec<_> = gltf_import::load(&path).unwrap().meshes.iter().map(|m| m.texel_size).collect();
    assert_eq!(sizes, [Some(0.1), Some(0.05)]);

    // Not a number, or a size no lightmap can have (1 nm): the file, the place and the range.
    for bad in [json!("fine"), json!(1e-9), json!(-0.1)] {
        d.json["nodes"][1]["extras"] = json!({ "lumel_texel_size": bad });
        let path = d.write_glb(dir.path(), "extras");
        let e = gltf_import::load(&path).unwrap_err().to_string();
        let want =
            format!("/nodes/1/extras/lumel_texel_size: {bad} is not a texel size in [0.00001, 1000] metres");
        assert!(e.contains("extras.glb") && e.contains(&want), "{e}");
    }
}
