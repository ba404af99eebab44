#![warn(missing_docs)]
//! lumel-bake: the lightmap baker. A scene laid out in lightmap pages (`lumel-atlas`) is baked
//! texel by texel on the CPU: direct light from every light, the sky and emissive surfaces,
//! diffuse bounces, an AO channel and a directional channel, then denoised and stitched across
//! chart seams. Texels hold irradiance E in lux; a surface of albedo ρ shows L = ρ·E/π.
//!
//! The front door is [`Baker`]: `Baker::new(settings).bake(&scene)` lays the scene out, bakes
//! it and gives the baked [`Scene`](lumel_scene::Scene) with its figures ([`BakeReport`]).
//! A bake can also be cut into independent jobs: [`shard`] bakes one pass of a share of the
//! tiles in another process and merges the parts; [`resume`] checkpoints a bake so a killed
//! one continues where it stopped. All three give the same bytes, whatever the thread count.
//!
//! Owns: turning a scene plus its atlas into lightmap pages. Must never depend on wgpu.
//!
//! ```
//! use lumel_bake::{BakeSettings, Baker};
//!
//! let scene = lumel_builtin::load("cornell").unwrap();
//! let atlas = lumel_atlas::AtlasSettings::Grid(Default::default());
//! let baked = Baker::new(BakeSettings::direct_only()).with_atlas(atlas).bake(&scene).unwrap();
//! assert!(baked.report.rays > 0);
//! ```

mod bake;
mod baker;
#[cfg(feature = "bench")]
pub mod bench;
mod billboard_light;
mod bvh;
pub mod denoise;
mod direct;
mod error;
mod geometry;
mod integrator;
pub mod memory;
pub mod mixed;
pub mod probes;
mod report;
pub mod resume;
mod seams;
mod settings;
pub mod shading;
pub mod shard;
pub mod surface;
mod texture;
mod tiles;

pub use bake::{bake, bake_with, baked_scene};
pub use baker::{finish_scene, Baked, Baker};
pub use billboard_light::light_billboards;
pub use denoise::{denoise, DenoiseReport, DenoiseSettings, Denoiser, DenoiserError, Guide};
pub use error::BakeError;
pub use integrator::cache::TOLERANCE as BOUNCE_TOLERANCE;
pub use probes::{ProbeReport, ProbeSettings};
pub use report::BakeReport;
pub use settings::{AoSettings, BakeSettings, Resources, Samples};

#[cfg(test)]
mod alpha_tests;
