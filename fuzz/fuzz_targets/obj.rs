//! The OBJ importer: the input up to its first NUL byte is the OBJ, the rest `m.mtl`, which
//! the OBJ may name with `mtllib` beside the assets.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use std::sync::OnceLock;

static FILES: OnceLock<lumel_io::MemoryFiles> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    lumel_fuzz::init();
    let (obj, mtl) = match data.iter().position(|&b| b == 0) {
        Some(i) => (&data[..i], &data[i + 1..]),
        None => (data, &[][..]),
    };
    let mut files = FILES.get_or_init(lumel_fuzz::assets).clone();
    files.insert("m.mtl", mtl.to_vec());
    let _ =
        lumel_io::obj::load_from_memory(Path::new("fuzz.obj"), obj, files, lumel_fuzz::MAX_MEMORY);
});
