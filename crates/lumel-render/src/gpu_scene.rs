//! The scene on the GPU, as the passes draw it: its batches, materials and the pipelines their
//! shaders need (the lightmap pass's), its reflection probes, its billboard sets. Each feature
//! uploads its own part (`passes/*/`); static probes are captured by the renderer once the
//! whole scene is up ([`GpuScene::capture_probe`]).

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::passes::billboard::sets::{upload_billboards, BillboardKit, GpuBillboardSet};
use crate::passes::light_probes::data::GpuLightProbes;
use crate::passes::lightmap::geometry::{gpu_batch, upload_batches, GpuBatch};
use crate::passes::lightmap::materials::{upload_materials, upload_textures, GpuMaterial, MaterialInputs};
use crate::passes::lightmap::pages::upload_pages;
use crate::passes::lightmap::pipelines::MaterialPipelines;
use crate::passes::probe::filter::ProbeKit;
use crate::passes::probe::gpu_probe::{sky_radiance, upload_probes, GpuProbe, ProbeMode};
use crate::passes::shadow::map::ShadowMap;
use crate::texture::Samplers;
use glam::Vec3;
use lumel_scene::Scene;
use std::sync::atomic::Ordering;

/// A [`Scene`] uploaded for drawing; every index below is into these vectors.
pub struct GpuScene {
    /// The meshes with triangles, in scene order: one draw call each.
    pub batches: Vec<GpuBatch>,
    /// The scene's materials, in order.
    pub materials: Vec<GpuMaterial>,
    /// The lightmap pass's pipelines, one per material shader shape; shared by passes that draw
    /// the scene into the HDR target.
    pub pipelines: MaterialPipelines,
    /// The scene's reflection probes, in order.
    pub probes: Vec<GpuProbe>,
    /// What the probes share (filter pipelines, sampler); `None` without probes.
    pub probe_kit: Option<ProbeKit>,
    /// What probes see where nothing is drawn: the sky's mean radiance (cd/m²).
    pub sky_radiance: Vec3,
    /// The scene's billboard sets, in order.
    pub billboards: Vec<GpuBillboardSet>,
    /// What the billboard sets share (layouts, pipelines); `None` without sets.
    pub billboard_kit: Option<BillboardKit>,
    /// The runtime lights' shadow maps (mixed lighting, when something moves), bound in every
    /// view.
    pub shadow: ShadowMap,
    /// The baked irradiance probes, bound in every view.
    pub light_probes: GpuLightProbes,
    /// A sphere (centre, radius) round everything drawn, wherever it moves: what the shadow
    /// map covers.
    pub bounds: (Vec3, f32),
}

impl GpuScene {
    /// Uploads `scene`: textures, lightmap pages, probes (not yet captured), materials with their
    /// pipelines (bind group 0 laid out as `view_layout`), batches, billboard sets.
    pub(crate) fn upload(
        gpu: &Gpu,
        scene: &Scene,
        view_layout: &wgpu::BindGroupLayout,
        samplers: &Samplers,
    ) -> Result<Self> {
        let dev = &gpu.device;
        let shadow = ShadowMap::new(dev, scene);
        let textures = upload_textures(gpu, scene)?;
        let pages = upload_pages(gpu, scene)?;
        // Probes before materials: reflective materials bind their cubes.
        let light_probes = GpuLightProbes::new(dev, scene.light_probes.as_ref());
        let (probe_kit, probes) = upload_probes(dev, scene, view_layout, (&shadow, &light_probes));
        let mut pipelines = MaterialPipelines::default();
        pipelines.with_mirrored = probe_kit.is_some();
        let inputs = MaterialInputs {
            textures: &textures,
            pages: &pages,
            probes: &probes,
            probe_kit: probe_kit.as_ref(),
            samplers,
            view_layout,
        };
        let materials = upload_materials(gpu, scene, &inputs, &mut pipelines)?;
        let batches = upload_batches(dev, scene, materials.len())?;
        let (billboard_kit, billboards) = upload_billboards(dev, scene, view_layout, &textures)?;
        Ok(Self {
            batches,
            materials,
            pipelines,
            probes,
            probe_kit,
            sky_radiance: sky_radiance(scene),
            billboards,
            billboard_kit,
            shadow,
            light_probes,
            bounds: bounds(scene),
        })
    }

    /// Replaces batch `b`'s geometry with `mesh` (e.g. an object that moved), keeping its
    /// material; dynamic and on-change probes see it next frame, static ones after
    /// [`Self::recapture_probe`].
    pub fn update_batch(&mut self, gpu: &Gpu, b: usize, mesh: &lumel_scene::Mesh) -> Result<()> {
        let Some(old) = self.batches.get(b) else {
            return Err(RenderError::InvalidScene(format!("no batch {b}")));
        };
        let mesh = lumel_scene::Mesh { material: old.material, ..mesh.clone() };
        let before = old.centroid;
        match gpu_batch(&gpu.device, b, &mesh, self.materials.len())? {
            Some(batch) => self.batches[b] = batch,
            None => return Err(RenderError::InvalidScene(format!("mesh '{}' has no triangle", mesh.name))),
        }
        // A live probe of a moving reflector rides with it.
        let shift = self.batches[b].centroid - before;
        for pi in 0..self.probes.len() {
            let p = &self.probes[pi];
            p.changed.store(true, Ordering::Relaxed);
            if p.probe.exclude == Some(b) && p.probe.mode != ProbeMode::Static {
                self.move_probe(gpu, pi, p.probe.position + shift);
            }
        }
        Ok(())
    }

    /// Moves probe `pi` (and the lookups of the materials reading it) to `position`.
    pub fn move_probe(&mut self, gpu: &Gpu, pi: usize, position: Vec3) {
        let Some(p) = self.probes.get_mut(pi) else { return };
        p.probe.position = position;
        for m in self.materials.iter_mut().filter(|m| m.probe == Some(pi)) {
            if let Some((buffer, u)) = &mut m.probe_uniform {
                u.position = position.extend(u.position[3]).to_array();
                gpu.queue.write_buffer(buffer, 0, bytemuck::bytes_of(u));
            }
        }
    }

    /// Writes strength 0 into the layers `off` names ((material, layer) pairs) and the
    /// material's own strength into the others; only materials whose set changed are written.
    pub fn switch_layers(&mut self, queue: &wgpu::Queue, off: &[(usize, usize)]) {
        for (mi, m) in self.materials.iter_mut().enumerate() {
            let mask = off
                .iter()
                .filter(|&&(om, ol)| om == mi && ol < lumel_scene::MAX_LAYERS)
                .fold(0u8, |mask, &(_, l)| mask | 1 << l);
            if mask == m.layers_off {
                continue;
            }
            let mut u = m.uniform_data;
            for (l, layer) in u.layers.iter_mut().enumerate() {
                if mask & 1 << l != 0 {
                    layer.band[3] = 0.0;
                }
            }
            queue.write_buffer(&m.uniform, 0, bytemuck::bytes_of(&u));
            m.layers_off = mask;
        }
    }

    /// Triangles of all batches.
    pub fn triangle_count(&self) -> u64 {
        self.batches.iter().map(|b| b.index_count as u64 / 3).sum()
    }
}

/// A sphere round every mesh of `scene` wherever it moves: the box of the still ones, grown by
/// each moving one's reach from its pivot.
fn bounds(scene: &Scene) -> (Vec3, f32) {
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for m in &scene.meshes {
        let reach = scene.motion_of(&m.name).map(|mo| {
            let r = m.positions.iter().map(|p| p.distance(mo.pivot)).fold(0.0, f32::max);
            (mo.pivot, r)
        });
        match reach {
            Some((pivot, r)) => (lo, hi) = (lo.min(pivot - r), hi.max(pivot + r)),
            None => m.positions.iter().for_each(|&p| (lo, hi) = (lo.min(p), hi.max(p))),
        }
    }
    if !lo.is_finite() || !hi.is_finite() {
        return (Vec3::ZERO, 1.0);
    }
    ((lo + hi) * 0.5, ((hi - lo) * 0.5).length().max(1e-3))
}
