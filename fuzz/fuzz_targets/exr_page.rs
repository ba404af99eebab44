//! The EXR pages a lumel .glb names (`lumel_lightmap_hdr`, `lumel_lightmap_direction`), read
//! as the importer reads them: the header's texel count against the budget, then the page.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumel_io::codec::hdr;

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let Ok(cost) = hdr::exr_cost(data) else { return };
    // 16 bytes a texel: the larger of the two pages' costs.
    if cost.bytes(16) > lumel_fuzz::MAX_MEMORY {
        return;
    }
    let _ = hdr::decode_exr(data);
    let _ = hdr::decode_direction_exr(data);
});
