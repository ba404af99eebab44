//! The front door: [`Baker`] lays a scene out in lightmap pages and bakes them, and
//! [`finish_scene`] turns baked pages into the scene a renderer or exporter reads. Every way
//! lumel bakes (whole, sharded, checkpointed) ends in [`finish_scene`].

use crate::memory::scene_bytes;
use crate::{BakeError, BakeReport, BakeSettings, Resources};
use lumel_atlas::{Atlas, AtlasSettings};
use lumel_scene::{Lightmap, Scene};
use std::time::Instant;

/// A bake of a scene: how it is laid out ([`AtlasSettings`]), what is computed
/// ([`BakeSettings`]) and with what ([`Resources`]).
///
/// ```
/// use lumel_bake::{BakeSettings, Baker};
///
/// // The paper's scene and bake: the Cornell box under 4×4 point lights, direct light only,
/// // on texels 5 cm wide.
/// let scene = lumel_builtin::load("cornell-points").unwrap();
/// let atlas = lumel_atlas::AtlasSettings::Charts(lumel_atlas::ChartSettings {
///     texel_size: Some(0.05),
///     ..Default::default()
/// });
/// let baked = Baker::new(BakeSettings::direct_only()).with_atlas(atlas).bake(&scene).unwrap();
/// assert_eq!(baked.report.pages, baked.scene.lightmaps.len());
/// let lit = baked.scene.lightmaps.iter().flat_map(|page| &page.texels).filter(|t| t[0] > 0.0);
/// assert!(lit.count() > 100);
/// ```
pub struct Baker<'p> {
    settings: BakeSettings,
    atlas: AtlasSettings,
    resources: Resources,
    progress: &'p (dyn Fn(u64, u64) + Sync),
}

/// A baked scene with the atlas it was baked on and the bake's figures.
pub struct Baked {
    /// The baked scene: batched meshes with their lightmap UVs (`uv2`) and pages filled in.
    pub scene: Scene,
    /// The bake's figures.
    pub report: BakeReport,
    /// The layout the pages were baked on.
    pub atlas: Atlas,
    /// Wall time of the layout, seconds.
    pub layout_seconds: f64,
}

impl<'p> Baker<'p> {
    /// A bake with `settings`, the default layout (charts, automatic texel size) and every
    /// core, with no memory bound.
    pub fn new(settings: BakeSettings) -> Self {
        Self {
            settings,
            atlas: AtlasSettings::default(),
            resources: Resources::default(),
            progress: &|_, _| {},
        }
    }

    /// Lays the scene out with `atlas`.
    pub fn with_atlas(mut self, atlas: AtlasSettings) -> Self {
        self.atlas = atlas;
        self
    }

    /// Bakes within `resources`.
    pub fn with_resources(mut self, resources: Resources) -> Self {
        self.resources = resources;
        self
    }

    /// Calls `progress(done, total)` as tiles finish.
    pub fn with_progress(mut self, progress: &'p (dyn Fn(u64, u64) + Sync)) -> Self {
        self.progress = progress;
        self
    }

    /// What the bake computes.
    pub fn settings(&self) -> &BakeSettings {
        &self.settings
    }

    /// The scene's lightmap layout.
    pub fn layout(&self, scene: &Scene) -> Result<Atlas, BakeError> {
        Ok(lumel_atlas::layout(scene, &self.atlas)?)
    }

    /// Lays `scene` out and bakes it; the scene itself is charged to the memory budget.
    pub fn bake(&self, scene: &Scene) -> Result<Baked, BakeError> {
        let t = Instant::now();
        let atlas = self.layout(scene)?;
        let layout_seconds = t.elapsed().as_secs_f64();
        let held_bytes = self.resources.held_bytes + scene_bytes(scene);
        let resources = Resources { held_bytes, ..self.resources.clone() };
        let mut baked = self.bake_on(atlas, &resources)?;
        baked.layout_seconds = layout_seconds;
        Ok(baked)
    }

    /// Bakes an atlas laid out before.
    pub fn bake_atlas(&self, atlas: Atlas) -> Result<Baked, BakeError> {
        self.bake_on(atlas, &self.resources)
    }

    fn bake_on(&self, atlas: Atlas, resources: &Resources) -> Result<Baked, BakeError> {
        let (pages, report) = crate::bake::bake_with(&atlas, &self.settings, resources, self.progress)?;
        let (scene, report) = finish_scene(&atlas, pages, report, &self.settings);
        Ok(Baked { scene, report, atlas, layout_seconds: 0.0 })
    }
}

/// The last step of every bake: the atlas's scene with `pages` filled in, its billboards lit
/// by them ([`crate::baked_scene`], [`crate::light_billboards`]) and, when `settings` ask, its
/// irradiance probes baked from them ([`crate::probes`]); the report gains the atlas's vertex
/// counts, the probes' figures and the process's peak memory.
pub fn finish_scene(
    atlas: &Atlas,
    pages: Vec<Lightmap>,
    mut report: BakeReport,
    settings: &BakeSettings,
) -> (Scene, BakeReport) {
    report.vertices_in = atlas.vertices_in;
    report.vertices_out = atlas.vertices_out;
    let mut scene = crate::baked_scene(atlas, pages);
    crate::light_billboards(&mut scene);
    if let Some(probe_settings) = &settings.probes {
        let still = scene.meshes.len() - atlas.moving.len();
        let (probes, figures) = crate::probes::bake_probes(
            &scene,
            still,
            probe_settings,
            settings.relative_eps,
            settings.emissive_lights,
        );
        scene.light_probes = Some(probes);
        report.probes = Some(figures);
    }
    report.peak_rss_bytes = crate::memory::peak_rss().unwrap_or(0);
    (scene, report)
}
