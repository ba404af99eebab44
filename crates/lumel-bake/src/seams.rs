//! Seam stitching after the bake: along every smooth edge where two charts meet, the bilinear
//! values read on both sides are pulled together (a few relaxation sweeps of least-norm
//! corrections to the four taps of each side), so chart borders do not show as lines.
//! Creases (normals that differ at an end of the edge) keep their discontinuity.

use glam::{Vec2, Vec3};
use lumel_atlas::layout::Ownership;
use lumel_atlas::Atlas;
use lumel_scene::{Lightmap, LightmapFilter};
use std::collections::HashMap;

/// Points that must read the same: (texel-space point on one side, the same on the other).
type Pair = (Vec2, Vec2);

/// Stitches every bilinear page; returns the number of seam edges.
pub fn stitch(atlas: &Atlas, pages: &mut [Lightmap], sweeps: u32) -> usize {
    let mut edges = 0;
    for (page, lm) in atlas.pages.iter().zip(pages.iter_mut()) {
        if page.filter != LightmapFilter::Bilinear {
            continue;
        }
        let Ownership::Raster { chart, .. } = &page.ownership else { continue };
        let pairs = seam_pairs(atlas, page.batch, &page.footprints, chart, &mut edges);
        for _ in 0..sweeps {
            for &(a, b) in &pairs {
                let (va, vb) = (bilerp(lm, a), bilerp(lm, b));
                let target = (va + vb) * 0.5;
                nudge(lm, a, target - va);
                nudge(lm, b, target - vb);
            }
        }
    }
    edges
}

fn seam_pairs(atlas: &Atlas, batch: usize, fps: &[[Vec2; 3]], chart: &[u32], edges: &mut usize) -> Vec<Pair> {
    let mesh = &atlas.scene.meshes[batch];
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits);
    let mut by_edge: HashMap<_, Vec<(usize, usize, usize)>> = HashMap::new();
    for t in 0..mesh.indices.len() / 3 {
        for e in 0..3 {
            let (i, j) = (e, (e + 1) % 3);
            let (a, b) = (
                key(mesh.positions[mesh.indices[3 * t + i] as usize]),
                key(mesh.positions[mesh.indices[3 * t + j] as usize]),
            );
            let (k, i, j) = if a <= b { ((a, b), i, j) } else { ((b, a), j, i) };
            by_edge.entry(k).or_default().push((t, i, j));
        }
    }
    let normal = |t: usize, c: usize| mesh.normals[mesh.indices[3 * t + c] as usize];
    let mut pairs = Vec::new();
    for sides in by_edge.values() {
        let [(t0, a0, b0), (t1, a1, b1)] = sides[..] else { continue };
        if chart[t0] == chart[t1]
            || normal(t0, a0).dot(normal(t1, a1)) < 0.999
            || normal(t0, b0).dot(normal(t1, b1)) < 0.999
        {
            continue;
        }
        *edges += 1;
        let (p0, q0) = (fps[t0][a0], fps[t0][b0]);
        let (p1, q1) = (fps[t1][a1], fps[t1][b1]);
        let n = (2.0 * p0.distance(q0).max(p1.distance(q1))).ceil().max(1.0) as usize;
        for s in 0..n {
            let t = (s as f32 + 0.5) / n as f32;
            pairs.push((p0.lerp(q0, t), p1.lerp(q1, t)));
        }
    }
    // Hash-map order is random; the sweeps must run in a fixed order to give fixed bytes.
    pairs.sort_by(|x, y| {
        [x.0.y, x.0.x, x.1.y, x.1.x]
            .partial_cmp(&[y.0.y, y.0.x, y.1.y, y.1.x])
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    pairs
}

/// The four bilinear taps of texel-space point `p` and their weights.
fn taps(lm: &Lightmap, p: Vec2) -> [(usize, f32); 4] {
    let q = p - 0.5;
    let (x, y) = (q.x.floor(), q.y.floor());
    let (fx, fy) = (q.x - x, q.y - y);
    let clamp = |v: f32, hi: u32| (v.max(0.0) as u32).min(hi - 1);
    let at = |dx: f32, dy: f32| (clamp(y + dy, lm.height) * lm.width + clamp(x + dx, lm.width)) as usize;
    [
        (at(0.0, 0.0), (1.0 - fx) * (1.0 - fy)),
        (at(1.0, 0.0), fx * (1.0 - fy)),
        (at(0.0, 1.0), (1.0 - fx) * fy),
        (at(1.0, 1.0), fx * fy),
    ]
}

fn bilerp(lm: &Lightmap, p: Vec2) -> Vec3 {
    taps(lm, p).iter().map(|&(i, w)| Vec3::from(lm.texels[i]) * w).sum()
}

/// Least-norm change of the four taps that moves the bilinear value at `p` by `d`.
fn nudge(lm: &mut Lightmap, p: Vec2, d: Vec3) {
    let t = taps(lm, p);
    let norm: f32 = t.iter().map(|&(_, w)| w * w).sum();
    if norm <= 0.0 {
        return;
    }
    for (i, w) in t {
        let v = Vec3::from(lm.texels[i]) + d * (w / norm);
        lm.texels[i] = v.max(Vec3::ZERO).to_array();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use lumel_atlas::{layout, AtlasSettings, ChartSettings};
    use lumel_scene::{Material, Mesh, Scene};

    /// Two 1 m quads meeting at 45° along x = 1 with smooth normals there: two charts.
    fn hinge() -> Scene {
        let bend = Vec3::new(1.0 + 45f32.to_radians().cos(), 0.0, 45f32.to_radians().sin());
        let p = [Vec3::ZERO, Vec3::X, bend, Vec3::Y, Vec3::X + Vec3::Y, bend + Vec3::Y];
        let up = Vec3::new(-0.0, 0.0, -1.0);
        let mid = (up + Vec3::new(-(45f32.to_radians().sin()), 0.0, -(45f32.to_radians().cos()))).normalize();
        let n0 = Vec3::new(-(45f32.to_radians().sin()), 0.0, -(45f32.to_radians().cos()));
        let normals = vec![up, mid, n0, up, mid, n0];
        let mesh = Mesh {
            name: "hinge".into(),
            positions: p.to_vec(),
            normals,
            uv0: vec![Vec2::ZERO; 6],
            indices: vec![0, 1, 4, 0, 4, 3, 1, 2, 5, 1, 5, 4],
            ..Default::default()
        };
        Scene { meshes: vec![mesh], materials: vec![Material::default()], ..Default::default() }
    }

    #[test]
    fn stitching_makes_both_sides_of_a_chart_border_agree() {
        let settings = ChartSettings { texel_size: Some(0.05), ..Default::default() };
        let atlas = layout(&hinge(), &AtlasSettings::Charts(settings)).unwrap();
        assert_eq!(atlas.charts, 2);
        let page = &atlas.pages[0];
        let mut lm = Lightmap::new(page.width, page.height, page.filter);
        for (i, t) in lm.texels.iter_mut().enumerate() {
            let v = ((i * 7919) % 101) as f32;
            *t = [v, 100.0 - v, 1.0];
        }
        let Ownership::Raster { chart, .. } = &page.ownership else { panic!() };
        let pairs = seam_pairs(&atlas, 0, &page.footprints, chart, &mut 0);
        assert!(pairs.len() >= 40, "{} seam samples", pairs.len());
        let gap = |lm: &Lightmap| {
            pairs
                .iter()
                .map(|&(a, b)| (bilerp(lm, a) - bilerp(lm, b)).abs().max_element())
                .fold(0.0, f32::max)
        };
        let before = gap(&lm);
        let mut pages = vec![lm];
        assert_eq!(stitch(&atlas, &mut pages, 16), 1);
        let after = gap(&pages[0]);
        assert!(after < 0.05 * before, "seam gap {before} → {after}");
    }
}
