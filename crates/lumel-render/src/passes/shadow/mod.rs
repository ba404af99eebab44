//! The shadow pass of mixed lighting: when something moves, the whole scene's depth seen from
//! each runtime light (a sun's orthographic map, a spot's frustum, a point light's six cube
//! faces), drawn every frame, so objects that move cast shadows on everything and receive
//! them. The lightmap pass multiplies a runtime light's direct light by the lower of its baked
//! shadowmask and its map's visibility (a static shadow stays the mask's soft one).

pub mod map;

pub use map::{light_layers, LayerUniform, ShadowMap, ShadowSlot, MAX_SHADOW_LAYERS, SHADOW_MAP_SIZE};

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use std::sync::atomic::Ordering;

/// The shadow pass: draws every batch's depth into each layer of the [`ShadowMap`] when the
/// frame's runtime lights are on.
#[derive(Default)]
pub struct ShadowPass;

impl Pass for ShadowPass {
    fn name(&self) -> &'static str {
        "shadow"
    }

    fn reads(&self) -> &[Slot] {
        &[]
    }

    fn writes(&self) -> &[Slot] {
        &[]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let scene = ctx.scene;
        let shadow = &scene.shadow;
        let Some(pipeline) = shadow.pipeline.as_ref().filter(|_| shadow.active.load(Ordering::Relaxed))
        else {
            return Ok(());
        };
        for (attachment, _, bind_group) in &shadow.layers {
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("shadow"),
                color_attachments: &[],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: attachment,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Store,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            rp.set_pipeline(pipeline);
            rp.set_bind_group(0, bind_group, &[]);
            for batch in &scene.batches {
                rp.set_vertex_buffer(0, batch.vertices.slice(..));
                rp.set_index_buffer(batch.indices.slice(..), wgpu::IndexFormat::Uint32);
                rp.draw_indexed(0..batch.index_count, 0, 0..1);
            }
        }
        Ok(())
    }
}
