//! The billboard pass, after `lightmap`: each set one instanced draw call of 4-vertex strips,
//! sets and their instances back to front (no depth writes: blended sets need the order, and
//! alpha-tested foliage gets it too). The scene's depth is read, not attached: the shader
//! tests against it and fades soft edges.

pub mod sets;

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use crate::gpu_scene::GpuScene;
use crate::passes::billboard::sets::{back_to_front, InstanceData};

/// The billboard pass: reads `Depth`, writes `Hdr` (see the module doc).
#[derive(Default)]
pub struct BillboardPass {
    order: Vec<u32>,
    data: Vec<InstanceData>,
    frame: Option<wgpu::Buffer>,
}

impl BillboardPass {
    /// The pass's name in the frame.
    pub const NAME: &'static str = "billboards";
}

impl Pass for BillboardPass {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn reads(&self) -> &[Slot] {
        &[Slot::Depth]
    }

    fn writes(&self) -> &[Slot] {
        &[Slot::Hdr]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let scene = ctx.scene;
        let Some(kit) = &scene.billboard_kit else { return Ok(()) };
        if scene.billboards.is_empty() || !ctx.opts.billboards {
            return Ok(());
        }
        let (device, queue) = (&ctx.gpu.device, &ctx.gpu.queue);
        let clip = [ctx.camera.znear, ctx.camera.zfar, 0.0, 0.0];
        let frame = self.frame.get_or_insert_with(|| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("billboard frame"),
                size: 16,
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            })
        });
        queue.write_buffer(frame, 0, bytemuck::cast_slice(&clip));
        let depth = kit.depth_bind(device, &ctx.targets.depth, frame);
        let eye = ctx.camera.position;
        let sets = sets_back_to_front(scene, eye);
        for &s in &sets {
            let set = &scene.billboards[s];
            back_to_front(&set.instances, eye, &mut self.order);
            self.data.clear();
            self.data.extend(self.order.iter().map(|&i| InstanceData::new(&set.instances[i as usize])));
            if !self.data.is_empty() {
                queue.write_buffer(&set.buffer, 0, bytemuck::cast_slice(&self.data));
            }
        }
        let timestamp_writes = ctx.timestamp_writes();
        let load = ctx.load_op(Slot::Hdr, wgpu::Color::TRANSPARENT);
        let drawn = draw_sets(
            scene,
            &sets,
            encoder,
            &ctx.targets.hdr_view,
            load,
            &ctx.view.bind_group,
            &depth,
            timestamp_writes,
        );
        ctx.stats.draw_calls += drawn.0;
        ctx.stats.texture_binds += drawn.0;
        ctx.stats.triangles += drawn.1;
        Ok(())
    }
}

/// The scene's billboard sets, farthest from `eye` first.
pub fn sets_back_to_front(scene: &GpuScene, eye: glam::Vec3) -> Vec<usize> {
    let mut sets: Vec<usize> = (0..scene.billboards.len()).collect();
    sets.sort_by(|&a, &b| {
        let d = |i: usize| scene.billboards[i].centre.distance_squared(eye);
        d(b).total_cmp(&d(a))
    });
    sets
}

/// Draws billboard sets `order` into `target` (instances in their buffers' order) with view
/// bind group `view` and depth bind group `depth`; (draw calls, triangles).
#[allow(clippy::too_many_arguments)]
pub fn draw_sets(
    scene: &GpuScene,
    order: &[usize],
    encoder: &mut wgpu::CommandEncoder,
    target: &wgpu::TextureView,
    load: wgpu::LoadOp<wgpu::Color>,
    view: &wgpu::BindGroup,
    depth: &wgpu::BindGroup,
    timestamp_writes: Option<wgpu::RenderPassTimestampWrites<'_>>,
) -> (u32, u64) {
    let Some(kit) = &scene.billboard_kit else { return (0, 0) };
    let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some("billboards"),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations { load, store: wgpu::StoreOp::Store },
        })],
        depth_stencil_attachment: None,
        timestamp_writes,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    rp.set_bind_group(0, view, &[]);
    rp.set_bind_group(2, depth, &[]);
    let (mut draws, mut triangles) = (0, 0);
    for &s in order {
        let set = &scene.billboards[s];
        if set.instances.is_empty() {
            continue;
        }
        rp.set_pipeline(kit.pipeline(set.blend));
        rp.set_bind_group(1, &set.bind_group, &[]);
        rp.set_vertex_buffer(0, set.buffer.slice(..));
        rp.draw(0..4, 0..set.instances.len() as u32);
        draws += 1;
        triangles += 2 * set.instances.len() as u64;
    }
    (draws, triangles)
}
