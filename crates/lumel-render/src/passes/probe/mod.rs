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
//! front faces ([`MaterialPipelines::mirrored`](crate::passes::lightmap::pipelines::MaterialPipelines)).
//!
//! Each capture is filtered into a GGX-prefiltered cube ([`crate::passes::probe::filter`]); a
//! reflection reads its mip roughness × last mip.

pub mod filter;

use crate::error::Result;
use crate::frame::{Pass, PassContext, Slot, DEPTH_FORMAT};
use crate::gpu_scene::GpuScene;
use crate::passes::probe::filter::{ProbeCube, ProbeCubes, ProbeKit};
use crate::view::{GpuView, ViewUniform};
use crate::Gpu;
use glam::{Mat4, Vec2, Vec3, Vec4};
use lumel_scene::{Camera, Light};
use std::sync::atomic::{AtomicBool, AtomicU32, Ordering};
const ZNEAR: f32 = 0.02;
const ZFAR: f32 = 1000.0;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ProbeMode {
    /// Rendered once, at scene upload.
    Static,
    /// Re-rendered by [`ProbePass`], `faces_per_frame` faces (1..=6) a frame.
    Dynamic { faces_per_frame: u32 },
    /// Re-rendered whole by [`ProbePass`] in the frame after a change
    /// ([`crate::Renderer::update_mesh`] or [`crate::Renderer::mark_probes_changed`]).
    OnChange,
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

/// The direction of texel coordinates `st` ∈ [0, 1]² (t down the rows) on face `face`: the
/// Vulkan face selection table inverted (unnormalised).
pub fn cube_direction(face: u32, st: Vec2) -> Vec3 {
    let (sc, tc) = (2.0 * st.x - 1.0, 2.0 * st.y - 1.0);
    match face {
        0 => Vec3::new(1.0, -tc, -sc),
        1 => Vec3::new(-1.0, -tc, sc),
        2 => Vec3::new(sc, 1.0, tc),
        3 => Vec3::new(sc, -1.0, -tc),
        4 => Vec3::new(sc, -tc, 1.0),
        _ => Vec3::new(-sc, -tc, -1.0),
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

/// A probe's GPU side: its cubes, depth buffer and six face views.
pub struct GpuProbe {
    pub probe: ReflectionProbe,
    pub cubes: ProbeCubes,
    depth: wgpu::Texture,
    depth_view: wgpu::TextureView,
    /// znear, zfar of the faces, for billboards' soft edges.
    clip: wgpu::Buffer,
    faces: Vec<GpuView>,
    /// The face a time-sliced dynamic probe draws next.
    next_face: AtomicU32,
    /// An on-change probe's scene changed since its last capture.
    pub(crate) changed: AtomicBool,
}

impl GpuProbe {
    pub fn new(
        device: &wgpu::Device,
        kit: &ProbeKit,
        view_layout: &wgpu::BindGroupLayout,
        probe: ReflectionProbe,
    ) -> Self {
        let size = probe.size;
        let depth = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("probe depth"),
            size: crate::texture::extent(size, size),
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::TEXTURE_BINDING,
            view_formats: &[],
        });
        let clip = wgpu::util::DeviceExt::create_buffer_init(
            device,
            &wgpu::util::BufferInitDescriptor {
                label: Some("probe clip"),
                contents: bytemuck::cast_slice(&[ZNEAR, ZFAR, 0.0, 0.0]),
                usage: wgpu::BufferUsages::UNIFORM,
            },
        );
        Self {
            cubes: ProbeCubes::new(device, kit, size),
            depth_view: depth.create_view(&Default::default()),
            depth,
            clip,
            faces: (0..6).map(|_| GpuView::new(device, view_layout)).collect(),
            next_face: AtomicU32::new(0),
            changed: AtomicBool::new(false),
            probe,
        }
    }
}

/// The view's switches that change what a probe captures: lightmap, AO strength, dynamic
/// lights, normal maps, billboards and material layers. Reflections need none (reflective
/// materials show a black cube inside captures), nor the false-colour surface views (probes
/// show the shaded scene).
#[derive(Clone, Debug, PartialEq)]
pub struct CaptureSwitches {
    lightmap: bool,
    ao_strength: f32,
    dynamic_lights: Vec<Light>,
    normal_maps: bool,
    billboards: bool,
    layers_off: Vec<(usize, usize)>,
}

impl CaptureSwitches {
    pub fn of(opts: &crate::RenderOptions) -> Self {
        let mut layers_off = opts.layers_off.clone();
        layers_off.sort_unstable();
        layers_off.dedup();
        Self {
            lightmap: opts.lightmap,
            ao_strength: opts.ao_strength,
            dynamic_lights: opts.dynamic_lights.clone(),
            normal_maps: opts.normal_maps,
            billboards: opts.billboards,
            layers_off,
        }
    }
}

impl GpuScene {
    /// Records the capture of `faces` of probe `i` and their filtering, with the view switches
    /// of `opts` that [`CaptureSwitches`] names (material layers as last written by
    /// [`GpuScene::switch_layers`]) and its time.
    pub fn capture_probe(
        &self,
        gpu: &Gpu,
        i: usize,
        faces: &[u32],
        opts: &crate::RenderOptions,
        encoder: &mut wgpu::CommandEncoder,
        mut timestamps: Option<wgpu::RenderPassTimestampWrites<'_>>,
    ) {
        let Some(p) = self.probes.get(i) else { return };
        let dummy = Camera::look_at("probe", p.probe.position, p.probe.position + Vec3::X, 1.0);
        let l = self.sky_radiance.as_dvec3();
        let sky = wgpu::Color { r: l.x, g: l.y, b: l.z, a: 1.0 };
        for &face in faces.iter().filter(|&&f| f < 6) {
            let mut u = ViewUniform::new(&dummy, 1.0, opts.view_flags(), &opts.dynamic_lights);
            u.modes[3] = if opts.normal_maps { 1.0 } else { 0.0 };
            u.view_proj = face_view_proj(face, p.probe.position).to_cols_array_2d();
            let view = &p.faces[face as usize];
            view.update(&gpu.queue, &u);
            let mut rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("probe face"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: p.cubes.capture_target(face),
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(sky), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &p.depth_view,
                    depth_ops: Some(wgpu::Operations {
                        load: wgpu::LoadOp::Clear(1.0),
                        // Kept for the billboards drawn next.
                        store: wgpu::StoreOp::Store,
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
            drop(rp);
            // Billboards, sorted back to front from the probe.
            if let Some(kit) = self.billboard_kit.as_ref().filter(|_| opts.billboards) {
                let depth = kit.depth_bind(&gpu.device, &p.depth, &p.clip);
                let order = crate::passes::billboard::sets_back_to_front(self, p.probe.position);
                let target = p.cubes.capture_target(face);
                let load = wgpu::LoadOp::Load;
                crate::passes::billboard::draw_sets(
                    self,
                    &order,
                    encoder,
                    target,
                    load,
                    &view.bind_group,
                    &depth,
                    None,
                );
            }
        }
        let Some(kit) = &self.probe_kit else { return };
        let faces: Vec<u32> = faces.iter().copied().filter(|&f| f < 6).collect();
        p.cubes.filter(kit, &faces, encoder);
    }
}

/// Re-renders the scene's dynamic probes before the lightmap pass: `faces_per_frame` faces of
/// each a frame, round robin, and on-change probes whole after a change; then their filters.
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
            let faces: Vec<u32> = match p.probe.mode {
                ProbeMode::Static => continue,
                ProbeMode::OnChange if !p.changed.swap(false, Ordering::Relaxed) => continue,
                ProbeMode::OnChange => (0..6).collect(),
                ProbeMode::Dynamic { faces_per_frame } => {
                    let start = p.next_face.load(Ordering::Relaxed);
                    let faces: Vec<u32> = (0..faces_per_frame.clamp(1, 6)).map(|k| (start + k) % 6).collect();
                    p.next_face.store((start + faces.len() as u32) % 6, Ordering::Relaxed);
                    faces
                }
            };
            let ts = ctx.timestamp_writes();
            scene.capture_probe(ctx.gpu, i, &faces, ctx.opts, encoder, ts);
            ctx.stats.draw_calls += (faces.len() * scene.batches.len()) as u32;
        }
        Ok(())
    }
}

impl crate::Renderer {
    /// Reads back face `face` (0..6, +X −X +Y −Y +Z −Z) of probe `probe`'s `cube` at `mip`.
    pub fn read_probe_face(
        &self,
        probe: usize,
        cube: ProbeCube,
        face: u32,
        mip: u32,
    ) -> Result<crate::HdrImage> {
        use crate::RenderError;
        let scene = self.scene();
        let p = scene.probes.get(probe).ok_or_else(|| RenderError::Readback("no such probe".into()))?;
        let kit = scene.probe_kit.as_ref().ok_or_else(|| RenderError::Readback("no probes".into()))?;
        p.cubes.read_face(self.gpu(), kit, cube, face, mip)
    }

    /// Tells on-change probes that the scene changed (e.g. a light moved): they re-render
    /// next frame.
    pub fn mark_probes_changed(&self) {
        for p in &self.scene().probes {
            p.changed.store(true, Ordering::Relaxed);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn face_matrices_follow_the_vulkan_table() {
        let dir = |f: u32, s: f32, t: f32| cube_direction(f, Vec2::new(s, t));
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
