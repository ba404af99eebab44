//! The baked irradiance probes: their GPU buffers ([`data`]), the functions every scene shader
//! reads them with (`sample.wgsl`), and the probe view, a pass after `lightmap` that draws each
//! probe as a small sphere lit by its own light ([`RenderOptions::show_light_probes`]).
//!
//! [`RenderOptions::show_light_probes`]: crate::RenderOptions::show_light_probes

pub mod data;

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use crate::targets::{DEPTH_FORMAT, HDR_FORMAT};

/// The probe view: writes `Hdr` and `Depth` when switched on (see the module doc).
pub struct LightProbePass {
    pipeline: wgpu::RenderPipeline,
}

impl LightProbePass {
    /// The pass's name in the frame.
    pub const NAME: &'static str = "light probes";

    /// The pass, its pipeline built over bind group 0 laid out as `view_layout`.
    pub fn new(device: &wgpu::Device, view_layout: &wgpu::BindGroupLayout) -> Self {
        let source = concat!(include_str!("sample.wgsl"), include_str!("shader.wgsl"));
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("light probes"),
            source: wgpu::ShaderSource::Wgsl(source.into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("light probes"),
            bind_group_layouts: &[Some(view_layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("light probes"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &module,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleStrip,
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: Default::default(),
            fragment: Some(wgpu::FragmentState {
                module: &module,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(HDR_FORMAT.into())],
            }),
            multiview_mask: None,
            cache: None,
        });
        Self { pipeline }
    }
}

impl Pass for LightProbePass {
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
        let probes = &ctx.scene.light_probes;
        if !ctx.opts.show_light_probes || probes.count == 0 {
            return Ok(());
        }
        let mut rp = ctx.hdr_depth_pass(encoder, "light probes");
        rp.set_pipeline(&self.pipeline);
        rp.set_bind_group(0, &ctx.view.bind_group, &[]);
        rp.draw(0..4, 0..probes.count as u32);
        ctx.stats.draw_calls += 1;
        Ok(())
    }
}
