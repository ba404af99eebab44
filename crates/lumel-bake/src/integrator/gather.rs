//! The final gather (pass 1): each texel's rays read pass 0's direct light where they land,
//! and every later bounce from the indirect cache.

use super::cache::IndirectCache;
use super::sampling::{cosine_hemisphere, TexelSampler};
use super::{lights, Accumulator, Integrator, TexelResult};
use crate::bvh::Ray;
use crate::geometry::SurfaceHit;
use glam::{Vec2, Vec3};
use lumel_scene::Lightmap;

impl Integrator<'_> {
    /// Pass `pass` ≥ 1 for texel (x, y): the irradiance reflected onto it by the surfaces it
    /// sees, lit by `direct` (pass 0's filled pages) and the later bounces of `cache`.
    pub fn gather_texel(
        &self,
        direct: &[Lightmap],
        cache: &IndirectCache,
        pass: u32,
        pi: usize,
        x: u32,
        y: u32,
    ) -> Option<TexelResult> {
        let page = &self.atlas.pages[pi];
        let centre = self.surface(page, x, y, Vec2::splat(0.5))?;
        let s = TexelSampler::new(pi as u32, x, y, pass);
        let mut out = TexelResult { valid: true, ..Default::default() };
        let mut acc = Accumulator::default();
        let n = self.indirect_samples.min.max(1);
        let (points, directions) = (s.dimension(0, n), s.dimension(1, n));
        let clean = cache.clean(pi, page.width, x, y);
        let mut i = 0;
        loop {
            for _ in 0..n {
                let sp = self.texel_point(page, (x, y), &centre, points.get(i), clean);
                let dir = sp.map(|sp| cosine_hemisphere(sp.normal, directions.get(i)));
                i += 1;
                let (Some(sp), Some(dir)) = (sp, dir) else { continue };
                if sp.geometric_normal.dot(dir) <= 0.0 {
                    acc.add(Vec3::ZERO);
                    continue;
                }
                out.rays += 1;
                let ray = Ray { origin: sp.ray_origin(dir, self.geo.eps), dir, tmax: self.geo.far };
                let e = match self.geo.intersect(&ray) {
                    Some(hit) if !hit.back || self.double_sided(hit.mesh) => {
                        // Estimator of ∫ ρE/π cos dω with pdf cos/π: ρ·E.
                        self.hit_albedo(&hit, dir, n) * self.irradiance_at(direct, cache, &hit)
                    }
                    _ => Vec3::ZERO,
                };
                acc.add(e);
                acc.directions += lights::weighted_direction(e, dir);
            }
            if acc.converged(&self.indirect_samples) || i >= self.indirect_samples.max.max(n) {
                break;
            }
        }
        out.irradiance = acc.mean();
        out.variance = acc.variance();
        out.direction = acc.mean_directions();
        out.normal = centre.normal;
        out.samples = acc.n;
        Some(out)
    }

    /// The irradiance at a gather hit: `direct` read as the renderer reads it from the texels
    /// the hit sees, and the later bounces from `cache`.
    fn irradiance_at(&self, direct: &[Lightmap], cache: &IndirectCache, hit: &SurfaceHit) -> Vec3 {
        let Some((pi, p)) = self.lightmap_point(hit.mesh, hit.triangle, hit.bary) else { return Vec3::ZERO };
        cache.irradiance(self, direct, pi, p, &hit.point)
    }
}
