//! Compressed lightmap pages on the GPU (lavapipe has BC formats): a BC6H page uploaded as its
//! blocks renders as their CPU decode and within the stated mPSNR of the f16 page; an RGBM page
//! decoded by the shader gives the CPU decode of the written PNG. Read back as linear radiance
//! (`render_hdr`): a white surface shows E/π.

mod common;

use common::*;
use lumel_io::codec::psnr::{hdr_psnr, to_f16};
use lumel_io::{codec::bc6h, codec::rgbm};
use lumel_render::{Gpu, RenderOptions, Renderer};
use lumel_scene::{EncodedPage, Lightmap, LightmapFilter, Scene};
use std::f32::consts::PI;

/// A square page of `n`² texels: a smooth HDR field over 14 stops with a hard shadow edge and
/// tinted light, as a baked page holds.
fn hdr_page(n: u32) -> Lightmap {
    let texels = (0..n * n)
        .map(|i| {
            let (u, v) = ((i % n) as f32 / n as f32, (i / n) as f32 / n as f32);
            let sun = if u + 0.3 * v > 0.55 { 20000.0 } else { 0.0 };
            let e = 2.0 * (10.0 * v).exp2() + sun * (0.7 + 0.3 * u);
            [e, e * (0.9 + 0.1 * v), e * (0.7 + 0.2 * u)]
        })
        .collect();
    lightmap(n, n, texels, LightmapFilter::Nearest)
}

fn scene_with(page: Lightmap) -> Scene {
    Scene { lightmaps: vec![page], ..constant_scene(0.0) }
}

/// E per texel read back from a render 4 pixels a texel (nearest: each pixel one texel).
fn rendered_page(r: &mut Renderer, n: u32, opts: &RenderOptions) -> Vec<[f32; 3]> {
    let (hdr, _, _) = r.render_hdr(&framing_camera(), 4 * n, 4 * n, opts).unwrap();
    (0..n * n)
        .map(|i| {
            let p = hdr.get(4 * (i % n) + 2, 4 * (i / n) + 2);
            [p[0] * PI, p[1] * PI, p[2] * PI]
        })
        .collect()
}

fn gpu() -> Gpu {
    Gpu::headless().expect("a GPU adapter (lavapipe: apt-get install mesa-vulkan-drivers)")
}

#[test]
fn bc6h_blocks_render_as_their_decode_and_near_the_f16_page() {
    // 30 × 30: padded to 32 × 32 on the GPU, so UV1 is scaled onto the blocks.
    let n = 30;
    let mut source = hdr_page(n);
    source.ao = Some((0..n * n).map(|i| if i % 3 == 0 { 0.25 } else { 1.0 }).collect());
    let blocks = bc6h::encode_blocks(&source).unwrap();
    let decode = bc6h::decode_blocks(n, n, &blocks);
    let compressed =
        Lightmap { texels: decode.clone(), encoded: Some(EncodedPage::Bc6h(blocks)), ..source.clone() };
    let opts = RenderOptions { ao_strength: 0.5, ..Default::default() };
    let ao = |i: usize| 1.0 - 0.5 * (1.0 - source.ao.as_ref().unwrap()[i]);

    let gpu = gpu();
    assert!(
        gpu.bc_textures,
        "{} has no BC formats: the BC6H upload path is not tested",
        gpu.adapter_summary()
    );
    let mut r = Renderer::with_gpu(gpu, &scene_with(compressed.clone())).unwrap();
    let on_gpu = rendered_page(&mut r, n, &opts);
    // The fallback: the CPU decode uploaded as half floats.
    let mut plain = self::gpu();
    plain.bc_textures = false;
    let mut r = Renderer::with_gpu(plain, &scene_with(compressed)).unwrap();
    let on_cpu = rendered_page(&mut r, n, &opts);
    r.set_scene(&scene_with(source.clone())).unwrap();
    let f16 = rendered_page(&mut r, n, &opts);

    // The GPU's BC6H decode is bcdec's (both exact half floats) up to the f16 frame's rounding.
    for (i, ((g, c), d)) in on_gpu.iter().zip(&on_cpu).zip(&decode).enumerate() {
        for ch in 0..3 {
            let want = d[ch] * ao(i);
            assert!((g[ch] - want).abs() <= 2e-3 * want + 1e-3, "texel {i}: GPU {g:?}, CPU decode {d:?}");
            assert!((c[ch] - want).abs() <= 2e-3 * want + 1e-3, "texel {i}: fallback {c:?}, decode {d:?}");
        }
    }
    // Against the f16 page, as rendered: the stated BC6H figure.
    let p = hdr_psnr(&[(&f16, &on_gpu)]);
    eprintln!("BC6H render vs f16 render: {p:?}");
    assert!(p.mpsnr > 45.0, "BC6H render vs f16 render: {p:?}");
    // The control: the f16 render against itself shifted by one texel is far off.
    let shifted: Vec<[f32; 3]> = f16.iter().cycle().skip(1).take(f16.len()).copied().collect();
    assert!(hdr_psnr(&[(&f16, &shifted)]).mpsnr < p.mpsnr - 10.0);
}

#[test]
fn rgbm_png_decodes_on_the_gpu_as_on_the_cpu() {
    let n = 16;
    let source = hdr_page(n);
    let (rgba, range) = rgbm::encode_rgbm(&source);
    let png = rgbm::rgbm_png(n, n, &rgba).unwrap();
    // What the importer reads: the PNG decoded, then rgb · a · range on the CPU.
    let bytes = image::load_from_memory(&png).unwrap().to_rgba8().into_raw();
    let page = rgbm::rgbm_page(n, n, bytes.clone(), range, LightmapFilter::Nearest);
    let cpu = page.texels.clone();
    let mut r = Renderer::with_gpu(gpu(), &scene_with(page)).unwrap();
    let on_gpu = rendered_page(&mut r, n, &RenderOptions::default());
    let mut worst = 0.0f32;
    for (i, (g, c)) in on_gpu.iter().zip(&cpu).enumerate() {
        // One 8-bit step of the texel's scale a · range is the tolerance (the GPU's sRGB decode
        // and the f16 frame round far below it).
        let step = bytes[4 * i + 3] as f32 / 255.0 * range / 255.0;
        for ch in 0..3 {
            let d = (g[ch] - c[ch]).abs();
            worst = worst.max(d / step);
            assert!(d <= step, "texel {i}: GPU {g:?}, CPU {c:?}, step {step}");
        }
    }
    eprintln!("RGBM GPU vs CPU decode: worst {worst:.4} of an 8-bit step");
    // The control: the same bytes read as if they were an sRGB PNG of E / range are far off.
    let flat: Vec<[f32; 3]> = cpu
        .iter()
        .zip(bytes.chunks(4))
        .map(|(_, p)| [0, 1, 2].map(|k| lumel_io::codec::hdr::srgb_to_linear(p[k] as f32 / 255.0) * range))
        .collect();
    let source16: Vec<[f32; 3]> = source.texels.iter().map(|&t| to_f16(t)).collect();
    let good = hdr_psnr(&[(&source16, &on_gpu)]);
    assert!(hdr_psnr(&[(&source16, &flat)]).mpsnr < good.mpsnr - 20.0, "{good:?}");
}
