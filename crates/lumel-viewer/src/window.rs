//! Windowed viewer (winit 0.30): fly and orbit cameras, the scene's cameras, an egui overlay
//! with pass toggles and atlas views ([`crate::panel`]), screenshots, scene time
//! (moving meshes, animated normal maps; `Space` pauses it).
//! Uses the same [`Renderer`] and passes as the offscreen path. Screenshots never show the
//! overlay: a scripted run's last frame is read back from the swapchain before the overlay
//! pass, `P` renders the view offscreen.

use crate::capture::SwapchainCapture;
use crate::fly_camera::{FlyCamera, MoveInput};
use crate::orbit_camera::OrbitCamera;
use crate::overlay::Overlay;
use crate::panel::{panel, Controls};
use lumel_render::FrameStats;
use lumel_render::OutputTarget;
use lumel_render::{Gpu, RenderOptions, Renderer, SurfaceView};
use lumel_render::{RenderError, Result};
use lumel_scene::{Camera, LightmapFilter, Scene};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

/// How the viewer starts.
#[derive(Clone, Debug)]
pub struct ViewerOptions {
    /// The render switches it starts with (the panel edits them).
    pub render: RenderOptions,
    /// Window width, pixels.
    pub width: u32,
    /// Window height, pixels.
    pub height: u32,
    /// Where `P` writes screenshots.
    pub screenshot_dir: PathBuf,
    /// Quit by itself after this many frames (smoke tests).
    pub exit_after_frames: Option<u32>,
    /// Save the last frame here when quitting by `exit_after_frames` (the swapchain image
    /// before the overlay; rendered offscreen where the swapchain cannot be read).
    pub screenshot_on_exit: Option<PathBuf>,
    /// Show the egui overlay (`Tab` toggles it).
    pub overlay: bool,
    /// Start at this scene camera (else the first, else the default view).
    pub camera: Option<usize>,
    /// Lighting presets to switch between (a manifest's `[[presets]]`).
    pub presets: Option<crate::Presets>,
}

impl Default for ViewerOptions {
    fn default() -> Self {
        Self {
            render: RenderOptions::default(),
            width: 1280,
            height: 720,
            screenshot_dir: PathBuf::from("."),
            exit_after_frames: None,
            screenshot_on_exit: None,
            overlay: true,
            camera: None,
            presets: None,
        }
    }
}

/// Opens a window on `scene` and runs until it is closed. Without a display this returns
/// [`RenderError::NoDisplay`].
pub fn run_viewer(scene: Scene, opts: ViewerOptions) -> Result<()> {
    let mut builder = EventLoop::builder();
    // Lets tests and tools call this from a non-main thread on Linux.
    #[cfg(target_os = "linux")]
    winit::platform::x11::EventLoopBuilderExtX11::with_any_thread(&mut builder, true);
    let event_loop = builder.build().map_err(|e| RenderError::NoDisplay(e.to_string()))?;
    let mut app = App { scene, opts, state: None, error: None };
    event_loop.run_app(&mut app).map_err(|e| RenderError::Window(e.to_string()))?;
    app.error.map_or(Ok(()), Err)
}

struct App {
    scene: Scene,
    opts: ViewerOptions,
    state: Option<State>,
    error: Option<RenderError>,
}

struct State {
    window: Arc<Window>,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    renderer: Renderer,
    camera: FlyCamera,
    orbit: OrbitCamera,
    overlay: Option<Overlay>,
    controls: Controls,
    /// Scene size (bounds diagonal, metres).
    size_m: f32,
    input: MoveInput,
    dragging: bool,
    cursor: Option<(f64, f64)>,
    last_frame: Instant,
    title_at: Instant,
    frames_since_title: u32,
    frames: u32,
    screenshots: u32,
    last_stats: FrameStats,
    /// The last frame's swapchain image, when it was asked for and could be read.
    captured: Option<image::RgbaImage>,
}

impl App {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: RenderError) {
        log::error!("viewer: {e}");
        self.error.get_or_insert(e);
        event_loop.exit();
    }

    fn init(&mut self, event_loop: &ActiveEventLoop) -> Result<State> {
        let attrs = Window::default_attributes()
            .with_title(format!("lumel — {}", self.scene.name))
            .with_inner_size(winit::dpi::PhysicalSize::new(self.opts.width, self.opts.height));
        let window =
            Arc::new(event_loop.create_window(attrs).map_err(|e| RenderError::Window(e.to_string()))?);
        let instance = Gpu::instance(Some(Box::new(event_loop.owned_display_handle())));
        let surface =
            instance.create_surface(window.clone()).map_err(|e| RenderError::Surface(e.to_string()))?;
        let gpu = Gpu::new(instance, Some(&surface))?;
        let caps = surface.get_capabilities(&gpu.adapter);
        // An sRGB swapchain lets the hardware encode; otherwise the tone map pass does.
        let format = caps
            .formats
            .iter()
            .copied()
            .find(|f| f.is_srgb())
            .or_else(|| caps.formats.first().copied())
            .ok_or_else(|| {
                RenderError::Surface(format!("adapter '{}' cannot present to this window", gpu.info.name))
            })?;
        let size = window.inner_size();
        let mut config = surface
            .get_default_config(&gpu.adapter, size.width.max(1), size.height.max(1))
            .ok_or_else(|| RenderError::Surface("surface unsupported by the adapter".into()))?;
        config.format = format;
        // Lets scripted runs read back what the window shows.
        if caps.usages.contains(wgpu::TextureUsages::COPY_SRC) {
            config.usage |= wgpu::TextureUsages::COPY_SRC;
        }
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::with_gpu(gpu, &self.scene)?;
        log::info!("viewer: presenting {format:?} via {}", renderer.gpu().adapter_summary());

        let pick = self.opts.camera.unwrap_or(0);
        let start = self.scene.cameras.get(pick).cloned().unwrap_or_else(|| self.scene.default_camera());
        let size_m = self.scene.bounds().map_or(2.0, |(lo, hi)| (hi - lo).length());
        let camera = FlyCamera::from_camera(&start, size_m);
        let overlay = self.opts.overlay.then(|| Overlay::new(&window, &renderer.gpu().device, format));
        let mut controls = Controls::new(&self.scene, &self.opts.render);
        controls.presets = self.opts.presets.take().map(crate::presets::PresetSwitch::new);
        controls.camera = pick.min(self.scene.cameras.len().saturating_sub(1));
        let now = Instant::now();
        Ok(State {
            window,
            surface,
            config,
            renderer,
            orbit: OrbitCamera::from_fly(&camera, orbit_distance(&self.scene, &camera, size_m)),
            camera,
            overlay,
            controls,
            size_m,
            input: MoveInput::default(),
            dragging: false,
            cursor: None,
            last_frame: now,
            title_at: now,
            frames_since_title: 0,
            frames: 0,
            screenshots: 0,
            last_stats: FrameStats::default(),
            captured: None,
        })
    }
}

impl State {
    /// Draws a frame; `step` fixes the scene-time step (scripted runs), else real time. With
    /// `capture`, reads the frame back into `captured` before the overlay is drawn on it.
    fn redraw(
        &mut self,
        opts: &mut RenderOptions,
        step: Option<f32>,
        scene: &Scene,
        capture: bool,
    ) -> Result<()> {
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32().min(0.1);
        self.last_frame = now;
        if self.controls.orbit {
            self.orbit.update(&self.input, dt);
        } else {
            self.camera.update(&self.input, dt);
        }
        if !self.controls.paused {
            opts.time += step.unwrap_or(dt);
        }

        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.renderer.gpu().device, &self.config);
                return Ok(());
            }
            wgpu::CurrentSurfaceTexture::Timeout | wgpu::CurrentSurfaceTexture::Occluded => return Ok(()),
            wgpu::CurrentSurfaceTexture::Validation => {
                return Err(RenderError::Surface("validation error acquiring the swapchain image".into()))
            }
        };
        let view = frame.texture.create_view(&Default::default());
        let output = OutputTarget { view: &view, format: self.config.format };
        let cam = self.view_camera();
        let (w, h) = (self.config.width, self.config.height);
        let copy_src = self.config.usage.contains(wgpu::TextureUsages::COPY_SRC);
        let cap = (capture && copy_src)
            .then(|| SwapchainCapture::new(&self.renderer.gpu().device, w, h, self.config.format))
            .flatten();
        self.last_stats = self.renderer.render_with(&cam, &output, w, h, opts, |encoder| {
            if let Some(c) = &cap {
                c.record(encoder, &frame.texture);
            }
        })?;
        if let Some(c) = &cap {
            self.captured = Some(c.read(self.renderer.gpu())?);
        }
        if let Some(overlay) = self.overlay.as_mut() {
            let (c, stats) = (&mut self.controls, &self.last_stats);
            let gpu = self.renderer.gpu();
            let size = [self.config.width, self.config.height];
            let (orbit, camera) = (c.orbit, c.camera);
            overlay.draw(&self.window, &gpu.device, &gpu.queue, &view, size, |ui| {
                panel(ui, opts, c, stats, scene)
            });
            let (new_orbit, new_camera) = (c.orbit, c.camera);
            if new_orbit != orbit {
                self.set_orbit(new_orbit);
            }
            if new_camera != camera {
                self.jump_to(new_camera, &scene.cameras);
            }
        }
        self.window.pre_present_notify();
        self.renderer.gpu().queue.present(frame);
        self.frames += 1;
        self.frames_since_title += 1;

        let since = now - self.title_at;
        if since >= Duration::from_millis(500) {
            let fps = self.frames_since_title as f64 / since.as_secs_f64();
            self.controls.fps = fps;
            let s = &self.last_stats;
            let filter = match opts.force_filter {
                Some(f) => format!("{f:?}"),
                None => "page filter".into(),
            };
            let gpu = s.gpu_ms.map_or(String::new(), |g| format!(", GPU {g:.2} ms"));
            self.window.set_title(&format!(
                "lumel — {fps:.0} fps, {} draws, {} triangles{gpu} — lightmap {} ({filter})",
                s.draw_calls,
                s.triangles,
                if opts.lightmap { "on" } else { "off" },
            ));
            self.title_at = now;
            self.frames_since_title = 0;
        }
        Ok(())
    }

    fn view_camera(&self) -> Camera {
        if self.controls.orbit {
            self.orbit.camera()
        } else {
            self.camera.camera()
        }
    }

    /// Switches between fly and orbit, keeping the view.
    fn set_orbit(&mut self, orbit: bool) {
        self.controls.orbit = orbit;
        if orbit {
            let d = self.orbit.distance.min(self.size_m).max(self.size_m * 0.05);
            self.orbit = OrbitCamera::from_fly(&self.camera, d);
        } else {
            self.camera =
                FlyCamera { speed: self.camera.speed, ..FlyCamera::from_camera(&self.orbit.camera(), 1.0) };
        }
    }

    /// Moves to scene camera `i`, in the current camera mode.
    fn jump_to(&mut self, i: usize, cameras: &[Camera]) {
        let Some(cam) = cameras.get(i) else { return };
        self.controls.camera = i;
        self.camera = FlyCamera { speed: self.camera.speed, ..FlyCamera::from_camera(cam, 1.0) };
        if self.controls.orbit {
            self.orbit = OrbitCamera::from_fly(&self.camera, self.size_m * 0.3);
        }
    }

    /// Shows `scene`, the same scene lit as another preset: its lightmaps and lights, the
    /// exposure it starts with (moved by as many stops as the user had moved the last).
    fn relit(&mut self, scene: &Scene, start: &RenderOptions, opts: &mut RenderOptions) -> Result<()> {
        self.renderer.set_scene(scene)?;
        let c = &mut self.controls;
        let stops = opts.exposure / c.base_exposure;
        c.base_exposure =
            if start.exposure.is_finite() && start.exposure > 0.0 { start.exposure } else { 1.0 };
        opts.exposure = c.base_exposure * stops;
        opts.clear_color = start.clear_color;
        c.scene_lights = crate::panel::punctual_lights(scene);
        c.mixed = scene.lights.iter().any(|l| l.runtime.is_some());
        if !opts.dynamic_lights.is_empty() {
            opts.dynamic_lights = c.scene_lights.clone();
        }
        Ok(())
    }

    fn screenshot(&mut self, path: &std::path::Path, opts: &RenderOptions) -> Result<()> {
        let cam = self.view_camera();
        let (img, _) = self.renderer.render_image(&cam, self.config.width, self.config.height, opts)?;
        img.save(path)?;
        log::info!("viewer: saved {}", path.display());
        Ok(())
    }
}

impl ApplicationHandler for App {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.state.is_some() {
            return;
        }
        match self.init(event_loop) {
            Ok(s) => {
                s.window.request_redraw();
                self.state = Some(s);
            }
            Err(e) => self.fail(event_loop, e),
        }
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let Some(state) = self.state.as_mut() else { return };
        let opts = &mut self.opts.render;
        let mut result = Ok(());
        if let Some(overlay) = state.overlay.as_mut() {
            let key = match &event {
                WindowEvent::KeyboardInput { event, .. } => Some((event.state, event.physical_key)),
                _ => None,
            };
            // Tab is the viewer's (egui would take it to move focus); releases always reach the
            // camera, so no key stays held.
            let ours =
                matches!(key, Some((ElementState::Released, _)) | Some((_, PhysicalKey::Code(KeyCode::Tab))));
            if overlay.on_event(&state.window, &event) && !ours {
                match event {
                    WindowEvent::MouseInput { .. } => state.dragging = false,
                    WindowEvent::CursorMoved { position, .. } => {
                        state.cursor = Some((position.x, position.y))
                    }
                    _ => {}
                }
                return;
            }
        }
        match event {
            WindowEvent::CloseRequested => event_loop.exit(),
            WindowEvent::Resized(size) if size.width > 0 && size.height > 0 => {
                state.config.width = size.width;
                state.config.height = size.height;
                state.surface.configure(&state.renderer.gpu().device, &state.config);
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let down = event.state == ElementState::Pressed;
                let PhysicalKey::Code(code) = event.physical_key else { return };
                let i = &mut state.input;
                match code {
                    KeyCode::KeyW | KeyCode::ArrowUp => i.forward = down,
                    KeyCode::KeyS | KeyCode::ArrowDown => i.back = down,
                    KeyCode::KeyA | KeyCode::ArrowLeft => i.left = down,
                    KeyCode::KeyD | KeyCode::ArrowRight => i.right = down,
                    KeyCode::KeyE | KeyCode::PageUp => i.up = down,
                    KeyCode::KeyQ | KeyCode::PageDown => i.down = down,
                    KeyCode::ShiftLeft | KeyCode::ShiftRight => i.fast = down,
                    _ if !down || event.repeat => {}
                    KeyCode::Escape => event_loop.exit(),
                    KeyCode::KeyL => opts.lightmap = !opts.lightmap,
                    KeyCode::Space => state.controls.paused = !state.controls.paused,
                    KeyCode::KeyO => state.set_orbit(!state.controls.orbit),
                    KeyCode::KeyC if !self.scene.cameras.is_empty() => {
                        let next = (state.controls.camera + 1) % self.scene.cameras.len();
                        state.jump_to(next, &self.scene.cameras);
                    }
                    KeyCode::KeyG => state.controls.atlas.open ^= true,
                    KeyCode::KeyV => {
                        let density = SurfaceView::TexelDensity { density_ref: state.controls.density_ref };
                        opts.surface_view = match opts.surface_view {
                            SurfaceView::Shaded => SurfaceView::Batches,
                            SurfaceView::Batches => density,
                            SurfaceView::TexelDensity { .. } => SurfaceView::Shaded,
                        };
                    }
                    KeyCode::Tab => {
                        if let Some(o) = state.overlay.as_mut() {
                            o.visible = !o.visible;
                        }
                    }
                    KeyCode::KeyF => {
                        let current = opts.force_filter.unwrap_or(state.controls.page_filter);
                        opts.force_filter = Some(match current {
                            LightmapFilter::Nearest => LightmapFilter::Bilinear,
                            LightmapFilter::Bilinear => LightmapFilter::Nearest,
                        });
                    }
                    KeyCode::KeyP => state.controls.screenshot = true,
                    _ => {}
                }
            }
            WindowEvent::MouseInput { state: s, button, .. } => {
                if matches!(button, MouseButton::Left | MouseButton::Right) {
                    state.dragging = s == ElementState::Pressed;
                }
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let (true, Some((x, y))) = (state.dragging, state.cursor) {
                    let (dx, dy) = ((position.x - x) as f32, (position.y - y) as f32);
                    if state.controls.orbit {
                        state.orbit.look(dx, dy);
                    } else {
                        state.camera.look(dx, dy);
                    }
                }
                state.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => {
                let steps = match delta {
                    MouseScrollDelta::LineDelta(_, y) => y,
                    MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
                };
                if state.controls.orbit {
                    state.orbit.scroll(steps);
                } else {
                    state.camera.scroll(steps);
                }
            }
            WindowEvent::RedrawRequested => {
                let step = self.opts.exit_after_frames.map(|_| 1.0 / 60.0);
                let last = self.opts.exit_after_frames.is_some_and(|n| state.frames + 1 >= n);
                let capture = last && self.opts.screenshot_on_exit.is_some();
                result = state.redraw(opts, step, &self.scene, capture);
                if let Some(start) =
                    state.controls.presets.as_mut().and_then(|p| p.poll(&mut self.scene, opts))
                {
                    result = result.and_then(|_| state.relit(&self.scene, &start, opts));
                }
                if result.is_ok() && std::mem::take(&mut state.controls.screenshot) {
                    state.screenshots += 1;
                    let name = format!("lumel-{}-{:03}.png", sanitize(&self.scene.name), state.screenshots);
                    result = state.screenshot(&self.opts.screenshot_dir.join(name), opts);
                }
                if result.is_ok() && self.opts.exit_after_frames.is_some_and(|n| state.frames >= n) {
                    if let Some(path) = self.opts.screenshot_on_exit.clone() {
                        result = match state.captured.take() {
                            Some(img) => img.save(&path).map_err(RenderError::from),
                            None => {
                                log::warn!(
                                    "viewer: the swapchain cannot be read back; rendering the shot offscreen"
                                );
                                state.screenshot(&path, opts)
                            }
                        };
                    }
                    event_loop.exit();
                }
            }
            _ => {}
        }
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, _event_loop: &ActiveEventLoop) {
        // Continuous redraw: the camera may be moving.
        if let Some(s) = &self.state {
            s.window.request_redraw();
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        // Drop GPU resources before the window and display go away.
        self.state = None;
    }
}

/// How far ahead of the fly camera the orbit target starts: to the scene's centre along the
/// view, at least a twentieth of the scene.
fn orbit_distance(scene: &Scene, fly: &FlyCamera, size_m: f32) -> f32 {
    let centre = scene.bounds().map_or(fly.position, |(lo, hi)| (lo + hi) * 0.5);
    (centre - fly.position).dot(fly.forward()).max(size_m * 0.05)
}

fn sanitize(name: &str) -> String {
    let s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    if s.is_empty() {
        "scene".into()
    } else {
        s
    }
}
