//! A probe's two cubes and the filter chain between them (`shader.wgsl`):
//!
//! - **radiance**: the capture in mip 0, then a 2×2 box pyramid (read by the filter, for
//!   filtered importance sampling);
//! - **specular**: what reflective materials read, mip k the radiance convolved with a GGX
//!   lobe of roughness k / (levels − 1) under N = V = R (the split-sum's prefiltered
//!   environment), so a material reads mip roughness × last mip. Mip 0 is the radiance itself.
//!
//! Both are Rgba16Float cubes in the Vulkan face order +X, −X, +Y, −Y, +Z, −Z.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::hdr_image::HdrImage;
use crate::readback::read_rgba16f;
use crate::targets::HDR_FORMAT;
use crate::texture::{extent, sampler_entry, texture_entry};

/// Format of both cubes: the HDR target's, radiance in cd/m².
pub const PROBE_FORMAT: wgpu::TextureFormat = HDR_FORMAT;

/// Which of a probe's cubes to read back.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeCube {
    /// The capture and its box pyramid.
    Radiance,
    /// The GGX-prefiltered cube materials read.
    Specular,
}

/// What every probe shares: the filter pipelines, their layout and the cube sampler.
pub struct ProbeKit {
    layout: wgpu::BindGroupLayout,
    box_pipeline: wgpu::RenderPipeline,
    ggx_pipeline: wgpu::RenderPipeline,
    copy_pipeline: wgpu::RenderPipeline,
    /// Trilinear sampler of the cubes.
    pub sampler: wgpu::Sampler,
    /// A black 1×1 cube bound by reflective materials drawn into a probe (no recursion).
    pub black_view: wgpu::TextureView,
}

impl ProbeKit {
    /// The filter pipelines, their layout, the sampler and the black cube.
    pub fn new(device: &wgpu::Device) -> Self {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("probe filter"),
            entries: &[
                texture_entry(
                    0,
                    wgpu::TextureViewDimension::Cube,
                    wgpu::TextureSampleType::Float { filterable: true },
                ),
                sampler_entry(1),
            ],
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("probe filter"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("probe filter"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = |fs: &str| {
            crate::passes::fullscreen_pipeline(device, &pipeline_layout, &module, fs, PROBE_FORMAT)
        };
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("probe"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let black = cube_texture(device, "black cube", 1, 1);
        Self {
            box_pipeline: pipeline("fs_box"),
            ggx_pipeline: pipeline("fs_ggx"),
            copy_pipeline: pipeline("fs_copy"),
            black_view: cube_view(&black, 0, 1),
            layout,
            sampler,
        }
    }

    fn source(&self, device: &wgpu::Device, view: &wgpu::TextureView) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("probe filter source"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry { binding: 0, resource: wgpu::BindingResource::TextureView(view) },
                wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::Sampler(&self.sampler) },
            ],
        })
    }
}

fn cube_texture(device: &wgpu::Device, label: &str, size: u32, mips: u32) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d { width: size, height: size, depth_or_array_layers: 6 },
        mip_level_count: mips,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: PROBE_FORMAT,
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
        view_formats: &[],
    })
}

fn cube_view(t: &wgpu::Texture, base_mip: u32, mips: u32) -> wgpu::TextureView {
    t.create_view(&wgpu::TextureViewDescriptor {
        label: Some("probe cube"),
        dimension: Some(wgpu::TextureViewDimension::Cube),
        base_mip_level: base_mip,
        mip_level_count: Some(mips),
        ..Default::default()
    })
}

/// `[mip][face]` 2D render-target views of a cube.
fn face_targets(t: &wgpu::Texture, mips: u32) -> Vec<Vec<wgpu::TextureView>> {
    (0..mips)
        .map(|m| {
            (0..6)
                .map(|f| {
                    t.create_view(&wgpu::TextureViewDescriptor {
                        label: Some("probe face"),
                        dimension: Some(wgpu::TextureViewDimension::D2),
                        base_mip_level: m,
                        mip_level_count: Some(1),
                        base_array_layer: f,
                        array_layer_count: Some(1),
                        ..Default::default()
                    })
                })
                .collect()
        })
        .collect()
}

/// A probe's radiance and specular cubes with their targets and filter sources.
pub struct ProbeCubes {
    /// Face side of mip 0, texels.
    pub size: u32,
    /// Mip levels of each cube, down to 1×1.
    pub mips: u32,
    radiance: wgpu::Texture,
    specular: wgpu::Texture,
    /// The specular cube, all mips, as reflective materials bind it.
    pub specular_view: wgpu::TextureView,
    radiance_targets: Vec<Vec<wgpu::TextureView>>,
    specular_targets: Vec<Vec<wgpu::TextureView>>,
    /// Radiance mip k − 1 (index k − 1), the box filter's source for mip k.
    box_sources: Vec<wgpu::BindGroup>,
    /// The whole radiance chain, the GGX filter's source.
    ggx_source: wgpu::BindGroup,
}

impl ProbeCubes {
    /// Both cubes at `size`² with their full mip chains, not yet drawn.
    pub fn new(device: &wgpu::Device, kit: &ProbeKit, size: u32) -> Self {
        let mips = 32 - size.leading_zeros();
        let radiance = cube_texture(device, "probe radiance", size, mips);
        let specular = cube_texture(device, "probe specular", size, mips);
        Self {
            size,
            mips,
            specular_view: cube_view(&specular, 0, mips),
            radiance_targets: face_targets(&radiance, mips),
            specular_targets: face_targets(&specular, mips),
            box_sources: (1..mips).map(|m| kit.source(device, &cube_view(&radiance, m - 1, 1))).collect(),
            ggx_source: kit.source(device, &cube_view(&radiance, 0, mips)),
            radiance,
            specular,
        }
    }

    /// Mip 0 of radiance face `face`, where the capture draws.
    pub fn capture_target(&self, face: u32) -> &wgpu::TextureView {
        &self.radiance_targets[0][face as usize]
    }

    /// Records the box pyramid and the GGX mips of `faces` (the ones just captured; a
    /// filtered texel near an edge also reads its neighbours as they are).
    pub fn filter(&self, kit: &ProbeKit, faces: &[u32], encoder: &mut wgpu::CommandEncoder) {
        for (m, source) in self.box_sources.iter().enumerate() {
            for &f in faces {
                let target = &self.radiance_targets[m + 1][f as usize];
                cube_face_pass(encoder, "probe box mip", target, &kit.box_pipeline, source, f);
            }
        }
        for m in 0..self.mips {
            for &f in faces {
                let target = &self.specular_targets[m as usize][f as usize];
                cube_face_pass(
                    encoder,
                    "probe ggx mip",
                    target,
                    &kit.ggx_pipeline,
                    &self.ggx_source,
                    f | m << 3,
                );
            }
        }
    }

    /// Reads face `face` of `cube` at `mip` back to the CPU, through a 2D target.
    pub fn read_face(
        &self,
        gpu: &Gpu,
        kit: &ProbeKit,
        cube: ProbeCube,
        face: u32,
        mip: u32,
    ) -> Result<HdrImage> {
        if face >= 6 || mip >= self.mips {
            return Err(RenderError::Readback(format!("no face {face} at mip {mip}")));
        }
        let size = (self.size >> mip).max(1);
        let texture = match cube {
            ProbeCube::Radiance => &self.radiance,
            ProbeCube::Specular => &self.specular,
        };
        let flat = gpu.device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe face readback"),
            size: extent(size, size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: PROBE_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let source = kit.source(&gpu.device, &cube_view(texture, mip, 1));
        let mut encoder = gpu.device.create_command_encoder(&Default::default());
        let flat_view = flat.create_view(&Default::default());
        cube_face_pass(&mut encoder, "probe readback", &flat_view, &kit.copy_pipeline, &source, face);
        read_rgba16f(gpu, &flat, size, size, encoder)
    }
}

/// One full-screen triangle into `target` reading the cube bound at group 0; `instance` is
/// face | mip << 3.
fn cube_face_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    source: &wgpu::BindGroup,
    instance: u32,
) {
    let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
        label: Some(label),
        color_attachments: &[Some(wgpu::RenderPassColorAttachment {
            view: target,
            depth_slice: None,
            resolve_target: None,
            ops: wgpu::Operations {
                load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                store: wgpu::StoreOp::Store,
            },
        })],
        ..Default::default()
    });
    rp.set_pipeline(pipeline);
    rp.set_bind_group(0, source, &[]);
    rp.draw(0..3, instance..instance + 1);
}
