//! Tangents: MikkTSpace on known UV layouts, glTF TANGENT read, written and validated.

mod common;

use glam::{Vec2, Vec3, Vec4};
use lumel_io::gltf::export::write_glb;
use lumel_io::gltf::import as gltf_import;
use lumel_scene::*;
use serde_json::json;

/// A unit quad in z = 0 facing +Z, uv0 = `uv(position.xy)`.
fn quad(uv: impl Fn(Vec2) -> Vec2) -> Mesh {
    let p = [Vec3::ZERO, Vec3::X, Vec3::new(1.0, 1.0, 0.0), Vec3::Y];
    Mesh {
        name: "quad".into(),
        positions: p.to_vec(),
        normals: vec![Vec3::Z; 4],
        uv0: p.iter().map(|q| uv(q.truncate())).collect(),
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    }
}

fn tangents_of(mut m: Mesh) -> Vec<Vec4> {
    assert!(tangents::generate(&mut m, 0));
    let t = m.tangents.unwrap();
    assert_eq!(t.len(), m.positions.len());
    t
}

fn assert_all(t: &[Vec4], want: Vec4) {
    for v in t {
        assert!((*v - want).abs().max_element() < 1e-5, "tangent {v}, want {want}");
    }
}

#[test]
fn tangent_follows_u_and_sign_follows_v() {
    // u along +X, v along +Y: bitangent cross(Z, X) = +Y is +v.
    assert_all(&tangents_of(quad(|p| p)), Vec4::new(1.0, 0.0, 0.0, 1.0));
    // u mirrored: tangent −X, bitangent cross(Z, −X) = −Y but +v is +Y: w = −1.
    assert_all(&tangents_of(quad(|p| Vec2::new(1.0 - p.x, p.y))), Vec4::new(-1.0, 0.0, 0.0, -1.0));
    // v mirrored: tangent +X, +v is −Y: w = −1.
    assert_all(&tangents_of(quad(|p| Vec2::new(p.x, 1.0 - p.y))), Vec4::new(1.0, 0.0, 0.0, -1.0));
    // u along +Y (rotated UVs): tangent +Y, +v along −X = cross(Z, Y): w = +1.
    assert_all(&tangents_of(quad(|p| Vec2::new(p.y, 1.0 - p.x))), Vec4::new(0.0, 1.0, 0.0, 1.0));
}

#[test]
fn mirror_seam_splits_shared_vertices() {
    // Two quads sharing the edge x = 1; the right one's u runs back (a mirrored half).
    let mut m = quad(|p| p);
    m.positions.extend([Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 1.0, 0.0)]);
    m.normals.extend([Vec3::Z; 2]);
    m.uv0.extend([Vec2::new(0.0, 0.0), Vec2::new(0.0, 1.0)]);
    m.indices.extend([1, 4, 5, 1, 5, 2]);
    let t = tangents_of(m.clone());
    assert!(tangents::generate(&mut m, 0));
    assert_eq!(m.positions.len(), 8, "the two seam vertices are split");
    assert_eq!(m.uv0.len(), 8);
    for (k, &v) in m.indices.iter().enumerate() {
        let want = if k < 6 { Vec4::new(1.0, 0.0, 0.0, 1.0) } else { Vec4::new(-1.0, 0.0, 0.0, -1.0) };
        assert!((t[v as usize] - want).abs().max_element() < 1e-5, "corner {k}: {}", t[v as usize]);
    }
}

fn normal_mapped_scene(tangents: Option<Vec<Vec4>>) -> Scene {
    Scene {
        meshes: vec![Mesh { tangents, ..quad(|p| p) }],
        materials: vec![Material {
            normal_texture: Some(TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() }),
            ..Default::default()
        }],
        textures: vec![Texture {
            name: "flat".into(),
            width: 1,
            height: 1,
            srgb: false,
            rgba8: vec![128, 128, 255, 255],
        }],
        ..Default::default()
    }
}

#[test]
fn gltf_round_trip_keeps_tangents() {
    let dir = tempfile::tempdir().unwrap();
    // Tangents that MikkTSpace would not make (rotated 30° in the plane, mixed signs).
    let (s, c) = 30f32.to_radians().sin_cos();
    let given = vec![
        Vec4::new(c, s, 0.0, 1.0),
        Vec4::new(c, s, 0.0, -1.0),
        Vec4::new(-s, c, 0.0, 1.0),
        Vec4::new(0.0, 1.0, 0.0, -1.0),
    ];
    let path = dir.path().join("t.glb");
    write_glb(&normal_mapped_scene(Some(given.clone())), &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.meshes[0].tangents.as_ref(), Some(&given));

    // No TANGENT but a normal texture: generated on import.
    write_glb(&normal_mapped_scene(None), &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    assert_all(back.meshes[0].tangents.as_ref().expect("generated"), Vec4::new(1.0, 0.0, 0.0, 1.0));

    // Neither: no tangents.
    let mut plain = normal_mapped_scene(None);
    plain.materials[0].normal_texture = None;
    write_glb(&plain, &path).unwrap();
    assert!(gltf_import::load(&path).unwrap().meshes[0].tangents.is_none());
}

#[test]
fn mirroring_node_flips_the_sign() {
    let dir = tempfile::tempdir().unwrap();
    let mut d = common::Doc::new();
    let quad = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let m = d.mesh("wall", &quad, Some(&[[0.0, 0.0, 1.0]; 4]), &[0, 1, 2, 0, 2, 3]);
    let bytes: Vec<u8> = [[1f32, 0.0, 0.0, 1.0]; 4].iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
    let view = d.view(&bytes);
    d.json["accessors"]
        .as_array_mut()
        .unwrap()
        .push(json!({ "bufferView": view, "componentType": 5126, "count": 4, "type": "VEC4" }));
    d.json["meshes"][m]["primitives"][0]["attributes"]["TANGENT"] = json!(3);
    d.node(json!({ "mesh": m, "scale": [-1.0, 1.0, 1.0] }), true);
    let scene = gltf_import::load(&d.write_glb(dir.path(), "mirror")).unwrap();
    let t = scene.meshes[0].tangents.as_ref().unwrap();
    // x mirrored: the tangent turns to −X, the bitangent (+Y) stays, so w flips.
    assert_all(t, Vec4::new(-1.0, 0.0, 0.0, -1.0));
    let n = scene.meshes[0].normals[0];
    let b = n.cross(t[0].truncate()) * t[0].w;
    assert!((b - Vec3::Y).length() < 1e-5, "bitangent {b}");
}

#[test]
fn bad_tangents_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    for bad in [[0f32, 0.0, 0.0, 1.0], [1.0, 0.0, 0.0, 0.0], [2.0, 0.0, 0.0, 1.0]] {
        let mut d = common::wall();
        let bytes: Vec<u8> = [bad; 4].iter().flatten().flat_map(|f| f.to_le_bytes()).collect();
        let view = d.view(&bytes);
        d.json["accessors"]
            .as_array_mut()
            .unwrap()
            .push(json!({ "bufferView": view, "componentType": 5126, "count": 4, "type": "VEC4" }));
        d.json["meshes"][0]["primitives"][0]["attributes"]["TANGENT"] = json!(3);
        let path = d.write_glb(dir.path(), "badtangent");
        let text = common::err_text(gltf_import::load(&path), "badtangent.glb");
        assert!(text.contains("TANGENT"), "{text}");
    }
}

#[test]
fn directional_irradiance_of_one_light_is_exact() {
    let l = Vec3::new(0.4, 0.0, 1.0).normalize();
    let e_perp = Vec3::new(3.0, 2.0, 1.0);
    let e = e_perp * l.z;
    let dir = l.extend(1.0);
    for n in [Vec3::Z, Vec3::new(0.3, 0.2, 1.0), Vec3::new(-0.5, 0.1, 0.8), Vec3::new(1.0, 0.0, -0.2)] {
        let n = n.normalize();
        let got = directional_irradiance(e, dir, n, Vec3::Z);
        assert!((got - e_perp * n.dot(l).max(0.0)).abs().max_element() < 1e-5, "{n}: {got}");
    }
    // k = 0 ignores the bumped normal.
    let flat = directional_irradiance(e, l.extend(0.0), Vec3::X, Vec3::Z);
    assert_eq!(flat, e);
}
