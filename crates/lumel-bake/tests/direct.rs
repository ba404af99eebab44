//! Direct light against analytic irradiance: Lambert, inverse square, hard shadows.

use glam::Vec3;
use lumel_atlas::{grid, Atlas, GridSettings};
use lumel_bake::{bake_with, BakeSettings, Resources};
use lumel_scene::{Light, LightKind, Lightmap, Material, Mesh, Scene};

mod common;
use common::{cuboid, plane};

fn point_light(position: Vec3, intensity: f32) -> Light {
    Light {
        name: "lamp".into(),
        kind: LightKind::Point,
        color: Vec3::ONE,
        intensity,
        range: None,
        position,
        direction: Vec3::NEG_Y,
        radius: 0.0,
        ..Default::default()
    }
}

fn scene(meshes: Vec<Mesh>, lights: Vec<Light>) -> Scene {
    let materials = vec![Material::default(); 2];
    Scene { meshes, materials, lights, ..Default::default() }
}

/// World point, texel value and inside-footprint flag of one baked texel.
type Texel = (Vec3, [f32; 3], bool);

/// Bakes and yields every owned texel of page 0, and the pages.
fn baked_texels(atlas: &Atlas, threads: usize) -> (Vec<Texel>, Vec<Lightmap>) {
    let resources = Resources { threads: Some(threads), ..Default::default() };
    let (pages, report) = bake_with(atlas, &BakeSettings::direct_only(), &resources, &|_, _| {}).unwrap();
    assert_eq!(report.pages, atlas.pages.len());
    let page = &atlas.pages[0];
    let mesh = &atlas.scene.meshes[page.batch];
    let mut out = Vec::new();
    for y in 0..page.height {
        for x in 0..page.width {
            let Some(s) = page.sample(x, y) else { continue };
            let i = s.triangle as usize * 3;
            let p = (0..3).map(|c| mesh.positions[mesh.indices[i + c] as usize] * s.bary[c]).sum();
            out.push((p, pages[0].get(x, y), s.inside));
        }
    }
    (out, pages)
}

#[test]
fn quad_under_a_point_light_matches_inverse_square_cosine() {
    let light = Vec3::new(0.3, 1.5, -0.2);
    let intensity = 120.0;
    let s = scene(vec![plane(1.0, 4, 0.0, 0)], vec![point_light(light, intensity)]);
    let atlas = grid::layout(&s, &GridSettings::default()).unwrap();
    let (texels, _) = baked_texels(&atlas, 2);
    assert!(texels.len() > 1000);
    for (p, e, _) in texels {
        let to = light - p;
        let expected = intensity * to.normalize().dot(Vec3::Y) / to.length_squared();
        for c in e {
            assert!((c - expected).abs() <= 0.005 * expected, "at {p}: {c} vs {expected}");
        }
    }
}

#[test]
fn a_box_casts_an_exact_umbra_and_lit_texels_stay_analytic() {
    let light = Vec3::new(0.0, 4.0, 0.0);
    let floor = plane(3.0, 6, 0.0, 0);
    let blocker = cuboid(Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 2.0, 0.5), 1);
    let s = scene(vec![floor, blocker], vec![point_light(light, 500.0)]);
    let atlas = grid::layout(&s, &GridSettings::default()).unwrap();
    let (texels, _) = baked_texels(&atlas, 2);
    // The box's top face at y = 2 projects from the light to |x|, |z| ≤ 1 on the floor.
    let (mut umbra, mut lit) = (0, 0);
    for (p, e, _) in texels {
        if p.x.abs() < 0.95 && p.z.abs() < 0.95 {
            assert_eq!(e, [0.0; 3], "umbra texel at {p}");
            umbra += 1;
        } else if p.x.abs() > 1.05 || p.z.abs() > 1.05 {
            let to = light - p;
            let expected = 500.0 * to.normalize().dot(Vec3::Y) / to.length_squared();
            assert!((e[0] - expected).abs() <= 0.005 * expected, "lit texel at {p}");
            lit += 1;
        }
    }
    assert!(umbra > 500 && lit > 2000, "umbra {umbra}, lit {lit}");
}

#[test]
fn spot_and_directional_lights_follow_gltf() {
    let spot = Light {
        kind: LightKind::Spot { inner_cone: 0.3, outer_cone: 0.6 },
        direction: Vec3::NEG_Y,
        ..point_light(Vec3::new(0.0, 2.0, 0.0), 50.0)
    };
    let sun = Light {
        kind: LightKind::Directional,
        direction: Vec3::new(1.0, -2.0, 0.0).normalize(),
        ..point_light(Vec3::ZERO, 10.0)
    };
    let s = scene(vec![plane(2.0, 4, 0.0, 0)], vec![spot, sun]);
    let atlas = grid::layout(&s, &GridSettings::default()).unwrap();
    let (texels, _) = baked_texels(&atlas, 1);
    let sun_e = 10.0 * 2.0 / 5f32.sqrt();
    for (p, e, _) in texels {
        let to = Vec3::new(0.0, 2.0, 0.0) - p;
        let angle = (-to.normalize()).angle_between(Vec3::NEG_Y);
        let t = ((angle.cos() - 0.6f32.cos()) / (0.3f32.cos() - 0.6f32.cos())).clamp(0.0, 1.0);
        let expected = sun_e + 50.0 * t * t * to.normalize().y / to.length_squared();
        assert!((e[1] - expected).abs() <= 0.005 * expected, "at {p}: {} vs {expected}", e[1]);
    }
}

#[test]
fn output_is_identical_with_one_and_two_threads() {
    let floor = plane(3.0, 6, 0.0, 0);
    let blocker = cuboid(Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 2.0, 0.5), 1);
    let s = scene(vec![floor, blocker], vec![point_light(Vec3::new(0.4, 4.0, 0.1), 500.0)]);
    let atlas = grid::layout(&s, &GridSettings::default()).unwrap();
    let (_, one) = baked_texels(&atlas, 1);
    let (_, two) = baked_texels(&atlas, 2);
    assert_eq!(one.len(), two.len());
    for (a, b) in one.iter().zip(&two) {
        let bits = |l: &Lightmap| l.texels.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(a), bits(b));
    }
}
