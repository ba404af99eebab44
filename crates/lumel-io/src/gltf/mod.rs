//! glTF 2.0: import ([`import`]), binary glTF export with lightmaps ([`export`]), and lumel's
//! extensions and extras ([`extras`], [`layers`], [`probes`]).

pub mod export;
pub mod extras;
pub mod import;
pub mod layers;
pub mod probes;
