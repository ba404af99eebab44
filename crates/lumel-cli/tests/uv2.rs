//! `--uv2 from-file` through the `lumel` binary: a lumel-baked .glb re-baked on its own UV2.

use lumel_scene::LightmapFilter;
use std::process::Command;

fn lumel(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_lumel")).args(args).output().unwrap();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    (out.status.success(), text(&out.stdout), text(&out.stderr))
}

#[test]
fn a_baked_glb_rebakes_on_its_own_texcoord_1() {
    let dir = tempfile::tempdir().unwrap();
    let first = dir.path().join("cornell.glb");
    let second = dir.path().join("again.glb");
    let (ok, _, err) =
        lumel(&["bake", "builtin:cornell", "--texel-size", "0.02", "-q", "-o", first.to_str().unwrap()]);
    assert!(ok, "{err}");
    let (ok, _, err) =
        lumel(&["bake", first.to_str().unwrap(), "--uv2", "from-file", "-q", "-o", second.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(!err.contains("warning"), "a lumel UV2 passes the check cleanly: {err}");
    let (a, b) =
        (lumel_io::load(first.to_str().unwrap()).unwrap(), lumel_io::load(second.to_str().unwrap()).unwrap());
    assert_eq!(a.meshes.len(), b.meshes.len());
    for (x, y) in a.meshes.iter().zip(&b.meshes) {
        assert_eq!((&x.name, &x.indices, &x.uv1), (&y.name, &y.indices, &y.uv1), "mesh and UV2 kept");
    }
    assert_eq!(a.lightmaps.len(), b.lightmaps.len());
    for (x, y) in a.lightmaps.iter().zip(&b.lightmaps) {
        assert_eq!((x.width, x.height, y.filter), (y.width, y.height, LightmapFilter::Bilinear));
        // Same texels, same sample points: the lighting agrees (mean irradiance within 1%).
        let mean = |l: &lumel_scene::Lightmap| l.texels.iter().map(|t| t[0] + t[1] + t[2]).sum::<f32>();
        let (ma, mb) = (mean(x), mean(y));
        assert!((ma - mb).abs() <= 0.01 * ma.max(1e-6), "{ma} vs {mb}");
    }
    let (ok, out, err) = lumel(&["info", first.to_str().unwrap(), "--uv2", "from-file", "--json"]);
    assert!(ok, "{err}");
    let info: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(info["uv2"], "from-file (TEXCOORD_1)");
    assert_eq!(info["atlas"], "from-file");
    assert!(info["uv2_check"].as_str().unwrap().contains("0 errors, 0 warnings"), "{}", info["uv2_check"]);
    assert_eq!(info["vertices_in"], info["vertices_out"]);
}

/// The chart-baked Cornell box, written and read back, re-baked on its own TEXCOORD_1, renders
/// like the first bake (PSNR ≥ 40 dB, lavapipe): same pages, same samples.
#[test]
fn a_rebaked_cornell_box_renders_like_the_first_bake() {
    use lumel_atlas::{AtlasSettings, ChartSettings, FromFileSettings};
    use lumel_bake::BakeSettings;
    let scene = lumel_io::load("builtin:cornell").unwrap();
    let settings = BakeSettings { bounces: 0, ..Default::default() };
    let charts = AtlasSettings::Charts(ChartSettings { texel_size: Some(0.005), ..Default::default() });
    let (baked, _) = lumel_bake::Baker::new(settings.clone())
        .with_atlas(charts.clone())
        .bake(&scene)
        .map(|b| (b.scene, b.report))
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("cornell.glb");
    lumel_io::gltf::export::write_glb(&baked, &path).unwrap();
    let back = lumel_io::load(path.to_str().unwrap()).unwrap();
    let from_file = AtlasSettings::FromFile(FromFileSettings::default());
    let (again, report) = lumel_bake::Baker::new(settings.clone())
        .with_atlas(from_file.clone())
        .bake(&back)
        .map(|b| (b.scene, b.report))
        .unwrap();
    assert_eq!(report.vertices_in, report.vertices_out, "no vertex is split");
    let render = |s: &lumel_scene::Scene| {
        let opts = lumel_render::RenderOptions {
            exposure: lumel_render::auto_exposure(&baked),
            ..Default::default()
        };
        lumel_render::render_offscreen(s, &s.cameras[0], 256, 256, &opts)
            .expect("a wgpu adapter (lavapipe)")
            .0
    };
    let psnr = lumel_render::compare::psnr(&render(&again), &render(&baked));
    assert!(psnr >= 40.0, "PSNR {psnr:.2} dB against the first bake");
}
