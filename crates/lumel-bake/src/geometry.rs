//! The scene as the integrators see it: one BVH over every batch triangle, the way back from
//! a BVH primitive to its mesh and triangle, and the visibility queries light transport needs.

use crate::bvh::{Bvh, Ray};
use crate::shading::Shading;
use crate::surface::SurfacePoint;
use glam::Vec3;
use lumel_scene::Scene;

/// A closest hit, resolved to its mesh and triangle.
#[derive(Clone, Copy, Debug)]
pub struct SurfaceHit {
    pub t: f32,
    pub mesh: usize,
    pub triangle: usize,
    /// Weights of the triangle's vertices 0, 1, 2.
    pub bary: [f32; 3],
    /// The hit point, normals facing the side the ray came from.
    pub point: SurfacePoint,
    /// True when the ray met the side the triangle's winding faces away from.
    pub back: bool,
}

pub struct SceneGeometry<'a> {
    pub scene: &'a Scene,
    pub bvh: Bvh,
    pub shading: Shading<'a>,
    /// First BVH primitive of each mesh (BVH primitives are the meshes' triangles in order).
    first: Vec<u32>,
    /// Ray offset against self-intersection, in metres.
    pub eps: f32,
    /// A distance that reaches past the whole scene.
    pub far: f32,
}

impl<'a> SceneGeometry<'a> {
    pub fn new(scene: &'a Scene, relative_eps: f32) -> Self {
        let bvh = Bvh::build(&crate::bake::world_triangles(scene));
        let mut first = Vec::with_capacity(scene.meshes.len());
        let mut n = 0u32;
        for m in &scene.meshes {
            first.push(n);
            n += (m.indices.len() / 3) as u32;
        }
        let diagonal = scene.bounds().map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0).max(1e-6);
        Self {
            scene,
            bvh,
            shading: Shading::new(scene),
            first,
            eps: diagonal * relative_eps,
            far: diagonal * 4.0,
        }
    }

    /// (mesh, triangle) of BVH primitive `prim`.
    pub fn locate(&self, prim: u32) -> (usize, usize) {
        let mesh = self.first.partition_point(|&f| f <= prim) - 1;
        (mesh, (prim - self.first[mesh]) as usize)
    }

    /// Fraction of light that passes along the ray (per RGB channel): 0 when an opaque
    /// surface blocks it, 1 when nothing does.
    pub fn transmittance(&self, ray: &Ray) -> Vec3 {
        if ray.tmax <= 0.0 || !self.bvh.occluded(ray) {
            Vec3::ONE
        } else {
            Vec3::ZERO
        }
    }

    /// The closest surface along the ray.
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let hit = self.bvh.intersect(ray)?;
        let (mesh, triangle) = self.locate(hit.prim);
        let bary = [1.0 - hit.u - hit.v, hit.u, hit.v];
        let m = &self.scene.meshes[mesh];
        let mut point = SurfacePoint::on(m, triangle, bary);
        // `on` turns the geometric normal to the shading normal's side: undo for the winding test.
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[m.indices[3 * triangle + k] as usize]);
        let back = (b - a).cross(c - a).dot(ray.dir) > 0.0;
        if point.geometric_normal.dot(ray.dir) > 0.0 {
            point.geometric_normal = -point.geometric_normal;
            point.normal = -point.normal;
        }
        Some(SurfaceHit { t: hit.t, mesh, triangle, bary, point, back })
    }
}
