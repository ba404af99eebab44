//! `lumel bake --resume`: a bake stopped midway (after some checkpointed parts) and run again
//! continues from its checkpoints and writes the bytes of an uninterrupted bake.

use std::path::Path;
use std::process::Command;

const ARGS: [&str; 9] =
    ["--samples", "1", "--indirect-samples", "2", "--bounces", "2", "--texel-size", "0.04", "-q"];

/// `lumel bake builtin:cornell -o out` with `extra`; (success, stdout, stderr).
fn bake(out: &Path, extra: &[&str], stop_after: Option<u32>) -> (bool, String, String) {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lumel"));
    c.args(["bake", "builtin:cornell", "-o", out.to_str().unwrap()]).args(ARGS).args(extra);
    if let Some(n) = stop_after {
        c.env("LUMEL_RESUME_STOP_AFTER", n.to_string());
    }
    let o = c.output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (o.status.success(), text(&o.stdout), text(&o.stderr))
}

fn files(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| (e.file_name().to_string_lossy().into_owned(), std::fs::read(e.path()).unwrap()))
        .collect();
    v.sort();
    v
}

#[test]
fn a_resumed_bake_gives_the_bytes_of_an_uninterrupted_one() {
    let root = tempfile::tempdir().unwrap();
    let (a, b) = (root.path().join("a"), root.path().join("b"));
    std::fs::create_dir_all(&a).unwrap();
    std::fs::create_dir_all(&b).unwrap();
    let (ok, _, err) = bake(&a.join("out.glb"), &[], None);
    assert!(ok, "{err}");

    // Stopped after 11 of the 16 parts (2 passes × 8): pass 0 merged, pass 1 under way.
    let out = b.join("out.glb");
    let (ok, _, err) = bake(&out, &["--resume"], Some(11));
    assert!(!ok && err.contains("stopped after 11 parts"), "{err}");
    let names: Vec<String> = std::fs::read_dir(&b)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names, ["out.glb.resume"], "an interrupted bake leaves only its checkpoints");
    let checkpoints = files(&b.join("out.glb.resume")).len();
    assert_eq!(checkpoints, 11 + 1, "11 parts and pass 0's state");

    let (ok, json, err) = bake(&out, &["--resume", "--json"], None);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!((r["parts_baked"].as_u64(), r["parts_reused"].as_u64()), (Some(5), Some(11)), "{json}");
    assert_eq!(r["states_reused"], 1);
    assert_eq!(files(&a), files(&b), "the resumed bake's files differ from the uninterrupted one's");
}

#[test]
fn checkpoints_of_another_bake_are_not_reused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out.glb");
    let (ok, _, err) = bake(&out, &["--resume", "--ao-distance", "0.5"], Some(3));
    assert!(!ok, "{err}");
    let (ok, json, err) = bake(&out, &["--resume", "--json"], None);
    assert!(ok, "{err}");
    let r: serde_json::Value = serde_json::from_str(&json).unwrap();
    assert_eq!((r["parts_baked"].as_u64(), r["parts_reused"].as_u64()), (Some(16), Some(0)), "{json}");
    assert!(!dir.path().join("out.glb.resume").exists());
}
