//! Errors of the renderer. Every failure a user can cause or meet (no GPU, no display,
//! a scene that points past its arrays) is a value, not a panic.

use thiserror::Error;

/// Why the renderer could not do what it was asked.
#[derive(Debug, Error)]
pub enum RenderError {
    /// No adapter on any backend tried.
    #[error(
        "no GPU adapter found (backends tried: {backends}); install a Vulkan driver — \
         on Debian/Ubuntu `apt-get install mesa-vulkan-drivers` gives the lavapipe software \
         rasteriser — or choose another backend with WGPU_BACKEND"
    )]
    NoAdapter {
        /// The backends that were tried (`WGPU_BACKEND` narrows them).
        backends: String,
    },

    /// The adapter was found but refused the device.
    #[error("the GPU adapter '{adapter}' refused to create a device: {source}")]
    RequestDevice {
        /// The adapter's name.
        adapter: String,
        /// What wgpu said.
        #[source]
        source: wgpu::RequestDeviceError,
    },

    /// No display server to open a window on (the viewer); the text says what failed.
    #[error("cannot open a window: no display available ({0}); set DISPLAY or WAYLAND_DISPLAY, or use the offscreen renderer")]
    NoDisplay(String),

    /// The window could not be created, or its event loop failed.
    #[error("window error: {0}")]
    Window(String),

    /// The window's surface could not be configured or presented.
    #[error("cannot present to the window: {0}")]
    Surface(String),

    /// The scene points past its arrays, or holds data of the wrong size or over the
    /// adapter's limits; the text names the mesh, material, texture or page.
    #[error("scene cannot be rendered: {0}")]
    InvalidScene(String),

    /// The frame's passes are out of order (a slot read before any pass writes it, nothing
    /// writing the output), two share a name, or no pass has the name asked for.
    #[error("frame setup: {0}")]
    Frame(String),

    /// wgpu reported a validation error (API misuse) inside a checked stage.
    #[error("GPU validation error in {stage}: {message}")]
    Gpu {
        /// The stage that was checked ("frame", "scene upload", …).
        stage: &'static str,
        /// wgpu's message.
        message: String,
    },

    /// Mapping or copying a readback failed, or what was asked for does not exist.
    #[error("reading the image back from the GPU failed: {0}")]
    Readback(String),

    /// A view size of zero or over the adapter's texture limit.
    #[error("image size {width}×{height} is not renderable (max {max} per side, zero not allowed)")]
    BadSize {
        /// Asked width, pixels.
        width: u32,
        /// Asked height, pixels.
        height: u32,
        /// The adapter's largest 2D texture side.
        max: u32,
    },

    /// Encoding or writing an image failed.
    #[error("saving image: {0}")]
    Image(#[from] image::ImageError),

    /// A file could not be read or written.
    #[error("i/o: {0}")]
    Io(#[from] std::io::Error),
}

/// The renderer's result: [`RenderError`] by default.
pub type Result<T, E = RenderError> = std::result::Result<T, E>;

// Callers wrap it in anyhow: it must stay Send + Sync + 'static.
#[allow(dead_code)]
fn assert_send_sync() {
    fn is<T: Send + Sync + 'static>() {}
    is::<RenderError>();
}
