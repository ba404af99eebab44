//! Part files: one shard's tiles of one pass, and their merge.
//!
//! The section holds the tile count (u32), then per tile its index in the bake's tile list
//! (u32) and its texels row by row: a flag byte (0 no triangle owns the texel, 1 a result
//! follows) and the [`TexelResult`] record.

use super::error::ShardError;
use super::format::{self, parse_header, Cursor, Reader, SectionError, PART_MAGIC, RECORD};
use super::job::{BakeId, Job, ShardId, FORMAT, MAX_SHARDS};
use super::plan::Plan;
use super::state::State;
use crate::bake::{empty_results, in_pool, integrator, place, run_tiles, Passes};
use crate::geometry::SceneGeometry;
use crate::integrator::cache::IndirectCache;
use crate::integrator::Integrator;
use crate::{BakeSettings, Resources};
use lumel_atlas::Atlas;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

/// The merged state a part of pass k ≥ 1 was baked over.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Previous {
    /// As the command line named it.
    pub file: String,
    /// The state file's id.
    pub id: String,
}

/// The readable head of a part file.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct PartHeader {
    /// Layout version ([`super::FORMAT`]).
    pub format: u32,
    #[serde(flatten)]
    /// The bake the part belongs to.
    pub bake: BakeId,
    /// 0 direct light, k ≥ 1 bounce k.
    pub pass: u32,
    /// This shard's index.
    pub shard: u32,
    /// Shards of the pass.
    pub shards: u32,
    /// The state the pass was baked over (passes ≥ 1).
    pub previous: Option<Previous>,
    /// Tiles in this part, of all the bake's.
    pub tiles: usize,
    /// Tiles of the bake.
    pub total_tiles: usize,
    /// Estimated cost of this part's tiles, of all ([`super::tile_cost`]).
    pub cost: u64,
    /// Estimated cost of every tile.
    pub total_cost: u64,
    /// Bounces the indirect cache under this part's final gather converged in (0 for pass 0).
    #[serde(default)]
    pub cache_bounces: u32,
}

/// Figures of one shard's run, printed by `lumel bake --shard … --json`.
#[derive(Clone, Debug, Default, Serialize)]
pub struct ShardReport {
    /// This shard's index.
    pub shard: u32,
    /// Shards of the pass.
    pub shards: u32,
    /// The pass baked.
    pub pass: u32,
    /// Passes of the bake.
    pub passes: u32,
    /// Tiles this shard baked.
    pub tiles: usize,
    /// Tiles of the bake.
    pub total_tiles: usize,
    /// Texels a triangle owns in this shard's tiles (its estimated cost).
    pub texels: u64,
    /// This shard's share of the estimated cost.
    pub cost_share: f64,
    /// Rays cast.
    pub rays: u64,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the BVH build, seconds.
    pub bvh_seconds: f64,
    /// The integrator over this shard's tiles.
    pub bake_seconds: f64,
    /// Wall time of writing the part, seconds.
    pub write_seconds: f64,
}

/// Bakes pass `pass` of `shard`'s tiles and writes them to `out` (atomically). Pass k ≥ 1
/// needs the merged state of pass k − 1 (`previous`: its file as named, and the state).
pub fn bake_shard(
    job: &Job,
    shard: ShardId,
    pass: u32,
    previous: Option<(&Path, &State)>,
    out: &Path,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<ShardReport, ShardError> {
    let Job { atlas, settings, resources, bake } = *job;
    settings.check_denoiser().map_err(crate::BakeError::from)?;
    if shard.count == 0 || shard.index >= shard.count || shard.count > MAX_SHARDS {
        return Err(ShardError::Set(format!(
            "shard {shard}: the index must be below the count, the count at most {}",
            MAX_SHARDS
        )));
    }
    if pass >= settings.passes() {
        return Err(ShardError::Set(format!(
            "pass {pass}: a bake with {} bounces has passes 0 to {}",
            settings.bounces,
            settings.passes() - 1
        )));
    }
    let previous_pages = match (pass, previous) {
        (0, None) => None,
        (0, Some((path, _))) => {
            return Err(ShardError::file(path, "pass 0 (direct light) reads no previous state"));
        }
        (_, None) => {
            return Err(ShardError::Set(format!(
                "pass {pass} reads the merged state of pass {} (give the state file)",
                pass - 1
            )))
        }
        (_, Some((path, state))) => {
            state.check(path, bake, pass)?;
            Some((path, state))
        }
    };
    let plan = Plan::new(atlas, settings.tile_size, shard.count);
    let mine = plan.tiles_of(shard.index);
    let work: Vec<_> = mine.iter().map(|&i| plan.tiles[i]).collect();
    let mut report = ShardReport {
        shard: shard.index,
        shards: shard.count,
        pass,
        passes: bake.passes,
        tiles: work.len(),
        total_tiles: plan.tiles.len(),
        texels: plan.cost_of(shard.index),
        cost_share: plan.cost_of(shard.index) as f64 / plan.total_cost().max(1) as f64,
        ..Default::default()
    };
    let (results, cache_bounces) = in_pool(resources, || {
        let t = Instant::now();
        let geo = SceneGeometry::new(&atlas.scene, settings.relative_eps);
        report.bvh_seconds = t.elapsed().as_secs_f64();
        report.threads = rayon::current_num_threads();
        let t = Instant::now();
        let integrator = integrator(atlas, &geo, settings);
        let done = AtomicU64::new(0);
        let total = work.len() as u64;
        let tick = || progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
        let cache = previous_pages.map(|(_, s)| cache_of(&integrator, s, settings.bounces));
        let pages = previous_pages.map(|(_, s)| s.pages.as_slice()).zip(cache.as_deref());
        let results = run_tiles(&integrator, &work, pass, pages, &tick);
        report.bake_seconds = t.elapsed().as_secs_f64();
        Ok((results, cache.map_or(0, |c| c.bounces)))
    })?;
    let t = Instant::now();
    let mut section =
        Vec::with_capacity(4 + results.iter().map(|r| 4 + r.len() * (1 + RECORD)).sum::<usize>());
    section.extend_from_slice(&(mine.len() as u32).to_le_bytes());
    for (&i, texels) in mine.iter().zip(&results) {
        section.extend_from_slice(&(i as u32).to_le_bytes());
        for r in texels {
            section.push(r.is_some() as u8);
            if let Some(r) = r {
                report.rays += r.rays as u64;
                format::put_result(&mut section, r);
            }
        }
    }
    let header = PartHeader {
        format: FORMAT,
        bake: bake.clone(),
        pass,
        shard: shard.index,
        shards: shard.count,
        previous: previous_pages
            .map(|(path, s)| Previous { file: path.display().to_string(), id: s.id.clone() }),
        tiles: mine.len(),
        total_tiles: plan.tiles.len(),
        cost: plan.cost_of(shard.index),
        total_cost: plan.total_cost(),
        cache_bounces,
    };
    let json = serde_json::to_vec_pretty(&header).map_err(|e| ShardError::file(out, e.to_string()))?;
    format::write(out, PART_MAGIC, &json, &[&section])?;
    report.write_seconds = t.elapsed().as_secs_f64();
    Ok(report)
}

/// The indirect cache over `state`'s pages. A process that bakes several parts of one pass
/// (a checkpointed bake) solves it once: the last one is kept, keyed by the state it read.
fn cache_of(integrator: &Integrator, state: &State, bounces: u32) -> Arc<IndirectCache> {
    static LAST: Mutex<Option<(String, u32, Arc<IndirectCache>)>> = Mutex::new(None);
    let mut last = LAST.lock().unwrap_or_else(|e| e.into_inner());
    if let Some((id, b, cache)) = last.as_ref() {
        if *id == state.id && *b == bounces {
            return cache.clone();
        }
    }
    let cache = Arc::new(IndirectCache::solve(integrator, &state.pages, bounces.saturating_sub(1)));
    *last = Some((state.id.clone(), bounces, cache.clone()));
    cache
}

/// Reads a part file's header only.
pub fn read_part_header(path: &Path) -> Result<PartHeader, ShardError> {
    let r = Reader::open(path, PART_MAGIC, "part")?;
    parse_header(path, &r.header)
}

/// Merges one pass's parts: checks they are one whole set ([`check_set`]) whose tiles are the
/// plan's, then gives the passes done with this one. Pass k ≥ 1 needs the merged state of
/// pass k − 1 the parts were baked over, read with its pass-0 results.
pub fn merge(
    atlas: &Atlas,
    settings: &BakeSettings,
    parts: &[(PathBuf, PartHeader)],
    previous: Option<(&Path, State)>,
) -> Result<Passes, ShardError> {
    check_set(parts)?;
    let (first_path, h) = &parts[0];
    if h.bake.passes != settings.passes() {
        return Err(ShardError::file(
            first_path,
            format!("{} passes, not {}", h.bake.passes, settings.passes()),
        ));
    }
    let plan = Plan::new(atlas, settings.tile_size, h.shards);
    let mut results = empty_results(atlas);
    for (path, header) in parts {
        read_tiles(path, header, atlas, &plan, &mut results)?;
    }
    if h.pass == 0 {
        return Ok(Passes::after_direct(atlas, results));
    }
    let Some((state_path, state)) = previous else {
        let named = h.previous.as_ref().map_or(String::new(), |p| format!(" ({})", p.file));
        return Err(ShardError::Set(format!(
            "pass {} needs the merged state of pass {} its parts were baked over{named}",
            h.pass,
            h.pass - 1
        )));
    };
    state.check(state_path, &h.bake, h.pass)?;
    if h.previous.as_ref().map(|p| &p.id) != Some(&state.id) {
        let named = h.previous.as_ref().map_or(String::new(), |p| format!(" ({})", p.file));
        return Err(ShardError::file(
            state_path,
            format!("not the state the parts were baked over{named}: it was merged again or changed"),
        ));
    }
    let Some(first) = state.first else {
        return Err(ShardError::file(state_path, "read without its pass-0 results"));
    };
    let mut passes =
        Passes::resume(atlas, first, state.pages, h.pass, state.header.rays, state.header.samples);
    passes.add_bounce(atlas, results);
    passes.cache_bounces = h.cache_bounces;
    Ok(passes)
}

/// Reads a part's tiles into `results`, checking they are its shard's tiles of the plan.
fn read_tiles(
    path: &Path,
    header: &PartHeader,
    atlas: &Atlas,
    plan: &Plan,
    results: &mut crate::bake::PassResults,
) -> Result<(), ShardError> {
    let mut r = Reader::open(path, PART_MAGIC, "part")?;
    let section = r.section()?;
    r.finish()?;
    let expected = plan.tiles_of(header.shard);
    let bad = |m: String| ShardError::file(path, m);
    let cut = |e: SectionError| bad(e.to_string());
    let mut c = Cursor::new(&section);
    let n = c.u32().map_err(&cut)? as usize;
    if n != expected.len() || header.tiles != n {
        return Err(bad(format!(
            "{n} tiles, but shard {} of {} has {} in this layout (another tile size or layout?)",
            header.shard,
            header.shards,
            expected.len()
        )));
    }
    for &want in &expected {
        let i = c.u32().map_err(&cut)? as usize;
        if i != want {
            return Err(bad(format!("tile {i} where the plan has tile {want}")));
        }
        let tile = &plan.tiles[i];
        let mut texels = Vec::with_capacity((tile.width * tile.height) as usize);
        for _ in 0..tile.width * tile.height {
            texels.push(match c.u8().map_err(&cut)? {
                0 => None,
                1 => Some(format::get_result(&mut c).map_err(&cut)?),
                v => return Err(bad(format!("bad texel flag {v} in tile {i}"))),
            });
        }
        place(atlas, results, tile, texels);
    }
    c.end().map_err(cut)
}

/// After the last pass's merge, what a bake does after its integrator (AO and directional
/// pages, denoising, seams), on `resources.threads` threads: the pages and the bake's report.
pub fn finish(
    atlas: &Atlas,
    settings: &BakeSettings,
    resources: &Resources,
    passes: Passes,
) -> Result<(Vec<lumel_scene::Lightmap>, crate::BakeReport), ShardError> {
    let start = Instant::now();
    let tiles = crate::tiles::tiles(&atlas.pages, settings.tile_size).len();
    let (pages, mut report) = in_pool(resources, || {
        let mut report = crate::BakeReport { tiles, ..Default::default() };
        let shading = crate::shading::Shading::new(&atlas.scene);
        let pages = crate::bake::finish(atlas, settings, &shading, passes, &mut report)?;
        Ok((pages, report))
    })?;
    report.seconds = start.elapsed().as_secs_f64();
    Ok((pages, report))
}

/// Checks that `parts` (file, header) are one whole set: the same bake, pass, shard count and
/// previous state, each shard exactly once.
pub fn check_set(parts: &[(PathBuf, PartHeader)]) -> Result<(), ShardError> {
    let Some((first_path, first)) = parts.first() else {
        return Err(ShardError::Set("no part files given".into()));
    };
    for (path, h) in parts {
        let other = |what: String| {
            ShardError::file(path, format!("not from the same bake as {}: {what}", first_path.display()))
        };
        if let Some(d) = first.bake.difference(&h.bake) {
            return Err(other(d));
        }
        if h.pass != first.pass {
            return Err(other(format!("pass {}, not {}", h.pass, first.pass)));
        }
        if h.shards != first.shards {
            return Err(other(format!("one of {} shards, not {}", h.shards, first.shards)));
        }
        if h.previous.as_ref().map(|p| &p.id) != first.previous.as_ref().map(|p| &p.id) {
            return Err(other("baked over another merged state of the previous pass".into()));
        }
    }
    let n = first.shards;
    if n == 0 || n > MAX_SHARDS {
        return Err(ShardError::file(first_path, format!("{n} shards (expected 1 to {MAX_SHARDS})")));
    }
    let mut seen: Vec<Option<&PathBuf>> = vec![None; n as usize];
    for (path, h) in parts {
        let Some(slot) = seen.get_mut(h.shard as usize) else {
            return Err(ShardError::file(path, format!("shard {} is out of range 0..{n}", h.shard)));
        };
        if let Some(before) = slot {
            return Err(ShardError::file(
                path,
                format!(
                    "shard {}/{n} of pass {} is given twice (also {})",
                    h.shard,
                    h.pass,
                    before.display()
                ),
            ));
        }
        *slot = Some(path);
    }
    let missing: Vec<String> =
        seen.iter().enumerate().filter(|(_, p)| p.is_none()).map(|(i, _)| i.to_string()).collect();
    if !missing.is_empty() {
        let given: Vec<String> =
            parts.iter().map(|(p, h)| format!("{} ({})", p.display(), h.shard)).collect();
        return Err(ShardError::Set(format!(
            "pass {}: shard{} {} of {n} missing; the parts given are {}",
            first.pass,
            if missing.len() > 1 { "s" } else { "" },
            missing.join(", "),
            given.join(", ")
        )));
    }
    Ok(())
}
