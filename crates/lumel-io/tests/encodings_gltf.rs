//! A baked scene through the .glb in every lightmap encoding and back: the files written, the
//! page's values against the f16 source, the material multiplier, and errors naming the file.

mod common;

use common::baked_like_page;
use glam::{Vec2, Vec3};
use lumel_io::codec::psnr::{hdr_psnr, to_f16};
use lumel_io::gltf::export::{write_glb_with, ExportOptions, LightmapEncoding, RGBM_EXTENSION};
use lumel_io::{fs::output_set, gltf::import as gltf_import};
use lumel_scene::{EncodedPage, LightmapRef, Material, Mesh, Scene};
use std::path::Path;

/// A quad whose two halves have materials on one page, multipliers 1 and 2.
fn scene() -> Scene {
    let half = |name: &str, material: usize, x0: f32| Mesh {
        name: name.into(),
        material,
        positions: vec![Vec3::new(x0, 0.0, 0.0), Vec3::new(x0 + 1.0, 0.0, 0.0), Vec3::new(x0, 1.0, 0.0)],
        normals: vec![Vec3::Z; 3],
        uv0: vec![Vec2::ZERO; 3],
        uv1: Some(vec![Vec2::new(0.1, 0.1), Vec2::new(0.9, 0.1), Vec2::new(0.1, 0.9)]),
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let material = |name: &str, intensity| Material {
        name: name.into(),
        lightmap: Some(LightmapRef { page: 0, intensity }),
        ..Default::default()
    };
    Scene {
        name: "encodings".into(),
        meshes: vec![half("a", 0, 0.0), half("b", 1, 1.0)],
        materials: vec![material("one", 1.0), material("two", 2.0)],
        lightmaps: vec![baked_like_page()],
        ..Default::default()
    }
}

fn write(scene: &Scene, path: &Path, encoding: LightmapEncoding) -> Vec<String> {
    let report =
        write_glb_with(scene, path, &ExportOptions { lightmap_encoding: encoding, ..Default::default() })
            .unwrap();
    report.files.iter().map(|f| f.file_name().unwrap().to_string_lossy().into_owned()).collect()
}

fn json_of(path: &Path) -> serde_json::Value {
    let glb = std::fs::read(path).unwrap();
    let n = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&glb[20..20 + n]).unwrap()
}

#[test]
fn every_encoding_round_trips_within_its_stated_psnr() {
    let original = scene();
    let source: Vec<[f32; 3]> = original.lightmaps[0].texels.iter().map(|&t| to_f16(t)).collect();
    // (encoding, extension of the file beside the .glb, least mPSNR in dB against the f16 source)
    let cases = [
        (LightmapEncoding::Exr, Some("exr"), f64::INFINITY),
        (LightmapEncoding::ExrHalf, Some("exr"), f64::INFINITY),
        (LightmapEncoding::Ktx2, Some("ktx2"), 45.0),
        (LightmapEncoding::Rgbm, None, 45.0),
        (LightmapEncoding::Png, None, 20.0),
    ];
    for (encoding, ext, least) in cases {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("e.glb");
        let files = write(&original, &path, encoding);
        // The page's file is named by its content: `e.lightmap0.<hash>.<ext>`.
        let file = ext.map(|ext| {
            let bytes = std::fs::read(dir.path().join(&files[1])).unwrap();
            output_set::sidecar_name("e", "lightmap0", ext, &bytes)
        });
        let want: Vec<String> = ["e.glb".to_string()].into_iter().chain(file.clone()).collect();
        assert_eq!(files, want, "{encoding:?}");
        let file = file.as_deref();
        let json = json_of(&path);
        let m = &json["materials"][1];
        // Every encoding keeps what MOZ_lightmap viewers read: the sRGB PNG, page max × 2.
        let moz = m["extensions"]["MOZ_lightmap"]["intensity"].as_f64().unwrap() as f32;
        assert_eq!(moz, 2.0 * lumel_io::codec::hdr::page_intensity(&original.lightmaps[0]));
        assert_eq!(m["extras"]["lumel_lightmap_hdr"].as_str(), file);
        let rgbm = &m["extensions"][RGBM_EXTENSION];
        assert_eq!(!rgbm.is_null(), encoding == LightmapEncoding::Rgbm, "{encoding:?}: {rgbm}");
        let used = json["extensionsUsed"].as_array().unwrap();
        assert_eq!(used.iter().any(|u| u == RGBM_EXTENSION), encoding == LightmapEncoding::Rgbm);
        assert!(json.get("extensionsRequired").is_none());

        let back = gltf_import::load(&path).unwrap();
        let r = [back.materials[0].lightmap.unwrap(), back.materials[1].lightmap.unwrap()];
        let page = &back.lightmaps[r[0].page];
        // As the renderer holds it: rounded to half floats (the f32 EXR then equals the source).
        let held: Vec<[f32; 3]> = page.texels.iter().map(|&t| to_f16(t)).collect();
        let p = hdr_psnr(&[(&source, &held)]);
        assert!(p.mpsnr >= least, "{encoding:?}: {p:?}");
        match encoding {
            LightmapEncoding::Exr => assert_eq!(page.texels, original.lightmaps[0].texels),
            LightmapEncoding::ExrHalf => assert_eq!(page.texels, source),
            LightmapEncoding::Ktx2 => assert!(matches!(page.encoded, Some(EncodedPage::Bc6h(_)))),
            LightmapEncoding::Rgbm => assert!(matches!(page.encoded, Some(EncodedPage::Rgbm { .. }))),
            LightmapEncoding::Png => assert!(page.encoded.is_none()),
        }
        // One page with the multipliers 1 and 2, exactly; the 8-bit encodings whose range is
        // per material decode a page per material instead, each already scaled.
        if matches!(encoding, LightmapEncoding::Rgbm | LightmapEncoding::Png) {
            assert_eq!(back.lightmaps.len(), 2, "{encoding:?}");
            assert_eq!((r[0].intensity, r[1].intensity), (1.0, 1.0));
            let (a, b) = (&back.lightmaps[r[0].page].texels, &back.lightmaps[r[1].page].texels);
            assert!(a
                .iter()
                .zip(b)
                .all(|(a, b)| (0..3).all(|c| (b[c] - 2.0 * a[c]).abs() <= 1e-3 * b[c].max(1.0))));
        } else {
            assert_eq!(back.lightmaps.len(), 1, "{encoding:?}");
            assert_eq!((r[0].page, r[1].page), (0, 0));
            assert_eq!((r[0].intensity, r[1].intensity), (1.0, 2.0), "{encoding:?}");
        }
    }
}

#[test]
fn a_loaded_compressed_page_is_written_again_without_further_loss() {
    let dir = tempfile::tempdir().unwrap();
    for encoding in [LightmapEncoding::Ktx2, LightmapEncoding::Rgbm] {
        let first = dir.path().join("first.glb");
        let first_files = write(&scene(), &first, encoding);
        let back = gltf_import::load(&first).unwrap();
        let second = dir.path().join("second.glb");
        let second_files = write(&back, &second, encoding);
        let again = gltf_import::load(&second).unwrap();
        for (a, b) in back.lightmaps.iter().zip(&again.lightmaps) {
            assert_eq!(a.texels, b.texels, "{encoding:?}");
            assert_eq!(a.encoded, b.encoded, "{encoding:?}");
        }
        // The KTX2 page is written again byte for byte, so its name keeps its content hash.
        assert_eq!(first_files.len(), second_files.len(), "{encoding:?}");
        for (a, b) in first_files[1..].iter().zip(&second_files[1..]) {
            assert_eq!(a.strip_prefix("first."), b.strip_prefix("second."));
            assert_eq!(
                std::fs::read(dir.path().join(a)).unwrap(),
                std::fs::read(dir.path().join(b)).unwrap()
            );
        }
    }
}

#[test]
fn broken_pages_are_errors_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("k.glb");
    let name = write(&scene(), &path, LightmapEncoding::Ktx2).remove(1);
    assert!(name.starts_with("k.lightmap0.") && name.ends_with(".ktx2"), "{name}");
    let ktx2 = dir.path().join(&name);
    let bytes = std::fs::read(&ktx2).unwrap();
    std::fs::write(&ktx2, &bytes[..bytes.len() / 2]).unwrap();
    let e = common::err_text(gltf_import::load(&path), "k.glb");
    assert!(e.contains(&name) && e.contains("not a valid KTX2 file"), "{e}");
    std::fs::remove_file(&ktx2).unwrap();
    let e = common::err_text(gltf_import::load(&path), "k.glb");
    assert!(e.contains(&name), "{e}");

    // An RGBM extension without its range.
    let path = dir.path().join("r.glb");
    write(&scene(), &path, LightmapEncoding::Rgbm);
    let glb = std::fs::read(&path).unwrap();
    let n = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json = json_of(&path);
    json["materials"][0]["extensions"][RGBM_EXTENSION].as_object_mut().unwrap().remove("range");
    let broken = dir.path().join("norange.glb");
    std::fs::write(&broken, common::glb_bytes(&json, &glb[20 + n + 8..])).unwrap();
    let e = common::err_text(gltf_import::load(&broken), "norange.glb");
    assert!(e.contains(RGBM_EXTENSION) && e.contains("range"), "{e}");
}
