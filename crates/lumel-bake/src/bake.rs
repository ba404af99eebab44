//! The bake driver: builds the BVH, runs the integrator's passes (direct light, then the final
//! gather over the indirect cache, which holds the later bounces) over every tile's texels in
//! parallel, assembles pages, fills texels inside geometry, stitches seams.
//!
//! Output is deterministic: each texel depends only on its own samples (hashed from its page,
//! position and pass) and the previous pass, so the bytes are identical whatever the thread
//! count or tile order.

use crate::geometry::SceneGeometry;
use crate::integrator::cache::IndirectCache;
use crate::integrator::lights::DirectLight;
use crate::integrator::{fill_invalid, Fill, Integrator, TexelResult};
use crate::shading::Shading;
use crate::tiles::{tiles, Tile};
use crate::{BakeError, BakeReport, BakeSettings, Resources};
use glam::{Vec3, Vec4};
use lumel_atlas::Atlas;
use lumel_scene::{Lightmap, Scene};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

/// Bakes every page of the atlas on every core, with no memory bound: the pages and the
/// bake's figures. `progress(done, total)` is called as tiles finish. [`Baker`](crate::Baker)
/// is the whole bake of a scene, with [`Resources`].
pub fn bake(
    atlas: &Atlas,
    settings: &BakeSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport), BakeError> {
    bake_with(atlas, settings, &Resources::default(), progress)
}

/// [`bake`] within `resources`.
pub fn bake_with(
    atlas: &Atlas,
    settings: &BakeSettings,
    resources: &Resources,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport), BakeError> {
    // Before anything is allocated: can the denoiser run, does one page's work fit the budget?
    settings.check_denoiser()?;
    let plan = crate::memory::plan(atlas, settings, resources)?;
    in_pool(resources, || bake_in_pool(atlas, settings, &plan, progress))
}

/// Runs `f` on a pool of `resources.threads` threads (all cores by default).
pub(crate) fn in_pool<T: Send>(
    resources: &Resources,
    f: impl FnOnce() -> Result<T, BakeError> + Send,
) -> Result<T, BakeError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = resources.threads {
        builder = builder.num_threads(n);
    }
    let threads = resources.threads.unwrap_or(0);
    let pool = builder.build().map_err(|e| BakeError::Threads { threads, message: e.to_string() })?;
    pool.install(f)
}

/// The integrator of `settings` over `geo`.
pub(crate) fn integrator<'a>(
    atlas: &'a Atlas,
    geo: &'a SceneGeometry<'a>,
    settings: &BakeSettings,
) -> Integrator<'a> {
    Integrator {
        atlas,
        geo,
        direct: DirectLight::new(geo, settings.emissive_lights),
        direct_samples: settings.direct_samples,
        indirect_samples: settings.indirect_samples,
        ao: settings.ao,
        leak_probes: settings.leak_probes,
    }
}

/// One pass's results per page, texel by texel (row-major); texels no triangle owns are
/// `TexelResult::default()`.
pub type PassResults = Vec<Vec<TexelResult>>;

/// Pass `pass` over `work` (pass 0: direct light; pass 1 the final gather over `previous`,
/// pass 0's filled pages, and the cache of the later bounces): per tile its texels row by row,
/// `None` where no triangle owns one. `progress(1)` is called as each tile finishes.
pub(crate) fn run_tiles(
    integrator: &Integrator,
    work: &[Tile],
    pass: u32,
    previous: Option<(&[Lightmap], &IndirectCache)>,
    progress: &(dyn Fn() + Sync),
) -> Vec<Vec<Option<TexelResult>>> {
    let texel = |pi: usize, x: u32, y: u32| match previous {
        Some((direct, cache)) if pass > 0 => integrator.gather_texel(direct, cache, pass, pi, x, y),
        _ => integrator.direct_texel(pi, x, y),
    };
    work.par_iter()
        .map(|tile| {
            let mut out = Vec::with_capacity((tile.width * tile.height) as usize);
            for y in tile.y..tile.y + tile.height {
                for x in tile.x..tile.x + tile.width {
                    out.push(texel(tile.page as usize, x, y));
                }
            }
            progress();
            out
        })
        .collect()
}

/// Default results for every texel of every page.
pub fn empty_results(atlas: &Atlas) -> PassResults {
    atlas.pages.iter().map(|p| vec![TexelResult::default(); p.texel_count()]).collect()
}

/// Puts one tile's results (row by row, `None` for texels no triangle owns) into its page.
pub fn place(atlas: &Atlas, pages: &mut PassResults, tile: &Tile, texels: Vec<Option<TexelResult>>) {
    let page = &mut pages[tile.page as usize];
    let width = atlas.pages[tile.page as usize].width;
    for (k, r) in texels.into_iter().enumerate() {
        let (x, y) = (tile.x + k as u32 % tile.width, tile.y + k as u32 / tile.width);
        if let Some(r) = r {
            page[(y * width + x) as usize] = r;
        }
    }
}

fn to_lightmaps(atlas: &Atlas, results: &[Vec<TexelResult>], base: Option<&[Lightmap]>) -> Vec<Lightmap> {
    atlas
        .pages
        .iter()
        .enumerate()
        .map(|(pi, p)| {
            let mut lm = Lightmap::new(p.width, p.height, p.filter);
            for (i, r) in results[pi].iter().enumerate() {
                let under = base.map_or(Vec3::ZERO, |b| Vec3::from(b[pi].texels[i]));
                lm.texels[i] = (under + r.irradiance).to_array();
            }
            lm
        })
        .collect()
}

/// What the passes done so far leave for the next: pass 0's results, the filled pages of the
/// last pass, and that pass's gather results when it was a bounce.
pub struct Passes {
    /// Pass 0's results (direct light, AO, directions, inside-geometry flags, normals).
    pub first: PassResults,
    /// Per page and texel: false for a texel inside geometry (filled from its neighbours).
    pub valid: Vec<Vec<bool>>,
    /// Pass 0's irradiance as pages, unfilled.
    pub direct: Vec<Lightmap>,
    /// The filled pages of the last pass done: what the next pass reads.
    pub pages: Vec<Lightmap>,
    /// The last pass's gather results, when it was a bounce.
    pub last: Option<PassResults>,
    /// Passes done (1 after direct light).
    pub done: u32,
    /// Rays and samples of every pass so far.
    pub rays: u64,
    /// Samples of every pass so far.
    pub samples: u64,
    /// Bounces the indirect cache under the final gather converged in (0 before it).
    pub cache_bounces: u32,
}

impl Passes {
    /// After pass 0.
    pub fn after_direct(atlas: &Atlas, first: PassResults) -> Self {
        let valid: Vec<Vec<bool>> = first
            .iter()
            .zip(&atlas.pages)
            .map(|(r, p)| {
                (0..r.len())
                    .map(|i| r[i].valid || p.owner(i as u32 % p.width, i as u32 / p.width).is_none())
                    .collect()
            })
            .collect();
        let direct = to_lightmaps(atlas, &first, None);
        let mut pages = direct.clone();
        fill(atlas, &mut pages, &valid, Fill::Darkest);
        let (rays, samples) = tally(&first);
        Self { first, valid, direct, pages, last: None, done: 1, rays, samples, cache_bounces: 0 }
    }

    /// Pass 0's results with `pages`, the filled pages of the pass `done − 1` (as a merged
    /// state file keeps them); `rays` and `samples` of the passes so far.
    pub fn resume(
        atlas: &Atlas,
        first: PassResults,
        pages: Vec<Lightmap>,
        done: u32,
        rays: u64,
        samples: u64,
    ) -> Self {
        let mut p = Self::after_direct(atlas, first);
        p.pages = pages;
        (p.done, p.rays, p.samples) = (done, rays, samples);
        p
    }

    /// Adds the bounce pass `self.done` gathered over `self.pages`.
    pub fn add_bounce(&mut self, atlas: &Atlas, gathered: PassResults) {
        let (rays, samples) = tally(&gathered);
        self.rays += rays;
        self.samples += samples;
        self.pages = to_lightmaps(atlas, &gathered, Some(&self.direct));
        fill(atlas, &mut self.pages, &self.valid, Fill::Darkest);
        self.last = Some(gathered);
        self.done += 1;
    }
}

/// Rays and samples of one pass.
fn tally(results: &[Vec<TexelResult>]) -> (u64, u64) {
    let all = results.iter().flatten();
    all.fold((0, 0), |(r, s), t| (r + t.rays as u64, s + t.samples as u64))
}

fn bake_in_pool(
    atlas: &Atlas,
    settings: &BakeSettings,
    plan: &crate::memory::MemoryPlan,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport), BakeError> {
    let start = Instant::now();
    let geo = SceneGeometry::new(&atlas.scene, settings.relative_eps);
    let bvh_seconds = start.elapsed().as_secs_f64();
    let integrator = integrator(atlas, &geo, settings);
    let work = tiles(&atlas.pages, settings.tile_size);
    let total = work.len() as u64 * settings.passes() as u64;
    let done = AtomicU64::new(0);
    let tick = || {
        #[cfg(feature = "test-hooks")]
        lumel_io::fs::test_hooks::stall_at("bake");
        progress(done.fetch_add(1, Ordering::Relaxed) + 1, total)
    };
    // Each pass bakes the plan's page groups in turn, placing a group's results before the next.
    let groups: Vec<Vec<Tile>> = plan
        .groups
        .iter()
        .map(|g| work.iter().copied().filter(|t| g.contains(&(t.page as usize))).collect())
        .collect();
    let run = |pass: u32, previous: Option<(&[Lightmap], &IndirectCache)>| {
        let mut pages = empty_results(atlas);
        for group in &groups {
            for (tile, texels) in group.iter().zip(run_tiles(&integrator, group, pass, previous, &tick)) {
                place(atlas, &mut pages, tile, texels);
            }
        }
        pages
    };
    // Pass 0: direct light, AO, points inside geometry.
    let t = Instant::now();
    let mut passes = Passes::after_direct(atlas, run(0, None));
    let mut pass_seconds = vec![t.elapsed().as_secs_f64()];
    // Pass 1: the final gather, over pass 0's pages and the cache of the later bounces.
    if settings.bounces > 0 {
        let t = Instant::now();
        let cache = IndirectCache::solve(&integrator, &passes.pages, settings.bounces - 1);
        let gathered = run(1, Some((&passes.pages, &cache)));
        passes.add_bounce(atlas, gathered);
        passes.cache_bounces = cache.bounces;
        pass_seconds.push(t.elapsed().as_secs_f64());
    }
    let mut report = BakeReport {
        tiles: work.len(),
        bvh_seconds,
        pass_seconds,
        page_groups: plan.groups.len(),
        model_peak_bytes: plan.peak,
        model_min_bytes: plan.min,
        ..Default::default()
    };
    let pages = finish(atlas, settings, &geo.shading, passes, &mut report)?;
    report.seconds = start.elapsed().as_secs_f64();
    Ok((pages, report))
}

/// After the last pass: AO and directional pages, denoising, seam stitching; fills in the
/// report's counts (not its times, tiles or BVH time). Fails only when the denoiser does.
pub fn finish(
    atlas: &Atlas,
    settings: &BakeSettings,
    shading: &Shading,
    passes: Passes,
    report: &mut BakeReport,
) -> Result<Vec<Lightmap>, BakeError> {
    let scene = &atlas.scene;
    let Passes { first, valid, mut pages, last, rays, samples, direct, cache_bounces, .. } = passes;
    drop(direct);
    report.triangles = scene.triangle_count();
    report.degenerate_triangles = scene.degenerate_triangles;
    report.batches = scene.meshes.len();
    report.pages = atlas.pages.len();
    report.texels = atlas.pages.iter().map(|p| p.texel_count() as u64).sum();
    report.threads = rayon::current_num_threads();
    // The final gather's bounce and those of the indirect cache under it.
    report.bounces = settings.bounces.min(1) + cache_bounces;
    (report.rays, report.samples) = (rays, samples);
    report.baked_texels = atlas
        .pages
        .iter()
        .map(|p| {
            (0..p.texel_count() as u32).filter(|&i| p.owner(i % p.width, i / p.width).is_some()).count()
                as u64
        })
        .sum();
    report.inside_texels = valid.iter().flatten().filter(|v| !**v).count() as u64;
    let last_results = last;
    let last = last_results.as_ref();
    // Directional pages: Σ luminance · direction of pass 0 and of the last bounce pass (whose
    // gather holds every bounce), filled like the irradiance, normalised (not denoised or
    // stitched, so done here, before the per-texel results are let go).
    // Pages whose material asks for a directional lightmap (every page with `directional`).
    let directional: Vec<bool> = atlas
        .pages
        .iter()
        .map(|p| settings.directional || scene.materials[scene.meshes[p.batch].material].directional_lightmap)
        .collect();
    let directions = directional.iter().any(|d| *d).then(|| {
        let sum = |pi: usize, i: usize| {
            let bounce = last.map_or(Vec4::ZERO, |l| l[pi][i].direction);
            first[pi][i].direction + bounce
        };
        let mut vectors = to_pages(atlas, |pi, i| sum(pi, i).truncate().to_array());
        let mut weights = to_pages(atlas, |pi, i| [sum(pi, i).w; 3]);
        fill(atlas, &mut vectors, &valid, Fill::Mean);
        fill(atlas, &mut weights, &valid, Fill::Mean);
        let dirs = |pi: usize| {
            let texels = vectors[pi].texels.iter().zip(&weights[pi].texels);
            texels
                .enumerate()
                .map(|(i, (v, w))| dominant(Vec3::from(*v), w[0], first[pi][i].normal))
                .collect()
        };
        (0..atlas.pages.len()).map(|pi| directional[pi].then(|| dirs(pi))).collect::<Vec<Option<Vec<_>>>>()
    });
    // The AO channel goes through the same filling, denoising and stitching, as grey pages.
    let mut ao_pages: Option<Vec<Lightmap>> = settings.ao.map(|_| {
        let mut ao = to_grey(atlas, &first, |r| r.ao);
        fill(atlas, &mut ao, &valid, Fill::Darkest);
        ao
    });
    // Mixed lighting: the runtime lights' direct light leaves the pages (their bounces stay)
    // and their visibility goes into the shadowmask.
    let shadowmask = scene.lights.iter().any(|l| l.runtime.is_some()).then(|| {
        let mut runtime = to_pages(atlas, |pi, i| first[pi][i].runtime.to_array());
        fill(atlas, &mut runtime, &valid, Fill::Darkest);
        for (page, r) in pages.iter_mut().zip(&runtime) {
            for (t, r) in page.texels.iter_mut().zip(&r.texels) {
                *t = [0, 1, 2].map(|c| (t[c] - r[c]).max(0.0));
            }
        }
        let mask = |pi: usize, i: usize| first[pi][i].shadowmask;
        let mut rgb = to_pages(atlas, |pi, i| mask(pi, i).truncate().to_array());
        let mut alpha = to_pages(atlas, |pi, i| [mask(pi, i).w; 3]);
        fill(atlas, &mut rgb, &valid, Fill::Mean);
        fill(atlas, &mut alpha, &valid, Fill::Mean);
        let rgba = |(c, a): (&Lightmap, &Lightmap)| -> Vec<[f32; 4]> {
            c.texels.iter().zip(&a.texels).map(|(c, a)| [c[0], c[1], c[2], a[0]]).collect()
        };
        rgb.iter().zip(&alpha).map(rgba).collect::<Vec<_>>()
    });
    // What denoising weighs by; then the per-texel results go before its points are made.
    let per_texel = |v: &dyn Fn(usize, usize) -> f32| -> Vec<Vec<f32>> {
        first.iter().enumerate().map(|(pi, r)| (0..r.len()).map(|i| v(pi, i)).collect()).collect()
    };
    let denoising = settings.denoise.is_some() && settings.denoiser == crate::Denoiser::Builtin;
    let variance = denoising
        .then(|| per_texel(&|pi, i| first[pi][i].variance + last.map_or(0.0, |l| l[pi][i].variance)));
    let ao_variance = (denoising && ao_pages.is_some()).then(|| per_texel(&|pi, i| first[pi][i].ao_variance));
    drop(first);
    drop(last_results);
    if let (Some(ds), Some(variance)) = (&settings.denoise, variance) {
        let t = Instant::now();
        let mut guides = crate::denoise::atlas_guides(atlas, shading);
        let set_variance = |g: &mut [Vec<Option<crate::denoise::Guide>>], v: &[Vec<f32>]| {
            for (page, v) in g.iter_mut().zip(v) {
                for (g, v) in page.iter_mut().zip(v) {
                    if let Some(g) = g {
                        g.variance = *v;
                    }
                }
            }
        };
        set_variance(&mut guides, &variance);
        drop(variance);
        let sizes = crate::denoise::texel_sizes(&pages, &guides);
        crate::denoise::denoise(&mut pages, &guides, &sizes, ds);
        if let (Some(ao), Some(v)) = (&mut ao_pages, &ao_variance) {
            set_variance(&mut guides, v);
            crate::denoise::denoise(ao, &guides, &sizes, ds);
        }
        report.denoise_seconds = t.elapsed().as_secs_f64();
    }
    if settings.denoise.is_some() && settings.denoiser == crate::Denoiser::Oidn {
        report.denoise_seconds = crate::denoise::oidn_pages(atlas, &mut pages, ao_pages.as_deref_mut())?;
    }
    let t = Instant::now();
    report.seam_edges = crate::seams::stitch(atlas, &mut pages, settings.seam_sweeps);
    if let Some(ao) = &mut ao_pages {
        crate::seams::stitch(atlas, ao, settings.seam_sweeps);
    }
    report.seam_seconds = t.elapsed().as_secs_f64();
    if let Some(ao) = ao_pages {
        for (lm, a) in pages.iter_mut().zip(ao) {
            lm.ao = Some(a.texels.iter().map(|t| t[0].clamp(0.0, 1.0)).collect());
        }
    }
    for (lm, dirs) in pages.iter_mut().zip(directions.into_iter().flatten()) {
        lm.direction = dirs;
    }
    for (lm, mask) in pages.iter_mut().zip(shadowmask.into_iter().flatten()) {
        lm.shadowmask = Some(mask);
    }
    Ok(pages)
}

/// Pages of `value(page, texel index)`.
fn to_pages(atlas: &Atlas, value: impl Fn(usize, usize) -> [f32; 3]) -> Vec<Lightmap> {
    let pages = atlas.pages.iter().enumerate();
    pages
        .map(|(pi, p)| {
            let mut lm = Lightmap::new(p.width, p.height, p.filter);
            lm.texels.iter_mut().enumerate().for_each(|(i, t)| *t = value(pi, i));
            lm
        })
        .collect()
}

/// (unit dominant direction, directionality k = |Σ wᵢ lᵢ| / Σ wᵢ) from the weighted sums; a
/// texel no light reaches gets its normal and k = 0.
fn dominant(sum: Vec3, weight: f32, normal: Vec3) -> [f32; 4] {
    let len = sum.length();
    match sum.try_normalize() {
        Some(d) if weight > 0.0 => d.extend((len / weight).min(1.0)).to_array(),
        _ => normal.try_normalize().unwrap_or(Vec3::Z).extend(0.0).to_array(),
    }
}

/// One scalar of each texel's result as grey pages.
fn to_grey(
    atlas: &Atlas,
    results: &[Vec<TexelResult>],
    value: impl Fn(&TexelResult) -> f32,
) -> Vec<Lightmap> {
    atlas
        .pages
        .iter()
        .zip(results)
        .map(|(p, r)| {
            let mut lm = Lightmap::new(p.width, p.height, p.filter);
            for (t, r) in lm.texels.iter_mut().zip(r) {
                *t = [value(r); 3];
            }
            lm
        })
        .collect()
}

/// Texels inside geometry take their chart neighbours' values as `rule` says.
fn fill(atlas: &Atlas, pages: &mut [Lightmap], valid: &[Vec<bool>], rule: Fill) {
    for ((page, lm), valid) in atlas.pages.iter().zip(pages.iter_mut()).zip(valid) {
        let mut v = valid.clone();
        fill_invalid(page, lm, &mut v, 16, rule);
    }
}

/// The baked scene: the atlas's batched scene with its lightmap pages filled in, its shadow
/// cards dropped and its moving meshes put back.
pub fn baked_scene(atlas: &Atlas, pages: Vec<Lightmap>) -> Scene {
    let mut scene = atlas.scene.clone();
    scene.lightmaps = pages;
    scene.meshes.truncate(scene.meshes.len() - atlas.shadow_cards);
    scene.materials.truncate(scene.materials.len() - atlas.shadow_cards);
    for m in &atlas.moving {
        let m = lumel_atlas::unpaged(&mut scene.materials, m.clone());
        scene.meshes.push(m);
    }
    scene
}
