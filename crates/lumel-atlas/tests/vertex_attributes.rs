//! Vertex colours (glTF COLOR_0, read by vertex-colour layer masks) and tangents (glTF
//! TANGENT, for normal mapping) survive every layout.

use glam::{Vec2, Vec3, Vec4};
use lumel_atlas::{layout, AtlasSettings, ChartSettings, FromFileSettings, GridSettings};
use lumel_scene::{Material, Mesh, Scene};

fn color_at(p: Vec3) -> Vec4 {
    (p / 4.0).extend(0.5)
}

/// A function of the vertex position, w alternating.
fn tangent_at(p: Vec3) -> Vec4 {
    let t = Vec3::new(1.0, 0.0, p.x + p.z).normalize();
    t.extend(if p.x > 0.5 { -1.0 } else { 1.0 })
}

/// A quad with colours and tangents and a plain one, same material.
fn scene() -> Scene {
    let quad = |x0: f32, attributes: bool| {
        let p = [
            Vec3::new(x0, 0.0, 0.0),
            Vec3::new(x0 + 1.0, 0.0, 0.0),
            Vec3::new(x0 + 1.0, 0.0, 1.0),
            Vec3::new(x0, 0.0, 1.0),
        ];
        let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y]
            .map(|u| u * 0.4 + Vec2::splat(if x0 > 0.0 { 0.55 } else { 0.05 }));
        Mesh {
            name: format!("quad{x0}"),
            positions: p.to_vec(),
            normals: vec![Vec3::Y; 4],
            uv0: vec![Vec2::ZERO; 4],
            uv1: Some(uv.to_vec()),
            colors: attributes.then(|| p.iter().map(|q| color_at(*q)).collect()),
            tangents: attributes.then(|| p.iter().map(|q| tangent_at(*q)).collect()),
            indices: vec![0, 2, 1, 0, 3, 2],
            ..Default::default()
        }
    };
    Scene {
        meshes: vec![quad(0.0, true), quad(2.0, false)],
        materials: vec![Material::default()],
        ..Default::default()
    }
}

fn layouts() -> [AtlasSettings; 3] {
    [
        AtlasSettings::Grid(GridSettings::default()),
        AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }),
        AtlasSettings::FromFile(FromFileSettings { texel_size: Some(0.1), ..Default::default() }),
    ]
}

#[test]
fn colours_and_tangents_follow_their_vertices() {
    let s = scene();
    for settings in layouts() {
        let atlas = layout(&s, &settings).unwrap();
        for m in &atlas.scene.meshes {
            let colors = m.colors.as_ref().expect("batch keeps the colours");
            let tangents = m.tangents.as_ref().expect("batch keeps the tangents");
            assert_eq!((colors.len(), tangents.len()), (m.positions.len(), m.positions.len()));
            for ((p, c), t) in m.positions.iter().zip(colors).zip(tangents) {
                // The plain quad's vertices get the defaults: white, +X with w = 1.
                let first = p.x <= 1.0;
                assert_eq!(*c, if first { color_at(*p) } else { Vec4::ONE }, "{settings:?} at {p}");
                let want = if first { tangent_at(*p) } else { Vec4::new(1.0, 0.0, 0.0, 1.0) };
                assert_eq!(*t, want, "{settings:?} at {p}");
            }
        }
    }
}

#[test]
fn without_them_anywhere_batches_have_none() {
    let mut plain = scene();
    plain.meshes[0].colors = None;
    plain.meshes[0].tangents = None;
    for settings in layouts() {
        let atlas = layout(&plain, &settings).unwrap();
        assert!(atlas.scene.meshes.iter().all(|m| m.colors.is_none() && m.tangents.is_none()));
    }
}
