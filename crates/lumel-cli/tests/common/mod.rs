//! Helpers shared by the CLI's integration tests.
#![allow(dead_code)]

use std::path::Path;

pub mod web;

/// The names in folder `dir`, sorted.
pub fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The names in `dir`, sorted, as (visible, hidden): hidden ones start with a dot, as the
/// temporary files of an unfinished write do.
pub fn visible_and_hidden(dir: &Path) -> (Vec<String>, Vec<String>) {
    names(dir).into_iter().partition(|n| !n.starts_with('.'))
}

mod skip;
#[allow(unused_imports)]
pub use skip::skip;
