//! `builtin:city-N`: a procedural city for scale tests. The same streets and buildings at every
//! size; N (`10k`, `1m`, `10m`, or a plain count) only sets how finely faces are tessellated,
//! so at a fixed texel size the lightmap texels stay the same while the triangles grow.
//!
//! 8 × 8 blocks of 3 × 3 buildings (some with a set-back upper tier) on ground tiles, one per
//! block (a 2 mm gap between tiles keeps each its own chart). Six materials: asphalt, roofs and
//! four facades, each building's picked by a hash of its plot. Lit by a low sun and a blue sky.

use super::shapes::{Faces, MeshBuilder};
use glam::{Vec3, Vec4};
use lumel_scene::{Camera, Light, LightKind, Material, Scene, Sky};

/// Blocks per side.
pub const BLOCKS: u32 = 8;
/// Buildings per block side.
pub const PLOTS: u32 = 3;
/// Block pitch (block + street), metres.
pub const PITCH: f32 = 60.0;
/// Plot side, metres.
pub const PLOT: f32 = 16.0;
/// Triangles of `builtin:city` without a size.
pub const DEFAULT_TRIANGLES: u64 = 1_000_000;
/// The largest size accepted (about 2.5 GB of mesh data).
pub const MAX_TRIANGLES: u64 = 100_000_000;

const GAP: f32 = 0.002;
const ASPHALT: usize = 0;
const ROOF: usize = 1;
const FACADES: usize = 4;

/// The triangle count `city-SIZE` asks for: `10k`, `2.5m`, `10m`, `123456`; `None` when SIZE
/// is not one.
pub fn parse_size(size: &str) -> Option<u64> {
    let (digits, scale) = match size.as_bytes().last()? {
        b'k' | b'K' => (&size[..size.len() - 1], 1e3),
        b'm' | b'M' => (&size[..size.len() - 1], 1e6),
        _ => (size, 1.0),
    };
    let n: f64 = digits.parse().ok()?;
    let n = (n * scale).round();
    (n.is_finite() && n >= 1.0 && n <= MAX_TRIANGLES as f64).then_some(n as u64)
}

/// Integer hash of a plot (splitmix-style), for deterministic variety.
fn hash(a: u32, b: u32, salt: u32) -> u32 {
    let mut h = (a as u64) << 32 | (b as u64) ^ ((salt as u64) << 48);
    h = (h ^ (h >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    h = (h ^ (h >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (h ^ (h >> 31)) as u32
}

fn unit(a: u32, b: u32, salt: u32) -> f32 {
    (hash(a, b, salt) >> 8) as f32 / (1u32 << 24) as f32
}

/// A box to emit: corners, faces, material.
struct Part {
    lo: Vec3,
    hi: Vec3,
    faces: Faces,
    material: usize,
}

/// Every box of block (bx, bz): its ground tile, then its buildings (sides, then roofs).
fn block_parts(bx: u32, bz: u32) -> Vec<Part> {
    let origin = Vec3::new(bx as f32 * PITCH, 0.0, bz as f32 * PITCH);
    let mut parts = vec![Part {
        lo: origin + Vec3::new(GAP, -0.1, GAP),
        hi: origin + Vec3::new(PITCH - GAP, 0.0, PITCH - GAP),
        faces: Faces::PY,
        material: ASPHALT,
    }];
    let street = (PITCH - PLOTS as f32 * PLOT) / 2.0;
    for pz in 0..PLOTS {
        for px in 0..PLOTS {
            let (gx, gz) = (bx * PLOTS + px, bz * PLOTS + pz);
            let facade = 2 + (hash(gx, gz, 1) % FACADES as u32) as usize;
            let inset = 1.0 + 2.0 * unit(gx, gz, 2);
            let height = 8.0 + 52.0 * unit(gx, gz, 3).powi(2);
            let lo =
                origin + Vec3::new(street + px as f32 * PLOT + inset, 0.0, street + pz as f32 * PLOT + inset);
            let hi = lo + Vec3::new(PLOT - 2.0 * inset, height, PLOT - 2.0 * inset);
            let mut boxes = vec![(lo, hi)];
            if hash(gx, gz, 4).is_multiple_of(2) {
                let step = 0.2 * (hi.x - lo.x);
                let top = hi.y + 4.0 + 20.0 * unit(gx, gz, 5);
                boxes.push((
                    Vec3::new(lo.x + step, hi.y, lo.z + step),
                    Vec3::new(hi.x - step, top, hi.z - step),
                ));
            }
            for (lo, hi) in boxes {
                parts.push(Part { lo, hi, faces: Faces::SIDES, material: facade });
                parts.push(Part { lo, hi, faces: Faces::PY, material: ROOF });
            }
        }
    }
    parts
}

/// Sides (u, v lengths) of the faces of a part.
fn faces_of(p: &Part) -> Vec<(f32, f32)> {
    let d = p.hi - p.lo;
    let all = [(Faces::NX, d.y, d.z), (Faces::PX, d.y, d.z), (Faces::NY, d.x, d.z), (Faces::PY, d.x, d.z)];
    let all = all.into_iter().chain([(Faces::NZ, d.x, d.y), (Faces::PZ, d.x, d.y)]);
    all.filter(|(f, _, _)| p.faces.0 & f.0 != 0).map(|(_, u, v)| (u, v)).collect()
}

/// Triangles `MeshBuilder::rect` makes of every face at cell size `cell`.
fn triangle_count(parts: &[Vec<Part>], cell: f32) -> u64 {
    let cells = |l: f32| (l / cell).ceil().max(1.0) as u64;
    parts.iter().flatten().flat_map(faces_of).map(|(u, v)| 2 * cells(u) * cells(v)).sum()
}

/// The cell size whose tessellation comes closest to `target` triangles, at least it.
fn cell_for(parts: &[Vec<Part>], target: u64) -> f32 {
    let (mut fine, mut coarse) = (1e-3f32, 2.0 * PITCH);
    if triangle_count(parts, coarse) >= target {
        return coarse;
    }
    for _ in 0..60 {
        let mid = (fine * coarse).sqrt();
        if triangle_count(parts, mid) >= target {
            fine = mid;
        } else {
            coarse = mid;
        }
    }
    fine
}

/// The city tessellated to about `triangles` triangles (at least that many).
pub fn scene(triangles: u64) -> Scene {
    let blocks: Vec<Vec<Part>> = (0..BLOCKS * BLOCKS).map(|i| block_parts(i % BLOCKS, i / BLOCKS)).collect();
    let cell = cell_for(&blocks, triangles);
    let mut meshes = Vec::new();
    for (i, parts) in blocks.iter().enumerate() {
        for (material, name) in NAMES.iter().enumerate() {
            let mut b = MeshBuilder::default();
            for p in parts.iter().filter(|p| p.material == material) {
                b.cuboid(p.lo, p.hi, p.faces, cell);
            }
            if b.triangles() > 0 {
                meshes.push(b.finish(&format!("block{i}_{name}"), material));
            }
        }
    }
    let materials = NAMES
        .iter()
        .zip(COLOURS)
        .map(|(name, c)| Material { name: (*name).into(), base_color: Vec4::from(c), ..Default::default() })
        .collect();
    let (el, az) = (25f32.to_radians(), 35f32.to_radians());
    let sun = Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        color: Vec3::new(1.0, 0.9, 0.75),
        intensity: 20_000.0,
        range: None,
        position: Vec3::ZERO,
        direction: Vec3::new(-az.sin() * el.cos(), -el.sin(), -az.cos() * el.cos()).normalize(),
        radius: 0.0,
        ..Default::default()
    };
    let side = BLOCKS as f32 * PITCH;
    let mut cameras = vec![
        Camera::look_at(
            "overview",
            Vec3::new(-0.15, 0.35, -0.15) * side,
            Vec3::new(0.5, 0.0, 0.5) * side,
            0.9,
        ),
        Camera::look_at("street", Vec3::new(1.5, 1.7, 4.0), Vec3::new(1.5, 8.0, 0.3 * side), 1.0),
    ];
    for c in &mut cameras {
        c.znear = 0.5;
        c.zfar = 3.0 * side;
    }
    Scene {
        name: format!("city-{triangles}"),
        meshes,
        materials,
        lights: vec![sun],
        cameras,
        sky: Some(Sky::Uniform(Vec3::new(900.0, 1100.0, 1500.0))),
        ..Default::default()
    }
}

const NAMES: [&str; 6] = ["asphalt", "roof", "brick", "concrete", "sandstone", "slate"];
const COLOURS: [[f32; 4]; 6] = [
    [0.12, 0.12, 0.13, 1.0],
    [0.35, 0.30, 0.28, 1.0],
    [0.45, 0.20, 0.14, 1.0],
    [0.55, 0.55, 0.52, 1.0],
    [0.62, 0.50, 0.34, 1.0],
    [0.25, 0.28, 0.32, 1.0],
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse() {
        assert_eq!(parse_size("10k"), Some(10_000));
        assert_eq!(parse_size("10m"), Some(10_000_000));
        assert_eq!(parse_size("2.5M"), Some(2_500_000));
        assert_eq!(parse_size("1234"), Some(1234));
        assert_eq!(parse_size("0"), None);
        assert_eq!(parse_size("ten"), None);
        assert_eq!(parse_size("1000m"), None);
    }
}
