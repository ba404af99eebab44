//! lumel-render: real-time display of baked scenes with wgpu — base texture × G.L lightmap.
//!
//! Owns: GPU context, scene upload, the frame's passes (lightmap → tone map), offscreen
//! rendering, frame statistics and image comparison. Reads the model (`lumel-scene`) and
//! decodes BC6H pages with `lumel-io`; the baker never depends on it, and the window is
//! `lumel-viewer`'s.
//!
//! Convention: a lightmap texel is irradiance E (lux); a surface of albedo ρ shows radiance
//! L = ρ·E/π (+ emissive). The HDR target holds L; the tone map pass applies exposure,
//! Khronos PBR Neutral ([`color::pbr_neutral`]) and sRGB encoding.
//!
//! Layers, each module using only those above it:
//! - plain types and CPU tools: [`error`], [`color`], [`options`], [`hdr_image`], [`exposure`],
//!   [`compare`];
//! - GPU core: [`context`], [`texture`], [`view`], [`stats`], [`targets`], [`readback`];
//! - each pass's resources, uploaded by its own folder of [`passes`] (geometry, materials and
//!   pages under `lightmap/`, probes under `probe/`, billboard sets under `billboard/`);
//! - [`gpu_scene`], which holds them; [`frame`], the passes over slots;
//! - the passes themselves (`passes/*/mod.rs`, and the probe captures);
//! - [`renderer`], then [`offscreen`] and [`frame_timing`] on top of it.

#![warn(missing_docs)]

pub mod color;
pub mod compare;
pub mod context;
pub mod error;
pub mod exposure;
pub mod frame;
pub mod frame_timing;
pub mod gpu_scene;
pub mod hdr_image;
pub mod offscreen;
pub mod options;
pub mod passes;
pub mod readback;
pub mod renderer;
pub mod stats;
pub mod targets;
pub mod texture;
pub mod view;

pub use context::Gpu;
pub use error::{RenderError, Result};
pub use exposure::auto_exposure;
pub use frame::{Frame, Pass, PassContext, Slot};
pub use hdr_image::HdrImage;
pub use offscreen::render_offscreen;
pub use options::{RenderOptions, SurfaceView};
pub use renderer::Renderer;
pub use stats::FrameStats;
pub use targets::{FrameTargets, OutputTarget};
