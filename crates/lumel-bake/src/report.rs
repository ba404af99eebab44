//! The figures of one bake.

/// Figures of one bake, printed by `lumel bake --json`.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct BakeReport {
    /// Triangles baked.
    pub triangles: usize,
    /// Zero-area triangles skipped at import.
    pub degenerate_triangles: usize,
    /// Draw batches (one per material and page).
    pub batches: usize,
    /// Lightmap pages.
    pub pages: usize,
    /// Texels of all pages.
    pub texels: u64,
    /// Texels owned by a triangle (inside a footprint or filled).
    pub baked_texels: u64,
    /// Rays cast over all passes.
    pub rays: u64,
    /// Samples taken over all texels and passes (points for direct light, rays for bounces).
    pub samples: u64,
    /// Diffuse bounces baked.
    pub bounces: u32,
    /// Texels whose point lies inside geometry, filled from their neighbours.
    pub inside_texels: u64,
    /// Vertices before and after the atlas cloned shared ones.
    pub vertices_in: usize,
    /// Vertices after (see `vertices_in`).
    pub vertices_out: usize,
    /// Tiles the pages were cut into.
    pub tiles: usize,
    /// Worker threads.
    pub threads: usize,
    /// Smooth chart-border edges stitched after the bake (chart atlases), within and across
    /// pages; 0 when stitching is off.
    pub seam_edges: usize,
    /// Wall time of the BVH build, seconds.
    pub bvh_seconds: f64,
    /// Wall time of each pass: direct light (with AO and the inside-geometry probes), then one
    /// per bounce, each with the filling of its pages; empty for a merged sharded bake.
    pub pass_seconds: Vec<f64>,
    /// Wall time of denoising (0 when off).
    pub denoise_seconds: f64,
    /// Wall time of seam stitching (AO pages included).
    pub seam_seconds: f64,
    /// Page groups baked in turn to fit [`Resources::max_memory`](crate::Resources::max_memory) (1: all pages at once).
    pub page_groups: usize,
    /// The memory model's expected peak of the bake, bytes ([`crate::memory`]).
    pub model_peak_bytes: u64,
    /// The smallest `max_memory` the model accepts for this bake (one page in work), bytes.
    pub model_min_bytes: u64,
    /// The process's peak resident memory at the end of the command (Linux VmHWM; 0 when
    /// unknown), filled by the caller.
    pub peak_rss_bytes: u64,
    /// The irradiance probes baked after the pages; `None` when probes are off.
    pub probes: Option<crate::probes::ProbeReport>,
    /// Wall time of the whole bake (BVH build included).
    pub seconds: f64,
}
