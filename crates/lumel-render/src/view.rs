//! Per-view constants (bind group 0): camera matrices and view-wide switches. A pass that
//! renders the scene from another viewpoint (e.g. a probe face) owns its own [`GpuView`].

use crate::passes::shadow::map::{LayerUniform, MAX_SHADOW_LAYERS};
use glam::Mat4;
use lumel_scene::{Camera, Light, LightKind};
use wgpu::util::DeviceExt;

/// Most dynamic lights a view shades.
pub const MAX_DYNAMIC_LIGHTS: usize = 4;

/// Mirrors `struct DynamicLight` in `passes/lightmap/shader.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct DynamicLight {
    /// xyz position; w: 0 directional, 1 point, 2 spot.
    pub position: [f32; 4],
    /// xyz unit direction the light travels; w: cos of the outer cone.
    pub direction: [f32; 4],
    /// rgb colour × intensity; w: cos of the inner cone.
    pub color: [f32; 4],
    /// x: range (0 infinite); y: the shadowmask channel of a runtime light, −1 for none; z: its
    /// first shadow-map layer, −1 for none; w: its shadow-map layers (1, or 6 for a point light).
    pub params: [f32; 4],
}

impl DynamicLight {
    /// A punctual light as the shader takes it; area lights have no dynamic form (`None`).
    pub fn new(l: &Light) -> Option<Self> {
        let (kind, cos_outer, cos_inner) = match l.kind {
            LightKind::Directional => (0.0, 0.0, 0.0),
            LightKind::Point => (1.0, 0.0, 0.0),
            LightKind::Spot { inner_cone, outer_cone } => (2.0, outer_cone.cos(), inner_cone.cos()),
            LightKind::Rect { .. } | LightKind::Disk { .. } => return None,
        };
        let c = l.color * l.intensity;
        Some(Self {
            position: l.position.extend(kind).to_array(),
            direction: l.direction.normalize_or(glam::Vec3::NEG_Z).extend(cos_outer).to_array(),
            color: c.extend(cos_inner).to_array(),
            params: [l.range.unwrap_or(0.0), l.runtime.map_or(-1.0, f32::from), -1.0, 0.0],
        })
    }
}

/// Mirrors `struct View` in `passes/lightmap/shader.wgsl` (bind group 0, binding 0).
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewUniform {
    /// Columns of projection × view (world → clip, wgpu's depth 0..1).
    pub view_proj: [[f32; 4]; 4],
    /// xyz: camera position (world).
    pub camera_pos: [f32; 4],
    /// x: 1 = use lightmaps, 0 = E = π everywhere (unlit preview); y: strength of the baked
    /// AO channel as a multiplier of the lightmap (0 off); z: number of dynamic lights; w: scene
    /// time (s).
    pub flags: [f32; 4],
    /// The dynamic lights; the first `flags.z` are used.
    pub lights: [DynamicLight; MAX_DYNAMIC_LIGHTS],
    /// x: 1 = probe reflections on; y: surface view (0 shaded, 1 lightmap page hue, 2 texel
    /// density); z: the density view's reference in texels per metre; w: 1 = normal maps on.
    pub modes: [f32; 4],
    /// Per shadow-map layer, the world → layer clip transform and (w) far of a distance map
    /// (0: an orthographic one), the light's position in xyz ([`LayerUniform`]).
    pub shadow_layers: [LayerUniform; MAX_SHADOW_LAYERS],
    /// x: the depth bias of the comparison.
    pub shadow: [f32; 4],
}

const _: () = assert!(MAX_SHADOW_LAYERS == 6 * MAX_DYNAMIC_LIGHTS);

impl ViewUniform {
    /// `flags` x and y as above; the light count is set from `lights` (the first
    /// [`MAX_DYNAMIC_LIGHTS`] punctual ones).
    pub fn new(camera: &Camera, aspect: f32, flags: [f32; 4], lights: &[Light]) -> Self {
        let vp: Mat4 = camera.projection(aspect) * camera.view();
        let mut u = Self {
            view_proj: vp.to_cols_array_2d(),
            camera_pos: camera.position.extend(1.0).to_array(),
            flags,
            lights: Default::default(),
            modes: [1.0, 0.0, 0.0, 1.0],
            shadow_layers: [LayerUniform { view_proj: Mat4::IDENTITY.to_cols_array_2d(), light: [0.0; 4] };
                MAX_SHADOW_LAYERS],
            shadow: [0.0; 4],
        };
        let mut n = 0;
        for l in lights.iter().filter_map(DynamicLight::new).take(MAX_DYNAMIC_LIGHTS) {
            u.lights[n] = l;
            n += 1;
        }
        u.flags[2] = n as f32;
        u
    }
}

/// Layout of bind group 0: the [`ViewUniform`], seen by both stages, the shadow map with its
/// comparison sampler, and the irradiance probes' two storage buffers
/// ([`GpuLightProbes`](crate::passes::light_probes::data::GpuLightProbes)).
pub(crate) fn view_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let depth_array =
        crate::texture::texture_entry(1, wgpu::TextureViewDimension::D2Array, wgpu::TextureSampleType::Depth);
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("view"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<ViewUniform>() as u64),
                },
                count: None,
            },
            depth_array,
            wgpu::BindGroupLayoutEntry {
                binding: 2,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Comparison),
                count: None,
            },
            crate::texture::storage_entry(3),
            crate::texture::storage_entry(4),
        ],
    })
}

/// What every view binds besides its uniform: the shadow maps and the irradiance probes.
pub type ViewInputs<'a> =
    (&'a crate::passes::shadow::map::ShadowMap, &'a crate::passes::light_probes::data::GpuLightProbes);

/// A view uniform buffer and its bind group.
pub struct GpuView {
    /// Holds the [`ViewUniform`].
    pub buffer: wgpu::Buffer,
    /// Bind group 0 over `buffer`.
    pub bind_group: wgpu::BindGroup,
}

impl GpuView {
    /// A view of a placeholder camera, reading `shadow` and `probes`; [`Self::update`] before
    /// drawing.
    pub fn new(
        device: &wgpu::Device,
        layout: &wgpu::BindGroupLayout,
        (shadow, probes): ViewInputs<'_>,
    ) -> Self {
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view"),
            contents: bytemuck::bytes_of(&ViewUniform::new(
                &Camera::look_at("", glam::Vec3::Z, glam::Vec3::ZERO, 1.0),
                1.0,
                [1.0, 0.0, 0.0, 0.0],
                &[],
            )),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view"),
            layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&shadow.view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::Sampler(&shadow.sampler),
                },
                wgpu::BindGroupEntry { binding: 3, resource: probes.data.as_entire_binding() },
                wgpu::BindGroupEntry { binding: 4, resource: probes.visibility.as_entire_binding() },
            ],
        });
        Self { buffer, bind_group }
    }

    /// Writes `u` into the buffer (seen by work submitted after).
    pub fn update(&self, queue: &wgpu::Queue, u: &ViewUniform) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(u));
    }
}
