//! Colour conventions shared by the shaders and the tests, in plain Rust.
//!
//! Pipeline: HDR target holds scene radiance L (cd/m², linear Rec.709) → × exposure →
//! Khronos PBR Neutral tone map → sRGB encoding (by the Rgba8UnormSrgb target, or in the
//! shader for non-sRGB swapchains). `passes/tonemap/shader.wgsl` mirrors [`pbr_neutral`] line by line.

use std::f32::consts::PI;

pub use lumel_scene::color::{linear_to_srgb, luminance, srgb_to_linear, LUMA};

/// Linear value that [`auto_exposure`](crate::exposure::auto_exposure) maps the median texel to.
pub const MIDDLE_GREY: f32 = 0.18;

/// Khronos PBR Neutral tone map (Khronos 3D Commerce, 2024). Chosen because it keeps base
/// colours true under "neutral" lighting — up to ~0.76 it is the identity minus a small toe —
/// so an unlit preview (E = π) shows materials at their authored colour, and only highlights
/// are compressed (with a little desaturation) towards 1.
pub fn pbr_neutral(c: [f32; 3]) -> [f32; 3] {
    const START: f32 = 0.8 - 0.04;
    const DESAT: f32 = 0.15;
    let x = c[0].min(c[1]).min(c[2]);
    let offset = if x < 0.08 { x - 6.25 * x * x } else { 0.04 };
    let mut c = c.map(|v| v - offset);
    let peak = c[0].max(c[1]).max(c[2]);
    if peak < START {
        return c;
    }
    let d = 1.0 - START;
    let new_peak = 1.0 - d * d / (peak + d - START);
    c = c.map(|v| v * new_peak / peak);
    let g = 1.0 - 1.0 / (DESAT * (peak - new_peak) + 1.0);
    c.map(|v| v * (1.0 - g) + new_peak * g)
}

/// Display value (linear, before sRGB encoding) of scene radiance `l` at `exposure`.
pub fn display_linear(l: [f32; 3], exposure: f32) -> [f32; 3] {
    pbr_neutral(l.map(|v| (v * exposure).max(0.0))).map(|v| v.clamp(0.0, 1.0))
}

/// The 8-bit sRGB pixel the renderer should produce for scene radiance `l`.
pub fn expected_srgb8(l: [f32; 3], exposure: f32) -> [u8; 3] {
    display_linear(l, exposure).map(|v| (linear_to_srgb(v) * 255.0).round() as u8)
}

/// Radiance of a Lambertian surface of albedo `rho` under irradiance `e` (lux): ρ·E/π.
pub fn lambert_radiance(rho: [f32; 3], e: [f32; 3]) -> [f32; 3] {
    [rho[0] * e[0] / PI, rho[1] * e[1] / PI, rho[2] * e[2] / PI]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neutral_is_near_identity_below_the_shoulder() {
        let c = pbr_neutral([0.5, 0.5, 0.5]);
        assert!((c[0] - 0.46).abs() < 1e-6);
        let hi = pbr_neutral([100.0, 100.0, 100.0]);
        assert!(hi[0] < 1.0 && hi[0] > 0.99);
    }

    #[test]
    fn srgb_round_trip() {
        for i in 0..=255 {
            let v = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(v)) - v).abs() < 1e-5);
        }
    }
}
