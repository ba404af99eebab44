//! The scene on the GPU: one vertex + index buffer per batch (mesh), one uniform and bind
//! group per material holding its base texture, its G.L lightmap page and its layer
//! textures, and the pipelines its materials' shaders need; the scene's reflection probes,
//! captured once here (see [`crate::passes::probe`]).

use crate::error::{RenderError, Result};
use crate::passes::lightmap::material_shader::{
    self, LayerUniform, LightmapFetch, ProbeUniform, TextureSlot, FIRST_LAYER_BINDING, PROBE_BINDING,
};
pub use crate::passes::lightmap::pipelines::MaterialKey;
use crate::passes::lightmap::pipelines::MaterialPipelines;
use crate::passes::probe::filter::ProbeKit;
use crate::passes::probe::{GpuProbe, ReflectionProbe};
use crate::texture::{self, Samplers};
use crate::Gpu;
use glam::{Vec3, Vec4};
use lumel_scene::{AlphaMode, LightmapFilter, Scene, UvTransform};
use std::f32::consts::PI;
use wgpu::util::DeviceExt;

#[repr(C)]
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv0: [f32; 2],
    /// Lightmap UV; zero when the mesh has none.
    pub uv1: [f32; 2],
    /// Linear RGBA vertex colour (white when the mesh has none).
    pub color: [f32; 4],
    /// xyz tangent, w bitangent sign (zero when the mesh has none).
    pub tangent: [f32; 4],
}

impl Vertex {
    pub const ATTRIBUTES: [wgpu::VertexAttribute; 6] = wgpu::vertex_attr_array![
        0 => Float32x3, 1 => Float32x3, 2 => Float32x2, 3 => Float32x2, 4 => Float32x4, 5 => Float32x4
    ];

    pub fn layout() -> wgpu::VertexBufferLayout<'static> {
        wgpu::VertexBufferLayout {
            array_stride: std::mem::size_of::<Vertex>() as u64,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: &Self::ATTRIBUTES,
        }
    }
}

/// Mirrors `struct Material` in `passes/lightmap/shader.wgsl`.
#[repr(C)]
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
pub struct MaterialUniform {
    /// Linear RGBA factor.
    pub base_factor: [f32; 4],
    /// Columns of the 3×3 base UV transform (xyz used).
    pub uv_transform: [[f32; 4]; 3],
    /// rgb: emitted radiance added on top of the lit colour; w: the lightmap page (−1 none).
    pub emissive: [f32; 4],
    /// Alpha MASK cutoff; negative disables the test.
    pub alpha_cutoff: f32,
    pub lightmap_intensity: f32,
    /// Which UV set (0/1) the base texture reads.
    pub base_uv_set: u32,
    /// 1 for BLEND materials: output carries alpha.
    pub blend: u32,
    /// Columns of the normal texture's UV transform.
    pub normal_uv: [[f32; 4]; 3],
    /// xy, zw: UV velocities of an animated normal map's two reads.
    pub normal_scroll: [f32; 4],
    /// xy: UV1 scale onto the lightmap texture (`LightmapTexture::uv_scale`).
    pub lightmap_uv: [f32; 4],
    pub layers: [LayerUniform; lumel_scene::MAX_LAYERS],
}

/// A lightmap page's views and how its material reads them.
struct PageViews {
    view: wgpu::TextureView,
    ao: Option<wgpu::TextureView>,
    fetch: LightmapFetch,
    uv_scale: [f32; 2],
    /// Factor on the material's multiplier (an RGBM page's range).
    scale: f32,
}

pub struct GpuMaterial {
    pub name: String,
    pub key: MaterialKey,
    /// Index into [`GpuScene::pipelines`].
    pub pipeline: usize,
    /// The filter the lightmap page asks for.
    pub filter: LightmapFilter,
    pub uniform: wgpu::Buffer,
    /// What `uniform` holds with every layer on.
    pub uniform_data: MaterialUniform,
    /// Bit i set: layer i is written with strength 0 (see [`GpuScene::switch_layers`]).
    pub layers_off: u8,
    /// One bind group per lightmap filter, so forcing a filter needs no rebuild.
    pub bind_nearest: wgpu::BindGroup,
    pub bind_bilinear: wgpu::BindGroup,
    /// Index into [`GpuScene::probes`] of the probe a reflective material reads.
    pub probe: Option<usize>,
    /// Reflective materials drawn into a probe: a black cube instead of the probe's.
    pub capture_bind: Option<wgpu::BindGroup>,
    /// The probe uniform of a reflective material, rewritten when its probe moves.
    pub probe_uniform: Option<(wgpu::Buffer, ProbeUniform)>,
}

impl GpuMaterial {
    pub fn bind_group(&self, force: Option<LightmapFilter>) -> &wgpu::BindGroup {
        match force.unwrap_or(self.filter) {
            LightmapFilter::Nearest => &self.bind_nearest,
            LightmapFilter::Bilinear => &self.bind_bilinear,
        }
    }
}

/// One draw call: a mesh with one material.
pub struct GpuBatch {
    pub name: String,
    pub vertices: wgpu::Buffer,
    pub indices: wgpu::Buffer,
    pub index_count: u32,
    pub material: usize,
    /// For back-to-front ordering of blended batches.
    pub centroid: Vec3,
}

pub struct GpuScene {
    pub batches: Vec<GpuBatch>,
    pub materials: Vec<GpuMaterial>,
    pub pipelines: MaterialPipelines,
    pub probes: Vec<GpuProbe>,
    pub probe_kit: Option<ProbeKit>,
    /// What probes see where nothing is drawn: the sky's mean radiance (cd/m²).
    pub sky_radiance: Vec3,
    pub billboards: Vec<crate::passes::billboard::sets::GpuBillboardSet>,
    pub billboard_kit: Option<crate::passes::billboard::sets::BillboardKit>,
}

impl GpuScene {
    pub fn upload(
        gpu: &Gpu,
        scene: &Scene,
        view_layout: &wgpu::BindGroupLayout,
        samplers: &Samplers,
    ) -> Result<Self> {
        let dev = &gpu.device;
        let mut pipelines = MaterialPipelines::default();
        let base_views: Vec<wgpu::TextureView> = scene
            .textures
            .iter()
            .map(|t| Ok(texture::upload_base_texture(gpu, t)?.create_view(&Default::default())))
            .collect::<Result<_>>()?;
        let pages: Vec<PageViews> = scene
            .lightmaps
            .iter()
            .enumerate()
            .map(|(i, lm)| {
                let t = crate::passes::lightmap::pages::upload_page(gpu, &format!("lightmap page {i}"), lm)?;
                Ok(PageViews {
                    view: t.texture.create_view(&Default::default()),
                    ao: t.ao.map(|a| a.create_view(&Default::default())),
                    fetch: t.fetch,
                    uv_scale: t.uv_scale,
                    scale: crate::passes::lightmap::pages::page_scale(lm, t.fetch),
                })
            })
            .collect::<Result<_>>()?;
        let direction_views: Vec<Option<wgpu::TextureView>> = scene
            .lightmaps
            .iter()
            .enumerate()
            .map(|(i, lm)| {
                Ok(texture::upload_direction(gpu, &format!("lightmap page {i} direction"), lm)?
                    .map(|t| t.create_view(&Default::default())))
            })
            .collect::<Result<_>>()?;
        let white = texture::solid_texture(gpu, "white", [255; 4]).create_view(&Default::default());
        // E = π so that ρ·E/π = ρ: unlit materials show their base colour.
        let unlit = texture::lightmap_texture(gpu, "unlit lightmap", 1, 1, &[[PI; 3]], None)
            .create_view(&Default::default());

        // Probes: cubes first (materials bind them), captured once the batches exist.
        let probe_kit = (!scene.probes.is_empty()).then(|| ProbeKit::new(dev));
        pipelines.with_mirrored = probe_kit.is_some();
        let names: Vec<&str> =
            scene.meshes.iter().filter(|m| m.indices.len() >= 3).map(|m| m.name.as_str()).collect();
        let max_size = dev.limits().max_texture_dimension_2d.min(2048);
        let probes: Vec<GpuProbe> = match &probe_kit {
            Some(kit) => scene
                .probes
                .iter()
                .map(|p| {
                    GpuProbe::new(dev, kit, view_layout, ReflectionProbe::from_scene(p, &names, max_size))
                })
                .collect(),
            None => Vec::new(),
        };

        let mut materials = Vec::with_capacity(scene.materials.len());
        for (mi, m) in scene.materials.iter().enumerate() {
            let bad = |what: String| RenderError::InvalidScene(format!("material {mi} '{}': {what}", m.name));
            let base = match &m.base_color_texture {
                Some(r) => Some((
                    base_views
                        .get(r.texture)
                        .ok_or_else(|| bad(format!("base texture {} does not exist", r.texture)))?,
                    r,
                )),
                None => None,
            };
            let (page, intensity, filter) = match &m.lightmap {
                Some(r) => {
                    let page = pages
                        .get(r.page)
                        .ok_or_else(|| bad(format!("lightmap page {} does not exist", r.page)))?;
                    (Some(page), r.intensity * page.scale, scene.lightmaps[r.page].filter)
                }
                None => (None, 1.0, LightmapFilter::Nearest),
            };
            let lightmap = page.map_or(&unlit, |p| &p.view);
            let fetch = page.map_or(LightmapFetch::Float, |p| p.fetch);
            let direction = m.lightmap.and_then(|r| direction_views.get(r.page)).and_then(Option::as_ref);
            let probe = (m.reflectivity > 0.0).then(|| nearest_probe(scene, mi, &probes)).flatten();
            let program = material_shader::compile_with(m, direction.is_some(), probe.is_some(), fetch)
                .map_err(|e| bad(format!("layers: {e}")))?;
            let layer_views: Vec<&wgpu::TextureView> = program
                .textures
                .iter()
                .map(|slot| match *slot {
                    TextureSlot::Scene(t) => {
                        base_views.get(t).ok_or_else(|| bad(format!("texture {t} does not exist")))
                    }
                    TextureSlot::LightmapDirection => Ok(direction.expect("compiled only with one")),
                    TextureSlot::LightmapAo => page
                        .and_then(|p| p.ao.as_ref())
                        .ok_or_else(|| bad("lightmap AO texture missing".into())),
                })
                .collect::<Result<_>>()?;
            let uv = base.map(|(_, r)| r.transform.matrix()).unwrap_or([
                [1.0, 0.0, 0.0],
                [0.0, 1.0, 0.0],
                [0.0, 0.0, 1.0],
            ]);
            let u = MaterialUniform {
                base_factor: m.base_color.to_array(),
                uv_transform: uv.map(|c| [c[0], c[1], c[2], 0.0]),
                // w: the lightmap page, for the atlas view's false colour.
                emissive: m.emissive.extend(m.lightmap.map_or(-1.0, |r| r.page as f32)).to_array(),
                alpha_cutoff: match m.alpha_mode {
                    AlphaMode::Mask(c) => c,
                    _ => -1.0,
                },
                lightmap_intensity: intensity,
                base_uv_set: base.map(|(_, r)| r.tex_coord.min(1)).unwrap_or(0),
                blend: (m.alpha_mode == AlphaMode::Blend) as u32,
                normal_uv: m
                    .normal_texture
                    .map_or(UvTransform::default().matrix(), |t| t.transform.matrix())
                    .map(|c| [c[0], c[1], c[2], 0.0]),
                normal_scroll: m.normal_scroll.map_or([0.0; 4], |[a, b]| [a.x, a.y, b.x, b.y]),
                lightmap_uv: {
                    let [x, y] = page.map_or([1.0, 1.0], |p| p.uv_scale);
                    [x, y, 0.0, 0.0]
                },
                layers: program.uniforms,
            };
            let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(&m.name),
                contents: bytemuck::bytes_of(&u),
                usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            });
            let base_view = base.map(|(v, _)| v).unwrap_or(&white);
            let key = MaterialKey { double_sided: m.double_sided, blend: m.alpha_mode == AlphaMode::Blend };
            let reflective = program.reflective;
            let pipeline =
                pipelines.pipeline(dev, view_layout, &program.source, layer_views.len(), reflective, key);
            let layout = pipelines.layout(dev, layer_views.len(), reflective);
            let probe_uniform = probe.filter(|_| reflective).map(|pi| {
                let p = &probes[pi].probe;
                let (lo, hi) = p.box_extent.unwrap_or((Vec3::ZERO, Vec3::ZERO));
                let u = ProbeUniform {
                    position: p.position.extend((p.mip_count() - 1) as f32).to_array(),
                    box_min: lo.extend(p.box_extent.is_some() as u32 as f32).to_array(),
                    box_max: hi.extend(0.0).to_array(),
                    params: [m.reflectivity.clamp(0.0, 1.0), m.roughness.clamp(0.0, 1.0), 0.0, 0.0],
                };
                let buffer = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("probe"),
                    contents: bytemuck::bytes_of(&u),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                (buffer, &probes[pi].cubes.specular_view, u)
            });
            let bind = |sampler: &wgpu::Sampler, black: bool| {
                let mut entries = vec![
                    wgpu::BindGroupEntry { binding: 0, resource: uniform.as_entire_binding() },
                    wgpu::BindGroupEntry {
                        binding: 1,
                        resource: wgpu::BindingResource::TextureView(base_view),
                    },
                    wgpu::BindGroupEntry {
                        binding: 2,
                        resource: wgpu::BindingResource::Sampler(&samplers.base),
                    },
                    wgpu::BindGroupEntry {
                        binding: 3,
                        resource: wgpu::BindingResource::TextureView(lightmap),
                    },
                    wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::Sampler(sampler) },
                ];
                entries.extend(layer_views.iter().enumerate().map(|(k, v)| wgpu::BindGroupEntry {
                    binding: FIRST_LAYER_BINDING + k as u32,
                    resource: wgpu::BindingResource::TextureView(v),
                }));
                if let (Some((buffer, cube, _)), Some(kit)) = (&probe_uniform, &probe_kit) {
                    let cube = if black { &kit.black_view } else { cube };
                    entries.extend([
                        wgpu::BindGroupEntry { binding: PROBE_BINDING, resource: buffer.as_entire_binding() },
                        wgpu::BindGroupEntry {
                            binding: PROBE_BINDING + 1,
                            resource: wgpu::BindingResource::TextureView(cube),
                        },
                        wgpu::BindGroupEntry {
                            binding: PROBE_BINDING + 2,
                            resource: wgpu::BindingResource::Sampler(&kit.sampler),
                        },
                    ]);
                }
                dev.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some(&m.name),
                    layout,
                    entries: &entries,
                })
            };
            materials.push(GpuMaterial {
                name: m.name.clone(),
                key,
                pipeline,
                filter,
                bind_nearest: bind(&samplers.lightmap_nearest, false),
                bind_bilinear: bind(&samplers.lightmap_bilinear, false),
                capture_bind: reflective.then(|| bind(samplers.lightmap(filter), true)),
                probe: probe.filter(|_| reflective),
                uniform,
                uniform_data: u,
                layers_off: 0,
                probe_uniform: probe_uniform.map(|(b, _, u)| (b, u)),
            });
        }

        let mut batches = Vec::with_capacity(scene.meshes.len());
        for (bi, mesh) in scene.meshes.iter().enumerate() {
            if let Some(b) = gpu_batch(dev, bi, mesh, materials.len())? {
                batches.push(b);
            }
        }
        let billboard_kit = (!scene.billboards.is_empty())
            .then(|| crate::passes::billboard::sets::BillboardKit::new(dev, view_layout));
        let billboards = match &billboard_kit {
            Some(kit) => {
                scene.billboards.iter().map(|s| kit.upload(dev, s, &base_views)).collect::<Result<_>>()?
            }
            None => Vec::new(),
        };
        let this = Self {
            batches,
            materials,
            pipelines,
            probes,
            probe_kit,
            sky_radiance: sky_radiance(scene),
            billboards,
            billboard_kit,
        };
        if !this.probes.is_empty() {
            let mut encoder =
                dev.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probes") });
            let opts = crate::RenderOptions::default();
            for i in 0..this.probes.len() {
                this.capture_probe(gpu, i, &[0, 1, 2, 3, 4, 5], &opts, &mut encoder, None);
            }
            gpu.queue.submit([encoder.finish()]);
        }
        Ok(this)
    }

    /// Re-captures every face of probe `i` now (e.g. after the app moved something in front
    /// of a static probe).
    pub fn recapture_probe(&self, gpu: &Gpu, i: usize, opts: &crate::RenderOptions) {
        let mut encoder =
            gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("probe") });
        self.capture_probe(gpu, i, &[0, 1, 2, 3, 4, 5], opts, &mut encoder, None);
        gpu.queue.submit([encoder.finish()]);
    }

    /// Replaces batch `b`'s geometry with `mesh` (e.g. an object that moved), keeping its
    /// material; dynamic and on-change probes see it next frame, static ones after
    /// [`Self::recapture_probe`].
    pub fn update_batch(&mut self, gpu: &Gpu, b: usize, mesh: &lumel_scene::Mesh) -> Result<()> {
        let Some(old) = self.batches.get(b) else {
            return Err(RenderError::InvalidScene(format!("no batch {b}")));
        };
        let mesh = lumel_scene::Mesh { material: old.material, ..mesh.clone() };
        let before = old.centroid;
        match gpu_batch(&gpu.device, b, &mesh, self.materials.len())? {
            Some(batch) => self.batches[b] = batch,
            None => return Err(RenderError::InvalidScene(format!("mesh '{}' has no triangle", mesh.name))),
        }
        // A live probe of a moving reflector rides with it.
        let shift = self.batches[b].centroid - before;
        for pi in 0..self.probes.len() {
            let p = &self.probes[pi];
            p.changed.store(true, std::sync::atomic::Ordering::Relaxed);
            if p.probe.exclude == Some(b) && p.probe.mode != crate::passes::probe::ProbeMode::Static {
                self.move_probe(gpu, pi, p.probe.position + shift);
            }
        }
        Ok(())
    }

    /// Moves probe `pi` (and the lookups of the materials reading it) to `position`.
    pub fn move_probe(&mut self, gpu: &Gpu, pi: usize, position: Vec3) {
        let Some(p) = self.probes.get_mut(pi) else { return };
        p.probe.position = position;
        for m in self.materials.iter_mut().filter(|m| m.probe == Some(pi)) {
            if let Some((buffer, u)) = &mut m.probe_uniform {
                u.position = position.extend(u.position[3]).to_array();
                gpu.queue.write_buffer(buffer, 0, bytemuck::bytes_of(u));
            }
        }
    }

    /// Writes strength 0 into the layers `off` names ((material, layer) pairs) and the
    /// material's own strength into the others; only materials whose set changed are written.
    pub fn switch_layers(&mut self, queue: &wgpu::Queue, off: &[(usize, usize)]) {
        for (mi, m) in self.materials.iter_mut().enumerate() {
            let mask = off
                .iter()
                .filter(|&&(om, ol)| om == mi && ol < lumel_scene::MAX_LAYERS)
                .fold(0u8, |mask, &(_, l)| mask | 1 << l);
            if mask == m.layers_off {
                continue;
            }
            let mut u = m.uniform_data;
            for (l, layer) in u.layers.iter_mut().enumerate() {
                if mask & 1 << l != 0 {
                    layer.band[3] = 0.0;
                }
            }
            queue.write_buffer(&m.uniform, 0, bytemuck::bytes_of(&u));
            m.layers_off = mask;
        }
    }

    pub fn triangle_count(&self) -> u64 {
        self.batches.iter().map(|b| b.index_count as u64 / 3).sum()
    }
}

/// The draw call of mesh `bi`; `None` for meshes with no triangle.
fn gpu_batch(
    dev: &wgpu::Device,
    bi: usize,
    mesh: &lumel_scene::Mesh,
    material_count: usize,
) -> Result<Option<GpuBatch>> {
    let bad = |what: String| RenderError::InvalidScene(format!("mesh {bi} '{}': {what}", mesh.name));
    if mesh.material >= material_count {
        return Err(bad(format!("material {} does not exist", mesh.material)));
    }
    let n = mesh.positions.len();
    if let Some(&i) = mesh.indices.iter().find(|&&i| i as usize >= n) {
        return Err(bad(format!("index {i} is past its {n} vertices")));
    }
    if mesh.indices.len() < 3 {
        return Ok(None);
    }
    if mesh.normals.len() != n || mesh.uv0.len() != n || mesh.uv1.as_ref().is_some_and(|u| u.len() != n) {
        log::warn!(
            "mesh '{}': attribute arrays differ in length from positions; missing entries are zero",
            mesh.name
        );
    }
    let vertices: Vec<Vertex> = (0..n)
        .map(|i| Vertex {
            position: mesh.positions[i].to_array(),
            normal: mesh.normals.get(i).copied().unwrap_or(Vec3::Z).to_array(),
            uv0: mesh.uv0.get(i).copied().unwrap_or_default().to_array(),
            uv1: mesh.uv1.as_ref().and_then(|u| u.get(i)).copied().unwrap_or_default().to_array(),
            color: mesh.colors.as_ref().and_then(|c| c.get(i)).copied().unwrap_or(Vec4::ONE).to_array(),
            tangent: mesh.tangents.as_ref().and_then(|t| t.get(i)).copied().unwrap_or(Vec4::ZERO).to_array(),
        })
        .collect();
    let tri_count = mesh.indices.len() / 3;
    let indices = &mesh.indices[..tri_count * 3];
    let centroid = mesh.positions.iter().copied().sum::<Vec3>() / n.max(1) as f32;
    Ok(Some(GpuBatch {
        name: mesh.name.clone(),
        vertices: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(&vertices),
            usage: wgpu::BufferUsages::VERTEX,
        }),
        indices: dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some(&mesh.name),
            contents: bytemuck::cast_slice(indices),
            usage: wgpu::BufferUsages::INDEX,
        }),
        index_count: indices.len() as u32,
        material: mesh.material,
        centroid,
    }))
}

/// The sky's radiance averaged over the sphere (a map's rows weighted by their solid angle).
fn sky_radiance(scene: &Scene) -> Vec3 {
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

/// The probe of material `mi`: one that excludes a mesh of that material (the reflector's own),
/// else the one nearest the centre of its meshes.
fn nearest_probe(scene: &Scene, mi: usize, probes: &[GpuProbe]) -> Option<usize> {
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
