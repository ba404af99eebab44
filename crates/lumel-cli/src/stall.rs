//! A test hook: `LUMEL_TEST_STALL=POINT` holds the run at POINT until it is killed, so a test
//! can kill it exactly there (`tests/interrupt.rs`). Points: `bake` (the first tile baked),
//! `written`, `renamed` and `committed` (the stages of writing the .glb set,
//! `lumel_io::fs::output_set::Stage`).

use lumel_io::fs::output_set::Stage;
use lumel_io::gltf::export as gltf_export;
use lumel_scene::Scene;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

static POINT: OnceLock<Option<String>> = OnceLock::new();
static ANNOUNCED: AtomicBool = AtomicBool::new(false);

/// Holds the calling thread for good if the hook names `point`, saying so once on stderr.
pub fn at(point: &str) {
    let hook = POINT.get_or_init(|| std::env::var("LUMEL_TEST_STALL").ok());
    if hook.as_deref() != Some(point) {
        return;
    }
    if !ANNOUNCED.swap(true, Ordering::SeqCst) {
        eprintln!("lumel: held at {point} (LUMEL_TEST_STALL)");
    }
    loop {
        std::thread::sleep(std::time::Duration::from_secs(3600));
    }
}

/// [`gltf_export::write_glb_with`] with the hook's export points.
pub fn write_glb(
    scene: &Scene,
    path: &Path,
    opts: &gltf_export::ExportOptions,
) -> lumel_io::Result<gltf_export::ExportReport> {
    gltf_export::write_glb_observed(scene, path, opts, &mut |stage| {
        at(match stage {
            Stage::Written => "written",
            Stage::Renamed => "renamed",
            Stage::Committed => "committed",
        })
    })
}
