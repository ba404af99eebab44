//! Environment maps (`--sky`, `lumel_sky`, a manifest's `sky`): the first byte picks the
//! format ('e' OpenEXR, anything else Radiance `.hdr`), the rest is the file.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumel_scene::EnvironmentMap;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let Some((&kind, bytes)) = data.split_first() else { return };
    let name = Path::new(if kind == b'e' { "sky.exr" } else { "sky.hdr" });
    let _ = lumel_io::sky::environment_from_memory(bytes, name, 1.0, lumel_fuzz::MAX_MEMORY);
});
