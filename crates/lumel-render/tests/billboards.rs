//! Billboards: facing and axis from six views, flipbook frames against the formula on the GPU,
//! one draw call for 10 000 instances, back-to-front blending, baked light.

use glam::{Vec2, Vec3};
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::*;

/// A `cols` × 1 sheet of solid frames.
fn sheet(frames: &[[u8; 4]]) -> Texture {
    Texture {
        name: "sheet".into(),
        width: frames.len() as u32,
        height: 1,
        srgb: true,
        rgba8: frames.concat(),
    }
}

fn set(instances: Vec<BillboardInstance>, frames: &[[u8; 4]]) -> Scene {
    let n = frames.len() as u32;
    Scene {
        name: "billboards".into(),
        textures: vec![sheet(frames)],
        billboards: vec![BillboardSet {
            name: "test".into(),
            cols: n,
            frames: n,
            lit: false,
            blend: BillboardBlend::Alpha,
            instances,
            ..Default::default()
        }],
        ..Default::default()
    }
}

fn one(position: Vec3, size: f32) -> BillboardInstance {
    BillboardInstance { position, size: Vec2::splat(size), rotation: 0.0, start: 0.0, light: None }
}

const DIRS: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];

fn look(from: Vec3, at: Vec3, fov_deg: f32) -> Camera {
    let mut c = Camera::look_at("c", from, at, fov_deg.to_radians());
    if (from - at).normalize().y.abs() > 0.99 {
        c.up = Vec3::Z;
    }
    c.znear = 0.05;
    c.zfar = 50.0;
    c
}

#[test]
fn spherical_billboards_face_the_eye_and_cylindrical_ones_keep_their_axis() {
    let p = Vec3::new(0.3, -0.2, 0.5);
    for d in DIRS.iter().map(|d| (*d + Vec3::new(0.1, 0.2, -0.15)).normalize()) {
        let eye = p + d * 3.0;
        let (r, u, n) = billboard_basis(Orientation::Spherical, p, eye, 0.4);
        assert!((n.dot((eye - p).normalize()) - 1.0).abs() < 1e-4, "n · v at {d}");
        assert!(r.dot(n).abs() < 1e-5 && u.dot(n).abs() < 1e-5 && r.dot(u).abs() < 1e-5);
        let axis = Vec3::new(0.0, 1.0, 0.2).normalize();
        let (r, u, n) = billboard_basis(Orientation::Cylindrical(axis), p, eye, 0.0);
        assert!(u.distance(axis) < 1e-6 && n.dot(axis).abs() < 1e-5 && r.dot(axis).abs() < 1e-5);
        // The normal leans to the eye as far as the axis lets it.
        let flat = ((eye - p) - axis * (eye - p).dot(axis)).normalize();
        assert!(n.distance(flat) < 1e-5);
    }
}

#[test]
fn the_gpu_draws_a_facing_square_from_six_views() {
    // A 0.5 m white square seen from 2 m with a 40° fov on 101² pixels: a square of side
    // 0.5 / (2 tan 20°) · 101 = 34.7 px whatever the view, if it faces the eye.
    let p = Vec3::new(0.2, 0.1, -0.3);
    let scene = set(vec![one(p, 0.5)], &[[255; 4]]);
    let mut r = Renderer::new(&scene).expect("a GPU adapter (lavapipe)");
    let side = 0.5 / (2.0 * 2.0 * 20f32.to_radians().tan()) * 101.0;
    for d in DIRS {
        let (img, _, stats) =
            r.render_hdr(&look(p + d * 2.0, p, 40.0), 101, 101, &RenderOptions::default()).unwrap();
        assert_eq!(stats.draw_calls, 1);
        let lit: Vec<(u32, u32)> = (0..101)
            .flat_map(|y| (0..101).map(move |x| (x, y)))
            .filter(|&(x, y)| img.get(x, y)[0] > 0.5)
            .collect();
        let area = lit.len() as f32;
        assert!((area - side * side).abs() < 2.0 * side, "from {d}: {area} px, want {:.1}²", side);
        let (xs, ys): (Vec<u32>, Vec<u32>) = lit.iter().copied().unzip();
        let w = xs.iter().max().unwrap() - xs.iter().min().unwrap() + 1;
        let h = ys.iter().max().unwrap() - ys.iter().min().unwrap() + 1;
        assert!(w.abs_diff(h) <= 1, "from {d}: {w}×{h} px is not square");
    }
}

#[test]
fn flipbook_frames_follow_the_formula_in_each_play_mode() {
    for (play, t, want) in [
        (PlayMode::Loop, 0.0, 0),
        (PlayMode::Loop, 1.6, 3),
        (PlayMode::Loop, 2.1, 0),
        (PlayMode::Once, 1.9, 3),
        (PlayMode::Once, 7.0, 3),
        (PlayMode::PingPong, 1.6, 3),
        (PlayMode::PingPong, 2.1, 2),
        (PlayMode::PingPong, 3.1, 0),
        (PlayMode::PingPong, 3.6, 1),
    ] {
        // 2 frames a second, 4 frames.
        assert_eq!(flipbook_frame(t, 2.0, 4, play).0, want, "{play:?} at {t}");
    }
    assert_eq!(flipbook_frame(0.75, 2.0, 4, PlayMode::Loop), (1, 2, 0.5));
    assert_eq!(flipbook_frame(-3.0, 2.0, 4, PlayMode::Loop).0, 0, "before its start: frame 0");

    let colours = [[255, 0, 0, 255], [0, 255, 0, 255], [0, 0, 255, 255], [255, 255, 255, 255]];
    let p = Vec3::ZERO;
    let mut scene = set(vec![one(p, 1.0)], &colours);
    let cam = look(Vec3::new(0.0, 0.0, 2.0), p, 30.0);
    for play in [PlayMode::Loop, PlayMode::Once, PlayMode::PingPong] {
        scene.billboards[0].play = play;
        scene.billboards[0].fps = 2.0;
        let mut r = Renderer::new(&scene).unwrap();
        for t in [0.2, 1.3, 1.8, 2.3, 3.2, 3.7, 5.1] {
            let (k, _, _) = flipbook_frame(t, 2.0, 4, play);
            let opts = RenderOptions { time: t, ..Default::default() };
            let px = r.render_hdr(&cam, 9, 9, &opts).unwrap().0.get(4, 4);
            let want = colours[k as usize].map(|c| c as f32 / 255.0);
            assert!((0..3).all(|c| (px[c] - want[c]).abs() < 0.01), "{play:?} t = {t}: {px:?}, frame {k}");
        }
    }
    // Frame blending: halfway through frame 0 the colour is half red, half green.
    scene.billboards[0].play = PlayMode::Loop;
    scene.billboards[0].blend_frames = true;
    let mut r = Renderer::new(&scene).unwrap();
    let opts = RenderOptions { time: 0.25, ..Default::default() };
    let px = r.render_hdr(&cam, 9, 9, &opts).unwrap().0.get(4, 4);
    assert!((px[0] - 0.5).abs() < 0.01 && (px[1] - 0.5).abs() < 0.01 && px[2] < 0.01, "blended {px:?}");
}

#[test]
fn ten_thousand_instances_are_one_draw_call() {
    let instances: Vec<BillboardInstance> = (0..10_000)
        .map(|i| one(Vec3::new((i % 100) as f32 * 0.1 - 5.0, (i / 100) as f32 * 0.1 - 5.0, 0.0), 0.05))
        .collect();
    let scene = set(instances, &[[255; 4]]);
    let mut r = Renderer::new(&scene).unwrap();
    let (img, stats) = r
        .render_image(&look(Vec3::new(0.0, 0.0, 8.0), Vec3::ZERO, 80.0), 64, 64, &RenderOptions::default())
        .unwrap();
    assert_eq!((stats.draw_calls, stats.triangles), (1, 20_000));
    assert!(img.pixels().any(|p| p[0] > 200), "nothing drawn");
}

#[test]
fn blended_instances_are_drawn_back_to_front() {
    // Half-transparent red near the eye, blue behind, listed near first.
    let frames = [[255, 0, 0, 128], [0, 0, 255, 128]];
    let near = BillboardInstance { start: 0.0, ..one(Vec3::new(0.0, 0.0, 1.0), 0.5) };
    let far = BillboardInstance { start: -0.75, ..one(Vec3::ZERO, 0.5) };
    let mut scene = set(vec![near, far], &frames);
    // One frame a second, once: `near` shows frame 0 (red), `far` started 0.75 s earlier…
    scene.billboards[0].fps = 1.0;
    scene.billboards[0].play = PlayMode::Once;
    // …and at t = 0.5 it is on frame 1 (blue).
    let mut r = Renderer::new(&scene).unwrap();
    let opts = RenderOptions { time: 0.5, ..Default::default() };
    let px =
        r.render_hdr(&look(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 30.0), 9, 9, &opts).unwrap().0.get(4, 4);
    let a = 128.0 / 255.0;
    // Blue over black, then red over that.
    let want = [a, 0.0, (1.0 - a) * a];
    assert!((0..3).all(|c| (px[c] - want[c]).abs() < 0.01), "got {px:?}, back to front gives {want:?}");
}

#[test]
fn lit_billboards_scale_with_the_baked_light_where_they_stand() {
    let frames = [[200, 200, 200, 255]];
    let at = |x: f32, e: f32| BillboardInstance {
        light: Some(Vec3::splat(e)),
        ..one(Vec3::new(x, 0.0, 0.0), 0.4)
    };
    let mut scene = set(vec![at(-0.5, 800.0), at(0.5, 80.0)], &frames);
    scene.billboards[0].lit = true;
    scene.billboards[0].blend = BillboardBlend::AlphaTest(0.5);
    let mut r = Renderer::new(&scene).unwrap();
    let (img, _, _) = r
        .render_hdr(&look(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 40.0), 65, 65, &RenderOptions::default())
        .unwrap();
    let (lit, shade) = (img.get(16, 32)[0], img.get(48, 32)[0]);
    let albedo = srgb_to_linear(200);
    assert!((lit - albedo * 800.0 / std::f32::consts::PI).abs() < 0.01 * lit, "lit {lit}");
    assert!(((lit / shade) - 10.0).abs() < 0.05, "ratio {} vs the lightmap's 10", lit / shade);
}

fn srgb_to_linear(b: u8) -> f32 {
    let s = b as f32 / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// A unit-coloured wall over x ∈ [x0, x1], y ∈ [−1, 1] at depth z, facing +Z.
fn wall(x0: f32, x1: f32, z: f32) -> Mesh {
    Mesh {
        name: "wall".into(),
        positions: vec![
            Vec3::new(x0, -1.0, z),
            Vec3::new(x1, -1.0, z),
            Vec3::new(x1, 1.0, z),
            Vec3::new(x0, 1.0, z),
        ],
        normals: vec![Vec3::Z; 4],
        uv0: vec![Vec2::ZERO; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    }
}

#[test]
fn scene_depth_hides_billboards_behind_walls_and_softens_where_they_meet() {
    let white = [[255; 4]];
    let grey = Material { base_color: glam::Vec4::new(0.25, 0.25, 0.25, 1.0), ..Default::default() };
    // A wall over the left half, the billboard 10 cm behind it.
    let mut scene = set(vec![one(Vec3::new(0.0, 0.0, -0.1), 1.0)], &white);
    scene.materials = vec![grey.clone()];
    scene.meshes = vec![wall(-1.0, 0.0, 0.0)];
    let cam = look(Vec3::new(0.0, 0.0, 3.0), Vec3::ZERO, 30.0);
    let mut r = Renderer::new(&scene).unwrap();
    let img = r.render_hdr(&cam, 33, 33, &RenderOptions::default()).unwrap().0;
    assert!((img.get(12, 16)[0] - 0.25).abs() < 0.01, "behind the wall: {:?}", img.get(12, 16));
    assert!((img.get(20, 16)[0] - 1.0).abs() < 0.01, "in the open: {:?}", img.get(20, 16));
    // Soft edges: 5 cm in front of a full wall with a 20 cm soft distance → a quarter of it.
    let mut scene = set(vec![one(Vec3::new(0.0, 0.0, 0.05), 1.0)], &white);
    scene.materials = vec![grey];
    scene.meshes = vec![wall(-1.0, 1.0, 0.0)];
    scene.billboards[0].soft_distance = 0.2;
    let mut r = Renderer::new(&scene).unwrap();
    let px = r.render_hdr(&cam, 33, 33, &RenderOptions::default()).unwrap().0.get(16, 16)[0];
    assert!((px - (0.25 * 1.0 + 0.75 * 0.25)).abs() < 0.02, "soft edge: {px}");
}
