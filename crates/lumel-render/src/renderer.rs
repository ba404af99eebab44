//! The renderer: a GPU context, the uploaded scene and the frame's passes. Created once,
//! renders any number of views; the offscreen API and the viewer both drive it.

use crate::context::Gpu;
use crate::error::{RenderError, Result};
use crate::frame::Frame;
use crate::gpu_scene::GpuScene;
use crate::hdr_image::HdrImage;
use crate::options::RenderOptions;
use crate::passes::billboard::BillboardPass;
use crate::passes::light_probes::LightProbePass;
use crate::passes::lightmap::LightmapPass;
use crate::passes::probe::capture::CaptureSwitches;
use crate::passes::probe::filter::ProbeCube;
use crate::passes::probe::gpu_probe::ProbeMode;
use crate::passes::probe::ProbePass;
use crate::passes::shadow::{light_layers, ShadowPass};
use crate::passes::tonemap::TonemapPass;
use crate::readback::OffscreenTarget;
use crate::stats::{FrameStats, GpuTimer};
use crate::targets::{FrameTargets, OutputTarget};
use crate::texture::Samplers;
use crate::view::{view_layout, GpuView, ViewUniform};
use lumel_scene::{Camera, Scene};
use std::sync::atomic::Ordering;
use std::time::Instant;

/// A GPU context, an uploaded scene and the frame's passes (probes → lightmap → light probe
/// view → billboards → tone map), with the targets of the last view size.
pub struct Renderer {
    gpu: Gpu,
    view_layout: wgpu::BindGroupLayout,
    samplers: Samplers,
    scene: GpuScene,
    view: GpuView,
    frame: Frame,
    pub(crate) targets: Option<FrameTargets>,
    timer: Option<GpuTimer>,
    pub(crate) offscreen: Option<OffscreenTarget>,
    /// Moving meshes: (batch, motion, pose at t = 0).
    motions: Vec<(usize, lumel_scene::Motion, lumel_scene::Mesh)>,
    /// The time the moving meshes are posed at.
    posed_at: f32,
    /// Probe positions at t = 0.
    probes_at_rest: Vec<glam::Vec3>,
    /// The switches static probes were last captured with (at upload: the defaults).
    static_switches: CaptureSwitches,
    /// The scene's runtime lights of mixed lighting, drawn per fragment with the shadowmask.
    runtime_lights: Vec<lumel_scene::Light>,
}

/// Uploads `scene` and captures its probes once, with the default switches (static probes keep
/// that capture until a switch they see changes).
fn upload(
    gpu: &Gpu,
    scene: &Scene,
    view_layout: &wgpu::BindGroupLayout,
    samplers: &Samplers,
) -> Result<GpuScene> {
    let scene = GpuScene::upload(gpu, scene, view_layout, samplers)?;
    scene.capture_all_probes(gpu);
    Ok(scene)
}

/// Depth offset (of a shadow map's 0..1 depth: clip depth, or distance / far) below which a
/// receiver counts as lit.
const SHADOW_BIAS: f32 = 0.002;

/// The scene as it is drawn, when that is not the scene itself: a file's objects merged per
/// material ([`lumel_scene::merge_batches`]).
fn drawn(scene: &Scene) -> Option<Scene> {
    let meshes = lumel_scene::merge_batches(scene);
    (meshes.len() < scene.meshes.len()).then(|| Scene { meshes, ..scene.clone() })
}

/// The scene's runtime lights of mixed lighting ([`lumel_scene::Light::runtime`]).
fn runtime_lights(scene: &Scene) -> Vec<lumel_scene::Light> {
    scene.lights.iter().filter(|l| l.runtime.is_some()).cloned().collect()
}

/// The scene's moving meshes by batch (batches are the meshes with triangles, in order).
fn moving_batches(scene: &Scene) -> Vec<(usize, lumel_scene::Motion, lumel_scene::Mesh)> {
    let batches = scene.meshes.iter().filter(|m| m.indices.len() >= 3);
    batches
        .enumerate()
        .filter_map(|(b, m)| scene.motion_of(&m.name).map(|motion| (b, motion.clone(), m.clone())))
        .collect()
}

impl Renderer {
    /// A headless renderer (own device) with `scene` uploaded.
    pub fn new(scene: &Scene) -> Result<Self> {
        Self::with_gpu(Gpu::headless()?, scene)
    }

    /// A renderer on an existing device (e.g. one that can present to a window). The still
    /// meshes of one material are drawn as one batch ([`lumel_scene::merge_batches`]), so a
    /// file that keeps its objects apart draws in as few calls as the bake's batches.
    pub fn with_gpu(gpu: Gpu, scene: &Scene) -> Result<Self> {
        let merged = drawn(scene);
        let scene = merged.as_ref().unwrap_or(scene);
        let view_layout = view_layout(&gpu.device);
        let samplers = Samplers::new(&gpu.device);
        let motions = moving_batches(scene);
        let runtime_lights = runtime_lights(scene);
        let (scene, view, frame) = gpu.checked("renderer setup", || -> Result<_> {
            let scene = upload(&gpu, scene, &view_layout, &samplers)?;
            let view = GpuView::new(&gpu.device, &view_layout, (&scene.shadow, &scene.light_probes));
            let frame = Frame::new(vec![
                Box::new(ShadowPass),
                Box::new(ProbePass),
                Box::new(LightmapPass::new()),
                Box::new(LightProbePass::new(&gpu.device, &view_layout)),
                Box::new(BillboardPass::default()),
                Box::new(TonemapPass::new(&gpu)),
            ])?;
            Ok((scene, view, frame))
        })??;
        let timer = GpuTimer::new(&gpu);
        Ok(Self {
            gpu,
            view_layout,
            samplers,
            motions,
            posed_at: 0.0,
            probes_at_rest: scene.probes.iter().map(|p| p.probe.position).collect(),
            static_switches: CaptureSwitches::of(&RenderOptions::default()),
            runtime_lights,
            scene,
            view,
            frame,
            targets: None,
            timer,
            offscreen: None,
        })
    }

    /// The device it renders with.
    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

    /// The uploaded scene.
    pub fn scene(&self) -> &GpuScene {
        &self.scene
    }

    /// Layout of bind group 0 (view), for passes that draw the scene with its pipelines
    /// ([`GpuScene::pipelines`]; bind group 1 is each material's own).
    pub fn view_layout(&self) -> &wgpu::BindGroupLayout {
        &self.view_layout
    }

    /// The frame's passes, to insert new ones.
    pub fn frame_mut(&mut self) -> &mut Frame {
        &mut self.frame
    }

    /// Replaces the uploaded scene (e.g. after a re-bake).
    pub fn set_scene(&mut self, scene: &Scene) -> Result<()> {
        let merged = drawn(scene);
        let scene = merged.as_ref().unwrap_or(scene);
        self.runtime_lights = runtime_lights(scene);
        let gpu = &self.gpu;
        self.scene =
            gpu.checked("scene upload", || upload(gpu, scene, &self.view_layout, &self.samplers))??;
        // The view binds the new scene's shadow map.
        self.view =
            GpuView::new(&self.gpu.device, &self.view_layout, (&self.scene.shadow, &self.scene.light_probes));
        self.motions = moving_batches(scene);
        self.posed_at = 0.0;
        self.probes_at_rest = self.scene.probes.iter().map(|p| p.probe.position).collect();
        self.static_switches = CaptureSwitches::of(&RenderOptions::default());
        Ok(())
    }

    /// Captures the static probes again when a switch they see changed (at time 0, as at
    /// upload), so a switch reads the same in a reflection as in the view. Dynamic lights are
    /// such a switch: moving one every frame captures the static probes every frame.
    fn follow_switches(&mut self, opts: &RenderOptions) -> Result<()> {
        let switches = CaptureSwitches::of(opts);
        if switches == self.static_switches {
            return Ok(());
        }
        let at_rest = RenderOptions { time: 0.0, ..opts.clone() };
        for i in 0..self.scene.probes.len() {
            if self.scene.probes[i].probe.mode == ProbeMode::Static {
                let (gpu, scene) = (&self.gpu, &self.scene);
                gpu.checked("probe capture", || scene.recapture_probe(gpu, i, &at_rest))?;
            }
        }
        self.static_switches = switches;
        Ok(())
    }

    /// Replaces batch `batch`'s geometry (see [`GpuScene::update_batch`]).
    pub fn update_mesh(&mut self, batch: usize, mesh: &lumel_scene::Mesh) -> Result<()> {
        self.scene.update_batch(&self.gpu, batch, mesh)
    }

    /// Poses the moving meshes at time `t` (their probes follow; see [`GpuScene::update_batch`]).
    fn pose(&mut self, t: f32) -> Result<()> {
        if t == self.posed_at || !t.is_finite() {
            return Ok(());
        }
        for (b, motion, rest) in &self.motions {
            self.scene.update_batch(&self.gpu, *b, &motion.apply(rest, t))?;
            // Exactly where the motion takes the probe's pose at t = 0.
            for (pi, at_rest) in self.probes_at_rest.iter().enumerate() {
                if self.scene.probes[pi].probe.exclude == Some(*b)
                    && self.scene.probes[pi].probe.mode != ProbeMode::Static
                {
                    self.scene.move_probe(&self.gpu, pi, motion.transform(t).transform_point3(*at_rest));
                }
            }
        }
        self.posed_at = t;
        Ok(())
    }

    /// Brings the scene to `opts.time` at once: moving meshes posed, every dynamic and on-change
    /// probe captured whole (a one-off render does not wait for time slices to come round).
    pub fn settle(&mut self, opts: &RenderOptions) -> Result<()> {
        self.pose(opts.time)?;
        for i in 0..self.scene.probes.len() {
            if self.scene.probes[i].probe.mode != ProbeMode::Static {
                let (gpu, scene) = (&self.gpu, &self.scene);
                gpu.checked("probe capture", || scene.recapture_probe(gpu, i, opts))?;
            }
        }
        Ok(())
    }

    /// Reads back face `face` (0..6, +X −X +Y −Y +Z −Z) of probe `probe`'s `cube` at `mip`.
    pub fn read_probe_face(&self, probe: usize, cube: ProbeCube, face: u32, mip: u32) -> Result<HdrImage> {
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

    /// Renders `camera`'s view into `output` and submits.
    pub fn render_to(
        &mut self,
        camera: &Camera,
        output: &OutputTarget<'_>,
        width: u32,
        height: u32,
        opts: &RenderOptions,
    ) -> Result<FrameStats> {
        self.render_with(camera, output, width, height, opts, |_| {})
    }

    /// As [`render_to`](Self::render_to), with `after` recording more work (e.g. a readback
    /// copy) into the same command buffer.
    pub fn render_with(
        &mut self,
        camera: &Camera,
        output: &OutputTarget<'_>,
        width: u32,
        height: u32,
        opts: &RenderOptions,
        after: impl FnOnce(&mut wgpu::CommandEncoder),
    ) -> Result<FrameStats> {
        let max = self.gpu.device.limits().max_texture_dimension_2d;
        if width == 0 || height == 0 || width > max || height > max {
            return Err(RenderError::BadSize { width, height, max });
        }
        let start = Instant::now();
        self.pose(opts.time)?;
        self.scene.switch_layers(&self.gpu.queue, &opts.layers_off);
        self.follow_switches(opts)?;
        if self.targets.as_ref().is_none_or(|t| (t.width, t.height) != (width, height)) {
            self.targets = Some(FrameTargets::new(&self.gpu.device, width, height));
        }
        let targets = self.targets.as_ref().expect("just created");
        let aspect = width as f32 / height as f32;
        // The scene's runtime lights (mixed lighting) first, then the view's own.
        let runtime = self.runtime_lights.iter().filter(|_| opts.runtime_lights);
        let lights: Vec<lumel_scene::Light> = runtime.chain(&opts.dynamic_lights).cloned().collect();
        let mut view = ViewUniform::new(camera, aspect, opts.view_flags(), &lights);
        // With something moving, each runtime light casts the shadows of what moves.
        let shadow = &self.scene.shadow;
        let mut layers = Vec::new();
        for slot in shadow.slots.iter().filter(|_| opts.runtime_lights) {
            let (centre, radius) = self.scene.bounds;
            let light = &self.runtime_lights[slot.light];
            for (k, layer) in light_layers(light, centre, radius).into_iter().enumerate().take(slot.faces) {
                view.shadow_layers[slot.layer + k] = layer;
                layers.push(layer);
            }
            view.lights[slot.light].params[2] = slot.layer as f32;
            view.lights[slot.light].params[3] = slot.faces as f32;
        }
        view.shadow[0] = SHADOW_BIAS;
        shadow.set_layers(&self.gpu.queue, (!layers.is_empty()).then_some(layers.as_slice()));
        view.modes = opts.view_modes();
        self.view.update(&self.gpu.queue, &view);
        self.scene.light_probes.set_switches(&self.gpu.queue, opts.light_probes, opts.show_light_probes);

        let gpu = &self.gpu;
        let (frame, scene, view, timer) = (&mut self.frame, &self.scene, &self.view, self.timer.as_ref());
        let mut stats = gpu.checked("frame", || -> Result<FrameStats> {
            let mut encoder =
                gpu.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
            let stats = frame.record(gpu, scene, camera, view, opts, targets, output, timer, &mut encoder)?;
            if let Some(t) = timer {
                t.resolve(&mut encoder);
            }
            after(&mut encoder);
            gpu.queue.submit([encoder.finish()]);
            Ok(stats)
        })??;
        stats.cpu_ms = start.elapsed().as_secs_f64() * 1e3;
        stats.gpu_ms = timer.and_then(|t| t.read(gpu));
        Ok(stats)
    }
}
