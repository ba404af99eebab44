//! Colour conventions shared by every stage: Rec.709 luminance and the sRGB transfer function.

/// Rec.709 relative luminance weights.
pub const LUMA: [f32; 3] = [0.2126, 0.7152, 0.0722];

/// Rec.709 relative luminance of a linear RGB colour (`[f32; 3]` or a `glam::Vec3`).
pub fn luminance(c: impl Into<[f32; 3]>) -> f32 {
    let c: [f32; 3] = c.into();
    LUMA[0] * c[0] + LUMA[1] * c[1] + LUMA[2] * c[2]
}

/// sRGB transfer function (IEC 61966-2-1), encoded → linear.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// sRGB transfer function, linear → encoded; input clamped to [0, 1].
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.003_130_8 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_and_luminance_weights_sum_to_one() {
        for i in 0..=255 {
            let c = i as f32 / 255.0;
            assert!((linear_to_srgb(srgb_to_linear(c)) - c).abs() < 1e-5, "{c}");
        }
        assert!((luminance([1.0, 1.0, 1.0]) - 1.0).abs() < 1e-6);
        // Clamped: 1.055 − 0.055 is 1 within an f32 step.
        assert!((linear_to_srgb(2.0) - 1.0).abs() < 1e-6);
    }
}
