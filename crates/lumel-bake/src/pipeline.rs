//! The whole bake of a scene in one call: atlas layout, then lightmap pages.

use crate::{bake, baked_scene, BakeError, BakeReport, BakeSettings};
use lumel_atlas::{AtlasError, AtlasSettings};
use lumel_scene::Scene;

#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    #[error(transparent)]
    Atlas(#[from] AtlasError),
    #[error(transparent)]
    Bake(#[from] BakeError),
}

/// Lays out `scene` and bakes it; returns the baked scene (batched, UV2, lightmaps filled).
pub fn bake_scene(
    scene: &Scene,
    atlas: &AtlasSettings,
    settings: &BakeSettings,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<(Scene, BakeReport), PipelineError> {
    let atlas = lumel_atlas::layout(scene, atlas)?;
    let (pages, mut report) = bake(&atlas, settings, progress)?;
    report.vertices_in = atlas.vertices_in;
    report.vertices_out = atlas.vertices_out;
    let mut baked = baked_scene(&atlas, pages);
    crate::light_billboards(&mut baked);
    Ok((baked, report))
}
