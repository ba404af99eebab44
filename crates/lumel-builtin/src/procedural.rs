//! Procedural textures for the built-in scenes: small deterministic hash, gradient noise and
//! fBm written here (no noise crate), and stone, timber and tile generators built from them.
//!
//! Every texture tiles seamlessly (all noise lattices wrap with the tile) and covers a stated
//! square of metres ([`tile_metres`]); materials scale the scenes' metre UVs by its inverse.
//! Generators work in linear albedo and store sRGB-encoded RGBA8.

use glam::Vec3;
use lumel_scene::Texture;

/// Metres of surface one tile of each texture covers.
pub mod tile_metres {
    /// [`super::sandstone_ashlar`].
    pub const SANDSTONE: f32 = 2.0;
    /// [`super::flagstones`].
    pub const FLAGSTONES: f32 = 3.0;
    /// [`super::limestone`].
    pub const LIMESTONE: f32 = 1.0;
    /// [`super::timber`].
    pub const TIMBER: f32 = 2.0;
    /// [`super::roof_tiles`].
    pub const ROOF_TILES: f32 = 2.0;
}

/// 32-bit integer hash of a lattice point (avalanche mix; no trigonometry, so bit-exact
/// everywhere).
pub fn hash(x: i32, y: i32, seed: u32) -> u32 {
    let mut h = seed.wrapping_mul(0x9e37_79b9) ^ 0x2545_f491;
    h ^= (x as u32).wrapping_mul(0x85eb_ca6b);
    h = h.rotate_left(13).wrapping_mul(0xc2b2_ae35);
    h ^= (y as u32).wrapping_mul(0x27d4_eb2f);
    h ^= h >> 16;
    h = h.wrapping_mul(0x7feb_352d);
    h ^= h >> 15;
    h = h.wrapping_mul(0x846c_a68b);
    h ^ (h >> 16)
}

/// Uniform in [0, 1).
pub fn rand(x: i32, y: i32, seed: u32) -> f32 {
    (hash(x, y, seed) >> 8) as f32 / (1u32 << 24) as f32
}

const GRAD: [(f32, f32); 8] = [
    (1.0, 0.0),
    (0.707_106_77, 0.707_106_77),
    (0.0, 1.0),
    (-0.707_106_77, 0.707_106_77),
    (-1.0, 0.0),
    (-0.707_106_77, -0.707_106_77),
    (0.0, -1.0),
    (0.707_106_77, -0.707_106_77),
];

fn fade(t: f32) -> f32 {
    t * t * t * (t * (t * 6.0 - 15.0) + 10.0)
}

fn lerp(a: f32, b: f32, t: f32) -> f32 {
    a + (b - a) * t
}

/// Hermite step: 0 at `x` ≤ `e0`, 1 at `x` ≥ `e1`, smooth between (as GLSL's).
pub fn smoothstep(e0: f32, e1: f32, x: f32) -> f32 {
    let t = ((x - e0) / (e1 - e0)).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

/// Perlin-style gradient noise in about [−1, 1], repeating every `px` × `py` lattice cells.
pub fn gradient(x: f32, y: f32, px: i32, py: i32, seed: u32) -> f32 {
    let (xf, yf) = (x.floor(), y.floor());
    let (ix, iy) = (xf as i32, yf as i32);
    let (fx, fy) = (x - xf, y - yf);
    let g = |i: i32, j: i32, dx: f32, dy: f32| {
        let h = hash((ix + i).rem_euclid(px), (iy + j).rem_euclid(py), seed);
        let (gx, gy) = GRAD[(h >> 29) as usize];
        gx * dx + gy * dy
    };
    let (u, v) = (fade(fx), fade(fy));
    let a = lerp(g(0, 0, fx, fy), g(1, 0, fx - 1.0, fy), u);
    let b = lerp(g(0, 1, fx, fy - 1.0), g(1, 1, fx - 1.0, fy - 1.0), u);
    std::f32::consts::SQRT_2 * lerp(a, b, v)
}

/// Fractal sum of gradient noise on the unit torus (`u`, `v` in tile units), `fx` × `fy`
/// cycles per tile at the first octave; about [−1, 1].
pub fn fbm(u: f32, v: f32, fx: u32, fy: u32, octaves: u32, seed: u32) -> f32 {
    let (mut sum, mut amp, mut norm) = (0.0, 1.0, 0.0);
    for k in 0..octaves {
        let (px, py) = ((fx << k) as i32, (fy << k) as i32);
        sum += amp * gradient(u * px as f32, v * py as f32, px, py, seed.wrapping_add(k * 101));
        norm += amp;
        amp *= 0.5;
    }
    sum / norm
}

/// A running bond on the unit torus: rows of random heights, each cut into blocks of random
/// lengths at a random offset (ashlar courses, paving rows).
struct Bond {
    /// Row boundaries, 0 … 1.
    rows: Vec<f32>,
    /// Per row: offset and block boundaries, 0 … 1.
    blocks: Vec<(f32, Vec<f32>)>,
}

/// Where a point falls in a [`Bond`].
struct Cell {
    id: i32,
    /// Distance to the nearest joint, tile units.
    joint: f32,
    /// Position relative to the block's centre, tile units.
    local: (f32, f32),
}

impl Bond {
    fn new(rows: usize, height: (f32, f32), length: (f32, f32), seed: u32) -> Self {
        let pick = |i: i32, j: i32, (lo, hi): (f32, f32)| lo + (hi - lo) * rand(i, j, seed);
        let hs: Vec<f32> = (0..rows as i32).map(|r| pick(r, -1, height)).collect();
        let total: f32 = hs.iter().sum();
        let mut edges = vec![0.0];
        for h in &hs {
            edges.push(edges.last().unwrap() + h / total);
        }
        let blocks = (0..rows as i32)
            .map(|r| {
                let mut ls = Vec::new();
                let mut sum = 0.0;
                while sum < 1.0 {
                    let l = pick(r, ls.len() as i32, length);
                    ls.push(l);
                    sum += l;
                }
                let mut cuts = vec![0.0];
                for l in &ls {
                    cuts.push(cuts.last().unwrap() + l / sum);
                }
                (rand(r, 999, seed), cuts)
            })
            .collect();
        Self { rows: edges, blocks }
    }

    fn locate(&self, u: f32, v: f32) -> Cell {
        let v = v.rem_euclid(1.0);
        let r = self.rows.partition_point(|&e| e <= v).clamp(1, self.rows.len() - 1) - 1;
        let (top, bottom) = (self.rows[r], self.rows[r + 1]);
        let (offset, cuts) = &self.blocks[r];
        let x = (u - offset).rem_euclid(1.0);
        let b = cuts.partition_point(|&e| e <= x).clamp(1, cuts.len() - 1) - 1;
        let joint = (x - cuts[b]).min(cuts[b + 1] - x).min(v - top).min(bottom - v);
        let local = (x - 0.5 * (cuts[b] + cuts[b + 1]), v - 0.5 * (top + bottom));
        Cell { id: (r * 64 + b) as i32, joint, local }
    }
}

/// Encodes linear [0, 1] to an sRGB byte.
pub fn srgb_byte(l: f32) -> u8 {
    (lumel_scene::color::linear_to_srgb(l) * 255.0 + 0.5) as u8
}

/// Samples `f(u, v)` (linear albedo) at texel centres into an sRGB texture.
fn bake(name: &str, size: u32, f: impl Fn(f32, f32) -> Vec3) -> Texture {
    let mut rgba8 = Vec::with_capacity((size * size * 4) as usize);
    for y in 0..size {
        for x in 0..size {
            let c = f((x as f32 + 0.5) / size as f32, (y as f32 + 0.5) / size as f32);
            rgba8.extend([srgb_byte(c.x), srgb_byte(c.y), srgb_byte(c.z), 255]);
        }
    }
    Texture { name: name.to_string(), width: size, height: size, srgb: true, rgba8 }
}

/// White noise on a `cells` × `cells` grid (tileable): mineral grains, pits.
pub fn speckle(u: f32, v: f32, cells: u32, seed: u32) -> f32 {
    let c = cells as f32;
    let (x, y) = ((u * c).floor() as i32, (v * c).floor() as i32);
    rand(x.rem_euclid(cells as i32), y.rem_euclid(cells as i32), seed)
}

/// Sandstone ashlar: six courses of 0.28–0.40 m, blocks 0.45–0.95 m, 10–18 mm mortar joints
/// with chipped arrises, per-block tint, stains, dark weathering crusts, bedding strata,
/// grain, pits, dirt along the joints.
pub fn sandstone_ashlar(size: u32) -> Texture {
    const M: f32 = tile_metres::SANDSTONE;
    let bond = Bond::new(6, (0.28, 0.40), (0.45 / M, 0.95 / M), 11);
    bake("sandstone_ashlar", size, |u, v| {
        let wu = 0.004 / M * fbm(u, v, 24, 24, 2, 1);
        let wv = 0.004 / M * fbm(u, v, 24, 24, 2, 2);
        let c = bond.locate(u + wu, v + wv);
        let d = c.joint * M;
        let (r0, r1, r2) = (rand(c.id, 0, 21), rand(c.id, 1, 21), rand(c.id, 2, 21));
        let hue = Vec3::new(0.56, 0.38, 0.21).lerp(Vec3::new(0.47, 0.37, 0.27), r1);
        let stain = fbm(u + r2, v + r0, 3, 3, 5, 31);
        let bedding = fbm(u, v, 2, 36, 4, 51);
        let grain = fbm(u, v, 128, 128, 2, 41);
        let speck = speckle(u, v, 512, 43) - 0.5;
        let mut stone = hue * (0.72 + 0.4 * r0);
        stone *= 1.0 + 0.45 * stain + 0.22 * bedding + 0.2 * grain + 0.16 * speck;
        // Dark gypsum crusts where rain does not wash the stone, patchy across blocks.
        let crust = smoothstep(0.1, 0.45, fbm(u, v, 4, 4, 4, 33) + 0.15 * (r2 - 0.5));
        stone = stone.lerp(Vec3::new(0.20, 0.17, 0.13) * (1.0 + 0.3 * grain), 0.55 * crust);
        if speckle(u, v, 256, 71) > 0.992 {
            stone *= 0.6;
        }
        // Soot and dirt collect along the joints.
        stone *= 0.8 + 0.2 * smoothstep(0.0, 0.04, d);
        // Arrises chipped in places: the joint widens into shadowed hollows.
        let chip = (fbm(u, v, 20, 20, 3, 61) - 0.1).max(0.0);
        let hw = 0.005 + 0.002 * fbm(u, v, 64, 64, 1, 62) + 0.05 * chip;
        let mortar = Vec3::new(0.30, 0.27, 0.22) * (0.85 + 0.3 * speck + 0.2 * grain);
        let hollow = mortar * (0.6 + 0.4 * smoothstep(0.006, 0.0, d - 0.005));
        hollow.lerp(stone, smoothstep(hw, hw + 0.002, d))
    })
}

/// Worn flagstones: five rows of 0.45–0.75 m, stones 0.5–1.1 m, joints warped by a few
/// centimetres so the pavers read as hand-cut; per-stone tone, mottling, grime, polish from
/// feet, spalled edges, a few long cracks.
pub fn flagstones(size: u32) -> Texture {
    const M: f32 = tile_metres::FLAGSTONES;
    let bond = Bond::new(5, (0.45, 0.75), (0.5 / M, 1.1 / M), 7);
    bake("flagstones", size, |u, v| {
        let wu = 0.02 / M * fbm(u, v, 3, 3, 3, 3) + 0.004 / M * fbm(u, v, 30, 30, 2, 4);
        let wv = 0.02 / M * fbm(u, v, 3, 3, 3, 5) + 0.004 / M * fbm(u, v, 30, 30, 2, 6);
        let c = bond.locate(u + wu, v + wv);
        let d = c.joint * M;
        let (r0, r1, r2) = (rand(c.id, 0, 13), rand(c.id, 1, 13), rand(c.id, 2, 13));
        let tint = if r1 < 0.3 {
            Vec3::new(1.12, 1.0, 0.82)
        } else if r1 < 0.55 {
            Vec3::new(0.92, 0.98, 1.05)
        } else {
            Vec3::ONE
        };
        let mottle = fbm(u + r2, v + r0, 6, 6, 5, 17);
        let grain = fbm(u, v, 160, 160, 1, 19);
        let speck = speckle(u, v, 512, 18) - 0.5;
        let mut stone = Vec3::new(0.29, 0.27, 0.235) * tint * (0.65 + 0.5 * r0);
        stone *= 1.0 + 0.4 * mottle + 0.15 * grain + 0.2 * speck;
        let grime = smoothstep(0.0, 0.5, fbm(u, v, 4, 4, 4, 15));
        stone = stone.lerp(Vec3::new(0.10, 0.095, 0.08), 0.5 * grime);
        // Feet polish the middle of the stones; dirt stays at the edges.
        stone *= 0.72 + 0.28 * smoothstep(0.0, 0.07, d) + 0.06 * smoothstep(0.05, 0.25, d);
        if r2 < 0.3 {
            // A jagged crack across the stone near its middle, in a random direction.
            let a = rand(c.id, 3, 13) * std::f32::consts::PI;
            let (x, y) = (c.local.0 * M, c.local.1 * M);
            let off = 0.15 * (rand(c.id, 4, 13) - 0.5);
            let dist = (x * a.cos() + y * a.sin() - off + 0.012 * fbm(u, v, 12, 12, 4, 25)).abs();
            stone *= 0.4 + 0.6 * smoothstep(0.001, 0.004, dist);
        }
        let spall = (fbm(u, v, 16, 16, 3, 24) - 0.12).max(0.0);
        let hw = 0.004 + 0.003 * (0.5 + 0.5 * fbm(u, v, 20, 20, 2, 23)) + 0.05 * spall;
        let joint = Vec3::new(0.06, 0.055, 0.045) * (1.0 + 0.6 * speck);
        joint.lerp(stone, smoothstep(hw, hw + 0.003, d))
    })
}

/// Dressed limestone for columns, arches and the fountain: pale and fine, with soft stains,
/// grey weathering, faint vertical rain streaks and pits.
pub fn limestone(size: u32) -> Texture {
    bake("limestone", size, |u, v| {
        let stain = fbm(u, v, 3, 3, 5, 81);
        let streak = fbm(u, v, 20, 2, 3, 83);
        let grain = fbm(u, v, 64, 64, 2, 85);
        let speck = speckle(u, v, 256, 86) - 0.5;
        let mut c = Vec3::new(0.58, 0.54, 0.46);
        c *= 1.0 + 0.35 * stain + 0.18 * streak + 0.15 * grain + 0.12 * speck;
        let grey = smoothstep(0.05, 0.5, fbm(u, v, 4, 4, 4, 89));
        c = c.lerp(Vec3::new(0.27, 0.27, 0.26) * (1.0 + 0.3 * grain), 0.5 * grey);
        if speckle(u, v, 128, 87) > 0.985 {
            c *= 0.65;
        }
        c
    })
}

/// Oak ceiling boards 0.2 m wide along u, one butt joint per board per tile, grain stretched
/// along the board, dark gaps between boards.
pub fn timber(size: u32) -> Texture {
    const M: f32 = tile_metres::TIMBER;
    const BOARDS: f32 = M / 0.2;
    bake("timber", size, |u, v| {
        let row = (v * BOARDS).floor() as i32;
        let across = (v * BOARDS).fract();
        let seam = rand(row, 0, 91);
        let along = (u - seam).rem_euclid(1.0);
        let id = row * 2 + (along < 0.5) as i32;
        let grain = fbm(u + seam, v, 2, 60, 4, 93 + id as u32);
        let rings = (across * 3.0 + 0.6 * grain + rand(id, 1, 91) * 3.0).fract();
        let ring = smoothstep(0.0, 0.3, rings) * smoothstep(1.0, 0.7, rings);
        let fibre = fbm(u, v, 8, 128, 2, 95);
        let mut c = Vec3::new(0.16, 0.085, 0.04) * (0.7 + 0.6 * rand(id, 2, 91));
        c *= (0.65 + 0.35 * ring) * (1.0 + 0.3 * grain + 0.15 * fibre);
        let half = (along * 2.0).fract();
        let gap = (across.min(1.0 - across) / BOARDS * M).min(half.min(1.0 - half) * M / 2.0);
        c * (0.25 + 0.75 * smoothstep(0.002, 0.005, gap))
    })
}

/// Terracotta barrel tiles: rows 0.25 m down the slope (v), tiles 0.2 m wide (u), half-offset
/// rows, shadow under each overlapping row, per-tile colour, lichen patches.
pub fn roof_tiles(size: u32) -> Texture {
    const M: f32 = tile_metres::ROOF_TILES;
    const ROWS: f32 = M / 0.25;
    const COLS: f32 = M / 0.2;
    bake("roof_tiles", size, |u, v| {
        let row = (v * ROWS).floor() as i32;
        let fy = (v * ROWS).fract();
        let x = u * COLS + 0.5 * (row % 2) as f32;
        let col = (x.floor() as i32).rem_euclid(COLS as i32);
        let fx = x.fract();
        let (r0, r1) = (rand(col, row, 31), rand(col, row, 32));
        let barrel = 1.0 - (2.0 * fx - 1.0).powi(2);
        let mut c = Vec3::new(0.42, 0.14, 0.06).lerp(Vec3::new(0.36, 0.17, 0.09), r1) * (0.75 + 0.4 * r0);
        c *= (0.55 + 0.45 * barrel) * (1.0 + 0.1 * fbm(u, v, 16, 16, 3, 33));
        c *= 0.45 + 0.55 * smoothstep(0.0, 0.18, fy);
        let lichen = smoothstep(0.25, 0.5, fbm(u, v, 6, 6, 4, 35));
        c.lerp(Vec3::new(0.30, 0.29, 0.19) * (0.8 + 0.4 * barrel), lichen * 0.8)
    })
}
