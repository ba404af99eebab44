//! Dot3 bump mapping (the paper's figure 13) and directional lightmaps: a normal-mapped plane
//! shaded per pixel against analytic max(0, n·l), each with its flat control.

mod common;

use common::*;
use glam::{Vec3, Vec4};
use lumel_render::color::expected_srgb8;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{Light, LightKind, Scene, Texture, TextureRef, UvTransform};
use std::f32::consts::PI;

const ALBEDO: f32 = 0.8;

/// The tangent-space normal the 1×1 normal map holds, as the GPU decodes it.
fn normal_map() -> (Texture, Vec3) {
    let nt = Vec3::new(0.45, -0.3, 0.84).normalize();
    let bytes = (nt * 0.5 + 0.5) * 255.0;
    let b = bytes.to_array().map(|v| v.round() as u8);
    let decoded = Vec3::from(b.map(|v| v as f32 / 255.0 * 2.0 - 1.0)).normalize();
    (
        Texture {
            name: "normal".into(),
            width: 1,
            height: 1,
            srgb: false,
            rgba8: vec![b[0], b[1], b[2], 255],
        },
        decoded,
    )
}

fn light_dir() -> Vec3 {
    Vec3::new(0.3, 0.5, 0.8).normalize()
}

/// A dynamic sun of E⊥ = π along `light_dir`.
fn sun() -> Light {
    Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        intensity: PI,
        direction: -light_dir(),
        ..Default::default()
    }
}

/// The full-frame quad facing +Z, tangent +X (bitangent +Y), under a constant lightmap `e`;
/// normal-mapped when `mapped`.
fn plane(e: f32, mapped: bool) -> Scene {
    let mut s = constant_scene(e);
    s.materials[0].base_color = Vec4::new(ALBEDO, ALBEDO, ALBEDO, 1.0);
    s.meshes[0].tangents = Some(vec![Vec4::new(1.0, 0.0, 0.0, 1.0); 4]);
    if mapped {
        s.textures = vec![normal_map().0];
        s.materials[0].normal_texture =
            Some(TextureRef { texture: 0, tex_coord: 0, transform: UvTransform::default() });
    }
    s
}

fn centre(scene: &Scene, opts: &RenderOptions) -> [u8; 3] {
    let mut r = Renderer::new(scene).expect("a GPU adapter (lavapipe)");
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, opts).unwrap();
    rgb(&img, SIZE / 2, SIZE / 2)
}

fn diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
}

#[test]
fn a_dynamic_light_on_a_normal_map_follows_the_mapped_normal() {
    let sun = sun();
    let opts = RenderOptions { dynamic_lights: vec![sun], ..Default::default() };
    let n = normal_map().1;
    let want = expected_srgb8([ALBEDO * n.dot(light_dir()).max(0.0); 3], 1.0);
    let got = centre(&plane(0.0, true), &opts);
    assert!(diff(got, want) <= 2, "Dot3: got {got:?}, analytic {want:?}");
    // The failing control: the same light on the flat plane.
    let flat = centre(&plane(0.0, false), &opts);
    assert!(diff(flat, want) > 8, "flat {flat:?} should differ from {want:?}");
    let flat_want = expected_srgb8([ALBEDO * Vec3::Z.dot(light_dir()); 3], 1.0);
    assert!(diff(flat, flat_want) <= 2, "flat: got {flat:?}, analytic {flat_want:?}");
}

#[test]
fn a_directional_lightmap_turns_baked_light_towards_the_mapped_normal() {
    // One distant light of E⊥ = π: the page holds E = E⊥ (n_g·l), direction l, k = 1.
    let l = light_dir();
    let e_geom = PI * l.z;
    let mut scene = plane(e_geom, true);
    scene.lightmaps[0].direction = Some(vec![l.extend(1.0).to_array(); 16]);
    let n = normal_map().1;
    let want = expected_srgb8([ALBEDO * n.dot(l).max(0.0); 3], 1.0);
    let opts = RenderOptions::default();
    let got = centre(&scene, &opts);
    assert!(diff(got, want) <= 2, "directional: got {got:?}, analytic {want:?}");
    // The failing control: no directional data, the normal map cannot change baked light.
    scene.lightmaps[0].direction = None;
    let flat = centre(&scene, &opts);
    assert!(diff(flat, want) > 8, "without direction {flat:?} should differ from {want:?}");
    // Directionality 0 (light from everywhere) keeps the baked value whatever the normal.
    scene.lightmaps[0].direction = Some(vec![l.extend(0.0).to_array(); 16]);
    let ambient = centre(&scene, &opts);
    assert!(diff(ambient, flat) <= 1, "k = 0: {ambient:?} vs {flat:?}");
}

/// A 2×2 normal map and its four decoded normals, texel (x, y) at index x + 2y.
fn normal_quad() -> (Texture, [Vec3; 4]) {
    let normals = [
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.6, 0.0, 0.8),
        Vec3::new(0.0, -0.6, 0.8),
        Vec3::new(-0.5, 0.5, 0.7),
    ];
    let bytes: Vec<[u8; 3]> = normals
        .iter()
        .map(|n| ((n.normalize() * 0.5 + 0.5) * 255.0).to_array().map(|v| v.round() as u8))
        .collect();
    let decoded = [0, 1, 2, 3].map(|i| Vec3::from(bytes[i].map(|v| v as f32 / 255.0 * 2.0 - 1.0)));
    let rgba8 = bytes.iter().flat_map(|b| [b[0], b[1], b[2], 255]).collect();
    (Texture { name: "ripples".into(), width: 2, height: 2, srgb: false, rgba8 }, decoded)
}

#[test]
fn an_animated_normal_map_scrolls_its_two_reads_with_time() {
    let sun = sun();
    let (texture, n) = normal_quad();
    let mut scene = plane(0.0, false);
    scene.textures = vec![texture];
    // Every fragment reads texel (0, 0)'s centre at t = 0; read a moves half the map along u a
    // second (to texel (1, 0)), read b along v (to texel (0, 1)).
    let still =
        UvTransform { offset: glam::Vec2::splat(0.25), scale: glam::Vec2::ZERO, ..Default::default() };
    scene.materials[0].normal_texture = Some(TextureRef { texture: 0, tex_coord: 0, transform: still });
    scene.materials[0].normal_scroll = Some([glam::Vec2::new(0.5, 0.0), glam::Vec2::new(0.0, 0.5)]);
    let whiteout = |a: Vec3, b: Vec3| Vec3::new(a.x + b.x, a.y + b.y, a.z * b.z).normalize();
    let shade = |n: Vec3| expected_srgb8([ALBEDO * n.dot(light_dir()).max(0.0); 3], 1.0);
    let at = |scene: &Scene, t: f32| {
        centre(scene, &RenderOptions { dynamic_lights: vec![sun.clone()], time: t, ..Default::default() })
    };
    for (t, want) in [(0.0, whiteout(n[0], n[0])), (1.0, whiteout(n[1], n[2])), (2.0, whiteout(n[0], n[0]))] {
        let got = at(&scene, t);
        assert!(diff(got, shade(want)) <= 2, "t = {t}: got {got:?}, want {:?}", shade(want));
    }
    // The failing control: a still normal map does not move at t = 1.
    scene.materials[0].normal_scroll = None;
    let got = at(&scene, 1.0);
    assert!(diff(got, shade(whiteout(n[1], n[2]))) > 8, "still map at t = 1: {got:?}");
    assert!(diff(got, shade(n[0].normalize())) <= 2, "still map: {got:?}");
}

#[test]
fn normal_maps_off_render_as_the_unmapped_plane() {
    let opts = RenderOptions { dynamic_lights: vec![sun()], ..Default::default() };
    let off = RenderOptions { normal_maps: false, ..opts.clone() };
    let (mapped, flat) = (plane(0.0, true), plane(0.0, false));
    let (on, off, none) = (centre(&mapped, &opts), centre(&mapped, &off), centre(&flat, &opts));
    eprintln!("normal map on {on:?}, off {off:?}, no map {none:?}");
    assert!(diff(on, none) > 8, "the map must change the shading: {on:?} vs {none:?}");
    assert!(diff(off, none) <= 1, "normal maps off {off:?} vs no map {none:?}");
}
