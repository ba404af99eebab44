//! `lumel demo --gallery`: every figure of the paper's section 3 is written with its settings,
//! and the path-traced comparison holds.

use std::process::Command;

#[test]
fn the_gallery_writes_every_figure_with_its_settings() {
    let dir = tempfile::tempdir().unwrap();
    let (out, gallery) = (dir.path().join("demo"), dir.path().join("gallery"));
    // Cheap settings: direct light, one point a texel; the comparison bakes its own paper bake.
    let status = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .args(["demo", "--size", "96x54", "--bounces", "0", "--samples", "1", "--no-denoise", "-q"])
        .arg("--out")
        .arg(&out)
        .arg("--gallery")
        .arg(&gallery)
        .status()
        .unwrap();
    assert!(status.success());
    let figures = [
        "fig11-13-materials",
        "fig15-smoke",
        "fig16-lights",
        "fig17-tree-shadows",
        "fig18-lumel",
        "fig19-night",
        "fig20-reflections",
    ];
    let index = std::fs::read_to_string(gallery.join("index.md")).unwrap();
    for f in figures {
        let png = image::open(gallery.join(format!("{f}.png"))).unwrap().to_rgba8();
        // Not blank: some spread of luminance.
        let lum: Vec<u8> = png.pixels().map(|p| p[1]).collect();
        let (lo, hi) = (lum.iter().min().unwrap(), lum.iter().max().unwrap());
        assert!(hi - lo > 40, "{f}: flat image ({lo}..{hi})");
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(gallery.join(format!("{f}.json"))).unwrap())
                .unwrap();
        assert!(json["figure"].as_str().unwrap().starts_with("figure"), "{f}: {json}");
        assert!(json["bake"].is_object() && json["scene"].is_string(), "{f}: settings missing");
        assert!(index.contains(&format!("({f}.png)")), "index.md does not show {f}");
    }
    // The irradiance probes' figures: the stone ball in the sun and in the shade.
    for f in ["probes-sun", "probes-shade"] {
        let png = image::open(gallery.join(format!("{f}.png"))).unwrap().to_rgba8();
        let lum: Vec<u8> = png.pixels().map(|p| p[1]).collect();
        assert!(lum.iter().max().unwrap() - lum.iter().min().unwrap() > 40, "{f}: flat image");
        assert!(index.contains(&format!("({f}.png)")), "index.md does not show {f}");
    }
    // Made in a staging folder and moved into place: nothing of it is left.
    let left: Vec<_> = std::fs::read_dir(&gallery).unwrap().map(|e| e.unwrap().file_name()).collect();
    assert!(left.iter().all(|f| !f.to_string_lossy().starts_with(".lumel-gallery")), "{left:?}");
    for extra in ["fig15-sheet.png", "fig18-mitsuba.png", "fig18-difference.png", "fig18-reference.exr"] {
        assert!(gallery.join(extra).is_file(), "{extra} missing");
    }
    // Figure 18: the paper bake against Mitsuba's direct light, as tests/mitsuba.rs asserts.
    let fig18: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(gallery.join("fig18-lumel.json")).unwrap()).unwrap();
    let psnr = fig18["psnr_db"].as_f64().unwrap();
    assert!(psnr >= 40.0, "lumel vs Mitsuba: {psnr} dB");
    let ratio = fig18["mean_ratio_surfaces"].as_f64().unwrap();
    eprintln!("fig. 18, lumel vs Mitsuba 3: PSNR {psnr:.2} dB, mean radiance ratio {ratio:.4}");
    assert!((ratio - 1.0).abs() < 0.02, "mean radiance ratio {ratio}");
}
