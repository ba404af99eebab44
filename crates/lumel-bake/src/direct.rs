//! Direct light from punctual lights: Lambert's cosine law and ray-cast shadows.
//!
//! E = Σ I·max(0, n·l)/d² for point and spot lights (spots with glTF's smooth cone falloff,
//! lights with a `range` with glTF's recommended window), E = I·max(0, n·l) for directional ones.
//! Result: irradiance in lux, light colour applied.

use crate::bvh::{Bvh, Ray};
use crate::surface::SurfacePoint;
use glam::Vec3;
use lumel_scene::{Light, LightKind};

/// Scene-wide constants of a bake.
pub struct DirectContext<'a> {
    pub bvh: &'a Bvh,
    pub lights: &'a [Light],
    /// Ray offset against self-intersection, in metres.
    pub eps: f32,
    /// Distance that reaches past the whole scene (for directional shadow rays).
    pub far: f32,
}

/// A shadow ray and the irradiance it brings when nothing blocks it.
#[derive(Clone, Copy, Debug)]
pub struct ShadowQuery {
    pub ray: Ray,
    pub irradiance: Vec3,
}

impl DirectContext<'_> {
    /// Appends one shadow query per light that faces `sp` (in light order).
    pub fn shadow_queries(&self, sp: &SurfacePoint, out: &mut Vec<ShadowQuery>) {
        for light in self.lights {
            let Some((l, _, scale)) = incidence(light, sp.position) else { continue };
            let cos = sp.normal.dot(l);
            if cos <= 0.0 || scale <= 0.0 || sp.geometric_normal.dot(l) <= 0.0 {
                continue;
            }
            let origin = sp.ray_origin(l, self.eps);
            let tmax = match light.kind {
                LightKind::Directional => self.far,
                _ => (light.position - origin).length() - self.eps,
            };
            let irradiance = light.color * (light.intensity * scale * cos);
            out.push(ShadowQuery { ray: Ray { origin, dir: l, tmax: tmax.max(0.0) }, irradiance });
        }
    }

    /// Irradiance at `sp` and the number of shadow rays cast, one ray at a time.
    pub fn irradiance(&self, sp: &SurfacePoint) -> (Vec3, u64) {
        let mut queries = Vec::new();
        self.shadow_queries(sp, &mut queries);
        let lit = queries.iter().filter(|q| q.ray.tmax <= 0.0 || !self.bvh.occluded(&q.ray));
        (lit.map(|q| q.irradiance).sum(), queries.len() as u64)
    }
}

/// Unit direction to the light, distance, and the factor multiplying I·cosθ
/// (1/d² with range and cone falloff, or 1 for directional lights). `None` when out of reach.
pub fn incidence(light: &Light, p: Vec3) -> Option<(Vec3, f32, f32)> {
    if let LightKind::Directional = light.kind {
        return Some((-light.direction.normalize(), f32::INFINITY, 1.0));
    }
    let to = light.position - p;
    let d2 = to.length_squared();
    if d2 <= 0.0 {
        return None;
    }
    let d = d2.sqrt();
    let l = to / d;
    let mut scale = 1.0 / d2;
    if let Some(range) = light.range {
        // KHR_lights_punctual: clamp(1 − (d/range)⁴, 0, 1) over the inverse square.
        scale *= (1.0 - (d / range).powi(4)).clamp(0.0, 1.0);
    }
    if let LightKind::Spot { inner_cone, outer_cone } = light.kind {
        let cd = light.direction.normalize().dot(-l);
        let angle_scale = 1.0 / (inner_cone.cos() - outer_cone.cos()).max(1e-3);
        let t = ((cd - outer_cone.cos()) * angle_scale).clamp(0.0, 1.0);
        scale *= t * t;
    }
    Some((l, d, scale))
}
