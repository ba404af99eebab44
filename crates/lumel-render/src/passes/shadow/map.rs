//! The shadow maps of mixed lighting's runtime lights: one depth-array texture, a layer per map
//! (a sun or spot light one, a point light six, a cube's faces), the comparison sampler the
//! lightmap pass reads them through, and the pipeline [`super::ShadowPass`] draws with. They
//! exist only for a scene with moving meshes and runtime lights; otherwise the texture is a
//! 1×1 placeholder and nothing is drawn.

use crate::passes::lightmap::interface::Vertex;
use glam::{Mat4, Vec3};
use lumel_scene::{Light, LightKind, Scene};
use std::sync::atomic::{AtomicBool, Ordering};
use wgpu::util::DeviceExt;

/// Side of each shadow map in texels.
pub const SHADOW_MAP_SIZE: u32 = 1024;

/// Most runtime lights with maps: the view's dynamic lights
/// ([`crate::view::MAX_DYNAMIC_LIGHTS`]).
const MAX_LIGHTS: usize = 4;

/// Most shadow-map layers: six for each light.
pub const MAX_SHADOW_LAYERS: usize = 6 * MAX_LIGHTS;

/// Mirrors `struct Light` in `shader.wgsl`: one layer's view.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct LayerUniform {
    /// World → the layer's clip space.
    pub view_proj: [[f32; 4]; 4],
    /// xyz: the light's position; w: the far distance of a distance map, 0 for an orthographic
    /// (sun) map, which keeps its clip depth.
    pub light: [f32; 4],
}

/// One runtime light's maps: its first layer and how many (1, or 6 for a point light).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ShadowSlot {
    /// The light's index among the scene's runtime lights.
    pub light: usize,
    /// Its first layer.
    pub layer: usize,
    /// 1 (sun, spot) or 6 (point).
    pub faces: usize,
}

/// The shadow maps, what draws into them, and what samples them.
pub struct ShadowMap {
    /// The whole array, sampled by the lightmap pass (bind group 0).
    pub view: wgpu::TextureView,
    /// A comparison sampler with linear filtering (2×2 PCF).
    pub sampler: wgpu::Sampler,
    /// Whether this frame draws the maps.
    pub active: AtomicBool,
    /// The runtime lights with maps, in order.
    pub slots: Vec<ShadowSlot>,
    /// Per layer its attachment view, uniform and bind group.
    pub(super) layers: Vec<(wgpu::TextureView, wgpu::Buffer, wgpu::BindGroup)>,
    /// The depth pipeline; built only when there are maps to draw.
    pub(super) pipeline: Option<wgpu::RenderPipeline>,
}

/// The runtime lights of `scene` that get maps: all of them (up to four) when
/// something moves, none otherwise.
fn slots(scene: &Scene) -> Vec<ShadowSlot> {
    if scene.motions.is_empty() {
        return Vec::new();
    }
    let runtime = scene.lights.iter().filter(|l| l.runtime.is_some()).take(MAX_LIGHTS);
    let mut layer = 0;
    runtime
        .enumerate()
        .filter_map(|(light, l)| {
            let faces = match l.kind {
                LightKind::Directional | LightKind::Spot { .. } => 1,
                LightKind::Point => 6,
                LightKind::Rect { .. } | LightKind::Disk { .. } => return None,
            };
            let slot = ShadowSlot { light, layer, faces };
            layer += faces;
            Some(slot)
        })
        .collect()
}

impl ShadowMap {
    /// The maps `scene` needs and the pipeline that draws batches into them.
    pub fn new(device: &wgpu::Device, scene: &Scene) -> Self {
        let slots = slots(scene);
        let count = slots.iter().map(|s| s.faces).sum::<usize>();
        let size = if count == 0 { 1 } else { SHADOW_MAP_SIZE };
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("shadow maps"),
            size: wgpu::Extent3d {
                depth_or_array_layers: count.max(1) as u32,
                ..crate::texture::extent(size, size)
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Depth32Float,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor {
            dimension: Some(wgpu::TextureViewDimension::D2Array),
            ..Default::default()
        });
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("shadow maps"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            compare: Some(wgpu::CompareFunction::LessEqual),
            ..Default::default()
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("shadow layer"),
            entries: &[crate::texture::uniform_entry(0)],
        });
        let layers = (0..count)
            .map(|i| {
                let attachment = texture.create_view(&wgpu::TextureViewDescriptor {
                    dimension: Some(wgpu::TextureViewDimension::D2),
                    base_array_layer: i as u32,
                    array_layer_count: Some(1),
                    ..Default::default()
                });
                let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("shadow layer"),
                    contents: bytemuck::bytes_of(&LayerUniform {
                        view_proj: Mat4::IDENTITY.to_cols_array_2d(),
                        light: [0.0; 4],
                    }),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("shadow layer"),
                    layout: &layout,
                    entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() }],
                });
                (attachment, uniform, bind_group)
            })
            .collect();
        let pipeline = (count > 0).then(|| depth_pipeline(device, &layout));
        Self { view, sampler, active: AtomicBool::new(false), slots, layers, pipeline }
    }

    /// Sets the layers' views for the next shadow pass (`None`: the pass draws nothing).
    pub fn set_layers(&self, queue: &wgpu::Queue, layers: Option<&[LayerUniform]>) {
        self.active.store(layers.is_some(), Ordering::Relaxed);
        for (u, (_, buffer, _)) in layers.unwrap_or(&[]).iter().zip(&self.layers) {
            queue.write_buffer(buffer, 0, bytemuck::bytes_of(u));
        }
    }
}

/// The depth-only pipeline of the shadow pass (no culling). Its fragment shader writes the
/// depth, so the receivers' comparison carries the bias.
fn depth_pipeline(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> wgpu::RenderPipeline {
    let shader = device.create_shader_module(wgpu::include_wgsl!("shader.wgsl"));
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("shadow"),
        bind_group_layouts: &[Some(layout)],
        immediate_size: 0,
    });
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("shadow"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(Vertex::layout())],
        },
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[],
        }),
        primitive: wgpu::PrimitiveState { cull_mode: None, ..Default::default() },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: wgpu::TextureFormat::Depth32Float,
            depth_write_enabled: Some(true),
            depth_compare: Some(wgpu::CompareFunction::LessEqual),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        multiview_mask: None,
        cache: None,
    })
}

/// The layers of runtime light `l` (its [`ShadowSlot::faces`]) over the sphere (`centre`,
/// `radius`) that holds the scene: a sun's orthographic box round it, a spot's frustum over
/// its cone, a point light's six cube faces; the last two store distance / far.
pub fn light_layers(l: &Light, centre: Vec3, radius: f32) -> Vec<LayerUniform> {
    let r = radius.max(1e-3);
    let d = l.direction.normalize_or(Vec3::NEG_Y);
    let up_for = |d: Vec3| if d.y.abs() > 0.99 { Vec3::Z } else { Vec3::Y };
    let far = (l.position.distance(centre) + r).max(1e-2);
    let near = (far * 1e-4).max(1e-3);
    let layer = |view_proj: Mat4, far: f32| LayerUniform {
        view_proj: view_proj.to_cols_array_2d(),
        light: l.position.extend(far).to_array(),
    };
    match l.kind {
        LightKind::Directional => {
            let eye = centre - d * (2.0 * r);
            let view = Mat4::look_at_rh(eye, centre, up_for(d));
            vec![layer(Mat4::orthographic_rh(-r, r, -r, r, 0.5 * r, 3.5 * r) * view, 0.0)]
        }
        LightKind::Spot { outer_cone, .. } => {
            let fov = (2.0 * outer_cone).clamp(0.01, 3.0);
            let view = Mat4::look_at_rh(l.position, l.position + d, up_for(d));
            vec![layer(Mat4::perspective_rh(fov, 1.0, near, far) * view, far)]
        }
        _ => CUBE_FACES
            .iter()
            .map(|&(dir, up)| {
                let view = Mat4::look_at_rh(l.position, l.position + dir, up);
                layer(Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, near, far) * view, far)
            })
            .collect(),
    }
}

/// A point light's cube faces (direction, up), in the order the lightmap shader picks them
/// (+X, −X, +Y, −Y, +Z, −Z).
const CUBE_FACES: [(Vec3, Vec3); 6] = [
    (Vec3::X, Vec3::Y),
    (Vec3::NEG_X, Vec3::Y),
    (Vec3::Y, Vec3::Z),
    (Vec3::NEG_Y, Vec3::Z),
    (Vec3::Z, Vec3::Y),
    (Vec3::NEG_Z, Vec3::Y),
];
