//! Environment-map sky light against the map's own integral, on an open plane.

use glam::{Vec3, Vec4};
use lumel_atlas::{layout, Atlas, AtlasSettings, ChartSettings};
use lumel_bake::surface::SurfacePoint;
use lumel_bake::{bake, BakeSettings, Samples};
use lumel_scene::{EnvironmentMap, Lightmap, Material, Scene, Sky};
use std::f32::consts::PI;

mod common;
use common::plane;

const W: u32 = 64;
const H: u32 = 32;

/// A dim sky (0.5 cd/m²) with a 2×2-texel sun of 2000 cd/m² about 40° from the zenith.
fn sun_sky() -> EnvironmentMap {
    let texels = (0..W * H)
        .map(|i| {
            let (x, y) = (i % W, i / W);
            let sun = (40..42).contains(&x) && (6..8).contains(&y);
            if sun {
                [2000.0, 1900.0, 1700.0]
            } else {
                [0.5, 0.6, 0.8]
            }
        })
        .collect();
    EnvironmentMap { width: W, height: H, texels, intensity: 1.0 }
}

/// Irradiance on an open surface facing +Y: Σ over the upper rows of L · Δφ · ½(sin²θ₁ − sin²θ₀).
fn upward_irradiance(map: &EnvironmentMap) -> Vec3 {
    let mut e = Vec3::ZERO;
    for y in 0..map.height / 2 {
        let (t0, t1) = (PI * y as f32 / map.height as f32, PI * (y + 1) as f32 / map.height as f32);
        let band = 0.5 * (t1.sin().powi(2) - t0.sin().powi(2)) * 2.0 * PI / map.width as f32;
        for x in 0..map.width {
            e += Vec3::from(map.texels[(y * map.width + x) as usize]) * band;
        }
    }
    e * map.intensity
}

fn scene_with(sky: Sky, occluder: bool) -> Scene {
    let mut meshes = vec![plane(1.0, 8, 0.0, 0)];
    if occluder {
        // A 0.5 m square 1 m up, on the line from the origin to the sun.
        let d = EnvironmentMap::direction(41.0 / W as f32, 7.0 / H as f32);
        let c = d / d.y;
        let mut m = plane(0.25, 1, 1.0, 0);
        m.positions.iter_mut().for_each(|p| *p += Vec3::new(c.x, 0.0, c.z));
        m.normals.iter_mut().for_each(|n| *n = -*n);
        m.indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
        meshes.push(m);
    }
    Scene {
        meshes,
        materials: vec![Material { base_color: Vec4::new(0.5, 0.5, 0.5, 1.0), ..Default::default() }],
        sky: Some(sky),
        ..Default::default()
    }
}

fn bake_direct(scene: &Scene, samples: u32) -> (Atlas, Vec<Lightmap>) {
    let atlas =
        layout(scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let settings = BakeSettings {
        direct_samples: Samples { min: samples, max: samples, target: 0.0 },
        bounces: 0,
        denoise: None,
        seam_sweeps: 0,
        leak_probes: 0,
        ..Default::default()
    };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    (atlas, pages)
}

/// (world point, irradiance) of every texel of the ground plane (batch 0) whose centre is inside.
fn ground(atlas: &Atlas, pages: &[Lightmap]) -> Vec<(Vec3, Vec3)> {
    let mut out = Vec::new();
    for (page, lm) in atlas.pages.iter().zip(pages) {
        let mesh = &atlas.scene.meshes[page.batch];
        for y in 0..page.height {
            for x in 0..page.width {
                let Some(s) = page.sample(x, y).filter(|s| s.inside) else { continue };
                let p = SurfacePoint::at(mesh, &s).position;
                if p.y.abs() < 1e-4 {
                    out.push((p, Vec3::from(lm.texels[(y * page.width + x) as usize])));
                }
            }
        }
    }
    out
}

#[test]
fn hdr_sun_sky_matches_the_maps_integral_per_texel() {
    // 95 % of this irradiance comes from 4 of 2048 texels: cosine rays alone would find them
    // about once in 170 rays (per-texel errors near 100 % at 16 samples); plain luminance
    // sampling combined by the balance heuristic left errors of ±13 %.
    let map = sun_sky();
    let expected = upward_irradiance(&map);
    let (atlas, pages) = bake_direct(&scene_with(Sky::Map(map), false), 16);
    let texels = ground(&atlas, &pages);
    assert!(texels.len() > 300, "{} texels", texels.len());
    let mut mean = Vec3::ZERO;
    for (p, e) in &texels {
        let err = (*e - expected).abs() / expected;
        assert!(err.max_element() < 0.015, "texel at {p}: {e} vs {expected}");
        mean += *e;
    }
    mean /= texels.len() as f32;
    let err = ((mean - expected).abs() / expected).max_element();
    assert!(err < 0.003, "mean {mean} vs {expected}");
}

#[test]
fn a_constant_map_gives_the_constant_skys_irradiance_without_noise() {
    // MIS compensation leaves a constant map to the cosine ray alone: exact on open ground.
    let l = [1.0, 2.0, 3.0];
    let map = EnvironmentMap { width: 16, height: 8, texels: vec![l; 128], intensity: 0.5 };
    let expected = PI * 0.5 * Vec3::from(l);
    let (atlas, pages) = bake_direct(&scene_with(Sky::Map(map), false), 4);
    for (p, e) in ground(&atlas, &pages) {
        let err = ((e - expected).abs() / expected).max_element();
        assert!(err < 1e-5, "texel at {p}: {e} vs {expected}");
    }
}

#[test]
fn the_sun_of_the_map_casts_a_shadow() {
    let map = sun_sky();
    let open = upward_irradiance(&map);
    let (atlas, pages) = bake_direct(&scene_with(Sky::Map(map), true), 16);
    let texels = ground(&atlas, &pages);
    let (p, e) = texels.iter().min_by(|a, b| a.0.length().total_cmp(&b.0.length())).unwrap();
    // In the umbra only the sky around the occluder remains: under 10 % of the open value.
    assert!(e.max_element() < 0.1 * open.max_element(), "texel at {p}: {e} vs open {open}");
    // A texel 0.9 m away on the sun's side of the origin is unshadowed.
    let far = texels.iter().find(|(q, _)| q.z < -0.8 && q.x.abs() < 0.15);
    let (q, f) = far.expect("a texel near (0, 0, -0.9)");
    assert!(((*f - open).abs() / open).max_element() < 0.05, "texel at {q}: {f} vs {open}");
}

#[test]
fn a_moving_occluder_casts_no_baked_shadow_and_gets_no_page() {
    let map = sun_sky();
    let open = upward_irradiance(&map);
    let mut scene = scene_with(Sky::Map(map), true);
    scene.meshes[1].name = "mover".into();
    scene.motions.push(lumel_scene::Motion {
        mesh: "mover".into(),
        pivot: Vec3::ZERO,
        axis: Vec3::Y,
        period: 10.0,
    });
    let (atlas, pages) = bake_direct(&scene, 16);
    assert_eq!(atlas.moving.len(), 1);
    assert!(atlas.scene.meshes.iter().all(|m| m.name != "mover"), "the mover was laid out");
    let texels = ground(&atlas, &pages);
    let (p, e) = texels.iter().min_by(|a, b| a.0.length().total_cmp(&b.0.length())).unwrap();
    // Where the still occluder's umbra was (the test above), open ground.
    assert!(((*e - open).abs() / open).max_element() < 0.015, "texel at {p}: {e} vs open {open}");
    let baked = lumel_bake::baked_scene(&atlas, pages);
    let mover = baked.meshes.iter().find(|m| m.name == "mover").expect("put back after the bake");
    assert!(mover.uv1.is_none());
}

#[test]
fn adaptive_sampling_does_not_stop_on_a_run_of_blocked_sky_rays() {
    // A street between two 4 m walls 4 m apart, under a uniform sky: the floor sees 40–50 % of
    // it. Four cosine rays all blocked (9 % of texels) once read as converged at 0 and left black
    // texels; a texel whose samples are all zero now samples on to the maximum.
    let walls = [
        common::cuboid(Vec3::new(-3.0, 0.0, -4.0), Vec3::new(-2.0, 4.0, 4.0), 0),
        common::cuboid(Vec3::new(2.0, 0.0, -4.0), Vec3::new(3.0, 4.0, 4.0), 0),
    ];
    let mut scene = scene_with(Sky::Uniform(Vec3::ONE), false);
    scene.meshes[0] = plane(4.0, 8, 0.0, 0);
    scene.meshes.extend(walls);
    let atlas =
        layout(&scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.1), ..Default::default() }))
            .unwrap();
    let settings = BakeSettings { bounces: 0, denoise: None, seam_sweeps: 0, ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    let street: Vec<f32> = ground(&atlas, &pages)
        .into_iter()
        .filter(|(p, _)| p.x.abs() < 1.5 && p.z.abs() < 2.0)
        .map(|(_, e)| e.x / PI)
        .collect();
    assert!(street.len() > 1000, "{} texels", street.len());
    let black = street.iter().filter(|&&f| f == 0.0).count();
    let dark = street.iter().filter(|&&f| f < 0.2).count();
    let mean = street.iter().sum::<f32>() / street.len() as f32;
    // The view factor of the sky: ½(sin φ₁ + sin φ₂), φ the angles to the wall tops; 0.39 at
    // the street's sides, 0.45 in its middle (infinite walls; the open ends add a little).
    assert!((0.39..0.52).contains(&mean), "mean sky fraction {mean}");
    assert_eq!(black, 0, "{black} black texels of {}", street.len());
    assert!(dark * 100 <= street.len(), "{dark} texels below 0.2 of {}", street.len());
}
