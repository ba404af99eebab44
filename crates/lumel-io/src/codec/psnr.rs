//! How far a lightmap encoding is from its source: multi-exposure PSNR (mPSNR) and PSNR
//! relative to the peak, over every page of a scene.
//!
//! mPSNR (Munkberg et al., "High dynamic range texture compression for graphics hardware",
//! 2006), the usual measure of HDR texture codecs: both images are shown at 13 exposures a stop
//! apart, from the scene's peak P at white down to P / 2¹² at white, each through
//! T(x) = 255 · clamp((2ᶜ x / P)^(1/2.2), 0, 1) (not rounded), and
//! mPSNR = 10 log₁₀(255² / MSE) with MSE the mean squared difference over exposures, texels and
//! channels. It weighs a relative error alike in the sun and in the shade, down to 12 stops
//! under the peak. PSNR relative to the peak is 10 log₁₀(P² / MSE) on linear values, which
//! only sees the bright end. Texels that are black in the source on every channel (the unused
//! space between charts) are left out.

/// Exposures of the mPSNR: 2⁰ … 2¹² over the peak.
pub const EXPOSURES: std::ops::RangeInclusive<i32> = 0..=12;
const GAMMA: f64 = 2.2;

/// The two figures for one encoding of a scene's pages.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Psnr {
    /// Multi-exposure PSNR in dB (`f64::INFINITY` when the decode is exact).
    pub mpsnr: f64,
    /// PSNR of linear values relative to the peak, in dB.
    pub peak_psnr: f64,
    /// Texels compared.
    pub texels: usize,
}

/// A page's texels: (source, decoded).
pub type PagePair<'a> = (&'a [[f32; 3]], &'a [[f32; 3]]);

/// [`Psnr`] of `decoded` against `source`, page by page (same lengths within a pair), the peak
/// taken over all source pages.
pub fn hdr_psnr(pairs: &[PagePair]) -> Psnr {
    let peak = pairs
        .iter()
        .flat_map(|(s, _)| s.iter().flatten())
        .copied()
        .filter(|c| c.is_finite())
        .fold(0.0f32, f32::max)
        .max(f32::MIN_POSITIVE) as f64;
    let tone = |x: f64, c: i32| 255.0 * ((x.max(0.0) * (c as f64).exp2() / peak).powf(1.0 / GAMMA)).min(1.0);
    let (mut multi, mut linear, mut n) = (0.0f64, 0.0f64, 0usize);
    for (source, decoded) in pairs {
        for (s, d) in source.iter().zip(decoded.iter()) {
            if s.iter().all(|&c| c <= 0.0 || !c.is_finite()) {
                continue;
            }
            n += 1;
            for ch in 0..3 {
                let (a, b) = (s[ch] as f64, if d[ch].is_finite() { d[ch] as f64 } else { 0.0 });
                linear += (a - b) * (a - b);
                for c in EXPOSURES {
                    let e = tone(a, c) - tone(b, c);
                    multi += e * e;
                }
            }
        }
    }
    let samples = (n * 3).max(1) as f64;
    let exposures = EXPOSURES.count() as f64;
    let db = |signal: f64, mse: f64| if mse > 0.0 { 10.0 * (signal / mse).log10() } else { f64::INFINITY };
    Psnr {
        mpsnr: db(255.0 * 255.0, multi / (samples * exposures)),
        peak_psnr: db(peak * peak, linear / samples),
        texels: n,
    }
}

/// A texel as the renderer holds it in an Rgba16Float page (negatives and NaN 0, clamped at the
/// half-float maximum, rounded to half).
pub fn to_f16(t: [f32; 3]) -> [f32; 3] {
    t.map(|v| half::f16::from_f32(if v.is_nan() { 0.0 } else { v.clamp(0.0, 65504.0) }).to_f32())
}
