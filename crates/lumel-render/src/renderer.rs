//! The renderer: a GPU context, the uploaded scene and the frame's passes. Created once,
//! renders any number of views; the offscreen API and the viewer both drive it.

use crate::error::{RenderError, Result};
use crate::frame::{Frame, FrameTargets, OutputTarget};
use crate::gpu_scene::GpuScene;
use crate::passes::lightmap::LightmapPass;
use crate::passes::probe::{CaptureSwitches, ProbeMode, ProbePass};
use crate::passes::tonemap::TonemapPass;
use crate::stats::{FrameStats, GpuTimer};
use crate::texture::Samplers;
use crate::view::{view_layout, GpuView, ViewUniform};
use crate::Gpu;
use lumel_scene::{Camera, LightmapFilter, Scene};
use std::time::Instant;

#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Linear multiplier on scene radiance before the tone map.
    pub exposure: f32,
    /// `false`: ignore lightmaps, E = π everywhere (unlit preview of base colours).
    pub lightmap: bool,
    /// Sample every lightmap page with this filter instead of the page's own.
    pub force_filter: Option<LightmapFilter>,
    /// Linear display colour (RGBA, after the tone map) where nothing is drawn.
    pub clear_color: [f32; 4],
    /// The baked AO channel as a multiplier of the lightmap, E·(1 − s·(1 − AO)): 0 off (the
    /// baked irradiance already holds the occlusion), 1 full, for a dirtier look.
    pub ao_strength: f32,
    /// Lights shaded per fragment on top of the lightmap (unshadowed; normal-mapped by Dot3):
    /// the first four point, spot or directional ones.
    pub dynamic_lights: Vec<lumel_scene::Light>,
    /// Scene time in seconds: poses the scene's moving meshes ([`lumel_scene::Motion`]) and
    /// scrolls animated normal maps.
    pub time: f32,
    /// `false`: reflective materials show no probe reflection (as with reflectivity 0).
    pub reflections: bool,
    /// `false`: the billboard pass draws nothing, and probes capture none.
    pub billboards: bool,
    /// `false`: normal maps are read but not applied (the geometric normal everywhere).
    pub normal_maps: bool,
    /// What the surfaces show: shaded, or a false-colour view of the atlas.
    pub surface_view: SurfaceView,
    /// Material layers switched off, as (material, layer) indices: each renders as if its
    /// strength were 0, i.e. as the stack without it.
    pub layers_off: Vec<(usize, usize)>,
}

/// False-colour views of the lightmap atlas; both keep the lightmap's shading.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum SurfaceView {
    #[default]
    Shaded,
    /// Each lightmap page (G.L batch) a distinct hue as the surface colour.
    Batches,
    /// Lightmap texels per metre, blue (sparse) to red (dense), relative to `density_ref`.
    TexelDensity { density_ref: u32 },
}

impl SurfaceView {
    fn code(self) -> (f32, f32) {
        match self {
            SurfaceView::Shaded => (0.0, 0.0),
            SurfaceView::Batches => (1.0, 0.0),
            SurfaceView::TexelDensity { density_ref } => (2.0, density_ref.max(1) as f32),
        }
    }
}

impl RenderOptions {
    /// The view uniform's `modes`: reflections on, surface view, its parameter, normal maps on.
    pub fn view_modes(&self) -> [f32; 4] {
        let (mode, param) = self.surface_view.code();
        let on = |b: bool| if b { 1.0 } else { 0.0 };
        [on(self.reflections), mode, param, on(self.normal_maps)]
    }

    /// The view uniform's switches (and the time in w).
    pub fn view_flags(&self) -> [f32; 4] {
        let time = if self.time.is_finite() { self.time } else { 0.0 };
        [if self.lightmap { 1.0 } else { 0.0 }, self.ao_strength.clamp(0.0, 1.0), 0.0, time]
    }
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            exposure: 1.0,
            lightmap: true,
            force_filter: None,
            clear_color: [0.0, 0.0, 0.0, 1.0],
            ao_strength: 0.0,
            dynamic_lights: Vec::new(),
            time: 0.0,
            reflections: true,
            billboards: true,
            normal_maps: true,
            surface_view: SurfaceView::Shaded,
            layers_off: Vec::new(),
        }
    }
}

pub struct Renderer {
    gpu: Gpu,
    view_layout: wgpu::BindGroupLayout,
    samplers: Samplers,
    scene: GpuScene,
    view: GpuView,
    frame: Frame,
    pub(crate) targets: Option<FrameTargets>,
    timer: Option<GpuTimer>,
    pub(crate) offscreen: Option<crate::offscreen::OffscreenTarget>,
    /// Moving meshes: (batch, motion, pose at t = 0).
    motions: Vec<(usize, lumel_scene::Motion, lumel_scene::Mesh)>,
    /// The time the moving meshes are posed at.
    posed_at: f32,
    /// Probe positions at t = 0.
    probes_at_rest: Vec<glam::Vec3>,
    /// The switches static probes were last captured with (at upload: the defaults).
    static_switches: CaptureSwitches,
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

    /// A renderer on an existing device (e.g. one that can present to a window).
    pub fn with_gpu(gpu: Gpu, scene: &Scene) -> Result<Self> {
        let view_layout = view_layout(&gpu.device);
        let samplers = Samplers::new(&gpu.device);
        let motions = moving_batches(scene);
        let (scene, view, frame) = gpu.checked("renderer setup", || -> Result<_> {
            let scene = GpuScene::upload(&gpu, scene, &view_layout, &samplers)?;
            let view = GpuView::new(&gpu.device, &view_layout);
            let frame = Frame::new(vec![
                Box::new(ProbePass),
                Box::new(LightmapPass::new()),
                Box::new(crate::passes::billboard::BillboardPass::default()),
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
            scene,
            view,
            frame,
            targets: None,
            timer,
            offscreen: None,
        })
    }

    pub fn gpu(&self) -> &Gpu {
        &self.gpu
    }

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
        let gpu = &self.gpu;
        self.scene =
            gpu.checked("scene upload", || GpuScene::upload(gpu, scene, &self.view_layout, &self.samplers))??;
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
        let mut view = ViewUniform::new(camera, aspect, opts.view_flags(), &opts.dynamic_lights);
        view.modes = opts.view_modes();
        self.view.update(&self.gpu.queue, &view);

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
