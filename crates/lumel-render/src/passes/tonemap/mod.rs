//! The tone map pass: reads the HDR target, writes the display-referred output.

use crate::context::Gpu;
use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot};
use std::collections::HashMap;
use wgpu::util::DeviceExt;

/// The tone map pass: reads `Hdr`, writes `Output` (exposure, Khronos PBR Neutral, sRGB).
pub struct TonemapPass {
    layout: wgpu::BindGroupLayout,
    pipeline_layout: wgpu::PipelineLayout,
    shader: wgpu::ShaderModule,
    uniform: wgpu::Buffer,
    /// One pipeline per output format met (offscreen sRGB, the swapchain's).
    pipelines: HashMap<wgpu::TextureFormat, wgpu::RenderPipeline>,
}

impl TonemapPass {
    /// The pass's name in the frame.
    pub const NAME: &'static str = "tonemap";

    /// The pass's layout, shader and uniform; pipelines are built per output format met.
    pub fn new(gpu: &Gpu) -> Self {
        let dev = &gpu.device;
        let layout = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("tonemap"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: false },
                        view_dimension: wgpu::TextureViewDimension::D2,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: wgpu::BufferSize::new(32),
                    },
                    count: None,
                },
            ],
        });
        let pipeline_layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tonemap"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("tonemap"),
            contents: &[0u8; 32],
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        Self {
            shader: dev.create_shader_module(wgpu::include_wgsl!("shader.wgsl")),
            layout,
            pipeline_layout,
            uniform,
            pipelines: HashMap::new(),
        }
    }

    fn pipeline(&mut self, dev: &wgpu::Device, format: wgpu::TextureFormat) -> &wgpu::RenderPipeline {
        self.pipelines.entry(format).or_insert_with(|| {
            crate::passes::fullscreen_pipeline(dev, &self.pipeline_layout, &self.shader, "fs_main", format)
        })
    }
}

impl Pass for TonemapPass {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn reads(&self) -> &[Slot] {
        &[Slot::Hdr]
    }

    fn writes(&self) -> &[Slot] {
        &[Slot::Output]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let format = ctx.output.format;
        let encode_srgb = if format.is_srgb() { 0.0 } else { 1.0 };
        let params: [f32; 8] = [
            ctx.opts.exposure,
            encode_srgb,
            0.0,
            0.0,
            ctx.opts.clear_color[0],
            ctx.opts.clear_color[1],
            ctx.opts.clear_color[2],
            ctx.opts.clear_color[3],
        ];
        ctx.gpu.queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&params));
        // Rebuilt each frame: cheap, and the HDR target may have been resized.
        let bind_group = ctx.gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tonemap"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(&ctx.targets.hdr_view),
                },
                wgpu::BindGroupEntry { binding: 1, resource: self.uniform.as_entire_binding() },
            ],
        });
        let device = ctx.gpu.device.clone();
        let pipeline = self.pipeline(&device, format).clone();
        let timestamp_writes = ctx.timestamp_writes();
        let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("tonemap"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: ctx.output.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: ctx.load_op(Slot::Output, wgpu::Color::BLACK),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        rp.set_pipeline(&pipeline);
        rp.set_bind_group(0, &bind_group, &[]);
        rp.draw(0..3, 0..1);
        ctx.stats.fullscreen_draws += 1;
        Ok(())
    }
}
