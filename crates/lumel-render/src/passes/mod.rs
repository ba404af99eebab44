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
