//! The lightmap pass: every batch drawn once with base texture × G.L lightmap into the HDR
//! target. Opaque and masked batches first in scene order, then blended ones back to front.

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot, DEPTH_FORMAT, HDR_FORMAT};
use crate::gpu_scene::{MaterialKey, Vertex};
use crate::Gpu;

pub struct LightmapPass {
    /// Indexed by [`variant`]: culled/double-sided × opaque/blended.
    pipelines: [wgpu::RenderPipeline; 4],
    order: Vec<usize>,
}

fn variant(key: MaterialKey) -> usize {
    key.double_sided as usize | (key.blend as usize) << 1
}

impl LightmapPass {
    pub const NAME: &'static str = "lightmap";

    pub fn new(
        gpu: &Gpu,
        view_layout: &wgpu::BindGroupLayout,
        material_layout: &wgpu::BindGroupLayout,
    ) -> Self {
        let dev = &gpu.device;
        let shader = dev.create_shader_module(wgpu::include_wgsl!("lightmap.wgsl"));
        let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lightmap"),
            bind_group_layouts: &[Some(view_layout), Some(material_layout)],
            immediate_size: 0,
        });
        let pipeline = |key: MaterialKey| {
            dev.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("lightmap"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(Vertex::layout())],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    front_face: wgpu::FrontFace::Ccw,
                    cull_mode: (!key.double_sided).then_some(wgpu::Face::Back),
                    ..Default::default()
                },
                depth_stencil: Some(wgpu::DepthStencilState {
                    format: DEPTH_FORMAT,
                    // Blended surfaces test against opaque depth but do not occlude each other.
                    depth_write_enabled: Some(!key.blend),
                    depth_compare: Some(wgpu::CompareFunction::Less),
                    stencil: Default::default(),
                    bias: Default::default(),
                }),
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: HDR_FORMAT,
                        blend: key.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let keys = [(false, false), (true, false), (false, true), (true, true)]
            .map(|(double_sided, blend)| MaterialKey { double_sided, blend });
        debug_assert!(keys.iter().enumerate().all(|(i, k)| variant(*k) == i));
        Self { pipelines: keys.map(pipeline), order: Vec::new() }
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

        let timestamp_writes = ctx.timestamp_writes();
        let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("lightmap"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &ctx.targets.hdr_view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: ctx.load_op(Slot::Hdr, wgpu::Color::TRANSPARENT),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &ctx.targets.depth_view,
                depth_ops: Some(wgpu::Operations {
                    load: ctx.load_op(Slot::Depth, 1.0),
                    store: wgpu::StoreOp::Store,
                }),
                stencil_ops: None,
            }),
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        rp.set_bind_group(0, &ctx.view.bind_group, &[]);
        let mut bound_pipeline = usize::MAX;
        for &b in &self.order {
            let batch = &scene.batches[b];
            let material = &scene.materials[batch.material];
            let v = variant(material.key);
            if v != bound_pipeline {
                rp.set_pipeline(&self.pipelines[v]);
                bound_pipeline = v;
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
