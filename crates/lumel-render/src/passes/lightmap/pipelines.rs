//! Pipelines of the lightmap pass, one per (material shader, cull mode, blending), built once
//! per scene upload and shared by every material of the same shape; and the layouts of bind
//! group 1, one per count of layer textures (and probe binding). With probes in the scene each
//! pipeline has a mirrored twin (clockwise front faces) for drawing cube faces.

use crate::passes::lightmap::interface::{
    MaterialUniform, ProbeUniform, Vertex, FIRST_LAYER_BINDING, PROBE_BINDING,
};
use crate::targets::{DEPTH_FORMAT, HDR_FORMAT};
use crate::texture::{sampler_entry, texture_2d_entry, texture_entry};
use std::collections::HashMap;

/// How a material is drawn besides its shader.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct MaterialKey {
    /// No back-face culling.
    pub double_sided: bool,
    /// Alpha-blended, no depth writes (drawn after the opaque batches, back to front).
    pub blend: bool,
}

/// The scene's lightmap pipelines and the shader modules and bind group 1 layouts behind them.
#[derive(Default)]
pub struct MaterialPipelines {
    /// Bind group 1 layouts by number of layer textures and probe binding.
    layouts: HashMap<(usize, bool), wgpu::BindGroupLayout>,
    modules: HashMap<String, wgpu::ShaderModule>,
    index: HashMap<(String, MaterialKey), usize>,
    /// Indexed by [`GpuMaterial::pipeline`](super::materials::GpuMaterial::pipeline); front faces
    /// counter-clockwise.
    pub pipelines: Vec<wgpu::RenderPipeline>,
    /// Set before building: also build [`Self::mirrored`].
    pub with_mirrored: bool,
    /// Same index as `pipelines`, front faces clockwise: for views with a mirroring basis
    /// (cube map faces, see `passes/probe/`).
    pub mirrored: Vec<wgpu::RenderPipeline>,
}

impl MaterialPipelines {
    /// Layout of bind group 1: material uniform, base texture + sampler, lightmap + sampler,
    /// then `layer_textures` textures read with the base sampler, then with `probe` the probe
    /// uniform, cube and sampler.
    pub fn layout(
        &mut self,
        device: &wgpu::Device,
        layer_textures: usize,
        probe: bool,
    ) -> &wgpu::BindGroupLayout {
        self.layouts
            .entry((layer_textures, probe))
            .or_insert_with(|| material_layout(device, layer_textures, probe))
    }

    /// The pipeline drawing materials of this shader source and key (built on first use).
    pub fn pipeline(
        &mut self,
        device: &wgpu::Device,
        view_layout: &wgpu::BindGroupLayout,
        source: &str,
        layer_textures: usize,
        probe: bool,
        key: MaterialKey,
    ) -> usize {
        if let Some(&i) = self.index.get(&(source.to_string(), key)) {
            return i;
        }
        let module = self.modules.entry(source.to_string()).or_insert_with(|| {
            device.create_shader_module(wgpu::ShaderModuleDescriptor {
                label: Some("lightmap"),
                source: wgpu::ShaderSource::Wgsl(source.into()),
            })
        });
        let material_layout = self
            .layouts
            .entry((layer_textures, probe))
            .or_insert_with(|| material_layout(device, layer_textures, probe));
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("lightmap"),
            bind_group_layouts: &[Some(view_layout), Some(material_layout)],
            immediate_size: 0,
        });
        let build = |front_face| build_pipeline(device, &layout, module, key, front_face);
        self.pipelines.push(build(wgpu::FrontFace::Ccw));
        if self.with_mirrored {
            self.mirrored.push(build(wgpu::FrontFace::Cw));
        }
        self.index.insert((source.to_string(), key), self.pipelines.len() - 1);
        self.pipelines.len() - 1
    }

    /// Distinct shaders compiled for the scene.
    pub fn shader_count(&self) -> usize {
        self.modules.len()
    }
}

fn build_pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    module: &wgpu::ShaderModule,
    key: MaterialKey,
    front_face: wgpu::FrontFace,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("lightmap"),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module,
            entry_point: Some("vs_main"),
            compilation_options: Default::default(),
            buffers: &[Some(Vertex::layout())],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            front_face,
            cull_mode: (!key.double_sided).then_some(wgpu::Face::Back),
            ..Default::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            // Blended surfaces test against opaque depth but do not occlude each other.
            depth_write_enabled: Some(!key.blend),
            depth_compare: Some(wgpu::CompareFunction::Less),
            stencil: Default::default(),
            bias: Default::default(),
        }),
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module,
            entry_point: Some("fs_main"),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: HDR_FORMAT,
                blend: key.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

fn material_layout(device: &wgpu::Device, layer_textures: usize, probe: bool) -> wgpu::BindGroupLayout {
    let (tex, sampler) = (texture_2d_entry, sampler_entry);
    let mut entries = vec![
        wgpu::BindGroupLayoutEntry {
            binding: 0,
            visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<MaterialUniform>() as u64),
            },
            count: None,
        },
        tex(1),
        sampler(2),
        tex(3),
        sampler(4),
    ];
    entries.extend((0..layer_textures as u32).map(|k| tex(FIRST_LAYER_BINDING + k)));
    if probe {
        entries.push(wgpu::BindGroupLayoutEntry {
            binding: PROBE_BINDING,
            visibility: wgpu::ShaderStages::FRAGMENT,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: false,
                min_binding_size: wgpu::BufferSize::new(std::mem::size_of::<ProbeUniform>() as u64),
            },
            count: None,
        });
        let filterable = wgpu::TextureSampleType::Float { filterable: true };
        let cube = wgpu::TextureViewDimension::Cube;
        entries.push(texture_entry(PROBE_BINDING + 1, cube, filterable));
        entries.push(sampler(PROBE_BINDING + 2));
    }
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("material"),
        entries: &entries,
    })
}
