//! A ray and the closest hit along it.

use glam::Vec3;

/// A ray with a parametric extent `(0, tmax)`; `dir` need not be unit length.
#[derive(Clone, Copy, Debug)]
pub struct Ray {
    /// Where the ray starts, world space.
    pub origin: Vec3,
    /// Its direction.
    pub dir: Vec3,
    /// Farthest hit accepted, in units of `dir`.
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
