//! `lumel view` in a real window under Xvfb: a scripted run's screenshot is not empty and
//! matches `lumel render` of the same view. Skips, saying why, where `xvfb-run` is missing.

use std::path::Path;
use std::process::Command;

fn lumel(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    assert!(out.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn has_xvfb() -> bool {
    Command::new("sh")
        .args(["-c", "command -v xvfb-run && command -v Xvfb"])
        .output()
        .is_ok_and(|o| o.status.success())
}

#[test]
fn viewer_screenshot_under_xvfb_matches_the_headless_render() {
    if !has_xvfb() {
        eprintln!("skipped: xvfb-run/Xvfb not installed (apt-get install -y xvfb)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let glb = path("cornell.glb");
    lumel(&["bake", "builtin:cornell", "-o", &glb, "--samples", "1", "--bounces", "0", "-q"]);
    let (shot, reference) = (path("view.png"), path("render.png"));
    let view = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 640x480x24", env!("CARGO_BIN_EXE_lumel"), "view", &glb])
        .args(["--size", "160x120", "--frames", "5", "--screenshot", &shot, "--camera", "0"])
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&view.stderr);
    assert!(view.status.success(), "lumel view under xvfb-run: {err}");
    lumel(&["render", &glb, "--camera", "0", "--size", "160x120", "-o", &reference]);

    let read = |p: &str| image::open(Path::new(p)).unwrap().to_rgba8();
    let (a, b) = (read(&shot), read(&reference));
    assert_eq!(a.dimensions(), (160, 120));
    let lum: Vec<u32> = a.pixels().map(|p| p[0] as u32 + p[1] as u32 + p[2] as u32).collect();
    let lit = lum.iter().filter(|&&l| l > 30).count();
    assert!(lit > lum.len() / 2, "the screenshot is mostly dark: {lit} of {} pixels lit", lum.len());
    let (lo, hi) = (lum.iter().min().unwrap(), lum.iter().max().unwrap());
    assert!(hi - lo > 100, "the screenshot is flat: {lo}..{hi}");
    let psnr = lumel_render::compare::psnr(&a, &b);
    eprintln!("viewer vs render: PSNR {psnr:.1} dB");
    assert!(psnr >= 40.0, "viewer screenshot vs lumel render: PSNR {psnr:.1} dB < 40");
}
