//! lumel-viewer: a window on a baked scene (winit 0.30 + egui 0.37), drawn by `lumel-render`'s
//! [`Renderer`](lumel_render::Renderer).
//!
//! Owns: the window and its event loop ([`window`]), the fly, orbit and scene cameras, the
//! egui panel with the renderer's switches ([`panel`]), lighting presets baked on a worker
//! thread ([`presets`]), the atlas window ([`atlas_view`]) and screenshots. The renderer
//! knows nothing of windows' input; this crate knows nothing of GPU passes.

#![warn(missing_docs)]

pub mod atlas_view;
mod capture;
pub mod fly_camera;
pub mod orbit_camera;
pub mod overlay;
pub mod panel;
pub mod presets;
pub mod window;

pub use presets::{PresetBaker, Presets};
pub use window::{run_viewer, ViewerOptions};
