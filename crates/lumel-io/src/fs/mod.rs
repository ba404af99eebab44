//! File safety: what a scene may reach and hold while it loads ([`sandbox`]), writes that
//! are whole or absent ([`atomic`]), and a .glb published with its sidecars by one rename
//! ([`output_set`]).

pub mod atomic;
pub mod output_set;
pub mod sandbox;
#[cfg(feature = "test-hooks")]
pub mod test_hooks;
