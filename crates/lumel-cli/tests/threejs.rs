//! lumel's .glb in three.js looks like `lumel render` of it: the Cornell box baked, then drawn
//! by three.js (tools/threejs_render.js, headless Chromium, WebGL on SwiftShader) with its
//! MOZ_lightmap pages on `lightMap` (channel 1, the extension's intensity, MeshLambertMaterial:
//! base × E / π + emissive, as lumel shades), Khronos PBR Neutral at the same exposure, sRGB out,
//! and by `lumel render` with the same camera. Controls: the lightmap read through TEXCOORD_0,
//! and no lightmap, must be far off. Skipped, saying why, without node, the npm packages three
//! and playwright-core (through NODE_PATH, as .ci/run installs them) or Chromium.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The image size, camera and exposure both renderers use.
const SIZE: &str = "320x240";
const EXPOSURE: &str = "0.0025";
/// The agreement the test asserts (measured: see docs/interop.md) and how far the controls must
/// fall below it.
const MIN_PSNR: f64 = 40.0;
const MAX_CONTROL_PSNR: f64 = 25.0;

fn chromium() -> PathBuf {
    std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

/// Why three.js cannot run here, if it cannot.
fn unavailable() -> Option<String> {
    if !chromium().is_file() {
        return Some(format!(
            "{} not found (apt-get install chromium; .ci/run installs it)",
            chromium().display()
        ));
    }
    let probe = Command::new("node").args(["-e", "require('three'); require('playwright-core')"]).output();
    match probe {
        Err(e) => Some(format!("node not found ({e})")),
        Ok(o) if !o.status.success() => Some(format!(
            "npm packages three and playwright-core not found (NODE_PATH={:?}; .ci/run installs them)",
            std::env::var("NODE_PATH").unwrap_or_default()
        )),
        Ok(_) => None,
    }
}

fn lumel(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    assert!(o.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

fn read(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).to_rgba8()
}

#[test]
fn three_js_draws_the_lightmaps_as_lumel_does() {
    if let Some(why) = unavailable() {
        eprintln!("skipped: {why}");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let f = |name: &str| dir.path().join(name).to_str().unwrap().to_string();
    let glb = f("cornell.glb");
    let settings = ["--texel-size", "0.02", "--samples", "1", "--indirect-samples", "2", "--bounces", "1"];
    lumel(&[&["bake", "builtin:cornell", "-o", &glb, "-q"][..], &settings].concat());
    lumel(&["render", &glb, "--camera", "0", "--size", SIZE, "--exposure", EXPOSURE, "-o", &f("lumel.png")]);

    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let variants = [
        format!("lightmap={}", f("three.png")),
        format!("channel0={}", f("uv0.png")),
        format!("none={}", f("none.png")),
    ];
    let o = Command::new("node")
        .arg(root.join("tools/threejs_render.js"))
        .args([&glb, SIZE, EXPOSURE, "0"])
        .args(&variants)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "tools/threejs_render.js: {log}");

    let lumel = read(&dir.path().join("lumel.png"));
    let psnr = |name: &str| {
        let three = read(&dir.path().join(name));
        assert_eq!(three.dimensions(), lumel.dimensions(), "{name}");
        lumel_render::compare::psnr(&lumel, &three)
    };
    let (same, uv0, none) = (psnr("three.png"), psnr("uv0.png"), psnr("none.png"));
    println!(
        "three.js vs lumel render: {same:.2} dB; controls: channel 0 {uv0:.2} dB, no lightmap {none:.2} dB"
    );
    // The picture is not flat: the test compares something.
    let lum: Vec<u32> = lumel.pixels().map(|p| p[0] as u32 + p[1] as u32 + p[2] as u32).collect();
    assert!(lum.iter().max().unwrap() - lum.iter().min().unwrap() > 300, "lumel's render is flat");
    assert!(same >= MIN_PSNR, "three.js vs lumel: {same:.2} dB < {MIN_PSNR}");
    assert!(uv0 <= MAX_CONTROL_PSNR, "the lightmap on TEXCOORD_0 should be far off: {uv0:.2} dB");
    assert!(none <= MAX_CONTROL_PSNR, "no lightmap should be far off: {none:.2} dB");
}
