//! `lumel view` in a real window under Xvfb: a scripted run's screenshot is not empty and
//! matches `lumel render` of the same view; keys typed into the window (xdotool) switch the
//! lightmap off and save a screenshot that matches `lumel render --unlit`. Skips, saying why,
//! where `xvfb-run` (or, for the keys, `xdotool`) is missing.

mod common;

use std::path::Path;
use std::process::Command;

fn lumel(args: &[&str]) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    assert!(out.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&out.stderr));
}

fn has(tools: &str) -> bool {
    Command::new("sh").args(["-c", &format!("command -v {tools}")]).output().is_ok_and(|o| o.status.success())
}

fn has_xvfb() -> bool {
    has("xvfb-run Xvfb")
}

/// `command` run on a fresh X server (640×480), never on Wayland.
fn xvfb_run(command: &[&str]) -> Command {
    let mut c = Command::new("xvfb-run");
    c.args(["-a", "-s", "-screen 0 640x480x24"]).args(command).env_remove("WAYLAND_DISPLAY");
    c
}

fn read(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).to_rgba8()
}

#[test]
fn viewer_screenshot_under_xvfb_matches_the_headless_render() {
    if !has_xvfb() {
        common::skip("xvfb-run/Xvfb not installed (apt-get install -y xvfb)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let glb = path("cornell.glb");
    lumel(&["bake", "builtin:cornell", "-o", &glb, "--samples", "1", "--bounces", "0", "-q"]);
    let (shot, reference) = (path("view.png"), path("render.png"));
    let view = xvfb_run(&[env!("CARGO_BIN_EXE_lumel"), "view", &glb])
        .args(["--size", "160x120", "--frames", "5", "--screenshot", &shot, "--camera", "0"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&view.stderr);
    assert!(view.status.success(), "lumel view under xvfb-run: {err}");
    lumel(&["render", &glb, "--camera", "0", "--size", "160x120", "-o", &reference]);

    let (a, b) = (read(Path::new(&shot)), read(Path::new(&reference)));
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

/// Typed into the window once it has the focus: L switches the lightmap off, P saves a
/// screenshot, Escape quits. A watchdog kills a viewer that does not quit.
const KEYS: &str = r#"
"$LUMEL" view "$GLB" --size 160x120 --camera 0 --exposure 1 &
viewer=$!
( sleep 120; kill $viewer ) >/dev/null 2>&1 &
watchdog=$!
window=$(timeout 60 xdotool search --sync --name '^lumel' | head -n 1)
sleep 3
xdotool windowfocus --sync "$window"
# A key typed at once after the focus moves can be lost on a loaded machine.
sleep 2
xdotool key l
sleep 2
xdotool key p
sleep 2
xdotool key Escape
wait $viewer
status=$?
kill $watchdog 2>/dev/null
exit $status
"#;

#[test]
fn keys_typed_into_the_viewer_switch_the_lightmap_off_and_save_a_screenshot() {
    if !has_xvfb() || !has("xdotool") {
        common::skip("xvfb-run/Xvfb or xdotool not installed (apt-get install -y xvfb xdotool)");
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name).to_str().unwrap().to_owned();
    let glb = path("cornell.glb");
    lumel(&["bake", "builtin:cornell", "-o", &glb, "--samples", "1", "--bounces", "0", "-q"]);
    let run = xvfb_run(&["sh", "-c", KEYS])
        .env("LUMEL", env!("CARGO_BIN_EXE_lumel"))
        .env("GLB", &glb)
        .current_dir(dir.path())
        .output()
        .unwrap();
    assert!(run.status.success(), "the scripted viewer: {}", String::from_utf8_lossy(&run.stderr));
    // P writes lumel-<scene>-001.png into the folder the viewer runs in.
    let shots: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.file_name().is_some_and(|n| n.to_string_lossy().ends_with("-001.png")))
        .collect();
    assert_eq!(shots.len(), 1, "one screenshot: {shots:?}");
    let view = ["--camera", "0", "--size", "160x120", "--exposure", "1"];
    let (unlit, lit) = (path("unlit.png"), path("lit.png"));
    lumel(&[&["render", &glb, "--unlit", "-o", &unlit][..], &view].concat());
    lumel(&[&["render", &glb, "-o", &lit][..], &view].concat());
    let shot = read(&shots[0]);
    let to_unlit = lumel_render::compare::psnr(&shot, &read(Path::new(&unlit)));
    let to_lit = lumel_render::compare::psnr(&shot, &read(Path::new(&lit)));
    eprintln!("screenshot after L vs render --unlit: {to_unlit:.1} dB; vs the lit render: {to_lit:.1} dB");
    assert!(to_unlit >= 40.0, "after L, the view is the unlit render: {to_unlit:.1} dB");
    assert!(to_lit < 20.0, "and not the lit one: {to_lit:.1} dB");
}
