//! A property over generated scenes (`common/gen_gltf.rs`): random meshes, materials,
//! transforms, KHR lights and lumel extras, most within glTF's ranges and some outside them.
//! Every one, baked by the `lumel` binary, either fails with an error (no panic, nothing
//! written) or yields a `.glb` that lumel reads back and the Khronos glTF-Validator passes
//! with 0 errors. A scene with every value legal must bake.

mod common;
#[path = "common/gen_gltf.rs"]
mod gen_gltf;

use arbitrary::Unstructured;
use std::path::{Path, PathBuf};
use std::process::Command;

/// Scenes in the corpus; every third is baked as mixed lighting (`--bake indirect`).
const SCENES: u64 = 40;

/// `n` pseudo-random bytes from `seed` (SplitMix64).
fn bytes(seed: u64, n: usize) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15).wrapping_add(1);
    let mut out = Vec::with_capacity(n + 8);
    while out.len() < n {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        out.extend_from_slice(&(z ^ (z >> 31)).to_le_bytes());
    }
    out.truncate(n);
    out
}

fn lumel(args: &[&str]) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// Bakes scene `k` of the corpus in its own folder; the output, or `None` where the bake
/// failed as it should.
fn bake(root: &Path, k: u64) -> Option<PathBuf> {
    let raw = bytes(k, 4096);
    // Scenes 0–9 keep every value in the generator's usual ranges; in the rest one draw in 30
    // goes outside them, legal in glTF or not.
    let odds = if k < 10 { 0 } else { 30 };
    let g = gen_gltf::scene(&mut Unstructured::new(&raw), odds).unwrap();
    let what = format!("scene {k} (outside the ranges: {:?})", g.hostile);
    let out = bake_checked(&root.join(format!("scene{k}")), &g.glb, &what, k % 3 == 2);
    assert!(out.is_some() || !g.hostile.is_empty(), "{what}: a legal scene failed");
    out
}

/// Bakes `glb` in folder `dir` (as mixed lighting when `indirect`) and checks the property:
/// an error that names the file, no panic and nothing written, or an output lumel reads back.
fn bake_checked(dir: &Path, glb: &[u8], what: &str, indirect: bool) -> Option<PathBuf> {
    std::fs::create_dir_all(dir).unwrap();
    let input = dir.join("in.glb");
    std::fs::write(&input, glb).unwrap();
    let out = dir.join("out.glb");
    let mut args = vec!["bake", input.to_str().unwrap(), "-o", out.to_str().unwrap(), "-q"];
    args.extend(["--samples", "1", "--indirect-samples", "1", "--bounces", "1", "--max-page-size", "256"]);
    if indirect {
        args.extend(["--bake", "indirect"]);
    }
    let (ok, err) = lumel(&args);
    assert!(!err.contains("panicked"), "{what}: {err}");
    if !ok {
        assert!(err.contains("error: ") && err.contains(".glb"), "{what}: the error names no file: {err}");
        assert_eq!(common::names(dir), ["in.glb"], "{what}: a failed bake wrote files: {err}");
        println!("{what}: {}", err.trim());
        return None;
    }
    let (ok, err) = lumel(&["info", out.to_str().unwrap()]);
    assert!(ok, "{what}: lumel cannot read its own output: {err}");
    Some(out)
}

#[test]
fn every_generated_scene_fails_cleanly_or_bakes_a_valid_file() {
    let validator = Command::new("node").args(["-e", "require('gltf-validator')"]).output();
    let can_validate = matches!(&validator, Ok(o) if o.status.success());
    let root = tempfile::tempdir().unwrap();
    let outputs: Vec<PathBuf> = (0..SCENES).filter_map(|k| bake(root.path(), k)).collect();
    // The corpus must exercise both sides of the property.
    assert!(outputs.len() >= 15 && outputs.len() < SCENES as usize, "{} of {SCENES} baked", outputs.len());
    if !can_validate {
        common::skip("node or the npm package gltf-validator not found (.ci/run installs them)");
        return;
    }
    let tool = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tools/gltf_validate.js");
    let o = Command::new("node").arg(tool).args(&outputs).output().unwrap();
    let report = String::from_utf8_lossy(&o.stdout);
    for f in &outputs {
        let line = format!("{}: 0 errors", f.display());
        assert!(report.contains(&line), "expected \"{line}\" in:\n{report}");
    }
    assert!(o.status.success(), "{report}{}", String::from_utf8_lossy(&o.stderr));
}

/// What the `gltf_bake` fuzz target found, as the scenes its inputs built
/// (`fuzz/src/bin/gen_glb.rs`): the error each must now give, or `None` where it must bake.
const FUZZ_FINDINGS: [(&str, Option<&str>); 3] = [
    // A legal triangle 1e30 m across whose material asks for 2 cm texels: the texel count
    // overflowed u32 in the layout.
    (
        "huge_triangle_fine_texels.glb",
        Some("in.glb: triangle 1 of mesh \"object1\" (1.01e30 m across, at 0.02 m a texel)"),
    ),
    // A chart of 2,000 km at 11 cm texels: halving left one triangle larger than a page, which
    // was rasterised (17 M texels, 22 s) before the error, and the error named only "chart 3".
    (
        "huge_chart_given_texels.glb",
        Some("in.glb: triangle 1 of mesh \"object1\" (1.93e6 m across, at 0.1108 m a texel)"),
    ),
    // A spot whose outer cone is π/2: written as the f32 1.5707964, above π/2, so lumel refused
    // its own output (and the glTF-Validator would too).
    ("spot_cone_half_pi.glb", None),
];

#[test]
fn what_the_fuzzer_found_fails_cleanly_or_bakes() {
    let root = tempfile::tempdir().unwrap();
    let fixtures = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/fuzz/gltf_bake");
    for (name, want) in FUZZ_FINDINGS {
        let glb = std::fs::read(fixtures.join(name)).unwrap();
        let dir = root.path().join(name);
        let baked = bake_checked(&dir, &glb, name, false);
        let Some(want) = want else {
            let out = baked.unwrap_or_else(|| panic!("{name} must bake"));
            let text = String::from_utf8_lossy(&std::fs::read(out).unwrap()).into_owned();
            let cones: Vec<f64> = text
                .split("\"outerConeAngle\":")
                .skip(1)
                .map(|t| t[..t.find(['}', ',']).unwrap()].parse().unwrap())
                .collect();
            assert!(cones.iter().any(|c| *c > 1.57), "{name}: the wide cone is kept: {cones:?}");
            assert!(cones.iter().all(|c| *c <= std::f64::consts::FRAC_PI_2), "{name}: {cones:?}");
            continue;
        };
        assert!(baked.is_none(), "{name} baked");
        let input = dir.join("in.glb");
        let (_, err) =
            lumel(&["bake", input.to_str().unwrap(), "-o", dir.join("o.glb").to_str().unwrap(), "-q"]);
        assert!(err.contains(want), "{name}: expected \"{want}\" in: {err}");
    }
}
