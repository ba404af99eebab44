//! The bake driver: builds the BVH, walks every tile's texels in parallel, assembles pages.
//!
//! Output is deterministic: each texel depends only on its own sample point, so the bytes are
//! identical whatever the thread count or tile order.

use crate::bvh::Bvh;
use crate::direct::DirectContext;
use crate::surface::SurfacePoint;
use crate::tiles::{tiles, Tile};
use glam::Vec3;
use lumel_atlas::Atlas;
use lumel_scene::{Lightmap, Scene};
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

#[derive(Clone, Debug)]
pub struct BakeSettings {
    /// Worker threads; `None` uses every core.
    pub threads: Option<usize>,
    /// Tile side in texels.
    pub tile_size: u32,
    /// Ray offset as a fraction of the scene's bounding-box diagonal.
    pub relative_eps: f32,
    /// Relaxation sweeps of seam stitching after the bake (chart atlases, `seams.rs`);
    /// 0 leaves chart borders as baked.
    pub seam_sweeps: u32,
}

impl Default for BakeSettings {
    fn default() -> Self {
        Self { threads: None, tile_size: 64, relative_eps: 1e-4, seam_sweeps: 8 }
    }
}

/// Figures of one bake, printed by `lumel bake --json`.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BakeReport {
    pub triangles: usize,
    pub degenerate_triangles: usize,
    pub batches: usize,
    pub pages: usize,
    /// Texels of all pages.
    pub texels: u64,
    /// Texels owned by a triangle (inside a footprint or filled).
    pub baked_texels: u64,
    pub rays: u64,
    /// Vertices before and after the atlas cloned shared ones.
    pub vertices_in: usize,
    pub vertices_out: usize,
    pub tiles: usize,
    pub threads: usize,
    /// Smooth chart-border edges stitched after the bake (chart atlases), within and across
    /// pages; 0 when stitching is off.
    pub seam_edges: usize,
    pub bvh_seconds: f64,
    /// Wall time of the whole bake (BVH build included).
    pub seconds: f64,
}

#[derive(Debug, thiserror::Error)]
pub enum BakeError {
    #[error("could not start {0} bake threads: {1}")]
    Threads(usize, String),
}

/// Bakes every page of the atlas. `progress(done, total)` is called as tiles finish.
pub fn bake(
    atlas: &Atlas,
    settings: &BakeSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport), BakeError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = settings.threads {
        builder = builder.num_threads(n);
    }
    let pool =
        builder.build().map_err(|e| BakeError::Threads(settings.threads.unwrap_or(0), e.to_string()))?;
    pool.install(|| bake_in_pool(atlas, settings, progress))
}

fn bake_in_pool(
    atlas: &Atlas,
    settings: &BakeSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Vec<Lightmap>, BakeReport), BakeError> {
    let start = Instant::now();
    let scene = &atlas.scene;
    let bvh = Bvh::build(&world_triangles(scene));
    let bvh_seconds = start.elapsed().as_secs_f64();
    let diagonal = scene.bounds().map(|(lo, hi)| (hi - lo).length()).unwrap_or(1.0).max(1e-6);
    let ctx = DirectContext {
        bvh: &bvh,
        lights: &scene.lights,
        eps: diagonal * settings.relative_eps,
        far: diagonal * 4.0,
    };
    let work = tiles(&atlas.pages, settings.tile_size);
    let total = work.len() as u64;
    let done = AtomicU64::new(0);
    let results: Vec<(Vec<[f32; 3]>, u64, u64)> = work
        .par_iter()
        .map(|tile| {
            let r = bake_tile(atlas, &ctx, tile);
            progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            r
        })
        .collect();

    let mut pages: Vec<Lightmap> =
        atlas.pages.iter().map(|p| Lightmap::new(p.width, p.height, p.filter)).collect();
    let mut report = BakeReport {
        triangles: scene.triangle_count(),
        degenerate_triangles: scene.degenerate_triangles,
        batches: scene.meshes.len(),
        pages: pages.len(),
        texels: atlas.pages.iter().map(|p| p.texel_count() as u64).sum(),
        tiles: work.len(),
        threads: rayon::current_num_threads(),
        bvh_seconds,
        ..Default::default()
    };
    for (tile, (texels, baked, rays)) in work.iter().zip(results) {
        let page = &mut pages[tile.page as usize];
        for row in 0..tile.height {
            let dst = ((tile.y + row) * page.width + tile.x) as usize;
            let src = (row * tile.width) as usize;
            page.texels[dst..dst + tile.width as usize]
                .copy_from_slice(&texels[src..src + tile.width as usize]);
        }
        report.baked_texels += baked;
        report.rays += rays;
    }
    report.seam_edges = crate::seams::stitch(atlas, &mut pages, settings.seam_sweeps);
    report.seconds = start.elapsed().as_secs_f64();
    Ok((pages, report))
}

/// Irradiance of each texel of one tile (row-major), texels baked and rays cast.
/// Shadow rays are traced one at a time in texel order: neighbouring texels' rays towards one
/// light are coherent, and on the cloister this beats the BVH's interleaved stream (which wins
/// on incoherent rays) by 1.4× (`lumel bench bake --threads 1`: 6.1–6.6 s against 8.8 s).
fn bake_tile(atlas: &Atlas, ctx: &DirectContext, tile: &Tile) -> (Vec<[f32; 3]>, u64, u64) {
    let page = &atlas.pages[tile.page as usize];
    let mesh = &atlas.scene.meshes[page.batch];
    let mut queries = Vec::new();
    let mut owner = Vec::new();
    let mut baked = 0;
    for y in 0..tile.height {
        for x in 0..tile.width {
            let Some(sample) = page.sample(tile.x + x, tile.y + y) else { continue };
            ctx.shadow_queries(&SurfacePoint::at(mesh, &sample), &mut queries);
            owner.resize(queries.len(), y * tile.width + x);
            baked += 1;
        }
    }
    let mut out = vec![Vec3::ZERO; (tile.width * tile.height) as usize];
    for (q, &texel) in queries.iter().zip(&owner) {
        if q.ray.tmax > 0.0 && !ctx.bvh.occluded(&q.ray) {
            out[texel as usize] += q.irradiance;
        }
    }
    (out.iter().map(Vec3::to_array).collect(), baked, queries.len() as u64)
}

/// Every triangle of the scene in world space, mesh by mesh.
pub fn world_triangles(scene: &Scene) -> Vec<[Vec3; 3]> {
    scene
        .meshes
        .iter()
        .flat_map(|m| m.indices.chunks_exact(3).map(|t| [0, 1, 2].map(|c| m.positions[t[c] as usize])))
        .collect()
}

/// The baked scene: the atlas's batched scene with its lightmap pages filled in.
pub fn baked_scene(atlas: &Atlas, pages: Vec<Lightmap>) -> Scene {
    let mut scene = atlas.scene.clone();
    scene.lightmaps = pages;
    scene
}
