//! lumel against independent Mitsuba 3 renders of the Cornell box (`tools/mitsuba_cornell.py`,
//! committed as linear EXR in tests/reference), through `lumel compare` (lavapipe).

use std::path::{Path, PathBuf};
use std::process::Command;

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference").join(name)
}

/// `lumel compare <scene> --reference <name> --json` → its figures.
fn compare(scene: &str, name: &str, extra: &[&str]) -> serde_json::Value {
    let r = reference(name);
    let mut args = vec!["compare", scene, "--reference", r.to_str().unwrap(), "--json", "-q"];
    args.extend(extra);
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(&args).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "lumel compare failed: {stderr}");
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON on stdout");
    eprintln!("{name}: {json}");
    json
}

fn f(j: &serde_json::Value, key: &str) -> f64 {
    j[key].as_f64().unwrap_or_else(|| panic!("{key} missing in {j}"))
}

/// The sanity check of geometry, camera, reflectances and units: Mitsuba with lumel's own
/// 4×4 point lights, one bounce (`--mode direct-points`), against lumel's direct-only bake.
/// What differs is lightmap resolution and the pixel sampling of edges.
#[test]
fn direct_light_matches_mitsuba_with_the_same_point_lights() {
    let j = compare("builtin:cornell-points", "cornell-mitsuba-direct.exr", &["--paper-bake"]);
    assert_eq!((j["width"].as_u64(), j["height"].as_u64()), (Some(256), Some(256)));
    assert!(f(&j, "psnr_db") >= 45.0, "direct light vs Mitsuba: {} dB", f(&j, "psnr_db"));
    let ratio = f(&j, "mean_ratio_surfaces");
    assert!((ratio - 1.0).abs() < 0.01, "lumel/Mitsuba mean radiance {ratio}");
}

/// The global-illumination reference (the area light, 64 bounces): lumel's bake at its defaults
/// (every bounce, 5.4 mm texels from the texel density's floor) reaches 38 dB and the
/// reference's mean radiance within 2 % (42.7 dB and 0.998 when recorded); its direct light
/// alone against Mitsuba's one-bounce render of the same area light checks the light sampling
/// (42.2 dB).
#[test]
fn global_illumination_matches_mitsuba() {
    let j = compare("builtin:cornell", "cornell-mitsuba.exr", &[]);
    assert!(f(&j, "psnr_db") >= 38.0, "GI vs Mitsuba at the defaults: {} dB", f(&j, "psnr_db"));
    assert!((f(&j, "mean_ratio_surfaces") - 1.0).abs() < 0.02, "mean ratio {}", f(&j, "mean_ratio_surfaces"));
    let direct = ["--texel-size", "0.005", "--bounces", "0"];
    let j = compare("builtin:cornell", "cornell-mitsuba-area-direct.exr", &direct);
    assert!(f(&j, "psnr_db") >= 38.0, "area light vs Mitsuba: {} dB", f(&j, "psnr_db"));
    assert!((f(&j, "mean_ratio_surfaces") - 1.0).abs() < 0.02, "mean ratio {}", f(&j, "mean_ratio_surfaces"));
}

/// A closed room as a user brings it: made in Blender and exported by Blender's glTF exporter
/// (`tools/blender_closed_room.py`; walls of albedo 0.7, two point lights, no area light). Its
/// reference is Mitsuba's path tracer with the file's own point lights and every bounce
/// (`--mode gi-lights`, 8192 samples a pixel, its own noise about 49.6 dB). lumel's bake at its
/// defaults must reach 38 dB and the reference's mean radiance within 2 % (44.5 dB and 0.994
/// when recorded; 204,578 texels at 2 cm, 19 bounces, 3.6–4.0 s on 2 cores in a release build).
#[test]
fn a_closed_room_from_blender_matches_mitsuba_at_the_defaults() {
    let room = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/closed-room.glb");
    let j = compare(room.to_str().unwrap(), "closed-room-mitsuba.exr", &[]);
    assert!(f(&j, "psnr_db") >= 38.0, "closed room vs Mitsuba at the defaults: {} dB", f(&j, "psnr_db"));
    let ratio = f(&j, "mean_ratio_surfaces");
    assert!((ratio - 1.0).abs() < 0.02, "closed room: lumel/Mitsuba mean radiance {ratio}");
}
