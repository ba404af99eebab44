//! Which neighbouring texels see each other, so a lookup at a gather ray's hit never reads a
//! texel on the far side of a wall that stands on the chart.
//!
//! A floor chart runs under a wall that touches it: the texels on either side are neighbours
//! in the page, and a bilinear read beside the wall mixes the two rooms. For each texel the
//! bake tests, once, whether its centre sees the centres of its 4 side neighbours (each pair
//! one ray); a diagonal neighbour is open when one of the two paths round the corner is. A hit inside a texel whose neighbours all see it reads the taps its centre sees; a hit
//! inside a texel cut by geometry tests each tap from the hit itself.

use super::Integrator;
use crate::bvh::Ray;
use crate::surface::SurfacePoint;
use glam::{Vec2, Vec3};
use lumel_scene::{Lightmap, LightmapFilter};
use rayon::prelude::*;

/// Neighbour offsets tested from each texel, the other two being their mirror images.
const FORWARD: [(i32, i32); 2] = [(1, 0), (0, 1)];
/// Bit of a texel's open mask for neighbour (dx, dy) ∈ [−1, 1]², centre excluded.
fn bit(dx: i32, dy: i32) -> u8 {
    let k = ((dy + 1) * 3 + dx + 1) as u8;
    1 << if k > 4 { k - 1 } else { k }
}

/// Per page and texel: which of its 8 neighbours its centre sees (bit set: open, or the
/// neighbour is no texel of the same chart).
pub struct Junctions {
    open: Vec<Vec<u8>>,
}

impl Junctions {
    /// Tests every neighbouring pair of owned texels of every page.
    pub fn new(integrator: &Integrator) -> Self {
        let open = (0..integrator.atlas.pages.len()).map(|pi| page_mask(integrator, pi)).collect();
        Self { open }
    }

    /// Page `lm` (page `pi`) read at texel-space point `p` as the renderer reads it, from the
    /// taps that `hit` sees.
    pub fn read(
        &self,
        integrator: &Integrator,
        lm: &Lightmap,
        pi: usize,
        p: Vec2,
        hit: &SurfacePoint,
    ) -> Vec3 {
        let (w, h) = (lm.width as i32, lm.height as i32);
        let clamp = |x: i32, y: i32| (x.clamp(0, w - 1), y.clamp(0, h - 1));
        let home = clamp(p.x.floor() as i32, p.y.floor() as i32);
        let value = |(x, y): (i32, i32)| Vec3::from(lm.get(x as u32, y as u32));
        // A clean texel's neighbours all see its centre, so they see every point of it: the
        // read is the renderer's. A texel cut by geometry keeps the taps the hit sees.
        if self.clean(pi, lm.width, home.0 as u32, home.1 as u32) {
            return super::sample_page(lm, p);
        }
        let taps: [((i32, i32), f32); 4] = match lm.filter {
            LightmapFilter::Nearest => [(home, 1.0), (home, 0.0), (home, 0.0), (home, 0.0)],
            LightmapFilter::Bilinear => {
                let q = p - 0.5;
                let (x, y) = (q.x.floor(), q.y.floor());
                let (fx, fy) = (q.x - x, q.y - y);
                let (x, y) = (x as i32, y as i32);
                [
                    (clamp(x, y), (1.0 - fx) * (1.0 - fy)),
                    (clamp(x + 1, y), fx * (1.0 - fy)),
                    (clamp(x, y + 1), (1.0 - fx) * fy),
                    (clamp(x + 1, y + 1), fx * fy),
                ]
            }
        };
        let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
        for (t, wt) in taps {
            if wt > 0.0 && sees_texel(integrator, pi, t, hit) {
                sum += value(t) * wt;
                weight += wt;
            }
        }
        if weight > 0.0 {
            sum / weight
        } else {
            Vec3::ZERO
        }
    }

    /// Whether texel (x, y) of page `pi` and its side neighbour (x + dx, y + dy) see each other.
    pub fn open(&self, pi: usize, width: u32, x: u32, y: u32, dx: i32, dy: i32) -> bool {
        self.open[pi][(y * width + x) as usize] & bit(dx, dy) != 0
    }

    /// Whether texel (x, y) of page `pi` is cut by no geometry: its centre sees all its
    /// neighbours' centres, so (a wall's line through the texel crossing one of the four
    /// centre-to-centre segments) every point of the texel.
    pub fn clean(&self, pi: usize, width: u32, x: u32, y: u32) -> bool {
        self.open[pi][(y * width + x) as usize] == 0xFF
    }

    /// Whether a hit inside texel `texel` of page `pi` may use the texel's own values: its
    /// centre sees all its neighbours, or the hit sees its centre.
    pub fn owns(
        &self,
        integrator: &Integrator,
        pi: usize,
        width: u32,
        texel: (u32, u32),
        hit: &SurfacePoint,
    ) -> bool {
        self.clean(pi, width, texel.0, texel.1)
            || sees_texel(integrator, pi, (texel.0 as i32, texel.1 as i32), hit)
    }
}

/// Whether `hit` sees the centre of texel `t` of page `pi` (a texel no triangle owns: yes).
fn sees_texel(integrator: &Integrator, pi: usize, t: (i32, i32), hit: &SurfacePoint) -> bool {
    let page = &integrator.atlas.pages[pi];
    match integrator.surface(page, t.0 as u32, t.1 as u32, Vec2::splat(0.5)) {
        Some(centre) => sees(integrator, hit, &centre),
        None => true,
    }
}

/// The open masks of page `pi`.
fn page_mask(integrator: &Integrator, pi: usize) -> Vec<u8> {
    let page = &integrator.atlas.pages[pi];
    let (w, h) = (page.width as i32, page.height as i32);
    let centre = |x: i32, y: i32| {
        if x < 0 || y < 0 || x >= w || y >= h {
            return None;
        }
        let chart = super::chart_of(page, x as u32, y as u32)?;
        Some((chart, integrator.surface(page, x as u32, y as u32, Vec2::splat(0.5))?))
    };
    // Per row, per texel: which forward pairs are blocked.
    let blocked: Vec<Vec<[bool; 2]>> = (0..h)
        .into_par_iter()
        .map(|y| {
            (0..w)
                .map(|x| {
                    let Some((chart, a)) = centre(x, y) else { return [false; 2] };
                    FORWARD.map(|(dx, dy)| match centre(x + dx, y + dy) {
                        Some((c, b)) if c == chart => !sees(integrator, &a, &b),
                        _ => false,
                    })
                })
                .collect()
        })
        .collect();
    let mut mask = vec![0xFFu8; (w * h) as usize];
    for y in 0..h {
        for x in 0..w {
            for (k, &(dx, dy)) in FORWARD.iter().enumerate() {
                if blocked[y as usize][x as usize][k] {
                    mask[(y * w + x) as usize] &= !bit(dx, dy);
                    mask[((y + dy) * w + x + dx) as usize] &= !bit(-dx, -dy);
                }
            }
        }
    }
    // Diagonals: open when one of the two paths round the corner is.
    let side = |m: &[u8], x: i32, y: i32, dx: i32, dy: i32| {
        let inside = x >= 0 && y >= 0 && x < w && y < h;
        !inside || m[(y * w + x) as usize] & bit(dx, dy) != 0
    };
    let sides = mask.clone();
    for y in 0..h {
        for x in 0..w {
            for (dx, dy) in [(1, 1), (1, -1), (-1, 1), (-1, -1)] {
                let via_x = side(&sides, x, y, dx, 0) && side(&sides, x + dx, y, 0, dy);
                let via_y = side(&sides, x, y, 0, dy) && side(&sides, x, y + dy, dx, 0);
                if !(via_x || via_y) {
                    mask[(y * w + x) as usize] &= !bit(dx, dy);
                }
            }
        }
    }
    mask
}

/// Whether the segment between two surface points, each lifted off its surface, is clear.
pub fn sees(integrator: &Integrator, a: &SurfacePoint, b: &SurfacePoint) -> bool {
    let eps = integrator.geo.eps;
    let from = a.position + a.geometric_normal * eps;
    let to = b.position + b.geometric_normal * eps;
    let d = to - from;
    let len = d.length();
    if len <= 4.0 * eps {
        return true;
    }
    let ray = Ray { origin: from, dir: d / len, tmax: len };
    integrator.geo.transmittance(&ray).max_element() > 0.0
}
