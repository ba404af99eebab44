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
    Grid { k: u32, cell: u32, triangles: u32 },
}

/// One lightmap page: a texture of `width × height` texels bound by one batch.
#[derive(Clone, Debug)]
pub struct Page {
    pub width: u32,
    pub height: u32,
    /// Index of the batch (mesh of [`Atlas::scene`]) that draws with this page.
    pub batch: usize,
    pub ownership: Ownership,
    /// Per batch triangle, its corners in texel coordinates (x right, y down).
    pub footprints: Vec<[Vec2; 3]>,
    /// How the renderer must sample this page.
    pub filter: LightmapFilter,
}

/// The atlas of a scene: its batched, UV2-mapped copy and the layout of each page.
#[derive(Clone, Debug)]
pub struct Atlas {
    /// The scene re-batched: one mesh per batch, `uv1` set, each material's `lightmap` pointing
    /// at its page; `lightmaps` still empty (the baker fills them).
    pub scene: Scene,
    pub pages: Vec<Page>,
    /// Vertices before and after cloning.
    pub vertices_in: usize,
    pub vertices_out: usize,
}

impl Page {
    pub fn texel_count(&self) -> usize {
        (self.width * self.height) as usize
    }

    /// The triangle owning texel (x, y), if any.
    pub fn owner(&self, x: u32, y: u32) -> Option<u32> {
        match self.ownership {
            Ownership::Grid { k, cell, triangles } => {
                let (cx, cy) = (x / cell, y / cell);
                if cx >= k || cy >= k {
                    return None;
                }
                let i = cy * k + cx;
                (i < triangles).then_some(i)
            }
        }
    }

    /// The surface point texel (x, y) is baked at, or `None` for texels no triangle owns.
    pub fn sample(&self, x: u32, y: u32) -> Option<TexelSample> {
        let triangle = self.owner(x, y)?;
        let [a, b, c] = self.footprints[triangle as usize];
        let p = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
        let bary = barycentric(p, a, b, c);
        let inside = bary.iter().all(|&w| w >= 0.0);
        let bary = if inside { bary } else { barycentric(closest_point(p, a, b, c), a, b, c) };
        Some(TexelSample { triangle, bary: pull_inside(bary), inside })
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
