//! The bake's memory model and its budget (`BakeSettings::max_memory`, `lumel --max-memory`).
//!
//! A bake holds three kinds of memory:
//! - **fixed**: the atlas (its batched scene and per-page texel owners) and the BVH, which every
//!   pass needs whole; counted from the atlas's own arrays and [`BVH_BYTES_PER_TRIANGLE`];
//! - **per texel, every page**: what later passes and the finish read (pass 0's results, the
//!   filled pages a bounce gathers from, the last bounce's results, then the denoiser's points);
//! - **per texel, pages in work**: the results of the tiles being baked before they are placed.
//!
//! The last is what baking pages in turn bounds: pages are baked in groups whose tiles' results
//! fit what the budget leaves. A budget that cannot hold the fixed and per-texel state plus one
//! page in work fails before anything is allocated.

use crate::integrator::TexelResult;
use crate::{BakeSettings, Resources};
use lumel_atlas::layout::Ownership;
use lumel_atlas::Atlas;
use lumel_scene::{Mesh, Scene};
use std::mem::size_of;
use std::ops::Range;

/// Bytes per triangle the BVH and its build add at their peak (the world triangles, the build's
/// references and bounds, the 8-wide nodes and packs of 4), with the allocator's slack: fitted
/// to the peak RSS of `builtin:city-10m` (see BENCHMARKS.md, "Memory and scale").
pub const BVH_BYTES_PER_TRIANGLE: u64 = 300;
/// The process beside its data: code, allocator slack, thread stacks, the loader's buffers.
pub const RUNTIME_BYTES: u64 = 64 << 20;

/// Bytes of a mesh's arrays.
pub fn mesh_bytes(m: &Mesh) -> u64 {
    let v = m.positions.len() as u64;
    let per_vertex = 12 + 12 + 8 + m.uv1.as_ref().map_or(0, |_| 8) + m.colors.as_ref().map_or(0, |_| 16);
    let per_vertex = per_vertex + m.tangents.as_ref().map_or(0, |_| 16);
    v * per_vertex + 4 * m.indices.len() as u64
}

/// Bytes of a scene's meshes, textures and lightmaps.
pub fn scene_bytes(scene: &Scene) -> u64 {
    let meshes: u64 = scene.meshes.iter().map(mesh_bytes).sum();
    // Textures: their RGBA8 bytes and the baker's linear mip pyramids (f32 RGBA, 4/3 of level 0).
    let textures =
        scene.textures.iter().map(|t| t.rgba8.len() as u64 + t.width as u64 * t.height as u64 * 64 / 3);
    let textures: u64 = textures.sum();
    let lightmaps: u64 = scene.lightmaps.iter().map(|l| l.texels.len() as u64 * 12).sum();
    meshes + textures + lightmaps
}

/// Bytes of an atlas: its scene and, per page, the texel owners and per-triangle footprints.
pub fn atlas_bytes(atlas: &Atlas) -> u64 {
    let pages: u64 = atlas
        .pages
        .iter()
        .map(|p| {
            let owners = match &p.ownership {
                Ownership::Raster { owner, chart } => 4 * (owner.len() + chart.len()) as u64,
                Ownership::Grid { .. } => 0,
            };
            owners + 24 * p.footprints.len() as u64 + 4 * p.target_texel_size.len() as u64
        })
        .sum();
    scene_bytes(&atlas.scene) + pages
}

/// Bytes per texel of every page a bake keeps while its passes run (pass 0's results, the
/// inside-geometry flags, the direct and filled pages; for bounces the pass's results and its
/// new pages), or while it finishes (the pages, the guides, the denoiser's points).
pub fn state_bytes_per_texel(settings: &BakeSettings) -> u64 {
    let result = size_of::<TexelResult>() as u64;
    let passes = result + 1 + 12 + 12 + if settings.bounces > 0 { result + 12 } else { 0 };
    let guides = size_of::<Option<crate::denoise::Guide>>() as u64 + 4;
    // OIDN: the ownership masks, and a page's padded copy, output and pyramid at a time
    // (counted per texel of every page, an overestimate) besides OIDN's own tiles.
    let denoise = match (&settings.denoise, settings.denoiser) {
        (None, _) => 0,
        (Some(_), crate::Denoiser::Builtin) => guides + crate::denoise::working_bytes_per_texel(),
        (Some(_), crate::Denoiser::Oidn) => 1 + 64,
    };
    let extra = settings.ao.map_or(0, |_| 16) + if settings.directional { 16 + 24 } else { 0 };
    let finish = 1 + 12 + 12 + denoise + extra;
    passes.max(finish)
}

/// Bytes per texel of the pages being baked (their tiles' results before they are placed).
pub fn work_bytes_per_texel() -> u64 {
    size_of::<Option<TexelResult>>() as u64
}

/// How a bake fits its budget.
#[derive(Clone, Debug, PartialEq)]
pub struct MemoryPlan {
    /// The budget planned for, bytes (`u64::MAX` without one).
    pub budget: u64,
    /// The caller's scene, the atlas and the BVH (and the runtime).
    pub fixed: u64,
    /// Per-texel state of all pages.
    pub state: u64,
    /// Pages baked together, in order: consecutive ranges of page indices.
    pub groups: Vec<Range<usize>>,
    /// The most the model expects the bake to hold.
    pub peak: u64,
    /// The smallest budget the bake fits: one page in work at a time.
    pub min: u64,
}

/// A bake that does not fit its memory budget, with the model's figures, bytes.
#[derive(Debug, thiserror::Error)]
#[error(
    "memory budget {budget}: this bake needs at least {needed} ({fixed} for the scene, atlas and BVH \
     of {triangles} triangles, {state} for the per-texel state of {texels} texels, {page} for baking \
     its largest page of {page_texels} texels); raise the budget or use a larger texel size",
    budget = bytes(*.budget), needed = bytes(*.needed), fixed = bytes(*.fixed), state = bytes(*.state),
    page = bytes(*.page)
)]
pub struct OverBudget {
    /// The budget.
    pub budget: u64,
    /// The least the bake needs: one page in work at a time.
    pub needed: u64,
    /// The caller's scene, the atlas, the BVH and the runtime.
    pub fixed: u64,
    /// Per-texel state of all pages.
    pub state: u64,
    /// Working set of the largest page.
    pub page: u64,
    /// Triangles of the atlas's scene.
    pub triangles: usize,
    /// Texels of all pages.
    pub texels: u64,
    /// Texels of the largest page.
    pub page_texels: u64,
}

/// Bytes in binary units with one decimal ("1.5 GiB").
pub fn bytes(n: u64) -> String {
    let units = ["B", "KiB", "MiB", "GiB", "TiB"];
    let (mut v, mut u) = (n as f64, 0);
    while v >= 1024.0 && u + 1 < units.len() {
        v /= 1024.0;
        u += 1;
    }
    if u == 0 {
        format!("{n} B")
    } else {
        format!("{v:.1} {}", units[u])
    }
}

/// Groups of consecutive pages whose work fits `budget` beside the fixed and per-texel state;
/// an error when even the largest page alone does not. `budget: None` bakes every page at once.
pub fn plan(atlas: &Atlas, settings: &BakeSettings, resources: &Resources) -> Result<MemoryPlan, OverBudget> {
    let budget = resources.max_memory;
    let triangles = atlas.scene.triangle_count();
    let bvh = BVH_BYTES_PER_TRIANGLE * triangles as u64;
    let fixed = RUNTIME_BYTES + resources.held_bytes + atlas_bytes(atlas) + bvh;
    let texels: Vec<u64> = atlas.pages.iter().map(|p| p.texel_count() as u64).collect();
    let all: u64 = texels.iter().sum();
    let state = state_bytes_per_texel(settings) * all;
    let work = work_bytes_per_texel();
    let largest = texels.iter().copied().max().unwrap_or(0);
    let needed = fixed + state + work * largest;
    let Some(budget) = budget else {
        let (peak, groups) = (fixed + state + work * all, std::iter::once(0..texels.len()).collect());
        return Ok(MemoryPlan { budget: u64::MAX, fixed, state, groups, peak, min: needed });
    };
    if needed > budget {
        let page = work * largest;
        let (texels, page_texels) = (all, largest);
        return Err(OverBudget { budget, needed, fixed, state, page, triangles, texels, page_texels });
    }
    let room = (budget - fixed - state) / work.max(1);
    let mut groups = Vec::new();
    let (mut start, mut held, mut most) = (0, 0u64, 0u64);
    for (i, &t) in texels.iter().enumerate() {
        if held + t > room && i > start {
            groups.push(start..i);
            (start, held) = (i, 0);
        }
        held += t;
        most = most.max(held);
    }
    if start < texels.len() || groups.is_empty() {
        groups.push(start..texels.len());
    }
    Ok(MemoryPlan { budget, fixed, state, groups, peak: fixed + state + work * most, min: needed })
}

/// The process's peak resident memory so far (Linux `VmHWM`), bytes; `None` elsewhere.
pub fn peak_rss() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}
