//! Directional lightmaps against closed forms: one sun (exact), two suns (direction halfway,
//! k = cos θ), a uniform sky (k = 2/3); determinism over thread counts.

use glam::{Vec3, Vec4};
use lumel_atlas::{layout, Atlas, AtlasSettings, ChartSettings};
use lumel_bake::surface::SurfacePoint;
use lumel_bake::{bake, bake_with, BakeSettings, Resources, Samples};
use lumel_scene::{directional_irradiance, Light, LightKind, Lightmap, Material, Scene, Sky};

mod common;
use common::{cuboid, plane};

fn sun(towards: Vec3, lux: f32) -> Light {
    Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        color: Vec3::new(1.0, 0.9, 0.8),
        intensity: lux,
        direction: -towards.normalize(),
        ..Default::default()
    }
}

/// Direction towards the light at `deg` from the normal +Y, in the xy plane.
fn at(deg: f32) -> Vec3 {
    let r = deg.to_radians();
    Vec3::new(r.sin(), r.cos(), 0.0)
}

fn bake_plane(lights: Vec<Light>, sky: Option<Sky>, samples: u32) -> (Atlas, Vec<Lightmap>) {
    let scene = Scene {
        meshes: vec![plane(1.0, 4, 0.0, 0)],
        materials: vec![Material::default()],
        lights,
        sky,
        ..Default::default()
    };
    let atlas =
        layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let settings = BakeSettings {
        direct_samples: Samples { min: samples, max: samples, target: 0.0 },
        bounces: 1,
        directional: true,
        ..Default::default()
    };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    (atlas, pages)
}

/// (irradiance, direction) of every owned texel.
fn texels(atlas: &Atlas, pages: &[Lightmap]) -> Vec<(Vec3, Vec4)> {
    let mut out = Vec::new();
    for (page, lm) in atlas.pages.iter().zip(pages) {
        let dir = lm.direction.as_ref().expect("directional page");
        assert_eq!(dir.len(), lm.texels.len());
        for i in 0..lm.texels.len() as u32 {
            if page.owner(i % page.width, i / page.width).is_some() {
                out.push((Vec3::from(lm.texels[i as usize]), Vec4::from(dir[i as usize])));
            }
        }
    }
    assert!(out.len() > 100, "{} texels", out.len());
    out
}

#[test]
fn one_sun_gives_its_direction_and_exact_bumped_irradiance() {
    let l = at(40.0);
    let light = sun(l, 1000.0);
    let e_perp = light.color * light.intensity;
    let (atlas, pages) = bake_plane(vec![light], None, 4);
    for (e, d) in texels(&atlas, &pages) {
        assert!((d.truncate() - l).length() < 1e-3, "direction {d}");
        assert!(d.w > 0.999, "k {}", d.w);
        for n in [Vec3::Y, at(40.0), at(20.0), at(-30.0), Vec3::new(0.3, 0.9, 0.4), at(70.0)] {
            let n = n.normalize();
            let got = directional_irradiance(e, d, n, Vec3::Y);
            let want = e_perp * n.dot(l).max(0.0);
            assert!((got - want).abs().max_element() <= 0.005 * e_perp.max_element(), "{n}: {got} vs {want}");
        }
    }
}

#[test]
fn two_opposite_suns_balance() {
    // Equal suns at ±θ: the dominant direction is the normal and k = |Σ l| / 2 = cos θ.
    for (deg, k) in [(60.0, 0.5), (88.0, 88f32.to_radians().cos())] {
        let (atlas, pages) = bake_plane(vec![sun(at(deg), 500.0), sun(at(-deg), 500.0)], None, 4);
        for (_, d) in texels(&atlas, &pages) {
            assert!((d.truncate() - Vec3::Y).length() < 1e-3, "{deg}°: direction {d}");
            assert!((d.w - k).abs() < 1e-3, "{deg}°: k {} want {k}", d.w);
        }
    }
    // Grazing from both sides: hardly directional at all.
    let (atlas, pages) = bake_plane(vec![sun(at(88.0), 500.0), sun(at(-88.0), 500.0)], None, 1);
    assert!(texels(&atlas, &pages).iter().all(|(_, d)| d.w < 0.05));
}

#[test]
fn uniform_sky_points_up_with_k_two_thirds() {
    // Cosine-weighted directions over the hemisphere average to (2/3)·n.
    let (atlas, pages) = bake_plane(Vec::new(), Some(Sky::Uniform(Vec3::ONE)), 256);
    let t = texels(&atlas, &pages);
    let mean = t.iter().map(|(_, d)| *d).sum::<Vec4>() / t.len() as f32;
    assert!((mean.truncate().normalize() - Vec3::Y).length() < 0.01, "{mean}");
    assert!((mean.w - 2.0 / 3.0).abs() < 0.02, "k {}", mean.w);
}

#[test]
fn bounce_light_comes_from_the_lit_wall() {
    // A horizontal sun reaches only the wall at x = 1 (facing −X); the floor sees its bounce.
    let mut wall = plane(1.0, 4, 0.0, 0);
    wall.positions.iter_mut().for_each(|p| *p = Vec3::new(1.0 - p.y, 1.0 + p.x, p.z));
    wall.normals.iter_mut().for_each(|n| *n = Vec3::NEG_X);
    let scene = Scene {
        meshes: vec![plane(1.0, 4, 0.0, 0), wall],
        materials: vec![Material::default()],
        lights: vec![sun(Vec3::NEG_X, 1000.0)],
        ..Default::default()
    };
    let atlas =
        layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let settings = BakeSettings { bounces: 1, directional: true, ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    let mut floor = 0;
    for (page, lm) in atlas.pages.iter().zip(&pages) {
        let mesh = &atlas.scene.meshes[page.batch];
        for y in 0..page.height {
            for x in 0..page.width {
                let Some(s) = page.sample(x, y).filter(|s| s.inside) else { continue };
                let p = SurfacePoint::at(mesh, &s).position;
                let d = Vec4::from(lm.direction.as_ref().unwrap()[(y * page.width + x) as usize]);
                if p.y.abs() < 1e-4 && p.x > 0.0 && p.x < 0.9 {
                    floor += 1;
                    assert!(lm.texels[(y * page.width + x) as usize][1] > 0.0);
                    assert!(d.x > 0.3 && d.y > 0.0 && d.w > 0.4, "floor at {p}: {d}");
                } else if p.x > 0.999 {
                    assert!((d.truncate() - Vec3::NEG_X).length() < 1e-3 && d.w > 0.999, "wall at {p}: {d}");
                }
            }
        }
    }
    assert!(floor > 30, "{floor} floor texels");
}

#[test]
fn directional_bakes_are_identical_with_one_and_two_threads() {
    // A box on a floor (texels under it are inside geometry and filled), a sun, a sky, bounces.
    let scene = Scene {
        meshes: vec![plane(2.0, 4, 0.0, 0), cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5), 0)],
        materials: vec![Material { base_color: Vec4::new(0.7, 0.6, 0.5, 1.0), ..Default::default() }],
        lights: vec![sun(Vec3::new(0.3, 1.0, 0.5), 800.0)],
        sky: Some(Sky::Uniform(Vec3::new(0.2, 0.3, 0.5))),
        ..Default::default()
    };
    let atlas =
        layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let run = |threads| {
        let s = BakeSettings { directional: true, ..Default::default() };
        bake_with(&atlas, &s, &Resources { threads: Some(threads), ..Default::default() }, &|_, _| {})
            .unwrap()
            .0
    };
    let (a, b) = (run(1), run(2));
    for (p, q) in a.iter().zip(&b) {
        let bits = |l: &Lightmap| {
            let dir = l.direction.as_ref().unwrap().iter().flatten();
            l.texels.iter().flatten().chain(dir).map(|v| v.to_bits()).collect::<Vec<_>>()
        };
        assert_eq!(bits(p), bits(q));
        for d in p.direction.as_ref().unwrap() {
            let d = Vec4::from(*d);
            assert!((d.truncate().length() - 1.0).abs() < 1e-4 && (0.0..=1.0).contains(&d.w), "{d}");
        }
    }
    // Off by default: no direction pages.
    let plain = bake(&atlas, &BakeSettings::default(), &|_, _| {}).unwrap().0;
    assert!(plain.iter().all(|l| l.direction.is_none()));
}

#[test]
fn a_material_can_ask_for_its_own_directional_page() {
    // Two planes, two materials: only the one whose material asks gets a direction page.
    let mut other = plane(1.0, 2, 0.0, 1);
    other.positions.iter_mut().for_each(|p| p.x += 3.0);
    let scene = Scene {
        meshes: vec![plane(1.0, 2, 0.0, 0), other],
        materials: vec![
            Material { name: "bumpy".into(), directional_lightmap: true, ..Default::default() },
            Material { name: "flat".into(), ..Default::default() },
        ],
        lights: vec![sun(at(40.0), 1000.0)],
        ..Default::default()
    };
    let atlas =
        layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let (pages, _) = bake(&atlas, &BakeSettings { bounces: 0, ..Default::default() }, &|_, _| {}).unwrap();
    let by_material: Vec<(String, bool)> = atlas
        .pages
        .iter()
        .zip(&pages)
        .map(|(p, lm)| {
            let m = &atlas.scene.materials[atlas.scene.meshes[p.batch].material];
            (m.name.clone(), lm.direction.is_some())
        })
        .collect();
    assert!(by_material.iter().all(|(name, has)| *has == (name == "bumpy")), "{by_material:?}");
    assert!(by_material.iter().any(|(_, has)| *has), "{by_material:?}");
}
