//! Seam stitching after the bake: along every smooth edge where two charts meet, within one
//! page or across two (another material, another page of the same one), the bilinear values
//! read on both sides are pulled together, so chart borders do not show as lines. Creases
//! (normals that differ at an end of the edge) keep their discontinuity.
//!
//! Each seam is sampled twice per texel; a few relaxation sweeps move both sides' reads to
//! their mean by the least weighted change of their four taps. Texels whose centres lie
//! outside the chart (the ring the raster adds for bilinear taps) are cheap to change, texels
//! inside it dear: the correction goes into the ring, which only reads within half a texel of
//! the border, so the chart's interior keeps its baked values and the border reads what the
//! other side holds, as one chart across the seam would.

pub mod edges;

use edges::PagePoint;
use glam::{Vec2, Vec3};
use lumel_atlas::Atlas;
use lumel_scene::Lightmap;

/// Cost of changing a texel whose centre is inside its chart, relative to a ring texel.
const INSIDE_COST: f32 = 1000.0;

/// A bilinear read of one page: (texel index, weight, gain) per tap, the gains being the
/// least-weighted-norm change of each tap per unit change of the read value.
#[derive(Clone, Copy, Debug)]
struct Read {
    page: usize,
    taps: [(usize, f32, f32); 4],
}

impl Read {
    fn new(atlas: &Atlas, lm: &Lightmap, at: PagePoint) -> Self {
        let page = &atlas.pages[at.page];
        let taps = taps(lm, at.p).map(|(x, y, w)| {
            let inside = page.sample(x, y).is_some_and(|s| s.inside);
            ((y * lm.width + x) as usize, w, if inside { INSIDE_COST } else { 1.0 })
        });
        let norm: f32 = taps.iter().map(|&(_, w, c)| w * w / c).sum();
        let taps = taps.map(|(i, w, c)| (i, w, if norm > 0.0 { w / c / norm } else { 0.0 }));
        Read { page: at.page, taps }
    }

    fn value(&self, pages: &[Lightmap]) -> Vec3 {
        let lm = &pages[self.page];
        self.taps.iter().map(|&(i, w, _)| Vec3::from(lm.texels[i]) * w).sum()
    }

    /// Moves the read value by `d` (texels stay non-negative).
    fn nudge(&self, pages: &mut [Lightmap], d: Vec3) {
        let lm = &mut pages[self.page];
        for &(i, _, g) in &self.taps {
            lm.texels[i] = (Vec3::from(lm.texels[i]) + d * g).max(Vec3::ZERO).to_array();
        }
    }
}

/// Stitches the bilinear pages of `atlas` (`pages` in atlas order) with `sweeps` relaxation
/// sweeps; returns the number of seam edges (0 when `sweeps` is 0: nothing is done).
pub fn stitch(atlas: &Atlas, pages: &mut [Lightmap], sweeps: u32) -> usize {
    if sweeps == 0 {
        return 0;
    }
    let (reads, seams) = seam_reads(atlas, pages);
    for _ in 0..sweeps {
        for [a, b] in &reads {
            let (va, vb) = (a.value(pages), b.value(pages));
            let target = (va + vb) * 0.5;
            a.nudge(pages, target - va);
            b.nudge(pages, target - vb);
        }
    }
    seams
}

/// The pairs of reads that must agree, in a fixed order (the sweeps' order decides the bytes).
fn seam_reads(atlas: &Atlas, pages: &[Lightmap]) -> (Vec<[Read; 2]>, usize) {
    let (mut samples, seams) = edges::seam_samples(atlas);
    let key = |s: &[PagePoint; 2]| (s[0].page, s[1].page, [s[0].p.y, s[0].p.x, s[1].p.y, s[1].p.x]);
    samples.sort_by(|x, y| {
        let ((pa, pb, a), (qa, qb, b)) = (key(x), key(y));
        (pa, pb).cmp(&(qa, qb)).then_with(|| {
            a.iter()
                .zip(&b)
                .map(|(u, v)| u.total_cmp(v))
                .find(|o| o.is_ne())
                .unwrap_or(std::cmp::Ordering::Equal)
        })
    });
    let reads = samples.iter().map(|s| s.map(|at| Read::new(atlas, &pages[at.page], at))).collect();
    (reads, seams)
}

/// The four bilinear taps (x, y, weight) of texel-space point `p`, clamped to the page.
fn taps(lm: &Lightmap, p: Vec2) -> [(u32, u32, f32); 4] {
    let q = p - 0.5;
    let (x, y) = (q.x.floor(), q.y.floor());
    let (fx, fy) = (q.x - x, q.y - y);
    let clamp = |v: f32, hi: u32| (v.max(0.0) as u32).min(hi - 1);
    let at = |dx: f32, dy: f32, w: f32| (clamp(x + dx, lm.width), clamp(y + dy, lm.height), w);
    [
        at(0.0, 0.0, (1.0 - fx) * (1.0 - fy)),
        at(1.0, 0.0, fx * (1.0 - fy)),
        at(0.0, 1.0, (1.0 - fx) * fy),
        at(1.0, 1.0, fx * fy),
    ]
}

#[cfg(test)]
mod tests;
