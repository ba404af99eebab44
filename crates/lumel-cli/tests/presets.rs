//! `--preset`: a manifest's day and night bake and render differently; an unknown preset fails
//! naming the manifest and writes nothing; `lumel view --preset night` under Xvfb shows what
//! `lumel render --preset night` renders.

mod common;

use std::path::Path;
use std::process::{Command, Output};

const MANIFEST: &str = r#"scene = "builtin:cornell-points"

[bake]
bounces = 0
samples = 1
denoise = false

[[presets]]
name = "day"

[[presets]]
name = "night"
lights_off = ["*"]
emissive = { light = [0, 0, 0] }

[[presets.lights]]
type = "point"
name = "blue lamp"
position = [0.278, 0.4, 0.28]
color = [0.2, 0.3, 1.0]
intensity = 2
"#;

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap()
}

fn lumel(args: &[&str]) {
    let out = run(args);
    assert!(out.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn read(p: &str) -> image::RgbaImage {
    image::open(Path::new(p)).unwrap().to_rgba8()
}

/// Mean of (blue − red) over the image: the night's blue lamp against the day's white lights.
fn blueness(img: &image::RgbaImage) -> f64 {
    img.pixels().map(|p| p[2] as f64 - p[0] as f64).sum::<f64>() / (img.width() * img.height()) as f64
}

#[test]
fn presets_render_their_own_lighting_and_bad_names_fail() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let manifest = path("lumel.toml");
    std::fs::write(&manifest, MANIFEST).unwrap();
    let (day, night, default) = (path("day.png"), path("night.png"), path("default.png"));
    let common = ["--camera", "0", "--size", "96x96"];
    lumel(&[&["render", &manifest, "--preset", "day", "-o", &day][..], &common].concat());
    lumel(&[&["render", &manifest, "--preset", "night", "-o", &night][..], &common].concat());
    lumel(&[&["render", &manifest, "-o", &default][..], &common].concat());
    let (d, n) = (read(&day), read(&night));
    let (bd, bn) = (blueness(&d), blueness(&n));
    let psnr = lumel_render::compare::psnr(&d, &n);
    eprintln!("blue − red: day {bd:.1}, night {bn:.1}; day vs night PSNR {psnr:.1} dB");
    assert!(bn > bd + 20.0, "the night's blue lamp: {bn:.1} vs day {bd:.1}");
    assert!(psnr < 25.0, "day and night look alike: {psnr:.1} dB");
    // No --preset: the first, day.
    assert_eq!(read(&default).as_raw(), d.as_raw());

    let out_path = path("dusk.png");
    let out = run(&["render", &manifest, "--preset", "dusk", "-o", &out_path]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(err.contains("lumel.toml") && err.contains("\"dusk\"") && err.contains("\"night\""), "{err}");
    assert!(!Path::new(&out_path).exists());
    let out = run(&["render", "builtin:cornell", "--preset", "night", "-o", &out_path]);
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("manifest"));
}

#[test]
fn the_viewer_starts_at_the_chosen_preset() {
    let xvfb = Command::new("sh").args(["-c", "command -v xvfb-run && command -v Xvfb"]).output();
    if !xvfb.is_ok_and(|o| o.status.success()) {
        common::skip("xvfb-run/Xvfb not installed (apt-get install -y xvfb)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let manifest = path("lumel.toml");
    std::fs::write(&manifest, MANIFEST).unwrap();
    let (shot, reference) = (path("view.png"), path("render.png"));
    let view = Command::new("xvfb-run")
        .args(["-a", "-s", "-screen 0 640x480x24", env!("CARGO_BIN_EXE_lumel"), "view", &manifest])
        .args([
            "--preset",
            "night",
            "--size",
            "128x96",
            "--frames",
            "4",
            "--screenshot",
            &shot,
            "--camera",
            "0",
        ])
        .env_remove("WAYLAND_DISPLAY")
        .output()
        .unwrap();
    assert!(view.status.success(), "lumel view under xvfb-run: {}", String::from_utf8_lossy(&view.stderr));
    lumel(&["render", &manifest, "--preset", "night", "--camera", "0", "--size", "128x96", "-o", &reference]);
    let (a, b) = (read(&shot), read(&reference));
    let psnr = lumel_render::compare::psnr(&a, &b);
    eprintln!("viewer (night) vs render (night): PSNR {psnr:.1} dB; blue − red {:.1}", blueness(&a));
    assert!(psnr >= 40.0, "PSNR {psnr:.1} dB < 40");
    assert!(blueness(&a) > 20.0, "the viewer shows the night's blue lamp");
}
