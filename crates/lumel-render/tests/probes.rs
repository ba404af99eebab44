//! Reflection probes: cube faces against the Vulkan face selection table, mirror reflections
//! of a six-colour room, GGX mips against the prefiltered integral, box projection against the
//! planar mirror image, dynamic, time-sliced and on-change updates.

use glam::{Vec2, Vec3, Vec4};
use lumel_render::passes::probe::faces::cube_direction;
use lumel_render::passes::probe::filter::ProbeCube::{Radiance, Specular};
use lumel_render::{HdrImage, RenderOptions, Renderer};
use lumel_scene::{Camera, Material, Mesh, Probe, Scene};

/// Wall colours by face: +X red, −X green, +Y blue, −Y yellow, +Z magenta, −Z cyan.
const WALLS: [[f32; 3]; 6] =
    [[1., 0., 0.], [0., 1., 0.], [0., 0., 1.], [1., 1., 0.], [1., 0., 1.], [0., 1., 1.]];
const AXES: [Vec3; 6] = [Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];

/// A marker on each wall, its direction from the centre, and where the Vulkan table puts it
/// on that face: (s, t) from sc, tc (t down the rows).
const MARKERS: [([f32; 3], [f32; 2]); 6] = [
    ([1., 0.5, 0.5], [0.25, 0.25]),
    ([-1., 0.5, 0.5], [0.75, 0.25]),
    ([0.5, 1., 0.5], [0.75, 0.75]),
    ([0.5, -1., 0.5], [0.75, 0.25]),
    ([0.5, 0.5, 1.], [0.75, 0.25]),
    ([0.5, 0.5, -1.], [0.25, 0.25]),
];

/// A CCW square facing `normal`, centred on `c`, half side `h`.
fn square(name: &str, material: usize, c: Vec3, normal: Vec3, h: f32) -> Mesh {
    let u = normal.any_orthonormal_vector() * h;
    let v = normal.cross(u);
    let positions = vec![c - u - v, c + u - v, c + u + v, c - u + v];
    Mesh {
        name: name.into(),
        material,
        normals: vec![normal; 4],
        uv0: vec![Vec2::ZERO; 4],
        positions,
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    }
}

fn unlit(name: &str, c: [f32; 3]) -> Material {
    Material { name: name.into(), base_color: Vec3::from(c).extend(1.0), ..Default::default() }
}

/// The closed room [−1, 1]³, walls facing in (culled from outside), a marker on each.
fn room() -> Scene {
    let mut s = Scene { name: "room".into(), ..Default::default() };
    for (i, (a, c)) in AXES.iter().zip(WALLS).enumerate() {
        s.materials.push(unlit(&format!("wall {i}"), c));
        s.meshes.push(square(&format!("wall {i}"), i, *a, -*a, 1.0));
    }
    s.materials.push(Material { double_sided: true, ..unlit("marker", [1.0; 3]) });
    for (i, (d, _)) in MARKERS.iter().enumerate() {
        s.meshes.push(square(&format!("marker {i}"), 6, Vec3::from(*d) * 0.98, -AXES[i], 0.15));
    }
    s
}

fn near(got: [f32; 4], want: [f32; 3], tol: f32) -> bool {
    (0..3).all(|c| (got[c] - want[c]).abs() <= tol)
}

fn at(img: &HdrImage, st: [f32; 2]) -> [f32; 4] {
    let px = |v: f32| ((v * img.width as f32) as u32).min(img.width - 1);
    img.get(px(st[0]), px(st[1]))
}

#[test]
fn each_cube_face_sees_its_wall_with_the_vulkan_orientation() {
    let mut scene = room();
    scene.probes.push(Probe { name: "centre".into(), size: 32, ..Default::default() });
    let r = Renderer::new(&scene).expect("a GPU adapter (lavapipe)");
    for f in 0..6u32 {
        let img = r.read_probe_face(0, Specular, f, 0).unwrap();
        let wall = WALLS[f as usize];
        assert!(
            near(at(&img, [0.5, 0.5]), wall, 0.01),
            "face {f} centre {:?}, want {wall:?}",
            at(&img, [0.5, 0.5])
        );
        let (_, st) = MARKERS[f as usize];
        assert!(near(at(&img, st), [1.0; 3], 0.01), "face {f}: marker missing at {st:?}");
        let mirrored = [1.0 - st[0], st[1]];
        assert!(near(at(&img, mirrored), wall, 0.01), "face {f}: marker also at mirrored {mirrored:?}");
        let flipped = [st[0], 1.0 - st[1]];
        assert!(near(at(&img, flipped), wall, 0.01), "face {f}: marker also at flipped {flipped:?}");
    }
    // The radiance chain: 6 levels for 32², the last one the face's mean, mostly its wall.
    let last = r.read_probe_face(0, Radiance, 0, 5).unwrap();
    assert_eq!(last.width, 1);
    let p = last.get(0, 0);
    assert!(p[0] > 0.95 && p[1] > 0.0 && p[1] < 0.1 && (p[1] - p[2]).abs() < 1e-3, "1×1 mip {p:?}");
    assert!(r.read_probe_face(0, Specular, 0, 6).is_err());
}
/// The split-sum prefiltered radiance toward `n` (N = V = R) of the cube `faces` (mip 0,
/// texels as areas): Σ L(l) D(h) (n·l) dω / Σ D(h) (n·l) dω, h = (n + l)/|n + l|.
fn ggx_reference(faces: &[HdrImage], n: Vec3, roughness: f32) -> Vec3 {
    let a2 = roughness.powi(4);
    let size = faces[0].width;
    let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
    for (f, img) in faces.iter().enumerate() {
        for y in 0..size {
            for x in 0..size {
                let st = (Vec2::new(x as f32, y as f32) + 0.5) / size as f32;
                let d = cube_direction(f as u32, st);
                let (l, d2) = (d.normalize(), d.length_squared());
                let nl = n.dot(l);
                if nl <= 0.0 {
                    continue;
                }
                let nh = n.dot((n + l).normalize());
                let ggx = a2 / (std::f32::consts::PI * (nh * nh * (a2 - 1.0) + 1.0).powi(2));
                let w = ggx * nl / (d2 * d2.sqrt());
                let p = img.get(x, y);
                sum += Vec3::new(p[0], p[1], p[2]) * w;
                weight += w;
            }
        }
    }
    sum / weight
}

#[test]
fn ggx_mips_match_the_prefiltered_integral() {
    let mut scene = room();
    scene.probes.push(Probe { name: "centre".into(), size: 32, ..Default::default() });
    let r = Renderer::new(&scene).unwrap();
    let radiance: Vec<HdrImage> = (0..6).map(|f| r.read_probe_face(0, Radiance, f, 0).unwrap()).collect();
    let last = 5;
    for mip in 1..=last {
        let roughness = mip as f32 / last as f32;
        let (mut err, mut box_err, mut worst, mut count) = (0.0, 0.0, 0.0f32, 0);
        for f in 0..6 {
            let ggx = r.read_probe_face(0, Specular, f, mip).unwrap();
            let boxed = r.read_probe_face(0, Radiance, f, mip).unwrap();
            for y in 0..ggx.height {
                for x in 0..ggx.width {
                    let st = (Vec2::new(x as f32, y as f32) + 0.5) / ggx.width as f32;
                    let want = ggx_reference(&radiance, cube_direction(f, st).normalize(), roughness);
                    let diff = |p: [f32; 4]| (Vec3::new(p[0], p[1], p[2]) - want).abs().max_element();
                    let e = diff(ggx.get(x, y));
                    (err, box_err, worst, count) =
                        (err + e, box_err + diff(boxed.get(x, y)), worst.max(e), count + 1);
                }
            }
        }
        let (mean, box_mean) = (err / count as f32, box_err / count as f32);
        eprintln!(
            "mip {mip} roughness {roughness}: mean {mean:.4} max {worst:.4}; box pyramid mean {box_mean:.4}"
        );
        assert!(mean < 0.015 && worst < 0.05, "mip {mip}: mean error {mean}, max {worst}");
        if mip >= 3 {
            assert!(
                box_mean > 3.0 * mean,
                "mip {mip}: the box pyramid ({box_mean}) is as close as GGX ({mean})"
            );
        }
    }
}

/// A UV sphere, CCW seen from outside.
fn sphere(name: &str, material: usize, c: Vec3, radius: f32) -> Mesh {
    let (nu, nv) = (32u32, 16u32);
    let mut m = Mesh { name: name.into(), material, ..Default::default() };
    for j in 0..=nv {
        let th = std::f32::consts::PI * j as f32 / nv as f32;
        for i in 0..=nu {
            let ph = std::f32::consts::TAU * i as f32 / nu as f32;
            let n = Vec3::new(th.sin() * ph.cos(), th.cos(), -th.sin() * ph.sin());
            m.positions.push(c + n * radius);
            m.normals.push(n);
            m.uv0.push(Vec2::ZERO);
        }
    }
    for j in 0..nv {
        for i in 0..nu {
            let a = j * (nu + 1) + i;
            let b = a + nu + 1;
            m.indices.extend([a, b, a + 1, a + 1, b, b + 1]);
        }
    }
    m
}

fn mirror() -> Material {
    Material {
        name: "mirror".into(),
        base_color: Vec4::ZERO.with_w(1.0),
        reflectivity: 1.0,
        roughness: 0.0,
        ..Default::default()
    }
}

#[test]
fn a_mirror_sphere_reflects_the_wall_behind_the_viewer() {
    let mut scene = room();
    scene.materials.push(mirror());
    let m = scene.materials.len() - 1;
    scene.meshes.push(sphere("sphere", m, Vec3::ZERO, 0.3));
    let probe = Probe { name: "p".into(), size: 32, exclude: Some("sphere".into()), ..Default::default() };
    scene.probes.push(probe);
    let mut r = Renderer::new(&scene).unwrap();
    for (f, axis) in AXES.iter().enumerate() {
        let mut cam = Camera::look_at("c", *axis * 0.9, Vec3::ZERO, 1.0);
        if axis.y != 0.0 {
            cam.up = Vec3::Z;
        }
        let (img, _, _) = r.render_hdr(&cam, 33, 33, &RenderOptions::default()).unwrap();
        let got = img.get(16, 16);
        assert!(near(got, WALLS[f], 0.02), "from {axis}: sphere centre {got:?}, want {:?}", WALLS[f]);
    }
}

/// The `min(r, g, b)`-weighted centroid of the pixels within `w` of `c`: where a white marker
/// lies on a background of saturated walls. `None` without any.
fn white_centroid(img: &HdrImage, c: Vec2, w: i32) -> Option<Vec2> {
    let (mut sum, mut at) = (0.0, Vec2::ZERO);
    for y in (c.y as i32 - w).max(0)..(c.y as i32 + w).min(img.height as i32) {
        for x in (c.x as i32 - w).max(0)..(c.x as i32 + w).min(img.width as i32) {
            let p = img.get(x as u32, y as u32);
            let k = p[0].min(p[1]).min(p[2]).max(0.0);
            sum += k;
            at += k * Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        }
    }
    (sum > 1.0).then(|| at / sum)
}

#[test]
fn box_projection_puts_a_floor_mirror_image_where_the_plane_mirror_does() {
    let mut scene = room();
    scene.materials.push(mirror());
    let m = scene.materials.len() - 1;
    scene.meshes.push(square("floor", m, Vec3::new(0.0, -0.5, 0.0), Vec3::Y, 1.0));
    let room_box = Some((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let probe = Probe {
        name: "p".into(),
        size: 128,
        exclude: Some("floor".into()),
        box_extent: room_box,
        ..Default::default()
    };
    scene.probes.push(probe);
    // The +Z wall's marker and its image in the plane y = −0.5.
    let marker = Vec3::from(MARKERS[4].0) * 0.98;
    let image = Vec3::new(marker.x, -1.0 - marker.y, marker.z);
    let cam = Camera::look_at("c", Vec3::new(0.0, 0.2, -0.6), image + Vec3::new(-0.1, 0.1, 0.0), 1.0);
    let n = 129;
    let clip = cam.projection(1.0) * cam.view() * image.extend(1.0);
    let want = Vec2::new((clip.x / clip.w + 1.0) * 0.5, (1.0 - clip.y / clip.w) * 0.5) * n as f32;
    let mut r = Renderer::new(&scene).unwrap();
    let (img, _, _) = r.render_hdr(&cam, n, n, &RenderOptions::default()).unwrap();
    let got = white_centroid(&img, want, 10).expect("the marker's reflection near its mirror image");
    assert!(got.distance(want) <= 1.0, "reflected marker at {got}, plane mirror puts it at {want}");
    // The failing control: the same probe without its box looks up from the probe's centre.
    scene.probes[0].box_extent = None;
    let mut r = Renderer::new(&scene).unwrap();
    let (img, _, _) = r.render_hdr(&cam, n, n, &RenderOptions::default()).unwrap();
    let off = white_centroid(&img, want, 10);
    assert!(off.is_none_or(|p| p.distance(want) > 3.0), "without the box: {off:?} vs {want}");
}

#[test]
fn dynamic_probes_follow_a_moving_object_and_static_ones_do_not() {
    let mut scene = room();
    scene.materials.push(Material { double_sided: true, ..unlit("blocker", [0.5; 3]) });
    let m = scene.materials.len() - 1;
    // Outside the room, hidden by the +Z wall.
    scene.meshes.push(square("blocker", m, Vec3::new(0.0, 0.0, 5.0), Vec3::NEG_Z, 0.3));
    let blocker = scene.meshes.len() - 1;
    let probe = |dynamic, faces_per_frame| Probe { size: 16, dynamic, faces_per_frame, ..Default::default() };
    let on_change = Probe { on_change: true, ..probe(true, 6) };
    scene.probes = vec![probe(false, 6), probe(true, 6), probe(true, 2), on_change];
    let mut r = Renderer::new(&scene).unwrap();
    let cam = Camera::look_at("c", Vec3::new(0.0, 0.0, -0.9), Vec3::ZERO, 1.0);
    let opts = RenderOptions::default();
    let centre = |r: &Renderer, p: usize| r.read_probe_face(p, Specular, 4, 0).unwrap().get(8, 8);
    for p in 0..4 {
        assert!(near(centre(&r, p), WALLS[4], 0.01), "probe {p} before the move");
    }
    // Frames without a change leave an on-change probe alone (nothing to redraw)...
    let before = r.render_hdr(&cam, 8, 8, &opts).unwrap().2.draw_calls;
    let moved = square("blocker", m, Vec3::new(0.0, 0.0, 0.5), Vec3::NEG_Z, 0.3);
    r.update_mesh(blocker, &moved).unwrap();
    let after = r.render_hdr(&cam, 8, 8, &opts).unwrap().2.draw_calls;
    // ...and the frame after a change draws its six faces, every batch (none excluded).
    assert_eq!(after - before, 6 * scene.meshes.len() as u32, "on-change probe's draws");
    assert!(near(centre(&r, 3), [0.5; 3], 0.01), "on-change probe missed the move");
    assert!(near(centre(&r, 0), WALLS[4], 0.01), "static probe changed");
    assert!(near(centre(&r, 1), [0.5; 3], 0.01), "dynamic probe missed the move: {:?}", centre(&r, 1));
    // Two faces a frame: frame 1 drew faces 0, 1, frame 2 (after the move) 2, 3, frame 3 4, 5.
    assert!(near(centre(&r, 2), WALLS[4], 0.01), "time-sliced probe drew face 4 on frame 2");
    let again = r.render_hdr(&cam, 8, 8, &opts).unwrap().2.draw_calls;
    assert!(near(centre(&r, 2), [0.5; 3], 0.01), "time-sliced probe: face 4 on frame 3");
    assert_eq!(again, before, "on-change probe redrawn without a change");
    // A static probe follows on request.
    r.scene().recapture_probe(r.gpu(), 0, &opts);
    assert!(near(centre(&r, 0), [0.5; 3], 0.01), "static probe after recapture");
}

#[test]
fn a_moving_mirror_carries_its_dynamic_probe() {
    let mut scene = room();
    scene.materials.push(mirror());
    let m = scene.materials.len() - 1;
    scene.meshes.push(sphere("ball", m, Vec3::new(0.5, 0.0, 0.0), 0.2));
    let ball = scene.meshes.len() - 1;
    // Half a turn about +Y every 2 s: at t = 2 the ball is at (−0.5, 0, 0).
    scene.motions.push(lumel_scene::Motion {
        mesh: "ball".into(),
        pivot: Vec3::ZERO,
        axis: Vec3::Y,
        period: 4.0,
    });
    let probe = Probe {
        name: "ball".into(),
        position: Vec3::new(0.5, 0.0, 0.0),
        size: 32,
        dynamic: true,
        exclude: Some("ball".into()),
        ..Default::default()
    };
    scene.probes.push(probe);
    let mut r = Renderer::new(&scene).unwrap();
    let cam = Camera::look_at("c", Vec3::new(0.0, 0.0, -0.9), Vec3::new(-0.5, 0.0, 0.0), 0.5);
    let centre = |r: &mut Renderer, t: f32| {
        let opts = RenderOptions { time: t, ..Default::default() };
        r.render_hdr(&cam, 33, 33, &opts).unwrap().0.get(16, 16)
    };
    // t = 0: the ball is elsewhere, the view runs on to the −X wall.
    assert!(near(centre(&mut r, 0.0), WALLS[1], 0.02), "t = 0: {:?}", centre(&mut r, 0.0));
    // t = 2: the ball is in view and mirrors the −Z wall behind the camera, seen from its probe.
    let got = centre(&mut r, 2.0);
    assert!(near(got, WALLS[5], 0.05), "t = 2: the ball shows {got:?}, want the −Z wall {:?}", WALLS[5]);
    let p = r.scene().probes[0].probe.position;
    assert!(p.distance(Vec3::new(-0.5, 0.0, 0.0)) < 1e-3, "the probe stayed at {p}");
    assert_eq!(r.scene().probes[0].probe.exclude, Some(ball), "the ball is its probe's excluded batch");
}

#[test]
fn probes_capture_billboards() {
    let mut scene = room();
    scene.textures.push(lumel_scene::Texture {
        name: "grey".into(),
        width: 1,
        height: 1,
        srgb: false,
        rgba8: vec![128, 128, 128, 255],
    });
    let puff = lumel_scene::BillboardInstance {
        position: Vec3::new(0.0, 0.0, 0.8),
        size: Vec2::splat(0.5),
        rotation: 0.0,
        start: 0.0,
        light: None,
    };
    scene.billboards.push(lumel_scene::BillboardSet {
        name: "puff".into(),
        sheet: scene.textures.len() - 1,
        lit: false,
        instances: vec![puff],
        ..Default::default()
    });
    scene.probes.push(Probe { name: "centre".into(), size: 16, ..Default::default() });
    let r = Renderer::new(&scene).unwrap();
    let face = r.read_probe_face(0, Radiance, 4, 0).unwrap();
    let want = 128.0 / 255.0;
    assert!(near(face.get(8, 8), [want; 3], 0.01), "+Z face centre {:?}: the billboard", face.get(8, 8));
    assert!(near(face.get(1, 1), WALLS[4], 0.01), "+Z face corner {:?}: the wall", face.get(1, 1));
}
