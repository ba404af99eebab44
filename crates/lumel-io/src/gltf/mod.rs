//! glTF 2.0: import ([`import`]), binary glTF export with lightmaps ([`export`]), and lumel's
//! extensions and extras ([`extras`], [`layers`], [`probes`], [`light_probes`]).

pub mod export;
pub mod extras;
pub mod import;
pub mod layers;
pub mod light_probes;
pub mod probes;
