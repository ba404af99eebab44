//! The shadow pass of mixed lighting: a depth map of the whole scene seen from the first
//! runtime directional light (the sun), drawn every frame, so objects that move cast shadows
//! on everything and receive them. The lightmap pass multiplies that light's direct light by
//! the lower of its baked shadowmask and this map's visibility (a static shadow stays the
//! mask's soft one). Point and spot runtime lights have no shadow map.

pub mod map;

pub use map::{light_view_proj, ShadowMap, SHADOW_MAP_SIZE};

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use std::sync::atomic::Ordering;

/// The shadow pass: draws every batch's depth into the [`ShadowMap`] when the frame has a
/// shadowed runtime light.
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
        if !shadow.active.load(Ordering::Relaxed) {
            return Ok(());
        }
        let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("shadow"),
            color_attachments: &[],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &shadow.view,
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
        rp.set_pipeline(&shadow.pipeline);
        rp.set_bind_group(0, &shadow.bind_group, &[]);
        for batch in &scene.batches {
            rp.set_vertex_buffer(0, batch.vertices.slice(..));
            rp.set_index_buffer(batch.indices.slice(..), wgpu::IndexFormat::Uint32);
            rp.draw_indexed(0..batch.index_count, 0, 0..1);
        }
        Ok(())
    }
}
