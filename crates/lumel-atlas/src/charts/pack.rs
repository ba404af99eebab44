//! Packing: each chart is rasterised conservatively at the texel density, then placed at the
//! first position of a page (row-major scan) where its covered texels, dilated by the padding,
//! meet no other chart's; 0° and 90° are tried; a new page opens when none has room. Charts
//! are kept as runs of covered texels per row, so they nest into each other's concavities
//! and holes, not only beside their bounding boxes.

use crate::layout::{closest_point, for_covered};
use glam::Vec2;

/// A chart in texel units, its origin snapped to a texel, with one texel of margin all round.
#[derive(Clone)]
pub struct ChartRaster {
    /// Width in texels, margin included.
    pub width: u32,
    /// Height in texels, margin included.
    pub height: u32,
    /// Per corner of each chart triangle, in the raster's texel coordinates.
    pub footprints: Vec<[Vec2; 3]>,
    /// Per texel the chart triangle owning it (covered texels and the ring of one texel
    /// around them), `u32::MAX` elsewhere.
    pub owner: Vec<u32>,
    /// Runs of covered texels: (row, first, last), row-major.
    pub runs: Vec<[u32; 3]>,
    /// Texels the chart's triangles cover.
    pub covered: u64,
    /// Texel position = `rotate(uv / texel_size) + shift` (before placement).
    pub rotated: bool,
    /// The offset of that formula, texels.
    pub shift: Vec2,
}

/// Rotates (x, y) by 90° when asked.
pub fn rotate(v: Vec2, rotated: bool) -> Vec2 {
    if rotated {
        Vec2::new(-v.y, v.x)
    } else {
        v
    }
}

/// Rasterises a chart whose vertices sit at `uv` (world units) at `texel_size`: footprints,
/// covered runs and counts; [`owners`] adds the texel ownership once a rotation is chosen.
pub fn rasterise(uv: &[Vec2], tris: &[[u32; 3]], texel_size: f32, rotated: bool) -> ChartRaster {
    let scaled: Vec<Vec2> = uv.iter().map(|&v| rotate(v / texel_size, rotated)).collect();
    let lo = scaled.iter().fold(Vec2::splat(f32::INFINITY), |a, &b| a.min(b));
    let hi = scaled.iter().fold(Vec2::splat(f32::NEG_INFINITY), |a, &b| a.max(b));
    let shift = Vec2::ONE - lo.floor();
    let width = (hi + shift).x.ceil() as u32 + 1;
    let height = (hi + shift).y.ceil() as u32 + 1;
    let footprints: Vec<[Vec2; 3]> = tris.iter().map(|t| t.map(|i| scaled[i as usize] + shift)).collect();
    let mut covered = vec![false; (width * height) as usize];
    for t in &footprints {
        for_covered(t, |x, y| covered[(y as u32 * width + x as u32) as usize] = true);
    }
    let mut runs: Vec<[u32; 3]> = Vec::new();
    let mut count = 0;
    for y in 0..height {
        for x in 0..width {
            if !covered[(y * width + x) as usize] {
                continue;
            }
            count += 1;
            match runs.last_mut() {
                Some(r) if r[0] == y && r[2] + 1 == x => r[2] = x,
                _ => runs.push([y, x, x]),
            }
        }
    }
    ChartRaster { width, height, footprints, owner: Vec::new(), runs, covered: count, rotated, shift }
}

/// Fills `c.owner`: every covered texel and the ring of one texel around them (each bilinear
/// tap of a covered point) gets its nearest chart triangle.
pub fn owners(c: &mut ChartRaster) {
    let (width, height) = (c.width, c.height);
    let n = (width * height) as usize;
    let mut owned = vec![false; n];
    for &[y, a, b] in &c.runs {
        for yy in y.saturating_sub(1)..=(y + 1).min(height - 1) {
            for xx in a.saturating_sub(1)..=(b + 1).min(width - 1) {
                owned[(yy * width + xx) as usize] = true;
            }
        }
    }
    let mut dist = vec![f32::INFINITY; n];
    let mut owner = vec![u32::MAX; n];
    for (i, t) in c.footprints.iter().enumerate() {
        // Nearest triangle for every owned texel within a texel of this one's box.
        let tlo = (t[0].min(t[1]).min(t[2]) - 1.5).max(Vec2::ZERO);
        let thi = (t[0].max(t[1]).max(t[2]) + 1.5).min(Vec2::new(width as f32, height as f32) - 1.0);
        for y in tlo.y as u32..=thi.y as u32 {
            for x in tlo.x as u32..=thi.x as u32 {
                let k = (y * width + x) as usize;
                if !owned[k] || dist[k] == 0.0 {
                    continue;
                }
                let d = closest_point_or_inside(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), t);
                if d < dist[k] {
                    dist[k] = d;
                    owner[k] = i as u32;
                }
            }
        }
    }
    c.owner = owner;
}

/// Distance from `c` to triangle `t` (0 inside).
fn closest_point_or_inside(c: Vec2, t: &[Vec2; 3]) -> f32 {
    let b = crate::layout::barycentric(c, t[0], t[1], t[2]);
    if b.iter().all(|&w| w >= 0.0) {
        return 0.0;
    }
    closest_point(c, t[0], t[1], t[2]).distance(c)
}

/// A page being filled: per row a bitset of texels blocked (covered, dilated by the padding).
pub struct PageBits {
    /// Side of the square page, texels.
    pub size: u32,
    words: usize,
    blocked: Vec<u64>,
    /// Per row, its longest run of free texels: rows that cannot hold a chart's row are
    /// skipped without scanning.
    free_run: Vec<u32>,
    /// Extent (width, height) of what is placed, texels.
    pub used: (u32, u32),
    /// Charts that did not fit, counted by the packer to give up on a full page.
    pub failures: u32,
}

impl PageBits {
    /// An empty `size` × `size` page.
    pub fn new(size: u32) -> Self {
        let words = size.div_ceil(64) as usize;
        Self {
            size,
            words,
            blocked: vec![0; words * size as usize],
            free_run: vec![size; size as usize],
            used: (0, 0),
            failures: 0,
        }
    }

    /// Last blocked texel in row `y`, columns `a..=b`.
    fn last_blocked(&self, y: u32, a: u32, b: u32) -> Option<u32> {
        let row = &self.blocked[y as usize * self.words..][..self.words];
        let (wa, wb) = ((a / 64) as usize, (b / 64) as usize);
        for w in (wa..=wb).rev() {
            let mut bits = row[w];
            if w == wb && b % 64 != 63 {
                bits &= (1u64 << (b % 64 + 1)) - 1;
            }
            if w == wa {
                bits &= !0u64 << (a % 64);
            }
            if bits != 0 {
                return Some(w as u32 * 64 + 63 - bits.leading_zeros());
            }
        }
        None
    }

    /// Longest run of free texels in row `y`.
    fn longest_free(&self, y: u32) -> u32 {
        let row = &self.blocked[y as usize * self.words..][..self.words];
        let (mut best, mut run) = (0u32, 0u32);
        for (w, &word) in row.iter().enumerate() {
            let bits = (self.size - 64 * w as u32).min(64);
            match word {
                0 => run += bits,
                _ => {
                    for b in 0..bits {
                        if word >> b & 1 == 0 {
                            run += 1;
                        } else {
                            best = best.max(run);
                            run = 0;
                        }
                    }
                }
            }
            best = best.max(run);
        }
        best
    }

    /// First position (row-major) where the chart fits, as (x, y).
    pub fn fit(&self, c: &ChartRaster) -> Option<(u32, u32)> {
        self.fit_above(c, u32::MAX)
    }

    /// [`PageBits::fit`] among positions whose bottom `y + height` is below `bottom`.
    pub fn fit_above(&self, c: &ChartRaster, bottom: u32) -> Option<(u32, u32)> {
        if c.width > self.size || c.height > self.size {
            return None;
        }
        let last = (self.size - c.height).min(bottom.saturating_sub(c.height + 1));
        if bottom <= c.height {
            return None;
        }
        'row: for y in 0..=last {
            for &[r, a, b] in &c.runs {
                if self.free_run[(y + r) as usize] < b - a + 1 {
                    continue 'row;
                }
            }
            let mut x = 0;
            'scan: while x + c.width <= self.size {
                for &[r, a, b] in &c.runs {
                    if let Some(hit) = self.last_blocked(y + r, x + a, x + b) {
                        x = hit + 1 - a;
                        continue 'scan;
                    }
                }
                return Some((x, y));
            }
        }
        None
    }

    /// Blocks the chart's covered texels, dilated by `padding` texels, at (x, y).
    pub fn place(&mut self, c: &ChartRaster, x: u32, y: u32, padding: u32) {
        for &[r, a, b] in &c.runs {
            let y0 = (y + r).saturating_sub(padding);
            let y1 = (y + r + padding).min(self.size - 1);
            let x0 = (x + a).saturating_sub(padding);
            let x1 = (x + b + padding).min(self.size - 1);
            for yy in y0..=y1 {
                let row = &mut self.blocked[yy as usize * self.words..][..self.words];
                for w in x0 / 64..=x1 / 64 {
                    let lo = if w == x0 / 64 { x0 % 64 } else { 0 };
                    let hi = if w == x1 / 64 { x1 % 64 } else { 63 };
                    row[w as usize] |= (!0u64 >> (63 - hi)) & (!0u64 << lo);
                }
            }
        }
        let rows = c.runs.iter().map(|r| r[0]);
        let (lo, hi) = (rows.clone().min().unwrap_or(0), rows.max().unwrap_or(0));
        for yy in (y + lo).saturating_sub(padding)..=(y + hi + padding).min(self.size - 1) {
            self.free_run[yy as usize] = self.longest_free(yy);
        }
        self.used = (self.used.0.max(x + c.width), self.used.1.max(y + c.height));
    }
}
