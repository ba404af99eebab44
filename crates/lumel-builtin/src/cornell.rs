//! `builtin:cornell`: the Cornell Box as published by the Cornell University Program of
//! Computer Graphics (measured vertices in millimetres, here in metres).
//!
//! Handedness: the published data is already right-handed with y up. The camera sits at
//! z = −800 mm looking down +z, so +x points to the viewer's *left*: the red wall (x ≈ 556) is
//! on the left, the green one (x = 0) on the right, as in the photographs. Coordinates are
//! therefore kept as published (flipping z alone would mirror the box). Every face's normal
//! points into the open volume of the box; the blocks' normals point away from the blocks.
//!
//! Departures from the data: the ceiling is cut around the light (four quads) so the light
//! quad, which the data puts in the ceiling plane, does not z-fight with it; each quad whose
//! corners are not coplanar (the red wall) is two flat triangles with their own normals.

use super::shapes::MeshBuilder;
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{Camera, Light, LightKind, Material, Scene};

/// Published reflectance of the white walls, floor, ceiling and blocks, approximated in
/// linear RGB.
pub const WHITE: Vec3 = Vec3::new(0.725, 0.71, 0.68);
/// Published reflectance of the red (left) wall, linear RGB.
pub const RED: Vec3 = Vec3::new(0.63, 0.065, 0.05);
/// Published reflectance of the green (right) wall, linear RGB.
pub const GREEN: Vec3 = Vec3::new(0.14, 0.45, 0.091);

/// Light opening in metres: x 0.213–0.343, z 0.227–0.332, at y = 0.5488.
/// The opening's low corner.
pub const LIGHT_MIN: Vec3 = Vec3::new(0.213, 0.5488, 0.227);
/// The opening's high corner.
pub const LIGHT_MAX: Vec3 = Vec3::new(0.343, 0.5488, 0.332);
/// Area of the opening, m²: 0.130 × 0.105 m.
pub const LIGHT_AREA: f32 = 0.130 * 0.105;

/// Luminance of the light, cd/m² (white). A diffuse panel of 10 000 cd/m² has luminous
/// exitance π·L ≈ 31 400 lm/m², so ≈ 430 lm over the opening, a 40 W-bulb's worth. It
/// gives ≈ 450 lux on the floor below, a well-lit room. (The spectral "17, 12, 4" of
/// path-tracing versions is an orange radiance in other units; we keep the light white.)
pub const LIGHT_LUMINANCE: f32 = 10_000.0;

/// Point lights standing in for the area light, N×N; 0 (the default) keeps the real light:
/// the emissive opening, which the baker samples as an area light.
pub const DEFAULT_GRID: u32 = 0;

/// Points hang this far below the light quad so its own triangles do not shadow them.
pub const GRID_DROP: f32 = 0.001;

/// Published camera: (278, 273, −800) mm looking down +z; 35 mm focal length on a 25 mm
/// film gives a vertical field of view of 2·atan(12.5/35) ≈ 39.3°.
pub const CAMERA_POSITION: Vec3 = Vec3::new(0.278, 0.273, -0.8);

fn mm(p: [f32; 3]) -> Vec3 {
    Vec3::from(p) * 0.001
}

const FLOOR: [[f32; 3]; 4] = [[552.8, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 559.2], [549.6, 0.0, 559.2]];
const BACK: [[f32; 3]; 4] =
    [[549.6, 0.0, 559.2], [0.0, 0.0, 559.2], [0.0, 548.8, 559.2], [556.0, 548.8, 559.2]];
const RIGHT_GREEN: [[f32; 3]; 4] =
    [[0.0, 0.0, 559.2], [0.0, 0.0, 0.0], [0.0, 548.8, 0.0], [0.0, 548.8, 559.2]];
const LEFT_RED: [[f32; 3]; 4] =
    [[552.8, 0.0, 0.0], [549.6, 0.0, 559.2], [556.0, 548.8, 559.2], [556.0, 548.8, 0.0]];
const LIGHT: [[f32; 3]; 4] =
    [[343.0, 548.8, 227.0], [343.0, 548.8, 332.0], [213.0, 548.8, 332.0], [213.0, 548.8, 227.0]];

/// Ceiling (556 × 559.2 at y = 548.8) minus the light opening, as four rectangles.
const CEILING: [[[f32; 3]; 4]; 4] = [
    [[556.0, 548.8, 0.0], [556.0, 548.8, 227.0], [0.0, 548.8, 227.0], [0.0, 548.8, 0.0]],
    [[556.0, 548.8, 332.0], [556.0, 548.8, 559.2], [0.0, 548.8, 559.2], [0.0, 548.8, 332.0]],
    [[556.0, 548.8, 227.0], [556.0, 548.8, 332.0], [343.0, 548.8, 332.0], [343.0, 548.8, 227.0]],
    [[213.0, 548.8, 227.0], [213.0, 548.8, 332.0], [0.0, 548.8, 332.0], [0.0, 548.8, 227.0]],
];

/// Blocks: top, then four sides (the data has no bottoms).
const SHORT_BLOCK: [[[f32; 3]; 4]; 5] = [
    [[130.0, 165.0, 65.0], [82.0, 165.0, 225.0], [240.0, 165.0, 272.0], [290.0, 165.0, 114.0]],
    [[290.0, 0.0, 114.0], [290.0, 165.0, 114.0], [240.0, 165.0, 272.0], [240.0, 0.0, 272.0]],
    [[130.0, 0.0, 65.0], [130.0, 165.0, 65.0], [290.0, 165.0, 114.0], [290.0, 0.0, 114.0]],
    [[82.0, 0.0, 225.0], [82.0, 165.0, 225.0], [130.0, 165.0, 65.0], [130.0, 0.0, 65.0]],
    [[240.0, 0.0, 272.0], [240.0, 165.0, 272.0], [82.0, 165.0, 225.0], [82.0, 0.0, 225.0]],
];
const TALL_BLOCK: [[[f32; 3]; 4]; 5] = [
    [[423.0, 330.0, 247.0], [265.0, 330.0, 296.0], [314.0, 330.0, 456.0], [472.0, 330.0, 406.0]],
    [[423.0, 0.0, 247.0], [423.0, 330.0, 247.0], [472.0, 330.0, 406.0], [472.0, 0.0, 406.0]],
    [[472.0, 0.0, 406.0], [472.0, 330.0, 406.0], [314.0, 330.0, 456.0], [314.0, 0.0, 456.0]],
    [[314.0, 0.0, 456.0], [314.0, 330.0, 456.0], [265.0, 330.0, 296.0], [265.0, 0.0, 296.0]],
    [[265.0, 0.0, 296.0], [265.0, 330.0, 296.0], [423.0, 330.0, 247.0], [423.0, 0.0, 247.0]],
];

/// Centre of the box's volume, the point every wall, floor and ceiling normal faces.
pub const INTERIOR: Vec3 = Vec3::new(0.278, 0.2744, 0.2796);

/// One flat quad, UV 0..1 over its corners; its two triangles share vertices only if they are
/// coplanar. `toward` is a point on the side the face looks at (`away`: the opposite).
fn face(b: &mut MeshBuilder, q: &[[f32; 3]; 4], reference: Vec3, toward: bool) {
    let p = q.map(mm);
    let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
    let centre = (p[0] + p[1] + p[2] + p[3]) / 4.0;
    let side = if toward { reference - centre } else { centre - reference };
    let normal = |i: [usize; 3]| {
        let n = (p[i[1]] - p[i[0]]).cross(p[i[2]] - p[i[0]]).normalize();
        if n.dot(side) < 0.0 {
            -n
        } else {
            n
        }
    };
    let tris = [[0, 1, 2], [0, 2, 3]];
    let [n0, n1] = tris.map(normal);
    if n0.dot(n1) > 1.0 - 1e-7 {
        let v = [0, 1, 2, 3].map(|i| b.vertex(p[i], n0, uv[i]));
        b.quad(v);
    } else {
        for (t, n) in tris.iter().zip([n0, n1]) {
            let v = t.map(|i| b.vertex(p[i], n, uv[i]));
            b.tri(v[0], v[1], v[2]);
        }
    }
}

fn block_centre(block: &[[[f32; 3]; 4]; 5]) -> Vec3 {
    // The top face's centre, dropped to half height.
    let top = block[0].map(mm);
    let c = (top[0] + top[1] + top[2] + top[3]) / 4.0;
    Vec3::new(c.x, c.y / 2.0, c.z)
}

/// The Cornell box; with `n` > 0, an `n`×`n` grid of point lights stands in for its light
/// (the paper's way, before area lights), else the emissive opening is the light.
///
/// The light is a Lambertian emitter of luminance L = [`LIGHT_LUMINANCE`]; a patch of area
/// A/n² emits I(θ) = L·(A/n²)·cosθ, so each point gets the on-axis value I = L·A/n² candela
/// (total L·A ≈ 136.5 cd). Isotropic points keep that intensity at every angle, so they
/// overestimate emission toward grazing directions (the upper walls near the ceiling get
/// too much light, up to 1/cosθ times) compared with the real cosine emitter.
pub fn scene(n: u32) -> Scene {
    let mut meshes = Vec::new();
    let mut add = |name: &str, material: usize, quads: &[[[f32; 3]; 4]], reference: Vec3, toward: bool| {
        let mut b = MeshBuilder::default();
        for q in quads {
            face(&mut b, q, reference, toward);
        }
        meshes.push(b.finish(name, material));
    };
    add("floor", 0, &[FLOOR], INTERIOR, true);
    add("ceiling", 0, &CEILING, INTERIOR, true);
    add("back_wall", 0, &[BACK], INTERIOR, true);
    add("left_wall_red", 1, &[LEFT_RED], INTERIOR, true);
    add("right_wall_green", 2, &[RIGHT_GREEN], INTERIOR, true);
    add("short_block", 0, &SHORT_BLOCK, block_centre(&SHORT_BLOCK), false);
    add("tall_block", 0, &TALL_BLOCK, block_centre(&TALL_BLOCK), false);
    add("light", 3, &[LIGHT], INTERIOR, true);

    let diffuse =
        |name: &str, c: Vec3| Material { name: name.into(), base_color: c.extend(1.0), ..Default::default() };
    let materials = vec![
        diffuse("white", WHITE),
        diffuse("red", RED),
        diffuse("green", GREEN),
        // Black base: an emitter's reflection is negligible next to its emission (and the grid
        // points 1 mm below would light it at ~10⁶ lux).
        Material {
            name: "light".into(),
            base_color: Vec4::new(0.0, 0.0, 0.0, 1.0),
            emissive: Vec3::splat(LIGHT_LUMINANCE),
            ..Default::default()
        },
    ];

    let size = LIGHT_MAX - LIGHT_MIN;
    let intensity = LIGHT_LUMINANCE * LIGHT_AREA / (n * n) as f32;
    let mut lights = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let f = |k: u32| (k as f32 + 0.5) / n as f32;
            lights.push(Light {
                name: format!("light_{i}_{j}"),
                kind: LightKind::Point,
                color: Vec3::ONE,
                intensity,
                range: None,
                position: Vec3::new(
                    LIGHT_MIN.x + size.x * f(i),
                    LIGHT_MIN.y - GRID_DROP,
                    LIGHT_MIN.z + size.z * f(j),
                ),
                direction: -Vec3::Y,
                radius: 0.0,
                ..Default::default()
            });
        }
    }

    let yfov = 2.0 * (12.5f32 / 35.0).atan();
    let mut camera = Camera::look_at("cornell", CAMERA_POSITION, Vec3::new(0.278, 0.273, 0.0), yfov);
    camera.znear = 0.05;
    camera.zfar = 5.0;

    Scene {
        name: "cornell".into(),
        meshes,
        materials,
        textures: Vec::new(),
        lights,
        cameras: vec![camera],
        ..Default::default()
    }
}
