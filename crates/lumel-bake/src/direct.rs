//! Direct light from punctual lights: Lambert's cosine law and glTF's falloffs (the shadow
//! rays are the integrator's, `integrator/lights.rs`).
//!
//! E = Σ I·max(0, n·l)/d² for point and spot lights (spots with glTF's smooth cone falloff,
//! lights with a `range` with glTF's recommended window), E = I·max(0, n·l) for directional ones.
//! Result: irradiance in lux, light colour applied.

use glam::Vec3;
use lumel_scene::{Light, LightKind};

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
