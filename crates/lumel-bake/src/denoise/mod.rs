//! Denoising of Monte Carlo lightmap pages: a joint (cross) bilateral filter in world space,
//! guided per texel by its surface point, shading normal, albedo and the variance of its mean.
//!
//! Neighbours are gathered from a hash grid over every guided texel of every page, so a texel
//! at a chart border is filtered with the texels on the other side of the seam, in the same
//! page or another. A neighbour j of texel i weighs
//!
//! ```text
//! w = exp(−|Δp|²/2σs²)                       spatial, σs = r/2, nothing beyond r
//!   · (nᵢ·nⱼ)^k, 0 when nᵢ·nⱼ < min_normal_dot  normal similarity
//!   · exp(−½ (nᵢ·Δp / σp)²)                  distance from i's tangent plane
//!   · exp(−|Δρ|²/2σρ²)                       albedo similarity
//!   · exp(−max(0, Δv² − (Vᵢ + Vⱼ)) / (strength²·(Vᵢ + Vⱼ)))   value (NL-means style)
//!   · min(1, 8Vᵢ/Vⱼ)                         confidence: quiet texels heed far noisier ones less
//! ```
//!
//! with Δv² the mean over channels of the squared value difference and V the local variances
//! (below). The
//! normal and plane terms stop the filter at geometric edges (concave and convex corners, the
//! two sides of a thin wall, a step); the value term keeps true edges such as shadow boundaries
//! wherever they stand out of the noise, and leaves noise-free texels as they are. Passes widen
//! the radius twice each (à-trous style); between passes the variance of each filtered mean is
//! carried on (Σw²V / (Σw)²).
//!
//! A texel's variance is estimated from its own few samples, so it is high where those samples
//! happened to be high: weighing neighbours down by it darkens the mean. The confidence term
//! therefore only acts on variances 8× apart (a quiet region beside a noisy one), and the value
//! term allows the full expected difference of two independent means, Vᵢ + Vⱼ. On the Cornell box
//! at the defaults this took the mean from 0.986 to 0.996 of Mitsuba's (39.5 → 41.4 dB).
//!
//! For the same reason V is a *local* variance: before the first pass, each texel's variance
//! is averaged over its geometric neighbours (spatial, normal and plane terms) of the same noise
//! regime (variances within 64× of each other, so a quiet region beside a
//! noisy one keeps its own). From two to four samples a texel, a variance is off by several
//! times either way; the value term then read chance as edges and left blotches. With the
//! local variance and a strength of 3 (a difference must stand three noise σ out before it
//! counts as an edge), `builtin:cornell` at 2 direct points and 3 gather rays went from 5.9 %
//! to 4.4 % RMSE against Cycles' converged bake, and at the defaults from 3.5 % to 3.0 %
//! (`tools/cycles_cornell_bake.py`; BENCHMARKS.md).
//!
//! Each output texel depends only on the inputs, summed in a fixed order: the bytes are the
//! same on any thread count.
//!
//! [`Denoiser`] picks this filter or, with the `oidn` feature, Intel Open Image Denoise
//! (`denoise_oidn`, when built with it).

mod backend;
mod error;
mod grid;
#[cfg(feature = "oidn")]
mod oidn;
#[cfg(any(feature = "oidn", test))]
pub mod pad;
mod report;

pub(crate) use backend::oidn_pages;
pub use backend::{owned_texels, Denoiser};
pub use error::DenoiserError;
#[cfg(feature = "oidn")]
pub use oidn::denoise_oidn;
pub use report::DenoiseReport;

use crate::shading::Shading;
use crate::surface::SurfacePoint;
use glam::Vec3;
use grid::{HashGrid, Run};
use lumel_atlas::Atlas;
use lumel_scene::Lightmap;
use rayon::prelude::*;
use std::time::Instant;

/// What the filter knows of one texel besides its value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guide {
    /// World position of the texel's surface point.
    pub position: Vec3,
    /// Unit shading normal there.
    pub normal: Vec3,
    /// Diffuse albedo (linear RGB).
    pub albedo: Vec3,
    /// Estimated variance of the texel's value (the Monte Carlo mean), lux², averaged over the
    /// three channels; 0 for a noise-free texel.
    pub variance: f32,
}

/// The parameters of the joint bilateral filter (see the module doc).
#[derive(Clone, Debug)]
pub struct DenoiseSettings {
    /// Radius of the first pass in texels of the texel's page (world radius = radius × the
    /// page's texel size); each further pass doubles it.
    pub radius: f32,
    /// Passes of the filter, each at twice the radius of the one before.
    pub passes: u32,
    /// Value term: larger lets neighbours whose values differ by more than the noise count.
    pub strength: f32,
    /// Exponent k of the normal term (nᵢ·nⱼ)^k.
    pub normal_power: u32,
    /// Neighbours whose normals' dot product is below this get no weight.
    pub min_normal_dot: f32,
    /// σ of the tangent-plane term, in texels.
    pub plane_sigma: f32,
    /// σ of the albedo term (RGB distance); `f32::INFINITY` ignores albedo. Irradiance does not
    /// depend on the receiver's albedo, so this only marks material boundaries, loosely.
    pub albedo_sigma: f32,
    /// False restricts neighbours to the texel's own page within the radius in atlas texels:
    /// atlas-only filtering, for comparison.
    pub world_neighbours: bool,
}

impl Default for DenoiseSettings {
    fn default() -> Self {
        Self {
            radius: 2.0,
            passes: 2,
            strength: 3.0,
            normal_power: 32,
            min_normal_dot: 0.9,
            plane_sigma: 0.25,
            albedo_sigma: 0.3,
            world_neighbours: true,
        }
    }
}

/// How much noisier than a texel a neighbour must be before it weighs less.
const CONFIDENCE_RATIO: f32 = 8.0;

/// Variances further apart than this (σ 8× apart) are two regimes of noise, not one regime's
/// scatter: a texel's local variance averages only its own regime.
const VARIANCE_REGIME: f32 = 64.0;

/// A guided texel as the filter reads it: one cache line.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
struct Point {
    position: Vec3,
    normal: Vec3,
    albedo: Vec3,
    value: Vec3,
    variance: f32,
    /// The variance the value term reads: the texel's own, averaged over its geometric
    /// neighbours (an estimate from a few samples alone is too noisy to judge by).
    local_variance: f32,
    page: u32,
    texel: u32,
}

/// One texel's filtered value and its neighbours' figures.
#[derive(Clone, Copy, Default)]
struct Filtered {
    value: Vec3,
    variance: f32,
    neighbours: u32,
    weight: f32,
    cross_page: f32,
}

/// What a pass needs besides the points.
struct Pass<'a> {
    settings: &'a DenoiseSettings,
    pages: Vec<PageScale>,
}

/// A page's sizes in one pass.
#[derive(Clone, Copy)]
struct PageScale {
    /// World radius of the filter.
    radius: f32,
    /// World size of a texel.
    texel: f32,
    /// Radius in texels.
    radius_texels: f32,
    width: u32,
}

/// Denoises `pages` in place. `guides[page][texel]` (row-major, one per texel) is `None` for
/// texels no triangle owns; `texel_size[page]` is the world size of a texel of that page (see
/// [`texel_sizes`]). Texels without a guide, and pages whose texel size is not a positive
/// number, are left as they are and lend nothing to others. Runs in the current rayon pool.
/// Panics when the lengths do not match or a setting is out of range.
pub fn denoise(
    pages: &mut [Lightmap],
    guides: &[Vec<Option<Guide>>],
    texel_size: &[f32],
    settings: &DenoiseSettings,
) -> DenoiseReport {
    let start = Instant::now();
    let st = settings;
    assert!(
        st.radius > 0.0 && st.plane_sigma > 0.0 && st.albedo_sigma > 0.0 && st.strength >= 0.0,
        "denoise settings: radius, plane_sigma and albedo_sigma must be positive, strength not negative"
    );
    assert_eq!(guides.len(), pages.len(), "one guide list per page");
    assert_eq!(texel_size.len(), pages.len(), "one texel size per page");
    for (k, (g, lm)) in guides.iter().zip(pages.iter()).enumerate() {
        assert_eq!(g.len(), lm.texels.len(), "page {k}: one guide slot per texel");
    }
    let mut points = gather(pages, guides, texel_size);
    let mut report =
        DenoiseReport { texels: points.len() as u64, passes: settings.passes, ..Default::default() };
    let (mut count, mut weight, mut cross) = (0u64, 0f64, 0f64);
    for pass in 0..settings.passes {
        if points.is_empty() {
            break;
        }
        let radius = settings.radius * (1u32 << pass.min(16)) as f32;
        let ctx = Pass {
            settings,
            pages: (0..pages.len())
                .map(|k| PageScale {
                    radius: radius * texel_size[k],
                    texel: texel_size[k],
                    radius_texels: radius,
                    width: pages[k].width,
                })
                .collect(),
        };
        let grid =
            HashGrid::build(&points.iter().map(|p| p.position).collect::<Vec<_>>(), cell(&points, &ctx));
        let mut sorted: Vec<Point> = grid.order.iter().map(|&i| points[i as usize]).collect();
        if pass == 0 {
            let local = per_point(&grid, &sorted, &ctx, local_variance);
            sorted.iter_mut().zip(local).for_each(|(p, v)| p.local_variance = v);
        } else {
            // The variances carried from the pass before are means over neighbours already.
            sorted.iter_mut().for_each(|p| p.local_variance = p.variance);
        }
        let (sorted, ctx) = (&sorted, &ctx);
        let out: Vec<Filtered> = per_point(&grid, sorted, ctx, filter);
        for (&id, f) in grid.order.iter().zip(&out) {
            let p = &mut points[id as usize];
            p.value = f.value;
            p.variance = f.variance;
            count += f.neighbours as u64;
            weight += f.weight as f64;
            cross += f.cross_page as f64;
        }
    }
    for p in &points {
        pages[p.page as usize].texels[p.texel as usize] = p.value.to_array();
    }
    let visits = (report.texels * settings.passes as u64).max(1) as f64;
    report.mean_neighbours = count as f64 / visits;
    report.cross_page_share = if weight > 0.0 { cross / weight } else { 0.0 };
    report.seconds = start.elapsed().as_secs_f64();
    report
}

/// The guided texels of pages with a texel size, page by page in texel order.
fn gather(pages: &[Lightmap], guides: &[Vec<Option<Guide>>], texel_size: &[f32]) -> Vec<Point> {
    let mut points = Vec::new();
    for (k, g) in guides.iter().enumerate() {
        if !(texel_size[k] > 0.0 && texel_size[k].is_finite()) {
            continue;
        }
        for (t, guide) in g.iter().enumerate() {
            let Some(guide) = guide else { continue };
            if !guide.position.is_finite() {
                continue;
            }
            let variance = guide.variance;
            points.push(Point {
                position: guide.position,
                normal: guide.normal.normalize_or_zero(),
                albedo: guide.albedo,
                value: Vec3::from(pages[k].texels[t]),
                variance: if variance > 0.0 && variance.is_finite() { variance } else { 0.0 },
                local_variance: 0.0,
                page: k as u32,
                texel: t as u32,
            });
        }
    }
    points
}

/// Grid cell side: the median world radius over the texels (a texel of a page with larger
/// texels scans more cells).
fn cell(points: &[Point], ctx: &Pass) -> f32 {
    let mut per_page = vec![0u64; ctx.pages.len()];
    for p in points {
        per_page[p.page as usize] += 1;
    }
    let mut radii: Vec<(f32, u64)> =
        per_page.iter().enumerate().filter(|(_, &n)| n > 0).map(|(k, &n)| (ctx.pages[k].radius, n)).collect();
    radii.sort_by(|a, b| a.0.total_cmp(&b.0));
    let half = points.len() as u64 / 2;
    let mut seen = 0;
    for (r, n) in radii {
        seen += n;
        if seen > half {
            return r;
        }
    }
    1.0
}

/// Filters the point at `i` of `pts` (sorted in grid order) over the points of `runs`.
fn filter(i: usize, pts: &[Point], runs: &[Run], ctx: &Pass) -> Filtered {
    let s = ctx.settings;
    let c = &pts[i];
    let keep = Filtered { value: c.value, variance: c.variance, ..Default::default() };
    if !c.value.is_finite() {
        return keep;
    }
    let PageScale { radius: r, texel: h, radius_texels: r_texels, width } = ctx.pages[c.page as usize];
    let (r2, inv_2ss) = (r * r, 2.0 / (r * r));
    let inv_plane = 1.0 / (s.plane_sigma * h);
    let inv_2sa = 0.5 / (s.albedo_sigma * s.albedo_sigma);
    let k2 = s.strength * s.strength;
    let atlas_xy = |p: &Point| (p.texel % width, p.texel / width);
    let (cx, cy) = atlas_xy(c);
    let (mut sum, mut wsum, mut w2var) = (Vec3::ZERO, 0.0f32, 0.0f32);
    let mut out = keep;
    for run in runs.iter().filter(|run| run.distance_squared(c.position) < r2) {
        let start = run.start;
        for (j, q) in pts[start..run.end].iter().enumerate() {
            let d = q.position - c.position;
            let d2 = d.length_squared();
            let cos = c.normal.dot(q.normal);
            if d2 >= r2 || cos < s.min_normal_dot || !q.value.is_finite() {
                continue;
            }
            if !s.world_neighbours {
                let (qx, qy) = atlas_xy(q);
                let (dx, dy) = (qx as f32 - cx as f32, qy as f32 - cy as f32);
                if q.page != c.page || dx * dx + dy * dy > r_texels * r_texels {
                    continue;
                }
            }
            let plane = c.normal.dot(d) * inv_plane;
            let dv = (q.value - c.value).length_squared() / 3.0;
            let v = c.local_variance + q.local_variance;
            let excess = (dv - v).max(0.0);
            let value = if excess > 0.0 { excess / (k2 * v).max(f32::MIN_POSITIVE) } else { 0.0 };
            let exponent =
                d2 * inv_2ss + 0.5 * plane * plane + (q.albedo - c.albedo).length_squared() * inv_2sa + value;
            let confidence = if q.local_variance > 0.0 {
                (CONFIDENCE_RATIO * c.local_variance / q.local_variance).min(1.0)
            } else {
                1.0
            };
            let w = (-exponent).exp() * power(cos, s.normal_power) * confidence;
            if w > 0.0 {
                sum += q.value * w;
                wsum += w;
                w2var += w * w * q.variance;
                if start + j != i {
                    out.neighbours += 1;
                    out.weight += w;
                    if q.page != c.page {
                        out.cross_page += w;
                    }
                }
            }
        }
    }
    if wsum > 0.0 {
        out.value = sum / wsum;
        out.variance = w2var / (wsum * wsum);
    }
    out
}

/// `f(i, sorted, runs, ctx)` for every sorted point `i`, in order, `runs` the grid cells within
/// the filter's reach of `i`'s cell.
fn per_point<T: Send>(
    grid: &HashGrid,
    sorted: &[Point],
    ctx: &Pass,
    f: impl Fn(usize, &[Point], &[Run], &Pass) -> T + Sync,
) -> Vec<T> {
    grid.cells
        .par_iter()
        .flat_map_iter(|cell| {
            let (start, end) = (cell.start as usize, cell.end as usize);
            let r = sorted[start..end].iter().map(|p| ctx.pages[p.page as usize].radius).fold(0.0, f32::max);
            let mut runs = Vec::new();
            grid.runs_near(cell.coords, grid.reach(r), &mut runs);
            let f = &f;
            (start..end).map(move |i| f(i, sorted, &runs, ctx))
        })
        .collect()
}

/// The mean variance of the point at `i` and its neighbours within the radius on its plane
/// (spatial, normal and plane terms only).
fn local_variance(i: usize, pts: &[Point], runs: &[Run], ctx: &Pass) -> f32 {
    let s = ctx.settings;
    let c = &pts[i];
    let PageScale { radius: r, texel: h, .. } = ctx.pages[c.page as usize];
    let (r2, inv_2ss) = (r * r, 2.0 / (r * r));
    let inv_plane = 1.0 / (s.plane_sigma * h);
    let (mut sum, mut wsum) = (0.0f32, 0.0f32);
    for run in runs.iter().filter(|run| run.distance_squared(c.position) < r2) {
        for q in &pts[run.start..run.end] {
            let d = q.position - c.position;
            let d2 = d.length_squared();
            let cos = c.normal.dot(q.normal);
            if d2 >= r2
                || cos < s.min_normal_dot
                || !q.value.is_finite()
                || q.variance > VARIANCE_REGIME * c.variance
                || c.variance > VARIANCE_REGIME * q.variance
            {
                continue;
            }
            let plane = c.normal.dot(d) * inv_plane;
            let w = (-(d2 * inv_2ss + 0.5 * plane * plane)).exp() * power(cos, s.normal_power);
            sum += w * q.variance;
            wsum += w;
        }
    }
    if wsum > 0.0 {
        sum / wsum
    } else {
        c.variance
    }
}

/// `x^k` for k ≥ 0 by squaring (`powi` with a run-time exponent is a library call).
fn power(x: f32, k: u32) -> f32 {
    let (mut base, mut k, mut out) = (x, k, 1.0);
    while k > 0 {
        if k & 1 == 1 {
            out *= base;
        }
        base *= base;
        k >>= 1;
    }
    out
}

/// Per page, the world size of a texel estimated from its guides: the median distance between
/// guided texels that are neighbours in the atlas (right or below) with normals within ~8°.
/// 0 for a page with no such pair (it is then left alone by [`denoise`]).
pub fn texel_sizes(pages: &[Lightmap], guides: &[Vec<Option<Guide>>]) -> Vec<f32> {
    pages
        .par_iter()
        .zip(guides)
        .map(|(lm, g)| {
            let (w, h) = (lm.width as usize, lm.height as usize);
            let mut d = Vec::new();
            for y in 0..h {
                for x in 0..w {
                    let Some(a) = g[y * w + x] else { continue };
                    let right = (x + 1 < w).then(|| g[y * w + x + 1]).flatten();
                    let below = (y + 1 < h).then(|| g[(y + 1) * w + x]).flatten();
                    for b in [right, below].into_iter().flatten() {
                        let len = a.position.distance(b.position);
                        if a.normal.dot(b.normal) > 0.99 && len > 0.0 && len.is_finite() {
                            d.push(len);
                        }
                    }
                }
            }
            if d.is_empty() {
                return 0.0;
            }
            let mid = d.len() / 2;
            *d.select_nth_unstable_by(mid, f32::total_cmp).1
        })
        .collect()
}

/// The guides of every texel of the atlas (surface point, shading normal, albedo), variance 0
/// for the integrator to fill.
pub fn atlas_guides(atlas: &Atlas, shading: &Shading) -> Vec<Vec<Option<Guide>>> {
    atlas
        .pages
        .iter()
        .map(|page| {
            let mesh = &atlas.scene.meshes[page.batch];
            (0..page.texel_count() as u32)
                .into_par_iter()
                .map(|t| {
                    let s = page.sample(t % page.width, t / page.width)?;
                    let sp = SurfacePoint::at(mesh, &s);
                    let albedo = shading.albedo(page.batch, s.triangle as usize, s.bary);
                    Some(Guide { position: sp.position, normal: sp.normal, albedo, variance: 0.0 })
                })
                .collect()
        })
        .collect()
}

/// Bytes a denoise holds per guided texel at its peak (the points, their sorted copy, the
/// filtered values, the grid's keys and order), besides the pages and guides.
pub fn working_bytes_per_texel() -> u64 {
    (2 * std::mem::size_of::<Point>() + std::mem::size_of::<Filtered>() + 12 + 16 + 16) as u64
}
