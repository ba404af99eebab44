//! Directional lightmap pages through glTF export and import.

mod common;

use glam::{Vec2, Vec3, Vec4};
use lumel_io::gltf::export::{write_glb, write_glb_with, ExportOptions, LightmapEncoding};
use lumel_io::{codec::hdr, gltf::import as gltf_import};
use lumel_scene::*;

/// Two pages of different sizes, each with a direction page, for two materials.
fn scene() -> Scene {
    let mut small = page(2, 3, 0.5);
    small.filter = LightmapFilter::Nearest;
    let floor = Mesh {
        name: "floor".into(),
        positions: vec![Vec3::ZERO, Vec3::X, Vec3::new(1.0, 0.0, -1.0)],
        normals: vec![Vec3::Y; 3],
        uv0: vec![Vec2::ZERO; 3],
        uv1: Some(vec![Vec2::new(0.1, 0.1), Vec2::new(0.9, 0.1), Vec2::new(0.9, 0.9)]),
        indices: vec![0, 1, 2],
        ..Default::default()
    };
    let lit = |page| Material { lightmap: Some(LightmapRef { page, intensity: 1.0 }), ..Default::default() };
    Scene {
        meshes: vec![floor.clone(), Mesh { material: 1, ..floor }],
        materials: vec![lit(0), lit(1)],
        lightmaps: vec![page(4, 2, 0.1), small],
        ..Default::default()
    }
}

fn page(w: u32, h: u32, z: f32) -> Lightmap {
    let n = (w * h) as usize;
    let mut lm = Lightmap::new(w, h, LightmapFilter::Bilinear);
    lm.texels.iter_mut().enumerate().for_each(|(i, t)| *t = [i as f32, 2.0, 0.5]);
    lm.direction = Some(
        (0..n)
            .map(|i| {
                let d = Vec3::new(i as f32 - 3.0, 1.0 + 0.37 * i as f32, z).normalize();
                d.extend(i as f32 / (n - 1) as f32).to_array()
            })
            .collect(),
    );
    lm
}

#[test]
fn direction_pages_round_trip_exactly() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("d.glb");
    let s = scene();
    let exact = ExportOptions { lightmap_encoding: LightmapEncoding::Exr, ..Default::default() };
    let report = write_glb_with(&s, &path, &exact).unwrap();
    // Each EXR is named by its kind and its content's hash.
    let names: Vec<_> = report.files.iter().map(|f| f.file_name().unwrap().to_str().unwrap()).collect();
    assert_eq!(names[0], "d.glb");
    for (f, kind) in
        report.files[1..].iter().zip(["lightmap0", "lightmap1", "lightmap0.dir", "lightmap1.dir"])
    {
        let want = lumel_io::fs::output_set::sidecar_name("d", kind, "exr", &std::fs::read(f).unwrap());
        assert_eq!(f, &dir.path().join(want));
    }
    let exr = report.files[3].clone();
    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.lightmaps.len(), 2);
    for (m, original) in back.materials.iter().zip(&s.materials) {
        let (a, b) =
            (&back.lightmaps[m.lightmap.unwrap().page], &s.lightmaps[original.lightmap.unwrap().page]);
        assert_eq!((a.width, a.height, &a.texels), (b.width, b.height, &b.texels));
        assert_eq!(a.direction, b.direction);
    }

    // The extras name both the EXR and the PNG inside the .glb.
    let glb = std::fs::read(&path).unwrap();
    let len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + len]).unwrap();
    let extras = &json["materials"][0]["extras"]["lumel_lightmap_direction"];
    assert_eq!(extras["uri"].as_str().unwrap(), exr.file_name().unwrap().to_str().unwrap());
    assert_eq!(extras["texCoord"], 1);
    let texture = extras["index"].as_u64().unwrap() as usize;
    assert_eq!(json["textures"][texture]["name"], "lightmap0.dir");

    // Without the EXR's uri the 8-bit texture in the .glb is read.
    let mut stripped = json.clone();
    for m in stripped["materials"].as_array_mut().unwrap() {
        m["extras"]["lumel_lightmap_direction"].as_object_mut().unwrap().remove("uri");
    }
    let png_path = dir.path().join("png.glb");
    std::fs::write(&png_path, common::glb_bytes(&stripped, &glb[20 + len + 8..])).unwrap();
    let png = gltf_import::load(&png_path).unwrap();
    let pairs =
        png.lightmaps[0].direction.as_ref().unwrap().iter().zip(s.lightmaps[0].direction.as_ref().unwrap());
    for (a, b) in pairs {
        assert!((Vec4::from(*a) - Vec4::from(*b)).abs().max_element() < 0.01, "{a:?} vs {b:?}");
    }

    // A missing direction file is an error naming the .glb.
    std::fs::remove_file(&exr).unwrap();
    let text = gltf_import::load(&path).unwrap_err().to_string();
    assert!(text.contains("d.glb") && text.contains("lumel_lightmap_direction"), "{text}");

    // Without direction, no file and no extras.
    let mut plain = scene();
    plain.lightmaps.iter_mut().for_each(|l| l.direction = None);
    let report = write_glb(&plain, &path).unwrap();
    assert_eq!(report.files.len(), 3);
    assert!(gltf_import::load(&path).unwrap().lightmaps[0].direction.is_none());
}

#[test]
fn direction_png_encoding_is_close() {
    let lm = &scene().lightmaps[0];
    let bytes = hdr::direction_rgba8(lm).unwrap();
    assert_eq!(bytes.len(), 4 * lm.texels.len());
    for (a, b) in lm.direction.as_ref().unwrap().iter().zip(hdr::decode_direction_rgba8(&bytes)) {
        let (a, b) = (Vec4::from(*a), Vec4::from(b));
        assert!((a - b).abs().max_element() < 0.01, "{a} vs {b}");
    }
}

#[test]
fn malformed_direction_pages_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.glb");
    let mut s = scene();
    s.lightmaps[0].direction.as_mut().unwrap().pop();
    let text = write_glb(&s, &path).unwrap_err().to_string();
    assert!(text.contains("bad.glb") && text.contains("direction"), "{text}");
    let mut s = scene();
    s.lightmaps[0].direction.as_mut().unwrap()[3][1] = f32::NAN;
    assert!(write_glb(&s, &path).is_err());
}

#[test]
fn the_per_material_choice_round_trips_and_a_bad_one_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let mut s = scene();
    s.materials[1].directional_lightmap = true;
    s.materials.push(Material { name: "unlit".into(), directional_lightmap: true, ..Default::default() });
    let path = dir.path().join("d.glb");
    write_glb(&s, &path).unwrap();
    let back = gltf_import::load(&path).unwrap();
    let flags: Vec<bool> = back.materials.iter().map(|m| m.directional_lightmap).collect();
    assert_eq!(flags, [false, true, true]);
    let json = r#"{"asset":{"version":"2.0"},"materials":[{"extras":{"lumel_directional_lightmap":"yes"}}]}"#;
    let bad = dir.path().join("bad.gltf");
    std::fs::write(&bad, json).unwrap();
    let e = gltf_import::load(&bad).unwrap_err().to_string();
    assert!(e.contains("bad.gltf") && e.contains("lumel_directional_lightmap"), "{e}");
}
