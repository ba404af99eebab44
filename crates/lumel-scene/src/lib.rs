//! lumel-scene: the scene model every lumel stage reads.
//!
//! World-space triangle meshes, materials and their weathering layers, textures, punctual and
//! area lights, the sky, cameras, billboards, reflection probes and, once baked, lightmap
//! pages. Files are read and written by `lumel-io`; built-in scenes come from
//! `lumel-builtin`.
//!
//! Owns: the data every later stage reads. Depends on no other lumel crate, and on no file
//! format or GPU API.
//!
//! ```
//! use glam::Vec3;
//! use lumel_scene::{Light, LightKind, Scene};
//!
//! let mut scene = Scene::default();
//! scene.lights.push(Light {
//!     kind: LightKind::Point,
//!     position: Vec3::new(0.0, 2.0, 0.0),
//!     intensity: 100.0,
//!     ..Light::default()
//! });
//! assert_eq!(scene.triangle_count(), 0);
//! ```

#![warn(missing_docs)]

pub mod batches;
pub mod billboards;
pub mod color;
pub mod directional;
pub mod error;
pub mod graph;
pub mod layers;
pub mod light_probes;
pub mod lint;
pub mod model;
pub mod tangents;
mod texture_ref;

pub use batches::merge_batches;
pub use billboards::*;
pub use directional::directional_irradiance;
pub use error::ValidationError;
pub use graph::{Node, Origin, Part, Provenance};
pub use layers::*;
pub use light_probes::{LightProbe, LightProbes, ProbeGrid, ProbePoint, ProbeVolume};
pub use model::*;
pub use texture_ref::{TextureRef, UvTransform};
