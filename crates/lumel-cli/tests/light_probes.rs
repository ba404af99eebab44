//! `lumel bake` bakes irradiance probes by default and writes them out (LUMEL_light_probes in
//! the .glb, a Bevy irradiance volume beside it); `lumel info` reads them back; `--no-probes`
//! leaves them out and `--probe-spacing` spaces them.

use std::path::{Path, PathBuf};
use std::process::Command;

fn lumel(args: &[&str]) -> std::process::Output {
    let o = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    assert!(o.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&o.stderr));
    o
}

fn bake(dir: &Path, extra: &[&str]) -> PathBuf {
    let out = dir.join("box.glb");
    let base =
        ["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "--bounces", "1", "--samples", "1", "-q"];
    lumel(&[&base[..], extra].concat());
    out
}

fn probes(glb: &Path) -> serde_json::Value {
    let o = lumel(&["info", glb.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    v["light_probes"].clone()
}

#[test]
fn a_bake_writes_its_probes_and_info_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = bake(dir.path(), &[]);
    // The Cornell box (0.55 m) is smaller than the 1 m spacing: 4 cells along its longest side.
    let p = probes(&out);
    assert_eq!(p["probes"], 64, "{p}");
    assert_eq!(p["grids"][0], "scene: 4×4×4", "{p}");
    let volumes: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.starts_with("box.irradiance0.") && n.ends_with(".ktx2"))
        .collect();
    assert_eq!(volumes.len(), 1, "the Bevy irradiance volume beside the .glb");

    let dir = tempfile::tempdir().unwrap();
    assert!(probes(&bake(dir.path(), &["--no-probes"])).is_null());
    let dir = tempfile::tempdir().unwrap();
    let p = probes(&bake(dir.path(), &["--probe-spacing", "0.3"]));
    assert_eq!(p["grids"][0], "scene: 2×2×2", "{p}");
}

#[test]
fn a_bad_probe_spacing_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for bad in ["0", "-1", "nan"] {
        let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
            .current_dir(dir.path())
            .args(["bake", "builtin:cornell", "-o", "x.glb", &format!("--probe-spacing={bad}")])
            .output()
            .unwrap();
        assert!(!o.status.success());
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(e.contains("--probe-spacing"), "{bad}: {e}");
        assert!(!dir.path().join("x.glb").exists(), "no output");
    }
}
