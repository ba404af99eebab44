//! Chart atlases: charting, stretch, utilisation, bleeding, vertex splits, pages.

use glam::{Vec2, Vec3};
use lumel_atlas::layout::{Atlas, Ownership, Page};
use lumel_atlas::{layout, AtlasSettings, ChartSettings, GridSettings};
use lumel_scene::{Mesh, Scene};
use std::collections::HashMap;

mod common;
use common::{scene, sheet, Rng};

fn wall() -> Mesh {
    sheet(10, |s, t| Vec3::new(4.0 * s, 3.0 * t, 0.0))
}

/// Open cylinder of radius 1 and height 3: a sheet wrapped round (seam welded by position).
fn cylinder(segments: u32) -> Mesh {
    let mut m = sheet(segments, |s, t| {
        let a = s * std::f32::consts::TAU;
        Vec3::new(a.cos(), 3.0 * t, -a.sin())
    });
    // Snap the seam column exactly onto the first one so welding joins them.
    let n = segments + 1;
    for j in 0..n {
        m.positions[(j * n + segments) as usize] = m.positions[(j * n) as usize];
    }
    m
}

fn bumpy() -> Mesh {
    sheet(10, |s, t| Vec3::new(3.0 * s, 0.6 * (5.0 * s).sin() * (4.0 * t).cos(), 3.0 * t))
}

fn charts(scene: &Scene, s: ChartSettings) -> Atlas {
    layout(scene, &AtlasSettings::Charts(s)).unwrap()
}

fn chart_of(page: &Page) -> &[u32] {
    let Ownership::Raster { chart, .. } = &page.ownership else { panic!("raster ownership") };
    chart
}

#[test]
fn a_flat_subdivided_wall_is_one_chart_with_no_split_vertices() {
    let atlas = charts(&scene(vec![wall()]), ChartSettings { texel_size: Some(0.05), ..Default::default() });
    assert_eq!(atlas.charts, 1);
    assert_eq!(atlas.pages.len(), 1);
    assert_eq!(atlas.vertices_out, atlas.vertices_in);
    // 4 m × 3 m at 5 cm: 80 × 60 covered texels, plus margin.
    let page = &atlas.pages[0];
    let (long, short) = (page.width.max(page.height), page.width.min(page.height));
    assert!(long <= 84 && short <= 64, "{}x{}", page.width, page.height);
    assert!(atlas.covered_texels >= 80 * 60, "{}", atlas.covered_texels);
}

/// Singular values of the map from a triangle to its footprint, in world units.
fn stretch(p: [Vec3; 3], q: [Vec2; 3]) -> (f32, f32, f32) {
    let e1 = (p[1] - p[0]).normalize();
    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    let e2 = n.cross(e1);
    let z = [
        Vec2::ZERO,
        Vec2::new((p[1] - p[0]).length(), 0.0),
        Vec2::new((p[2] - p[0]).dot(e1), (p[2] - p[0]).dot(e2)),
    ];
    let (a, b) = (z[1] - z[0], z[2] - z[0]);
    let (u, v) = (q[1] - q[0], q[2] - q[0]);
    let det = a.perp_dot(b);
    let j0 = (u * b.y - v * a.y) / det;
    let j1 = (v * a.x - u * b.x) / det;
    let f = j0.length_squared() + j1.length_squared();
    let d = j0.perp_dot(j1);
    let disc = (f * f - 4.0 * d * d).max(0.0).sqrt();
    (((f + disc) / 2.0).sqrt(), ((f - disc) / 2.0).sqrt(), d)
}

#[test]
fn cylinder_charts_stay_within_the_stretch_bound() {
    let ts = 0.02;
    let settings = ChartSettings { texel_size: Some(ts), ..Default::default() };
    let atlas = charts(&scene(vec![cylinder(32)]), settings);
    // A 30° cone around the seed: arcs of up to 60°, so 6 to 12 charts round the column.
    assert!((6..=12).contains(&atlas.charts), "{} charts", atlas.charts);
    for page in &atlas.pages {
        let mesh = &atlas.scene.meshes[page.batch];
        let charts = chart_of(page);
        let mut sign: HashMap<u32, f32> = HashMap::new();
        for (t, fp) in page.footprints.iter().enumerate() {
            let p = [0, 1, 2].map(|c| mesh.positions[mesh.indices[3 * t + c] as usize]);
            let (s1, s2, det) = stretch(p, fp.map(|v| v * ts));
            assert!(
                s1 <= settings.max_stretch && 1.0 / s2 <= settings.max_stretch,
                "triangle {t}: {s1} {s2}"
            );
            // Within a chart, no triangle is flipped against the others.
            let s = *sign.entry(charts[t]).or_insert(det.signum());
            assert_eq!(s, det.signum(), "triangle {t} flipped in its chart");
        }
    }
}

/// Independent conservative rasteriser: texel squares overlapping a triangle (strictly).
fn covered(page: &Page) -> u64 {
    let mut hit = vec![false; page.texel_count()];
    for t in &page.footprints {
        let lo = t[0].min(t[1]).min(t[2]);
        let hi = t[0].max(t[1]).max(t[2]);
        for y in lo.y.floor() as i64..hi.y.ceil() as i64 {
            for x in lo.x.floor() as i64..hi.x.ceil() as i64 {
                let (fx, fy) = (x as f32, y as f32);
                let box_ok = lo.x < fx + 1.0 && hi.x > fx && lo.y < fy + 1.0 && hi.y > fy;
                let sq = [(fx, fy), (fx + 1.0, fy), (fx, fy + 1.0), (fx + 1.0, fy + 1.0)]
                    .map(|(a, b)| Vec2::new(a, b));
                let separated = (0..3).any(|e| {
                    let (p, q, r) = (t[e], t[(e + 1) % 3], t[(e + 2) % 3]);
                    let side = (q - p).perp_dot(r - p);
                    side != 0.0 && sq.iter().all(|&c| (q - p).perp_dot(c - p) * side <= 0.0)
                });
                if box_ok && !separated {
                    hit[(y as u32 * page.width + x as u32) as usize] = true;
                }
            }
        }
    }
    hit.iter().filter(|&&h| h).count() as u64
}

fn mixed() -> Scene {
    scene(vec![wall(), cylinder(16), bumpy()])
}

#[test]
fn reported_utilisation_is_recomputed_from_the_footprints() {
    let atlas = charts(&mixed(), ChartSettings { texel_size: Some(0.03), ..Default::default() });
    let recount: u64 = atlas.pages.iter().map(covered).sum();
    assert_eq!(recount, atlas.covered_texels);
    let all: u64 = atlas.pages.iter().map(|p| p.texel_count() as u64).sum();
    assert_eq!(atlas.utilisation(), recount as f64 / all as f64);
    assert!(atlas.utilisation() > 0.3 && atlas.utilisation() <= 1.0, "{}", atlas.utilisation());
    // Every covered texel is owned.
    for page in &atlas.pages {
        let owned = (0..page.height)
            .flat_map(|y| (0..page.width).map(move |x| (x, y)))
            .filter(|&(x, y)| page.owner(x, y).is_some());
        assert!(owned.count() as u64 >= covered(page));
    }
}

#[test]
fn bilinear_taps_never_read_another_chart() {
    let atlas = charts(&mixed(), ChartSettings { texel_size: Some(0.03), ..Default::default() });
    let mut rng = Rng(5);
    let mut taps = 0u64;
    for page in &atlas.pages {
        let mesh = &atlas.scene.meshes[page.batch];
        let uv1 = mesh.uv1.as_ref().unwrap();
        let size = Vec2::new(page.width as f32, page.height as f32);
        let charts = chart_of(page);
        for tri in 0..mesh.indices.len() / 3 {
            let corners = [0, 1, 2].map(|c| uv1[mesh.indices[3 * tri + c] as usize] * size);
            for _ in 0..1000 {
                let p = rng.in_triangle(corners);
                let (bx, by) = ((p.x - 0.5).floor() as i64, (p.y - 0.5).floor() as i64);
                for (x, y) in [(bx, by), (bx + 1, by), (bx, by + 1), (bx + 1, by + 1)] {
                    assert!(x >= 0 && y >= 0 && x < page.width as i64 && y < page.height as i64);
                    let s = page
                        .sample(x as u32, y as u32)
                        .unwrap_or_else(|| panic!("tap ({x},{y}) of {tri} unowned"));
                    assert_eq!(charts[s.triangle as usize], charts[tri], "tap ({x},{y}) of triangle {tri}");
                    assert!(s.bary.iter().all(|&w| (0.0..=1.0).contains(&w)), "{:?}", s.bary);
                    taps += 1;
                }
            }
        }
    }
    assert!(taps >= 4 * 1000 * 200);
}

#[test]
fn every_uv1_lies_inside_its_page() {
    let atlas = charts(&mixed(), ChartSettings { texel_size: Some(0.03), ..Default::default() });
    for page in &atlas.pages {
        let mesh = &atlas.scene.meshes[page.batch];
        let m = Vec2::new(1.0 / page.width as f32, 1.0 / page.height as f32);
        for uv in mesh.uv1.as_ref().unwrap() {
            assert!(uv.x >= m.x && uv.y >= m.y && uv.x <= 1.0 - m.x && uv.y <= 1.0 - m.y, "{uv}");
        }
    }
}

#[test]
fn vertices_split_only_at_chart_borders() {
    let atlas = charts(&scene(vec![bumpy()]), ChartSettings { texel_size: Some(0.03), ..Default::default() });
    assert!(atlas.charts > 1, "the bumpy sheet needs several charts");
    let key = |p: Vec3| p.to_array().map(f32::to_bits);
    let mut copies: HashMap<[u32; 3], usize> = HashMap::new();
    let mut border: HashMap<[u32; 3], bool> = HashMap::new();
    for page in &atlas.pages {
        let mesh = &atlas.scene.meshes[page.batch];
        let charts = chart_of(page);
        for p in &mesh.positions {
            *copies.entry(key(*p)).or_default() += 1;
        }
        // Edges by position: on a border when its triangles lie in different charts.
        let mut edges: HashMap<([u32; 3], [u32; 3]), Vec<u32>> = HashMap::new();
        for (tri, &chart) in mesh.indices.chunks_exact(3).zip(charts) {
            for e in 0..3 {
                let a = key(mesh.positions[tri[e] as usize]);
                let b = key(mesh.positions[tri[(e + 1) % 3] as usize]);
                edges.entry((a.min(b), a.max(b))).or_default().push(chart);
            }
        }
        for ((a, b), c) in edges {
            if c.iter().any(|&x| x != c[0]) {
                border.insert(a, true);
                border.insert(b, true);
            }
        }
    }
    assert_eq!(copies.len(), atlas.vertices_in, "one position per input vertex");
    let extra: usize = copies.values().map(|c| c - 1).sum();
    assert_eq!(atlas.vertices_out, atlas.vertices_in + extra);
    for (p, c) in &copies {
        assert!(*c == 1 || border.contains_key(p), "vertex split away from a chart border");
    }
    assert!(extra > 0);
}

#[test]
fn too_many_texels_for_one_page_spill_onto_more() {
    let s = ChartSettings { texel_size: Some(0.01), max_page_size: 256, ..Default::default() };
    let atlas = charts(&mixed(), s);
    assert!(atlas.pages.len() > 3, "{} pages", atlas.pages.len());
    assert_eq!(atlas.scene.meshes.len(), atlas.pages.len(), "a batch per (material, page)");
    for (i, page) in atlas.pages.iter().enumerate() {
        assert!(page.width <= 256 && page.height <= 256);
        let mesh = &atlas.scene.meshes[page.batch];
        assert_eq!(atlas.scene.materials[mesh.material].lightmap.unwrap().page, i);
    }
    let triangles: usize = atlas.scene.meshes.iter().map(|m| m.indices.len() / 3).sum();
    assert_eq!(triangles, mixed().triangle_count());
}

#[test]
fn charts_use_fewer_texels_than_the_grid_at_equal_density() {
    // The default grid gives each of the wall's 200 triangles (0.4 m × 0.3 m legs) half a
    // 32-texel cell inset by one texel: 30 texels along 0.4 m.
    let wall = scene(vec![wall()]);
    let grid = layout(&wall, &AtlasSettings::Grid(GridSettings::default())).unwrap();
    let charts = charts(&wall, ChartSettings { texel_size: Some(0.4 / 30.0), ..Default::default() });
    let texels = |a: &Atlas| a.pages.iter().map(|p| p.texel_count()).sum::<usize>();
    eprintln!(
        "grid {} texels ({:.2}), charts {} ({:.2})",
        texels(&grid),
        grid.utilisation(),
        texels(&charts),
        charts.utilisation()
    );
    assert!(texels(&charts) * 2 < texels(&grid));
}

/// A single triangle of `a`, `b`, `c`, facing +y.
fn triangle(a: Vec3, b: Vec3, c: Vec3) -> Mesh {
    Mesh {
        name: "sliver".into(),
        positions: vec![a, b, c],
        normals: vec![Vec3::Y; 3],
        uv0: vec![Vec2::ZERO; 3],
        indices: vec![0, 2, 1],
        ..Default::default()
    }
}

#[test]
fn the_automatic_texel_size_fits_every_triangle_in_a_page() {
    // A 10 m × 1 cm sliver is the scene's only surface (0.05 m²): the density that gives it
    // 65 536 texels would make it 11 000 texels long.
    let sliver = triangle(Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 0.01));
    for page in [2048, 256] {
        let s = ChartSettings { max_page_size: page, ..Default::default() };
        let atlas = charts(&scene(vec![sliver.clone()]), s);
        assert!(atlas.pages.iter().all(|p| p.width <= page && p.height <= page));
        assert!(atlas.covered_texels > 0);
    }
    // A 1 m right triangle, and one with a zero-length edge beside it (dropped at import, but
    // a scene built in code may hold it): laid out at the defaults.
    let one = triangle(Vec3::ZERO, Vec3::X, Vec3::Z);
    let zero_edge = triangle(Vec3::X, Vec3::X, Vec3::new(1.0, 0.0, 1.0));
    assert!(layout(&scene(vec![one, zero_edge]), &AtlasSettings::default()).is_ok());
}

#[test]
fn a_texel_size_too_fine_for_a_page_names_the_mesh_and_the_triangle() {
    let mut sliver = triangle(Vec3::ZERO, Vec3::new(10.0, 0.0, 0.0), Vec3::new(0.0, 0.0, 1.0));
    sliver.texel_size = Some(0.001);
    let e = layout(&scene(vec![sliver]), &AtlasSettings::Charts(ChartSettings::default())).unwrap_err();
    let text = e.to_string();
    assert!(text.starts_with("triangle 0 of mesh \"sliver\" (10.0"), "{text}");
    assert!(text.contains(" m across, at 0.001 m a texel) needs 100"), "{text}");
    assert!(text.contains("lumel_texel_size"), "{text}");
}
