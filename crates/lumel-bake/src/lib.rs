//! lumel-bake: the lightmap baker. Texel sampling, BVH ray queries, integrators, encoding.
//!
//! Owns: turning a scene plus its atlas into lightmap pages. Must never depend on wgpu.

pub mod bake;
pub mod bench;
pub mod billboard_light;
pub mod bvh;
pub mod denoise;
pub mod direct;
pub mod geometry;
pub mod integrator;
pub mod memory;
pub mod pipeline;
pub mod seams;
pub mod shading;
pub mod shard;
pub mod surface;
pub mod texture;
pub mod tiles;

pub use bake::{bake, baked_scene, AoSettings, BakeError, BakeReport, BakeSettings, Samples};
pub use billboard_light::light_billboards;
pub use denoise::{denoise, DenoiseReport, DenoiseSettings, Guide};
pub use pipeline::{bake_scene, PipelineError};
