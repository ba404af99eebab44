//! The whole pipeline on the built-in scenes: bake, export, re-import, render.

use lumel_atlas::{AtlasSettings, ChartSettings, GridSettings};
use lumel_bake::BakeSettings;
use lumel_io::gltf::export as gltf_export;
use lumel_render::{compare, render_offscreen, RenderOptions};
use lumel_scene::Scene;
use std::path::Path;

/// The paper's bake: the Cornell box lit by its 4×4 point grid, G.L grid, direct light only.
fn bake_paper() -> Scene {
    let scene = lumel_builtin::cornell::scene(4);
    let grid = AtlasSettings::Grid(GridSettings::default());
    let (baked, report) = lumel_bake::Baker::new(BakeSettings::direct_only())
        .with_atlas(grid.clone())
        .bake(&scene)
        .map(|b| (b.scene, b.report))
        .unwrap();
    assert_eq!(report.triangles, scene.triangle_count());
    assert_eq!(report.vertices_out, 3 * report.triangles, "grid mode clones every vertex");
    baked
}

#[test]
fn gltf_round_trip_keeps_triangles_uv2_and_texels() {
    let baked = bake_paper();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cornell.glb");
    // The paper's merged batches come back batch for batch.
    let exact = gltf_export::ExportOptions {
        lightmap_encoding: gltf_export::LightmapEncoding::Exr,
        merge_batches: true,
    };
    gltf_export::write_glb_with(&baked, &path, &exact).unwrap();
    let back = lumel_io::load(path.to_str().unwrap()).unwrap();
    assert_eq!(back.triangle_count(), baked.triangle_count());
    assert_eq!(back.meshes.len(), baked.meshes.len());
    assert_eq!(back.lightmaps.len(), baked.lightmaps.len());
    for (a, b) in baked.meshes.iter().zip(&back.meshes) {
        assert_eq!(a.indices, b.indices);
        assert_eq!(a.uv1, b.uv1, "UV2 of {}", a.name);
        for (p, q) in a.positions.iter().zip(&b.positions) {
            assert!(p.distance(*q) < 1e-6);
        }
        let (ma, mb) = (&baked.materials[a.material], &back.materials[b.material]);
        assert_eq!(ma.lightmap.map(|l| l.page), mb.lightmap.map(|l| l.page));
    }
    for (a, b) in baked.lightmaps.iter().zip(&back.lightmaps) {
        assert_eq!((a.width, a.height, a.filter), (b.width, b.height, b.filter));
        assert_eq!(a.texels, b.texels, "HDR texels survive exactly (EXR beside the .glb)");
    }
    // Written as the scene's own meshes, every triangle and texel comes back too.
    let kept = gltf_export::ExportOptions { merge_batches: false, ..exact };
    gltf_export::write_glb_with(&baked, &path, &kept).unwrap();
    let back = lumel_io::load(path.to_str().unwrap()).unwrap();
    assert_eq!(back.triangle_count(), baked.triangle_count());
    let names = |s: &lumel_scene::Scene| {
        let mut n: Vec<String> =
            s.meshes.iter().flat_map(|m| m.name.split('+').map(str::to_string)).collect();
        n.sort();
        n
    };
    assert_eq!(names(&back), names(&baked), "one mesh per input mesh");
    for (a, b) in baked.lightmaps.iter().zip(&back.lightmaps) {
        assert_eq!(a.texels, b.texels);
    }
}

/// Mean colour of a rectangle of an image, in 0..1 sRGB.
fn mean(img: &image::RgbaImage, x0: u32, x1: u32, y0: u32, y1: u32) -> [f32; 3] {
    let mut s = [0.0; 3];
    for y in y0..y1 {
        for x in x0..x1 {
            let p = img.get_pixel(x, y);
            for c in 0..3 {
                s[c] += p[c] as f32 / 255.0;
            }
        }
    }
    s.map(|v| v / ((x1 - x0) * (y1 - y0)) as f32)
}

/// Checks the wall colours of a 256² Cornell render and compares it with a committed reference
/// (PSNR ≥ 40 dB); LUMEL_UPDATE_REFERENCES=1 rewrites the reference.
fn check_cornell(img: &image::RgbaImage, name: &str) -> std::path::PathBuf {
    // Left wall red, right wall green.
    let left = mean(img, 8, 30, 100, 160);
    let right = mean(img, 226, 248, 100, 160);
    assert!(left[0] > 2.0 * left[1], "left wall should be red: {left:?}");
    assert!(right[1] > 1.5 * right[0], "right wall should be green: {right:?}");
    let reference = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reference").join(name);
    if std::env::var_os("LUMEL_UPDATE_REFERENCES").is_some() {
        img.save(&reference).unwrap();
    }
    let expected = image::open(&reference).expect("committed reference image").to_rgba8();
    let psnr = compare::psnr(img, &expected);
    assert!(psnr >= 40.0, "PSNR {psnr:.2} dB < 40 dB against {}", reference.display());
    reference
}

/// The baked Cornell box from its camera against the committed reference (lavapipe).
/// Tolerance: PSNR ≥ 40 dB. Set LUMEL_UPDATE_REFERENCES=1 to rewrite the reference.
#[test]
fn cornell_box_matches_reference_render() {
    let baked = bake_paper();
    let camera = baked.cameras[0].clone();
    let opts = RenderOptions { exposure: lumel_render::auto_exposure(&baked), ..Default::default() };
    let (img, stats) = render_offscreen(&baked, &camera, 256, 256, &opts).expect("a wgpu adapter (lavapipe)");
    assert_eq!(stats.draw_calls, baked.meshes.len() as u32);
    assert_eq!(stats.triangles as usize, baked.triangle_count());
    check_cornell(&img, "cornell.png");
}

/// The Cornell box as lumel bakes it by default (chart atlas, bilinear pages, its area light,
/// every diffuse bounce) at 5 mm texels, against its own committed reference (PSNR ≥ 40 dB).
#[test]
fn cornell_box_in_chart_mode_matches_its_reference() {
    let scene = lumel_io::load("builtin:cornell").unwrap();
    let charts = AtlasSettings::Charts(ChartSettings { texel_size: Some(0.005), ..Default::default() });
    let (baked, report) = lumel_bake::Baker::new(BakeSettings::default())
        .with_atlas(charts.clone())
        .bake(&scene)
        .map(|b| (b.scene, b.report))
        .unwrap();
    assert!(report.bounces >= 8, "{} bounces: the default runs until they add nothing", report.bounces);
    assert!(report.vertices_out < 3 * report.triangles, "charts share vertices inside a chart");
    assert!(baked.lightmaps.iter().all(|l| l.filter == lumel_scene::LightmapFilter::Bilinear));
    let camera = baked.cameras[0].clone();
    let opts = RenderOptions { exposure: lumel_render::auto_exposure(&baked), ..Default::default() };
    let (img, _) = render_offscreen(&baked, &camera, 256, 256, &opts).expect("a wgpu adapter (lavapipe)");
    check_cornell(&img, "cornell-charts.png");
}

/// `lumel render -o view.exr` writes the linear radiance that `-o view.png` tone-maps: where
/// the box is drawn, the EXR tone-mapped on the CPU at the PNG's exposure matches the PNG
/// within 2/255 (GPU and CPU tone curves round apart); elsewhere it is black, the PNG the
/// background colour.
#[test]
fn render_writes_linear_radiance_to_exr() {
    let dir = tempfile::tempdir().unwrap();
    let glb = dir.path().join("cornell.glb");
    let lumel = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
        assert!(out.status.success(), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
    };
    let quick = ["--texel-size", "0.03", "--samples", "1", "--indirect-samples", "1", "-q"];
    lumel(&[&["bake", "builtin:cornell", "-o", glb.to_str().unwrap()][..], &quick].concat());
    let (png, exr) = (dir.path().join("view.png"), dir.path().join("view.exr"));
    for out in [&png, &exr] {
        let view = ["render", glb.to_str().unwrap(), "--size", "96x64", "--exposure", "0.003"];
        lumel(&[&view[..], &["-o", out.to_str().unwrap()]].concat());
    }
    let radiance = lumel_io::codec::hdr::read_exr(&exr).unwrap();
    assert_eq!((radiance.width, radiance.height), (96, 64));
    let hdr = lumel_render::HdrImage::from_rgb(96, 64, &radiance.texels);
    let shown = image::open(&png).unwrap().to_rgba8();
    // The box's walls reach well over the exposure's white: radiance, not display values.
    let peak = radiance.texels.iter().flatten().fold(0.0f32, |m, &v| m.max(v));
    assert!(peak * 0.003 > 1.0, "peak radiance {peak} cd/m²");
    let mapped = hdr.tonemap(0.003);
    let (mut drawn, mut worst) = (0, 0);
    for (i, (a, b)) in mapped.pixels().zip(shown.pixels()).enumerate() {
        if radiance.texels[i] == [0.0; 3] {
            continue;
        }
        drawn += 1;
        worst = worst.max((0..3).map(|c| a.0[c].abs_diff(b.0[c])).max().unwrap());
    }
    eprintln!("EXR tone-mapped vs PNG over {drawn} drawn pixels: {worst}/255 at most; peak {peak:.0} cd/m²");
    assert!(drawn > 96 * 64 / 2, "{drawn} pixels drawn");
    assert!(worst <= 2, "{worst}/255");
}
