//! The viewer's on-screen overlay: egui drawn onto the swapchain image after the tone map,
//! in its own render pass (screenshots are rendered offscreen and never show it).

use egui_wgpu::ScreenDescriptor;
use winit::event::WindowEvent;
use winit::window::Window;

/// egui's context, input state and wgpu renderer for the window.
pub struct Overlay {
    ctx: egui::Context,
    input: egui_winit::State,
    renderer: egui_wgpu::Renderer,
    /// Drawn and fed input only while true.
    pub visible: bool,
}

impl Overlay {
    /// An overlay for `window`, drawing into `format` targets; visible.
    pub fn new(window: &Window, device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let ctx = egui::Context::default();
        let max_side = device.limits().max_texture_dimension_2d as usize;
        let input = egui_winit::State::new(
            ctx.clone(),
            egui::ViewportId::ROOT,
            window,
            Some(window.scale_factor() as f32),
            None,
            Some(max_side),
        );
        let renderer = egui_wgpu::Renderer::new(device, format, egui_wgpu::RendererOptions::default());
        Self { ctx, input, renderer, visible: true }
    }

    /// Feeds a window event to egui; `true` when egui wants it for itself (a click on the
    /// panel, a drag of a slider), so the camera should not see it.
    pub fn on_event(&mut self, window: &Window, event: &WindowEvent) -> bool {
        if !self.visible {
            return false;
        }
        let r = self.input.on_window_event(window, event);
        r.consumed || (matches!(event, WindowEvent::MouseWheel { .. }) && self.ctx.egui_wants_pointer_input())
    }

    /// Runs `ui` and records the overlay onto `target` (loaded, not cleared) into a command
    /// buffer of its own, submitted here.
    pub fn draw(
        &mut self,
        window: &Window,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        target: &wgpu::TextureView,
        size: [u32; 2],
        ui: impl FnMut(&mut egui::Ui),
    ) {
        if !self.visible {
            return;
        }
        let raw = self.input.take_egui_input(window);
        let mut out = self.ctx.run_ui(raw, ui);
        let mut textures = std::mem::take(&mut out.textures_delta);
        self.input.handle_platform_output(window, out.platform_output);
        let jobs = self.ctx.tessellate(out.shapes, out.pixels_per_point);
        let screen = ScreenDescriptor { size_in_pixels: size, pixels_per_point: out.pixels_per_point };
        for (id, deltas) in textures.set.drain() {
            for delta in &deltas {
                self.renderer.update_texture(device, queue, id, delta);
            }
        }
        let mut encoder =
            device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("overlay") });
        let extra = self.renderer.update_buffers(device, queue, &mut encoder, &jobs, &screen);
        {
            let rp = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("overlay"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: target,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Load, store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            let mut rp = rp.forget_lifetime();
            self.renderer.render(&mut rp, &jobs, &screen);
        }
        queue.submit(extra.into_iter().chain([encoder.finish()]));
        for id in textures.free.drain() {
            self.renderer.free_texture(&id);
        }
    }
}
