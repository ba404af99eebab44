//! Importance sampling of an equirectangular environment map: a piecewise-constant 2D
//! distribution over its texels in proportion to luminance × sin θ (the solid angle a texel
//! covers), a marginal over rows and a conditional over each row's columns (pbrt's
//! `PiecewiseConstant2D`). Directions come out with their density in solid angle,
//!
//!   p(ω) = p(x, y) · W · H / (2π² sin θ),
//!
//! so a bright sun in an HDR sky is found by a few rays instead of by chance. The weights are
//! MIS-compensated (Karlík et al. 2019): luminance above the map's mean, since the cosine ray
//! the map is combined with already handles the even part well: a constant sky is left to it
//! alone (zero variance on open ground), and sky samples go only where the map peaks.

use glam::{Vec2, Vec3};
use lumel_scene::color::luminance;
use lumel_scene::EnvironmentMap;
use std::f32::consts::PI;

pub struct SkyDistribution {
    width: u32,
    height: u32,
    /// Cumulative row weights, normalised to end at 1.
    marginal: Vec<f32>,
    /// Per row, cumulative column weights normalised to end at 1 (rows of zero weight stay 0).
    conditional: Vec<f32>,
    /// Probability of each texel.
    pmf: Vec<f32>,
}

/// Normalises `v` into a CDF in place; returns its total.
fn cumulate(v: &mut [f32]) -> f64 {
    let mut acc = 0.0f64;
    for x in v.iter_mut() {
        acc += *x as f64;
        *x = acc as f32;
    }
    if acc > 0.0 {
        v.iter_mut().for_each(|x| *x = (*x as f64 / acc) as f32);
    }
    acc
}

/// Index of the first CDF entry above `u`, and where `u` falls within that bin.
fn invert(cdf: &[f32], u: f32) -> (usize, f32) {
    let i = cdf.partition_point(|&c| c <= u).min(cdf.len() - 1);
    let lo = if i == 0 { 0.0 } else { cdf[i - 1] };
    let width = cdf[i] - lo;
    let t = if width > 0.0 { ((u - lo) / width).clamp(0.0, 0.999_999_9) } else { 0.5 };
    (i, t)
}

impl SkyDistribution {
    /// `None` when no texel is brighter than the map's mean (a constant or black map).
    pub fn new(map: &EnvironmentMap) -> Option<Self> {
        let (w, h) = (map.width as usize, map.height as usize);
        let sin = |y: usize| (PI * (y as f32 + 0.5) / h as f32).sin();
        let (mut sum, mut solid) = (0.0f64, 0.0f64);
        for (i, t) in map.texels.iter().enumerate() {
            sum += (luminance(*t).max(0.0) * sin(i / w)) as f64;
            solid += sin(i / w) as f64;
        }
        let mean = (sum / solid.max(1e-30)) as f32;
        let mut conditional = vec![0.0f32; w * h];
        let mut rows = vec![0.0f32; h];
        for y in 0..h {
            let row = &mut conditional[y * w..(y + 1) * w];
            for (x, c) in row.iter_mut().enumerate() {
                *c = (luminance(map.texels[y * w + x]) - mean).max(0.0) * sin(y);
            }
            rows[y] = cumulate(row) as f32;
        }
        let total = rows.iter().map(|&r| r as f64).sum::<f64>();
        if total <= 0.0 || map.intensity <= 0.0 {
            return None;
        }
        let mut pmf = vec![0.0f32; w * h];
        for y in 0..h {
            let row = &conditional[y * w..(y + 1) * w];
            let p_row = rows[y] as f64 / total;
            for x in 0..w {
                let c = row[x] - if x == 0 { 0.0 } else { row[x - 1] };
                pmf[y * w + x] = (p_row * c as f64) as f32;
            }
        }
        let mut marginal = rows;
        cumulate(&mut marginal);
        Some(Self { width: map.width, height: map.height, marginal, conditional, pmf })
    }

    /// A direction drawn from the distribution and its density in solid angle.
    pub fn sample(&self, u: Vec2) -> (Vec3, f32) {
        let w = self.width as usize;
        let (y, ty) = invert(&self.marginal, u.y);
        let (x, tx) = invert(&self.conditional[y * w..(y + 1) * w], u.x);
        let uv = Vec2::new((x as f32 + tx) / self.width as f32, (y as f32 + ty) / self.height as f32);
        let dir = EnvironmentMap::direction(uv.x, uv.y);
        (dir, self.density(self.pmf[y * w + x], uv.y))
    }

    /// Density in solid angle of drawing direction `d`.
    pub fn pdf(&self, d: Vec3) -> f32 {
        let (u, v) = EnvironmentMap::uv(d);
        let x = ((u * self.width as f32) as u32).min(self.width - 1);
        let y = ((v * self.height as f32) as u32).min(self.height - 1);
        self.density(self.pmf[(y * self.width + x) as usize], v)
    }

    fn density(&self, p: f32, v: f32) -> f32 {
        let sin = (PI * v).sin();
        if sin <= 0.0 {
            return 0.0;
        }
        p * (self.width * self.height) as f32 / (2.0 * PI * PI * sin)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> EnvironmentMap {
        let texels = (0..w * h).map(|i| [f(i % w, i / w); 3]).collect();
        EnvironmentMap { width: w, height: h, texels, intensity: 1.0 }
    }

    #[test]
    fn density_integrates_to_one() {
        let m = map(32, 16, |x, y| 1.0 + ((x * 7 + y * 3) % 5) as f32);
        let d = SkyDistribution::new(&m).unwrap();
        // ∫ p dω over the sphere by a fine midpoint rule in (u, v).
        let n = 512;
        let mut sum = 0.0f64;
        for j in 0..n {
            for i in 0..n {
                let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                let dw = 2.0 * PI * PI * (PI * v).sin() / (n * n) as f32;
                sum += (d.pdf(EnvironmentMap::direction(u, v)) * dw) as f64;
            }
        }
        assert!((sum - 1.0).abs() < 2e-3, "∫p = {sum}");
    }

    #[test]
    fn samples_land_on_the_bright_texel_with_its_density() {
        let m = map(16, 8, |x, y| if (x, y) == (11, 2) { 1000.0 } else { 0.0 });
        let d = SkyDistribution::new(&m).unwrap();
        for k in 0..64 {
            let u = Vec2::new((k % 8) as f32 / 8.0 + 0.03, (k / 8) as f32 / 8.0 + 0.05);
            let (dir, pdf) = d.sample(u);
            let (su, sv) = EnvironmentMap::uv(dir);
            assert_eq!(((su * 16.0) as u32, (sv * 8.0) as u32), (11, 2));
            assert!((pdf - d.pdf(dir)).abs() <= 1e-3 * pdf, "{pdf} vs {}", d.pdf(dir));
        }
        assert!(SkyDistribution::new(&map(4, 2, |_, _| 0.0)).is_none());
        assert!(SkyDistribution::new(&map(4, 2, |_, _| 3.0)).is_none());
    }
}
