//! What the fuzz targets share: the virtual folder a scene loaded from memory may name files
//! in (`fuzz/assets/`, written by `cargo run -p lumel-io --example fuzz_seeds -- fuzz`) and
//! the memory budget every target loads under.

use lumel_io::MemoryFiles;

/// The scene generator the CLI's property test uses (`crates/lumel-cli/tests/scene_property.rs`).
#[path = "../../crates/lumel-cli/tests/common/gen_gltf.rs"]
pub mod gen_gltf;

/// One draw in this many goes outside its range in the `gltf_bake` target's scenes.
pub const GLTF_BAKE_ODDS: u32 = 8;
use std::sync::Once;

/// `--max-memory` of every target: small, so a declared size too large for it fails fast
/// and the fuzzer's RSS limit catches whatever the budget misses.
pub const MAX_MEMORY: u64 = 64 << 20;

/// The assets, by the names the seeds use.
pub fn assets() -> MemoryFiles {
    let mut files = MemoryFiles::new();
    for (name, bytes) in [
        ("a.bin", include_bytes!("../assets/a.bin").as_slice()),
        ("t.png", include_bytes!("../assets/t.png")),
        ("t.jpg", include_bytes!("../assets/t.jpg")),
        ("l.exr", include_bytes!("../assets/l.exr")),
        ("l.ktx2", include_bytes!("../assets/l.ktx2")),
        ("d.exr", include_bytes!("../assets/d.exr")),
        ("s.exr", include_bytes!("../assets/s.exr")),
        ("s.hdr", include_bytes!("../assets/s.hdr")),
    ] {
        files.insert(name, bytes.to_vec());
    }
    files
}

/// Call first in every target. libfuzzer-sys's panic hook aborts on any panic; a panic inside a
/// third-party decoder that lumel guards (`lumel_io::fs::sandbox::in_guarded_decoder`) is an
/// error in lumel, not a crash, so it passes silently here and the load fails as it would
/// outside the fuzzer. Every other panic still aborts.
pub fn init() {
    static HOOK: Once = Once::new();
    HOOK.call_once(|| {
        let fuzzer_hook = std::panic::take_hook();
        std::panic::set_hook(Box::new(move |info| {
            if !lumel_io::fs::sandbox::in_guarded_decoder() {
                fuzzer_hook(info);
            }
        }));
    });
}
