//! Irradiance from a uniformly emitting polygon, in closed form (Lambert's formula): the
//! polygon, clipped to the receiver's upper hemisphere, subtends edges of angle θₖ whose planes
//! through the receiver have unit normals gₖ, and
//!
//!   E = L/2 · |Σₖ θₖ (n · gₖ)| = π L F.
//!
//! The direct pass uses it for the unshadowed light of emissive triangles, leaving only their
//! visibility to be sampled.

use glam::Vec3;

/// The part of a triangle above the plane through a receiver: up to four corners.
#[derive(Clone, Copy, Debug)]
pub struct Clipped {
    corners: [Vec3; 4],
    len: usize,
}

impl Clipped {
    /// `tri` cut by the plane through `p` normal to `n`, the side `n` points to kept
    /// (Sutherland–Hodgman: one plane leaves a triangle at most four corners).
    pub fn above(p: Vec3, n: Vec3, tri: [Vec3; 3]) -> Self {
        let mut corners = [Vec3::ZERO; 4];
        let mut len = 0;
        for i in 0..3 {
            let (a, b) = (tri[i], tri[(i + 1) % 3]);
            let (da, db) = (n.dot(a - p), n.dot(b - p));
            if da >= 0.0 {
                corners[len] = a;
                len += 1;
            }
            if (da >= 0.0) != (db >= 0.0) {
                corners[len] = a + (b - a) * (da / (da - db));
                len += 1;
            }
        }
        Self { corners, len }
    }

    /// Area of the kept part.
    pub fn area(&self) -> f32 {
        (1..self.len.saturating_sub(1)).map(|i| self.fan(i)).sum()
    }

    fn fan(&self, i: usize) -> f32 {
        let c = &self.corners;
        0.5 * (c[i] - c[0]).cross(c[i + 1] - c[0]).length()
    }

    /// A point uniform over the kept part, from `u` in the unit square.
    pub fn sample(&self, u: glam::Vec2) -> Vec3 {
        let c = &self.corners;
        let mut u = u;
        let mut i = 1;
        if self.len == 4 {
            // Two fan triangles, picked by area with u.x reused.
            let (a, b) = (self.fan(1), self.fan(2));
            let split = a / (a + b).max(f32::MIN_POSITIVE);
            if u.x < split {
                u.x /= split.max(f32::MIN_POSITIVE);
            } else {
                u.x = ((u.x - split) / (1.0 - split).max(f32::MIN_POSITIVE)).min(0.999_999_9);
                i = 2;
            }
        }
        let w = super::sampling::uniform_triangle(u);
        c[0] * w[0] + c[i] * w[1] + c[i + 1] * w[2]
    }

    /// The form factor seen from `p`: |Σₖ θₖ (n · gₖ)| / 2π.
    fn form_factor(&self, p: Vec3, n: Vec3) -> f32 {
        if self.len < 3 {
            return 0.0;
        }
        let mut unit = [Vec3::ZERO; 4];
        for (u, c) in unit.iter_mut().zip(&self.corners[..self.len]) {
            *u = (*c - p).normalize_or_zero();
        }
        let sum: f32 = (0..self.len).map(|i| edge(unit[i], unit[(i + 1) % self.len], n)).sum();
        sum.abs()
    }
}

/// One edge's term θ (n · g) / 2π from its unit ends: n · (a × b) = sin θ (n · g) times
/// θ / (2π sin θ), by a rational fit in cos θ below θ = π/2 (Hill and Heitz, "Real-Time Area
/// Lighting", 2016; no inverse trigonometry) and exactly above, where the fit's 1/sin θ loses
/// f32 precision (an edge passing close by the receiver, as a neighbouring wall's does).
fn edge(a: Vec3, b: Vec3, n: Vec3) -> f32 {
    let x = a.dot(b);
    let c = a.cross(b);
    let theta_over_sin = if x > 0.0 {
        (0.854_398_5 + (0.496_515_5 + 0.014_520_6 * x) * x) / (3.417_594 + (4.161_672_4 + x) * x)
    } else {
        let sin = c.length();
        if sin <= 0.0 {
            return 0.0;
        }
        sin.atan2(x) / (std::f32::consts::TAU * sin)
    };
    n.dot(c) * theta_over_sin
}

/// Irradiance at `p` (unit normal `n`) from the triangle `tri` emitting radiance `radiance` from
/// the side its winding faces (counter-clockwise); zero from behind.
pub fn triangle_irradiance(p: Vec3, n: Vec3, tri: [Vec3; 3], radiance: Vec3) -> Vec3 {
    let face = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
    if face.dot(p - tri[0]) <= 0.0 {
        return Vec3::ZERO;
    }
    radiance * (std::f32::consts::PI * Clipped::above(p, n, tri).form_factor(p, n))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::integrator::sampling::{uniform_triangle, TexelSampler};

    /// E by area sampling: Σ L cosθ cosθ' A / (N r²).
    fn brute_force(p: Vec3, n: Vec3, tri: [Vec3; 3]) -> f32 {
        let s = TexelSampler::new(0, 1, 2, 3);
        let m = 1 << 18;
        let face = (tri[1] - tri[0]).cross(tri[2] - tri[0]);
        let (area, normal) = (0.5 * face.length(), face.normalize());
        let mut e = 0.0f64;
        for i in 0..m {
            let w = uniform_triangle(s.get2(0, i, m));
            let q = tri[0] * w[0] + tri[1] * w[1] + tri[2] * w[2];
            let d = q - p;
            let r2 = d.length_squared();
            let l = d / r2.sqrt();
            let (cos, cos_light) = (n.dot(l), normal.dot(-l));
            if cos > 0.0 && cos_light > 0.0 {
                e += (cos * cos_light * area / r2) as f64;
            }
        }
        (e / m as f64) as f32
    }

    #[test]
    fn a_triangle_overhead_matches_area_sampling() {
        let tri = [Vec3::new(-1.0, 1.0, -0.5), Vec3::new(0.3, 1.2, 0.8), Vec3::new(1.0, 0.9, -0.7)];
        let tri = [tri[0], tri[2], tri[1]]; // winding facing down, towards the receiver
        let (p, n) = (Vec3::new(0.1, 0.0, 0.05), Vec3::new(0.1, 1.0, -0.2).normalize());
        let e = triangle_irradiance(p, n, tri, Vec3::ONE).x;
        let reference = brute_force(p, n, tri);
        assert!((e / reference - 1.0).abs() < 2e-3, "{e} against {reference}");
    }

    #[test]
    fn a_triangle_cut_by_the_horizon_counts_only_its_upper_part() {
        // A wall triangle standing across the receiver's tangent plane.
        let tri = [Vec3::new(-1.0, -0.5, 1.0), Vec3::new(1.0, -0.5, 1.0), Vec3::new(0.0, 1.5, 1.0)];
        let tri = [tri[0], tri[2], tri[1]];
        let (p, n) = (Vec3::ZERO, Vec3::Y);
        let e = triangle_irradiance(p, n, tri, Vec3::ONE).x;
        let reference = brute_force(p, n, tri);
        assert!(e > 0.0 && (e / reference - 1.0).abs() < 2e-3, "{e} against {reference}");
    }

    #[test]
    fn an_emitter_seen_from_behind_or_below_the_horizon_sends_nothing() {
        // At y = 1, wound counter-clockwise seen from below: it faces the receiver at the origin.
        let down = [Vec3::new(-1.0, 1.0, -1.0), Vec3::new(1.0, 1.0, -1.0), Vec3::new(0.0, 1.0, 1.0)];
        assert!(triangle_irradiance(Vec3::ZERO, Vec3::Y, down, Vec3::ONE).x > 0.0);
        let up = [down[0], down[2], down[1]];
        assert_eq!(triangle_irradiance(Vec3::ZERO, Vec3::Y, up, Vec3::ONE), Vec3::ZERO);
        assert_eq!(triangle_irradiance(Vec3::ZERO, -Vec3::Y, down, Vec3::ONE), Vec3::ZERO);
    }

    #[test]
    fn clipped_samples_are_uniform_over_the_part_above_the_horizon() {
        let tri = [Vec3::new(-1.0, -1.0, 1.0), Vec3::new(1.0, -1.0, 1.0), Vec3::new(0.0, 1.0, 1.0)];
        let c = Clipped::above(Vec3::ZERO, Vec3::Y, tri);
        // Above y = 0: the top half of the triangle's height, a quarter of its area of 2.
        assert!((c.area() - 0.5).abs() < 1e-6, "{}", c.area());
        let s = TexelSampler::new(0, 0, 0, 0);
        let m = 4096;
        let mean: Vec3 = (0..m).map(|i| c.sample(s.get2(0, i, m))).sum::<Vec3>() / m as f32;
        assert!((0..m).all(|i| c.sample(s.get2(0, i, m)).y >= -1e-6));
        // The centroid of that triangle (apex at y = 1, base at y = 0) is at y = 1/3.
        assert!((mean.y - 1.0 / 3.0).abs() < 5e-3 && mean.x.abs() < 5e-3, "{mean}");
        let lower = Clipped::above(Vec3::ZERO, -Vec3::Y, tri);
        assert!((lower.area() - 1.5).abs() < 1e-5, "{}", lower.area());
        let mean: Vec3 = (0..m).map(|i| lower.sample(s.get2(0, i, m))).sum::<Vec3>() / m as f32;
        // The trapezoid from y = −1 (width 2) to y = 0 (width 1): centroid at y = −5/9.
        assert!((mean.y + 5.0 / 9.0).abs() < 5e-3, "{mean}");
    }

    #[test]
    fn a_huge_emitter_overhead_gives_pi_times_its_radiance() {
        let s = 1.0e4;
        let tri = [Vec3::new(-s, 1.0, -s), Vec3::new(s, 1.0, -s), Vec3::new(0.0, 1.0, 2.0 * s)];
        let e = triangle_irradiance(Vec3::ZERO, Vec3::Y, tri, Vec3::splat(2.0)).x;
        assert!((e / (2.0 * std::f32::consts::PI) - 1.0).abs() < 1e-3, "{e}");
    }
}
