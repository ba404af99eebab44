//! The atlas: batched meshes with lightmap UVs, and per page the texel → surface-point map.

use glam::Vec2;
use lumel_scene::{LightmapFilter, Scene};

/// What a texel stands for: a point on one triangle of its page's batch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TexelSample {
    /// Triangle index within the batch mesh.
    pub triangle: u32,
    /// Barycentrics of the sample point (weights of vertices 0, 1, 2); the point is on the triangle.
    pub bary: [f32; 3],
    /// True when the texel centre lies inside the triangle's footprint (baked at the point it
    /// maps to); false for texels of the cell outside it, filled from the nearest point.
    pub inside: bool,
}

/// How texels are assigned to triangles.
#[derive(Clone, Debug)]
pub enum Ownership {
    /// The paper's G.L: a k×k grid of square cells of `cell` texels, triangle i in cell i.
    Grid {
        /// Cells per side.
        k: u32,
        /// Texels per cell side.
        cell: u32,
        /// Triangles of the batch; cells from this index on are unused.
        triangles: u32,
    },
    /// Chart atlases: per texel (row-major) the owning triangle or `u32::MAX`, and per batch
    /// triangle its chart. Every texel a bilinear tap of a chart can read has an owner.
    Raster {
        /// Per texel, row-major: the owning batch triangle, or `u32::MAX`.
        owner: Vec<u32>,
        /// Per batch triangle: its chart, numbered per page.
        chart: Vec<u32>,
    },
}

/// One lightmap page: a texture of `width × height` texels bound by one batch.
#[derive(Clone, Debug)]
pub struct Page {
    /// Width in texels.
    pub width: u32,
    /// Height in texels.
    pub height: u32,
    /// Index of the batch (mesh of [`Atlas::scene`]) that draws with this page.
    pub batch: usize,
    /// Which triangle each texel belongs to.
    pub ownership: Ownership,
    /// Per batch triangle, its corners in texel coordinates (x right, y down).
    pub footprints: Vec<[Vec2; 3]>,
    /// Per batch triangle, the world units per texel the layout aimed at; empty when it has
    /// no target (grid cells, from-file pages kept at the file's lightmap size).
    pub target_texel_size: Vec<f32>,
    /// How the renderer must sample this page.
    pub filter: LightmapFilter,
}

/// The atlas of a scene: its batched, UV2-mapped copy and the layout of each page.
#[derive(Clone, Debug)]
pub struct Atlas {
    /// The scene re-batched: one mesh per batch, `uv1` set, each material's `lightmap` pointing
    /// at its page; `lightmaps` still empty (the baker fills them).
    pub scene: Scene,
    /// One page per batch, in batch order.
    pub pages: Vec<Page>,
    /// Vertices of the input meshes.
    pub vertices_in: usize,
    /// Vertices of the batches, after vertices were split along chart (or cell) edges.
    pub vertices_out: usize,
    /// Charts laid out (grid mode: one per triangle).
    pub charts: usize,
    /// Texels whose square overlaps a triangle footprint, over all pages.
    pub covered_texels: u64,
    /// From-file mode: the check of the file's TEXCOORD_1 (also when it fell back).
    pub uv2: Option<crate::Uv2Report>,
    /// Meshes with a [`lumel_scene::Motion`]: not laid out nor baked, put back after the bake.
    pub moving: Vec<lumel_scene::Mesh>,
    /// Trailing meshes of `scene` (one material each, also trailing) that only cast shadows:
    /// billboard cards, with no page; `lumel_bake::baked_scene` drops them.
    pub shadow_cards: usize,
}

impl Atlas {
    /// Useful texels: covered by a footprint ÷ all page texels.
    pub fn utilisation(&self) -> f64 {
        let all: u64 = self.pages.iter().map(|p| p.texel_count() as u64).sum();
        self.covered_texels as f64 / all.max(1) as f64
    }
}

impl Page {
    /// `width × height`.
    pub fn texel_count(&self) -> usize {
        (self.width * self.height) as usize
    }

    /// The chart of batch triangle `t` (numbered per page; grid: one chart per triangle).
    pub fn chart(&self, t: u32) -> u32 {
        match &self.ownership {
            Ownership::Grid { .. } => t,
            Ownership::Raster { chart, .. } => chart[t as usize],
        }
    }

    /// The triangle owning texel (x, y), if any.
    pub fn owner(&self, x: u32, y: u32) -> Option<u32> {
        match &self.ownership {
            &Ownership::Grid { k, cell, triangles } => {
                let (cx, cy) = (x / cell, y / cell);
                if cx >= k || cy >= k {
                    return None;
                }
                let i = cy * k + cx;
                (i < triangles).then_some(i)
            }
            Ownership::Raster { owner, .. } => {
                let o = *owner.get((y * self.width + x) as usize)?;
                (o != u32::MAX && x < self.width).then_some(o)
            }
        }
    }

    /// The surface point texel (x, y) is baked at, or `None` for texels no triangle owns.
    pub fn sample(&self, x: u32, y: u32) -> Option<TexelSample> {
        self.sample_at(x, y, Vec2::splat(0.5))
    }

    /// The surface point of texel (x, y) at `offset` ∈ [0,1]² within the texel (the centre is
    /// (0.5, 0.5)): on the owning triangle, or on the chart triangle of a neighbouring texel
    /// that contains it, else clamped onto the owning triangle.
    pub fn sample_at(&self, x: u32, y: u32, offset: Vec2) -> Option<TexelSample> {
        let owner = self.owner(x, y)?;
        let p = Vec2::new(x as f32, y as f32) + offset;
        let inside = |t: u32| {
            let [a, b, c] = self.footprints[t as usize];
            let bary = barycentric(p, a, b, c);
            bary.iter().all(|&w| w >= 0.0).then_some(bary)
        };
        let mut found = inside(owner).map(|b| (owner, b));
        if found.is_none() {
            if let Ownership::Raster { chart, .. } = &self.ownership {
                let near = (-1i32..=1).flat_map(|dy| (-1i32..=1).map(move |dx| (dx, dy)));
                found = near
                    .filter_map(|(dx, dy)| self.owner(x.checked_add_signed(dx)?, y.checked_add_signed(dy)?))
                    .filter(|&t| t != owner && chart[t as usize] == chart[owner as usize])
                    .find_map(|t| inside(t).map(|b| (t, b)));
            }
        }
        let (triangle, bary, inside) = match found {
            Some((t, b)) => (t, b, true),
            None => {
                let [a, b, c] = self.footprints[owner as usize];
                (owner, barycentric(closest_point(p, a, b, c), a, b, c), false)
            }
        };
        Some(TexelSample { triangle, bary: pull_inside(bary), inside })
    }
}

/// Texels whose square overlaps one of the footprints (conservative rasterisation).
pub fn covered_texels(width: u32, height: u32, footprints: &[[Vec2; 3]]) -> u64 {
    let mut covered = vec![false; (width * height) as usize];
    for t in footprints {
        for_covered(t, |x, y| {
            if x >= 0 && y >= 0 && (x as u32) < width && (y as u32) < height {
                covered[(y as u32 * width + x as u32) as usize] = true;
            }
        });
    }
    covered.iter().filter(|&&c| c).count() as u64
}

/// Calls `f(x, y)` for every texel whose open square overlaps triangle `t` (touching is not
/// overlapping).
pub fn for_covered(t: &[Vec2; 3], f: impl FnMut(i32, i32)) {
    for_covered_inset(t, 0.0, f)
}

/// [`for_covered`] with each square shrunk by `inset` texels on every side, so that slivers
/// thinner than `inset` (float noise at a texel border) do not cover a texel. Row by row: the
/// triangle clipped to the row's strip is convex, so it overlaps a square of the row exactly
/// when its x-extent overlaps the square's.
pub fn for_covered_inset(t: &[Vec2; 3], inset: f32, mut f: impl FnMut(i32, i32)) {
    let lo = t[0].min(t[1]).min(t[2]);
    let hi = t[0].max(t[1]).max(t[2]);
    if !(lo.is_finite() && hi.is_finite()) || (t[1] - t[0]).perp_dot(t[2] - t[0]) == 0.0 {
        return;
    }
    let (y0, y1) = (lo.y.floor() as i32, hi.y.ceil() as i32 - 1);
    for y in y0..=y1 {
        let (top, bottom) = (y as f32 + inset, y as f32 + 1.0 - inset);
        if !(lo.y < bottom && hi.y > top) {
            continue;
        }
        // x-extent of the triangle within top ≤ y ≤ bottom.
        let (mut xmin, mut xmax) = (f32::INFINITY, f32::NEG_INFINITY);
        for e in 0..3 {
            let (p, q) = (t[e], t[(e + 1) % 3]);
            if p.y >= top && p.y <= bottom {
                xmin = xmin.min(p.x);
                xmax = xmax.max(p.x);
            }
            for line in [top, bottom] {
                if (p.y - line) * (q.y - line) < 0.0 {
                    let x = p.x + (q.x - p.x) * (line - p.y) / (q.y - p.y);
                    xmin = xmin.min(x);
                    xmax = xmax.max(x);
                }
            }
        }
        if xmin > xmax {
            continue;
        }
        let first = (xmin - 1.0 + inset).floor() as i32;
        for x in first.max(lo.x.floor() as i32)..=(xmax - inset).ceil() as i32 {
            if xmin < x as f32 + 1.0 - inset && xmax > x as f32 + inset {
                f(x, y);
            }
        }
    }
}

/// Barycentric weights of `p` in triangle (a, b, c).
pub fn barycentric(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> [f32; 3] {
    let (v0, v1, v2) = (b - a, c - a, p - a);
    let den = v0.perp_dot(v1);
    if den.abs() < 1e-20 {
        return [1.0, 0.0, 0.0];
    }
    let w1 = v2.perp_dot(v1) / den;
    let w2 = v0.perp_dot(v2) / den;
    [1.0 - w1 - w2, w1, w2]
}

/// The point of triangle (a, b, c) nearest to `p`.
pub fn closest_point(p: Vec2, a: Vec2, b: Vec2, c: Vec2) -> Vec2 {
    let on_segment = |p: Vec2, s: Vec2, e: Vec2| {
        let d = e - s;
        let t = ((p - s).dot(d) / d.length_squared().max(1e-30)).clamp(0.0, 1.0);
        s + d * t
    };
    [on_segment(p, a, b), on_segment(p, b, c), on_segment(p, c, a)]
        .into_iter()
        .min_by(|x, y| x.distance_squared(p).total_cmp(&y.distance_squared(p)))
        .unwrap_or(a)
}

/// Moves a point a hair towards the centroid so rays never start exactly on an edge shared
/// with a neighbour (which could be behind it at a concave corner).
fn pull_inside(bary: [f32; 3]) -> [f32; 3] {
    const S: f32 = 1e-4;
    bary.map(|w| w.clamp(0.0, 1.0) * (1.0 - S) + S / 3.0)
}
