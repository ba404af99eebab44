//! The shadow map of mixed lighting's runtime sun: its depth texture, the comparison sampler
//! the lightmap pass reads it through, and the pipeline [`super::ShadowPass`] draws with.

use crate::passes::lightmap::interface::Vertex;
use glam::{Mat4, Vec3};
use std::sync::atomic::{AtomicBool, Ordering};
use wgpu::util::DeviceExt;

/// Side of the shadow map in texels.
pub const SHADOW_MAP_SIZE: u32 = 2048;

/// The shadow map, what draws into it, and what samples it.
pub struct ShadowMap {
    /// The depth texture's view, sampled by the lightmap pass (bind group 0).
    pub view: wgpu::TextureView,
    /// A comparison sampler with linear filtering (2×2 PCF).
    pub sampler: wgpu::Sampler,
    /// Whether this frame has a shadowed runtime light (the pass draws only then).
    pub active: AtomicBool,
    pub(super) pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    pub(super) bind_group: wgpu::BindGroup,
}

impl ShadowMap {
    /// The map and the pipeline that draws batches into it.
    pub fn new(device: &wgpu::Device) -> Self {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow map"),
            size: wgpu::Extent3d {
                width: SHADOW_MAP_SIZE,
                height: SHADOW_MAP_SIZE,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&Default::default());
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow map"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("shadow light"),
            contents: bytemuck::bytes_of(&Mat4::IDENTITY.to_cols_array_2d()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow light"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("shadow light"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
        });
        let shader = device.create_shader_module(wgpu::include_wgsl!("shader.wgsl"));
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shadow"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shadow"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(Vertex::layout())],
            },
            fragment: None,
            primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: wgpu::TextureFormat::Depth32Float,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::LessEqual),
                stencil: Default::default(),
                // Against acne on the casters' own lit faces.
                bias: wgpu::DepthBiasState { constant: 2, slope_scale: 2.0, clamp: 0.0 },
            }),
            multisample: Default::default(),
            multiview_mask: None,
            cache: None,
        });
        Self { view, sampler, active: AtomicBool::new(false), pipeline, uniform, bind_group }
    }

    /// Sets the light's world → shadow-map clip transform for the next shadow pass, or (`None`)
    /// turns the pass off.
    pub fn set_light(&self, queue: &wgpu::Queue, view_proj: Option<Mat4>) {
        self.active.store(view_proj.is_some(), Ordering::Relaxed);
        if let Some(m) = view_proj {
            queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&m.to_cols_array_2d()));
        }
    }
}

/// World → clip of a directional light travelling along `direction` over the sphere
/// (`centre`, `radius`) that holds the scene: an orthographic box just around it.
pub fn light_view_proj(direction: Vec3, centre: Vec3, radius: f32) -> Mat4 {
    let d = direction.normalize_or(Vec3::NEG_Y);
    let up = if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let r = radius.max(1e-3);
    let eye = centre - d * (2.0 * r);
    let view = Mat4::look_at_rh(eye, centre, up);
    Mat4::orthographic_rh(-r, r, -r, r, 0.5 * r, 3.5 * r) * view
}
