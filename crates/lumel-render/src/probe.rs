//! Reflection probes, the paper's environment maps (figure 20): the scene rendered into the six
//! faces of an Rgba16Float cube around a point, with the scene's own (mirrored) pipelines,
//! then a mip chain for rough reflections. Static probes are captured at upload, dynamic ones
//! by [`ProbePass`] every frame (or k faces a frame).
//!
//! Faces follow the Vulkan/wgpu order +X, −X, +Y, −Y, +Z, −Z and its face selection table
//! (Vulkan spec, "Cube Map Face Selection"): texel (s, t), t down the rows, of face +X looks
//! along (1, −tc, −sc) with sc = 2s − 1, tc = 2t − 1. So on the side faces the image's up is
//! +Y (wgpu's framebuffer row 0 is the top; OpenGL's "up = −Y" is for its bottom-up rows),
//! +Y's up is −Z, −Y's is +Z. That basis is mirrored, so faces are drawn with clockwise
//! front faces ([`MaterialPipelines::mirrored`](crate::material_pipelines::MaterialPipelines)).
//!
//! Mip k (k ≥ 1) is a 2×2 box down-sample of mip k − 1 taken through cube lookups, so it is
//! seamless across face edges; a reflection reads mip roughness × last mip. This is a box
//! pyramid, not a GGX convolution.

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot, DEPTH_FORMAT, HDR_FORMAT};
use crate::gpu_scene::GpuScene;
use crate::view::{GpuView, ViewUniform};
use crate::Gpu;
#[cfg(test)]
use glam::Vec2;
use glam::{Mat4, Vec3, Vec4};
use lumel_scene::{Camera, Light};
use std::sync::atomic::{AtomicU32, Ordering};

pub const PROBE_FORMAT: wgpu::TextureFormat = HDR_FORMAT;
const ZNEAR: f32 = 0.02;
const ZFAR: f32 = 1000.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeMode {
    /// Rendered once, at scene upload.
    Static,
    /// Re-rendered by [`ProbePass`], `faces_per_frame` faces (1..=6) a frame.
    Dynamic { faces_per_frame: u32 },
}

/// A probe as the renderer draws it (from a [`lumel_scene::Probe`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionProbe {
    pub position: Vec3,
    /// Face side in texels.
    pub size: u32,
    /// Batch whose object is not drawn into this probe's capture.
    pub exclude: Option<usize>,
    /// World AABB (min, max) for parallax correction.
    pub box_extent: Option<(Vec3, Vec3)>,
    pub mode: ProbeMode,
}

impl ReflectionProbe {
    /// From the scene model; `exclude` is resolved to the first batch of that name, sizes are
    /// clamped to 1..=`max_size`.
    pub fn from_scene(p: &lumel_scene::Probe, batch_names: &[&str], max_size: u32) -> Self {
        let exclude = p.exclude.as_deref().and_then(|n| batch_names.iter().position(|b| *b == n));
        if p.exclude.is_some() && exclude.is_none() {
            log::warn!("probe '{}': no mesh named {:?} to exclude", p.name, p.exclude);
        }
        let box_extent =
            p.box_extent.filter(|(lo, hi)| lo.is_finite() && hi.is_finite() && lo.cmplt(*hi).all());
        let faces = if p.faces_per_frame == 0 { 6 } else { p.faces_per_frame.min(6) };
        let position = if p.position.is_finite() { p.position } else { Vec3::ZERO };
        Self {
            position,
            size: p.size.clamp(1, max_size),
            exclude,
            box_extent,
            mode: if p.dynamic { ProbeMode::Dynamic { faces_per_frame: faces } } else { ProbeMode::Static },
        }
    }

    pub fn mip_count(&self) -> u32 {
        32 - self.size.leading_zeros()
    }
}

/// Face `f`'s (forward, right, up) per the Vulkan face selection table.
pub fn face_basis(face: u32) -> (Vec3, Vec3, Vec3) {
    match face {
        0 => (Vec3::X, Vec3::NEG_Z, Vec3::Y),
        1 => (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        2 => (Vec3::Y, Vec3::X, Vec3::NEG_Z),
        3 => (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        4 => (Vec3::Z, Vec3::X, Vec3::Y),
        _ => (Vec3::NEG_Z, Vec3::NEG_X, Vec3::Y),
    }
}

/// 90° view-projection of face `face` seen from `position` (a mirroring basis).
pub fn face_view_proj(face: u32, position: Vec3) -> Mat4 {
    let (f, r, u) = face_basis(face);
    let b = -f;
    let view = Mat4::from_cols(
        Vec4::new(r.x, u.x, b.x, 0.0),
        Vec4::new(r.y, u.y, b.y, 0.0),
        Vec4::new(r.z, u.z, b.z, 0.0),
        Vec4::new(-r.dot(position), -u.dot(position), -b.dot(position), 1.0),
    );
    Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, ZNEAR, ZFAR) * view
}

/// The box-projected lookup direction (CPU mirror of the shader): `r` from `p` to the far side
/// of the box, minus the probe position. `None` when `p` is outside the box.
pub fn box_projected(p: Vec3, r: Vec3, probe: Vec3, lo: Vec3, hi: Vec3) -> Option<Vec3> {
    if !(p.cmpge(lo).all() && p.cmple(hi).all()) {
        return None;
    }
    let rs = Vec3::select(r.abs().cmplt(Vec3::splat(1e-6)), Vec3::splat(1e-6), r);
    let far = ((hi - p) / rs).max((lo - p) / rs);
    Some(p + r * far.min_element() - probe)
}

/// A probe's GPU side: the cube, its depth buffer, six face views and the mip chain's views.
pub struct GpuProbe {
    pub probe: ReflectionProbe,
    pub cube: wgpu::Texture,
    /// All mips, as a cube, for materials.
    pub cube_view: wgpu::TextureView,
    depth_view: wgpu::TextureView,
    faces: Vec<GpuView>,
    /// `[mip][face]` render targets.
    targets: Vec<Vec<wgpu::TextureView>>,
    /// Bind group reading mip k − 1 for mip k (index k − 1).
    mip_sources: Vec<wgpu::BindGroup>,
    /// The face a time-sliced dynamic probe draws next.
    next_face: AtomicU32,
}

/// What every probe shares: the mip pipeline, its layout and the cube sampler.
pub struct ProbeKit {
    mip_layout: wgpu::BindGroupLayout,
    mip_pipeline: wgpu::RenderPipeline,
    copy_pipeline: wgpu::RenderPipeline,
    pub sampler: wgpu::Sampler,
    /// A black 1×1 cube bound by reflective materials drawn into a probe (no recursion).
    pub black_view: wgpu::TextureView,
}

impl ProbeKit {
    pub fn new(device: &wgpu::Device) -> Self {
        let mip_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("probe mip"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Texture {
                        sample_type: wgpu::TextureSampleType::Float { filterable: true },
                        view_dimension: wgpu::TextureViewDimension::Cube,
                        multisampled: false,
                    },
                    count: None,
                },
                wgpu::BindGroupLayoutEntry {
                    binding: 1,
                    visibility: wgpu::ShaderStages::FRAGMENT,
                    ty: wgpu::BindingType::Sampler(wgpu::SamplerBindingType::Filtering),
                    count: None,
                },
            ],
        });
        let module = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("probe mip"),
            source: wgpu::ShaderSource::Wgsl(include_str!("probe_mip.wgsl").into()),
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("probe mip"),
            bind_group_layouts: &[Some(&mip_layout)],
            immediate_size: 0,
        });
        let pipeline = |fs: &str| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some("probe mip"),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &module,
                    entry_point: Some("vs_main"),
                    compilation_options: Default::default(),
                    buffers: &[],
                },
                primitive: Default::default(),
                depth_stencil: None,
                multisample: Default::default(),
                fragment: Some(wgpu::FragmentState {
                    module: &module,
                    entry_point: Some(fs),
                    compilation_options: Default::default(),
                    targets: &[Some(PROBE_FORMAT.into())],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let (mip_pipeline, copy_pipeline) = (pipeline("fs_main"), pipeline("fs_copy"));
        let sampler = device.create_sampler(&wgpu::SamplerDescriptor {
            label: Some("probe"),
            mag_filter: wgpu::FilterMode::Linear,
            min_filter: wgpu::FilterMode::Linear,
            mipmap_filter: wgpu::MipmapFilterMode::Linear,
            ..Default::default()
        });
        let black = cube_texture(device, "black cube", 1, 1);
        let black_view = cube_view(&black, 0, 1);
        Self { mip_layout, mip_pipeline, copy_pipeline, sampler, black_view }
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
        usage: wgpu::TextureUsages::RENDER_ATTACHMENT
            | wgpu::TextureUsages::TEXTURE_BINDING
            | wgpu::TextureUsages::COPY_SRC,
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

impl GpuProbe {
    pub fn new(
        device: &wgpu::Device,
        kit: &ProbeKit,
        view_layout: &wgpu::BindGroupLayout,
        probe: ReflectionProbe,
    ) -> Self {
        let (size, mips) = (probe.size, probe.mip_count());
        let cube = cube_texture(device, "probe", size, mips);
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe depth"),
            size: crate::texture::extent(size, size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let targets = (0..mips)
            .map(|m| {
                (0..6)
                    .map(|f| {
                        cube.create_view(&wgpu::TextureViewDescriptor {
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
            .collect();
        let mip_sources = (1..mips)
            .map(|m| {
                device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("probe mip"),
                    layout: &kit.mip_layout,
                    entries: &[
                        wgpu::BindGroupEntry {
                            binding: 0,
                            resource: wgpu::BindingResource::TextureView(&cube_view(&cube, m - 1, 1)),
                        },
                        wgpu::BindGroupEntry {
                            binding: 1,
                            resource: wgpu::BindingResource::Sampler(&kit.sampler),
                        },
                    ],
                })
            })
            .collect();
        Self {
            cube_view: cube_view(&cube, 0, mips),
            depth_view: depth.create_view(&Default::default()),
            faces: (0..6).map(|_| GpuView::new(device, view_layout)).collect(),
            targets,
            mip_sources,
            next_face: AtomicU32::new(0),
            probe,
            cube,
        }
    }
}

impl GpuScene {
    /// Records the capture of `faces` of probe `i` and its mip chain; view `flags` and
    /// `lights` as [`ViewUniform::new`] takes them.
    #[allow(clippy::too_many_arguments)]
    pub fn capture_probe(
        &self,
        gpu: &Gpu,
        i: usize,
        faces: &[u32],
        flags: [f32; 4],
        lights: &[Light],
        encoder: &mut wgpu::CommandEncoder,
        mut timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let Some(p) = self.probes.get(i) else { return };
        let dummy = Camera::look_at("probe", p.probe.position, p.probe.position + Vec3::X, 1.0);
        for &face in faces.iter().filter(|&&f| f < 6) {
            let mut u = ViewUniform::new(&dummy, 1.0, flags, lights);
            u.view_proj = face_view_proj(face, p.probe.position).to_cols_array_2d();
            let view = &p.faces[face as usize];
            view.update(&gpu.queue, &u);
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("probe face"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &p.targets[0][face as usize],
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &p.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        store: wgpu::StoreOp::Discard,
                    }),
                    stencil_ops: None,
                }),
                timestamp_writes: timestamps.take(),
                occlusion_query_set: None,
                multiview_mask: None,
            });
            rp.set_bind_group(0, &view.bind_group, &[]);
            // Opaque first, then blended in scene order (no per-face sort).
            let is_blend = |b: usize| self.materials[self.batches[b].material].key.blend;
            let order = (0..self.batches.len())
                .filter(|&b| !is_blend(b))
                .chain((0..self.batches.len()).filter(|&b| is_blend(b)));
            for b in order.filter(|&b| Some(b) != p.probe.exclude) {
                let batch = &self.batches[b];
                let m = &self.materials[batch.material];
                rp.set_pipeline(&self.pipelines.mirrored[m.pipeline]);
                rp.set_bind_group(1, m.capture_bind.as_ref().unwrap_or(m.bind_group(None)), &[]);
                rp.set_vertex_buffer(0, batch.vertices.slice(..));
                rp.set_index_buffer(batch.indices.slice(..), wgpu::IndexFormat::Uint32);
                rp.draw_indexed(0..batch.index_count, 0, 0..1);
            }
        }
        let Some(kit) = &self.probe_kit else { return };
        for (m, source) in p.mip_sources.iter().enumerate() {
            for face in 0..6u32 {
                let target = &p.targets[m + 1][face as usize];
                cube_face_pass(encoder, "probe mip", target, &kit.mip_pipeline, source, face);
            }
        }
    }
}

/// Re-renders the scene's dynamic probes before the lightmap pass: `faces_per_frame` faces of
/// each a frame, round robin, then that probe's mips.
#[derive(Default)]
pub struct ProbePass;

impl ProbePass {
    pub const NAME: &'static str = "probes";
}

impl Pass for ProbePass {
    fn name(&self) -> &'static str {
        Self::NAME
    }

    fn reads(&self) -> &[Slot] {
        &[]
    }

    fn writes(&self) -> &[Slot] {
        &[]
    }

    fn record(&mut self, ctx: &mut PassContext<'_>, encoder: &mut wgpu::CommandEncoder) -> Result<()> {
        let scene = ctx.scene;
        for (i, p) in scene.probes.iter().enumerate() {
            let ProbeMode::Dynamic { faces_per_frame } = p.probe.mode else { continue };
            let start = p.next_face.load(Ordering::Relaxed);
            let faces: Vec<u32> = (0..faces_per_frame.clamp(1, 6)).map(|k| (start + k) % 6).collect();
            p.next_face.store((start + faces.len() as u32) % 6, Ordering::Relaxed);
            let ts = ctx.timestamp_writes();
            let flags = ctx.opts.view_flags();
            scene.capture_probe(ctx.gpu, i, &faces, flags, &ctx.opts.dynamic_lights, encoder, ts);
            ctx.stats.draw_calls += (faces.len() * scene.batches.len()) as u32;
        }
        Ok(())
    }
}

impl crate::Renderer {
    /// Reads back, through a 2D target (see `fs_copy`), face `face` (0..6, +X −X +Y −Y +Z −Z) of probe `probe` at `mip`.
    pub fn read_probe_face(&self, probe: usize, face: u32, mip: u32) -> Result<crate::HdrImage> {
        use crate::RenderError;
        let p =
            self.scene().probes.get(probe).ok_or_else(|| RenderError::Readback("no such probe".into()))?;
        if face >= 6 || mip >= p.probe.mip_count() {
            return Err(RenderError::Readback(format!("no face {face} at mip {mip}")));
        }
        let size = (p.probe.size >> mip).max(1);
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (size * 8).div_ceil(align) * align;
        let gpu = self.gpu();
        let buffer = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("probe readback"),
            size: padded_row as u64 * size as u64,
            usage: wgpu::BufferUsages::COPY_DST | wgpu::BufferUsages::MAP_READ,
            mapped_at_creation: false,
        });
        let kit = self.scene().probe_kit.as_ref().ok_or_else(|| RenderError::Readback("no probes".into()))?;
        gpu.checked("probe readback", || {
            let flat = gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some("probe face readback"),
                size: crate::texture::extent(size, size),
                mip_level_count: 1,
                sample_count: 1,
                dimension: wgpu::TextureDimension::D2,
                format: PROBE_FORMAT,
                usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
                view_formats: &[],
            });
            let source = gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
                label: Some("probe readback"),
                layout: &kit.mip_layout,
                entries: &[
                    wgpu::BindGroupEntry {
                        binding: 0,
                        resource: wgpu::BindingResource::TextureView(&cube_view(&p.cube, mip, 1)),
                    },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::Sampler(&kit.sampler),
                    },
                ],
            });
            let mut encoder = gpu.device.create_command_encoder(&Default::default());
            let flat_view = flat.create_view(&Default::default());
            cube_face_pass(&mut encoder, "probe readback", &flat_view, &kit.copy_pipeline, &source, face);
            encoder.copy_texture_to_buffer(
                flat.as_image_copy(),
                wgpu::TexelCopyBufferInfo {
                    buffer: &buffer,
                    layout: wgpu::TexelCopyBufferLayout {
                        offset: 0,
                        bytes_per_row: Some(padded_row),
                        rows_per_image: Some(size),
                    },
                },
                crate::texture::extent(size, size),
            );
            gpu.queue.submit([encoder.finish()]);
        })?;
        let bytes = crate::offscreen::map_read(self, &buffer)?;
        let mut pixels = Vec::with_capacity((size * size) as usize);
        for y in 0..size as usize {
            let row = &bytes[y * padded_row as usize..][..size as usize * 8];
            pixels.extend(row.chunks_exact(8).map(|q| {
                let c = |i: usize| half::f16::from_le_bytes([q[2 * i], q[2 * i + 1]]).to_f32();
                [c(0), c(1), c(2), c(3)]
            }));
        }
        Ok(crate::HdrImage { width: size, height: size, pixels })
    }
}

/// One full-screen triangle into `target` reading face `face` of the cube bound at group 0
/// (the mip filter and the face readback).
fn cube_face_pass(
    encoder: &mut wgpu::CommandEncoder,
    label: &str,
    target: &wgpu::TextureView,
    pipeline: &wgpu::RenderPipeline,
    source: &wgpu::BindGroup,
    face: u32,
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
    rp.draw(0..3, face..face + 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_matrices_follow_the_vulkan_table() {
        // Direction of (s, t) per the spec's table, inverted.
        let dir = |f: u32, s: f32, t: f32| {
            let (sc, tc) = (2.0 * s - 1.0, 2.0 * t - 1.0);
            [
                Vec3::new(1.0, -tc, -sc),
                Vec3::new(-1.0, -tc, sc),
                Vec3::new(sc, 1.0, tc),
                Vec3::new(sc, -1.0, -tc),
                Vec3::new(sc, -tc, 1.0),
                Vec3::new(-sc, -tc, -1.0),
            ][f as usize]
        };
        let p = Vec3::new(0.5, -2.0, 3.0);
        for f in 0..6 {
            for (s, t) in [(0.5, 0.5), (0.1, 0.3), (0.8, 0.9)] {
                let clip = face_view_proj(f, p) * (p + dir(f, s, t) * 2.0).extend(1.0);
                let ndc = clip.truncate() / clip.w;
                let got = Vec2::new((ndc.x + 1.0) * 0.5, (1.0 - ndc.y) * 0.5);
                assert!(got.distance(Vec2::new(s, t)) < 1e-5, "face {f} ({s}, {t}) → {got}");
                assert!(ndc.z > 0.0 && ndc.z < 1.0);
            }
        }
    }

    #[test]
    fn box_projection_points_at_the_box_hit() {
        let (lo, hi) = (Vec3::splat(-1.0), Vec3::splat(1.0));
        let p = Vec3::new(0.5, -0.5, 0.0);
        let r = Vec3::new(1.0, 1.0, 0.0).normalize();
        // Exits through x = 1 at (1, 0, 0); probe at (0, 0.5, 0).
        let d = box_projected(p, r, Vec3::new(0.0, 0.5, 0.0), lo, hi).unwrap();
        assert!(d.distance(Vec3::new(1.0, -0.5, 0.0)) < 1e-5, "{d}");
        assert!(box_projected(Vec3::splat(2.0), r, Vec3::ZERO, lo, hi).is_none());
        // An axis-aligned ray: the zero components never win.
        let d = box_projected(Vec3::ZERO, Vec3::Z, Vec3::ZERO, lo, hi).unwrap();
        assert!(d.distance(Vec3::Z) < 1e-5, "{d}");
    }
}
