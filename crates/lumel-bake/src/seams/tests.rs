use super::*;
use lumel_atlas::{layout, AtlasSettings, ChartSettings};
use lumel_scene::{Material, Mesh, Scene};

/// Two 1 m quads meeting at 45° along x = 1: two charts. `smooth`: the normals at the hinge
/// are shared (a smooth bend), else each quad keeps its face normal (a crease). `materials`:
/// 1 puts both quads in one batch (one page), 2 gives each its own material (two pages).
fn hinge(smooth: bool, materials: usize) -> Scene {
    let (s, c) = 45f32.to_radians().sin_cos();
    let bend = Vec3::new(1.0 + c, 0.0, s);
    let up = Vec3::NEG_Z;
    let tilted = Vec3::new(-s, 0.0, -c);
    let mid = if smooth { (up + tilted).normalize() } else { up };
    let quad = |p: [Vec3; 4], n: [Vec3; 4], material: usize| Mesh {
        name: format!("quad{material}"),
        material,
        positions: p.to_vec(),
        normals: n.to_vec(),
        uv0: vec![Vec2::ZERO; 4],
        indices: vec![0, 1, 2, 0, 2, 3],
        ..Default::default()
    };
    let flat = quad([Vec3::ZERO, Vec3::X, Vec3::X + Vec3::Y, Vec3::Y], [up, mid, mid, up], 0);
    let second = if materials == 2 { 1 } else { 0 };
    let far_mid = if smooth { mid } else { tilted };
    let bent =
        quad([Vec3::X, bend, bend + Vec3::Y, Vec3::X + Vec3::Y], [far_mid, tilted, tilted, far_mid], second);
    let materials =
        (0..materials).map(|i| Material { name: format!("m{i}"), ..Default::default() }).collect();
    Scene { meshes: vec![flat, bent], materials, ..Default::default() }
}

fn atlas(scene: &Scene) -> Atlas {
    let settings = ChartSettings { texel_size: Some(0.05), ..Default::default() };
    layout(scene, &AtlasSettings::Charts(settings)).unwrap()
}

/// Pages filled with a fixed pseudo-random pattern.
fn noisy_pages(atlas: &Atlas) -> Vec<Lightmap> {
    atlas
        .pages
        .iter()
        .enumerate()
        .map(|(k, page)| {
            let mut lm = Lightmap::new(page.width, page.height, page.filter);
            for (i, t) in lm.texels.iter_mut().enumerate() {
                let v = ((i * 7919 + k * 104729) % 101) as f32;
                *t = [v, 100.0 - v, 1.0];
            }
            lm
        })
        .collect()
}

/// Largest difference between the two sides' reads along the seams.
fn gap(reads: &[[Read; 2]], pages: &[Lightmap]) -> f32 {
    reads.iter().map(|[a, b]| (a.value(pages) - b.value(pages)).abs().max_element()).fold(0.0, f32::max)
}

#[test]
fn stitching_makes_both_sides_of_a_chart_border_agree() {
    let atlas = atlas(&hinge(true, 1));
    assert_eq!((atlas.charts, atlas.pages.len()), (2, 1));
    let mut pages = noisy_pages(&atlas);
    let (reads, seams) = seam_reads(&atlas, &pages);
    assert_eq!(seams, 1);
    assert!(reads.len() >= 40, "{} seam samples", reads.len());
    let before = gap(&reads, &pages);
    assert_eq!(stitch(&atlas, &mut pages, 16), 1);
    let after = gap(&reads, &pages);
    assert!(after < 0.05 * before, "seam gap {before} → {after}");
}

#[test]
fn stitching_joins_two_pages_of_two_materials() {
    let atlas = atlas(&hinge(true, 2));
    assert_eq!((atlas.charts, atlas.pages.len()), (2, 2));
    let mut pages = noisy_pages(&atlas);
    let (reads, _) = seam_reads(&atlas, &pages);
    assert!(reads.iter().all(|[a, b]| a.page != b.page), "every seam read pairs the two pages");
    let before = gap(&reads, &pages);
    assert_eq!(stitch(&atlas, &mut pages, 16), 1);
    let after = gap(&reads, &pages);
    assert!(after < 0.05 * before, "seam gap {before} → {after}");
}

#[test]
fn creases_are_not_stitched() {
    for materials in [1, 2] {
        let atlas = atlas(&hinge(false, materials));
        let mut pages = noisy_pages(&atlas);
        let before = pages.clone();
        assert_eq!(stitch(&atlas, &mut pages, 16), 0, "{materials} materials");
        assert!(pages.iter().zip(&before).all(|(a, b)| a.texels == b.texels));
    }
}

#[test]
fn stitching_changes_the_ring_not_the_chart_inside() {
    let atlas = atlas(&hinge(true, 2));
    let mut pages = noisy_pages(&atlas);
    let before = pages.clone();
    stitch(&atlas, &mut pages, 8);
    let (mut ring, mut inside) = (0.0f32, 0.0f32);
    for (k, page) in atlas.pages.iter().enumerate() {
        for y in 0..page.height {
            for x in 0..page.width {
                let i = (y * page.width + x) as usize;
                let d =
                    (Vec3::from(pages[k].texels[i]) - Vec3::from(before[k].texels[i])).abs().max_element();
                match page.sample(x, y) {
                    Some(s) if s.inside => inside = inside.max(d),
                    _ => ring = ring.max(d),
                }
            }
        }
    }
    assert!(ring > 10.0, "the ring moves: {ring}");
    assert!(inside < 0.02 * ring, "inside texels nearly keep their values: {inside} (ring {ring})");
}

#[test]
fn no_sweeps_leave_the_pages_as_baked() {
    let atlas = atlas(&hinge(true, 1));
    let mut pages = noisy_pages(&atlas);
    let before = pages.clone();
    assert_eq!(stitch(&atlas, &mut pages, 0), 0);
    assert!(pages.iter().zip(&before).all(|(a, b)| a.texels == b.texels));
}
