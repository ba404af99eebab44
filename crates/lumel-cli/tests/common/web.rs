//! What the tests that draw lumel's output in a web client share (threejs.rs, babylon.rs):
//! the client's harness in headless Chromium (tools/*_render.js), `lumel render` of the same
//! view, and their PSNRs against each other.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The agreement the tests assert (measured: see docs/interop.md) and how far the controls must
/// fall below it.
pub const MIN_PSNR: f64 = 40.0;
pub const MAX_CONTROL_PSNR: f64 = 25.0;

/// How far the client's mean radiance may be from lumel's (relative).
pub const MAX_MEAN_ERROR: f64 = 0.03;

/// The mean linear luminance of an sRGB picture (the tone-mapped radiance, 0..1).
fn mean_radiance(img: &image::RgbaImage) -> f64 {
    let lin = |c: u8| lumel_scene::color::srgb_to_linear(c as f32 / 255.0);
    let sum: f64 =
        img.pixels().map(|p| lumel_scene::color::luminance([lin(p[0]), lin(p[1]), lin(p[2])]) as f64).sum();
    sum / (img.width() * img.height()) as f64
}

/// lumel renders from the exact f32 page, so the comparison measures the client's recipe
/// alone; the client draws the 8-bit MOZ_lightmap PNG, the same in every encoding. (With the
/// default BC6H page lumel's own render differs from the f32 one by the encoding's error too.)
pub const EXACT: [&str; 2] = ["--lightmap-encoding", "exr"];

fn chromium() -> PathBuf {
    std::env::var_os("CHROMIUM").map_or_else(|| PathBuf::from("/usr/bin/chromium"), PathBuf::from)
}

/// Why the client cannot run here, if it cannot: Chromium, node and the npm `packages`
/// (through NODE_PATH, as .ci/run installs them).
fn unavailable(packages: &[&str]) -> Option<String> {
    if !chromium().is_file() {
        return Some(format!(
            "{} not found (apt-get install chromium; .ci/run installs it)",
            chromium().display()
        ));
    }
    // A package's main module, or (for an ES-module-only one) its package.json.
    let script: String = packages
        .iter()
        .map(|p| {
            format!("try {{ require.resolve('{p}'); }} catch (e) {{ require.resolve('{p}/package.json'); }}")
        })
        .collect();
    let probe = Command::new("node").args(["-e", &script]).output();
    match probe {
        Err(e) => Some(format!("node not found ({e})")),
        Ok(o) if !o.status.success() => Some(format!(
            "npm packages {} not found (NODE_PATH={:?}; .ci/run installs them)",
            packages.join(", "),
            std::env::var("NODE_PATH").unwrap_or_default()
        )),
        Ok(_) => None,
    }
}

pub fn lumel(args: &[&str]) {
    let o = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    assert!(o.status.success(), "lumel {args:?}: {}", String::from_utf8_lossy(&o.stderr));
}

fn read(p: &Path) -> image::RgbaImage {
    image::open(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())).to_rgba8()
}

/// Renders `glb`'s camera 0 at `size` with lumel and with the client's `harness`
/// (tools/<harness>: the lightmap as documented, and the two controls); returns the PSNRs of
/// the client against lumel: (as documented, channel 0, none).
fn compare(harness: &str, glb: &Path, size: &str, exposure: &str) -> (f64, f64, f64) {
    let dir = glb.parent().unwrap();
    let f = |name: &str| dir.join(name).to_str().unwrap().to_string();
    let g = glb.to_str().unwrap();
    lumel(&["render", g, "--camera", "0", "--size", size, "--exposure", exposure, "-o", &f("lumel.png")]);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let variants = [
        format!("lightmap={}", f("client.png")),
        format!("channel0={}", f("uv0.png")),
        format!("none={}", f("none.png")),
    ];
    let o = Command::new("node")
        .arg(root.join("tools").join(harness))
        .args([g, size, exposure, "0"])
        .args(&variants)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "tools/{harness}: {log}");
    let lumel = read(&dir.join("lumel.png"));
    // The picture is not flat: the test compares something.
    let lum: Vec<u32> = lumel.pixels().map(|p| p[0] as u32 + p[1] as u32 + p[2] as u32).collect();
    assert!(lum.iter().max().unwrap() - lum.iter().min().unwrap() > 300, "lumel's render is flat");
    let psnr = |name: &str| {
        let client = read(&dir.join(name));
        assert_eq!(client.dimensions(), lumel.dimensions(), "{name}");
        lumel_render::compare::psnr(&lumel, &client)
    };
    // The mean of the two pictures (tone-mapped, decoded from sRGB to linear) agrees too.
    let (a, b) = (mean_radiance(&lumel), mean_radiance(&read(&dir.join("client.png"))));
    println!("{harness}: mean {b:.4} against lumel's {a:.4} ({:+.2} %)", 100.0 * (b / a - 1.0));
    assert!((b / a - 1.0).abs() < MAX_MEAN_ERROR, "{harness}: mean radiance {b:.4} against lumel's {a:.4}");
    (psnr("client.png"), psnr("uv0.png"), psnr("none.png"))
}

/// Asserts the agreement and the controls' disagreement; prints all three.
fn check(client: &str, what: &str, (same, uv0, none): (f64, f64, f64)) {
    println!("{what}: {client} vs lumel render {same:.2} dB; controls: channel 0 {uv0:.2} dB, no lightmap {none:.2} dB");
    assert!(same >= MIN_PSNR, "{what}: {client} vs lumel: {same:.2} dB < {MIN_PSNR}");
    assert!(uv0 <= MAX_CONTROL_PSNR, "{what}: the lightmap on TEXCOORD_0 should be far off: {uv0:.2} dB");
    assert!(none <= MAX_CONTROL_PSNR, "{what}: no lightmap should be far off: {none:.2} dB");
}

/// A web client as its test drives it.
pub struct Client {
    /// Its name, for messages.
    pub name: &'static str,
    /// Its harness in tools/.
    pub harness: &'static str,
    /// The npm packages it needs.
    pub packages: &'static [&'static str],
}

impl Client {
    /// Bakes `scene` with `settings` (and the exact page) and checks the client's drawing of
    /// it against `lumel render` at `size` and `exposure`; skipped, saying why, where the
    /// client cannot run.
    pub fn draws(&self, what: &str, scene: &str, settings: &[&str], size: &str, exposure: &str) {
        if let Some(why) = unavailable(self.packages) {
            super::skip(&why);
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let glb = dir.path().join("baked.glb");
        lumel(&[&["bake", scene, "-o", glb.to_str().unwrap(), "-q"][..], settings, &EXACT].concat());
        check(self.name, what, compare(self.harness, &glb, size, exposure));
    }
}

/// The arcade from Blender (tests/fixtures/arcade.glb).
pub fn arcade() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arcade.glb").to_string_lossy().into_owned()
}
