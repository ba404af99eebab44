//! Probe captures: the scene drawn into a probe's cube faces with the scene's mirrored
//! pipelines (reflective materials see a black cube: no recursion), then its billboards, then
//! the faces filtered; and the view switches a capture depends on.

use crate::context::Gpu;
use crate::gpu_scene::GpuScene;
use crate::options::RenderOptions;
use crate::passes::billboard::{draw_sets, sets_back_to_front};
use crate::passes::probe::faces::face_view_proj;
use crate::view::ViewUniform;
use glam::Vec3;
use lumel_scene::{Camera, Light};

/// The view's switches that change what a probe captures: lightmap, AO strength, dynamic
/// lights, normal maps, billboards and material layers. Reflections need none (reflective
/// materials show a black cube inside captures), nor the false-colour surface views (probes
/// show the shaded scene).
#[derive(Clone, Debug, PartialEq)]
pub struct CaptureSwitches {
    lightmap: bool,
    ao_strength: f32,
    dynamic_lights: Vec<Light>,
    normal_maps: bool,
    billboards: bool,
    layers_off: Vec<(usize, usize)>,
}

impl CaptureSwitches {
    /// The capture switches of `opts` (layers off sorted, without repeats).
    pub fn of(opts: &RenderOptions) -> Self {
        let mut layers_off = opts.layers_off.clone();
        layers_off.sort_unstable();
        layers_off.dedup();
        Self {
            lightmap: opts.lightmap,
            ao_strength: opts.ao_strength,
            dynamic_lights: opts.dynamic_lights.clone(),
            normal_maps: opts.normal_maps,
            billboards: opts.billboards,
            layers_off,
        }
    }
}

impl GpuScene {
    /// Records the capture of `faces` of probe `i` and their filtering, with the view switches
    /// of `opts` that [`CaptureSwitches`] names (material layers as last written by
    /// [`GpuScene::switch_layers`]) and its time.
    pub fn capture_probe(
        &self,
        gpu: &Gpu,
        i: usize,
        faces: &[u32],
        opts: &RenderOptions,
        encoder: &mut wgpu::CommandEncoder,
        mut timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let Some(p) = self.probes.get(i) else { return };
        let dummy = Camera::look_at("probe", p.probe.position, p.probe.position + Vec3::X, 1.0);
        let l = self.sky_radiance.as_dvec3();
        let sky = wgpu::Color { r: l.x, g: l.y, b: l.z, a: 1.0 };
        for &face in faces.iter().filter(|&&f| f < 6) {
            let mut u = ViewUniform::new(&dummy, 1.0, opts.view_flags(), &opts.dynamic_lights);
            u.modes[3] = if opts.normal_maps { 1.0 } else { 0.0 };
            u.view_proj = face_view_proj(face, p.probe.position).to_cols_array_2d();
            let view = &p.faces[face as usize];
            view.update(&gpu.queue, &u);
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("probe face"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: p.cubes.capture_target(face),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(sky), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &p.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        // Kept for the billboards drawn next.
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: timestamps.take(),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            rp.set_bind_group(0, &view.bind_group, &[]);
            // Opaque first, then blended in scene order (no per-face sort).
            let is_blend = |b: usize| self.materials[self.batches[b].material].key.blend;
            let order = (0..self.batches.len())
                .filter(|&b| !is_blend(b))
                .chain((0..self.batches.len()).filter(|&b| is_blend(b)));
            for b in order.filter(|&b| Some(b) != p.probe.exclude) {
                let batch = &self.batches[b];
                let m = &self.materials[batch.material];
                rp.set_pipeline(&self.pipelines.mirrored[m.pipeline]);
                rp.set_bind_group(1, m.capture_bind.as_ref().unwrap_or(m.bind_group(None)), &[]);
                rp.set_vertex_buffer(0, batch.vertices.slice(..));
                rp.set_index_buffer(batch.indices.slice(..), wgpu::IndexFormat::Uint32);
                rp.draw_indexed(0..batch.index_count, 0, 0..1);
            }
            drop(rp);
            // Billboards, sorted back to front from the probe.
            if let Some(kit) = self.billboard_kit.as_ref().filter(|_| opts.billboards) {
                let depth = kit.depth_bind(&gpu.device, &p.depth, &p.clip);
                let order = sets_back_to_front(self, p.probe.position);
                let target = p.cubes.capture_target(face);
                let load = wgpu::LoadOp::Load;
                draw_sets(self, &order, encoder, target, load, &view.bind_group, &depth, None);
            }
        }
        let Some(kit) = &self.probe_kit else { return };
        let faces: Vec<u32> = faces.iter().copied().filter(|&f| f < 6).collect();
        p.cubes.filter(kit, &faces, encoder);
    }

    /// Re-captures every face of probe `i` now (e.g. after the app moved something in front
    /// of a static probe).
    pub fn recapture_probe(&self, gpu: &Gpu, i: usize, opts: &RenderOptions) {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probe") });
        self.capture_probe(gpu, i, &[0, 1, 2, 3, 4, 5], opts, &mut encoder, None);
        gpu.queue.submit([encoder.finish()]);
    }

    /// Captures every face of every probe with the default switches, in one submission (at
    /// upload: static probes keep this capture).
    pub(crate) fn capture_all_probes(&self, gpu: &Gpu) {
        if self.probes.is_empty() {
            return;
        }
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probes") });
        let opts = RenderOptions::default();
        for i in 0..self.probes.len() {
            self.capture_probe(gpu, i, &[0, 1, 2, 3, 4, 5], &opts, &mut encoder, None);
        }
        gpu.queue.submit([encoder.finish()]);
    }
}
