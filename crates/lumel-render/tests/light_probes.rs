//! The renderer lights surfaces without a lightmap page from the baked irradiance probes as
//! `LightProbes::sample` does on the CPU (trilinear, back-face and Chebyshev weights, invalid
//! probes skipped), and the probe view draws each probe as a sphere lit by its own light.

mod common;

use common::*;
use glam::{UVec3, Vec3, Vec4};
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::light_probes::{LightProbe, LightProbes, ProbeGrid};
use lumel_scene::{Material, Scene};
use std::f32::consts::PI;

const ALBEDO: f32 = 0.5;

/// A 2 × 2 × 2 grid round the z = 0 plane: probes at x, y = ±0.5, z = ±0.25 with irradiance
/// varying by probe and by normal; the z < 0 probes walled in 10 cm round (never read for
/// the plane), one z > 0 probe invalid.
fn probes() -> LightProbes {
    let grid = ProbeGrid {
        name: "grid".into(),
        min: Vec3::new(-1.0, -1.0, -0.5),
        max: Vec3::new(1.0, 1.0, 0.5),
        counts: UVec3::new(2, 2, 2),
        first: 0,
    };
    let r = 8;
    let mut probes = Vec::new();
    let mut visibility = Vec::new();
    for z in 0..2 {
        for y in 0..2 {
            for x in 0..2 {
                let c = UVec3::new(x, y, z);
                let mut sh = [Vec3::ZERO; 9];
                sh[0] = Vec3::new(4.0 + x as f32 * 6.0, 3.0 + y as f32 * 5.0, 2.0 + z as f32 * 20.0);
                sh[2] = Vec3::splat(1.5);
                sh[3] = Vec3::new(0.5, -0.5, 0.2);
                let valid = !(x == 1 && y == 1 && z == 1);
                probes.push(LightProbe { position: grid.point(c), sh, valid });
                let d = if z == 0 { 0.1 } else { 10.0 };
                visibility.extend(std::iter::repeat_n([d, d * d * 1.01], r * r));
            }
        }
    }
    LightProbes { grids: vec![grid], first_point: 8, resolution: r as u32, probes, visibility }
}

/// The framing camera's plane z = 0, without a lightmap page, under [`probes`].
fn scene() -> Scene {
    Scene {
        name: "probes".into(),
        meshes: vec![full_quad()],
        materials: vec![Material {
            base_color: Vec4::new(ALBEDO, ALBEDO, ALBEDO, 1.0),
            ..Default::default()
        }],
        light_probes: Some(probes()),
        ..Default::default()
    }
}

/// World point of pixel (px, py) on the plane z = 0.
fn world(px: u32, py: u32) -> Vec3 {
    let s = SIZE as f32;
    Vec3::new((px as f32 + 0.5) / s * 2.0 - 1.0, 1.0 - (py as f32 + 0.5) / s * 2.0, 0.0)
}

#[test]
fn a_surface_without_a_page_is_lit_by_the_probes_as_on_the_cpu() {
    let scene = scene();
    let probes = scene.light_probes.clone().unwrap();
    let mut r = Renderer::new(&scene).unwrap();
    let hdr = r.render_hdr(&framing_camera(), SIZE, SIZE, &RenderOptions::default()).unwrap().0;
    for py in (1..SIZE - 1).step_by(3) {
        for px in (1..SIZE - 1).step_by(3) {
            let want = probes.sample(world(px, py), Vec3::Z).unwrap() * ALBEDO / PI;
            let got = Vec3::from_slice(&hdr.get(px, py)[..3]);
            let err = ((got - want).abs() / want.max(Vec3::splat(0.05))).max_element();
            assert!(err < 0.01, "pixel ({px}, {py}) at {}: {got}, want {want}", world(px, py));
        }
    }
    // The walled-in probes would have lit it brighter in blue: they are not read.
    let walled = LightProbes { visibility: vec![[10.0, 101.0]; 8 * 64], ..probes.clone() };
    let p = world(SIZE / 2, SIZE / 2);
    assert!(walled.sample(p, Vec3::Z).unwrap().z < probes.sample(p, Vec3::Z).unwrap().z * 0.9);
    // Probe lighting off: the base colour, as before a bake.
    let off = RenderOptions { light_probes: false, ..Default::default() };
    let hdr = r.render_hdr(&framing_camera(), SIZE, SIZE, &off).unwrap().0;
    let base = hdr.get(SIZE / 2, SIZE / 2)[0];
    assert!((base - ALBEDO).abs() < 1e-3, "lighting off: {base}");
}

#[test]
fn the_probe_view_draws_each_probe_as_a_sphere_lit_by_its_own_light() {
    // Only the probes: a camera in front of the z = 0.25 layer, which hides the plane.
    let mut scene = scene();
    scene.meshes[0].positions.iter_mut().for_each(|p| p.z = -0.4);
    let probes = scene.light_probes.clone().unwrap();
    let mut r = Renderer::new(&scene).unwrap();
    let opts = RenderOptions { show_light_probes: true, ..Default::default() };
    let cam = framing_camera();
    let hdr = r.render_hdr(&cam, SIZE, SIZE, &opts).unwrap().0;
    // Probe 4 at (−0.5, −0.5, 0.25): the sphere's point facing the camera.
    let i = 4;
    let p = probes.probes[i].position;
    let clip = cam.projection(1.0) * cam.view() * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let (px, py) = (((ndc.x * 0.5 + 0.5) * SIZE as f32) as u32, ((0.5 - ndc.y * 0.5) * SIZE as f32) as u32);
    let n = (cam.position - p).normalize();
    let want = probes.irradiance(i, n) / PI;
    let got = Vec3::from_slice(&hdr.get(px, py)[..3]);
    assert!((got - want).abs().max_element() < 0.03 * want.max_element(), "{got}, want {want}");
    // The invalid probe (7, at (0.5, 0.5, 0.25)) is red.
    let p = probes.probes[7].position;
    let clip = cam.projection(1.0) * cam.view() * p.extend(1.0);
    let ndc = clip.truncate() / clip.w;
    let (px, py) = (((ndc.x * 0.5 + 0.5) * SIZE as f32) as u32, ((0.5 - ndc.y * 0.5) * SIZE as f32) as u32);
    assert_eq!(hdr.get(px, py)[..3], [1.0, 0.0, 0.0]);
    // Off by default.
    let plain = r.render_hdr(&cam, SIZE, SIZE, &RenderOptions::default()).unwrap().0;
    assert_ne!(plain.get(px, py)[..3], [1.0, 0.0, 0.0]);
}
