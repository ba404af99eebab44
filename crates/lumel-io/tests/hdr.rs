//! EXR pages, the PNG + intensity lightmap encoding and the preview tonemap.

use lumel_io::codec::hdr::*;
use lumel_scene::{Lightmap, LightmapFilter};

fn page() -> Lightmap {
    let mut lm = Lightmap::new(5, 3, LightmapFilter::Bilinear);
    for (i, t) in lm.texels.iter_mut().enumerate() {
        *t = [i as f32 * 1.7, 1e-4 * i as f32, 1000.0 / (i as f32 + 1.0)];
    }
    lm
}

#[test]
fn exr_round_trip_is_exact() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("page.exr");
    let lm = page();
    write_exr(&path, &lm).unwrap();
    let back = read_exr(&path).unwrap();
    assert_eq!((back.width, back.height), (5, 3));
    assert_eq!(back.texels, lm.texels);
    assert_eq!(back.filter, LightmapFilter::Nearest, "read_exr defaults to nearest");
    // Written atomically: no temporary file left beside it.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn read_exr_errors_name_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("junk.exr");
    let missing = read_exr(&path).unwrap_err().to_string();
    assert!(missing.contains("junk.exr"), "{missing}");
    std::fs::write(&path, b"not an exr").unwrap();
    let junk = read_exr(&path).unwrap_err().to_string();
    assert!(junk.contains("junk.exr") && junk.contains("cannot decode EXR"), "{junk}");
}

#[test]
fn write_exr_rejects_malformed_page() {
    let dir = tempfile::tempdir().unwrap();
    let mut lm = page();
    lm.texels.pop();
    let err = write_exr(&dir.path().join("bad.exr"), &lm).unwrap_err().to_string();
    assert!(err.contains("lightmap is 5x3 but holds 14 texels"), "{err}");
}

#[test]
fn png_encoding_keeps_values_within_one_8_bit_step() {
    let lm = page();
    let (png, intensity) = encode_lightmap_png(&lm);
    assert_eq!(intensity, 1000.0, "largest channel on the page");
    let img = image::load_from_memory(&png).unwrap();
    assert_eq!(img.color(), image::ColorType::Rgb8);
    let rgba = img.to_rgba8();
    let back = decode_lightmap_rgba8(5, 3, rgba.as_raw(), intensity, LightmapFilter::Nearest);
    let tol = 0.5 / 255.0 * 2.3 * intensity;
    for (a, b) in lm.texels.iter().zip(&back.texels) {
        for c in 0..3 {
            assert!((a[c] - b[c]).abs() <= tol, "{} vs {}", a[c], b[c]);
        }
    }
    assert_eq!(back.texels[0][2], 1000.0, "maximum survives exactly");
}

#[test]
fn black_page_has_intensity_one() {
    let lm = Lightmap::new(2, 2, LightmapFilter::Nearest);
    assert_eq!(page_intensity(&lm), 1.0);
    let (png, intensity) = encode_lightmap_png(&lm);
    assert_eq!(intensity, 1.0);
    assert!(image::load_from_memory(&png).unwrap().to_rgb8().iter().all(|&b| b == 0));
}

#[test]
fn tonemap_ignores_the_hottest_percent() {
    let mut lm = Lightmap::new(10, 10, LightmapFilter::Nearest);
    for t in lm.texels.iter_mut() {
        *t = [2.0, 1.0, 0.0];
    }
    lm.texels[0] = [5000.0, 5000.0, 5000.0];
    let rgb = image::load_from_memory(&tonemap_png(&lm)).unwrap().to_rgb8();
    // 99th percentile is 2.0: ordinary texels map to white red, half green (sRGB 188).
    assert_eq!(rgb.get_pixel(5, 5).0, [255, 188, 0]);
    assert_eq!(rgb.get_pixel(0, 0).0, [255, 255, 255]);
}

#[test]
fn srgb_curve_round_trips() {
    for i in 0..=255u8 {
        let s = i as f32 / 255.0;
        assert!((linear_to_srgb(srgb_to_linear(s)) - s).abs() < 1e-5);
    }
    assert_eq!(linear_to_srgb(2.0), linear_to_srgb(1.0));
}
