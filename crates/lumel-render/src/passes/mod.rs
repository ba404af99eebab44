//! The frame's passes, each a folder with its shader: `probe` (reflection probes), `lightmap`
//! (the scene, base × lightmap), `billboard`, `tonemap`.

pub mod billboard;
pub mod lightmap;
pub mod probe;
pub mod tonemap;
