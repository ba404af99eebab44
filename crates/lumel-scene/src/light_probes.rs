//! Irradiance light probes: baked light for what a lightmap cannot light (moving meshes,
//! billboards, materials without a page).
//!
//! Where probes go ([`ProbeVolume`], [`ProbePoint`]) comes from the file or the defaults; what
//! they hold once baked is [`LightProbes`]:
//!
//! - **Irradiance** as L2 real spherical harmonics, 9 RGB coefficients per probe, in the
//!   orthonormal basis of Ramamoorthi & Hanrahan (2001) without the Condon–Shortley phase, over
//!   world axes, in the order l²+l+m: `Y00, Y1-1 (y), Y10 (z), Y11 (x), Y2-2 (xy), Y2-1 (yz),
//!   Y20 (3z²−1), Y21 (xz), Y22 (x²−y²)` ([`sh_basis`]). The coefficients are of **irradiance**:
//!   the radiance projection already convolved with the clamped cosine (Â₀ = π, Â₁ = 2π/3,
//!   Â₂ = π/4), so E(n) = Σ cᵢ·Yᵢ(n) in lux ([`LightProbes::irradiance`]) and a Lambertian surface
//!   of albedo ρ shows ρ·E/π, as under a lightmap.
//! - **Visibility** as in DDGI (Majercik et al. 2019): per probe an octahedral map of
//!   `resolution²` texels ([`octahedral_encode`]), each the mean and mean square distance to
//!   the nearest surface round that direction. The runtime trusts a probe for a point only as
//!   far as a Chebyshev test on those says the point is in the open ([`LightProbes::sample`]).
//! - **Validity**: a probe inside geometry (most of its rays meet back faces) is moved out
//!   when it can be, and otherwise marked invalid; the runtime never reads it.
//!
//! A grid's probes sit at the centres of its cells (the box cut into `counts` cells per axis),
//! x fastest, then y, then z: the layout of Bevy's irradiance volumes, whose voxels fill the
//! box the same way.

use glam::{UVec3, Vec2, Vec3};

/// A box the bake fills with a regular grid of probes.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeVolume {
    /// The volume's name (its glTF node's, or the manifest's).
    pub name: String,
    /// Least corner, world space (metres).
    pub min: Vec3,
    /// Greatest corner.
    pub max: Vec3,
    /// Distance between neighbouring probes (metres); `None`: the bake's default.
    pub spacing: Option<f32>,
}

/// A probe placed by hand.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbePoint {
    /// The probe's name (its glTF node's).
    pub name: String,
    /// World position (metres).
    pub position: Vec3,
}

/// One baked probe.
#[derive(Clone, Debug, PartialEq)]
pub struct LightProbe {
    /// Where it was baked: its grid point or hand-placed position, moved out of geometry when
    /// it fell inside.
    pub position: Vec3,
    /// Irradiance SH coefficients (lux), see the module doc.
    pub sh: [Vec3; 9],
    /// False for a probe inside geometry that could not be moved out: never read.
    pub valid: bool,
}

/// A baked grid: [`ProbeVolume`]'s box cut into `counts` cells with a probe at each centre.
#[derive(Clone, Debug, PartialEq)]
pub struct ProbeGrid {
    /// The volume's name.
    pub name: String,
    /// Least corner.
    pub min: Vec3,
    /// Greatest corner.
    pub max: Vec3,
    /// Cells (probes) along x, y, z; each at least 1.
    pub counts: UVec3,
    /// Index of its first probe in [`LightProbes::probes`].
    pub first: usize,
}

impl ProbeGrid {
    /// Size of one cell (the spacing of the probes) per axis.
    pub fn cell(&self) -> Vec3 {
        (self.max - self.min) / self.counts.as_vec3()
    }

    /// The grid point (x, y, z): its cell's centre.
    pub fn point(&self, c: UVec3) -> Vec3 {
        self.min + (c.as_vec3() + 0.5) * self.cell()
    }

    /// Probes in the grid.
    pub fn len(&self) -> usize {
        (self.counts.x * self.counts.y * self.counts.z) as usize
    }

    /// Whether the grid has no probe (never, for a baked one).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Index in [`LightProbes::probes`] of grid point `c`.
    pub fn index(&self, c: UVec3) -> usize {
        self.first + (c.x + self.counts.x * (c.y + self.counts.y * c.z)) as usize
    }

    /// Whether `p` lies in the box.
    pub fn contains(&self, p: Vec3) -> bool {
        p.cmpge(self.min).all() && p.cmple(self.max).all()
    }
}

/// The baked probes of a scene: grids first (each's probes contiguous), then hand-placed ones.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LightProbes {
    /// The grids.
    pub grids: Vec<ProbeGrid>,
    /// Every probe: those of the grids in grid order, then the hand-placed ones.
    pub probes: Vec<LightProbe>,
    /// Index of the first hand-placed probe (`probes.len()` when there is none).
    pub first_point: usize,
    /// Side of each probe's octahedral visibility map, in texels.
    pub resolution: u32,
    /// Per probe, `resolution²` texels (row by row) of (mean, mean square) distance, metres.
    pub visibility: Vec<[f32; 2]>,
}

/// Real SH basis functions of band 0–2 at unit `d`, in the order of the module doc.
pub fn sh_basis(d: Vec3) -> [f32; 9] {
    let Vec3 { x, y, z } = d;
    [
        0.282_094_8,
        0.488_602_5 * y,
        0.488_602_5 * z,
        0.488_602_5 * x,
        1.092_548_4 * x * y,
        1.092_548_4 * y * z,
        0.315_391_57 * (3.0 * z * z - 1.0),
        1.092_548_4 * x * z,
        0.546_274_2 * (x * x - y * y),
    ]
}

/// The clamped-cosine convolution of band l (Â₀ = π, Â₁ = 2π/3, Â₂ = π/4) for each of the nine
/// coefficients: radiance coefficients times these are irradiance coefficients.
pub const SH_COSINE: [f32; 9] = {
    let (a0, a1, a2) = (std::f32::consts::PI, std::f32::consts::TAU / 3.0, std::f32::consts::FRAC_PI_4);
    [a0, a1, a1, a1, a2, a2, a2, a2, a2]
};

/// Irradiance for unit normal `n` from irradiance coefficients `sh`, clamped at 0 (an L2
/// series rings below zero behind a strong single light).
pub fn sh_irradiance(sh: &[Vec3; 9], n: Vec3) -> Vec3 {
    let y = sh_basis(n);
    sh.iter().zip(y).map(|(c, y)| *c * y).sum::<Vec3>().max(Vec3::ZERO)
}

/// Unit direction `d` onto the octahedron unfolded to [−1, 1]² (Cigolle et al. 2014).
pub fn octahedral_encode(d: Vec3) -> Vec2 {
    let p = Vec2::new(d.x, d.y) / (d.x.abs() + d.y.abs() + d.z.abs()).max(1e-20);
    if d.z >= 0.0 {
        p
    } else {
        (Vec2::ONE - Vec2::new(p.y.abs(), p.x.abs())) * Vec2::new(sign(p.x), sign(p.y))
    }
}

/// The unit direction of point `e` of [−1, 1]² ([`octahedral_encode`]'s inverse).
pub fn octahedral_decode(e: Vec2) -> Vec3 {
    let mut v = Vec3::new(e.x, e.y, 1.0 - e.x.abs() - e.y.abs());
    if v.z < 0.0 {
        let xy = (Vec2::ONE - Vec2::new(v.y.abs(), v.x.abs())) * Vec2::new(sign(v.x), sign(v.y));
        (v.x, v.y) = (xy.x, xy.y);
    }
    v.normalize()
}

fn sign(x: f32) -> f32 {
    if x >= 0.0 {
        1.0
    } else {
        -1.0
    }
}

/// Texel of a `resolution`² octahedral map that unit direction `d` falls in (row-major index).
pub fn octahedral_texel(d: Vec3, resolution: u32) -> usize {
    let r = resolution as f32;
    let uv = (octahedral_encode(d) * 0.5 + 0.5) * r;
    let x = (uv.x as u32).min(resolution - 1);
    let y = (uv.y as u32).min(resolution - 1);
    (y * resolution + x) as usize
}

/// The direction at the centre of texel `i` of a `resolution`² octahedral map.
pub fn octahedral_texel_direction(i: usize, resolution: u32) -> Vec3 {
    let r = resolution as f32;
    let (x, y) = ((i as u32 % resolution) as f32, (i as u32 / resolution) as f32);
    octahedral_decode(Vec2::new((x + 0.5) / r, (y + 0.5) / r) * 2.0 - 1.0)
}

/// How far along the normal (as a fraction of the smallest cell side) the point a probe is
/// tested against is lifted off its surface: keeps a surface from shadowing itself.
pub const NORMAL_BIAS: f32 = 0.1;

impl LightProbes {
    /// Irradiance of probe `i` for unit normal `n` (lux).
    pub fn irradiance(&self, i: usize, n: Vec3) -> Vec3 {
        sh_irradiance(&self.probes[i].sh, n)
    }

    /// (mean, mean square) distance from probe `i` towards unit `d`.
    pub fn distance(&self, i: usize, d: Vec3) -> [f32; 2] {
        let r = self.resolution.max(1);
        let texels = (r * r) as usize;
        self.visibility.get(i * texels + octahedral_texel(d, r)).copied().unwrap_or([f32::MAX, 0.0])
    }

    /// How much probe `i` is trusted for the point `p` with unit normal `n` (0 when invalid):
    /// DDGI's smooth back-face term times the Chebyshev bound that the point (lifted by
    /// `bias` along `n`) is in the open as seen from the probe, cubed; weights under 0.2 crushed.
    pub fn weight(&self, i: usize, p: Vec3, n: Vec3, bias: f32) -> f32 {
        let probe = &self.probes[i];
        if !probe.valid {
            return 0.0;
        }
        let to = probe.position - p;
        let dir = to.normalize_or_zero();
        let mut w = ((dir.dot(n) + 1.0) * 0.5).powi(2) + 0.2;
        let lifted = probe.position - (p + n * bias);
        let d = lifted.length();
        let [mean, mean2] = self.distance(i, -lifted.normalize_or(Vec3::Y));
        if d > mean {
            let variance = (mean2 - mean * mean).abs();
            let cheb = variance / (variance + (d - mean).powi(2)).max(1e-12);
            w *= cheb.powi(3);
        }
        if w < 0.2 {
            w *= w * w / 0.04;
        }
        w
    }

    /// The irradiance the runtime gives a point `p` with unit normal `n` (lux): in the first
    /// grid holding `p` (or the nearest), the 8 probes round it weighted trilinearly and by
    /// [`LightProbes::weight`]; outside every grid, the hand-placed probes by inverse square
    /// distance and weight. `None` without probes to read.
    pub fn sample(&self, p: Vec3, n: Vec3) -> Option<Vec3> {
        let grid = self.grids.iter().find(|g| g.contains(p)).or_else(|| {
            self.grids.iter().min_by(|a, b| {
                let d = |g: &ProbeGrid| p.clamp(g.min, g.max).distance_squared(p);
                d(a).total_cmp(&d(b))
            })
        });
        match grid {
            Some(g) if self.first_point == self.probes.len() || g.contains(p) => self.sample_grid(g, p, n),
            _ => self.sample_points(p, n),
        }
    }

    fn sample_grid(&self, g: &ProbeGrid, p: Vec3, n: Vec3) -> Option<Vec3> {
        let cell = g.cell();
        let bias = NORMAL_BIAS * cell.min_element();
        let max = g.counts.as_vec3() - 1.0;
        let f = ((p - g.min) / cell - 0.5).clamp(Vec3::ZERO, max);
        let base = f.floor().min(max).as_uvec3();
        let alpha = f - base.as_vec3();
        let (mut sum, mut total, mut plain, mut plain_total) = (Vec3::ZERO, 0.0, Vec3::ZERO, 0.0);
        for k in 0..8u32 {
            let offset = UVec3::new(k & 1, (k >> 1) & 1, (k >> 2) & 1);
            let c = (base + offset).min(g.counts - 1);
            let t = Vec3::select(offset.cmpeq(UVec3::ONE), alpha, 1.0 - alpha);
            let trilinear = t.x * t.y * t.z;
            let i = g.index(c);
            if !self.probes[i].valid || trilinear <= 0.0 {
                continue;
            }
            let e = self.irradiance(i, n);
            let w = trilinear * self.weight(i, p, n, bias);
            (sum, total) = (sum + e * w, total + w);
            (plain, plain_total) = (plain + e * trilinear, plain_total + trilinear);
        }
        if total > 1e-6 {
            Some(sum / total)
        } else {
            // Every probe round it says the point is walled off: plain trilinear, not black.
            (plain_total > 0.0).then(|| plain / plain_total)
        }
    }

    fn sample_points(&self, p: Vec3, n: Vec3) -> Option<Vec3> {
        let (mut sum, mut total) = (Vec3::ZERO, 0.0);
        for i in self.first_point..self.probes.len() {
            let d2 = self.probes[i].position.distance_squared(p).max(1e-4);
            let w = self.weight(i, p, n, 0.0) / d2;
            (sum, total) = (sum + self.irradiance(i, n) * w, total + w);
        }
        (total > 0.0).then(|| sum / total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octahedral_round_trip_and_texels() {
        for d in [
            Vec3::X,
            Vec3::NEG_Y,
            Vec3::new(0.3, -0.5, -0.8).normalize(),
            Vec3::new(-1.0, 2.0, 0.5).normalize(),
        ] {
            assert!(octahedral_decode(octahedral_encode(d)).distance(d) < 1e-5, "{d}");
        }
        for i in 0..64 {
            assert_eq!(octahedral_texel(octahedral_texel_direction(i, 8), 8), i);
        }
    }

    #[test]
    fn a_constant_radiance_gives_pi_l_everywhere() {
        // L = 1 everywhere: only L00 = 4π·Y00, irradiance coefficient π·L00.
        let mut sh = [Vec3::ZERO; 9];
        sh[0] = Vec3::splat(std::f32::consts::PI * 4.0 * std::f32::consts::PI * 0.282_094_8);
        for n in [Vec3::X, Vec3::NEG_Z, Vec3::new(1.0, 1.0, 1.0).normalize()] {
            let e = sh_irradiance(&sh, n);
            assert!((e.x - std::f32::consts::PI).abs() < 1e-4, "{e}");
        }
    }
}
