//! Mixed lighting's runtime lights: their direct light is shadowed by the baked shadowmask,
//! and, when something moves, by shadow maps of the whole scene drawn every frame (a sun's
//! orthographic map, a spot's frustum, a point light's cube), so a moving object casts its
//! shadow on a baked floor.

mod common;

use common::*;
use glam::Vec3;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{Light, LightKind, Motion, Scene};
use std::f32::consts::PI;

/// Baked (indirect) irradiance on the floor, lux, and the sun's.
const BAKED: f32 = 0.5;
const SUN: f32 = 2.0;

/// A floor filling the frame at z = 0 under a constant page with an all-lit shadowmask, a small
/// card at z = 0.5 in front of its centre (no lightmap: black) that `moves` or not, and a
/// runtime sun travelling along (1, 0, −1)/√2: the card's shadow falls on x ∈ [0.2, 0.8].
fn scene(moves: bool) -> Scene {
    let sun = Light {
        kind: LightKind::Directional,
        direction: Vec3::new(1.0, 0.0, -1.0).normalize(),
        intensity: SUN,
        runtime: Some(0),
        ..Default::default()
    };
    scene_lit_by(moves, sun)
}

/// [`scene`] under `light` instead of the sun.
fn scene_lit_by(moves: bool, light: Light) -> Scene {
    let mut s = constant_scene(BAKED);
    s.lightmaps[0].shadowmask = Some(vec![[1.0; 4]; 16]);
    s.materials.push(lumel_scene::Material {
        name: "card".into(),
        base_color: glam::Vec4::new(0.0, 0.0, 0.0, 1.0),
        ..Default::default()
    });
    s.meshes.push(quad("card", 1, -0.3, 0.3, -0.3, 0.3, 0.5));
    s.lights.push(light);
    if moves {
        // A turn every 10⁶ s: at rest at t = 0, but a moving mesh.
        s.motions.push(Motion { mesh: "card".into(), pivot: Vec3::ZERO, axis: Vec3::Z, period: 1e6 });
    }
    s
}

/// Floor radiance at world (x, 0) on the framing camera's image.
fn floor(scene: &Scene, opts: &RenderOptions, x: f32) -> f32 {
    let mut r = Renderer::new(scene).unwrap();
    let hdr = r.render_hdr(&framing_camera(), SIZE, SIZE, opts).unwrap().0;
    let px = ((x + 1.0) * 0.5 * SIZE as f32) as u32;
    hdr.get(px, SIZE / 2)[0]
}

#[test]
fn a_moving_card_shadows_the_runtime_sun_on_a_baked_floor() {
    let opts = RenderOptions::default();
    let lit = (BAKED + SUN * std::f32::consts::FRAC_1_SQRT_2) / PI;
    let baked = BAKED / PI;
    let near = |got: f32, want: f32| (got - want).abs() <= 0.02 * want;
    let moving = scene(true);
    let (beside, under) = (floor(&moving, &opts, -0.6), floor(&moving, &opts, 0.6));
    assert!(near(beside, lit), "beside the shadow: {beside}, want {lit}");
    assert!(near(under, baked), "in the moving card's shadow: {under}, want the baked {baked}");
    // Nothing moves: the mask alone shadows the sun, and it holds the floor lit there.
    let still = floor(&scene(false), &opts, 0.6);
    assert!(near(still, lit), "no shadow map without motion: {still}, want {lit}");
    // The runtime lights off: the baked light alone.
    let off = RenderOptions { runtime_lights: false, ..Default::default() };
    let dark = floor(&moving, &off, -0.6);
    assert!(near(dark, baked), "runtime lights off: {dark}, want {baked}");
}

#[test]
fn a_moving_card_shadows_a_runtime_point_or_spot_light_on_a_baked_floor() {
    // The lamp at (−0.6, 0, 1.1): the card's shadow falls on x ∈ [−0.05, 1.05] of the floor,
    // and the floor beside it, at (−0.6, 0, 0), gets I·cos θ / d² = I / 1.21.
    let position = Vec3::new(-0.6, 0.0, 1.1);
    let towards = (Vec3::new(0.6, 0.0, 0.0) - position).normalize();
    let spot = LightKind::Spot { inner_cone: 50f32.to_radians(), outer_cone: 60f32.to_radians() };
    for kind in [LightKind::Point, spot] {
        let lamp = Light {
            kind,
            position,
            direction: towards,
            intensity: SUN,
            runtime: Some(0),
            ..Default::default()
        };
        let opts = RenderOptions::default();
        let lit = (BAKED + SUN / 1.21) / PI;
        let baked = BAKED / PI;
        let near = |got: f32, want: f32| (got - want).abs() <= 0.02 * want;
        let moving = scene_lit_by(true, lamp.clone());
        let (beside, under) = (floor(&moving, &opts, -0.6), floor(&moving, &opts, 0.6));
        assert!(near(beside, lit), "{kind:?} beside the shadow: {beside}, want {lit}");
        assert!(near(under, baked), "{kind:?} in the moving card's shadow: {under}, want {baked}");
        let still = floor(&scene_lit_by(false, lamp), &opts, 0.6);
        assert!(still > 1.5 * baked, "{kind:?} no shadow map without motion: {still}");
    }
}
