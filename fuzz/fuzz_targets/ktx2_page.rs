//! The BC6H KTX2 pages a lumel .glb names (`lumel_lightmap_hdr`, the default encoding), read
//! as the importer reads them: the header's texel count against the budget, then the page.
#![no_main]

use libfuzzer_sys::fuzz_target;
use lumel_io::codec::bc6h;

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let Ok(texels) = bc6h::ktx2_texels(data) else { return };
    // 13 bytes a texel: the decoded texels and their blocks.
    if texels.saturating_mul(13) > lumel_fuzz::MAX_MEMORY {
        return;
    }
    let _ = bc6h::decode_ktx2(data);
});
