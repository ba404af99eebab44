//! Per-view constants (bind group 0): camera matrices and view-wide switches. A pass that
//! renders the scene from another viewpoint (e.g. a probe face) owns its own [`GpuView`].

use glam::Mat4;
use lumel_scene::Camera;
use wgpu::util::DeviceExt;

#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct ViewUniform {
    pub view_proj: [[f32; 4]; 4],
    /// xyz: camera position (world).
    pub camera_pos: [f32; 4],
    /// x: 1 = use lightmaps, 0 = E = π everywhere (unlit preview); y: strength of the baked
    /// AO channel as a multiplier of the lightmap (0 off).
    pub flags: [f32; 4],
}

impl ViewUniform {
    pub fn new(camera: &Camera, aspect: f32, flags: [f32; 4]) -> Self {
        let vp: Mat4 = camera.projection(aspect) * camera.view();
        Self { view_proj: vp.to_cols_array_2d(), camera_pos: camera.position.extend(1.0).to_array(), flags }
    }
}

pub fn view_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("view"),
        entries: &[wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<ViewUniform>() as u64),
            },
            count: None,
        }],
    })
}

/// A view uniform buffer and its bind group.
pub struct GpuView {
    pub buffer: wgpu::Buffer,
    pub bind_group: wgpu::BindGroup,
}

impl GpuView {
    pub fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Self {
        let buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("view"),
            contents: bytemuck::bytes_of(&ViewUniform::new(
                &Camera::look_at("", glam::Vec3::Z, glam::Vec3::ZERO, 1.0),
                1.0,
                [1.0, 0.0, 0.0, 0.0],
            )),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view"),
            layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: buffer.as_entire_binding() }],
        });
        Self { buffer, bind_group }
    }

    pub fn update(&self, queue: &wgpu::Queue, u: &ViewUniform) {
        queue.write_buffer(&self.buffer, 0, bytemuck::bytes_of(u));
    }
}
