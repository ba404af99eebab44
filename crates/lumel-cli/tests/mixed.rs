//! Mixed lighting (`lumel bake --bake indirect`): the arcade from Blender (a sun and two point
//! lights) baked with only the bounced light of its lights in the pages and their visibility
//! in a shadowmask, its lights kept active; `lumel render` draws their direct light at run
//! time, shadowed by the mask. Against a full bake of the same scene where nothing moves, the
//! picture agrees within the noise of the two bakes.

use lumel_render::{RenderOptions, Renderer};
use lumel_scene::Scene;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::Command;

fn bake(dir: &Path, mode: &str) -> PathBuf {
    let input = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/arcade.glb");
    let out = dir.join(format!("{mode}.glb"));
    let o = Command::new(env!("CARGO_BIN_EXE_lumel"))
        .arg("bake")
        .arg(&input)
        .args(["-o", out.to_str().unwrap(), "-q", "--bake", mode, "--texels-per-metre", "10"])
        .args(["--lightmap-encoding", "exr"])
        .output()
        .unwrap();
    assert!(o.status.success(), "lumel bake --bake {mode}: {}", String::from_utf8_lossy(&o.stderr));
    out
}

fn json(glb: &Path) -> Value {
    let bytes = std::fs::read(glb).unwrap();
    let n = u32::from_le_bytes(bytes[12..16].try_into().unwrap()) as usize;
    serde_json::from_slice(&bytes[20..20 + n]).unwrap()
}

/// The file's camera 0 view, linear radiance, 160×90.
fn render(scene: &Scene, opts: &RenderOptions) -> Vec<[f32; 4]> {
    let mut r = Renderer::new(scene).unwrap();
    let img = r.render_hdr(&scene.cameras[0], 160, 90, opts).unwrap().0;
    (0..90).flat_map(|y| (0..160).map(move |x| (x, y))).map(|(x, y)| img.get(x, y)).collect()
}

fn mean(px: &[[f32; 4]]) -> f64 {
    px.iter().map(|p| lumel_scene::color::luminance([p[0], p[1], p[2]]) as f64).sum::<f64>() / px.len() as f64
}

#[test]
fn runtime_direct_light_over_baked_indirect_matches_a_full_bake() {
    let dir = tempfile::tempdir().unwrap();
    let (full, mixed) = (bake(dir.path(), "full"), bake(dir.path(), "indirect"));

    // The file keeps its lights active, each with its shadowmask channel, and every lit
    // material names its page's shadowmask.
    let doc = json(&mixed);
    let lights = doc["extensions"]["KHR_lights_punctual"]["lights"].as_array().unwrap();
    let channels: Vec<u64> =
        lights.iter().map(|l| l["extras"]["lumel_shadowmask_channel"].as_u64().unwrap()).collect();
    assert_eq!(channels, [0, 1, 2]);
    for m in doc["materials"].as_array().unwrap() {
        assert!(m["extras"]["lumel_shadowmask"]["index"].is_u64(), "{m}");
    }
    assert!(json(&full)["extensions"]["KHR_lights_punctual"].is_null(), "a full bake leaves no light active");

    let (full, mixed) =
        (lumel_io::gltf::import::load(&full).unwrap(), lumel_io::gltf::import::load(&mixed).unwrap());
    assert!(mixed.lights.iter().all(|l| l.runtime.is_some()));
    // The pages hold much less: the direct light of the sun and the lamps is gone from them.
    let page_mean = |s: &Scene| -> f64 {
        let texels = s.lightmaps.iter().flat_map(|l| &l.texels);
        let n = s.lightmaps.iter().map(|l| l.texels.len()).sum::<usize>();
        texels.map(|t| lumel_scene::color::luminance(*t) as f64).sum::<f64>() / n as f64
    };
    let ratio = page_mean(&mixed) / page_mean(&full);
    assert!(ratio < 0.5, "the indirect pages hold {ratio:.2} of the full ones");
    let mask = mixed.lightmaps.iter().flat_map(|l| l.shadowmask.as_ref().unwrap());
    let shadowed = mask.filter(|m| m[0] < 0.1).count();
    assert!(shadowed > 500, "{shadowed} texels in the sun's shadow");

    let opts = RenderOptions::default();
    let (a, b) = (render(&full, &opts), render(&mixed, &opts));
    let (ma, mb) = (mean(&a), mean(&b));
    let db = 10.0 * (mb / ma).log10();
    assert!(db.abs() < 0.1, "mean radiance: mixed {mb:.1}, full {ma:.1} cd/m² ({db:+.3} dB)");
    // PSNR of the linear pictures, peak the full bake's brightest pixel.
    let peak = a.iter().flat_map(|p| &p[..3]).fold(0.0f32, |m, &v| m.max(v)) as f64;
    let se: f64 =
        a.iter().zip(&b).flat_map(|(p, q)| (0..3).map(move |c| (p[c] - q[c]) as f64)).map(|d| d * d).sum();
    let psnr = 10.0 * (peak * peak / (se / (3 * a.len()) as f64)).log10();
    println!("mixed vs full: {psnr:.1} dB PSNR, mean {db:+.3} dB, pages {ratio:.3}");
    assert!(psnr > 35.0, "mixed vs full: {psnr:.1} dB");
    // Switched off, the runtime lights take the direct light with them.
    let off = render(&mixed, &RenderOptions { runtime_lights: false, ..Default::default() });
    assert!(mean(&off) < 0.6 * mb, "without runtime lights: {:.1} of {mb:.1}", mean(&off));
}
