//! Scene → write_glb → gltf_import::load keeps geometry, materials, lightmaps, lights, camera.

mod common;

use glam::{Vec2, Vec3, Vec4};
use lumel_io::gltf::export::{write_glb, write_glb_with, ExportOptions, LightmapEncoding};
use lumel_io::{fs::output_set, gltf::import as gltf_import};
use lumel_scene::*;

fn lightmap() -> Lightmap {
    let mut lm = Lightmap::new(8, 8, LightmapFilter::Nearest);
    for (i, t) in lm.texels.iter_mut().enumerate() {
        let x = i as f32;
        *t = [x * 50.0 / 63.0, (x * 0.37).sin().abs() * 3.0, if i % 5 == 0 { 0.0 } else { 0.01 * x }];
    }
    lm.texels[63] = [50.0, 12.5, 0.001];
    lm.ao = Some((0..64).map(|i| i as f32 / 63.0).collect());
    lm
}

fn scene() -> Scene {
    let floor = Mesh {
        name: "floor".into(),
        material: 0,
        positions: vec![
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, 1.0),
            Vec3::new(-1.0, 0.0, 1.0),
        ],
        normals: vec![Vec3::Y; 4],
        uv0: vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(0.0, 1.0)],
        uv1: Some(vec![
            Vec2::new(0.0625, 0.0625),
            Vec2::new(0.4375, 0.0625),
            Vec2::new(0.4375, 0.4375),
            Vec2::new(0.0625, 0.4375),
        ]),
        colors: None,
        tangents: None,
        indices: vec![0, 2, 1, 0, 3, 2],
        texel_size: None,
        ..Default::default()
    };
    let wall = Mesh {
        name: "wall".into(),
        material: 1,
        positions: vec![
            Vec3::new(-1.0, 0.0, -1.0),
            Vec3::new(1.0, 0.0, -1.0),
            Vec3::new(0.1234567, 1.7654321, -1.0),
        ],
        normals: vec![Vec3::Z; 3],
        uv0: vec![Vec2::ZERO; 3],
        uv1: Some(vec![Vec2::new(0.5625, 0.5625), Vec2::new(0.9375, 0.5625), Vec2::new(0.7, 0.9375)]),
        colors: None,
        tangents: None,
        indices: vec![0, 1, 2],
        texel_size: None,
        ..Default::default()
    };
    let texture = Texture {
        name: "checker".into(),
        width: 4,
        height: 4,
        srgb: true,
        rgba8: (0..64).map(|i| (i * 37 % 256) as u8).collect(),
    };
    let textured = Material {
        name: "textured".into(),
        base_color: Vec4::new(0.9, 0.8, 0.7, 1.0),
        base_color_texture: Some(TextureRef {
            texture: 0,
            tex_coord: 0,
            transform: UvTransform {
                offset: Vec2::new(0.25, 0.5),
                rotation: 0.3,
                scale: Vec2::new(2.0, 3.0),
            },
        }),
        double_sided: true,
        lightmap: Some(LightmapRef { page: 0, intensity: 1.0 }),
        ..Default::default()
    };
    let glowing = Material {
        name: "glowing".into(),
        base_color: Vec4::new(0.2, 0.4, 0.6, 0.5),
        alpha_mode: AlphaMode::Mask(0.3),
        emissive: Vec3::new(4.0, 2.0, 0.0),
        lightmap: Some(LightmapRef { page: 0, intensity: 2.0 }),
        ..Default::default()
    };
    let light = |name: &str, kind, intensity, position, direction: Vec3| Light {
        name: name.into(),
        kind,
        color: Vec3::new(1.0, 0.9, 0.8),
        intensity,
        range: None,
        position,
        direction: direction.normalize(),
        radius: 0.0,
        ..Default::default()
    };
    let mut point = light("bulb", LightKind::Point, 120.0, Vec3::new(0.0, 1.5, 0.0), Vec3::NEG_Z);
    point.range = Some(10.0);
    point.radius = 0.05;
    let panel = LightKind::Rect { width: 0.6, height: 0.25, right: Vec3::new(0.0, 0.0, 1.0) };
    let lights = vec![
        point,
        light("panel", panel, 2000.0, Vec3::new(0.5, 2.5, 0.0), Vec3::NEG_Y),
        light(
            "disk",
            LightKind::Disk { radius: 0.2 },
            800.0,
            Vec3::new(-0.5, 2.0, 1.0),
            Vec3::new(0.3, -1.0, 0.1),
        ),
        light(
            "spot",
            LightKind::Spot { inner_cone: 0.3, outer_cone: 0.6 },
            500.0,
            Vec3::new(1.0, 2.0, 3.0),
            Vec3::new(-0.2, -1.0, -0.4),
        ),
        light("sun", LightKind::Directional, 3.5, Vec3::ZERO, Vec3::new(1.0, -2.0, 0.5)),
    ];
    let mut camera = Camera::look_at("eye", Vec3::new(0.0, 1.0, 4.0), Vec3::new(0.0, 1.0, 0.0), 0.8);
    camera.znear = 0.1;
    camera.zfar = 50.0;
    Scene {
        name: "roundtrip".into(),
        meshes: vec![floor, wall],
        materials: vec![textured, glowing],
        textures: vec![texture],
        lights,
        cameras: vec![camera],
        lightmaps: vec![lightmap()],
        ..Default::default()
    }
}

/// The exact f32 EXR pages (the default is BC6H KTX2, tested in `encodings_gltf.rs`).
fn exr() -> ExportOptions {
    ExportOptions { lightmap_encoding: LightmapEncoding::Exr, ..Default::default() }
}

fn close(a: Vec3, b: Vec3, eps: f32) -> bool {
    (a - b).abs().max_element() <= eps
}

/// Half an 8-bit step of the sRGB curve at its steepest (decode slope ≤ 2.3 at 1.0), × intensity.
fn quant_tolerance(intensity: f32) -> f32 {
    0.5 / 255.0 * 2.3 * intensity + 1e-6
}

#[test]
fn glb_round_trip_keeps_everything() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.glb");
    let original = scene();
    let report = write_glb_with(&original, &path, &exr()).unwrap();
    // The page's EXR is named by its content.
    let exr = report.files[1].clone();
    let name = output_set::sidecar_name("room", "lightmap0", "exr", &std::fs::read(&exr).unwrap());
    assert_eq!(report.files, vec![path.clone(), dir.path().join(name)]);
    let on_disk: u64 = report.files.iter().map(|f| std::fs::metadata(f).unwrap().len()).sum();
    assert_eq!(report.bytes, on_disk);

    let back = gltf_import::load(&path).unwrap();
    assert_eq!(back.name, "room");
    assert_eq!(back.triangle_count(), original.triangle_count());
    assert_eq!(back.degenerate_triangles, 0);
    for (a, b) in original.meshes.iter().zip(&back.meshes) {
        assert_eq!(a.name, b.name);
        assert_eq!(a.material, b.material);
        assert_eq!(a.indices, b.indices);
        for (p, q) in a.positions.iter().zip(&b.positions) {
            assert!(close(*p, *q, 1e-6), "{p} vs {q}");
        }
        for (n, m) in a.normals.iter().zip(&b.normals) {
            assert!(close(*n, *m, 1e-6));
        }
        assert_eq!(a.uv0, b.uv0);
        assert_eq!(a.uv1, b.uv1, "uv1 must round-trip bit for bit");
    }

    // Materials and the transformed texture binding.
    assert_eq!(back.materials.len(), 2);
    let (m0, m1) = (&back.materials[0], &back.materials[1]);
    assert_eq!(m0.base_color, original.materials[0].base_color);
    assert_eq!(m0.base_color_texture, original.materials[0].base_color_texture);
    assert!(m0.double_sided && !m1.double_sided);
    assert_eq!(m1.alpha_mode, AlphaMode::Mask(0.3));
    assert_eq!(m1.base_color, Vec4::new(0.2, 0.4, 0.6, 0.5));
    assert!(close(m1.emissive, Vec3::new(4.0, 2.0, 0.0), 1e-6), "emissive strength {}", m1.emissive);
    let t = &back.textures[0];
    assert_eq!((t.width, t.height, t.srgb), (4, 4, true));
    assert_eq!(t.rgba8, original.textures[0].rgba8);

    // Lightmap: exact through the EXR; both materials share the page, each with its multiplier.
    assert_eq!(back.lightmaps.len(), 1);
    assert_eq!(back.lightmaps[0].texels, original.lightmaps[0].texels);
    assert_eq!((back.lightmaps[0].width, back.lightmaps[0].height), (8, 8));
    assert_eq!(back.lightmaps[0].filter, LightmapFilter::Nearest);
    // The AO channel travels as the occlusion texture on TEXCOORD_1, 8 bits.
    let (ao, ao_back) = (original.lightmaps[0].ao.as_ref().unwrap(), back.lightmaps[0].ao.as_ref().unwrap());
    assert!(ao.iter().zip(ao_back).all(|(a, b)| (a - b).abs() <= 0.5 / 255.0 + 1e-6));
    assert_eq!(m0.lightmap, Some(LightmapRef { page: 0, intensity: 1.0 }));
    let r1 = m1.lightmap.unwrap();
    assert_eq!(r1.page, 0);
    assert!((r1.intensity - 2.0).abs() < 1e-6);

    // Lights and camera.
    assert_eq!(back.lights.len(), 5);
    for (a, b) in original.lights.iter().zip(&back.lights) {
        assert_eq!(a.name, b.name);
        match (a.kind, b.kind) {
            (LightKind::Rect { width, height, right }, LightKind::Rect { width: w, height: h, right: r }) => {
                assert!((width - w).abs() < 1e-6 && (height - h).abs() < 1e-6, "{w} × {h}");
                assert!(close(right, r, 1e-5), "{right} vs {r}");
            }
            (LightKind::Disk { radius }, LightKind::Disk { radius: r }) => assert!((radius - r).abs() < 1e-6),
            (ka, kb) => assert_eq!(ka, kb),
        }
        assert_eq!(a.radius, b.radius);
        assert_eq!(a.intensity, b.intensity);
        assert_eq!(a.color, b.color);
        assert_eq!(a.range, b.range);
        assert!(close(a.position, b.position, 1e-6));
        assert!(close(a.direction, b.direction, 1e-5), "{}: {} vs {}", a.name, a.direction, b.direction);
    }
    let (c, d) = (&original.cameras[0], &back.cameras[0]);
    assert!(close(c.position, d.position, 1e-6));
    assert!(close(c.forward, d.forward, 1e-5));
    assert!(close(c.up, d.up, 1e-5));
    assert_eq!((c.yfov, c.znear, c.zfar), (d.yfov, d.znear, d.zfar));
}

#[test]
fn glb_json_declares_moz_lightmap_and_nearest_sampler() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.glb");
    write_glb_with(&scene(), &path, &exr()).unwrap();
    let glb = std::fs::read(&path).unwrap();
    assert_eq!(&glb[0..4], b"glTF");
    assert_eq!(u32::from_le_bytes(glb[8..12].try_into().unwrap()) as usize, glb.len());
    assert_eq!(glb.len() % 4, 0);
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    assert_eq!(json_len % 4, 0);
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    let used: Vec<&str> =
        json["extensionsUsed"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    for ext in ["MOZ_lightmap", "KHR_texture_transform", "KHR_materials_emissive_strength"] {
        assert!(used.contains(&ext), "{ext} missing from {used:?}");
    }
    // The lights are baked: none is left active, each node keeps its light in its extras.
    assert!(!used.contains(&"KHR_lights_punctual"), "baked lights left active: {used:?}");
    assert!(json["extensions"].get("KHR_lights_punctual").is_none());
    let baked: Vec<&serde_json::Value> = json["nodes"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|n| n["extras"].get("lumel_baked_light"))
        .collect();
    assert_eq!(baked.len(), 3, "the point, spot and sun lights (the other two are area lights)");
    assert!(baked.iter().all(|l| l["type"].is_string() && l["intensity"].as_f64().unwrap() > 0.0));
    assert!(json.get("extensionsRequired").is_none());
    let moz = &json["materials"][1]["extensions"]["MOZ_lightmap"];
    assert_eq!(moz["texCoord"], 1);
    assert_eq!(moz["intensity"].as_f64().unwrap() as f32, 100.0, "page max 50 × multiplier 2");
    let hdr = json["materials"][1]["extras"]["lumel_lightmap_hdr"].as_str().unwrap();
    assert!(hdr.starts_with("room.lightmap0.") && hdr.ends_with(".exr"), "{hdr}");
    assert!(dir.path().join(hdr).is_file(), "{hdr}");
    assert_eq!(json["materials"][1]["extras"]["lumel_lightmap_scale"], 2.0, "the multiplier itself");
    assert_eq!(json["materials"][1]["extras"]["lumel_lightmap_filter"], "nearest");
    let tex = moz["index"].as_u64().unwrap() as usize;
    let sampler = json["textures"][tex]["sampler"].as_u64().unwrap() as usize;
    assert_eq!(json["samplers"][sampler]["magFilter"], 9728);
    assert_eq!(json["samplers"][sampler]["minFilter"], 9728);
    let pos = json["meshes"][0]["primitives"][0]["attributes"]["POSITION"].as_u64().unwrap() as usize;
    assert_eq!(json["accessors"][pos]["min"], serde_json::json!([-1.0, 0.0, -1.0]));
    assert_eq!(json["accessors"][pos]["max"], serde_json::json!([1.0, 0.0, 1.0]));
}

#[test]
fn without_the_exr_the_png_gives_8_bit_values() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("room.glb");
    let mut original = scene();
    original.lightmaps[0].filter = LightmapFilter::Bilinear;
    let report = write_glb_with(&original, &path, &exr()).unwrap();
    std::fs::remove_file(&report.files[1]).unwrap();
    // The extras still name the EXR: deleting it must fail loudly, naming it.
    let err = gltf_import::load(&path).unwrap_err().to_string();
    let exr = report.files[1].file_name().unwrap().to_str().unwrap();
    assert!(err.contains("room.glb") && err.contains(exr), "{err}");

    // Strip the HDR pointer from the JSON so the importer falls back to the PNG.
    let glb = std::fs::read(&path).unwrap();
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    for m in json["materials"].as_array_mut().unwrap() {
        assert!(m["extras"].as_object_mut().unwrap().remove("lumel_lightmap_hdr").is_some());
    }
    let bin = &glb[20 + json_len + 8..];
    let png_path = dir.path().join("png.glb");
    std::fs::write(&png_path, common::glb_bytes(&json, bin)).unwrap();

    let back = gltf_import::load(&png_path).unwrap();
    // Different MOZ intensities give two decoded pages, each with multiplier 1.
    assert_eq!(back.lightmaps.len(), 2);
    for (m, scale) in back.materials.iter().zip([1.0f32, 2.0]) {
        let r = m.lightmap.unwrap();
        assert_eq!(r.intensity, 1.0);
        let page = &back.lightmaps[r.page];
        assert_eq!(page.filter, LightmapFilter::Bilinear);
        let tol = quant_tolerance(50.0 * scale);
        for (a, b) in original.lightmaps[0].texels.iter().zip(&page.texels) {
            for c in 0..3 {
                assert!((a[c] * scale - b[c]).abs() <= tol, "{} vs {} (tol {tol})", a[c] * scale, b[c]);
            }
        }
        // The brightest texel is what the intensity was taken from: it survives exactly.
        assert_eq!(page.texels[63][0], 50.0 * scale);
    }
}

#[test]
fn export_rejects_inconsistent_meshes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.glb");
    let mut s = scene();
    s.meshes[1].normals.pop();
    let err = write_glb(&s, &path).unwrap_err().to_string();
    assert!(err.contains("bad.glb") && err.contains("mesh 1 \"wall\": normals has 2 entries"), "{err}");
    assert!(!path.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0, "nothing written on failure");
}

/// A scene without lightmaps has nothing baked: its lights stay active KHR_lights_punctual lights.
#[test]
fn an_unbaked_scene_keeps_its_lights_active() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("unbaked.glb");
    let mut unbaked = scene();
    unbaked.lightmaps.clear();
    for m in &mut unbaked.materials {
        m.lightmap = None;
    }
    write_glb_with(&unbaked, &path, &exr()).unwrap();
    let glb = std::fs::read(&path).unwrap();
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    assert_eq!(json["extensions"]["KHR_lights_punctual"]["lights"].as_array().map(Vec::len), Some(3));
    assert!(json["nodes"].as_array().unwrap().iter().all(|n| n["extras"].get("lumel_baked_light").is_none()));
    let back = lumel_io::gltf::import::load(&path).unwrap();
    assert_eq!(back.lights.len(), 5);
}
