//! The scene as the integrators see it: one BVH over every batch triangle, the way back from
//! a BVH primitive to its mesh and triangle, and the visibility queries light transport needs.
//!
//! Alpha: a MASK surface exists where its α (factor × texture, `Shading::alpha`) is at least
//! the cutoff and is absent elsewhere, for shadow and bounce rays alike (alpha-tested cards
//! cast their silhouette). A BLEND surface lets shadow rays through as `BlendShadows` says and
//! is a surface for bounce rays (`intersect` stops there; weighing by α is the integrator's
//! choice). Scenes without MASK or BLEND materials run the plain BVH queries.

use crate::bvh::{Bvh, Hit, Ray};
use crate::shading::Shading;
use crate::surface::SurfacePoint;
use glam::Vec3;
use lumel_scene::{AlphaMode, Scene};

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

/// What a BLEND surface of coverage α and colour c (linear base colour × texture, clamped to
/// [0, 1]) lets through along a shadow ray, per RGB channel. Layers multiply, so the result
/// does not depend on the order the BVH finds them in (a ray exactly through an edge shared
/// by two BLEND triangles meets both: the watertight test counts the edge in each).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum BlendShadows {
    /// Blocks like an opaque surface.
    Opaque,
    /// T = 1 − α: the uncovered fraction passes, the covered one is opaque (glTF's "over"
    /// as a shadow; right for foliage exported as BLEND).
    #[cfg_attr(not(test), allow(dead_code))]
    Coverage,
    /// T = (1 − α) + α·c: the uncovered fraction passes untouched, the covered one is filtered
    /// by the colour like stained glass (coloured shadows; α = 1 passes c).
    #[default]
    Coloured,
}

/// A transmittance product below this on every channel counts as blocked (ends the query).
const BLOCKED: f32 = 1e-4;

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
    /// Shadows of BLEND surfaces (default `Coloured`).
    pub blend_shadows: BlendShadows,
    /// Bit per primitive: its material is MASK (not always opaque) or BLEND, so hits on it go
    /// through the alpha test.
    see_through: Vec<u64>,
    any_mask: bool,
    any_blend: bool,
}

impl<'a> SceneGeometry<'a> {
    pub fn new(scene: &'a Scene, relative_eps: f32) -> Self {
        Self::of_first(scene, relative_eps, scene.meshes.len())
    }

    /// The geometry of the scene's first `meshes` meshes only (a baked scene's still ones,
    /// before its moving meshes); ray offsets still scale with the whole scene.
    pub fn of_first(scene: &'a Scene, relative_eps: f32, meshes: usize) -> Self {
        let meshes = &scene.meshes[..meshes.min(scene.meshes.len())];
        let bvh = Bvh::build(&world_triangles(meshes));
        let mut first = Vec::with_capacity(meshes.len());
        let n_prims: usize = meshes.iter().map(|m| m.indices.len() / 3).sum();
        let mut see_through = vec![0u64; n_prims.div_ceil(64)];
        let (mut any_mask, mut any_blend) = (false, false);
        let mut n = 0u32;
        for m in meshes {
            first.push(n);
            let tris = (m.indices.len() / 3) as u32;
            let mat = &scene.materials[m.material];
            let flag = match mat.alpha_mode {
                AlphaMode::Opaque => false,
                // An untextured mask at or above its cutoff is plain opaque.
                AlphaMode::Mask(cutoff) => mat.base_color_texture.is_some() || mat.base_color.w < cutoff,
                AlphaMode::Blend => true,
            };
            if flag {
                any_mask |= matches!(mat.alpha_mode, AlphaMode::Mask(_));
                any_blend |= mat.alpha_mode == AlphaMode::Blend;
                for p in n..n + tris {
                    see_through[p as usize / 64] |= 1 << (p % 64);
                }
            }
            n += tris;
        }
        let diagonal = scene.bounds().map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0).max(1e-6);
        Self {
            scene,
            bvh,
            shading: Shading::new(scene),
            first,
            eps: diagonal * relative_eps,
            far: diagonal * 4.0,
            blend_shadows: BlendShadows::default(),
            see_through,
            any_mask,
            any_blend,
        }
    }

    /// (mesh, triangle) of BVH primitive `prim`.
    pub fn locate(&self, prim: u32) -> (usize, usize) {
        let mesh = self.first.partition_point(|&f| f <= prim) - 1;
        (mesh, (prim - self.first[mesh]) as usize)
    }

    /// Fraction of light that passes along the ray (per RGB channel): 0 when an opaque
    /// surface (or a MASK texel at or above the cutoff) blocks it, 1 when nothing does, the
    /// product of the BLEND layers' transmittances (`BlendShadows`) in between.
    pub fn transmittance(&self, ray: &Ray) -> Vec3 {
        if ray.tmax <= 0.0 {
            return Vec3::ONE;
        }
        let blend = self.any_blend && self.blend_shadows != BlendShadows::Opaque;
        if !self.any_mask && !blend {
            return if self.bvh.occluded(ray) { Vec3::ZERO } else { Vec3::ONE };
        }
        let mut through = Vec3::ONE;
        let blocked = self.bvh.occluded_filtered(ray, |h| {
            if !self.is_see_through(h.prim) {
                return true;
            }
            let (mesh, triangle, bary) = self.resolve(h);
            match self.scene.materials[self.scene.meshes[mesh].material].alpha_mode {
                AlphaMode::Mask(cutoff) => self.shading.alpha(mesh, triangle, bary) >= cutoff,
                AlphaMode::Blend if blend => {
                    let c = self
                        .shading
                        .base_color(mesh, triangle, bary)
                        .clamp(glam::Vec4::ZERO, glam::Vec4::ONE);
                    through *= blend_transmittance(self.blend_shadows, c.w, c.truncate());
                    through.max_element() < BLOCKED
                }
                _ => true,
            }
        });
        if blocked {
            Vec3::ZERO
        } else {
            through
        }
    }

    /// The closest surface along the ray; MASK texels below the cutoff are passed through.
    pub fn intersect(&self, ray: &Ray) -> Option<SurfaceHit> {
        let hit = if self.any_mask {
            self.bvh.intersect_filtered(ray, |h| {
                if !self.is_see_through(h.prim) {
                    return true;
                }
                let (mesh, triangle, bary) = self.resolve(h);
                match self.scene.materials[self.scene.meshes[mesh].material].alpha_mode {
                    AlphaMode::Mask(cutoff) => self.shading.alpha(mesh, triangle, bary) >= cutoff,
                    _ => true,
                }
            })?
        } else {
            self.bvh.intersect(ray)?
        };
        let (mesh, triangle, bary) = self.resolve(&hit);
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

    /// Whether some material is MASK or BLEND (the filtered queries are in use).
    #[cfg(test)]
    pub fn has_alpha(&self) -> bool {
        self.any_mask || self.any_blend
    }

    fn is_see_through(&self, prim: u32) -> bool {
        self.see_through[prim as usize / 64] & (1 << (prim % 64)) != 0
    }

    /// Mesh, triangle and vertex weights of a BVH hit.
    fn resolve(&self, h: &Hit) -> (usize, usize, [f32; 3]) {
        let (mesh, triangle) = self.locate(h.prim);
        (mesh, triangle, [1.0 - h.u - h.v, h.u, h.v])
    }
}

/// Transmittance of one BLEND layer of coverage `alpha` and colour `color` (both in [0, 1]).
pub fn blend_transmittance(mode: BlendShadows, alpha: f32, color: Vec3) -> Vec3 {
    match mode {
        BlendShadows::Opaque => Vec3::ZERO,
        BlendShadows::Coverage => Vec3::splat(1.0 - alpha),
        BlendShadows::Coloured => Vec3::splat(1.0 - alpha) + alpha * color,
    }
}

/// Every triangle of `meshes` in world space, mesh by mesh.
pub(crate) fn world_triangles(meshes: &[lumel_scene::Mesh]) -> Vec<[Vec3; 3]> {
    meshes
        .iter()
        .flat_map(|m| m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|c| m.positions[t[c] as usize])))
        .collect()
}
