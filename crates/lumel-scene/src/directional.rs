//! Directional lightmaps: how a texel's irradiance, baked for the surface's own normal, lights
//! a bumped (normal-mapped) normal. Shared by the renderer's shader and the tests.
//!
//! A texel stores irradiance E on the geometric normal n_g, a unit dominant direction d
//! towards the light and a directionality k = |Σ wᵢ lᵢ| / Σ wᵢ (wᵢ the luminance each sample
//! brought, lᵢ its unit direction): k = 1 is light from one direction, k = 0 light balanced
//! from all sides. The bumped irradiance rescales the directional part by the cosine ratio:
//!
//!   E(n) = E · mix(1, max(0, n·d) / max(ε, n_g·d), k)
//!
//! Exact for a single distant light (k = 1, d = l): E(n) = E⊥ · max(0, n·l).

use glam::{Vec3, Vec4};

/// Floor of n_g·d in [`directional_irradiance`], so a grazing dominant direction cannot blow
/// the ratio up (it costs exactness only for light within 3° of the surface's plane).
pub const DIRECTIONAL_MIN_COS: f32 = 0.05;

/// Irradiance on the (normal-mapped) unit normal `n` of a texel whose baked irradiance is `e`
/// on the unit geometric normal `n_geom`, with `dir` = (dominant direction, directionality).
pub fn directional_irradiance(e: Vec3, dir: Vec4, n: Vec3, n_geom: Vec3) -> Vec3 {
    let d = dir.truncate();
    let k = dir.w.clamp(0.0, 1.0);
    let ratio = n.dot(d).max(0.0) / n_geom.dot(d).max(DIRECTIONAL_MIN_COS);
    e * (1.0 + (ratio - 1.0) * k)
}
