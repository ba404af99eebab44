//! Every kind of .glb lumel writes passes the Khronos glTF-Validator with 0 errors. Runs
//! `tools/gltf_validate.js` with node; skipped, saying why, when node or the npm package
//! gltf-validator (found through NODE_PATH, as .ci/run installs it) is missing.

mod common;

use std::path::Path;
use std::process::Command;

/// Why the validator cannot run here, if it cannot.
fn unavailable() -> Option<String> {
    let probe = Command::new("node").args(["-e", "require('gltf-validator')"]).output();
    match probe {
        Err(e) => Some(format!("node not found ({e})")),
        Ok(o) if !o.status.success() => Some(format!(
            "npm package gltf-validator not found (NODE_PATH={:?}; .ci/run installs it)",
            std::env::var("NODE_PATH").unwrap_or_default()
        )),
        Ok(_) => None,
    }
}

fn bake(scene: &str, out: &Path, extra: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .args(["bake", scene, "-o", out.to_str().unwrap(), "-q", "--samples", "1", "--indirect-samples", "1"])
        .args(["--bounces", "1"])
        .args(extra)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

#[test]
fn lumel_output_passes_the_khronos_validator() {
    if let Some(why) = unavailable() {
        common::skip(&why);
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let room = root.join("examples/blender-room/lumel.toml");
    // A file's own scene graph: nodes under a parent, instances sharing accessors.
    let arcade = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arcade.glb");
    let runs: [(&str, &str, &[&str]); 7] = [
        ("builtin:cornell", "cornell.glb", &["--texel-size", "0.04"]),
        ("builtin:cornell", "rgbm.glb", &["--texel-size", "0.04", "--lightmap-encoding", "rgbm"]),
        (
            "builtin:cornell",
            "grid.glb",
            &["--atlas", "grid", "--atlas-size", "256", "--directional", "--ao-distance", "0.5"],
        ),
        ("builtin:cloister", "cloister.glb", &["--texel-size", "0.25"]),
        (room.to_str().unwrap(), "room.glb", &[]),
        (arcade.to_str().unwrap(), "arcade.glb", &["--texels-per-metre", "8"]),
        (arcade.to_str().unwrap(), "arcade-merged.glb", &["--texels-per-metre", "8", "--merge-batches"]),
    ];
    let mut files = Vec::new();
    for (scene, name, extra) in runs {
        let out = dir.path().join(name);
        bake(scene, &out, extra);
        files.push(out);
    }
    let o = Command::new("node").arg(root.join("tools/gltf_validate.js")).args(&files).output().unwrap();
    let report = String::from_utf8_lossy(&o.stdout);
    println!("{report}");
    for f in &files {
        let line = format!("{}: 0 errors", f.display());
        assert!(report.contains(&line), "expected \"{line}\" in:\n{report}");
    }
    assert!(o.status.success(), "{report}{}", String::from_utf8_lossy(&o.stderr));
}
