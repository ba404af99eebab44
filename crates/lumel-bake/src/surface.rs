//! The surface point a texel stands for, and the ray origin that leaves it safely.

use glam::Vec3;
use lumel_atlas::TexelSample;
use lumel_scene::Mesh;

/// A point on a triangle with its shading and geometric normals (both unit, same hemisphere).
#[derive(Clone, Copy, Debug)]
pub struct SurfacePoint {
    /// World position, metres.
    pub position: Vec3,
    /// Unit shading normal (interpolated).
    pub normal: Vec3,
    /// Unit normal of the triangle's plane, on the shading normal's side.
    pub geometric_normal: Vec3,
}

impl SurfacePoint {
    /// Interpolates the batch mesh at a texel's sample point.
    pub fn at(mesh: &Mesh, sample: &TexelSample) -> Self {
        Self::on(mesh, sample.triangle as usize, sample.bary)
    }

    /// Interpolates triangle `triangle` of `mesh` at barycentrics `w` (of vertices 0, 1, 2).
    pub fn on(mesh: &Mesh, triangle: usize, w: [f32; 3]) -> Self {
        let i = triangle * 3;
        let v = [0, 1, 2].map(|c| mesh.indices[i + c] as usize);
        let position = (0..3).map(|c| mesh.positions[v[c]] * w[c]).sum::<Vec3>();
        let shading = (0..3).map(|c| mesh.normals[v[c]] * w[c]).sum::<Vec3>();
        let [a, b, c] = v.map(|i| mesh.positions[i]);
        let mut geometric_normal = (b - a).cross(c - a).normalize_or_zero();
        let normal = shading.try_normalize().unwrap_or(geometric_normal);
        if geometric_normal.dot(normal) < 0.0 {
            geometric_normal = -geometric_normal;
        }
        Self { position, normal, geometric_normal }
    }

    /// Origin for rays leaving towards `dir`: pushed off the surface along the geometric normal
    /// by `eps` (relative to the scene's size), on the side the ray goes.
    pub fn ray_origin(&self, dir: Vec3, eps: f32) -> Vec3 {
        let side = if self.geometric_normal.dot(dir) >= 0.0 { 1.0 } else { -1.0 };
        self.position + self.geometric_normal * (eps * side)
    }
}
