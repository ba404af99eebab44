//! The glTF/GLB importer on arbitrary bytes (GLB by its magic, else JSON), its URIs
//! resolved in the assets.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

static FILES: OnceLock<lumel_io::MemoryFiles> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let files = FILES.get_or_init(lumel_fuzz::assets).clone();
    let _ = lumel_io::gltf::import::load_from_memory(
        Path::new("fuzz.gltf"),
        data,
        files,
        lumel_fuzz::MAX_MEMORY,
    );
});
