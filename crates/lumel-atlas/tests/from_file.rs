//! `--uv2 from-file`: authored TEXCOORD_1 kept as it is, texel ownership, pages, the check.

use glam::{Vec2, Vec3};
use lumel_atlas::from_file::{OnInvalid, ProblemKind};
use lumel_atlas::layout::{Atlas, Ownership, Page};
use lumel_atlas::{layout, AtlasError, AtlasSettings, ChartSettings, FromFileSettings, Uv2Report};
use lumel_scene::{Lightmap, LightmapFilter, Material, Mesh, Scene};

mod common;
use common::Rng;

/// Appends a quad (corners in order, two triangles sharing the 0–2 diagonal) whose UV is the
/// rectangle `lo`..`hi`, corner k at the rectangle's corner k (counter-clockwise from `lo`).
fn face(m: &mut Mesh, p: [Vec3; 4], lo: Vec2, hi: Vec2) {
    let base = m.positions.len() as u32;
    let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
    let uv = [lo, Vec2::new(hi.x, lo.y), hi, Vec2::new(lo.x, hi.y)];
    for k in 0..4 {
        m.positions.push(p[k]);
        m.normals.push(n);
        m.uv0.push(uv[k]);
        m.uv1.get_or_insert_with(Vec::new).push(uv[k]);
    }
    m.indices.extend([0, 1, 2, 0, 2, 3].map(|i| base + i));
}

/// The UV rectangle of cell `i` of a 3×3 grid, inset by `margin`.
fn cell(i: u32, margin: f32) -> (Vec2, Vec2) {
    let lo = Vec2::new((i % 3) as f32, (i / 3) as f32) / 3.0;
    (lo + margin, lo + Vec2::splat(1.0 / 3.0 - margin))
}

/// A 2 m floor quad at y = 0, UV in cell 0.
fn floor(name: &str) -> Mesh {
    let mut m = Mesh { name: name.into(), ..Default::default() };
    let p = [
        Vec3::new(0.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, 0.0),
        Vec3::new(2.0, 0.0, -2.0),
        Vec3::new(0.0, 0.0, -2.0),
    ];
    let (lo, hi) = cell(0, 0.04);
    face(&mut m, p, lo, hi);
    m
}

/// A unit box, each face its own island in cells 1..=6; face 4's UV is mirrored.
fn boxed() -> Mesh {
    let mut m = Mesh { name: "Box".into(), ..Default::default() };
    let c = |x: f32, y: f32, z: f32| Vec3::new(x + 0.5, y, z - 0.5);
    let faces = [
        [c(0., 0., 1.), c(1., 0., 1.), c(1., 1., 1.), c(0., 1., 1.)],
        [c(1., 0., 0.), c(0., 0., 0.), c(0., 1., 0.), c(1., 1., 0.)],
        [c(0., 0., 0.), c(0., 0., 1.), c(0., 1., 1.), c(0., 1., 0.)],
        [c(1., 0., 1.), c(1., 0., 0.), c(1., 1., 0.), c(1., 1., 1.)],
        [c(0., 1., 1.), c(1., 1., 1.), c(1., 1., 0.), c(0., 1., 0.)],
        [c(0., 0., 0.), c(1., 0., 0.), c(1., 0., 1.), c(0., 0., 1.)],
    ];
    for (i, p) in faces.into_iter().enumerate() {
        let (lo, hi) = cell(i as u32 + 1, 0.04);
        let (lo, hi) = if i == 4 { (Vec2::new(hi.x, lo.y), Vec2::new(lo.x, hi.y)) } else { (lo, hi) };
        face(&mut m, p, lo, hi);
    }
    m
}

fn scene(meshes: Vec<Mesh>, materials: usize) -> Scene {
    let materials =
        (0..materials).map(|i| Material { name: format!("m{i}"), ..Default::default() }).collect();
    Scene { name: "test".into(), meshes, materials, ..Default::default() }
}

fn from_file(texel_size: f32) -> AtlasSettings {
    AtlasSettings::FromFile(FromFileSettings { texel_size: Some(texel_size), ..Default::default() })
}

fn chart_of(page: &Page) -> &[u32] {
    let Ownership::Raster { chart, .. } = &page.ownership else { panic!("raster ownership") };
    chart
}

fn report(atlas: &Atlas) -> &Uv2Report {
    atlas.uv2.as_ref().expect("from-file atlases carry the check")
}

/// Random points in every triangle: the nearest texel and the four bilinear taps are owned by
/// a triangle of the same island. Returns the taps checked.
fn taps_stay_in_their_island(atlas: &Atlas, seed: u64) -> u64 {
    let mut rng = Rng(seed);
    let mut taps = 0;
    for page in &atlas.pages {
        let mesh = &atlas.scene.meshes[page.batch];
        let uv1 = mesh.uv1.as_ref().unwrap();
        let size = Vec2::new(page.width as f32, page.height as f32);
        let chart = chart_of(page);
        for tri in 0..mesh.indices.len() / 3 {
            let q = [0, 1, 2].map(|c| uv1[mesh.indices[3 * tri + c] as usize] * size);
            for _ in 0..500 {
                let p = rng.in_triangle(q);
                let (bx, by) = ((p.x - 0.5).floor() as u32, (p.y - 0.5).floor() as u32);
                let nearest = (p.x.floor() as u32, p.y.floor() as u32);
                for (x, y) in [nearest, (bx, by), (bx + 1, by), (bx, by + 1), (bx + 1, by + 1)] {
                    let s = page.sample(x, y).unwrap_or_else(|| panic!("texel ({x},{y}) of {tri} unowned"));
                    assert_eq!(chart[s.triangle as usize], chart[tri], "texel ({x},{y}) of triangle {tri}");
                    assert!(s.bary.iter().all(|&w| (0.0..=1.0).contains(&w)));
                    taps += 1;
                }
            }
        }
    }
    taps
}

#[test]
fn authored_uvs_are_kept_and_every_tap_reads_its_own_island() {
    let input = scene(vec![floor("Floor"), boxed()], 1);
    let atlas = layout(&input, &from_file(0.05)).unwrap();
    let r = report(&atlas);
    assert_eq!((r.errors(), r.warnings(), r.fell_back), (0, 0, false), "{:?}", r.lines());
    // One material, UVs apart: one joint page, one batch, vertices as in the file.
    assert_eq!(atlas.pages.len(), 1);
    assert_eq!(atlas.scene.meshes.len(), 1);
    assert_eq!(atlas.vertices_out, atlas.vertices_in);
    let mesh = &atlas.scene.meshes[0];
    let uv_in: Vec<Vec2> = input.meshes.iter().flat_map(|m| m.uv1.clone().unwrap()).collect();
    let uv_out = mesh.uv1.as_ref().unwrap();
    assert_eq!(uv_out.len(), uv_in.len());
    for (a, b) in uv_in.iter().zip(uv_out) {
        assert!(a.distance(*b) <= 1e-6, "{a} became {b}");
    }
    let pos_in: Vec<Vec3> = input.meshes.iter().flat_map(|m| m.positions.clone()).collect();
    assert_eq!(mesh.positions, pos_in);
    assert_eq!(&mesh.indices[..6], &input.meshes[0].indices[..]);
    assert_eq!(mesh.indices[6..].iter().map(|i| i - 4).collect::<Vec<_>>(), input.meshes[1].indices);
    // Page side: √(3D area ÷ UV area) ÷ texel size, rounded up.
    let island = 1.0 / 3.0 - 0.08;
    let side = ((10.0 / (7.0 * island * island)) as f32).sqrt() / 0.05;
    let page = &atlas.pages[0];
    assert_eq!((page.width, page.height), (side.ceil() as u32, side.ceil() as u32));
    assert_eq!(page.filter, LightmapFilter::Bilinear);
    assert_eq!(atlas.scene.materials[0].lightmap.unwrap().page, 0);
    // Islands: the floor, then the six faces.
    assert_eq!(atlas.charts, 7);
    let chart = chart_of(page);
    assert_eq!(chart, &[0, 0, 1, 1, 2, 2, 3, 3, 4, 4, 5, 5, 6, 6]);
    assert_eq!((r.meshes[0].islands, r.meshes[1].islands), (1, 6));
    assert!(r.meshes.iter().all(|m| m.shared && m.page == Some((page.width, page.height))));
    assert!(taps_stay_in_their_island(&atlas, 11) >= 14 * 500 * 5);
}

#[test]
fn meshes_whose_uvs_overlap_each_other_get_a_page_each() {
    // Two floors on material 0 share a UV layout (each fills cell 0): they cannot share a page.
    let mut second = floor("Floor2");
    second.positions.iter_mut().for_each(|p| p.x += 3.0);
    let mut other = boxed();
    other.material = 1;
    let input = scene(vec![floor("Floor1"), second, other], 2);
    let atlas = layout(&input, &from_file(0.05)).unwrap();
    let r = report(&atlas);
    assert_eq!(r.errors(), 0, "overlap between meshes is not an error: {:?}", r.lines());
    assert_eq!(atlas.pages.len(), 3);
    assert_eq!(r.pages, 3);
    assert!(r.meshes.iter().all(|m| !m.shared));
    let names: Vec<&str> = atlas.scene.meshes.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["Floor1", "Floor2", "Box"]);
    let mats = &atlas.scene.materials;
    assert_eq!(mats.len(), 3, "material 0 is duplicated for its second page");
    assert_eq!(mats[2].name, "m0 (page 2)");
    for (i, page) in atlas.pages.iter().enumerate() {
        let mesh = &atlas.scene.meshes[page.batch];
        assert_eq!(page.batch, i);
        assert_eq!(mats[mesh.material].lightmap.unwrap().page, i);
        assert_eq!(mesh.uv1, input.meshes[i].uv1);
    }
    assert_eq!(atlas.scene.meshes[1].material, 2);
    taps_stay_in_their_island(&atlas, 12);
}

fn square(name: &str, lo: f32, hi: f32) -> Mesh {
    let mut m = Mesh { name: name.into(), ..Default::default() };
    let p = [Vec3::ZERO, Vec3::new(2.0, 0.0, 0.0), Vec3::new(2.0, 2.0, 0.0), Vec3::new(0.0, 2.0, 0.0)];
    face(&mut m, p, Vec2::splat(lo), Vec2::splat(hi));
    m
}

#[test]
fn page_size_follows_the_texel_size_and_is_clamped() {
    // 4 m² on a quarter of the unit square: 16 m² per UV unit, 40 texels a side at 0.1 m.
    let s = scene(vec![square("Wall", 0.25, 0.75)], 1);
    let size = |settings: FromFileSettings| {
        let atlas = layout(&s, &AtlasSettings::FromFile(settings)).unwrap();
        (atlas.pages[0].width, atlas.pages[0].height)
    };
    let at =
        |t: f32, max: u32| FromFileSettings { texel_size: Some(t), max_page_size: max, ..Default::default() };
    assert_eq!(size(at(0.1, 2048)), (40, 40));
    assert_eq!(size(at(0.1, 32)), (32, 32));
    // The automatic texel size: 50 a metre would give the 4 m² only 10,000 texels, so they
    // get the 2¹⁶ the density's floor asks for, and the page 4 × 2¹⁶ texels.
    assert_eq!(size(FromFileSettings::default()), (512, 512));
    // A lightmap the file binds to the material keeps its size, or its aspect at a given
    // texel size.
    let mut wide = s.clone();
    wide.lightmaps.push(Lightmap::new(200, 50, LightmapFilter::Bilinear));
    wide.materials[0].lightmap = Some(lumel_scene::LightmapRef { page: 0, intensity: 1.0 });
    let wide_size = |settings| {
        let atlas = layout(&wide, &AtlasSettings::FromFile(settings)).unwrap();
        (atlas.pages[0].width, atlas.pages[0].height)
    };
    assert_eq!(wide_size(FromFileSettings::default()), (200, 50));
    assert_eq!(wide_size(at(0.1, 2048)), (80, 20));
    assert_eq!(wide_size(FromFileSettings { max_page_size: 64, ..Default::default() }), (64, 50));
}

#[test]
fn a_shared_edge_through_texel_centres_is_not_an_overlap() {
    // At 40×40 the quad's diagonal runs from (10, 10) to (30, 30), through texel centres.
    let atlas = layout(&scene(vec![square("Wall", 0.25, 0.75)], 1), &from_file(0.1)).unwrap();
    assert_eq!(atlas.pages[0].width, 40);
    assert_eq!(report(&atlas).errors(), 0, "{:?}", report(&atlas).lines());
    assert_eq!(atlas.charts, 1, "the two triangles are one island");
    // Every texel of the footprint is owned; off the diagonal by the triangle holding it.
    for y in 10..30 {
        for x in 10..30 {
            let s = atlas.pages[0].sample(x, y).unwrap();
            if x != y {
                assert!(s.inside && s.triangle == (x < y) as u32, "({x},{y}): {s:?}");
            }
        }
    }
}

/// The layout's error, which must be an invalid-UV2 report.
fn refused(s: &Scene) -> (String, Uv2Report) {
    match layout(s, &from_file(0.05)) {
        Err(e @ AtlasError::InvalidUv2(_)) => {
            let text = e.to_string();
            let AtlasError::InvalidUv2(r) = e else { unreachable!() };
            (text, *r)
        }
        other => panic!("expected an invalid-UV2 error, got {other:?}"),
    }
}

/// A floor whose second triangle lies on the first in UV.
fn overlapping() -> Scene {
    let mut m = floor("Floor");
    let uv = m.uv1.as_mut().unwrap();
    uv[3] = uv[1];
    let mut s = scene(vec![m, boxed()], 1);
    s.source = Some("models/room.glb".into());
    s
}

#[test]
fn overlapping_uvs_are_refused_naming_the_file_and_mesh() {
    let (text, r) = refused(&overlapping());
    assert!(text.contains("room.glb") && text.contains("'Floor'") && text.contains("overlap"), "{text}");
    assert!(text.contains("OnInvalid::Fallback"), "{text}");
    let p = r.problem("Floor", ProblemKind::Overlap).unwrap();
    assert_eq!((p.count, &p.examples[..], &p.partners[..]), (1, &[0][..], &[1][..]));
    assert!(r.problem("Box", ProblemKind::Overlap).is_none());
}

#[test]
fn nan_out_of_range_missing_and_zero_area_uvs_are_refused() {
    let with = |f: fn(&mut Vec<Vec2>)| {
        let mut m = floor("Floor");
        f(m.uv1.as_mut().unwrap());
        scene(vec![m], 1)
    };
    let (text, r) = refused(&with(|uv| uv[0].x = f32::NAN));
    assert!(text.contains("scene 'test'") && text.contains("'Floor'") && text.contains("NaN"), "{text}");
    assert_eq!(r.problem("Floor", ProblemKind::NotFinite).unwrap().examples, [0, 1]);
    let (text, r) = refused(&with(|uv| uv[2] = Vec2::new(1.5, 0.2)));
    assert!(text.contains("outside [0,1]"), "{text}");
    assert_eq!(r.problem("Floor", ProblemKind::OutOfRange).unwrap().count, 2);
    let (text, r) = refused(&with(|uv| uv[3] = (uv[0] + uv[2]) * 0.5));
    assert!(text.contains("zero area"), "{text}");
    assert_eq!(r.problem("Floor", ProblemKind::ZeroArea).unwrap().examples, [1]);
    let mut bare = floor("Floor");
    bare.uv1 = None;
    let (text, _) = refused(&scene(vec![bare, boxed()], 1));
    assert!(text.contains("'Floor': has no TEXCOORD_1") && !text.contains("'Box'"), "{text}");
}

#[test]
fn fallback_lays_out_charts_and_returns_a_warning() {
    let s = overlapping();
    let charts = AtlasSettings::Charts(ChartSettings { texel_size: Some(0.05), ..Default::default() });
    let settings = FromFileSettings {
        texel_size: Some(0.05),
        on_invalid: OnInvalid::Fallback(Box::new(charts.clone())),
        ..Default::default()
    };
    let atlas = layout(&s, &AtlasSettings::FromFile(settings)).unwrap();
    let r = report(&atlas);
    assert!(r.fell_back);
    let warnings = r.warning_lines();
    assert_eq!(warnings.len(), 1);
    assert!(
        warnings[0].contains("room.glb")
            && warnings[0].contains("overlap")
            && warnings[0].contains("generated")
    );
    assert!(r.summary().contains("refused"), "{}", r.summary());
    let direct = layout(&s, &charts).unwrap();
    assert_eq!(atlas.pages.len(), direct.pages.len());
    assert_eq!(atlas.charts, direct.charts);
    for (a, b) in atlas.scene.meshes.iter().zip(&direct.scene.meshes) {
        assert_eq!(a.uv1, b.uv1, "the chart layout's UV2");
    }
}

#[test]
fn islands_closer_than_bilinear_taps_need_are_a_warning() {
    // Two 2 m quads, islands 0.01 apart in UV: half a texel on a 50-texel page.
    let mut m = square("Pair", 0.1, 0.45);
    let (a, b) = (Vec3::new(3.0, 0.0, 0.0), Vec3::new(5.0, 2.0, 0.0));
    face(
        &mut m,
        [a, Vec3::new(b.x, a.y, 0.0), b, Vec3::new(a.x, b.y, 0.0)],
        Vec2::new(0.46, 0.1),
        Vec2::new(0.81, 0.45),
    );
    let s = scene(vec![m], 1);
    let settings = FromFileSettings { texel_size: Some(0.001), max_page_size: 50, ..Default::default() };
    let atlas = layout(&s, &AtlasSettings::FromFile(settings)).unwrap();
    let r = report(&atlas);
    assert_eq!((r.errors(), r.warnings()), (0, 1), "{:?}", r.lines());
    let p = r.problem("Pair", ProblemKind::TightPadding).unwrap();
    // Columns 22 (first island) and 23 (second), rows 4..=23 (18 covered rows and the ring).
    assert_eq!(p.count, 40);
    let w = r.warning_lines();
    assert!(w[0].contains("scene 'test'") && w[0].contains("'Pair'") && w[0].contains("50x50"), "{w:?}");
    assert_eq!(atlas.charts, 2);
}

#[test]
fn a_chart_atlas_read_back_is_valid_by_construction() {
    // What `lumel bake` writes (batched meshes, UV2, one lightmap per batch) passes the check.
    let s = scene(vec![floor("Floor"), boxed()], 1);
    let charts =
        layout(&s, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.03), ..Default::default() }))
            .unwrap();
    let mut baked = charts.scene.clone();
    baked.lightmaps = charts.pages.iter().map(|p| Lightmap::new(p.width, p.height, p.filter)).collect();
    let settings = AtlasSettings::FromFile(FromFileSettings::default());
    let atlas = layout(&baked, &settings).unwrap();
    let r = report(&atlas);
    assert_eq!((r.errors(), r.warnings()), (0, 0), "{:?}", r.lines());
    assert_eq!(atlas.pages.len(), charts.pages.len());
    assert_eq!(atlas.charts, charts.charts);
    for (a, b) in atlas.scene.meshes.iter().zip(&baked.meshes) {
        assert_eq!(a.uv1, b.uv1);
    }
    for (a, b) in atlas.pages.iter().zip(&charts.pages) {
        assert_eq!((a.width, a.height), (b.width, b.height), "the file's lightmap size is kept");
        assert_eq!(a.footprints.len(), b.footprints.len());
        for (p, q) in a.footprints.iter().flatten().zip(b.footprints.iter().flatten()) {
            assert!(p.distance(*q) < 1e-3, "{p} vs {q}");
        }
    }
    taps_stay_in_their_island(&atlas, 13);
}
