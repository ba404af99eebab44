//! Test hooks, compiled only with the `test-hooks` feature (the workspace's tests turn it on;
//! a release build has none). `LUMEL_TEST_STALL=POINT` holds the process at POINT until it is
//! killed, so a test can kill it exactly there. Points: `bake` (the first tile baked, in
//! `lumel-bake`), `written`, `renamed` and `committed` (the stages of writing an output set,
//! [`Stage`](super::output_set::Stage)).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::OnceLock;

static POINT: OnceLock<Option<String>> = OnceLock::new();
static ANNOUNCED: AtomicBool = AtomicBool::new(false);

/// Holds the calling thread for good if `LUMEL_TEST_STALL` names `point`, saying so once on
/// stderr.
pub fn stall_at(point: &str) {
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
