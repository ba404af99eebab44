//! Chart packing and density: folds cut up, shapes nested, per-mesh texel sizes, page limits.

use glam::{Vec2, Vec3};
use lumel_atlas::layout::{barycentric, Atlas};
use lumel_atlas::{layout, AtlasError, AtlasSettings, ChartSettings};
use lumel_scene::{Material, Mesh, Scene};

mod common;
use common::{scene, sheet};

fn charts(scene: &Scene, s: ChartSettings) -> Result<Atlas, AtlasError> {
    layout(scene, &AtlasSettings::Charts(s))
}

fn footprint_area(t: &[Vec2; 3]) -> f32 {
    0.5 * (t[1] - t[0]).perp_dot(t[2] - t[0]).abs()
}

/// Texel centres strictly inside more than one footprint of the page, over all pages.
fn doubly_covered(atlas: &Atlas) -> usize {
    let mut doubles = 0;
    for page in &atlas.pages {
        let mut count = vec![0u8; page.texel_count()];
        for t in &page.footprints {
            let lo = t[0].min(t[1]).min(t[2]).floor().max(Vec2::ZERO);
            let hi = t[0].max(t[1]).max(t[2]).ceil();
            for y in lo.y as u32..(hi.y as u32).min(page.height) {
                for x in lo.x as u32..(hi.x as u32).min(page.width) {
                    let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    if barycentric(c, t[0], t[1], t[2]).iter().all(|&w| w > 1e-4) {
                        count[(y * page.width + x) as usize] += 1;
                    }
                }
            }
        }
        doubles += count.iter().filter(|&&c| c > 1).count();
    }
    doubles
}

/// A ramp winding 1.5 turns round a post, rising 0.5 m: its normals stay within 2° of the
/// vertical, so it is one planar chart by the cone test, yet its projection folds over itself.
fn helical_ramp() -> Mesh {
    sheet(90, |s, t| {
        let a = s * 3.0 * std::f32::consts::PI;
        let r = 2.0 + t;
        Vec3::new(r * a.cos(), 0.5 * s, r * a.sin())
    })
}

#[test]
fn a_chart_that_folds_over_itself_is_cut_until_no_two_triangles_overlap() {
    let atlas =
        charts(&scene(vec![helical_ramp()]), ChartSettings { texel_size: Some(0.05), ..Default::default() })
            .unwrap();
    // Cut along the surface, a turn and a half needs a few pieces, not hundreds.
    assert!((2..=8).contains(&atlas.charts), "{} charts", atlas.charts);
    assert_eq!(doubly_covered(&atlas), 0);
    // The cut keeps the ramp's area: the footprints sum to its area in texels.
    let area: f32 = atlas.pages.iter().flat_map(|p| &p.footprints).map(footprint_area).sum();
    let mesh = helical_ramp();
    let world: f32 = mesh
        .indices
        .chunks_exact(3)
        .map(|t| {
            let [a, b, c] = [0, 1, 2].map(|k| mesh.positions[t[k] as usize]);
            0.5 * (b - a).cross(c - a).length()
        })
        .sum();
    assert!((area * 0.05 * 0.05 / world - 1.0).abs() < 0.01, "{area} texels for {world} m²");
}

/// A 10 m × 10 m U (a 6 m × 8 m notch cut from the top) of 2 m quads, one chart.
fn u_shape() -> Mesh {
    let mut m = Mesh { name: "u".into(), ..Default::default() };
    for j in 0..6 {
        for i in 0..6 {
            m.positions.push(Vec3::new(2.0 * i as f32, 2.0 * j as f32, 0.0));
            m.normals.push(Vec3::Z);
            m.uv0.push(Vec2::ZERO);
        }
    }
    for j in 0..5u32 {
        for i in 0..5u32 {
            if (1..=3).contains(&i) && j >= 1 {
                continue;
            }
            let v = |i: u32, j: u32| j * 6 + i;
            m.indices.extend([v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j), v(i + 1, j + 1), v(i, j + 1)]);
        }
    }
    m
}

/// A 4 m × 4 m square away from the U, of the same material.
fn square() -> Mesh {
    sheet(2, |s, t| Vec3::new(4.0 * s, 4.0 * t, 5.0))
}

#[test]
fn a_small_chart_nests_in_a_large_one_s_notch() {
    let meshes = [u_shape(), square()].map(|m| Mesh { material: 0, ..m });
    let s = Scene { meshes: meshes.to_vec(), materials: vec![Material::default()], ..Default::default() };
    let atlas = charts(&s, ChartSettings { texel_size: Some(0.1), ..Default::default() }).unwrap();
    assert_eq!(atlas.charts, 2);
    assert_eq!(atlas.pages.len(), 1);
    let page = &atlas.pages[0];
    // The U alone needs 100 texels and its margins a side: the square (40 + margins) can only
    // be beside it or inside the notch; bounding-box packing would need ≥ 142 texels.
    assert!(page.width <= 104 && page.height <= 104, "{}×{}", page.width, page.height);
    assert_eq!(doubly_covered(&atlas), 0);
}

#[test]
fn a_mesh_s_own_texel_size_overrides_the_scene_s() {
    let fine = Mesh { texel_size: Some(0.05), ..sheet(4, |s, t| Vec3::new(4.0 * s, 3.0 * t, 0.0)) };
    let coarse = sheet(4, |s, t| Vec3::new(4.0 * s, 3.0 * t, 5.0));
    let meshes = [fine, coarse].map(|m| Mesh { material: 0, ..m });
    let s = Scene { meshes: meshes.to_vec(), materials: vec![Material::default()], ..Default::default() };
    let atlas = charts(&s, ChartSettings { texel_size: Some(0.1), ..Default::default() }).unwrap();
    assert_eq!(atlas.pages.len(), 1, "one material, one page");
    let (mut at_fine, mut at_coarse) = (0.0, 0.0);
    let batch = &atlas.scene.meshes[atlas.pages[0].batch];
    for (t, fp) in atlas.pages[0].footprints.iter().enumerate() {
        let z = batch.positions[batch.indices[3 * t] as usize].z;
        *if z < 1.0 { &mut at_fine } else { &mut at_coarse } += footprint_area(fp);
    }
    // 12 m² at 0.05 m and at 0.1 m per texel.
    assert!((at_fine / 4800.0 - 1.0).abs() < 1e-3, "{at_fine}");
    assert!((at_coarse / 1200.0 - 1.0).abs() < 1e-3, "{at_coarse}");
}

#[test]
fn a_bad_override_is_refused() {
    let m = Mesh { texel_size: Some(-1.0), ..sheet(1, |s, t| Vec3::new(s, t, 0.0)) };
    let e = charts(&scene(vec![m]), ChartSettings::default()).unwrap_err();
    assert!(matches!(e, AtlasError::BadTexelSize(t) if t == -1.0), "{e}");
}

#[test]
fn more_pages_than_allowed_is_a_clear_error() {
    let s = scene(vec![sheet(10, |s, t| Vec3::new(8.0 * s, 8.0 * t, 0.0))]);
    let settings = ChartSettings { texel_size: Some(0.02), max_page_size: 256, ..Default::default() };
    let pages = charts(&s, settings).unwrap().pages.len();
    assert!(pages >= 3, "{pages}");
    let e = charts(&s, ChartSettings { max_pages: Some(2), ..settings }).unwrap_err();
    assert!(matches!(e, AtlasError::TooManyPages { pages: p, max: 2 } if p == pages), "{e}");
    assert!(e.to_string().contains("ChartSettings::max_pages"), "{e}");
    assert!(charts(&s, ChartSettings { max_pages: Some(pages as u32), ..settings }).is_ok());
}
