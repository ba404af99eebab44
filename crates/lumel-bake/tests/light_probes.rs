//! Irradiance probes against analytic light and against the pages round them: a furnace, a
//! point light's SH projection, a probe beside a lightmapped wall, a probe walled off from the
//! light, and a sphere rolling from sun into shade.

use glam::{Vec3, Vec4};
use lumel_atlas::{AtlasSettings, ChartSettings};
use lumel_bake::probes::bake_probes;
use lumel_bake::{BakeSettings, Baker, ProbeSettings};
use lumel_scene::light_probes::{sh_basis, SH_COSINE};
use lumel_scene::*;
use std::f32::consts::PI;

mod common;
use common::{cuboid, plane, room};

fn point(position: Vec3) -> ProbePoint {
    ProbePoint { name: "probe".into(), position }
}

/// Unit directions: the 6 axes, the 8 cube corners and 12 edge middles.
fn directions() -> Vec<Vec3> {
    let mut d = Vec::new();
    for x in -1..=1 {
        for y in -1..=1 {
            for z in -1..=1 {
                if (x, y, z) != (0, 0, 0) {
                    d.push(Vec3::new(x as f32, y as f32, z as f32).normalize());
                }
            }
        }
    }
    d
}

fn grey(albedo: f32) -> Material {
    Material { base_color: Vec4::new(albedo, albedo, albedo, 1.0), ..Default::default() }
}

#[test]
fn an_open_furnace_gives_pi_l_in_every_direction() {
    let l = Vec3::new(0.7, 0.5, 0.3);
    let scene =
        Scene { sky: Some(Sky::Uniform(l)), probe_points: vec![point(Vec3::ZERO)], ..Default::default() };
    let (probes, report) = bake_probes(&scene, 0, &ProbeSettings::default(), 1e-4, true);
    assert_eq!((report.probes, report.invalid), (1, 0));
    for n in directions() {
        let e = probes.irradiance(0, n);
        let rel = ((e - PI * l) / (PI * l)).abs().max_element();
        assert!(rel < 0.005, "E({n}) = {e}, πL = {}: {rel}", PI * l);
    }
}

#[test]
fn a_point_light_projects_onto_the_analytic_sh_of_its_cosine_lobe() {
    let light = Light {
        kind: LightKind::Point,
        position: Vec3::new(1.0, 2.0, -0.5),
        intensity: 100.0,
        ..Default::default()
    };
    let p = Vec3::new(0.2, 0.1, 0.3);
    let scene = Scene { lights: vec![light.clone()], probe_points: vec![point(p)], ..Default::default() };
    let (probes, _) = bake_probes(&scene, 0, &ProbeSettings::default(), 1e-4, true);
    let to = light.position - p;
    let e_normal = light.intensity / to.length_squared();
    let y = sh_basis(to.normalize());
    let scale = e_normal * SH_COSINE[0] * y[0];
    for k in 0..9 {
        let want = e_normal * SH_COSINE[k] * y[k];
        let got = probes.probes[0].sh[k];
        assert!((got - Vec3::splat(want)).abs().max_element() <= 0.01 * scale, "c{k}: {got} against {want}");
    }
}

/// A 4 × 2 × 4 m box open to a uniform sky at the top (floor and four walls of albedo 0.6).
fn open_box() -> Scene {
    let mut walls = room(Vec3::new(-2.0, 0.0, -2.0), Vec3::new(2.0, 2.0, 2.0), 0);
    // Face 2 of `cuboid` is +Y: the ceiling (6 indices per face, in face order).
    walls.indices.drain(12..18);
    Scene {
        meshes: vec![walls],
        materials: vec![grey(0.6)],
        sky: Some(Sky::Uniform(Vec3::splat(1.0))),
        ..Default::default()
    }
}

fn charts(texel: f32) -> AtlasSettings {
    AtlasSettings::Charts(ChartSettings { texel_size: Some(texel), ..Default::default() })
}

#[test]
fn a_probe_beside_a_lightmapped_wall_reads_the_walls_irradiance() {
    let mut scene = open_box();
    // 5 cm off the middle of the wall at x = 2, and off the floor's middle.
    scene.probe_points = vec![point(Vec3::new(1.95, 1.0, 0.0)), point(Vec3::new(0.0, 0.05, 0.0))];
    let baked = Baker::new(BakeSettings::default()).with_atlas(charts(0.1)).bake(&scene).unwrap();
    let probes = baked.scene.light_probes.as_ref().unwrap();
    let wall = wall_irradiance(&baked.scene, Vec3::new(2.0, 1.0, 0.0), Vec3::NEG_X);
    let floor = wall_irradiance(&baked.scene, Vec3::ZERO, Vec3::Y);
    for (i, n, want) in [(0, Vec3::NEG_X, wall), (1, Vec3::Y, floor)] {
        let got = probes.irradiance(i, n);
        let rel = ((got - want) / want).abs().max_element();
        assert!(rel < 0.03, "probe {i}: {got} against the page's {want} ({rel})");
    }
}

/// The baked irradiance of the scene's surface at `p` (facing `n`), read by a short ray.
fn wall_irradiance(scene: &Scene, p: Vec3, n: Vec3) -> Vec3 {
    let probe = Scene { probe_points: vec![], ..scene.clone() };
    // One probe exactly on the surface would read it half; read the page directly instead.
    lumel_bake::probes::page_irradiance(&probe, p + n * 0.01, -n).expect("a page under the point")
}

/// A closed 4 × 2 × 2 m room cut in two at x = 0 by a 2 cm wall touching the floor, the
/// ceiling and both side walls; a point light on the +x side.
fn split_room() -> Scene {
    let lo = Vec3::new(-2.0, 0.0, -1.0);
    let hi = Vec3::new(2.0, 2.0, 1.0);
    Scene {
        meshes: vec![room(lo, hi, 0), cuboid(Vec3::new(-0.01, 0.0, -1.0), Vec3::new(0.01, 2.0, 1.0), 0)],
        materials: vec![grey(0.7)],
        lights: vec![Light {
            kind: LightKind::Point,
            position: Vec3::new(1.0, 1.5, 0.0),
            intensity: 20.0,
            ..Default::default()
        }],
        probe_volumes: vec![ProbeVolume { name: "room".into(), min: lo, max: hi, spacing: Some(0.5) }],
        ..Default::default()
    }
}

#[test]
fn a_probe_behind_a_thin_wall_is_never_used_on_the_lit_side() {
    let baked = Baker::new(BakeSettings::default()).with_atlas(charts(0.1)).bake(&split_room()).unwrap();
    let probes = baked.scene.light_probes.clone().unwrap();
    assert_eq!(probes.grids[0].counts, glam::UVec3::new(8, 4, 4));
    let mut lit_only = probes.clone();
    for p in &mut lit_only.probes {
        p.valid &= p.position.x > 0.0;
    }
    // The dark side is dark, the lit side lit (the dark side's probes see only the band of
    // ceiling and floor the page's bilinear filter lights across the wall's foot, as drawn).
    let dark = probes.irradiance(probes.grids[0].index(glam::UVec3::new(3, 2, 1)), Vec3::X);
    let lit = probes.irradiance(probes.grids[0].index(glam::UVec3::new(4, 2, 1)), Vec3::NEG_X);
    assert!(dark.x < 1e-2 * lit.x, "dark side {dark}, lit side {lit}");
    // A ball of 20 cm whose side comes within 15 cm of the wall (0.3 of the spacing; at 10 cm
    // the Chebyshev test still lets 4.9 % through on the side facing the wall) on the lit side, every normal.
    let centre = Vec3::new(0.25, 1.0, 0.1);
    for n in directions() {
        let at = centre + n * 0.1;
        let got = probes.sample(at, n).unwrap();
        let want = lit_only.sample(at, n).unwrap();
        let rel = ((got - want) / want).abs().max_element();
        assert!(rel < 0.05, "n {n}: {got} against the lit side's {want}");
    }
}

/// 8 m of ground under a high sun, a 1.5 m high canopy over x > 0, a uniform sky.
fn canopy() -> Scene {
    Scene {
        meshes: vec![plane(4.0, 16, 0.0, 0), cuboid(Vec3::new(0.0, 1.5, -4.0), Vec3::new(4.0, 1.6, 4.0), 0)],
        materials: vec![grey(0.5)],
        lights: vec![Light {
            kind: LightKind::Directional,
            direction: Vec3::new(0.2, -1.0, 0.1).normalize(),
            intensity: 1000.0,
            ..Default::default()
        }],
        sky: Some(Sky::Uniform(Vec3::splat(50.0))),
        probe_volumes: vec![ProbeVolume {
            name: "street".into(),
            min: Vec3::new(-4.0, 0.0, -1.0),
            max: Vec3::new(4.0, 1.4, 1.0),
            spacing: Some(0.5),
        }],
        ..Default::default()
    }
}

#[test]
fn a_ball_rolling_from_sun_into_shade_darkens_monotonically() {
    let baked = Baker::new(BakeSettings::default()).with_atlas(charts(0.25)).bake(&canopy()).unwrap();
    let probes = baked.scene.light_probes.as_ref().unwrap();
    let ball = |x: f32| -> f32 {
        let centre = Vec3::new(x, 0.3, 0.0);
        let e: Vec3 = directions().iter().map(|&n| probes.sample(centre + n * 0.25, n).unwrap()).sum();
        e.length()
    };
    let path: Vec<f32> = (0..=60).map(|i| ball(-3.0 + i as f32 * 0.1)).collect();
    let sunlit = path[0];
    for (i, w) in path.windows(2).enumerate() {
        assert!(w[1] <= w[0] + 0.01 * sunlit, "step {i}: {} then {}", w[0], w[1]);
    }
    assert!(path[60] < 0.3 * sunlit, "in the shade {} against {sunlit} in the sun", path[60]);
}

#[test]
fn a_probe_lit_mesh_casts_its_baked_shadow_but_gets_no_page() {
    // A 1 m box on the ground under a high sun, lit by the probes instead of a page.
    let mut scene = canopy();
    scene.meshes[1] = cuboid(Vec3::new(-0.5, 0.0, -0.5), Vec3::new(0.5, 1.0, 0.5), 1);
    scene.meshes[1].name = "crate".into();
    scene.materials.push(grey(0.5));
    scene.probe_lit = vec!["crate".into()];
    scene.probe_volumes.clear();
    let baked = Baker::new(BakeSettings::default()).with_atlas(charts(0.25)).bake(&scene).unwrap();
    let s = &baked.scene;
    let m = s.meshes.iter().find(|m| m.name == "crate").expect("the crate is kept");
    assert!(s.materials[m.material].lightmap.is_none(), "no page for a probe-lit mesh");
    assert!(s
        .meshes
        .iter()
        .filter(|m| m.name != "crate")
        .all(|m| s.materials[m.material].lightmap.is_some()));
    // Its shadow on the ground (the sun leans towards +x and +z): the ground beside it is lit.
    let at =
        |x: f32, z: f32| lumel_bake::probes::page_irradiance(s, Vec3::new(x, 0.01, z), Vec3::NEG_Y).unwrap();
    let (shade, sun) = (at(0.6, 0.25), at(-1.5, 0.0));
    assert!(shade.x < 0.5 * sun.x, "under the crate's shadow {shade}, in the sun {sun}");
    // And the probes light it: its top sees the sun and the sky.
    let probes = s.light_probes.as_ref().unwrap();
    let top = probes.sample(Vec3::new(0.0, 1.0, 0.0), Vec3::Y).unwrap();
    assert!(top.x > 0.5 * sun.x, "the crate's top {top} against the sunlit ground's {sun}");
}
