//! How a test whose tools are missing stops; shared with lumel-io's tests.

/// Skips a test whose tools are missing, saying `why` (what to install). Under CI (`CI` set
/// to anything but empty, `false` or `0`, as `.ci/run` sets it) a missing tool fails the test
/// instead, so a broken install step cannot hide behind a green run.
pub fn skip(why: &str) {
    let ci = std::env::var("CI").is_ok_and(|v| !v.is_empty() && v != "false" && v != "0");
    assert!(
        !ci,
        "{why}; under CI (CI={:?}) a missing tool fails the test",
        std::env::var("CI").unwrap_or_default()
    );
    eprintln!("skipped: {why}");
}
