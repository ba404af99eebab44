//! The bake report's per-page images: the page with its chart outlines, charts in false colour
//! and the texel-density heat map.

use anyhow::{Context, Result};
use lumel_atlas::{Atlas, Page};
use std::collections::BTreeSet;

/// Colour of texels no triangle owns, in the chart image.
const NO_CHART: [u8; 3] = [0, 0, 0];
/// Colour of texels with no density (no owner, or a triangle without area).
const NO_DENSITY: [u8; 3] = [48, 48, 48];

/// The diverging colour map of log₂(ratio) / 2 ∈ [−1, 1] (¼ … 4), as (position, sRGB).
pub const DENSITY_STOPS: [(f32, [u8; 3]); 5] = [
    (-1.0, [33, 102, 172]),
    (-0.5, [103, 169, 207]),
    (0.0, [247, 247, 247]),
    (0.5, [239, 138, 98]),
    (1.0, [178, 24, 43]),
];

/// Distinct colour of chart `id`: an odd multiplier is a bijection of 18-bit numbers, so the
/// first 2¹⁸ charts of a page get different colours, neighbours' far apart; every channel
/// ≥ 64, never the background's black.
pub fn chart_colour(id: u32) -> [u8; 3] {
    let bits = id.wrapping_mul(0x2F5A7) & 0x3FFFF;
    [bits >> 12, bits >> 6, bits].map(|c| 64 + 3 * (c & 63) as u8)
}

/// Charts on a page (distinct chart ids of its triangles).
pub fn chart_count(page: &Page) -> usize {
    let ids: BTreeSet<u32> = (0..page.footprints.len() as u32).map(|t| page.chart(t)).collect();
    ids.len()
}

/// An RGB8 image of `pixel(x, y)` as PNG bytes.
pub fn png(width: u32, height: u32, pixel: impl Fn(u32, u32) -> [u8; 3]) -> Result<Vec<u8>> {
    let img = image::RgbImage::from_fn(width, height, |x, y| image::Rgb(pixel(x, y)));
    let mut out = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png).context("PNG encoding")?;
    Ok(out)
}

/// Longest side the outlined page is drawn at: smaller pages are scaled up by a whole factor
/// to about it, so outlines stay thin beside small charts.
const OUTLINED_SIDE: u32 = 1024;

/// `preview`, page `page` as `lumel bake` previews it ([`lumel_io::codec::hdr::tonemap_rgb8`]),
/// scaled up by a whole factor to about [`OUTLINED_SIDE`], with its charts outlined in yellow
/// ([`lumel_atlas::chart_outline`]).
pub fn outlines_png(scene: &lumel_scene::Scene, page: usize, preview: &image::RgbImage) -> Result<Vec<u8>> {
    use lumel_atlas::chart_outline::{chart_outlines, outlined};
    let scale = (OUTLINED_SIDE / preview.width().max(preview.height()).max(1)).max(1);
    let img = outlined(preview, scale, &chart_outlines(scene, page));
    png(img.width(), img.height(), |x, y| img.get_pixel(x, y).0)
}

/// Each texel in the colour of its owner triangle's chart; black where no triangle owns it.
pub fn charts_png(page: &Page) -> Result<Vec<u8>> {
    png(page.width, page.height, |x, y| page.owner(x, y).map_or(NO_CHART, |t| chart_colour(page.chart(t))))
}

/// A page's texel density: per batch triangle, its world-space texel size over the target.
pub struct Density {
    /// Per batch triangle; `None` for one without area in the world or on the page.
    pub ratio: Vec<Option<f32>>,
    /// True when the ratios are against the layout's target texel size; false when against
    /// the page's median texel size (layouts without a target).
    pub against_target: bool,
}

impl Density {
    pub fn of(atlas: &Atlas, page: usize) -> Self {
        let p = &atlas.pages[page];
        let mesh = &atlas.scene.meshes[p.batch];
        let size: Vec<Option<f32>> = mesh
            .indices
            .chunks_exact(3)
            .zip(&p.footprints)
            .map(|(t, f)| {
                let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[t[i] as usize]);
                let world = 0.5 * (b - a).cross(c - a).length();
                let texels = 0.5 * (f[1] - f[0]).perp_dot(f[2] - f[0]).abs();
                (world > 0.0 && texels > 0.0).then(|| (world / texels).sqrt())
            })
            .collect();
        if p.target_texel_size.len() == size.len() {
            let ratio = size.iter().zip(&p.target_texel_size).map(|(s, t)| s.map(|s| s / t)).collect();
            return Self { ratio, against_target: true };
        }
        let median = median(size.iter().flatten().copied().collect()).unwrap_or(1.0);
        Self { ratio: size.iter().map(|s| s.map(|s| s / median)).collect(), against_target: false }
    }

    pub fn against(&self) -> &'static str {
        if self.against_target {
            "target"
        } else {
            "page median"
        }
    }

    /// (min, median, max) of the ratios over the page's triangles.
    pub fn stats(&self) -> Option<(f32, f32, f32)> {
        let r: Vec<f32> = self.ratio.iter().flatten().copied().collect();
        let min = r.iter().copied().reduce(f32::min)?;
        let max = r.iter().copied().reduce(f32::max)?;
        Some((min, median(r)?, max))
    }
}

fn median(mut v: Vec<f32>) -> Option<f32> {
    if v.is_empty() {
        return None;
    }
    let k = v.len() / 2;
    let (_, m, _) = v.select_nth_unstable_by(k, f32::total_cmp);
    Some(*m)
}

/// The colour of a density ratio on the diverging map (¼ and 4 at its ends).
pub fn density_colour(ratio: f32) -> [u8; 3] {
    let t = (ratio.log2() / 2.0).clamp(-1.0, 1.0);
    let k = DENSITY_STOPS.iter().position(|(p, _)| *p >= t).unwrap_or(DENSITY_STOPS.len() - 1).max(1);
    let ((p0, c0), (p1, c1)) = (DENSITY_STOPS[k - 1], DENSITY_STOPS[k]);
    let f = ((t - p0) / (p1 - p0)).clamp(0.0, 1.0);
    [0, 1, 2].map(|i| (c0[i] as f32 + f * (c1[i] as f32 - c0[i] as f32)).round() as u8)
}

/// Each texel in the colour of its owner triangle's density ratio.
pub fn density_png(page: &Page, d: &Density) -> Result<Vec<u8>> {
    png(page.width, page.height, |x, y| {
        let ratio = page.owner(x, y).and_then(|t| d.ratio.get(t as usize).copied().flatten());
        ratio.filter(|r| r.is_finite()).map_or(NO_DENSITY, density_colour)
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_colours_differ_and_are_not_the_background() {
        let colours: BTreeSet<[u8; 3]> = (0..1 << 18).map(chart_colour).collect();
        assert_eq!(colours.len(), 1 << 18);
        assert!(!colours.contains(&NO_CHART));
    }

    #[test]
    fn the_density_map_is_white_at_one_and_its_ends_beyond() {
        assert_eq!(density_colour(1.0), [247, 247, 247]);
        assert_eq!(density_colour(0.25), [33, 102, 172]);
        assert_eq!(density_colour(100.0), [178, 24, 43]);
        assert_eq!(density_colour(2.0), [239, 138, 98]);
    }
}
