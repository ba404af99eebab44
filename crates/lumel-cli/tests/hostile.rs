//! Hostile scenes through the `lumel` binary: URIs out of the scene's folder (`--allow-dir`),
//! the memory budget (`--max-memory`), degenerate OBJ geometry.

mod common;

use common::names;
use std::process::Command;

fn lumel(args: &[&str]) -> (bool, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    let text = String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout);
    (out.status.success(), text)
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 0 1\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 3/3 2/2\n";

#[test]
fn a_material_library_outside_the_folder_needs_allow_dir() {
    let root = tempfile::tempdir().unwrap();
    let (scene, shared) = (root.path().join("scene"), root.path().join("shared"));
    std::fs::create_dir_all(&scene).unwrap();
    std::fs::create_dir_all(&shared).unwrap();
    std::fs::write(shared.join("stone.mtl"), "newmtl stone\nKd 0.5 0.5 0.5\n").unwrap();
    let obj = scene.join("room.obj");
    std::fs::write(&obj, format!("mtllib ../shared/stone.mtl\nusemtl stone\n{TRIANGLE}")).unwrap();
    let out = scene.join("out.glb");
    let (o, s) = (out.to_str().unwrap(), obj.to_str().unwrap());

    let (ok, err) =
        lumel(&["bake", s, "-o", o, "-q", "--samples", "1", "--bounces", "0", "--texel-size", "0.05"]);
    assert!(!ok, "{err}");
    assert!(
        err.contains("room.obj") && err.contains("\"../shared/stone.mtl\" leaves the scene's folder"),
        "{err}"
    );
    assert!(!err.contains("panicked"), "{err}");
    assert_eq!(names(&scene), ["room.obj"], "nothing may be written");

    let allow = shared.to_str().unwrap();
    let (ok, err) = lumel(&[
        "bake",
        s,
        "-o",
        o,
        "-q",
        "--samples",
        "1",
        "--bounces",
        "0",
        "--texel-size",
        "0.05",
        "--allow-dir",
        allow,
    ]);
    assert!(ok, "{err}");
    assert!(out.is_file());

    let (ok, err) = lumel(&["info", s, "--allow-dir", root.path().join("nowhere").to_str().unwrap()]);
    assert!(!ok && err.contains("--allow-dir") && err.contains("no such folder"), "{err}");
}

#[test]
fn the_memory_budget_is_a_flag() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("room.obj");
    std::fs::write(&obj, TRIANGLE.repeat(40)).unwrap();
    let s = obj.to_str().unwrap();
    let (ok, err) = lumel(&["info", s, "--max-memory", "1K"]);
    assert!(
        !ok && err.contains("room.obj") && err.contains("memory budget of 1024 bytes (--max-memory"),
        "{err}"
    );
    let (ok, err) = lumel(&["info", s, "--max-memory", "12X"]);
    assert!(!ok && err.contains("--max-memory \"12X\": unknown unit 'X'"), "{err}");
    let (ok, err) = lumel(&["info", s, "--max-memory", "1M"]);
    assert!(ok, "{err}");
}

/// Every kind of degenerate triangle at once, through the OBJ importer and a full bake.
#[test]
fn degenerate_obj_bakes_cleanly() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("messy.obj");
    let text = "\
v 0 0 0\nv 2 0 0\nv 2 0 2\nv 0 0 2\n\
v 3 0 0\nv 4 0 0\nv 5 0 0\n\
v 3 0 1\nv 3 0 1\nv 4 0 2\n\
v 3 0 3\nv 3 0 4\nv 4 0 3.5\nv 3 1 3.5\nv 2.5 -1 3.5\n\
v 9 9 9\n\
f 1 3 2\nf 1 4 3\nf 1 4 3\nf 1 2 3\n\
f 5 6 7\nf 8 9 10\nf 8 8 10\n\
f 11 12 13\nf 11 12 14\nf 12 11 15\n";
    std::fs::write(&obj, text).unwrap();
    let out = dir.path().join("out.glb");
    let (o, s) = (out.to_str().unwrap(), obj.to_str().unwrap());
    let (ok, report) = lumel(&["bake", s, "-o", o, "--samples", "1", "--bounces", "1", "--json"]);
    assert!(ok && !report.contains("panicked"), "{report}");
    let back = lumel_io::load(o).unwrap();
    let triangles: usize = back.meshes.iter().map(|m| m.indices.len() / 3).sum();
    // The collinear and the two-corners-at-one-place triangles are dropped; 7 remain.
    assert_eq!(triangles, 7);
    assert!(back.lightmaps.iter().flat_map(|l| l.texels.iter().flatten()).all(|c| c.is_finite()));
}

#[test]
fn a_scene_named_without_a_folder_finds_its_pages() {
    // `lumel info out.glb` run in out.glb's folder: the pages beside it are in the working
    // folder (this once failed: the empty folder of a bare file name did not resolve).
    let dir = tempfile::tempdir().unwrap();
    let run =
        |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_lumel")).current_dir(dir.path()).args(args).output();
    let o =
        run(&["bake", "builtin:cornell", "-o", "out.glb", "-q", "--bounces", "0", "--samples", "1"]).unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let o = run(&["info", "out.glb", "--json"]).unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let info: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(info["pages"], 4, "{info}");
}

#[test]
fn legal_but_odd_values_are_warnings() {
    let dir = tempfile::tempdir().unwrap();
    let obj = dir.path().join("tri.obj");
    std::fs::write(&obj, format!("mtllib white.mtl\nusemtl white\n{TRIANGLE}")).unwrap();
    std::fs::write(dir.path().join("white.mtl"), "newmtl white\nKd 1 1 1\n").unwrap();
    let (ok, err) = lumel(&["info", obj.to_str().unwrap()]);
    assert!(ok, "{err}");
    let name = obj.display();
    assert!(err.contains(&format!("warning: {name}: material 'white' reflects 100 % of the light")), "{err}");
    assert!(
        err.contains(&format!("warning: {name}: the scene has no light, no emissive surface and no sky")),
        "{err}"
    );
    // A sky on the command line lights it.
    let out = dir.path().join("out.glb");
    let (ok, err) = lumel(&[
        "bake",
        obj.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "-q",
        "--samples",
        "1",
        "--sky",
        "1,1,1",
    ]);
    assert!(ok, "{err}");
    assert!(!err.contains("no light"), "{err}");
}
