//! The texture stages on the GPU against lumel_scene::evaluate_layers, the CPU reference:
//! every op under every mask source, max error 2/255 on the 8-bit output.

mod common;

use common::*;
use glam::{Vec3, Vec4};
use lumel_render::color::{expected_srgb8, srgb_to_linear};
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{
    evaluate_layers, LayerInputs, LayerMask, LayerOp, LayerStage, MaskSource, MaterialLayer, Scene, Texture,
    TextureRef, UvTransform,
};
use std::f32::consts::PI;

const BASE: Vec4 = Vec4::new(0.6, 0.4, 0.2, 1.0);
const LAYER_RGBA: [u8; 4] = [200, 90, 40, 128];
const MASK_RGBA: [u8; 4] = [10, 100, 200, 250];
const VERTEX_COLOR: Vec4 = Vec4::new(0.2, 0.7, 0.3, 1.0);
const AO: f32 = 0.35;

fn texture(name: &str, rgba: [u8; 4], srgb: bool) -> Texture {
    Texture { name: name.into(), width: 1, height: 1, srgb, rgba8: rgba.to_vec() }
}

fn tex_ref(texture: usize) -> TextureRef {
    TextureRef { texture, tex_coord: 0, transform: UvTransform::default() }
}

/// What a 1×1 texture samples to: sRGB colour decoded, alpha and linear textures as stored.
fn decoded(rgba: [u8; 4], srgb: bool) -> Vec4 {
    let f = |i: usize| rgba[i] as f32 / 255.0;
    let c = |i: usize| if srgb { srgb_to_linear(f(i)) } else { f(i) };
    Vec4::new(c(0), c(1), c(2), f(3))
}

/// A full-frame quad of base colour BASE under E = π (AO channel AO), with `layers`.
fn scene(layers: Vec<MaterialLayer>) -> Scene {
    let mut s = constant_scene(PI);
    s.lightmaps[0].ao = Some(vec![AO; 16]);
    s.textures = vec![texture("layer", LAYER_RGBA, true), texture("mask", MASK_RGBA, false)];
    s.materials[0].base_color = BASE;
    s.materials[0].layers = layers;
    s.meshes[0].colors = Some(vec![VERTEX_COLOR; 4]);
    s
}

fn inputs(position: Vec3) -> (Vec4, Vec4, Vec3) {
    (decoded(LAYER_RGBA, true), decoded(MASK_RGBA, false), position)
}

/// The CPU's pixel for `layers` at world point `p` (E = π, so lit = albedo).
fn expected(layers: &[MaterialLayer], p: Vec3, exposure: f32) -> [u8; 3] {
    let (t, m, position) = inputs(p);
    let sample = move |_| t;
    let mask = move |_| m;
    let li =
        LayerInputs { sample: &sample, mask_sample: &mask, vertex_color: VERTEX_COLOR, ao: AO, position };
    let albedo = evaluate_layers(BASE.truncate(), layers, LayerStage::Surface, &li);
    let lit = evaluate_layers(albedo, layers, LayerStage::Lit, &li);
    expected_srgb8(lit.to_array(), exposure)
}

fn masks() -> Vec<LayerMask> {
    let band = MaskSource::HeightBand { axis: Vec3::Y, min: -0.2, max: 0.3, falloff: 0.4 };
    let sources = [
        MaskSource::One,
        MaskSource::LayerAlpha,
        MaskSource::Texture { texture: tex_ref(1), channel: 2 },
        MaskSource::VertexColor { channel: 1 },
        MaskSource::Ao,
        band,
    ];
    sources.into_iter().enumerate().map(|(i, source)| LayerMask { source, invert: i % 2 == 1 }).collect()
}

fn max_diff(a: [u8; 3], b: [u8; 3]) -> u8 {
    (0..3).map(|c| a[c].abs_diff(b[c])).max().unwrap()
}

/// World point of pixel (x, y)'s centre on the quad the framing camera fills.
fn world(x: u32, y: u32) -> Vec3 {
    let s = SIZE as f32;
    Vec3::new(-1.0 + 2.0 * (x as f32 + 0.5) / s, 1.0 - 2.0 * (y as f32 + 0.5) / s, 0.0)
}

#[test]
fn every_op_under_every_mask_matches_the_cpu_reference() {
    let mut r = Renderer::new(&scene(vec![])).expect("a GPU adapter (lavapipe)");
    let opts = RenderOptions { exposure: 1.0, ..Default::default() };
    let mut worst = 0;
    for op in LayerOp::ALL {
        for (k, mask) in masks().into_iter().enumerate() {
            for stage in [LayerStage::Surface, LayerStage::Lit] {
                let layer = MaterialLayer {
                    op,
                    texture: Some(tex_ref(0)),
                    factor: Vec4::new(1.0, 0.9, 1.1, 1.0),
                    mask,
                    strength: if k % 3 == 0 { 0.8 } else { 1.0 },
                    stage,
                };
                // A second, untextured stage on top: stages compose in order.
                let tint = MaterialLayer {
                    op: LayerOp::Add,
                    factor: Vec4::new(0.05, 0.0, 0.1, 1.0),
                    ..Default::default()
                };
                let layers = vec![layer, tint];
                r.set_scene(&scene(layers.clone())).unwrap();
                let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
                for (x, y) in [(SIZE / 2, SIZE / 2), (5, 9), (40, 20), (30, 50), (60, 62)] {
                    let want = expected(&layers, world(x, y), opts.exposure);
                    let got = rgb(&img, x, y);
                    let d = max_diff(got, want);
                    worst = worst.max(d);
                    assert!(d <= 2, "{op:?} {mask:?} {stage:?} at ({x}, {y}): got {got:?}, CPU {want:?}");
                }
            }
        }
    }
    eprintln!("worst difference: {worst}/255");
}

#[test]
fn a_height_band_of_rust_covers_the_band_in_world_space() {
    // Hard edges: rows whose world height is inside [−0.25, 0.4] are rust, the others stone.
    let rust = MaterialLayer {
        op: LayerOp::LerpByMask,
        factor: Vec4::new(0.45, 0.18, 0.06, 1.0),
        mask: LayerMask {
            source: MaskSource::HeightBand { axis: Vec3::Y, min: -0.25, max: 0.4, falloff: 0.0 },
            invert: false,
        },
        ..Default::default()
    };
    let mut r = Renderer::new(&scene(vec![rust])).expect("a GPU adapter (lavapipe)");
    let opts = RenderOptions { exposure: 1.0, ..Default::default() };
    let (img, _) = r.render_image(&framing_camera(), SIZE, SIZE, &opts).unwrap();
    let rust_px = expected_srgb8([0.45, 0.18, 0.06], 1.0);
    let stone_px = expected_srgb8(BASE.truncate().to_array(), 1.0);
    let mut rows = 0;
    for y in 0..SIZE {
        let h = world(0, y).y;
        let is_rust = max_diff(rgb(&img, SIZE / 2, y), rust_px) <= 2;
        let is_stone = max_diff(rgb(&img, SIZE / 2, y), stone_px) <= 2;
        assert!(is_rust != is_stone, "row {y} (h = {h}) is neither or both");
        assert_eq!(is_rust, (-0.25..=0.4).contains(&h), "row {y} at height {h}");
        rows += is_rust as u32;
    }
    // 0.65 m of a 2 m frame of 66 rows.
    assert!((rows as f32 - 0.65 / 2.0 * SIZE as f32).abs() <= 1.0, "{rows} rust rows");
}
