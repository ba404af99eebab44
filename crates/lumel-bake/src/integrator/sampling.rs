//! Sample generation: a counter-based hash per (texel, pass, dimension), so every texel's
//! samples are fixed whatever the thread or tile order; correlated multi-jittered points in
//! each 2D dimension, Kensler's hashed permutation decorrelating the dimensions; and the
//! warps from the unit square onto hemispheres, cones, disks and triangles.

use glam::{Vec2, Vec3};

/// SplitMix64 finaliser.
pub fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The samples of one texel in one pass.
#[derive(Clone, Copy, Debug)]
pub struct TexelSampler {
    seed: u64,
}

impl TexelSampler {
    pub fn new(page: u32, x: u32, y: u32, pass: u32) -> Self {
        Self { seed: mix(mix(((page as u64) << 40) ^ ((y as u64) << 20) ^ x as u64) ^ pass as u64) }
    }

    fn hash(&self, a: u64, b: u64) -> u64 {
        mix(self.seed ^ mix(a.wrapping_mul(0x632B_E59B_D9B4_E019) ^ b))
    }

    /// Sample `i` of `n` in 2D dimension `dim`: correlated multi-jittered (Kensler 2013), so
    /// the n points are stratified in both 1D projections and in an m × ⌈n/m⌉ grid.
    pub fn get2(&self, dim: u32, i: u32, n: u32) -> Vec2 {
        self.dimension(dim, n).get(i)
    }

    /// A uniform number in [0, 1) for sample `i` in 1D dimension `dim`, stratified over `n`.
    pub fn get1(&self, dim: u32, i: u32, n: u32) -> f32 {
        self.get2(dim, i, n).x
    }

    /// What [`get2`](Self::get2) derives from `dim` and `n` alone, for a loop over samples.
    pub fn dimension(&self, dim: u32, n: u32) -> Dimension {
        let n = n.max(1);
        let p = (self.hash(dim as u64, u64::MAX) & 0xFFFF_FFFF) as u32;
        let m = ((n as f32).sqrt() as u32).max(1);
        Dimension {
            sampler: *self,
            dim,
            n,
            m,
            rows: n.div_ceil(m),
            permutations: [
                p.wrapping_mul(0x5163_3e2d),
                p.wrapping_mul(0x68bc_21eb),
                p.wrapping_mul(0x02e5_be93),
            ],
        }
    }
}

/// One 2D dimension of a texel's samples at a sample count: [`TexelSampler::get2`] with what
/// depends only on (dimension, count) worked out once.
#[derive(Clone, Copy, Debug)]
pub struct Dimension {
    sampler: TexelSampler,
    dim: u32,
    n: u32,
    m: u32,
    rows: u32,
    permutations: [u32; 3],
}

impl Dimension {
    /// Sample `i` (of the count, repeating past it with fresh jitter).
    pub fn get(&self, i: u32) -> Vec2 {
        let (n, m, rows, p) = (self.n, self.m, self.rows, &self.permutations);
        let s = permute(i % n, n, p[0]);
        let sx = permute(s % m, m, p[1]);
        let sy = permute(s / m, rows, p[2]);
        let h = self.sampler.hash(self.dim as u64, i as u64);
        let jx = (h & 0xFF_FFFF) as f32 / (1 << 24) as f32;
        let jy = ((h >> 24) & 0xFF_FFFF) as f32 / (1 << 24) as f32;
        let x = (sx as f32 + (sy as f32 + jx) / rows as f32) / m as f32;
        let y = (s as f32 + jy) / n as f32;
        Vec2::new(x, y).min(Vec2::splat(0.999_999_9))
    }
}

/// Kensler's hashed permutation of [0, l) ("Correlated Multi-Jittered Sampling", 2013).
pub fn permute(mut i: u32, l: u32, p: u32) -> u32 {
    if l <= 1 {
        return 0;
    }
    let mut w = l - 1;
    w |= w >> 1;
    w |= w >> 2;
    w |= w >> 4;
    w |= w >> 8;
    w |= w >> 16;
    loop {
        i ^= p;
        i = i.wrapping_mul(0xe170_893d);
        i ^= p >> 16;
        i ^= (i & w) >> 4;
        i ^= p >> 8;
        i = i.wrapping_mul(0x0929_eb3f);
        i ^= p >> 23;
        i ^= (i & w) >> 1;
        i = i.wrapping_mul(1 | (p >> 27));
        i = i.wrapping_mul(0x6935_fa69);
        i ^= (i & w) >> 11;
        i = i.wrapping_mul(0x74dc_b303);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0x9e50_1cc3);
        i ^= (i & w) >> 2;
        i = i.wrapping_mul(0xc860_a3df);
        i &= w;
        i ^= i >> 5;
        if i < l {
            break;
        }
    }
    (i.wrapping_add(p)) % l
}

/// A right-handed orthonormal basis (t, b) completing unit `n` (Duff et al. 2017).
pub fn basis(n: Vec3) -> (Vec3, Vec3) {
    let s = 1f32.copysign(n.z);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x), Vec3::new(b, s + n.y * n.y * a, -n.y))
}

/// Shirley–Chiu concentric map of the square onto the unit disk.
pub fn concentric_disk(u: Vec2) -> Vec2 {
    let o = 2.0 * u - Vec2::ONE;
    if o == Vec2::ZERO {
        return Vec2::ZERO;
    }
    let (r, theta) = if o.x.abs() > o.y.abs() {
        (o.x, std::f32::consts::FRAC_PI_4 * (o.y / o.x))
    } else {
        (o.y, std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (o.x / o.y))
    };
    Vec2::new(theta.cos(), theta.sin()) * r
}

/// Cosine-weighted direction about unit `n` (pdf cos θ / π).
pub fn cosine_hemisphere(n: Vec3, u: Vec2) -> Vec3 {
    let d = concentric_disk(u);
    let z = (1.0 - d.length_squared()).max(0.0).sqrt();
    let (t, b) = basis(n);
    (t * d.x + b * d.y + n * z).normalize()
}

/// Uniform direction in the cone of half-angle acos(`cos_max`) about unit `axis`.
pub fn uniform_cone(axis: Vec3, cos_max: f32, u: Vec2) -> Vec3 {
    let cos = 1.0 - u.x * (1.0 - cos_max);
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let phi = std::f32::consts::TAU * u.y;
    let (t, b) = basis(axis);
    (t * (sin * phi.cos()) + b * (sin * phi.sin()) + axis * cos).normalize()
}

/// Uniform barycentrics over a triangle (Heitz's low-distortion square-to-triangle map).
pub fn uniform_triangle(u: Vec2) -> [f32; 3] {
    let (b0, b1) = if u.y > u.x {
        let b0 = u.x / 2.0;
        (b0, u.y - b0)
    } else {
        let b1 = u.y / 2.0;
        (u.x - b1, b1)
    };
    [b0, b1, 1.0 - b0 - b1]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permute_is_a_bijection() {
        for l in [1, 2, 3, 7, 16, 33, 100] {
            let mut seen = vec![false; l as usize];
            for i in 0..l {
                seen[permute(i, l, 0x1234_5678) as usize] = true;
            }
            assert!(seen.iter().all(|&s| s), "l = {l}");
        }
    }

    #[test]
    fn samples_are_one_per_row_column_and_cell() {
        let s = TexelSampler::new(0, 3, 4, 1);
        let n = 16;
        let (mut rows, mut cols, mut cells) = (vec![0; n], vec![0; n], vec![0; n]);
        for i in 0..n as u32 {
            let p = s.get2(5, i, n as u32);
            let q = p * n as f32;
            cols[q.x as usize] += 1;
            rows[q.y as usize] += 1;
            cells[(p.y * 4.0) as usize * 4 + (p.x * 4.0) as usize] += 1;
        }
        assert!(rows.iter().chain(&cols).chain(&cells).all(|&c| c == 1));
    }

    #[test]
    fn cosine_directions_have_mean_cosine_two_thirds() {
        let s = TexelSampler::new(1, 2, 3, 0);
        let n = Vec3::new(0.3, -0.5, 0.8).normalize();
        let m = 4096;
        let mean: f32 = (0..m).map(|i| cosine_hemisphere(n, s.get2(0, i, m)).dot(n)).sum::<f32>() / m as f32;
        assert!((mean - 2.0 / 3.0).abs() < 2e-3, "{mean}");
    }
}
