//! Image comparison for reference-image tests: 8-bit display images (PSNR), and linear HDR
//! renders against a reference rendering (e.g. Mitsuba's, `lumel compare`).

use crate::color::luminance;
use crate::hdr_image::HdrImage;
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

/// A linear render against a linear reference of the same view, both tone-mapped with the
/// same exposure and lumel's display pipeline ([`HdrImage::tonemap`]).
#[derive(Clone, Debug, PartialEq)]
pub struct HdrComparison {
    /// The exposure both images were tone-mapped with.
    pub exposure: f32,
    /// PSNR of the two 8-bit sRGB tone-mapped images (dB).
    pub psnr: f64,
    /// Largest 8-bit difference.
    pub max_abs_diff: u8,
    /// RMS difference of linear RGB radiance over every pixel (cd/m²).
    pub rmse: f64,
    /// The same over the pixels that show no emitter (see [`compare_hdr`]).
    pub rmse_surfaces: f64,
    /// How many pixels that is.
    pub surface_pixels: usize,
    /// Mean luminance of the reference over those pixels (cd/m²): the scale of `rmse_surfaces`.
    pub reference_mean_surfaces: f64,
    /// Mean luminance of the render / of the reference over those pixels (1 = same energy).
    pub mean_ratio_surfaces: f64,
}

/// Compares `render` with `reference` (same size): PSNR of the tone-mapped 8-bit images at
/// `exposure`, and RMS errors of linear radiance. Pixels whose reference luminance reaches
/// `emitter_luminance` (light sources seen directly: tone-mapped to white, and only their
/// partly covered edge pixels differ), and their 8 neighbours, are left out of the
/// `*_surfaces` figures; `f32::INFINITY` keeps every pixel.
pub fn compare_hdr(
    render: &HdrImage,
    reference: &HdrImage,
    exposure: f32,
    emitter_luminance: f32,
) -> HdrComparison {
    assert_eq!(
        (render.width, render.height),
        (reference.width, reference.height),
        "compared images differ in size"
    );
    let (a, b) = (render.tonemap(exposure), reference.tonemap(exposure));
    let (w, h) = (reference.width as i64, reference.height as i64);
    let y =
        |img: &HdrImage, i: usize| luminance([img.pixels[i][0], img.pixels[i][1], img.pixels[i][2]]) as f64;
    let emitter: Vec<bool> =
        (0..reference.pixels.len()).map(|i| y(reference, i) >= emitter_luminance as f64).collect();
    let near_emitter = |i: usize| {
        let (x, yy) = ((i as i64) % w, (i as i64) / w);
        (-1..=1).any(|dy| {
            (-1..=1).any(|dx| {
                let (u, v) = (x + dx, yy + dy);
                u >= 0 && v >= 0 && u < w && v < h && emitter[(v * w + u) as usize]
            })
        })
    };
    let sq = |i: usize| -> f64 {
        (0..3).map(|c| (render.pixels[i][c] as f64 - reference.pixels[i][c] as f64).powi(2)).sum::<f64>()
            / 3.0
    };
    let n = reference.pixels.len();
    let rmse = ((0..n).map(sq).sum::<f64>() / n.max(1) as f64).sqrt();
    let surfaces: Vec<usize> = (0..n).filter(|&i| !near_emitter(i)).collect();
    let m = surfaces.len().max(1) as f64;
    let rmse_surfaces = (surfaces.iter().map(|&i| sq(i)).sum::<f64>() / m).sqrt();
    let ref_mean = surfaces.iter().map(|&i| y(reference, i)).sum::<f64>() / m;
    let render_mean = surfaces.iter().map(|&i| y(render, i)).sum::<f64>() / m;
    HdrComparison {
        exposure,
        psnr: psnr(&a, &b),
        max_abs_diff: max_abs_diff(&a, &b),
        rmse,
        rmse_surfaces,
        surface_pixels: surfaces.len(),
        reference_mean_surfaces: ref_mean,
        mean_ratio_surfaces: if ref_mean > 0.0 { render_mean / ref_mean } else { f64::NAN },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hdr_comparison_leaves_emitters_out_of_the_surface_figures() {
        // 4×4 reference at radiance 10, one emitter pixel at 1000; the render is 12 everywhere
        // except the emitter (exact).
        let mut rgb = vec![[10.0f32; 3]; 16];
        rgb[5] = [1000.0; 3];
        let reference = HdrImage::from_rgb(4, 4, &rgb);
        let mut out = vec![[12.0f32; 3]; 16];
        out[5] = [1000.0; 3];
        let render = HdrImage::from_rgb(4, 4, &out);
        let c = compare_hdr(&render, &reference, 0.01, 500.0);
        // Emitter (1,1) and its neighbours (0..=2, 0..=2) are 9 pixels: 7 left.
        assert_eq!(c.surface_pixels, 7);
        assert!((c.rmse_surfaces - 2.0).abs() < 1e-9);
        assert!((c.rmse - (15.0 * 4.0 / 16.0f64).sqrt()).abs() < 1e-9);
        assert!((c.mean_ratio_surfaces - 1.2).abs() < 1e-6);
        assert!(c.psnr.is_finite() && c.psnr > 20.0);
        let same = compare_hdr(&reference, &reference, 0.01, f32::INFINITY);
        assert_eq!((same.psnr, same.rmse, same.surface_pixels), (f64::INFINITY, 0.0, 16));
    }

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
