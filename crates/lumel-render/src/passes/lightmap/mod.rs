//! The lightmap pass: every batch drawn once with base texture × G.L lightmap (and its
//! material's layer stages) into the HDR target. Opaque and masked batches first in scene
//! order, then blended ones back to front; pipelines come from the uploaded scene.

pub mod geometry;
pub mod interface;
pub mod material_shader;
pub mod materials;
pub mod pages;
pub mod pipelines;

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};

/// The lightmap pass: writes `Hdr` and `Depth` (see the module doc).
#[derive(Default)]
pub struct LightmapPass {
    order: Vec<usize>,
}

impl LightmapPass {
    /// The pass's name in the frame.
    pub const NAME: &'static str = "lightmap";

    /// The pass; it holds only its draw order between frames.
    pub fn new() -> Self {
        Self::default()
    }
}

impl Pass for LightmapPass {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn reads(&self) -> &[Slot] {
        &[]
    }

    fn writes(&self) -> &[Slot] {
        &[Slot::Hdr, Slot::Depth]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let scene = ctx.scene;
        let is_blend = |b: usize| scene.materials[scene.batches[b].material].key.blend;
        // Opaque in scene order, then blended far to near.
        self.order.clear();
        self.order.extend((0..scene.batches.len()).filter(|&b| !is_blend(b)));
        let first_blend = self.order.len();
        self.order.extend((0..scene.batches.len()).filter(|&b| is_blend(b)));
        let eye = ctx.camera.position;
        self.order[first_blend..].sort_by(|&a, &b| {
            let d = |i: usize| scene.batches[i].centroid.distance_squared(eye);
            d(b).total_cmp(&d(a))
        });

        let mut rp = ctx.hdr_depth_pass(encoder, "lightmap");
        rp.set_bind_group(0, &ctx.view.bind_group, &[]);
        let mut bound_pipeline = usize::MAX;
        for &b in &self.order {
            let batch = &scene.batches[b];
            let material = &scene.materials[batch.material];
            if material.pipeline != bound_pipeline {
                rp.set_pipeline(&scene.pipelines.pipelines[material.pipeline]);
                bound_pipeline = material.pipeline;
            }
            // One texture bind per batch, as the paper counts them.
            rp.set_bind_group(1, material.bind_group(ctx.opts.force_filter), &[]);
            rp.set_vertex_buffer(0, batch.vertices.slice(..));
            rp.set_index_buffer(batch.indices.slice(..), wgpu::IndexFormat::Uint32);
            rp.draw_indexed(0..batch.index_count, 0, 0..1);
            ctx.stats.texture_binds += 1;
            ctx.stats.draw_calls += 1;
            ctx.stats.triangles += batch.index_count as u64 / 3;
        }
        Ok(())
    }
}
