//! The world-space denoiser on hand-built pages: noise drops, geometric edges, seams and
//! shadow edges survive, bytes do not depend on the thread count.

use glam::{Vec2, Vec3};
use lumel_atlas::{layout, AtlasSettings, ChartSettings};
use lumel_bake::denoise::{atlas_guides, texel_sizes};
use lumel_bake::shading::Shading;
use lumel_bake::{denoise, DenoiseReport, DenoiseSettings, Guide};
use lumel_scene::{Lightmap, LightmapFilter, Material, Mesh, Scene};

/// SplitMix64 with Box–Muller normals, so the tests need no extra crate.
struct Rng(u64);

impl Rng {
    fn uniform(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        (((z ^ (z >> 31)) >> 40) as f32 + 0.5) / (1u64 << 24) as f32
    }

    fn normal(&mut self) -> f32 {
        let (a, b) = (self.uniform(), self.uniform());
        (-2.0 * a.ln()).sqrt() * (std::f32::consts::TAU * b).cos()
    }
}

/// A page of `n × n` texels of side `h` on a plane: texel (x, y) stands for
/// `origin + (x + ½)·h·u + (y + ½)·h·v`, normal `u × v`; its value is `value(point)` plus
/// normal noise of σ `sigma` per channel (variance σ² in the guide).
struct Plane {
    origin: Vec3,
    u: Vec3,
    v: Vec3,
}

fn page(
    n: u32,
    h: f32,
    plane: &Plane,
    sigma: f32,
    rng: &mut Rng,
    value: impl Fn(Vec3) -> f32,
) -> (Lightmap, Vec<Option<Guide>>) {
    let mut lm = Lightmap::new(n, n, LightmapFilter::Bilinear);
    let mut guides = Vec::new();
    let normal = plane.u.cross(plane.v).normalize();
    for y in 0..n {
        for x in 0..n {
            let p = plane.origin + plane.u * ((x as f32 + 0.5) * h) + plane.v * ((y as f32 + 0.5) * h);
            let e = value(p);
            lm.texels[(y * n + x) as usize] = [0; 3].map(|_| e + sigma * rng.normal());
            guides.push(Some(Guide {
                position: p,
                normal,
                albedo: Vec3::splat(0.5),
                variance: sigma * sigma,
            }));
        }
    }
    (lm, guides)
}

fn channels(lm: &Lightmap) -> impl Iterator<Item = f32> + '_ {
    lm.texels.iter().flatten().copied()
}

fn rmse(lm: &Lightmap, e: f32) -> f32 {
    (channels(lm).map(|v| (v - e).powi(2)).sum::<f32>() / (3 * lm.texels.len()) as f32).sqrt()
}

fn mean(values: impl Iterator<Item = f32>) -> f32 {
    let (s, n) = values.fold((0.0, 0), |(s, n), v| (s + v, n + 1));
    s / n as f32
}

/// Grey value of texel (x, y).
fn at(lm: &Lightmap, x: u32, y: u32) -> f32 {
    mean(lm.get(x, y).into_iter())
}

const XY: Plane = Plane { origin: Vec3::ZERO, u: Vec3::X, v: Vec3::Y };

#[test]
fn noise_on_a_flat_plane_drops_fourfold_and_the_mean_holds() {
    let (e, sigma, n) = (5.0, 0.5, 64);
    let (lm, guides) = page(n, 1.0 / n as f32, &XY, sigma, &mut Rng(1), |_| e);
    let mut pages = vec![lm];
    let before = rmse(&pages[0], e);
    let report = denoise(&mut pages, &[guides], &[1.0 / n as f32], &DenoiseSettings::default());
    let after = rmse(&pages[0], e);
    let m = mean(channels(&pages[0]));
    eprintln!("RMSE {before:.4} → {after:.4} ({:.1}×), mean {m:.4}, {report:?}", before / after);
    assert!((before - sigma).abs() < 0.02, "input noise {before}");
    assert!(after * 4.0 <= before, "RMSE {before} → {after}");
    assert!((m - e).abs() < 0.005 * e, "mean {m}");
    assert_eq!(report.texels, (n * n) as u64);
}

#[test]
fn two_walls_meeting_at_a_corner_do_not_blur_into_each_other() {
    // Floor y = 0 (normal +y) and wall x = 0 (normal +x) meet along the z axis.
    let (n, h, sigma) = (32, 1.0 / 32.0, 0.2);
    let (floor_e, wall_e) = (2.0, 6.0);
    let mut rng = Rng(2);
    let floor = Plane { origin: Vec3::ZERO, u: Vec3::Z, v: Vec3::X };
    let wall = Plane { origin: Vec3::ZERO, u: Vec3::Y, v: Vec3::Z };
    let (a, ga) = page(n, h, &floor, sigma, &mut rng, |_| floor_e);
    let (b, gb) = page(n, h, &wall, sigma, &mut rng, |_| wall_e);
    assert!(floor.u.cross(floor.v).dot(Vec3::Y) > 0.99 && wall.u.cross(wall.v).dot(Vec3::X) > 0.99);
    let mut pages = vec![a, b];
    let report = denoise(&mut pages, &[ga, gb], &[h, h], &DenoiseSettings::default());
    assert_eq!(report.cross_page_share, 0.0, "no weight crosses the corner");
    // Within one texel of the corner: floor rows y = 0 (x = ½h from the wall), wall columns x = 0.
    let floor_band: Vec<f32> = (0..n).map(|x| at(&pages[0], x, 0)).collect();
    let wall_band: Vec<f32> = (0..n).map(|y| at(&pages[1], 0, y)).collect();
    for (band, e) in [(&floor_band, floor_e), (&wall_band, wall_e)] {
        let worst = band.iter().map(|v| (v - e).abs()).fold(0.0, f32::max);
        let m = mean(band.iter().copied());
        eprintln!("band of {e}: mean {m:.4}, worst {worst:.4} (σ {sigma}, walls {}σ apart)", 4.0 / sigma);
        assert!(worst < sigma, "a corner texel left its wall's value {e}: off by {worst}");
        assert!((m - e).abs() < sigma / 5.0, "band mean {m} vs {e}");
    }
}

/// One plane x ∈ [0, 2] split at x = 1 into two pages of 64² texels, the second turned 90° in
/// the atlas.
fn seam_pages(rng: &mut Rng) -> (Vec<Lightmap>, Vec<Vec<Option<Guide>>>, f32) {
    let (n, h, sigma) = (64, 1.0 / 64.0, 0.3);
    let left = Plane { origin: Vec3::ZERO, u: Vec3::X, v: Vec3::Y };
    let right = Plane { origin: Vec3::new(1.0, 1.0, 0.0), u: Vec3::NEG_Y, v: Vec3::X };
    let (a, ga) = page(n, h, &left, sigma, rng, |_| 3.0);
    let (b, gb) = page(n, h, &right, sigma, rng, |_| 3.0);
    (vec![a, b], vec![ga, gb], h)
}

/// RMS difference of texel pairs side by side across the seam (left page column n−1, right
/// page row 0 whose x is 1 + ½h) and of pairs side by side inside the left page (columns
/// 16..48 and their right neighbours).
fn pair_rms(pages: &[Lightmap]) -> (f32, f32) {
    let n = pages[0].width;
    let rms = |d: Vec<f32>| (d.iter().map(|v| v * v).sum::<f32>() / d.len() as f32).sqrt();
    // Right page texel (x, y) is at world (1 + (y+½)h, 1 − (x+½)h): world row j is x = n−1−j.
    let seam = (0..n).map(|j| at(&pages[0], n - 1, j) - at(&pages[1], n - 1 - j, 0)).collect();
    let inside =
        (16..48).flat_map(|x| (0..n).map(move |j| at(&pages[0], x, j) - at(&pages[0], x + 1, j))).collect();
    (rms(seam), rms(inside))
}

#[test]
fn texels_across_a_seam_between_pages_are_filtered_together() {
    let (pages0, guides, h) = seam_pages(&mut Rng(3));
    let run = |world_neighbours: bool| -> (Vec<Lightmap>, DenoiseReport) {
        let mut pages = pages0.clone();
        let settings = DenoiseSettings { world_neighbours, ..Default::default() };
        let report = denoise(&mut pages, &guides, &[h, h], &settings);
        (pages, report)
    };
    let (world, world_report) = run(true);
    let (atlas, atlas_report) = run(false);
    let (seam_w, inside_w) = pair_rms(&world);
    let (seam_a, inside_a) = pair_rms(&atlas);
    let (seam_0, _) = pair_rms(&pages0);
    eprintln!(
        "seam pair RMS: input {seam_0:.4}, world {seam_w:.4} (inside {inside_w:.4}), atlas-only {seam_a:.4} \
         (inside {inside_a:.4}); cross-page share {:.4}",
        world_report.cross_page_share
    );
    // About one texel in 16 is within the radius of the seam.
    assert!(world_report.cross_page_share > 0.005, "{world_report:?}");
    assert_eq!(atlas_report.cross_page_share, 0.0);
    assert!(seam_w < 0.5 * seam_a, "world {seam_w} vs atlas-only {seam_a}");
    assert!(seam_w < 1.5 * inside_w, "the seam looks like the inside: {seam_w} vs {inside_w}");
}

#[test]
fn a_sharp_low_noise_shadow_edge_keeps_its_slope() {
    let (n, h, sigma) = (64, 1.0 / 64.0, 0.01);
    let (lm, guides) = page(n, h, &XY, sigma, &mut Rng(4), |p| if p.x < 0.5 { 10.0 } else { 1.0 });
    let slope = |lm: &Lightmap| {
        mean((0..n).map(|y| (0..n - 1).map(|x| (at(lm, x, y) - at(lm, x + 1, y)).abs()).fold(0.0, f32::max)))
    };
    let mut pages = vec![lm];
    let before = slope(&pages[0]);
    let noise_before = rmse_region(&pages[0], 10.0);
    denoise(&mut pages, &[guides], &[h], &DenoiseSettings::default());
    let after = slope(&pages[0]);
    let noise_after = rmse_region(&pages[0], 10.0);
    eprintln!("max slope {before:.4} → {after:.4}; lit-side RMSE {noise_before:.5} → {noise_after:.5}");
    assert!(after >= 0.9 * before, "slope {before} → {after}");
    assert!(noise_after < noise_before, "the noise still drops: {noise_before} → {noise_after}");
}

/// RMSE against `e` of the columns well inside the lit half (x < 24).
fn rmse_region(lm: &Lightmap, e: f32) -> f32 {
    let d: Vec<f32> = (0..lm.height)
        .flat_map(|y| (0..24).flat_map(move |x| lm.get(x, y)))
        .map(|v| (v - e).powi(2))
        .collect();
    (d.iter().sum::<f32>() / d.len() as f32).sqrt()
}

#[test]
fn a_one_texel_step_between_parallel_floors_stays_sharp() {
    // Two floors facing +z, one texel apart in height, side by side: a ledge. The step is only
    // 2σ, so the value term alone would let it blur; the tangent-plane term must stop it.
    let (n, h, sigma) = (32, 1.0 / 32.0, 0.5);
    let mut rng = Rng(5);
    let low = Plane { origin: Vec3::ZERO, u: Vec3::X, v: Vec3::Y };
    let high = Plane { origin: Vec3::new(1.0, 0.0, h), u: Vec3::X, v: Vec3::Y };
    let (a, ga) = page(n, h, &low, sigma, &mut rng, |_| 1.0);
    let (b, gb) = page(n, h, &high, sigma, &mut rng, |_| 2.0);
    let run = |plane_sigma: f32| {
        let mut pages = vec![a.clone(), b.clone()];
        let settings = DenoiseSettings { plane_sigma, ..Default::default() };
        let report = denoise(&mut pages, &[ga.clone(), gb.clone()], &[h, h], &settings);
        let low_edge = mean((0..n).map(|y| at(&pages[0], n - 1, y)));
        let high_edge = mean((0..n).map(|y| at(&pages[1], 0, y)));
        (low_edge, high_edge, report.cross_page_share)
    };
    let (low, high, share) = run(DenoiseSettings::default().plane_sigma);
    let (low_off, high_off, share_off) = run(f32::INFINITY);
    eprintln!(
        "ledge edge means: low {low:.4}, high {high:.4} (share {share:.2e}); \
         without the plane term {low_off:.4}, {high_off:.4} (share {share_off:.3})"
    );
    let (off, off_control) =
        ((low - 1.0).abs() + (high - 2.0).abs(), (low_off - 1.0).abs() + (high_off - 2.0).abs());
    assert!(off < 0.1 * sigma, "the edges keep their floors' values: {low} {high}");
    assert!(share < 1e-5, "{share}");
    assert!(off_control > 4.0 * off, "the control does blur: {low_off} {high_off}");
}

#[test]
fn noise_free_texels_and_unowned_texels_stay_as_they_are() {
    let n = 16;
    let (mut lm, mut guides) = page(n, 1.0 / n as f32, &XY, 0.0, &mut Rng(6), |p| 1.0 + 3.0 * p.x * p.y);
    lm.texels[5] = [7.0, 8.0, 9.0];
    guides[5] = None;
    let before = lm.clone();
    let mut pages = vec![lm];
    denoise(&mut pages, &[guides], &[1.0 / n as f32], &DenoiseSettings::default());
    assert_eq!(pages[0].texels[5], [7.0, 8.0, 9.0]);
    let worst = channels(&pages[0]).zip(channels(&before)).map(|(a, b)| (a - b).abs()).fold(0.0, f32::max);
    assert!(worst < 1e-5, "a noise-free texel moved by {worst}");
}

#[test]
fn quiet_texels_beside_noisy_ones_keep_their_precision() {
    // One plane, E = 4 everywhere: the left half quiet (σ 0.01), the right half noisy (σ 0.3).
    let (n, h, quiet, noisy) = (64, 1.0 / 64.0, 0.01, 0.3);
    let mut rng = Rng(9);
    let (mut lm, mut guides) = page(n, h, &XY, quiet, &mut rng, |_| 4.0);
    for (t, g) in lm.texels.iter_mut().zip(guides.iter_mut()) {
        let g = g.as_mut().unwrap();
        if g.position.x > 0.5 {
            *t = [0; 3].map(|_| 4.0 + noisy * rng.normal());
            g.variance = noisy * noisy;
        }
    }
    let mut pages = vec![lm];
    denoise(&mut pages, &[guides], &[h], &DenoiseSettings::default());
    // The two quiet columns next to the noisy half.
    let band: Vec<f32> = (0..n).flat_map(|y| [30, 31].map(|x| at(&pages[0], x, y))).collect();
    let err = (band.iter().map(|v| (v - 4.0).powi(2)).sum::<f32>() / band.len() as f32).sqrt();
    let noisy_side = (0..n).flat_map(|y| (40..64).map(move |x| (x, y)));
    let far = mean(noisy_side.map(|(x, y)| (at(&pages[0], x, y) - 4.0).powi(2))).sqrt();
    eprintln!("quiet band RMSE {err:.4} (σ {quiet}); noisy side RMSE {far:.4} (σ {noisy})");
    assert!(err < quiet, "quiet texels took up their noisy neighbours' noise: {err}");
    assert!(far < noisy / 4.0, "the noisy side is still filtered: {far}");
}

/// A 1 × 1 m sheet bent 60° along x = 0.5 with smooth normals, one material, laid out by charts.
fn bent_sheet() -> Scene {
    let n = 8;
    let mut m = Mesh { name: "sheet".into(), ..Default::default() };
    let (s, c) = 60f32.to_radians().sin_cos();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            let p = if u <= 0.5 {
                Vec3::new(u, v, 0.0)
            } else {
                Vec3::new(0.5 + (u - 0.5) * c, v, (u - 0.5) * s)
            };
            let normal = if u < 0.5 {
                Vec3::Z
            } else if u > 0.5 {
                Vec3::new(-s, 0.0, c)
            } else {
                Vec3::new(-s, 0.0, 1.0 + c).normalize()
            };
            m.positions.push(p);
            m.normals.push(normal);
            m.uv0.push(Vec2::new(u, v));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            m.indices.extend([
                id(i, j),
                id(i + 1, j),
                id(i + 1, j + 1),
                id(i, j),
                id(i + 1, j + 1),
                id(i, j + 1),
            ]);
        }
    }
    Scene { meshes: vec![m], materials: vec![Material::default()], ..Default::default() }
}

#[test]
fn chart_layouts_denoise_to_the_same_bytes_on_one_and_two_threads() {
    let scene = bent_sheet();
    let atlas = layout(
        &scene,
        &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.02), ..Default::default() }),
    )
    .unwrap();
    assert!(atlas.charts >= 2, "{} charts", atlas.charts);
    let mut guides = atlas_guides(&atlas, &Shading::new(&atlas.scene));
    let mut rng = Rng(7);
    let mut pages: Vec<Lightmap> =
        atlas.pages.iter().map(|p| Lightmap::new(p.width, p.height, p.filter)).collect();
    for (lm, g) in pages.iter_mut().zip(&mut guides) {
        for (t, g) in lm.texels.iter_mut().zip(g.iter_mut()) {
            if let Some(g) = g {
                g.variance = 0.04;
                *t = [0; 3].map(|_| 2.0 + g.position.x + 0.2 * rng.normal());
            }
        }
    }
    let sizes = texel_sizes(&pages, &guides);
    assert!(sizes.iter().all(|&s| (s - 0.02).abs() < 0.002), "texel sizes {sizes:?}");
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let mut out = pages.clone();
        let report = pool.install(|| denoise(&mut out, &guides, &sizes, &DenoiseSettings::default()));
        (out, report)
    };
    let ((one, r1), (two, r2)) = (run(1), run(2));
    let bits = |p: &[Lightmap]| {
        p.iter().flat_map(|l| l.texels.iter().flatten().map(|v| v.to_bits())).collect::<Vec<_>>()
    };
    assert_eq!(bits(&one), bits(&two));
    assert_eq!((r1.texels, r1.mean_neighbours.to_bits()), (r2.texels, r2.mean_neighbours.to_bits()));
    assert_ne!(bits(&one), bits(&pages), "the filter did something");
    eprintln!("{r1:?}");
}

/// Cost on the cloister (run with `--release -- --ignored --nocapture`).
#[test]
#[ignore]
fn cloister_cost() {
    let scene = lumel_builtin::load("cloister").unwrap();
    let atlas = layout(&scene, &AtlasSettings::default()).unwrap();
    let t = std::time::Instant::now();
    let mut guides = atlas_guides(&atlas, &Shading::new(&atlas.scene));
    let guide_seconds = t.elapsed().as_secs_f64();
    let mut rng = Rng(8);
    let mut pages: Vec<Lightmap> =
        atlas.pages.iter().map(|p| Lightmap::new(p.width, p.height, p.filter)).collect();
    for (lm, g) in pages.iter_mut().zip(&mut guides) {
        for (t, g) in lm.texels.iter_mut().zip(g.iter_mut()) {
            if let Some(g) = g {
                let e = 100.0 + 50.0 * (g.position.x * 0.7).sin();
                g.variance = (0.1 * e) * (0.1 * e);
                *t = [0; 3].map(|_| e * (1.0 + 0.1 * rng.normal()));
            }
        }
    }
    let t = std::time::Instant::now();
    let sizes = texel_sizes(&pages, &guides);
    let size_seconds = t.elapsed().as_secs_f64();
    let input = pages.clone();
    let cpu = cpu_seconds();
    let report = denoise(&mut pages, &guides, &sizes, &DenoiseSettings::default());
    let cpu = cpu_seconds() - cpu;
    let mut one = input.clone();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let single = pool.install(|| denoise(&mut one, &guides, &sizes, &DenoiseSettings::default()));
    let same = one.iter().zip(&pages).all(|(a, b)| {
        a.texels.iter().flatten().zip(b.texels.iter().flatten()).all(|(x, y)| x.to_bits() == y.to_bits())
    });
    assert!(same, "1 and {} threads differ", rayon::current_num_threads());
    let all: usize = pages.iter().map(|p| p.texels.len()).sum();
    eprintln!(
        "cloister: {} pages, {all} texels, {} guided; guides {guide_seconds:.2} s, texel sizes {size_seconds:.3} s, \
         denoise {:.2} s on {} threads ({cpu:.2} s CPU), {:.2} s on 1 (same bytes); {report:?}",
        pages.len(),
        report.texels,
        report.seconds,
        rayon::current_num_threads(),
        single.seconds
    );
}

/// User + system time of this process (Linux `/proc`; 0 elsewhere), at 100 ticks per second.
fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let tick = |i: usize| fields.get(i).and_then(|f| f.parse::<f64>().ok()).unwrap_or(0.0);
    (tick(11) + tick(12)) / 100.0
}
