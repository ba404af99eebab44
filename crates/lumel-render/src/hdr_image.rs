//! Linear radiance images on the CPU: what the HDR target or a reference render holds.

use crate::color::expected_srgb8;

/// Scene-referred linear radiance (cd/m², linear Rec.709 RGB) and coverage (alpha: 0 where
/// nothing was drawn), rows top to bottom: what the HDR target holds before exposure.
#[derive(Clone, Debug, PartialEq)]
pub struct HdrImage {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// RGBA per pixel, rows top to bottom: radiance (cd/m²) and coverage.
    pub pixels: Vec<[f32; 4]>,
}

impl HdrImage {
    /// An opaque image from RGB radiance (e.g. a reference render read from EXR).
    pub fn from_rgb(width: u32, height: u32, rgb: &[[f32; 3]]) -> Self {
        assert_eq!(rgb.len(), width as usize * height as usize, "HdrImage::from_rgb: wrong pixel count");
        Self { width, height, pixels: rgb.iter().map(|c| [c[0], c[1], c[2], 1.0]).collect() }
    }

    /// Pixel (x, y), row y from the top.
    pub fn get(&self, x: u32, y: u32) -> [f32; 4] {
        self.pixels[(y * self.width + x) as usize]
    }

    /// RGB radiance of every pixel, rows top to bottom.
    pub fn rgb(&self) -> Vec<[f32; 3]> {
        self.pixels.iter().map(|p| [p[0], p[1], p[2]]).collect()
    }

    /// The mean of each `factor`×`factor` block (radiance and coverage): a box filter over each
    /// output pixel, as a path tracer's box reconstruction filter gives. The size must divide.
    pub fn downsample(&self, factor: u32) -> Self {
        assert!(
            factor > 0 && self.width.is_multiple_of(factor) && self.height.is_multiple_of(factor),
            "downsample: size"
        );
        if factor == 1 {
            return self.clone();
        }
        let (w, h) = (self.width / factor, self.height / factor);
        let n = (factor * factor) as f64;
        let mut pixels = Vec::with_capacity((w * h) as usize);
        for y in 0..h {
            for x in 0..w {
                let mut s = [0.0f64; 4];
                for dy in 0..factor {
                    for dx in 0..factor {
                        let p = self.get(x * factor + dx, y * factor + dy);
                        (0..4).for_each(|c| s[c] += p[c] as f64);
                    }
                }
                pixels.push(s.map(|v| (v / n) as f32));
            }
        }
        Self { width: w, height: h, pixels }
    }

    /// Exposure, Khronos PBR Neutral and sRGB encoding on the CPU ([`crate::color`], which the
    /// tone map shader mirrors), opaque; pixels with no coverage are radiance 0 (black).
    pub fn tonemap(&self, exposure: f32) -> image::RgbaImage {
        image::RgbaImage::from_fn(self.width, self.height, |x, y| {
            let p = self.get(x, y);
            let [r, g, b] = expected_srgb8([p[0], p[1], p[2]], exposure);
            image::Rgba([r, g, b, 255])
        })
    }
}
