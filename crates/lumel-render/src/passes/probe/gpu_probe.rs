//! Reflection probes on the GPU: each probe's place, size and update mode
//! ([`ReflectionProbe`]), its cubes, depth buffer and face views ([`GpuProbe`]); which probe a
//! reflective material reads; the sky radiance captures show where nothing is drawn.

use crate::passes::probe::faces::{ZFAR, ZNEAR};
use crate::passes::probe::filter::{ProbeCubes, ProbeKit};
use crate::targets::DEPTH_FORMAT;
use crate::texture::extent;
use crate::view::GpuView;
use crate::view::ViewInputs;
use glam::Vec3;
use lumel_scene::Scene;
use std::sync::atomic::{AtomicBool, AtomicU32};
use wgpu::util::DeviceExt;

/// When a probe is drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeMode {
    /// Rendered once, at scene upload.
    Static,
    /// Re-rendered by [`ProbePass`](super::ProbePass), `faces_per_frame` faces (1..=6) a frame.
    Dynamic {
        /// Faces drawn each frame, round robin.
        faces_per_frame: u32,
    },
    /// Re-rendered whole by [`ProbePass`](super::ProbePass) in the frame after a change
    /// ([`Renderer::update_mesh`](crate::renderer::Renderer::update_mesh) or [`Renderer::mark_probes_changed`](crate::renderer::Renderer::mark_probes_changed)).
    OnChange,
}

/// A probe as the renderer draws it (from a [`lumel_scene::Probe`]).
#[derive(Clone, Debug, PartialEq)]
pub struct ReflectionProbe {
    /// Centre of the cube (world, metres).
    pub position: Vec3,
    /// Face side in texels.
    pub size: u32,
    /// Batch whose object is not drawn into this probe's capture.
    pub exclude: Option<usize>,
    /// World AABB (min, max) for parallax correction.
    pub box_extent: Option<(Vec3, Vec3)>,
    /// When it is drawn.
    pub mode: ProbeMode,
}

impl ReflectionProbe {
    /// From the scene model; `exclude` is resolved to the first batch of that name (or holding
    /// a mesh of that name: a baked batch is named "a+b+c"), sizes are clamped to 1..=`max_size`.
    pub fn from_scene(p: &lumel_scene::Probe, batch_names: &[&str], max_size: u32) -> Self {
        let exclude = p.exclude.as_deref().and_then(|n| {
            batch_names
                .iter()
                .position(|b| *b == n)
                .or_else(|| batch_names.iter().position(|b| b.split('+').any(|m| m == n)))
        });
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
            mode: match (p.dynamic, p.on_change) {
                (false, _) => ProbeMode::Static,
                (true, true) => ProbeMode::OnChange,
                (true, false) => ProbeMode::Dynamic { faces_per_frame: faces },
            },
        }
    }

    /// Mip levels of its cubes, down to 1×1.
    pub fn mip_count(&self) -> u32 {
        32 - self.size.leading_zeros()
    }
}

/// A probe's GPU side: its cubes, depth buffer and six face views.
pub struct GpuProbe {
    /// The probe; its position follows a moving reflector.
    pub probe: ReflectionProbe,
    /// Its radiance and specular cubes.
    pub cubes: ProbeCubes,
    pub(crate) depth: wgpu::Texture,
    pub(crate) depth_view: wgpu::TextureView,
    /// znear, zfar of the faces, for billboards' soft edges.
    pub(crate) clip: wgpu::Buffer,
    pub(crate) faces: Vec<GpuView>,
    /// The face a time-sliced dynamic probe draws next.
    pub(crate) next_face: AtomicU32,
    /// An on-change probe's scene changed since its last capture.
    pub(crate) changed: AtomicBool,
}

impl GpuProbe {
    /// The probe's cubes, depth buffer and face views (bind group 0 laid out as
    /// `view_layout`, with the scene's shadow map and irradiance probes), not yet captured.
    pub fn new(
        device: &wgpu::Device,
        kit: &ProbeKit,
        (view_layout, inputs): (&wgpu::BindGroupLayout, ViewInputs<'_>),
        probe: ReflectionProbe,
    ) -> Self {
        let size = probe.size;
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe depth"),
            size: extent(size, size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let clip = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("probe clip"),
            contents: bytemuck::cast_slice(&[ZNEAR, ZFAR, 0.0, 0.0]),
            usage: wgpu::BufferUsages::UNIFORM,
        });
        Self {
            cubes: ProbeCubes::new(device, kit, size),
            depth_view: depth.create_view(&Default::default()),
            depth,
            clip,
            faces: (0..6).map(|_| GpuView::new(device, view_layout, inputs)).collect(),
            next_face: AtomicU32::new(0),
            changed: AtomicBool::new(false),
            probe,
        }
    }
}

/// Uploads the probes of `scene` (their cubes, not yet captured) and the filter kit they share;
/// none without probes.
pub(crate) fn upload_probes(
    dev: &wgpu::Device,
    scene: &Scene,
    view_layout: &wgpu::BindGroupLayout,
    inputs: ViewInputs<'_>,
) -> (Option<ProbeKit>, Vec<GpuProbe>) {
    if scene.probes.is_empty() {
        return (None, Vec::new());
    }
    let kit = ProbeKit::new(dev);
    let names: Vec<&str> =
        scene.meshes.iter().filter(|m| m.indices.len() >= 3).map(|m| m.name.as_str()).collect();
    let max_size = dev.limits().max_texture_dimension_2d.min(2048);
    let probes = scene
        .probes
        .iter()
        .map(|p| {
            GpuProbe::new(dev, &kit, (view_layout, inputs), ReflectionProbe::from_scene(p, &names, max_size))
        })
        .collect();
    (Some(kit), probes)
}

/// The probe of material `mi`: one that excludes a mesh of that material (the reflector's own),
/// else the one nearest the centre of its meshes.
pub(crate) fn nearest_probe(scene: &Scene, mi: usize, probes: &[GpuProbe]) -> Option<usize> {
    let batches: Vec<&lumel_scene::Mesh> = scene.meshes.iter().filter(|m| m.indices.len() >= 3).collect();
    let own = probes
        .iter()
        .position(|p| p.probe.exclude.is_some_and(|b| batches.get(b).is_some_and(|m| m.material == mi)));
    if own.is_some() {
        return own;
    }
    let (sum, n) = scene
        .meshes
        .iter()
        .filter(|m| m.material == mi && !m.positions.is_empty())
        .map(|m| m.positions.iter().copied().sum::<Vec3>() / m.positions.len() as f32)
        .fold((Vec3::ZERO, 0), |(s, n), c| (s + c, n + 1));
    let centre = if n > 0 { sum / n as f32 } else { Vec3::ZERO };
    (0..probes.len()).min_by(|&a, &b| {
        let d = |i: usize| probes[i].probe.position.distance_squared(centre);
        d(a).total_cmp(&d(b))
    })
}

/// The sky's radiance averaged over the sphere (a map's rows weighted by their solid angle).
pub(crate) fn sky_radiance(scene: &Scene) -> Vec3 {
    match &scene.sky {
        None => Vec3::ZERO,
        Some(lumel_scene::Sky::Uniform(l)) => *l,
        Some(lumel_scene::Sky::Map(m)) => {
            let (mut sum, mut weight) = (Vec3::ZERO, 0.0);
            for (i, t) in m.texels.iter().enumerate() {
                let row = (i as u32 / m.width.max(1)) as f32;
                let w = (std::f32::consts::PI * (row + 0.5) / m.height.max(1) as f32).sin();
                sum += Vec3::from(*t) * w;
                weight += w;
            }
            if weight > 0.0 {
                sum / weight * m.intensity
            } else {
                Vec3::ZERO
            }
        }
    }
}
