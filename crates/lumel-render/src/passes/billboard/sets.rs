//! Billboard sets on the GPU: per set a uniform (grid, timing, orientation, blending), its
//! sprite sheet and an instance buffer the [`BillboardPass`](crate::passes::billboard) rewrites
//! in back-to-front order; one pipeline per blend mode, shared.

use crate::error::{RenderError, Result};
use crate::targets::HDR_FORMAT;
use crate::texture::{sampler_entry, texture_2d_entry, texture_entry, uniform_entry};
use bytemuck::{Pod, Zeroable};
use glam::Vec3;
use lumel_scene::{BillboardBlend, BillboardInstance, BillboardSet, Orientation, PlayMode, Scene};
use wgpu::util::DeviceExt;

/// Mirrors `struct Set` in `shader.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct SetUniform {
    /// Linear RGBA factor on the sheet.
    pub(crate) tint: [f32; 4],
    /// xyz: cylinder axis; w: 0 spherical, 1 cylindrical.
    pub(crate) axis: [f32; 4],
    /// cols, rows, frames, play mode (0 loop, 1 once, 2 ping-pong).
    pub(crate) grid: [u32; 4],
    /// fps, frame blending (0/1), alpha cutoff (< 0: none), soft distance (m).
    pub(crate) timing: [f32; 4],
    /// lit (0/1), unlit intensity, blend mode (0 test, 1 alpha, 2 additive, 3 premultiplied), −.
    pub(crate) shading: [f32; 4],
}

/// Mirrors `struct Instance` in `shader.wgsl` (a vertex buffer stepped per instance).
#[repr(C)]
#[derive(Clone, Copy, Debug, Pod, Zeroable)]
pub(crate) struct InstanceData {
    /// xyz: position (world); w: rotation in the view plane (radians).
    pub(crate) position_rotation: [f32; 4],
    /// Width, height (m), start time (s), −.
    pub(crate) size_start: [f32; 4],
    /// rgb: baked irradiance (lux); w: 1 when baked.
    pub(crate) light: [f32; 4],
}

impl InstanceData {
    pub(crate) fn new(b: &BillboardInstance) -> Self {
        Self {
            position_rotation: b.position.extend(b.rotation).to_array(),
            size_start: [b.size.x, b.size.y, b.start, 0.0],
            light: b.light.map_or([0.0; 4], |l| l.extend(1.0).to_array()),
        }
    }
}

fn blend_index(b: BillboardBlend) -> usize {
    match b {
        BillboardBlend::AlphaTest(_) => 0,
        BillboardBlend::Alpha => 1,
        BillboardBlend::Additive => 2,
        BillboardBlend::Premultiplied => 3,
    }
}

/// The uniform of set `s`.
pub(crate) fn set_uniform(s: &BillboardSet) -> SetUniform {
    let (axis, kind) = match s.orientation {
        Orientation::Spherical => (Vec3::Y, 0.0),
        Orientation::Cylindrical(a) => (a.normalize_or(Vec3::Y), 1.0),
    };
    let play = match s.play {
        PlayMode::Loop => 0,
        PlayMode::Once => 1,
        PlayMode::PingPong => 2,
    };
    let cutoff = if let BillboardBlend::AlphaTest(c) = s.blend { c } else { -1.0 };
    SetUniform {
        tint: s.tint.to_array(),
        axis: axis.extend(kind).to_array(),
        grid: [s.cols, s.rows, s.frames, play],
        timing: [s.fps, s.blend_frames as u32 as f32, cutoff, s.soft_distance.max(0.0)],
        shading: [s.lit as u32 as f32, s.intensity, blend_index(s.blend) as f32, 0.0],
    }
}

/// One set, uploaded.
pub struct GpuBillboardSet {
    /// The set's name in the scene.
    pub name: String,
    /// How it is blended (picks the kit's pipeline).
    pub blend: BillboardBlend,
    /// The instances as uploaded, in scene order.
    pub instances: Vec<BillboardInstance>,
    /// The instances as the shader reads them, rewritten each frame in drawing order.
    pub buffer: wgpu::Buffer,
    /// Bind group 1: the set's uniform, sheet and sampler.
    pub bind_group: wgpu::BindGroup,
    /// Mean instance position, to order sets back to front.
    pub centre: Vec3,
}

/// What the billboard sets share: layouts and a pipeline per blend mode.
pub struct BillboardKit {
    /// Layout of bind group 1: set uniform, sheet, sampler.
    pub set_layout: wgpu::BindGroupLayout,
    /// Layout of bind group 2: the scene's depth and the view's clip planes.
    pub depth_layout: wgpu::BindGroupLayout,
    /// One pipeline per [`BillboardBlend`]: alpha test, alpha, additive, premultiplied.
    pub pipelines: [wgpu::RenderPipeline; 4],
    /// Trilinear sampler of the sheets.
    pub sampler: wgpu::Sampler,
}

impl BillboardKit {
    /// The layouts and pipelines; bind group 0 laid out as `view_layout`.
    pub fn new(device: &wgpu::Device, view_layout: &wgpu::BindGroupLayout) -> Self {
        let set_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("billboard set"),
            entries: &[uniform_entry(0), texture_2d_entry(1), sampler_entry(2)],
        });
        let depth_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("billboard depth"),
            entries: &[
                texture_entry(
                    0,
                    wgpu::TextureViewDimension::D2,
                    wgpu::TextureSampleType::Float { filterable: false },
                ),
                uniform_entry(1),
            ],
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("billboard"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("billboard"),
            bind_group_layouts: &[Some(view_layout), Some(&set_layout), Some(&depth_layout)],
            immediate_size: 0,
        });
        let attributes = wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4];
        let over = |src| wgpu::BlendComponent {
            src_factor: src,
            dst_factor: wgpu::BlendFactor::OneMinusSrcAlpha,
            operation: wgpu::BlendOperation::Add,
        };
        let alpha = wgpu::BlendState {
            color: over(wgpu::BlendFactor::SrcAlpha),
            alpha: over(wgpu::BlendFactor::One),
        };
        let premultiplied = wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING;
        let add = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::One,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        };
        // Radiance adds up; coverage stays what is behind.
        let keep = wgpu::BlendComponent {
            src_factor: wgpu::BlendFactor::Zero,
            dst_factor: wgpu::BlendFactor::One,
            operation: wgpu::BlendOperation::Add,
        };
        let additive = wgpu::BlendState { color: add, alpha: keep };
        let pipeline = |blend: Option<wgpu::BlendState>| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("billboard"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<InstanceData>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleStrip,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some("fs_main"),
                    compilation_options: Default::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format: HDR_FORMAT,
                        blend,
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("billboard sheet"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        Self {
            pipelines: [
                pipeline(None),
                pipeline(Some(alpha)),
                pipeline(Some(additive)),
                pipeline(Some(premultiplied)),
            ],
            set_layout,
            depth_layout,
            sampler,
        }
    }

    /// Group 2: `depth` (the scene's, read) and `clip` (znear, zfar of the view).
    pub fn depth_bind(
        &self,
        device: &wgpu::Device,
        depth: &wgpu::Texture,
        clip: &wgpu::Buffer,
    ) -> wgpu::BindGroup {
        let view = depth.create_view(&wgpu::TextureViewDescriptor {
            aspect: wgpu::TextureAspect::DepthOnly,
            ..Default::default()
        });
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("billboard depth"),
            layout: &self.depth_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(&view) },
                wgpu::BindGroupEntry { binding: 1, resource: clip.as_entire_binding() },
            ],
        })
    }

    /// The pipeline of `blend`.
    pub fn pipeline(&self, blend: BillboardBlend) -> &wgpu::RenderPipeline {
        &self.pipelines[blend_index(blend)]
    }

    /// Uploads `set`, reading its sheet from `sheets` (the scene's texture views).
    pub fn upload(
        &self,
        device: &wgpu::Device,
        set: &BillboardSet,
        sheets: &[wgpu::TextureView],
    ) -> Result<GpuBillboardSet> {
        set.validate(sheets.len())
            .map_err(|e| RenderError::InvalidScene(format!("billboards '{}': {e}", set.name)))?;
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&set.name),
            contents: bytemuck::bytes_of(&set_uniform(set)),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        let data: Vec<InstanceData> = set.instances.iter().map(InstanceData::new).collect();
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&set.name),
            contents: if data.is_empty() {
                &[0; std::mem::size_of::<InstanceData>()]
            } else {
                bytemuck::cast_slice(&data)
            },
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(&set.name),
            layout: &self.set_layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&sheets[set.sheet]),
                },
                wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        });
        let n = set.instances.len().max(1) as f32;
        Ok(GpuBillboardSet {
            name: set.name.clone(),
            blend: set.blend,
            centre: set.instances.iter().map(|b| b.position).sum::<Vec3>() / n,
            instances: set.instances.clone(),
            buffer,
            bind_group,
        })
    }
}

/// Uploads the billboard sets of `scene`, their sheets read from `sheets` (the scene's
/// textures), and the kit they share; none without sets.
pub(crate) fn upload_billboards(
    dev: &wgpu::Device,
    scene: &Scene,
    view_layout: &wgpu::BindGroupLayout,
    sheets: &[wgpu::TextureView],
) -> Result<(Option<BillboardKit>, Vec<GpuBillboardSet>)> {
    if scene.billboards.is_empty() {
        return Ok((None, Vec::new()));
    }
    let kit = BillboardKit::new(dev, view_layout);
    let sets = scene.billboards.iter().map(|s| kit.upload(dev, s, sheets)).collect::<Result<_>>()?;
    Ok((Some(kit), sets))
}

/// Instance indices of `instances` from the farthest from `eye` to the nearest.
pub(crate) fn back_to_front(instances: &[BillboardInstance], eye: Vec3, order: &mut Vec<u32>) {
    order.clear();
    order.extend(0..instances.len() as u32);
    order.sort_by(|&a, &b| {
        let d = |i: u32| instances[i as usize].position.distance_squared(eye);
        d(b).total_cmp(&d(a))
    });
}
