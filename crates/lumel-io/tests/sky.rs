//! Sky light: environment maps from .hdr/.exr files, `--sky` values, the glTF `lumel_sky` extras.

use glam::{Vec2, Vec3};
use lumel_io::gltf::export::write_glb;
use lumel_io::{codec::hdr, gltf::import as gltf_import, parse_sky};
use lumel_scene::*;
use std::path::Path;

fn gradient(w: u32, h: u32) -> Vec<[f32; 3]> {
    (0..w * h).map(|i| [(i % w) as f32 * 0.25, (i / w) as f32 * 2.0, 100.0 + i as f32]).collect()
}

fn write_hdr(path: &Path, w: u32, h: u32, texels: &[[f32; 3]]) {
    let px: Vec<image::Rgb<f32>> = texels.iter().map(|t| image::Rgb(*t)).collect();
    let f = std::fs::File::create(path).unwrap();
    image::codecs::hdr::HdrEncoder::new(f).encode(&px, w as usize, h as usize).unwrap();
}

#[test]
fn radiance_hdr_reads_with_its_orientation() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("sky.hdr");
    let texels = gradient(8, 4);
    write_hdr(&path, 8, 4, &texels);
    let map = lumel_io::sky::read_environment(&path, 2.0).unwrap();
    assert_eq!((map.width, map.height, map.intensity), (8, 4, 2.0));
    for (a, b) in map.texels.iter().zip(&texels) {
        for c in 0..3 {
            // RGBE keeps 8 bits of mantissa per channel under a shared exponent.
            assert!((a[c] - b[c]).abs() <= b[0].max(b[1]).max(b[2]) / 128.0, "{a:?} vs {b:?}");
        }
    }
    // Row 0 is the zenith; the centre column looks towards +X, the left edge towards −X.
    assert!(EnvironmentMap::direction(0.5, 0.0).abs_diff_eq(Vec3::Y, 1e-6));
    assert!(EnvironmentMap::direction(0.5, 0.5).abs_diff_eq(Vec3::X, 1e-6));
    assert!(EnvironmentMap::direction(0.0, 0.5).abs_diff_eq(Vec3::NEG_X, 1e-6));
    assert!(EnvironmentMap::direction(0.25, 0.5).abs_diff_eq(Vec3::NEG_Z, 1e-6));
    assert!(EnvironmentMap::direction(0.75, 0.5).abs_diff_eq(Vec3::Z, 1e-6));
    for (u, v) in [(0.1, 0.2), (0.6, 0.7), (0.9, 0.45)] {
        let (bu, bv) = EnvironmentMap::uv(EnvironmentMap::direction(u, v));
        assert!((bu - u).abs() < 1e-5 && (bv - v).abs() < 1e-5, "({u}, {v}) → ({bu}, {bv})");
    }
    let up = map.radiance(Vec3::new(0.01, 1.0, 0.0).normalize());
    assert_eq!(up, Vec3::from(map.texels[4]) * 2.0);
}

#[test]
fn sky_values_parse() {
    assert_eq!(parse_sky("1, 2,3", 2.0).unwrap(), Some(Sky::Uniform(Vec3::new(2.0, 4.0, 6.0))));
    assert_eq!(parse_sky("none", 1.0).unwrap(), None);
    let e = parse_sky("-1,0,0", 1.0).unwrap_err().to_string();
    assert!(
        e.contains("-1,0,0") && e.contains("sky colour component 0, -1, is not a finite number ≥ 0"),
        "{e}"
    );
    let e = parse_sky("1,2,3", f32::NAN).unwrap_err().to_string();
    assert!(e.contains("intensity"), "{e}");
    let e = parse_sky("nowhere/sky.hdr", 1.0).unwrap_err().to_string();
    assert!(e.contains("nowhere/sky.hdr"), "{e}");
    let e = parse_sky("sky.png", 1.0).unwrap_err().to_string();
    assert!(e.contains("sky.png") && e.contains(".hdr or .exr"), "{e}");
}

#[test]
fn a_corrupt_or_negative_map_is_refused_with_its_name() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.hdr");
    std::fs::write(&path, b"#?RADIANCE\nnot really").unwrap();
    let e = lumel_io::sky::read_environment(&path, 1.0).unwrap_err().to_string();
    assert!(e.contains("bad.hdr") && e.contains("Radiance HDR"), "{e}");
    let path = dir.path().join("neg.exr");
    let mut lm = Lightmap::new(2, 1, LightmapFilter::Nearest);
    lm.texels[1] = [1.0, -2.0, 0.0];
    hdr::write_exr(&path, &lm).unwrap();
    let e = lumel_io::sky::read_environment(&path, 1.0).unwrap_err().to_string();
    assert!(e.contains("neg.exr") && e.contains("(1, 0)"), "{e}");
}

fn one_triangle(sky: Option<Sky>) -> Scene {
    let mesh = Mesh {
        name: "tri".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::Z],
        normals: vec![Vec3::Y; 3],
        uv0: vec![Vec2::ZERO; 3],
        indices: vec![0, 2, 1],
        ..Default::default()
    };
    Scene {
        name: "s".into(),
        meshes: vec![mesh],
        materials: vec![Material::default()],
        sky,
        ..Default::default()
    }
}

#[test]
fn the_sky_survives_a_gltf_round_trip() {
    let dir = tempfile::tempdir().unwrap();
    let map = EnvironmentMap { width: 8, height: 4, texels: gradient(8, 4), intensity: 3.5 };
    for sky in [Sky::Uniform(Vec3::new(250.0, 310.0, 400.0)), Sky::Map(map)] {
        let path = dir.path().join("out.glb");
        let report = write_glb(&one_triangle(Some(sky.clone())), &path).unwrap();
        let back = gltf_import::load(&path).unwrap();
        assert_eq!(back.sky, Some(sky.clone()));
        if matches!(sky, Sky::Map(_)) {
            let sky = report.files.last().unwrap();
            let name =
                lumel_io::fs::output_set::sidecar_name("out", "sky", "exr", &std::fs::read(sky).unwrap());
            assert_eq!(sky, &dir.path().join(name), "{:?}", report.files);
        }
    }
    let path = dir.path().join("none.glb");
    write_glb(&one_triangle(None), &path).unwrap();
    assert_eq!(gltf_import::load(&path).unwrap().sky, None);
}

#[test]
fn a_missing_sky_file_names_the_gltf_and_the_uri() {
    let dir = tempfile::tempdir().unwrap();
    let map = EnvironmentMap { width: 2, height: 1, texels: vec![[1.0; 3]; 2], intensity: 1.0 };
    let path = dir.path().join("out.glb");
    let report = write_glb(&one_triangle(Some(Sky::Map(map))), &path).unwrap();
    let sky = report.files.last().unwrap();
    std::fs::remove_file(sky).unwrap();
    let e = gltf_import::load(&path).unwrap_err().to_string();
    let name = sky.file_name().unwrap().to_str().unwrap();
    assert!(e.contains("out.glb") && e.contains("lumel_sky") && e.contains(name), "{e}");
}
