//! The frame's passes, each a folder with its shader: `shadow` (the runtime sun's depth map,
//! mixed lighting), `probe` (reflection probes), `lightmap` (the scene, base × lightmap, or
//! the irradiance probes' light without a page), `light_probes` (the probes' buffers and their
//! view), `billboard`, `tonemap`.

pub mod billboard;
pub mod light_probes;
pub mod lightmap;
pub mod probe;
pub mod shadow;
pub mod tonemap;

/// A render pass drawing into the frame's `Hdr` target with its `Depth` (each cleared on its
/// first write of the frame, loaded after), labelled `label`.
pub(crate) fn hdr_depth_pass<'e>(
    ctx: &mut crate::frame::PassContext<'_>,
    encoder: &'e mut wgpu::CommandEncoder,
    label: &str,
) -> wgpu::RenderPass<'e> {
    use crate::frame::Slot;
    let timestamp_writes = ctx.timestamp_writes();
    encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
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
    })
}

/// A full-screen triangle pass: `module`'s `vs_main` (no vertex buffers, no depth) and its
/// fragment entry `fs`, writing one `format` target without blending.
pub(crate) fn fullscreen_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    fs: &str,
    format: wgpu::TextureFormat,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(fs),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: Default::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: Default::default(),
            targets: &[Some(format.into())],
        }),
        multiview_mask: None,
        cache: None,
    })
}
