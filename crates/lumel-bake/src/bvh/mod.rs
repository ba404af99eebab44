//! Bounding volume hierarchy over world-space triangles: closest-hit and any-hit queries.

use glam::Vec3;

/// A ray with a parametric extent `(0, tmax)`; `dir` need not be unit length.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    pub dir: Vec3,
    pub tmax: f32,
}

/// A closest hit: distance along the ray, triangle index and barycentrics (of vertices 1 and 2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub prim: u32,
    pub u: f32,
    pub v: f32,
}

/// Placeholder until the real BVH lands: brute force over all triangles.
pub struct Bvh {
    tris: Vec<[Vec3; 3]>,
}

impl Bvh {
    pub fn build(tris: &[[Vec3; 3]]) -> Self {
        Self { tris: tris.to_vec() }
    }

    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        let mut best: Option<Hit> = None;
        let mut tmax = ray.tmax;
        for (i, t) in self.tris.iter().enumerate() {
            if let Some((d, u, v)) = moller_trumbore(ray, t, tmax) {
                tmax = d;
                best = Some(Hit { t: d, prim: i as u32, u, v });
            }
        }
        best
    }

    pub fn occluded(&self, ray: &Ray) -> bool {
        self.tris.iter().any(|t| moller_trumbore(ray, t, ray.tmax).is_some())
    }
}

fn moller_trumbore(ray: &Ray, tri: &[Vec3; 3], tmax: f32) -> Option<(f32, f32, f32)> {
    let e1 = tri[1] - tri[0];
    let e2 = tri[2] - tri[0];
    let p = ray.dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-20 {
        return None;
    }
    let inv = 1.0 / det;
    let s = ray.origin - tri[0];
    let u = s.dot(p) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let q = s.cross(e1);
    let v = ray.dir.dot(q) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(q) * inv;
    (t > 0.0 && t < tmax).then_some((t, u, v))
}
