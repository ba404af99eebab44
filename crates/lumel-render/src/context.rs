//! The GPU context: instance, adapter, device and queue.
//!
//! Any adapter will do, software ones included (Mesa's lavapipe), so the renderer runs on
//! CI machines without a GPU. No adapter at all is an error value, never a panic.

use crate::error::{RenderError, Result};

/// A device ready to record work, plus what it can do.
pub struct Gpu {
    /// The instance the adapter came from (surfaces are created from it).
    pub instance: wgpu::Instance,
    /// The adapter the device was opened on.
    pub adapter: wgpu::Adapter,
    /// The device every resource is created on.
    pub device: wgpu::Device,
    /// The device's queue: uploads, submissions.
    pub queue: wgpu::Queue,
    /// The adapter's name, backend and driver, for logs.
    pub info: wgpu::AdapterInfo,
    /// `TIMESTAMP_QUERY` was available and is enabled: frames report GPU time.
    pub timestamps: bool,
    /// `TEXTURE_COMPRESSION_BC` was available and is enabled: BC6H lightmap pages are uploaded
    /// as they are stored (lavapipe and desktop GPUs have it). Off, they are uploaded as their
    /// CPU decode in half floats; a caller may turn it off to get that path.
    pub bc_textures: bool,
}

impl Gpu {
    /// A device for offscreen work (no surface).
    pub fn headless() -> Result<Self> {
        Self::new(Self::instance(None), None)
    }

    /// An instance over every compiled-in backend, narrowed by `WGPU_BACKEND` if set.
    /// `display` is the windowing system connection (needed by GL on Wayland).
    pub fn instance(display: Option<Box<dyn wgpu::wgt::WgpuHasDisplayHandle>>) -> wgpu::Instance {
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle().with_env();
        desc.display = display;
        wgpu::Instance::new(desc)
    }

    /// Picks an adapter (able to present to `surface` when given) and opens a device on it.
    pub fn new(instance: wgpu::Instance, surface: Option<&wgpu::Surface<'_>>) -> Result<Self> {
        let adapter = pollster::block_on(pick_adapter(&instance, surface))?;
        let info = adapter.get_info();
        log::info!(
            "lumel-render: adapter '{}' ({:?}, {:?}, driver {} {})",
            info.name,
            info.backend,
            info.device_type,
            info.driver,
            info.driver_info
        );

        let wanted = wgpu::Features::TIMESTAMP_QUERY | wgpu::Features::TEXTURE_COMPRESSION_BC;
        let required_features = adapter.features() & wanted;
        let timestamps = required_features.contains(wgpu::Features::TIMESTAMP_QUERY);
        let bc_textures = required_features.contains(wgpu::Features::TEXTURE_COMPRESSION_BC);
        // Downlevel defaults keep old GL/mobile adapters usable; the adapter's own texture
        // size limits let big lightmap pages through.
        let required_limits = wgpu::Limits::downlevel_defaults().using_resolution(adapter.limits());
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("lumel"),
            required_features,
            required_limits,
            experimental_features: wgpu::ExperimentalFeatures::disabled(),
            memory_hints: wgpu::MemoryHints::Performance,
            trace: wgpu::Trace::Off,
        }))
        .map_err(|source| RenderError::RequestDevice { adapter: info.name.clone(), source })?;

        Ok(Self { instance, adapter, device, queue, info, timestamps, bc_textures })
    }

    /// The adapter a headless renderer would use (for `lumel info`-style reports).
    pub fn probe() -> Result<wgpu::AdapterInfo> {
        let instance = Self::instance(None);
        Ok(pollster::block_on(pick_adapter(&instance, None))?.get_info())
    }

    /// One line naming the adapter, for logs and window titles.
    pub fn adapter_summary(&self) -> String {
        format!("{} ({:?})", self.info.name, self.info.backend)
    }

    /// Runs `f` inside a validation error scope, so API misuse comes back as an error.
    pub fn checked<T>(&self, stage: &'static str, f: impl FnOnce() -> T) -> Result<T> {
        let scope = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let value = f();
        match pollster::block_on(scope.pop()) {
            None => Ok(value),
            Some(e) => Err(RenderError::Gpu { stage, message: e.to_string() }),
        }
    }

    /// Blocks until all submitted work is done.
    pub fn wait_idle(&self) -> Result<()> {
        self.device
            .poll(wgpu::PollType::wait_indefinitely())
            .map(|_| ())
            .map_err(|e| RenderError::Readback(e.to_string()))
    }
}

async fn pick_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter> {
    let mut opts = wgpu::RequestAdapterOptions {
        power_preference: wgpu::PowerPreference::HighPerformance,
        force_fallback_adapter: false,
        compatible_surface: surface,
        apply_limit_buckets: false,
    };
    if let Ok(a) = instance.request_adapter(&opts).await {
        return Ok(a);
    }
    // Some drivers only hand out software adapters as "fallback".
    opts.force_fallback_adapter = true;
    if let Ok(a) = instance.request_adapter(&opts).await {
        return Ok(a);
    }
    // Last resort: anything enumerated that can present (or any, when headless).
    let backends = wgpu::Backends::all().with_env();
    for a in instance.enumerate_adapters(backends).await {
        if surface.is_none_or(|s| a.is_surface_supported(s)) {
            return Ok(a);
        }
    }
    Err(RenderError::NoAdapter { backends: format!("{backends:?}") })
}
