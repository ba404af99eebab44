//! Finding seams: mesh edges shared by two triangles of the atlas whose lightmap reads differ
//! (two charts of one page, or two batches: another material or another page), matched by
//! welded world positions over every batch mesh.

use glam::{Vec2, Vec3};
use lumel_atlas::layout::Ownership;
use lumel_atlas::Atlas;
use lumel_scene::LightmapFilter;
use std::collections::HashMap;

/// A point of a page in texel space (x right, y down).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PagePoint {
    pub page: usize,
    pub p: Vec2,
}

/// Welding tolerance as a fraction of the scene's bounding-box diagonal: some 20 f32 ulps of
/// coordinates as large as the scene (5 µm on a 4 m plane), far below any edge a lightmap
/// resolves.
pub const RELATIVE_WELD: f32 = 1.0 / (1 << 20) as f32;

/// Shading normals of the two sides must agree this well at both ends (else a crease).
const SMOOTH_COS: f32 = 0.999;

/// One side of an edge: page, triangle of the page's batch, corners at the edge's two ends
/// (in welded-id order).
#[derive(Clone, Copy, Debug)]
struct Side {
    page: usize,
    tri: usize,
    a: usize,
    b: usize,
}

/// Welded id per point: a point takes the smallest id of the earlier representatives within
/// `tol`, or a new id. Representatives are hashed in cells of 64 `tol`, and only the cells the
/// box `p ± tol` touches are searched (nearly always one). Unlike rounding to a grid, points a
/// hair apart never land on two sides of a cell border; the ids depend only on the order of
/// `points`.
pub fn weld(points: &[Vec3], tol: f32) -> Vec<u32> {
    let tol = tol.max(f32::MIN_POSITIVE);
    let size = 64.0 * tol as f64;
    let cell = |p: Vec3, d: f64| p.as_dvec3().to_array().map(|v| ((v + d) / size).floor() as i64);
    let mut grid: HashMap<[i64; 3], Vec<u32>> = HashMap::new();
    let mut reps: Vec<Vec3> = Vec::new();
    points
        .iter()
        .map(|&p| {
            let (lo, hi) = (cell(p, -(tol as f64)), cell(p, tol as f64));
            let mut best: Option<u32> = None;
            for z in lo[2]..=hi[2] {
                for y in lo[1]..=hi[1] {
                    for x in lo[0]..=hi[0] {
                        for &id in grid.get(&[x, y, z]).into_iter().flatten() {
                            if reps[id as usize].distance(p) <= tol && best.is_none_or(|b| id < b) {
                                best = Some(id);
                            }
                        }
                    }
                }
            }
            best.unwrap_or_else(|| {
                let id = reps.len() as u32;
                reps.push(p);
                grid.entry(cell(p, 0.0)).or_default().push(id);
                id
            })
        })
        .collect()
}

/// Pages that are stitched: bilinear chart pages (grid pages are read with nearest filtering
/// inside per-triangle cells; their borders are the paper's, left alone).
pub fn stitched_pages(atlas: &Atlas) -> Vec<usize> {
    (0..atlas.pages.len())
        .filter(|&i| {
            let page = &atlas.pages[i];
            page.filter == LightmapFilter::Bilinear && matches!(page.ownership, Ownership::Raster { .. })
        })
        .collect()
}

/// Points that must read the same, in a fixed order, and the number of seam edges.
///
/// An edge is a seam when exactly two triangles of the stitched pages share it (by welded
/// positions), their shading normals agree at both ends (smooth, not a crease) and the two
/// triangles do not already read the same texels there (same page, same footprint edge: the
/// inside of a chart). Each seam gives two samples per texel of its length.
pub fn seam_samples(atlas: &Atlas) -> (Vec<[PagePoint; 2]>, usize) {
    let pages = stitched_pages(atlas);
    let mesh = |page: usize| &atlas.scene.meshes[atlas.pages[page].batch];
    let corners: Vec<Vec3> = pages
        .iter()
        .flat_map(|&p| mesh(p).indices.iter().map(move |&i| mesh(p).positions[i as usize]))
        .collect();
    let diagonal = atlas.scene.bounds().map_or(1.0, |(lo, hi)| (hi - lo).length());
    let ids = weld(&corners, diagonal * RELATIVE_WELD);

    let mut edges: Vec<((u32, u32), Side)> = Vec::new();
    let mut base = 0;
    for &page in &pages {
        let triangles = mesh(page).indices.len() / 3;
        for tri in 0..triangles {
            let w = [0, 1, 2].map(|c| ids[base + 3 * tri + c]);
            for e in 0..3 {
                let (i, j) = (e, (e + 1) % 3);
                if w[i] == w[j] {
                    continue; // collapsed by welding
                }
                let (key, a, b) = if w[i] < w[j] { ((w[i], w[j]), i, j) } else { ((w[j], w[i]), j, i) };
                edges.push((key, Side { page, tri, a, b }));
            }
        }
        base += 3 * triangles;
    }
    edges.sort_by_key(|&(key, s)| (key, s.page, s.tri, s.a));

    let normal = |s: &Side, c: usize| {
        let m = mesh(s.page);
        m.normals[m.indices[3 * s.tri + c] as usize]
    };
    let corner = |s: &Side, c: usize| atlas.pages[s.page].footprints[s.tri][c];
    let mut samples = Vec::new();
    let mut seams = 0;
    for group in edges.chunk_by(|x, y| x.0 == y.0) {
        let [(_, s0), (_, s1)] = group else { continue }; // open or non-manifold
        if normal(s0, s0.a).dot(normal(s1, s1.a)) < SMOOTH_COS
            || normal(s0, s0.b).dot(normal(s1, s1.b)) < SMOOTH_COS
        {
            continue;
        }
        let (p0, q0, p1, q1) = (corner(s0, s0.a), corner(s0, s0.b), corner(s1, s1.a), corner(s1, s1.b));
        if s0.page == s1.page && p0.distance(p1) < 1e-3 && q0.distance(q1) < 1e-3 {
            continue; // inside a chart: both sides read the same texels
        }
        seams += 1;
        let n = (2.0 * p0.distance(q0).max(p1.distance(q1))).ceil().max(1.0) as usize;
        for k in 0..n {
            let t = (k as f32 + 0.5) / n as f32;
            samples.push([
                PagePoint { page: s0.page, p: p0.lerp(q0, t) },
                PagePoint { page: s1.page, p: p1.lerp(q1, t) },
            ]);
        }
    }
    (samples, seams)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weld_joins_points_within_the_tolerance_whatever_the_cell_border() {
        let tol = 1e-3;
        let at = |x: f32| Vec3::new(x, 5.0, -2.0);
        // Cells are 64 tol: the first two straddle a cell border 4e-6 apart.
        let pts = [at(0.064 - 2e-6), at(0.064 + 2e-6), at(0.064 + 0.9e-3), at(0.5), at(0.0), at(-0.0)];
        let ids = weld(&pts, tol);
        assert_eq!(ids[0], ids[1]);
        assert_eq!(ids[2], ids[0], "within tol of the first representative");
        assert_eq!(ids[..4].iter().collect::<std::collections::BTreeSet<_>>().len(), 2);
        assert_eq!(ids[4], ids[5], "−0 and +0 weld");
        assert_ne!(ids[4], ids[3]);
        assert_eq!(weld(&pts, tol), ids, "deterministic");
    }
}
