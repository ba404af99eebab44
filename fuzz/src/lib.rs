//! What the fuzz targets share: the virtual folder a scene loaded from memory may name files
//! in (`fuzz/assets/`, written by `cargo run -p lumel-scene --example fuzz_seeds -- fuzz`) and
//! the memory budget every target loads under.

use lumel_scene::MemoryFiles;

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
        ("d.exr", include_bytes!("../assets/d.exr")),
        ("s.exr", include_bytes!("../assets/s.exr")),
        ("s.hdr", include_bytes!("../assets/s.hdr")),
    ] {
        files.insert(name, bytes.to_vec());
    }
    files
}
