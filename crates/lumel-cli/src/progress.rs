//! A progress bar that appears only for bakes longer than a second.

use indicatif::{ProgressBar, ProgressStyle};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

pub struct BakeProgress {
    start: Instant,
    quiet: bool,
    bar: OnceLock<ProgressBar>,
}

impl BakeProgress {
    pub fn new(quiet: bool) -> Self {
        Self { start: Instant::now(), quiet, bar: OnceLock::new() }
    }

    /// Called by the baker as tiles finish.
    pub fn update(&self, done: u64, total: u64) {
        if self.quiet || self.start.elapsed() < Duration::from_secs(1) {
            return;
        }
        let bar = self.bar.get_or_init(|| {
            let bar = ProgressBar::new(total);
            let style = ProgressStyle::with_template(
                "baking {bar:40} {pos}/{len} tiles  {elapsed} elapsed, {eta} left",
            )
            .unwrap_or_else(|_| ProgressStyle::default_bar());
            bar.set_style(style);
            bar
        });
        bar.set_position(done);
    }

    pub fn finish(&self) {
        if let Some(bar) = self.bar.get() {
            bar.finish_and_clear();
        }
    }
}
