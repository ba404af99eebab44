//! The integrator against closed forms: the furnace's geometric series, a rectangle's form
//! factor, AO at a corner; light that must not leak through a thin wall; determinism.

use glam::{Vec3, Vec4};
use lumel_atlas::{layout, Atlas, AtlasSettings, ChartSettings};
use lumel_bake::denoise::DenoiseSettings;
use lumel_bake::surface::SurfacePoint;
use lumel_bake::{bake, bake_with, AoSettings, BakeSettings, Resources, Samples};
use lumel_scene::{Light, LightKind, Lightmap, Material, Mesh, Scene};
use std::f32::consts::PI;

mod common;
use common::{cuboid, plane, room};

fn charts(scene: &Scene, texel: f32) -> Atlas {
    layout(scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(texel), ..Default::default() }))
        .unwrap()
}

fn fixed(n: u32) -> Samples {
    Samples { min: n, max: n, target: 0.0 }
}

/// (world point of the texel centre, value, AO, centre inside its triangle) of every owned texel.
fn texels(atlas: &Atlas, pages: &[Lightmap]) -> Vec<(Vec3, Vec3, f32, bool)> {
    let mut out = Vec::new();
    for (page, lm) in atlas.pages.iter().zip(pages) {
        let mesh = &atlas.scene.meshes[page.batch];
        for y in 0..page.height {
            for x in 0..page.width {
                let Some(s) = page.sample(x, y) else { continue };
                let p = SurfacePoint::at(mesh, &s).position;
                let i = (y * page.width + x) as usize;
                let ao = lm.ao.as_ref().map_or(1.0, |a| a[i]);
                out.push((p, Vec3::from(lm.texels[i]), ao, s.inside));
            }
        }
    }
    out
}

fn grey(rho: f32, emission: f32) -> Material {
    Material {
        base_color: Vec4::new(rho, rho, rho, 1.0),
        emissive: Vec3::splat(emission),
        ..Default::default()
    }
}

#[test]
fn furnace_matches_the_geometric_series_of_bounces() {
    // Inside a closed box every wall emits L = 1 and reflects ρ = 0.5: after k bounces the
    // irradiance is π·L·(1 + ρ + … + ρ^k) everywhere; the default (every bounce) π·L/(1 − ρ).
    let rho = 0.5;
    let scene = Scene {
        meshes: vec![room(Vec3::ZERO, Vec3::ONE, 0)],
        materials: vec![grey(rho, 1.0)],
        ..Default::default()
    };
    let atlas = charts(&scene, 0.05);
    for bounces in [0, 1, 3, BakeSettings::default().bounces] {
        let settings = BakeSettings {
            bounces,
            direct_samples: fixed(64),
            indirect_samples: fixed(64),
            ..Default::default()
        };
        let (pages, report) = bake(&atlas, &settings, &|_, _| {}).unwrap();
        assert_eq!(report.inside_texels, 0);
        let all = texels(&atlas, &pages);
        let mean = all.iter().map(|t| t.1.x).sum::<f32>() / all.len() as f32;
        let expected = PI * (0..=bounces).map(|k| rho.powi(k as i32)).sum::<f32>();
        assert!((mean / expected - 1.0).abs() < 0.01, "{bounces} bounces: {mean} vs {expected}");
    }
}

/// Irradiance under the corner of an a × b rectangle of radiance L at height h, parallel.
fn corner(a: f32, b: f32, h: f32, l: f32) -> f32 {
    if a == 0.0 || b == 0.0 {
        return 0.0;
    }
    let (x, y) = (a.abs() / h, b.abs() / h);
    let f = (x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan()
        + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan())
        / (2.0 * PI);
    PI * l * f * a.signum() * b.signum()
}

#[test]
fn rectangle_light_over_a_plane_matches_its_form_factor() {
    let (w, d, h, l) = (1.0, 0.5, 1.0, 1000.0);
    let light = Light {
        name: "panel".into(),
        kind: LightKind::Rect { width: w, height: d, right: Vec3::X },
        intensity: l,
        position: Vec3::new(0.0, h, 0.0),
        direction: Vec3::NEG_Y,
        ..Default::default()
    };
    let scene = Scene {
        meshes: vec![plane(1.5, 6, 0.0, 0)],
        materials: vec![grey(0.5, 0.0)],
        lights: vec![light],
        ..Default::default()
    };
    let atlas = charts(&scene, 0.04);
    let settings = BakeSettings { bounces: 0, direct_samples: fixed(1024), ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    let worst = worst_against_panel(&atlas, &pages, [w, d, h, l]);
    eprintln!("worst relative error {worst}");
    assert!(worst < 0.01, "worst relative error {worst}");
}

/// The worst relative error of the floor's texels (y = 0, |x|, |z| ≤ 1.2) against the closed
/// form under a `w` × `d` panel of radiance `l` centred at height `h`.
fn worst_against_panel(atlas: &Atlas, pages: &[Lightmap], [w, d, h, l]: [f32; 4]) -> f32 {
    let mut worst: f32 = 0.0;
    for (p, e, _, inside) in texels(atlas, pages) {
        if !inside || p.y.abs() > 1e-4 || p.x.abs() > 1.2 || p.z.abs() > 1.2 {
            continue;
        }
        // Four corner rectangles from the point to the light's corners (signed).
        let (x0, x1) = (-w / 2.0 - p.x, w / 2.0 - p.x);
        let (z0, z1) = (-d / 2.0 - p.z, d / 2.0 - p.z);
        let analytic =
            corner(x1, z1, h, l) - corner(x0, z1, h, l) - corner(x1, z0, h, l) + corner(x0, z0, h, l);
        worst = worst.max((e.x - analytic).abs() / analytic);
    }
    worst
}

/// The rectangle above as two emissive triangles of radiance `l` at height `h`, facing down.
fn emissive_panel(w: f32, d: f32, h: f32, material: usize) -> Mesh {
    let mut panel = plane(0.5, 1, h, material);
    panel.positions.iter_mut().for_each(|p| *p *= Vec3::new(w, 1.0, d));
    panel.normals.iter_mut().for_each(|n| *n = Vec3::NEG_Y);
    panel.indices.chunks_mut(3).for_each(|t| t.swap(1, 2));
    panel
}

#[test]
fn an_emissive_panel_lights_a_plane_by_its_form_factor_from_one_point_a_texel() {
    // Emissive triangles are lit in closed form (only their shadows are sampled): with nothing
    // in the way, the texel centre alone gives the exact irradiance.
    let (w, d, h, l) = (1.0, 0.5, 1.0, 1000.0);
    let scene = Scene {
        meshes: vec![plane(1.5, 6, 0.0, 0), emissive_panel(w, d, h, 1)],
        materials: vec![grey(0.5, 0.0), grey(0.0, l)],
        ..Default::default()
    };
    let atlas = charts(&scene, 0.04);
    let settings = BakeSettings { bounces: 0, direct_samples: fixed(1), denoise: None, ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    let worst = worst_against_panel(&atlas, &pages, [w, d, h, l]);
    assert!(worst < 1e-3, "worst relative error {worst}");
}

#[test]
fn an_emissive_panels_shadow_is_black_in_its_umbra_and_partial_in_its_penumbra() {
    // A 0.6 m square 0.2 m over the floor hides the whole panel from the floor's middle.
    let (w, d, h, l) = (1.0, 0.5, 1.0, 1000.0);
    let blocker = cuboid(Vec3::new(-0.3, 0.2, -0.3), Vec3::new(0.3, 0.25, 0.3), 0);
    let scene = Scene {
        meshes: vec![plane(1.5, 6, 0.0, 0), emissive_panel(w, d, h, 1), blocker],
        materials: vec![grey(0.5, 0.0), grey(0.0, l)],
        ..Default::default()
    };
    let atlas = charts(&scene, 0.04);
    let settings =
        BakeSettings { bounces: 0, direct_samples: fixed(16), denoise: None, ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    let floor: Vec<_> = texels(&atlas, &pages).into_iter().filter(|t| t.3 && t.0.y.abs() < 1e-4).collect();
    let near = |x: f32| {
        let at = Vec3::new(x, 0.0, 0.0);
        *floor.iter().min_by(|a, b| a.0.distance(at).total_cmp(&b.0.distance(at))).unwrap()
    };
    // Umbra: rays to the panel's corners cross y = 0.2 within 0.1 m of the point.
    assert_eq!(near(0.0).1.x, 0.0);
    // Penumbra beyond the blocker's edge x = 0.3: from (px, 0, 0), the part of the panel
    // beyond x = px − (px − 0.3)/0.25 shows (rays nearer pass under the blocker's top edge).
    let (p, e, _, _) = near(0.4);
    let cut = p.x - (p.x - 0.3) / 0.25;
    let strip = |x0: f32, x1: f32| 2.0 * (corner(x1 - p.x, d / 2.0, h, l) - corner(x0 - p.x, d / 2.0, h, l));
    let (expected, open) = (strip(cut, w / 2.0), strip(-w / 2.0, w / 2.0));
    assert!(
        expected < 0.8 * open && (e.x / expected - 1.0).abs() < 0.1,
        "{} against {expected} ({open} open)",
        e.x
    );
    // Far from the blocker, the panel in full view: exact.
    let (p, e, _, _) = near(1.1);
    let open = 2.0 * (corner(w / 2.0 - p.x, d / 2.0, h, l) - corner(-w / 2.0 - p.x, d / 2.0, h, l));
    assert!((e.x / open - 1.0).abs() < 1e-3, "{} against {open}", e.x);
}

/// Floor y = 0, x ∈ [0, 2]; a wall at x = 0 rising 2 m.
fn floor_beside_a_wall() -> Scene {
    let floor = plane(1.0, 4, 0.0, 0);
    let floor =
        Mesh { positions: floor.positions.iter().map(|p| *p + Vec3::new(1.0, 0.0, 0.0)).collect(), ..floor };
    let wall = cuboid(Vec3::new(-0.1, 0.0, -1.5), Vec3::new(0.0, 2.0, 1.5), 0);
    Scene { meshes: vec![floor, wall], materials: vec![grey(0.5, 0.0)], ..Default::default() }
}

#[test]
fn ao_beside_a_wall_matches_the_occluded_disk_fraction() {
    // Floor y = 0, x ∈ [0, 2]; a wall at x = 0 rising 2 m. For AO distance D, a floor point at
    // distance x from the wall sees it within D for directions with ω_x < −x/D: projected on
    // the disk (cosine weighting), the segment beyond c = x/D, of area (acos c − c√(1−c²)).
    let atlas = charts(&floor_beside_a_wall(), 0.05);
    let ao = AoSettings { distance: 1.0, strength: 1.0, samples: 1024 };
    let settings = BakeSettings { bounces: 0, direct_samples: fixed(1), ao: Some(ao), ..Default::default() };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    // Rows of floor texels at equal distance from the wall, away from the floor's ends.
    let mut rows: std::collections::BTreeMap<u32, (f32, f32, u32)> = Default::default();
    for (p, _, a, inside) in texels(&atlas, &pages) {
        if p.y.abs() > 1e-4 || !inside || p.z.abs() > 0.5 || p.x < 0.0 || p.x > 1.2 {
            continue;
        }
        let r = rows.entry((p.x * 1000.0).round() as u32).or_default();
        *r = (r.0 + p.x, r.1 + a, r.2 + 1);
    }
    assert!(rows.len() > 10);
    for (x, sum, n) in rows.into_values() {
        let (x, measured) = (x / n as f32, sum / n as f32);
        let c = x.min(1.0);
        let expected = 1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / PI;
        assert!((measured - expected).abs() < 0.01, "x = {x}: AO {measured} vs {expected}");
    }
}

#[test]
fn the_ao_channel_is_denoised_without_losing_its_shape() {
    // The scene above with 8 AO rays a texel: the filter (guided by the AO's binomial
    // variance) must cut the per-texel error against the analytic value, not add bias.
    let atlas = charts(&floor_beside_a_wall(), 0.05);
    let ao = AoSettings { distance: 1.0, strength: 1.0, samples: 8 };
    let rms = |denoise: Option<DenoiseSettings>| {
        let settings = BakeSettings {
            bounces: 0,
            direct_samples: fixed(1),
            ao: Some(ao),
            denoise,
            ..Default::default()
        };
        let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
        let (mut sum, mut n) = (0.0, 0);
        for (p, _, a, inside) in texels(&atlas, &pages) {
            if p.y.abs() > 1e-4 || !inside || p.z.abs() > 0.5 || p.x < 0.05 || p.x > 1.2 {
                continue;
            }
            let c = p.x.min(1.0);
            let expected = 1.0 - (c.acos() - c * (1.0 - c * c).sqrt()) / PI;
            sum += (a - expected).powi(2);
            n += 1;
        }
        (sum / n as f32).sqrt()
    };
    let (raw, filtered) = (rms(None), rms(Some(DenoiseSettings::default())));
    assert!(raw > 0.03, "raw AO error {raw}: too few rays to test the filter");
    // Recorded: raw 0.049, denoised 0.025.
    assert!(filtered < 0.6 * raw, "denoised AO error {filtered} vs raw {raw}");
}

/// Two rooms side by side, joined by a doorway at the far end of the thin wall between them;
/// a lamp in the left one.
fn two_rooms() -> Scene {
    let wall_a = cuboid(Vec3::new(-0.01, 0.0, -1.0), Vec3::new(0.01, 2.0, 0.6), 1);
    let lamp = Light {
        name: "lamp".into(),
        intensity: 50.0,
        position: Vec3::new(-1.0, 1.5, -0.5),
        ..Default::default()
    };
    Scene {
        meshes: vec![room(Vec3::new(-2.0, 0.0, -1.0), Vec3::new(2.0, 2.0, 1.0), 0), wall_a],
        materials: vec![grey(0.7, 0.0), grey(0.7, 0.0)],
        lights: vec![lamp],
        ..Default::default()
    }
}

#[test]
fn no_light_leaks_through_a_thin_wall() {
    let scene = two_rooms();
    let atlas = charts(&scene, 0.05);
    let direct = BakeSettings { bounces: 0, ..Default::default() };
    let (pages, _) = bake(&atlas, &direct, &|_, _| {}).unwrap();
    // The right room's floor, left of the doorway: no direct light at all, even hard by the wall.
    let dark = |p: Vec3| p.y.abs() < 1e-4 && p.x > 0.0 && p.z < 0.5;
    let all = texels(&atlas, &pages);
    let lit_dark: Vec<_> = all.iter().filter(|t| dark(t.0) && t.1.max_element() > 0.0).collect();
    assert!(lit_dark.is_empty(), "{} dark-side texels lit, first {:?}", lit_dark.len(), lit_dark.first());
    // With bounces, light goes round through the doorway: the dark room gets some, far less.
    let gi = BakeSettings { bounces: 2, ..Default::default() };
    let (pages, _) = bake(&atlas, &gi, &|_, _| {}).unwrap();
    let all = texels(&atlas, &pages);
    let mean = |f: &dyn Fn(Vec3) -> bool| {
        let v: Vec<f32> = all.iter().filter(|t| f(t.0)).map(|t| t.1.x).collect();
        v.iter().sum::<f32>() / v.len() as f32
    };
    let dark_mean = mean(&|p| dark(p) && p.x > 0.1);
    let lit_mean = mean(&|p| p.y.abs() < 1e-4 && p.x < -0.1 && p.z < 0.5);
    assert!(dark_mean > 0.0 && dark_mean < 0.2 * lit_mean, "dark {dark_mean}, lit {lit_mean}");
}

/// A room split in two by a 2 cm wall that touches the floor, the ceiling and both side
/// walls; a lamp on the left. No light can reach the right side.
fn sealed_rooms() -> Scene {
    let wall = cuboid(Vec3::new(-0.01, 0.0, -1.0), Vec3::new(0.01, 2.5, 1.5), 1);
    let lamp = Light {
        name: "lamp".into(),
        intensity: 50.0,
        position: Vec3::new(-1.0, 1.5, 0.0),
        ..Default::default()
    };
    Scene {
        meshes: vec![room(Vec3::new(-2.0, 0.0, -1.0), Vec3::new(2.0, 2.5, 1.5), 0), wall],
        materials: vec![grey(0.8, 0.0), grey(0.8, 0.0)],
        lights: vec![lamp],
        ..Default::default()
    }
}

#[test]
fn no_light_leaks_past_a_wall_that_touches_floor_ceiling_and_sides() {
    let scene = sealed_rooms();
    for texel in [0.05, 0.03] {
        let atlas = charts(&scene, texel);
        for denoise in [true, false] {
            let mut settings = BakeSettings::default();
            if !denoise {
                settings.denoise = None;
            }
            let (pages, report) = bake(&atlas, &settings, &|_, _| {}).unwrap();
            assert!(report.bounces > 10, "{} bounces", report.bounces);
            let all = texels(&atlas, &pages);
            let lit: Vec<f32> = all.iter().filter(|t| t.0.x < -0.01).map(|t| t.1.max_element()).collect();
            let lit_mean = lit.iter().sum::<f32>() / lit.len() as f32;
            // Texels whose whole footprint lies on the dark side, wall faces included.
            let dark = all.iter().filter(|t| t.0.x > 0.01 + 0.75 * texel || (t.0.x - 0.01).abs() < 1e-4);
            let worst = dark.map(|t| (t.1.max_element(), t.0)).max_by(|a, b| a.0.total_cmp(&b.0)).unwrap();
            assert!(
                worst.0 <= 1e-4 * lit_mean,
                "texel {texel}, denoise {denoise}: {} lux at {} (lit side {lit_mean})",
                worst.0,
                worst.1
            );
        }
    }
}

#[test]
fn bakes_are_identical_with_one_and_two_threads() {
    let scene = two_rooms();
    let atlas = charts(&scene, 0.1);
    let run = |threads| {
        let s = BakeSettings { ao: Some(AoSettings::default()), ..Default::default() };
        bake_with(&atlas, &s, &Resources { threads: Some(threads), ..Default::default() }, &|_, _| {})
            .unwrap()
            .0
    };
    let (a, b) = (run(1), run(2));
    for (p, q) in a.iter().zip(&b) {
        let bits = |l: &Lightmap| l.texels.iter().flatten().map(|v| v.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(p), bits(q));
        assert_eq!(p.ao, q.ao);
    }
}

/// Least-squares fit of a quadratic in (u, v) to `samples`; the RMS of the residuals.
fn quadratic_residual(samples: &[(f64, f64, f64)]) -> f64 {
    let basis = |u: f64, v: f64| [1.0, u, v, u * u, u * v, v * v];
    let mut a = [[0.0f64; 7]; 6];
    for &(u, v, z) in samples {
        let b = basis(u, v);
        for i in 0..6 {
            for j in 0..6 {
                a[i][j] += b[i] * b[j];
            }
            a[i][6] += b[i] * z;
        }
    }
    // Gauss-Jordan elimination with partial pivoting.
    for c in 0..6 {
        let p = (c..6).max_by(|&x, &y| a[x][c].abs().total_cmp(&a[y][c].abs())).unwrap();
        a.swap(c, p);
        let pivot = a[c];
        for (r, row) in a.iter_mut().enumerate() {
            if r != c {
                let f = row[c] / pivot[c];
                row.iter_mut().zip(pivot).skip(c).for_each(|(x, p)| *x -= f * p);
            }
        }
    }
    let coef: Vec<f64> = (0..6).map(|i| a[i][6] / a[i][i]).collect();
    let sq: f64 = samples
        .iter()
        .map(|&(u, v, z)| {
            let fit: f64 = basis(u, v).iter().zip(&coef).map(|(b, c)| b * c).sum();
            (z - fit).powi(2)
        })
        .sum();
    (sq / samples.len() as f64).sqrt()
}

#[test]
fn a_wall_lit_from_afar_is_smooth_after_denoising_at_the_defaults() {
    // A closed 4 × 3 × 5 m room of albedo 0.7, a lamp near the far end: the near wall (z = 0)
    // is lit mostly by bounced light, smooth; at the defaults (its own texel density) its
    // central 2 × 1.5 m varies around a quadratic fit by at most 1 % of its mean (0.75 %
    // when recorded; 4.3 % without the denoiser).
    let lamp = Light {
        name: "lamp".into(),
        intensity: 200.0,
        position: Vec3::new(2.0, 2.0, 4.0),
        ..Default::default()
    };
    let scene = Scene {
        meshes: vec![room(Vec3::ZERO, Vec3::new(4.0, 3.0, 5.0), 0)],
        materials: vec![grey(0.7, 0.0)],
        lights: vec![lamp],
        ..Default::default()
    };
    let atlas = layout(&scene, &AtlasSettings::default()).unwrap();
    let (pages, _) = bake(&atlas, &BakeSettings::default(), &|_, _| {}).unwrap();
    let wall: Vec<(f64, f64, f64)> = texels(&atlas, &pages)
        .iter()
        .filter(|t| t.0.z.abs() < 1e-4 && (1.0..3.0).contains(&t.0.x) && (0.75..2.25).contains(&t.0.y))
        .map(|t| (t.0.x as f64, t.0.y as f64, t.1.x as f64))
        .collect();
    assert!(wall.len() > 1000, "{} texels", wall.len());
    let mean = wall.iter().map(|t| t.2).sum::<f64>() / wall.len() as f64;
    let relative = quadratic_residual(&wall) / mean;
    eprintln!("relative deviation around a quadratic fit: {:.2} %", relative * 100.0);
    assert!(relative <= 0.01, "relative deviation {relative} around a quadratic fit (mean {mean} lux)");
}
