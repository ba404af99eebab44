//! Image comparison for reference-image tests.

use image::RgbaImage;

fn check(a: &RgbaImage, b: &RgbaImage) {
    assert_eq!(a.dimensions(), b.dimensions(), "compared images differ in size");
}

/// Mean squared error over RGB (alpha ignored), in 8-bit units².
pub fn mse(a: &RgbaImage, b: &RgbaImage) -> f64 {
    check(a, b);
    let n = (a.width() as u64 * a.height() as u64 * 3).max(1) as f64;
    let sum: f64 = a
        .pixels()
        .zip(b.pixels())
        .flat_map(|(p, q)| (0..3).map(move |c| p[c] as f64 - q[c] as f64))
        .map(|d| d * d)
        .sum();
    sum / n
}

/// Peak signal-to-noise ratio over RGB in dB (255 peak); `f64::INFINITY` for identical images.
/// Panics if the sizes differ.
pub fn psnr(a: &RgbaImage, b: &RgbaImage) -> f64 {
    let e = mse(a, b);
    if e == 0.0 {
        f64::INFINITY
    } else {
        10.0 * (255.0 * 255.0 / e).log10()
    }
}

/// Largest per-channel RGB difference.
pub fn max_abs_diff(a: &RgbaImage, b: &RgbaImage) -> u8 {
    check(a, b);
    a.pixels().zip(b.pixels()).flat_map(|(p, q)| (0..3).map(move |c| p[c].abs_diff(q[c]))).max().unwrap_or(0)
}

/// |a − b| per channel × `gain`, opaque, for looking at where two images differ.
pub fn diff_image(a: &RgbaImage, b: &RgbaImage, gain: f32) -> RgbaImage {
    check(a, b);
    RgbaImage::from_fn(a.width(), a.height(), |x, y| {
        let (p, q) = (a.get_pixel(x, y), b.get_pixel(x, y));
        let d = |c: usize| ((p[c].abs_diff(q[c]) as f32 * gain).min(255.0)) as u8;
        image::Rgba([d(0), d(1), d(2), 255])
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn psnr_of_known_error() {
        let a = RgbaImage::from_pixel(4, 4, image::Rgba([100, 100, 100, 255]));
        let mut b = a.clone();
        assert_eq!(psnr(&a, &b), f64::INFINITY);
        b.pixels_mut().for_each(|p| p[0] = 110); // MSE = 100/3
        assert!((psnr(&a, &b) - 10.0 * (255.0f64 * 255.0 * 3.0 / 100.0).log10()).abs() < 1e-9);
        assert_eq!(max_abs_diff(&a, &b), 10);
    }
}
