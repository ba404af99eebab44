//! Rasters of one page of file UVs: texel centres inside two triangles (overlaps), and the
//! owner of every texel a bilinear tap can read (covered texels and a one-texel ring, given to
//! the nearest triangle of the island that needs it, as the chart layout does).

use crate::layout::{barycentric, closest_point, for_covered_inset};
use glam::Vec2;
use std::collections::BTreeSet;

/// Texel centres closer than this (texels) to an edge are not interior: shared edges and
/// float noise along them never count as overlap.
const EDGE_MARGIN: f32 = 1e-3;
/// A triangle must reach this far (texels) into a texel to cover it, so UVs on texel borders
/// (charts, pixel-snapped islands) read back with float noise cover what they did before.
const COVER_INSET: f32 = 1e-3;

/// Distinct pairs (a < b) of triangles whose interiors hold the same texel centre.
pub fn overlaps(w: u32, h: u32, fp: &[[Vec2; 3]]) -> BTreeSet<(u32, u32)> {
    let mut first = vec![u32::MAX; (w * h) as usize];
    let mut pairs = BTreeSet::new();
    for (t, tri) in fp.iter().enumerate() {
        for_centres(w, h, tri, |k| match first[k] {
            u32::MAX => first[k] = t as u32,
            f => {
                pairs.insert((f, t as u32));
            }
        });
    }
    pairs
}

/// Calls `f(texel index)` for every texel whose centre is strictly inside triangle `t`.
fn for_centres(w: u32, h: u32, t: &[Vec2; 3], mut f: impl FnMut(usize)) {
    let [a, mut b, mut c] = *t;
    let area2 = (b - a).perp_dot(c - a);
    if area2 == 0.0 || !area2.is_finite() {
        return;
    }
    if area2 < 0.0 {
        std::mem::swap(&mut b, &mut c);
    }
    let edges = [(a, b), (b, c), (c, a)].map(|(p, q)| (p, q - p, 1.0 / (q - p).length()));
    let lo = a.min(b).min(c);
    let hi = a.max(b).max(c);
    let x0 = ((lo.x - 0.5).ceil() as i64).max(0);
    let y0 = ((lo.y - 0.5).ceil() as i64).max(0);
    let x1 = ((hi.x - 0.5).floor() as i64).min(w as i64 - 1);
    let y1 = ((hi.y - 0.5).floor() as i64).min(h as i64 - 1);
    for y in y0..=y1 {
        for x in x0..=x1 {
            let centre = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            if edges.iter().all(|&(p, d, inv)| d.perp_dot(centre - p) * inv > EDGE_MARGIN) {
                f((y as u32 * w + x as u32) as usize);
            }
        }
    }
}

/// Who owns each texel of a page.
pub struct Owners {
    /// Per texel (row-major) the owning triangle, `u32::MAX` for texels no tap reads.
    pub owner: Vec<u32>,
    /// Per texel wanted by two islands, (first triangle wanting it, second).
    pub contested: Vec<(u32, u32)>,
}

/// Gives every texel a bilinear tap of a triangle can read (its covered texels and a ring of
/// one) to the nearest triangle of the triangle's island; texels two islands want go to the
/// nearest triangle of either and are reported.
pub fn owners(w: u32, h: u32, fp: &[[Vec2; 3]], island: &[u32]) -> Owners {
    const NONE: u32 = u32::MAX;
    const SHARED: u32 = u32::MAX - 1;
    let n = (w * h) as usize;
    let mut need = vec![NONE; n];
    let mut first = vec![NONE; n];
    let mut contested = Vec::new();
    for (t, tri) in fp.iter().enumerate() {
        let i = island[t];
        // The texel of the centroid too: a triangle thinner than the inset still owns one.
        let c = (tri[0] + tri[1] + tri[2]) / 3.0;
        let mut cover = |x: i32, y: i32| {
            for yy in (y - 1).max(0)..=(y + 1).min(h as i32 - 1) {
                for xx in (x - 1).max(0)..=(x + 1).min(w as i32 - 1) {
                    let k = (yy as u32 * w + xx as u32) as usize;
                    match need[k] {
                        NONE => (need[k], first[k]) = (i, t as u32),
                        j if j == i || j == SHARED => {}
                        _ => {
                            need[k] = SHARED;
                            contested.push((first[k], t as u32));
                        }
                    }
                }
            }
        };
        cover(c.x.floor() as i32, c.y.floor() as i32);
        for_covered_inset(tri, COVER_INSET, cover);
    }
    let mut owner = vec![NONE; n];
    let mut dist = vec![f32::INFINITY; n];
    let max = Vec2::new(w as f32, h as f32) - 1.0;
    for (t, tri) in fp.iter().enumerate() {
        let lo = (tri[0].min(tri[1]).min(tri[2]) - 1.5).clamp(Vec2::ZERO, max);
        let hi = (tri[0].max(tri[1]).max(tri[2]) + 1.5).clamp(Vec2::ZERO, max);
        for y in lo.y as u32..=hi.y as u32 {
            for x in lo.x as u32..=hi.x as u32 {
                let k = (y * w + x) as usize;
                if need[k] != island[t] && need[k] != SHARED {
                    continue;
                }
                let d = distance(Vec2::new(x as f32 + 0.5, y as f32 + 0.5), tri);
                if d < dist[k] {
                    (dist[k], owner[k]) = (d, t as u32);
                }
            }
        }
    }
    Owners { owner, contested }
}

/// Distance from `p` to triangle `t` (0 inside).
fn distance(p: Vec2, t: &[Vec2; 3]) -> f32 {
    if barycentric(p, t[0], t[1], t[2]).iter().all(|&w| w >= 0.0) {
        return 0.0;
    }
    closest_point(p, t[0], t[1], t[2]).distance(p)
}
