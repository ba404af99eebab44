//! lumel-render: real-time display of baked scenes with wgpu — base texture × G.L lightmap.
//!
//! Owns: GPU context, scene upload, the frame's passes (lightmap → tone map), offscreen
//! rendering, the windowed viewer, frame statistics and image comparison. Reads only
//! `lumel-scene`; the baker never depends on it.
//!
//! Convention: a lightmap texel is irradiance E (lux); a surface of albedo ρ shows radiance
//! L = ρ·E/π (+ emissive). The HDR target holds L; the tone map pass applies exposure,
//! Khronos PBR Neutral ([`color::pbr_neutral`]) and sRGB encoding.

pub mod atlas_view;
pub mod billboard;
pub mod billboard_pass;
mod capture;
pub mod color;
pub mod compare;
pub mod context;
pub mod error;
pub mod exposure;
pub mod fly_camera;
pub mod frame;
pub mod frame_timing;
pub mod gpu_scene;
pub mod lightmap_pass;
pub mod lightmap_upload;
pub mod material_pipelines;
pub mod material_shader;
pub mod offscreen;
pub mod orbit_camera;
pub mod overlay;
pub mod probe;
pub mod probe_filter;
pub mod renderer;
pub mod stats;
pub mod texture;
pub mod tonemap_pass;
pub mod view;
pub mod viewer;
pub mod viewer_panel;
pub mod viewer_presets;

pub use context::Gpu;
pub use error::{RenderError, Result};
pub use exposure::auto_exposure;
pub use frame::{Frame, FrameTargets, OutputTarget, Pass, PassContext, Slot};
pub use offscreen::{render_offscreen, HdrImage};
pub use renderer::{RenderOptions, Renderer, SurfaceView};
pub use stats::FrameStats;
pub use viewer::{run_viewer, ViewerOptions};
pub use viewer_presets::{PresetBaker, Presets};
