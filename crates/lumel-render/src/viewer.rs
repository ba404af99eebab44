//! Windowed viewer (winit 0.30): fly camera, lightmap/filter toggles, screenshots, scene time
//! (moving meshes, animated normal maps; `Space` pauses it).
//! Uses the same [`Renderer`] and passes as the offscreen path.

use crate::error::{RenderError, Result};
use crate::fly_camera::{FlyCamera, MoveInput};
use crate::frame::OutputTarget;
use crate::stats::FrameStats;
use crate::{Gpu, RenderOptions, Renderer};
use lumel_scene::{LightmapFilter, Scene};
use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::event::{ElementState, MouseButton, MouseScrollDelta, WindowEvent};
use winit::event_loop::{ActiveEventLoop, EventLoop};
use winit::keyboard::{KeyCode, PhysicalKey};
use winit::window::{Window, WindowId};

#[derive(Clone, Debug)]
pub struct ViewerOptions {
    pub render: RenderOptions,
    pub width: u32,
    pub height: u32,
    /// Where `P` writes screenshots.
    pub screenshot_dir: PathBuf,
    /// Quit by itself after this many frames (smoke tests).
    pub exit_after_frames: Option<u32>,
    /// Save a screenshot here when quitting by `exit_after_frames`.
    pub screenshot_on_exit: Option<PathBuf>,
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
    input: MoveInput,
    dragging: bool,
    cursor: Option<(f64, f64)>,
    last_frame: Instant,
    title_at: Instant,
    frames_since_title: u32,
    frames: u32,
    screenshots: u32,
    /// Scene time stands still.
    paused: bool,
    last_stats: FrameStats,
    /// The filter `F` switches away from: the first page's own.
    filter: LightmapFilter,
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
        config.present_mode = wgpu::PresentMode::AutoVsync;
        surface.configure(&gpu.device, &config);
        let renderer = Renderer::with_gpu(gpu, &self.scene)?;
        log::info!("viewer: presenting {format:?} via {}", renderer.gpu().adapter_summary());

        let start = self.scene.cameras.first().cloned().unwrap_or_else(|| self.scene.default_camera());
        let size_m = self.scene.bounds().map_or(2.0, |(lo, hi)| (hi - lo).length());
        let now = Instant::now();
        Ok(State {
            window,
            surface,
            config,
            renderer,
            camera: FlyCamera::from_camera(&start, size_m),
            input: MoveInput::default(),
            dragging: false,
            cursor: None,
            last_frame: now,
            title_at: now,
            frames_since_title: 0,
            frames: 0,
            screenshots: 0,
            paused: false,
            last_stats: FrameStats::default(),
            filter: self.scene.lightmaps.first().map_or(LightmapFilter::Nearest, |l| l.filter),
        })
    }
}

impl State {
    /// Draws a frame; `step` fixes the scene-time step (scripted runs), else real time.
    fn redraw(&mut self, opts: &mut RenderOptions, step: Option<f32>) -> Result<()> {
        let now = Instant::now();
        let dt = (now - self.last_frame).as_secs_f32().min(0.1);
        self.last_frame = now;
        self.camera.update(&self.input, dt);
        if !self.paused {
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
        let cam = self.camera.camera();
        self.last_stats =
            self.renderer.render_to(&cam, &output, self.config.width, self.config.height, opts)?;
        self.window.pre_present_notify();
        self.renderer.gpu().queue.present(frame);
        self.frames += 1;
        self.frames_since_title += 1;

        let since = now - self.title_at;
        if since >= Duration::from_millis(500) {
            let fps = self.frames_since_title as f64 / since.as_secs_f64();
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

    fn screenshot(&mut self, path: &std::path::Path, opts: &RenderOptions) -> Result<()> {
        let cam = self.camera.camera();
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
                    KeyCode::Space => state.paused = !state.paused,
                    KeyCode::KeyF => {
                        let current = opts.force_filter.unwrap_or(state.filter);
                        opts.force_filter = Some(match current {
                            LightmapFilter::Nearest => LightmapFilter::Bilinear,
                            LightmapFilter::Bilinear => LightmapFilter::Nearest,
                        });
                    }
                    KeyCode::KeyP => {
                        state.screenshots += 1;
                        let name =
                            format!("lumel-{}-{:03}.png", sanitize(&self.scene.name), state.screenshots);
                        let path = self.opts.screenshot_dir.join(name);
                        result = state.screenshot(&path, opts);
                    }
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
                    state.camera.look((position.x - x) as f32, (position.y - y) as f32);
                }
                state.cursor = Some((position.x, position.y));
            }
            WindowEvent::MouseWheel { delta, .. } => state.camera.scroll(match delta {
                MouseScrollDelta::LineDelta(_, y) => y,
                MouseScrollDelta::PixelDelta(p) => p.y as f32 / 40.0,
            }),
            WindowEvent::RedrawRequested => {
                let step = self.opts.exit_after_frames.map(|_| 1.0 / 60.0);
                result = state.redraw(opts, step);
                if result.is_ok() && self.opts.exit_after_frames.is_some_and(|n| state.frames >= n) {
                    if let Some(path) = self.opts.screenshot_on_exit.clone() {
                        result = state.screenshot(&path, opts);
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

fn sanitize(name: &str) -> String {
    let s: String =
        name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).collect();
    if s.is_empty() {
        "scene".into()
    } else {
        s
    }
}
