//! Texture decoding as every loader does it (PNG, JPEG, Radiance HDR by their first bytes),
//! under the memory budget.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    if let Ok(img) = lumel_io::fs::sandbox::decode_image(data, lumel_fuzz::MAX_MEMORY) {
        // What the importers do next.
        let _ = img.to_rgba8();
    }
});
