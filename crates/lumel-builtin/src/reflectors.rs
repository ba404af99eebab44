//! The cloister's reflective objects (the paper's figure 20): water in the fountain's basin
//! under an animated normal map, a glossy car in the courtyard with its own static probe, and
//! a chrome ball rolling round the fountain with a dynamic probe that rides with it. The
//! moving balls and the car take their diffuse light from the irradiance probes; a matte stone
//! ball rolls in and out of the south parapet's shadow to show it.
//!
//! Probes: the courtyard's (static, box-projected onto the courtyard's walls, for the water),
//! the car's (static, at its centre) and the ball's (dynamic, two faces a frame).

use super::procedural::fbm;
use super::shapes::MeshBuilder;
use glam::{Mat4, Vec2, Vec3};
use lumel_scene::{Material, Mesh, Motion, Probe, Scene, Texture, TextureRef, UvTransform};
use std::f32::consts::{FRAC_PI_2, FRAC_PI_8};

/// The water's surface, a little below the basin's rim (0.55 m).
pub const WATER_LEVEL: f32 = 0.48;
/// Where the car stands (its footprint's centre) and its half length, half width.
pub const CAR: Vec3 = Vec3::new(-2.9, 0.0, 3.0);
const CAR_HALF: Vec2 = Vec2::new(1.25, 0.62);
/// The ball's radius, metres.
pub const BALL_RADIUS: f32 = 0.3;
/// Radius of the circle the ball rolls on round the fountain, metres.
pub const BALL_ORBIT: f32 = 2.3;
/// The stone ball rolling round the south of the courtyard, in and out of the parapet's
/// shadow (lit by the irradiance probes): the circle's centre, radius, the ball's radius and
/// seconds per turn. At t = 0 it is at the circle's north point, in the sun.
pub const STONE_BALL_PIVOT: Vec3 = Vec3::new(2.6, 0.0, 3.5);
/// See [`STONE_BALL_PIVOT`].
pub const STONE_BALL_ORBIT: f32 = 2.0;
/// See [`STONE_BALL_PIVOT`].
pub const STONE_BALL_RADIUS: f32 = 0.3;
/// See [`STONE_BALL_PIVOT`].
pub const STONE_BALL_PERIOD: f32 = 20.0;

/// Seconds per turn round the fountain.
pub const BALL_PERIOD: f32 = 16.0;

/// Tileable ripples: the gradient of a fractal height field as a tangent-space normal map
/// (linear RGB = n · 0.5 + 0.5).
pub fn water_normals(size: u32) -> Texture {
    let h = |u: f32, v: f32| fbm(u, v, 3, 3, 3, 71) + 0.35 * fbm(u + 0.37, v + 0.11, 7, 5, 2, 913);
    let d = 1.0 / size as f32;
    let slope = |u: f32, v: f32| {
        Vec2::new((h(u + d, v) - h(u - d, v)) / (2.0 * d), (h(u, v + d) - h(u, v - d)) / (2.0 * d))
    };
    let texel = |x: u32, y: u32| ((x as f32 + 0.5) * d, (y as f32 + 0.5) * d);
    // Scaled to an RMS slope of 0.025 (about 1.5°): still water in a basin.
    let n = size * size;
    let ms = (0..n)
        .map(|i| slope(texel(i % size, i / size).0, texel(i % size, i / size).1).length_squared())
        .sum::<f32>();
    let k = 0.025 / (ms / n as f32).sqrt().max(1e-6);
    let mut rgba8 = Vec::with_capacity((n * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let (u, v) = texel(x, y);
            let g = slope(u, v) * k;
            let b = (Vec3::new(-g.x, -g.y, 1.0).normalize() * 0.5 + 0.5) * 255.0;
            rgba8.extend([b.x.round() as u8, b.y.round() as u8, b.z.round() as u8, 255]);
        }
    }
    Texture { name: "water-normals".into(), width: size, height: size, srgb: false, rgba8 }
}

fn plain(name: &str, rgb: [f32; 3], reflectivity: f32, roughness: f32) -> Material {
    Material {
        name: name.into(),
        base_color: Vec3::from(rgb).extend(1.0),
        reflectivity,
        roughness,
        ..Default::default()
    }
}

/// The car: a body with a sloping bonnet and boot, a glass cabin, four tyres.
fn car() -> (MeshBuilder, MeshBuilder, MeshBuilder) {
    let (hx, hz) = (CAR_HALF.x, CAR_HALF.y);
    let c = CAR;
    let p = |x: f32, y: f32, z: f32| c + Vec3::new(x, y, z);
    let mut body = MeshBuilder::default();
    let (sill, belt) = (0.28, 0.78);
    // Side outline (x, y) from the front bumper round to the back, extruded across z.
    let outline = [(-hx, sill), (hx, sill), (hx, 0.62), (hx - 0.15, belt), (-hx + 0.2, belt), (-hx, 0.66)];
    let n = outline.len();
    for side in [-1.0f32, 1.0] {
        let pts: Vec<Vec3> = outline.iter().map(|&(x, y)| p(x, y, side * hz)).collect();
        body.polygon(&pts, Vec3::Z * side);
    }
    for i in 0..n {
        let (a, b) = (outline[i], outline[(i + 1) % n]);
        let quad = [p(a.0, a.1, -hz), p(b.0, b.1, -hz), p(b.0, b.1, hz), p(a.0, a.1, hz)];
        let mid = Vec2::new((a.0 + b.0) * 0.5, (a.1 + b.1) * 0.5 - 0.5);
        body.polygon(&quad, mid.extend(0.0));
    }
    // Cabin: a frustum on the belt line, glass all round, a painted roof.
    let mut glass = MeshBuilder::default();
    let (lo, hi) = ([-0.65, 0.55, hz - 0.04], [-0.45, 0.3, hz - 0.12]);
    let (y0, y1) = (belt, 1.22);
    let bottom = [p(lo[0], y0, -lo[2]), p(lo[1], y0, -lo[2]), p(lo[1], y0, lo[2]), p(lo[0], y0, lo[2])];
    let top = [p(hi[0], y1, -hi[2]), p(hi[1], y1, -hi[2]), p(hi[1], y1, hi[2]), p(hi[0], y1, hi[2])];
    let centre = p(-0.1, (y0 + y1) * 0.5, 0.0);
    for i in 0..4 {
        let j = (i + 1) % 4;
        let quad = [bottom[i], bottom[j], top[j], top[i]];
        let mid = (bottom[i] + bottom[j] + top[i] + top[j]) * 0.25;
        glass.polygon(&quad, mid - centre);
    }
    body.polygon(&top, Vec3::Y);
    // Tyres: short cylinders turned onto the z axis, with their side discs.
    let mut tyre = MeshBuilder::default();
    let r = 0.3;
    tyre.cylinder(Vec3::new(0.0, -0.11, 0.0), r, 0.22, 16, 1);
    tyre.disc(Vec3::new(0.0, 0.11, 0.0), r, 16, FRAC_PI_8, true);
    tyre.disc(Vec3::new(0.0, -0.11, 0.0), r, 16, FRAC_PI_8, false);
    let mut tyres = MeshBuilder::default();
    for (x, z) in [(-0.8, -1.0), (0.8, -1.0), (-0.8, 1.0), (0.8, 1.0)] {
        let m = Mat4::from_translation(p(x, r, z * (hz - 0.06))) * Mat4::from_rotation_x(FRAC_PI_2);
        let mut t = tyre.clone();
        t.positions.iter_mut().for_each(|q| *q = m.transform_point3(*q));
        t.normals.iter_mut().for_each(|q| *q = m.transform_vector3(*q));
        tyres.append(&t);
    }
    (body, glass, tyres)
}

/// A UV sphere (smooth, outward).
fn ball(c: Vec3, r: f32) -> MeshBuilder {
    let (nu, nv) = (32u32, 16u32);
    let mut b = MeshBuilder::default();
    for j in 0..=nv {
        let th = std::f32::consts::PI * j as f32 / nv as f32;
        for i in 0..=nu {
            let ph = std::f32::consts::TAU * i as f32 / nu as f32;
            let n = Vec3::new(th.sin() * ph.cos(), th.cos(), th.sin() * ph.sin());
            b.vertex(c + n * r, n, Vec2::new(i as f32 / nu as f32, j as f32 / nv as f32));
        }
    }
    for j in 0..nv {
        for i in 0..nu {
            let a = j * (nu + 1) + i;
            b.quad([a, a + 1, a + nu + 2, a + nu + 1]);
        }
    }
    b
}

/// Adds the water, the car, the ball, their materials, textures, probes and the ball's motion;
/// `fountain` is the basin's centre, `inner` its inner radius (an octagon, a side facing +x).
pub fn add(scene: &mut Scene, fountain: Vec3, inner: f32, courtyard: (Vec3, Vec3)) {
    let m0 = scene.materials.len();
    let ripples = scene.textures.len();
    scene.textures.push(water_normals(256));
    let water = Material {
        normal_texture: Some(TextureRef {
            texture: ripples,
            tex_coord: 0,
            transform: UvTransform { scale: Vec2::splat(1.0 / 1.2), ..Default::default() },
        }),
        normal_scroll: Some([Vec2::new(0.035, 0.012), Vec2::new(-0.018, 0.03)]),
        // Dark: what water shows is mostly the sky and the arcades it reflects.
        ..plain("water", [0.03, 0.06, 0.06], 0.02, 0.04)
    };
    scene.materials.extend([
        water,
        plain("car_paint", [0.32, 0.02, 0.02], 0.25, 0.12),
        plain("car_glass", [0.01, 0.01, 0.012], 0.5, 0.0),
        plain("tyres", [0.03, 0.03, 0.03], 0.0, 1.0),
        plain("chrome", [0.04, 0.04, 0.04], 0.9, 0.05),
        plain("stone_ball", [0.7, 0.68, 0.62], 0.0, 1.0),
    ]);
    let mut surface = MeshBuilder::default();
    surface.disc(fountain + Vec3::Y * WATER_LEVEL, inner, 8, FRAC_PI_8, true);
    let (body, glass, tyres) = car();
    let orbit_start = fountain + Vec3::new(BALL_ORBIT, BALL_RADIUS, 0.0);
    let stone_start = STONE_BALL_PIVOT + Vec3::new(0.0, STONE_BALL_RADIUS, -STONE_BALL_ORBIT);
    let meshes: [Mesh; 6] = [
        surface.finish("water", m0),
        body.finish("car_body", m0 + 1),
        glass.finish("car_glass", m0 + 2),
        tyres.finish("car_tyres", m0 + 3),
        ball(orbit_start, BALL_RADIUS).finish("ball", m0 + 4),
        ball(stone_start, STONE_BALL_RADIUS).finish("stone_ball", m0 + 5),
    ];
    scene.meshes.extend(meshes);
    let (lo, hi) = courtyard;
    scene.probes.extend([
        Probe {
            name: "courtyard".into(),
            position: fountain + Vec3::Y * 2.0,
            size: 256,
            box_extent: Some((lo, hi)),
            exclude: Some("water".into()),
            ..Default::default()
        },
        Probe {
            name: "car".into(),
            position: CAR + Vec3::Y * 0.7,
            size: 128,
            exclude: Some("car_body".into()),
            ..Default::default()
        },
        Probe {
            name: "ball".into(),
            position: orbit_start,
            size: 128,
            dynamic: true,
            faces_per_frame: 2,
            exclude: Some("ball".into()),
            ..Default::default()
        },
    ]);
    scene.motions.push(Motion { mesh: "ball".into(), pivot: fountain, axis: Vec3::Y, period: BALL_PERIOD });
    let (pivot, period) = (STONE_BALL_PIVOT, STONE_BALL_PERIOD);
    scene.motions.push(Motion { mesh: "stone_ball".into(), pivot, axis: Vec3::Y, period });
    // The car casts its baked shadow but takes its light from the irradiance probes, as a
    // vehicle of a simulator does: no lightmap page of its own.
    scene.probe_lit.extend(["car_body", "car_glass", "car_tyres"].map(String::from));
}
