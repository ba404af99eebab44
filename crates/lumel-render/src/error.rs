//! Errors of the renderer. Every failure a user can cause or meet (no GPU, no display,
//! a scene that points past its arrays) is a value, not a panic.

use thiserror::Error;

#[derive(Debug, Error)]
pub enum RenderError {
    #[error(
        "no GPU adapter found (backends tried: {backends}); install a Vulkan driver — \
         on Debian/Ubuntu `apt-get install mesa-vulkan-drivers` gives the lavapipe software \
         rasteriser — or choose another backend with WGPU_BACKEND"
    )]
    NoAdapter { backends: String },

    #[error("the GPU adapter '{adapter}' refused to create a device: {source}")]
    RequestDevice {
        adapter: String,
        #[source]
        source: wgpu::RequestDeviceError,
    },

    #[error("cannot open a window: no display available ({0}); set DISPLAY or WAYLAND_DISPLAY, or use the offscreen renderer")]
    NoDisplay(String),

    #[error("window error: {0}")]
    Window(String),

    #[error("cannot present to the window: {0}")]
    Surface(String),

    #[error("scene cannot be rendered: {0}")]
    InvalidScene(String),

    #[error("frame setup: {0}")]
    Frame(String),

    #[error("GPU validation error in {stage}: {message}")]
    Gpu { stage: &'static str, message: String },

    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),

    #[error("image size {width}×{height} is not renderable (max {max} per side, zero not allowed)")]
    BadSize { width: u32, height: u32, max: u32 },

    #[error("saving image: {0}")]
    Image(#[from] image::ImageError),

    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
}

pub type Result<T, E = RenderError> = std::result::Result<T, E>;

// Callers wrap it in anyhow: it must stay Send + Sync + 'static.
#[allow(dead_code)]
fn assert_send_sync() {
    fn is<T: Send + Sync + 'static>() {}
    is::<RenderError>();
}
