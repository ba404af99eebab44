//! lumel against independent Mitsuba 3 renders of the Cornell box (`tools/mitsuba_cornell.py`,
//! committed as linear EXR in tests/reference), through `lumel compare` (lavapipe).

use std::path::{Path, PathBuf};
use std::process::Command;

fn reference(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference").join(name)
}

/// `lumel compare builtin:cornell --reference <name> --json` → its figures.
fn compare(name: &str, extra: &[&str]) -> serde_json::Value {
    let r = reference(name);
    let mut args = vec!["compare", "builtin:cornell", "--reference", r.to_str().unwrap(), "--json", "-q"];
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
    let j = compare("cornell-mitsuba-direct.exr", &[]);
    assert_eq!((j["width"].as_u64(), j["height"].as_u64()), (Some(256), Some(256)));
    assert!(f(&j, "psnr_db") >= 45.0, "direct light vs Mitsuba: {} dB", f(&j, "psnr_db"));
    let ratio = f(&j, "mean_ratio_surfaces");
    assert!((ratio - 1.0).abs() < 0.01, "lumel/Mitsuba mean radiance {ratio}");
}

/// The global-illumination reference (the area light, 64 bounces) and its one-bounce part.
/// lumel bakes direct light from the point-light stand-ins only, so both are far from the
/// 40 dB goal (13.7 and 13.6 dB when recorded); the test keeps the harness running and the
/// numbers from getting worse. Raise the floors as the area light and GI land.
#[test]
fn global_illumination_references_are_compared() {
    for name in ["cornell-mitsuba.exr", "cornell-mitsuba-area-direct.exr"] {
        let j = compare(name, &[]);
        let psnr = f(&j, "psnr_db");
        assert!(psnr.is_finite() && psnr >= 12.0, "{name}: {psnr} dB");
    }
}
