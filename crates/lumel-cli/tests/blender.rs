//! Blender's own glTF importer (PyPI `bpy`, default options, as File > Import > glTF 2.0)
//! reads lumel's bake of the arcade (tests/fixtures/arcade.glb, exported from Blender) as the
//! same objects it reads from the input: names, types, parents and world transforms, each
//! mesh with a second UV map (the lightmap's), and no light left to light the scene again
//! (the baked lights come back as empties). Skipped, saying why, where `import bpy` fails
//! (.ci/run installs bpy and puts it on PYTHONPATH).

mod common;

use serde_json::Value;
use std::path::Path;
use std::process::Command;

fn bpy_missing() -> Option<String> {
    match Command::new("python3").args(["-c", "import bpy"]).output() {
        Err(e) => Some(format!("python3 not found ({e})")),
        Ok(o) if !o.status.success() => Some(format!(
            "bpy not importable (PYTHONPATH={:?}; .ci/run installs it): {}",
            std::env::var("PYTHONPATH").unwrap_or_default(),
            String::from_utf8_lossy(&o.stderr).lines().last().unwrap_or("")
        )),
        Ok(_) => None,
    }
}

/// What Blender makes of each file (tools/blender_import.py).
fn blender_objects(files: &[&Path]) -> Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let o = Command::new("python3").arg(root.join("tools/blender_import.py")).args(files).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(o.status.success(), "blender_import.py: {text}{}", String::from_utf8_lossy(&o.stderr));
    let line = text.lines().find_map(|l| l.strip_prefix("LUMEL_JSON ")).expect("the script's JSON line");
    serde_json::from_str(line).unwrap()
}

#[test]
fn blender_imports_the_baked_arcade_as_the_objects_it_exported() {
    if let Some(why) = bpy_missing() {
        common::skip(&why);
        return;
    }
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arcade.glb");
    let dir = tempfile::tempdir().unwrap();
    let output = dir.path().join("arcade.glb");
    let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .arg("bake")
        .arg(&input)
        .args(["-o", output.to_str().unwrap(), "--texels-per-metre", "8"])
        .output()
        .unwrap();
    assert!(o.status.success(), "lumel bake: {}", String::from_utf8_lossy(&o.stderr));
    let seen = blender_objects(&[&input, &output]);
    let (want, got) = (&seen[input.to_str().unwrap()], &seen[output.to_str().unwrap()]);
    let names = |v: &Value| v.as_object().unwrap().keys().cloned().collect::<Vec<_>>();
    assert_eq!(names(want), names(got));
    let mut lights = 0;
    for (name, w) in want.as_object().unwrap() {
        let g = &got[name];
        assert_eq!(g["parent"], w["parent"], "{name}: parent");
        if w["type"] == "LIGHT" {
            lights += 1;
            assert_eq!(g["type"], "EMPTY", "{name}: a baked light must not light the scene again");
        } else {
            assert_eq!(g["type"], w["type"], "{name}: type");
        }
        let (wm, gm) = (w["world"].as_array().unwrap(), g["world"].as_array().unwrap());
        for (r, (a, b)) in wm.iter().zip(gm).enumerate() {
            let (a, b) = (a.as_array().unwrap(), b.as_array().unwrap());
            // Blender turns a light object to its own axes; an empty keeps the node's: the
            // lamps' places must agree (column 3), their axes differ by that turn.
            let columns = if w["type"] == "LIGHT" { 3..4 } else { 0..4 };
            for c in columns {
                let (x, y) = (&a[c], &b[c]);
                let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
                assert!((x - y).abs() < 1e-5, "{name}: world[{r}][{c}] {y}, want {x}");
            }
        }
        if w["type"] == "MESH" {
            let uv = g["uv_maps"].as_array().unwrap();
            assert_eq!(uv.len(), 2, "{name}: UV maps {uv:?}");
        }
    }
    assert_eq!(lights, 3);
}
