//! The indirect-light cache: every bounce after the first, solved once on a coarse level so the
//! final gather reads all of them.
//!
//! Cells are blocks of `CELL` × `CELL` texels of one chart. Each cell casts `CELL_RAYS`
//! cosine rays from its representative texel once and keeps what they hit: the cell there and
//! the albedo. The bounces are then sums over those hits, no more rays:
//!
//!   C_c = 1/R Σₕ ρₕ E_direct(yₕ),   I⁰ = 0,   I^{k+1}_c = C_c + 1/R Σₕ ρₕ I^k_{cell(yₕ)},
//!
//! so I^m holds bounces 1 to m (Jacobi iteration of the discretised rendering equation). It
//! stops when a bounce adds less than [`TOLERANCE`] of the light or after the cap. The final
//! gather reads E_direct + I at its hits: bounce 1 at full resolution, the rest from the cells.
//!
//! A texel joins its cell only if a chain of neighbours that see each other joins it to the
//! cell's representative, so a cell under a wall that touches its chart never mixes the two
//! sides. Cells, rays and sums depend
//! only on the atlas and the direct pages: every process of a sharded bake builds the same
//! cache.

use super::junctions::Junctions;
use super::sampling::{cosine_hemisphere, TexelSampler};
use super::{chart_of, Integrator};
use crate::bvh::Ray;
use crate::surface::SurfacePoint;
use glam::{Vec2, Vec3};
use lumel_scene::color::luminance;
use lumel_scene::Lightmap;
use rayon::prelude::*;

/// Side of a cell in texels.
pub const CELL: u32 = 4;
/// Rays each cell casts.
pub const CELL_RAYS: u32 = 32;
/// The bounces stop once one adds less than this share of the indirect light.
pub const TOLERANCE: f32 = 1e-4;
/// Sampler pass of the cells' rays (distinct from every bake pass).
const CACHE_PASS: u32 = 0xCAC4E;
const NONE: u32 = u32::MAX;

/// Bounces 2.. of every cell, which cell each texel reads, and which texels see each other.
pub struct IndirectCache {
    /// Which neighbouring texels see each other.
    junctions: Junctions,
    /// Per page, per texel: its cell, or [`NONE`].
    cell_of: Vec<Vec<u32>>,
    /// Per cell: indirect irradiance of the bounces solved (lux, RGB).
    indirect: Vec<Vec3>,
    /// Bounces the cache holds.
    pub bounces: u32,
}

/// A cell as built: where its rays start.
struct Cell {
    page: u32,
    x: u32,
    y: u32,
}

/// One ray of a cell: the cell it hit ([`NONE`]: none) and the albedo there.
#[derive(Clone, Copy)]
struct Hit {
    cell: u32,
    albedo: Vec3,
}

impl IndirectCache {
    /// Solves up to `bounces` bounces over `direct`, pass 0's filled pages (none: the final
    /// gather reads direct light only).
    pub fn solve(integrator: &Integrator, direct: &[Lightmap], bounces: u32) -> Self {
        let junctions = Junctions::new(integrator);
        if bounces == 0 {
            return Self { junctions, cell_of: Vec::new(), indirect: Vec::new(), bounces: 0 };
        }
        let (cells, cell_of) = build_cells(integrator, &junctions);
        let indirect = vec![Vec3::ZERO; cells.len()];
        let mut cache = Self { junctions, cell_of, indirect, bounces: 0 };
        let traced: Vec<(Vec3, Vec<Hit>)> =
            cells.par_iter().map(|c| cache.trace(integrator, direct, c)).collect();
        let first: Vec<Vec3> = traced.iter().map(|t| t.0).collect();
        let hits: Vec<&[Hit]> = traced.iter().map(|t| t.1.as_slice()).collect();
        for _ in 0..bounces {
            let next: Vec<Vec3> = (0..cells.len())
                .into_par_iter()
                .map(|c| {
                    let more: Vec3 = hits[c].iter().map(|h| h.albedo * cache.indirect[h.cell as usize]).sum();
                    first[c] + more
                })
                .collect();
            let added: f32 = next.iter().zip(&cache.indirect).map(|(n, o)| luminance(*n - *o).abs()).sum();
            let total: f32 = next.iter().map(|n| luminance(*n)).sum();
            cache.indirect = next;
            cache.bounces += 1;
            if added <= TOLERANCE * total {
                break;
            }
        }
        cache
    }

    /// The irradiance at `hit`, at texel-space point `p` of page `pi`: `direct` read as the
    /// renderer reads it, from the texels the hit sees, and the cached later bounces.
    pub fn irradiance(
        &self,
        integrator: &Integrator,
        direct: &[Lightmap],
        pi: usize,
        p: Vec2,
        hit: &SurfacePoint,
    ) -> Vec3 {
        let lm = &direct[pi];
        let e = self.junctions.read(integrator, lm, pi, p, hit);
        match self.cell_at(integrator, lm, pi, p, hit) {
            NONE => e,
            c => e + self.indirect[c as usize],
        }
    }

    /// Whether texel (x, y) of page `pi` is cut by no geometry ([`Junctions::clean`]).
    pub fn clean(&self, pi: usize, width: u32, x: u32, y: u32) -> bool {
        self.junctions.clean(pi, width, x, y)
    }

    /// The cell a hit at texel-space point `p` of page `pi` reads: its texel's, if the hit may
    /// use that texel.
    fn cell_at(&self, integrator: &Integrator, lm: &Lightmap, pi: usize, p: Vec2, hit: &SurfacePoint) -> u32 {
        let Some(cells) = self.cell_of.get(pi) else { return NONE };
        let i = texel_index(lm.width, lm.height, p);
        let texel = (i as u32 % lm.width, i as u32 / lm.width);
        match cells[i] {
            c if c != NONE && self.junctions.owns(integrator, pi, lm.width, texel, hit) => c,
            _ => NONE,
        }
    }

    /// The cell's rays: the first bounce they bring (1/R Σ ρ E_direct), their hits (albedo
    /// over R, so bounces are plain sums). R counts the rays that leave a point
    /// the cell's centre sees, as a texel's gather does.
    fn trace(&self, integrator: &Integrator, direct: &[Lightmap], cell: &Cell) -> (Vec3, Vec<Hit>) {
        let page = &integrator.atlas.pages[cell.page as usize];
        let (x, y) = (cell.x, cell.y);
        let mut hits = Vec::with_capacity(CELL_RAYS as usize);
        let mut first = Vec3::ZERO;
        let Some(centre) = integrator.surface(page, x, y, Vec2::splat(0.5)) else {
            return (first, hits);
        };
        let s = TexelSampler::new(cell.page, x, y, CACHE_PASS);
        let geo = integrator.geo;
        let mut n = 0;
        let (points, directions) = (s.dimension(0, CELL_RAYS), s.dimension(1, CELL_RAYS));
        let clean = self.junctions.clean(cell.page as usize, page.width, x, y);
        for i in 0..CELL_RAYS {
            let Some(sp) = integrator.texel_point(page, (x, y), &centre, points.get(i), clean) else {
                continue;
            };
            n += 1;
            let dir = cosine_hemisphere(sp.normal, directions.get(i));
            if sp.geometric_normal.dot(dir) <= 0.0 {
                continue;
            }
            let ray = Ray { origin: sp.ray_origin(dir, geo.eps), dir, tmax: geo.far };
            let Some(hit) = geo.intersect(&ray) else { continue };
            if hit.back && !integrator.double_sided(hit.mesh) {
                continue;
            }
            let albedo = integrator.hit_albedo(&hit, dir, CELL_RAYS);
            let Some((pi, uv)) = integrator.lightmap_point(hit.mesh, hit.triangle, hit.bary) else {
                continue;
            };
            let lm = &direct[pi];
            first += albedo * self.junctions.read(integrator, lm, pi, uv, &hit.point);
            match self.cell_at(integrator, lm, pi, uv, &hit.point) {
                NONE => continue,
                cell => hits.push(Hit { cell, albedo }),
            }
        }
        let scale = 1.0 / n.max(1) as f32;
        hits.iter_mut().for_each(|h| h.albedo *= scale);
        (first * scale, hits)
    }
}

fn texel_index(width: u32, height: u32, p: Vec2) -> usize {
    let x = (p.x.floor() as i64).clamp(0, width as i64 - 1) as u32;
    let y = (p.y.floor() as i64).clamp(0, height as i64 - 1) as u32;
    (y * width + x) as usize
}

/// The cells of every page, in a fixed order, and per page and texel the cell it joins.
fn build_cells(integrator: &Integrator, junctions: &Junctions) -> (Vec<Cell>, Vec<Vec<u32>>) {
    let mut cells = Vec::new();
    let mut cell_of = Vec::with_capacity(integrator.atlas.pages.len());
    for (pi, page) in integrator.atlas.pages.iter().enumerate() {
        let rows = page.height.div_ceil(CELL);
        // Per block row: its cells (representative texel) and each member texel's cell slot.
        let built: Vec<Vec<(Cell, Vec<u32>)>> = (0..rows)
            .into_par_iter()
            .map(|by| {
                let mut out = Vec::new();
                for bx in 0..page.width.div_ceil(CELL) {
                    out.extend(block_cells(integrator, junctions, pi, bx, by));
                }
                out
            })
            .collect();
        let mut of = vec![NONE; page.texel_count()];
        for (cell, members) in built.into_iter().flatten() {
            let id = cells.len() as u32;
            for m in members {
                of[m as usize] = id;
            }
            cells.push(cell);
        }
        cell_of.push(of);
    }
    (cells, cell_of)
}

/// The cells of block (bx, by) of page `pi`, one per chart in it: the texel nearest the
/// chart's texels' centroid whose point lies outside geometry, and the texels joined to it by
/// neighbours that see each other.
fn block_cells(
    integrator: &Integrator,
    junctions: &Junctions,
    pi: usize,
    bx: u32,
    by: u32,
) -> Vec<(Cell, Vec<u32>)> {
    let page = &integrator.atlas.pages[pi];
    let (x0, y0) = (bx * CELL, by * CELL);
    let (x1, y1) = ((x0 + CELL).min(page.width), (y0 + CELL).min(page.height));
    let mut charts: Vec<(u32, Vec<(u32, u32)>)> = Vec::new();
    for y in y0..y1 {
        for x in x0..x1 {
            let Some(chart) = chart_of(page, x, y) else { continue };
            match charts.iter_mut().find(|(c, _)| *c == chart) {
                Some((_, texels)) => texels.push((x, y)),
                None => charts.push((chart, vec![(x, y)])),
            }
        }
    }
    let mut out = Vec::new();
    for (_, texels) in charts {
        let n = texels.len() as f32;
        let centroid = texels.iter().map(|&(x, y)| Vec2::new(x as f32, y as f32)).sum::<Vec2>() / n;
        let mut order: Vec<(u32, u32)> = texels.clone();
        order.sort_by(|a, b| {
            let da = Vec2::new(a.0 as f32, a.1 as f32).distance_squared(centroid);
            let db = Vec2::new(b.0 as f32, b.1 as f32).distance_squared(centroid);
            da.total_cmp(&db).then(a.cmp(b))
        });
        let centre = |x: u32, y: u32| integrator.surface(page, x, y, Vec2::splat(0.5));
        let s = TexelSampler::new(pi as u32, x0, y0, CACHE_PASS + 1);
        let rep = order.iter().copied().find_map(|(x, y)| {
            let sp = centre(x, y)?;
            integrator.outside(&sp, &s, &mut 0).then_some((x, y))
        });
        let Some((rx, ry)) = rep else { continue };
        // Flood from the representative over open side pairs, within the block's chart texels.
        let mut members = vec![(rx, ry)];
        let mut k = 0;
        while k < members.len() {
            let (x, y) = members[k];
            k += 1;
            for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                let (nx, ny) = (x as i32 + dx, y as i32 + dy);
                let next = (nx as u32, ny as u32);
                if nx >= 0
                    && ny >= 0
                    && texels.contains(&next)
                    && !members.contains(&next)
                    && junctions.open(pi, page.width, x, y, dx, dy)
                {
                    members.push(next);
                }
            }
        }
        let members = members.iter().map(|&(x, y)| y * page.width + x).collect();
        out.push((Cell { page: pi as u32, x: rx, y: ry }, members));
    }
    out
}
