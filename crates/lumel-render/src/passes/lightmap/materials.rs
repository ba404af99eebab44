//! Materials on the GPU: per material a uniform and bind group 1 holding its base texture, its
//! G.L lightmap page and its layer textures (and a reflective material's probe), and the
//! pipeline its shader needs; and the scene's textures they read.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::passes::lightmap::interface::{
    LightmapFetch, MaterialUniform, ProbeUniform, FIRST_LAYER_BINDING, PROBE_BINDING,
};
use crate::passes::lightmap::material_shader::{self, LayerProgram, TextureSlot};
use crate::passes::lightmap::pages::{unlit_page, PageViews};
use crate::passes::lightmap::pipelines::{MaterialKey, MaterialPipelines};
use crate::passes::probe::filter::ProbeKit;
use crate::passes::probe::gpu_probe::{nearest_probe, GpuProbe};
use crate::texture::{solid_texture, upload_base_texture, Samplers};
use glam::Vec3;
use lumel_scene::{AlphaMode, LightmapFilter, Material, Scene, TextureRef, UvTransform};
use wgpu::util::DeviceExt;

/// A material on the GPU: its uniform, its bind groups 1 and its pipeline.
pub struct GpuMaterial {
    /// The material's name in the scene.
    pub name: String,
    /// Culling and blending.
    pub key: MaterialKey,
    /// Index into [`GpuScene::pipelines`](crate::gpu_scene::GpuScene::pipelines).
    pub pipeline: usize,
    /// The filter the lightmap page asks for.
    pub filter: LightmapFilter,
    /// Holds the [`MaterialUniform`] (layers switched off written with strength 0).
    pub uniform: wgpu::Buffer,
    /// What `uniform` holds with every layer on.
    pub uniform_data: MaterialUniform,
    /// Bit i set: layer i is written with strength 0 (see
    /// [`GpuScene::switch_layers`](crate::gpu_scene::GpuScene::switch_layers)).
    pub layers_off: u8,
    /// Bind group 1 with the page sampled nearest; one bind group per lightmap filter, so
    /// forcing a filter needs no rebuild.
    pub bind_nearest: wgpu::BindGroup,
    /// As `bind_nearest`, the page sampled bilinearly.
    pub bind_bilinear: wgpu::BindGroup,
    /// Index into [`GpuScene::probes`](crate::gpu_scene::GpuScene::probes) of the probe a
    /// reflective material reads.
    pub probe: Option<usize>,
    /// Reflective materials drawn into a probe: a black cube instead of the probe's.
    pub capture_bind: Option<wgpu::BindGroup>,
    /// The probe uniform of a reflective material, rewritten when its probe moves.
    pub probe_uniform: Option<(wgpu::Buffer, ProbeUniform)>,
}

impl GpuMaterial {
    /// The bind group for the page's own filter, or `force`'s.
    pub fn bind_group(&self, force: Option<LightmapFilter>) -> &wgpu::BindGroup {
        match force.unwrap_or(self.filter) {
            LightmapFilter::Nearest => &self.bind_nearest,
            LightmapFilter::Bilinear => &self.bind_bilinear,
        }
    }
}

/// Uploads the scene's textures (base, layer, mask and normal textures, sprite sheets), each
/// with its mip chain.
pub(crate) fn upload_textures(gpu: &Gpu, scene: &Scene) -> Result<Vec<wgpu::TextureView>> {
    scene.textures.iter().map(|t| Ok(upload_base_texture(gpu, t)?.create_view(&Default::default()))).collect()
}

/// What materials bind besides their own uniform: the scene's textures, pages and probes.
pub(crate) struct MaterialInputs<'a> {
    pub(crate) textures: &'a [wgpu::TextureView],
    pub(crate) pages: &'a [PageViews],
    pub(crate) probes: &'a [GpuProbe],
    pub(crate) probe_kit: Option<&'a ProbeKit>,
    pub(crate) samplers: &'a Samplers,
    pub(crate) view_layout: &'a wgpu::BindGroupLayout,
}

/// [`MaterialInputs`] with the device, the scene and the textures bound where a material has
/// none: a white base, an unlit page (E = π).
struct Shared<'a> {
    dev: &'a wgpu::Device,
    scene: &'a Scene,
    inputs: &'a MaterialInputs<'a>,
    white: wgpu::TextureView,
    unlit: wgpu::TextureView,
}

/// Uploads every material of `scene`, building the pipelines their shaders need into
/// `pipelines`.
pub(crate) fn upload_materials(
    gpu: &Gpu,
    scene: &Scene,
    inputs: &MaterialInputs<'_>,
    pipelines: &mut MaterialPipelines,
) -> Result<Vec<GpuMaterial>> {
    let shared = Shared {
        dev: &gpu.device,
        scene,
        inputs,
        white: solid_texture(gpu, "white", [255; 4]).create_view(&Default::default()),
        unlit: unlit_page(gpu),
    };
    let materials = scene.materials.iter().enumerate();
    materials.map(|(mi, m)| upload_material(&shared, pipelines, mi, m)).collect()
}

/// Material `mi`: its textures and page looked up, its stages compiled, its pipeline built.
fn upload_material(
    s: &Shared<'_>,
    pipelines: &mut MaterialPipelines,
    mi: usize,
    m: &Material,
) -> Result<GpuMaterial> {
    let (dev, inputs) = (s.dev, s.inputs);
    let bad = |what: String| RenderError::InvalidScene(format!("material {mi} '{}': {what}", m.name));
    let base = match &m.base_color_texture {
        Some(r) => Some((
            inputs
                .textures
                .get(r.texture)
                .ok_or_else(|| bad(format!("base texture {} does not exist", r.texture)))?,
            r,
        )),
        None => None,
    };
    let (page, intensity, filter) = match &m.lightmap {
        Some(r) => {
            let page = inputs
                .pages
                .get(r.page)
                .ok_or_else(|| bad(format!("lightmap page {} does not exist", r.page)))?;
            (Some(page), r.intensity * page.scale, s.scene.lightmaps[r.page].filter)
        }
        None => (None, 1.0, LightmapFilter::Nearest),
    };
    let fetch = page.map_or(LightmapFetch::Float, |p| p.fetch);
    let direction = page.and_then(|p| p.direction.as_ref());
    let probe = (m.reflectivity > 0.0).then(|| nearest_probe(s.scene, mi, inputs.probes)).flatten();
    let shadowmask = page.and_then(|p| p.shadowmask.as_ref());
    let program =
        material_shader::compile_with(m, direction.is_some(), probe.is_some(), fetch, shadowmask.is_some())
            .map_err(|e| bad(format!("layers: {e}")))?;
    let layer_views: Vec<&wgpu::TextureView> = program
        .textures
        .iter()
        .map(|slot| match *slot {
            TextureSlot::Scene(t) => {
                inputs.textures.get(t).ok_or_else(|| bad(format!("texture {t} does not exist")))
            }
            TextureSlot::LightmapDirection => Ok(direction.expect("compiled only with one")),
            TextureSlot::Shadowmask => Ok(shadowmask.expect("compiled only with one")),
            TextureSlot::LightmapAo => {
                page.and_then(|p| p.ao.as_ref()).ok_or_else(|| bad("lightmap AO texture missing".into()))
            }
        })
        .collect::<Result<_>>()?;
    let u = material_uniform(m, base.map(|(_, r)| r), page, intensity, &program);
    let uniform = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(&m.name),
        contents: bytemuck::bytes_of(&u),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    });
    let key = MaterialKey { double_sided: m.double_sided, blend: m.alpha_mode == AlphaMode::Blend };
    let reflective = program.reflective;
    let pipeline =
        pipelines.pipeline(dev, inputs.view_layout, &program.source, layer_views.len(), reflective, key);
    let layout = pipelines.layout(dev, layer_views.len(), reflective);
    let probe = probe.filter(|_| reflective);
    let probe_uniform = probe.map(|pi| probe_uniform(dev, m, &inputs.probes[pi]));
    let sources = BindSources {
        uniform: &uniform,
        base: base.map_or(&s.white, |(v, _)| v),
        lightmap: page.map_or(&s.unlit, |p| &p.view),
        layers: &layer_views,
        probe: match (probe, &probe_uniform, inputs.probe_kit) {
            (Some(pi), Some((buffer, _)), Some(kit)) => {
                Some((buffer, &inputs.probes[pi].cubes.specular_view, kit))
            }
            _ => None,
        },
    };
    let samplers = inputs.samplers;
    let bind = |lightmap_sampler: &wgpu::Sampler, black: bool| {
        bind_group(dev, layout, &m.name, &sources, &samplers.base, lightmap_sampler, black)
    };
    Ok(GpuMaterial {
        name: m.name.clone(),
        key,
        pipeline,
        filter,
        bind_nearest: bind(&samplers.lightmap_nearest, false),
        bind_bilinear: bind(&samplers.lightmap_bilinear, false),
        capture_bind: reflective.then(|| bind(samplers.lightmap(filter), true)),
        probe,
        uniform,
        uniform_data: u,
        layers_off: 0,
        probe_uniform,
    })
}

/// The uniform of material `m`: base texture reference `base`, its page read at `intensity`
/// (the material's multiplier × the page's own scale), the numbers of `program`'s stages.
fn material_uniform(
    m: &Material,
    base: Option<&TextureRef>,
    page: Option<&PageViews>,
    intensity: f32,
    program: &LayerProgram,
) -> MaterialUniform {
    let uv =
        base.map(|r| r.transform.matrix()).unwrap_or([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    MaterialUniform {
        base_factor: m.base_color.to_array(),
        uv_transform: uv.map(|c| [c[0], c[1], c[2], 0.0]),
        // w: the lightmap page, for the atlas view's false colour.
        emissive: m.emissive.extend(m.lightmap.map_or(-1.0, |r| r.page as f32)).to_array(),
        alpha_cutoff: match m.alpha_mode {
            AlphaMode::Mask(c) => c,
            _ => -1.0,
        },
        lightmap_intensity: intensity,
        base_uv_set: base.map(|r| r.tex_coord.min(1)).unwrap_or(0),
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
    }
}

/// The probe uniform of reflective material `m` reading `probe`, and its buffer.
fn probe_uniform(dev: &wgpu::Device, m: &Material, probe: &GpuProbe) -> (wgpu::Buffer, ProbeUniform) {
    let p = &probe.probe;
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
    (buffer, u)
}

/// What a material's bind group 1 holds, in binding order.
struct BindSources<'a> {
    uniform: &'a wgpu::Buffer,
    base: &'a wgpu::TextureView,
    lightmap: &'a wgpu::TextureView,
    layers: &'a [&'a wgpu::TextureView],
    /// A reflective material's probe: its uniform, its specular cube, the probes' kit.
    probe: Option<(&'a wgpu::Buffer, &'a wgpu::TextureView, &'a ProbeKit)>,
}

/// Bind group 1 of a material, its page read through `lightmap_sampler`; `black` binds the
/// kit's black cube instead of the probe's (a reflective material drawn into a probe).
fn bind_group(
    dev: &wgpu::Device,
    layout: &wgpu::BindGroupLayout,
    label: &str,
    s: &BindSources<'_>,
    base_sampler: &wgpu::Sampler,
    lightmap_sampler: &wgpu::Sampler,
    black: bool,
) -> wgpu::BindGroup {
    let mut entries = vec![
        wgpu::BindGroupEntry { binding: 0, resource: s.uniform.as_entire_binding() },
        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(s.base) },
        wgpu::BindGroupEntry { binding: 2, resource: wgpu::BindingResource::Sampler(base_sampler) },
        wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(s.lightmap) },
        wgpu::BindGroupEntry { binding: 4, resource: wgpu::BindingResource::Sampler(lightmap_sampler) },
    ];
    entries.extend(s.layers.iter().enumerate().map(|(k, v)| wgpu::BindGroupEntry {
        binding: FIRST_LAYER_BINDING + k as u32,
        resource: wgpu::BindingResource::TextureView(v),
    }));
    if let Some((buffer, cube, kit)) = s.probe {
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
    dev.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}
