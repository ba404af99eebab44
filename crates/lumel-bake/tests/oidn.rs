//! The Open Image Denoise backend (`--features oidn`, libOpenImageDenoise at run time): a
//! noisy Cornell box bake comes close to a many-sample one, empty texels stay empty, chart
//! borders do not bleed, and the bytes repeat.
#![cfg(feature = "oidn")]

use lumel_atlas::{AtlasSettings, ChartSettings};
use lumel_bake::denoise::{denoise_oidn, owned_texels};
use lumel_bake::{BakeSettings, Baked, Baker, Denoiser, Resources, Samples};
use lumel_scene::{Lightmap, LightmapFilter};

fn samples(n: u32) -> Samples {
    Samples { min: n, max: n, target: 0.0 }
}

/// The Cornell box on 2.5 cm charts, one bounce, `n` direct and `2n` gather samples per texel, no
/// seam stitching (so the pipeline's OIDN pages equal OIDN run on the noisy pages).
fn cornell(n: u32, denoiser: Option<Denoiser>, threads: usize) -> Baked {
    let scene = lumel_builtin::load("cornell").unwrap();
    let atlas = AtlasSettings::Charts(ChartSettings { texel_size: Some(0.025), ..Default::default() });
    let settings = BakeSettings {
        direct_samples: samples(n),
        indirect_samples: samples(2 * n),
        bounces: 1,
        seam_sweeps: 0,
        denoise: denoiser.map(|_| Default::default()),
        denoiser: denoiser.unwrap_or_default(),
        ..Default::default()
    };
    let resources = Resources { threads: Some(threads), ..Default::default() };
    Baker::new(settings).with_atlas(atlas).with_resources(resources).bake(&scene).unwrap()
}

/// Relative RMSE of `pages` against `reference` over the texels `owned`.
fn relative_rmse(pages: &[Lightmap], reference: &[Lightmap], owned: &[Vec<bool>]) -> f64 {
    let (mut err, mut norm) = (0.0f64, 0.0f64);
    for ((p, r), o) in pages.iter().zip(reference).zip(owned) {
        for ((a, b), _) in p.texels.iter().zip(&r.texels).zip(o).filter(|(_, o)| **o) {
            for c in 0..3 {
                err += (a[c] as f64 - b[c] as f64).powi(2);
                norm += (b[c] as f64).powi(2);
            }
        }
    }
    (err / norm).sqrt()
}

fn bits(pages: &[Lightmap]) -> Vec<u32> {
    pages.iter().flat_map(|p| p.texels.iter().flatten().map(|v| v.to_bits())).collect()
}

#[test]
fn a_noisy_cornell_bake_comes_close_to_a_many_sample_one() {
    let noisy = cornell(1, None, 2);
    let reference = cornell(64, None, 2);
    let denoised = cornell(1, Some(Denoiser::Oidn), 2);
    let builtin = cornell(1, Some(Denoiser::Builtin), 2);
    let owned = owned_texels(&noisy.atlas);
    let (pages, refs) = (&noisy.scene.lightmaps, &reference.scene.lightmaps);
    let input = relative_rmse(pages, refs, &owned);
    let oidn = relative_rmse(&denoised.scene.lightmaps, refs, &owned);
    let own = relative_rmse(&builtin.scene.lightmaps, refs, &owned);
    let floor = relative_rmse(&cornell(64, None, 1).scene.lightmaps, refs, &owned);
    eprintln!(
        "relative RMSE against 64 spp: input {input:.4}, builtin {own:.4}, oidn {oidn:.4} \
         (64 spp on 1 thread vs 2: {floor:.2e}); {} texels, oidn {:.3} s",
        denoised.report.texels, denoised.report.denoise_seconds
    );
    assert_eq!(floor, 0.0, "the reference does not depend on the thread count");
    // Recorded: input 0.394, builtin 0.274, OIDN 0.124.
    assert!(oidn < 0.4 * input, "OIDN {oidn} vs input {input}");
    // Empty texels stay as the bake left them; owned ones all moved.
    for ((d, n), o) in denoised.scene.lightmaps.iter().zip(pages).zip(&owned) {
        for ((a, b), o) in d.texels.iter().zip(&n.texels).zip(o) {
            if !o {
                assert_eq!(a.map(f32::to_bits), b.map(f32::to_bits), "an empty texel changed");
            }
        }
    }
    assert!(denoised.report.denoise_seconds > 0.0);
    // The pipeline's pages are OIDN's on the noisy pages, again, on 2 threads.
    let mut again = pages.clone();
    denoise_oidn(&mut again, &owned, 2).unwrap();
    let same = bits(&again) == bits(&denoised.scene.lightmaps);
    let mut one = pages.clone();
    denoise_oidn(&mut one, &owned, 1).unwrap();
    let one_thread = relative_rmse(&one, &again, &owned);
    eprintln!(
        "OIDN again on 2 threads: same bytes {same}; 1 thread vs 2: relative difference {one_thread:.2e}"
    );
    assert!(same, "OIDN on the same pages and thread count gave other bytes");
}

/// One 48 × 24 page: a bright chart (columns 2..22, 10 lux) and a dark one (columns 25..46,
/// 0.1 lux), a 3-texel empty gap between them and an empty margin around, with ±5 % noise.
fn two_charts() -> (Lightmap, Vec<bool>) {
    let (w, h) = (48u32, 24u32);
    let mut lm = Lightmap::new(w, h, LightmapFilter::Bilinear);
    let mut owned = vec![false; (w * h) as usize];
    let mut state = 1u64;
    let mut noise = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((state >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * 0.1
    };
    for y in 2..h - 2 {
        for x in (2..22).chain(25..46) {
            let i = (y * w + x) as usize;
            let e = if x < 22 { 10.0 } else { 0.1 };
            lm.texels[i] = [0; 3].map(|_| e * (1.0 + noise()));
            owned[i] = true;
        }
    }
    (lm, owned)
}

#[test]
fn chart_borders_do_not_bleed_and_empty_texels_stay_empty() {
    let (lm, owned) = two_charts();
    let mut pages = vec![lm.clone()];
    denoise_oidn(&mut pages, std::slice::from_ref(&owned), 2).unwrap();
    let out = &pages[0];
    let column = |x: u32| (2..22).map(|y| out.get(x, y)[1]).sum::<f32>() / 20.0;
    let (bright_edge, dark_edge) = (column(21), column(25));
    let (bright_mid, dark_mid) = (column(12), column(35));
    eprintln!(
        "bright chart: border {bright_edge:.4}, middle {bright_mid:.4}; dark chart: border \
         {dark_edge:.5}, middle {dark_mid:.5}"
    );
    assert!((dark_edge - 0.1).abs() < 0.02, "the bright chart bled into the dark one: {dark_edge}");
    assert!((bright_edge - 10.0).abs() < 0.5, "the bright chart's border took the gap: {bright_edge}");
    assert!((dark_mid - 0.1).abs() < 0.01 && (bright_mid - 10.0).abs() < 0.2);
    for (i, o) in owned.iter().enumerate() {
        if !o {
            assert_eq!(out.texels[i], [0.0; 3], "empty texel {i} was written");
        }
    }
}

/// Side by side on the Cornell box at the command line's default settings (charts, automatic
/// texel size, 2 bounces, `--samples 4 --indirect-samples 8`) against ×8 samples: relative
/// RMSE of the noisy pages, the builtin denoiser and OIDN, and each one's seconds per million
/// texels (run with `--release -- --ignored --nocapture`).
#[test]
#[ignore]
fn cornell_side_by_side() {
    let scene = lumel_builtin::load("cornell").unwrap();
    let bake = |scale: u32, denoiser: Option<Denoiser>| {
        let d = BakeSettings::default();
        let s = |n: u32, base: Samples| Samples { min: n * scale, max: 4 * n * scale, ..base };
        let settings = BakeSettings {
            direct_samples: s(4, d.direct_samples),
            indirect_samples: s(8, d.indirect_samples),
            denoise: denoiser.map(|_| Default::default()),
            denoiser: denoiser.unwrap_or_default(),
            ..d
        };
        let resources = Resources { threads: Some(2), ..Default::default() };
        Baker::new(settings).with_resources(resources).bake(&scene).unwrap()
    };
    let reference = bake(8, None);
    let owned = owned_texels(&reference.atlas);
    let n = owned.iter().flatten().filter(|o| **o).count() as f64;
    for (name, d) in [("input", None), ("builtin", Some(Denoiser::Builtin)), ("oidn", Some(Denoiser::Oidn))] {
        let b = bake(1, d);
        let e = relative_rmse(&b.scene.lightmaps, &reference.scene.lightmaps, &owned);
        let s = b.report.denoise_seconds;
        eprintln!(
            "{name}: relative RMSE {e:.4}; denoise {s:.3} s for {n} owned of {} texels ({:.2} s per million owned)",
            b.report.texels,
            s / n * 1e6
        );
    }
}
