//! `lumel bake` killed (SIGKILL) or interrupted (SIGINT, which lumel leaves to its default
//! action) mid-bake or mid-write leaves the output folder with the previous set or the new
//! one, whole: a .glb that loads and names only files that are there, nothing half-written
//! under a visible name. `LUMEL_TEST_STALL` holds the run at a point so the kill lands there.

mod common;

use common::visible_and_hidden;
use std::io::{BufRead, BufReader};
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Command, Stdio};

/// The Cornell box, coarse: a few pages, each with a directional page.
const SETTINGS: &[&str] = &[
    "--texel-size",
    "0.05",
    "--samples",
    "1",
    "--indirect-samples",
    "1",
    "--directional",
    "--tile-size",
    "16",
    "-q",
];

fn lumel(out: &Path, bounces: &str) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_lumel"));
    c.args(["bake", "builtin:cornell", "-o", out.to_str().unwrap(), "--bounces", bounces]).args(SETTINGS);
    c
}

fn bake(out: &Path, bounces: &str) {
    let o = lumel(out, bounces).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}

/// Starts a bake held at `point`, waits until it is there, then sends `signal`.
fn interrupted(out: &Path, point: &str, signal: i32) {
    let mut command = lumel(out, "1");
    // SIGINT's default action, even where this test was started with SIGINT ignored (a
    // background job of a non-interactive shell), which the child would inherit.
    // SAFETY: `signal` is async-signal-safe, as `pre_exec` requires.
    unsafe {
        command.pre_exec(|| {
            libc::signal(libc::SIGINT, libc::SIG_DFL);
            Ok(())
        });
    }
    let mut child = command.env("LUMEL_TEST_STALL", point).stderr(Stdio::piped()).spawn().unwrap();
    let mut said = String::new();
    for line in BufReader::new(child.stderr.take().unwrap()).lines() {
        let line = line.unwrap();
        said.push_str(&line);
        said.push('\n');
        if line.contains(&format!("held at {point}")) {
            break;
        }
    }
    assert!(said.contains("held at"), "lumel never reached {point}: {said}");
    let kill = Command::new("kill").args([format!("-{signal}"), child.id().to_string()]).status().unwrap();
    assert!(kill.success());
    let status = child.wait().unwrap();
    assert_eq!(status.signal(), Some(signal), "{point}: {status:?}");
}

/// The sidecar files a .glb names (its KTX2 pages, EXR direction pages and the probes' Bevy
/// irradiance volumes).
fn referenced(glb: &Path) -> Vec<String> {
    let b = std::fs::read(glb).unwrap();
    let len = u32::from_le_bytes(b[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&b[20..20 + len]).unwrap();
    let mut v: Vec<String> = Vec::new();
    for m in json["materials"].as_array().unwrap() {
        v.extend(m["extras"]["lumel_lightmap_hdr"].as_str().map(str::to_string));
        v.extend(m["extras"]["lumel_lightmap_direction"]["uri"].as_str().map(str::to_string));
    }
    for g in json["extensions"]["LUMEL_light_probes"]["grids"].as_array().into_iter().flatten() {
        v.extend(g["bevy"]["uri"].as_str().map(str::to_string));
    }
    v.sort();
    v.dedup();
    v
}

/// Checks `dir/out.glb` is a whole set: it loads, and every file it names is there.
/// Returns the files it names.
fn whole(dir: &Path) -> Vec<String> {
    let glb = dir.join("out.glb");
    let refs = referenced(&glb);
    assert!(!refs.is_empty());
    for r in &refs {
        assert!(dir.join(r).is_file(), "out.glb names {r}, which is missing");
    }
    let scene = lumel_io::gltf::import::load(&glb).unwrap();
    assert!(!scene.lightmaps.is_empty() && scene.lightmaps.iter().all(|p| p.direction.is_some()));
    refs
}

fn copy(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap().flatten() {
        std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
    }
}

#[test]
fn a_killed_bake_leaves_the_previous_set_or_the_new_one() {
    let root = tempfile::tempdir().unwrap();
    // The previous set (no bounces) and, for comparison, an uninterrupted new one (one bounce).
    let old = root.path().join("old");
    let new = root.path().join("new");
    std::fs::create_dir_all(&old).unwrap();
    std::fs::create_dir_all(&new).unwrap();
    bake(&old.join("out.glb"), "0");
    bake(&new.join("out.glb"), "1");
    let old_refs = whole(&old);
    let new_refs = whole(&new);
    assert!(old_refs.iter().all(|r| !new_refs.contains(r)), "the two bakes differ on every page");
    let (old_names, _) = visible_and_hidden(&old);
    let (new_names, _) = visible_and_hidden(&new);

    for (point, signal) in
        [("bake", 9), ("written", 9), ("renamed", 9), ("committed", 9), ("bake", 2), ("written", 2)]
    {
        let dir = root.path().join(format!("{point}-{signal}"));
        copy(&old, &dir);
        interrupted(&dir.join("out.glb"), point, signal);
        let (visible, hidden) = visible_and_hidden(&dir);
        let refs = whole(&dir);
        match point {
            // Nothing of the new set is visible: the old set, byte for byte.
            "bake" | "written" => {
                assert_eq!(visible, old_names, "{point}/{signal}");
                for n in &visible {
                    let same = std::fs::read(dir.join(n)).unwrap() == std::fs::read(old.join(n)).unwrap();
                    assert!(same, "{point}/{signal}: {n} changed");
                }
                // Before the write nothing is there; after it, the hidden temporary files.
                let want = if point == "bake" { 0 } else { new_names.len() };
                assert_eq!(hidden.len(), want, "{point}/{signal}: {hidden:?}");
            }
            // The new pages are in place, unreferenced; out.glb is still the old one.
            "renamed" => {
                assert_eq!(refs, old_refs);
                assert!(visible
                    .iter()
                    .all(|n| n == "out.glb" || old_refs.contains(n) || new_refs.contains(n)));
                assert_eq!(hidden.len(), 1, "the new .glb, not yet renamed: {hidden:?}");
            }
            // The new .glb is in place with all it names; the old pages are left over.
            _ => {
                assert_eq!(refs, new_refs);
                assert_eq!(
                    std::fs::read(dir.join("out.glb")).unwrap(),
                    std::fs::read(new.join("out.glb")).unwrap()
                );
                assert!(visible
                    .iter()
                    .all(|n| n == "out.glb" || old_refs.contains(n) || new_refs.contains(n)));
                assert!(hidden.is_empty(), "{hidden:?}");
            }
        }
        // Run again, the bake completes and sweeps what the interrupted one left.
        bake(&dir.join("out.glb"), "1");
        assert_eq!(
            visible_and_hidden(&dir),
            (new_names.clone(), Vec::new()),
            "{point}/{signal} then a full bake"
        );
    }
}

#[test]
fn a_first_bake_killed_mid_write_leaves_no_glb() {
    let root = tempfile::tempdir().unwrap();
    for point in ["written", "renamed"] {
        let dir = root.path().join(point);
        std::fs::create_dir_all(&dir).unwrap();
        interrupted(&dir.join("out.glb"), point, 9);
        let (visible, hidden) = visible_and_hidden(&dir);
        assert!(!visible.contains(&"out.glb".to_string()), "{point}: {visible:?}");
        // Unreferenced pages at most (after the renames), named by content, never a .glb.
        let want = if point == "written" { 0 } else { visible.len() };
        assert_eq!(visible.len(), want, "{point}: {visible:?}");
        let page = |n: &String| {
            n.starts_with("out.lightmap") && (n.ends_with(".ktx2") || n.ends_with(".exr"))
                || n.starts_with("out.irradiance") && n.ends_with(".ktx2")
        };
        assert!(visible.iter().all(page), "{visible:?}");
        assert!(!hidden.is_empty());
        bake(&dir.join("out.glb"), "1");
        let (visible, hidden) = visible_and_hidden(&dir);
        let mut want = whole(&dir);
        want.push("out.glb".into());
        want.sort();
        assert_eq!((visible, hidden), (want, Vec::new()), "{point} then a full bake");
    }
}
