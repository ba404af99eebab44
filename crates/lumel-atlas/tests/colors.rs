//! Vertex colours (glTF COLOR_0, read by vertex-colour layer masks) survive every layout.

use glam::{Vec2, Vec3, Vec4};
use lumel_atlas::{layout, AtlasSettings, ChartSettings, FromFileSettings, GridSettings};
use lumel_scene::{Material, Mesh, Scene};

/// A coloured quad (colour = its corner's position) and a plain one, same material.
fn scene() -> Scene {
    let quad = |x0: f32, colors: bool| {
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
            colors: colors.then(|| p.iter().map(|q| (*q / 4.0).extend(0.5)).collect()),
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

#[test]
fn colours_follow_their_vertices() {
    let s = scene();
    let settings = [
        AtlasSettings::Grid(GridSettings::default()),
        AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }),
        AtlasSettings::FromFile(FromFileSettings { texel_size: Some(0.1), ..Default::default() }),
    ];
    for settings in settings {
        let atlas = layout(&s, &settings).unwrap();
        for m in &atlas.scene.meshes {
            let colors = m.colors.as_ref().expect("batch keeps the colours");
            assert_eq!(colors.len(), m.positions.len());
            for (p, c) in m.positions.iter().zip(colors) {
                let want = if p.x <= 1.0 { (*p / 4.0).extend(0.5) } else { Vec4::ONE };
                assert_eq!(*c, want, "{settings:?} at {p}");
            }
        }
    }
    // Without colours anywhere, batches have none.
    let mut plain = scene();
    plain.meshes[0].colors = None;
    let atlas = layout(&plain, &AtlasSettings::Grid(GridSettings::default())).unwrap();
    assert!(atlas.scene.meshes.iter().all(|m| m.colors.is_none()));
}
