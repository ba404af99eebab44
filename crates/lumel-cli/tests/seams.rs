//! Chart seams on lavapipe: a 4 m × 4 m plane under one point light, split along x = 0 into
//! two charts, must render like the same plane laid out as one chart; grid mode is the
//! control that fails. No adapter → this fails (it does not skip).
//!
//! Metric: the largest per-channel difference, in tone-mapped 8-bit sRGB, between a render
//! and the one-chart render of the same plane, over the band of ±3 pixel columns either side
//! of the seam (the seam falls between columns 127 and 128 of the 256² view; a texel is
//! 7.7 pixels, so the band lies within the half texel that a chart's border ring is read in).
//! Charts (one page or two) must stay within 1/255; without stitching and in grid mode the
//! same metric must exceed it.

use glam::{Vec3, Vec4};
use lumel_atlas::{AtlasSettings, ChartSettings, GridSettings};
use lumel_bake::BakeSettings;
use lumel_builtin::shapes::MeshBuilder;
use lumel_render::{RenderOptions, Renderer};
use lumel_scene::{Camera, Light, LightKind, Material, Mesh, Scene};

const SIZE: u32 = 256;
/// Columns either side of the seam in the metric.
const BAND: u32 = 3;
/// 10 cm texels: the plane is 40 texels across, so the seam's half-texel steps are visible.
const TEXEL: f32 = 0.1;
/// How far apart the halves' shared edge lies in the one-material split (see [`Split`]).
const NOISE: f32 = 1e-6;

#[derive(Clone, Copy, Debug)]
enum Split {
    /// One mesh: one chart.
    None,
    /// (a) Two meshes of one material whose shared edge is 1 µm apart (the rounding two
    /// exporters may leave): charting welds exact positions only, so they stay two charts of
    /// one page; seam stitching welds within a tolerance relative to the scene and joins them.
    OneMaterial,
    /// (b) Two materials sharing the edge exactly: two batches, two pages.
    TwoMaterials,
}

/// The part of the plane between x0 and x1 (z from −2 to 2), 1 m quads, facing up.
fn strip(x0: f32, x1: f32, material: usize) -> Mesh {
    let mut b = MeshBuilder::default();
    b.rect(Vec3::new(x0, 0.0, -2.0), Vec3::X * (x1 - x0), Vec3::Z * 4.0, Vec3::Y, 1.0);
    b.finish(&format!("x{x0}..{x1}"), material)
}

/// The plane, one point light 0.5 m above it, off-centre (0.5 m from the seam), so the
/// irradiance falls steeply across x = 0.
fn plane(split: Split) -> Scene {
    let meshes = match split {
        Split::None => vec![strip(-2.0, 2.0, 0)],
        Split::OneMaterial => {
            let mut right = strip(0.0, 2.0, 0);
            right.positions.iter_mut().filter(|p| p.x == 0.0).for_each(|p| p.x = NOISE);
            vec![strip(-2.0, 0.0, 0), right]
        }
        Split::TwoMaterials => vec![strip(-2.0, 0.0, 0), strip(0.0, 2.0, 1)],
    };
    let grey = |name: &str| Material {
        name: name.into(),
        base_color: Vec4::new(0.8, 0.8, 0.8, 1.0),
        ..Default::default()
    };
    let materials = match split {
        Split::TwoMaterials => vec![grey("left"), grey("right")],
        _ => vec![grey("grey")],
    };
    let light = Light {
        name: "bulb".into(),
        kind: LightKind::Point,
        color: Vec3::ONE,
        intensity: 1.5,
        range: None,
        position: Vec3::new(0.5, 0.5, 0.3),
        direction: Vec3::NEG_Y,
        radius: 0.0,
        ..Default::default()
    };
    Scene { name: format!("plane {split:?}"), meshes, materials, lights: vec![light], ..Default::default() }
}

fn charts() -> AtlasSettings {
    AtlasSettings::Charts(ChartSettings { texel_size: Some(TEXEL), ..Default::default() })
}

/// Bakes `scene`; `sweeps` 0 turns seam stitching off. Returns the baked scene, its chart and
/// page counts and the seam edges stitched.
fn bake(scene: &Scene, atlas: &AtlasSettings, sweeps: u32) -> (Scene, usize, usize, usize) {
    let laid = lumel_atlas::layout(scene, atlas).unwrap();
    let settings = BakeSettings { seam_sweeps: sweeps, ..BakeSettings::direct_only() };
    let (baked, report) = lumel_bake::Baker::new(settings.clone())
        .with_atlas(atlas.clone())
        .bake(scene)
        .map(|b| (b.scene, b.report))
        .unwrap();
    (baked, laid.charts, laid.pages.len(), report.seam_edges)
}

/// Straight down from 4 m, x to the right, +z down the image: the seam x = 0 is the line
/// between the two middle columns; the 45° view (±1.66 m) stays on the plane.
fn camera() -> Camera {
    Camera {
        name: "top".into(),
        position: Vec3::new(0.0, 4.0, 0.0),
        forward: Vec3::NEG_Y,
        up: Vec3::NEG_Z,
        yfov: 45f32.to_radians(),
        znear: 0.1,
        zfar: 20.0,
    }
}

fn render(r: &mut Renderer, scene: &Scene) -> image::RgbaImage {
    r.set_scene(scene).unwrap();
    // Fixed exposure: every render maps radiance to 8 bits the same way.
    let opts = RenderOptions { exposure: 1.0, ..Default::default() };
    r.render_image(&camera(), SIZE, SIZE, &opts).unwrap().0
}

/// Largest per-channel difference over columns `cols`, all rows.
fn max_diff(a: &image::RgbaImage, b: &image::RgbaImage, cols: impl Iterator<Item = u32> + Clone) -> u8 {
    (0..SIZE)
        .flat_map(|y| cols.clone().map(move |x| (x, y)))
        .flat_map(|(x, y)| (0..3).map(move |c| a.get_pixel(x, y)[c].abs_diff(b.get_pixel(x, y)[c])))
        .max()
        .unwrap_or(0)
}

/// The metric: the seam band against the one-chart render.
fn seam_error(img: &image::RgbaImage, reference: &image::RgbaImage) -> u8 {
    max_diff(img, reference, SIZE / 2 - BAND..SIZE / 2 + BAND)
}

/// The rest of the image, away from the band's half texel.
fn off_seam_error(img: &image::RgbaImage, reference: &image::RgbaImage) -> u8 {
    max_diff(img, reference, (0..SIZE / 2 - 8).chain(SIZE / 2 + 8..SIZE))
}

#[test]
fn a_chart_seam_renders_like_one_chart_and_grid_mode_does_not() {
    let (one, charts_one, pages_one, _) = bake(&plane(Split::None), &charts(), 8);
    assert_eq!((charts_one, pages_one), (1, 1), "the unsplit plane is one chart");
    let mut r = Renderer::new(&one).expect("a wgpu adapter (lavapipe: apt-get install mesa-vulkan-drivers)");
    let reference = render(&mut r, &one);
    // The light's gradient is strong across the seam: the band is far from flat.
    let row = SIZE / 2;
    let (l, rr) = (reference.get_pixel(SIZE / 2 - 8, row)[0], reference.get_pixel(SIZE / 2 + 8, row)[0]);
    assert!(rr.abs_diff(l) >= 10, "gradient across the seam: {l} → {rr}");

    let mut errors = Vec::new();
    for (split, pages) in [(Split::OneMaterial, 1), (Split::TwoMaterials, 2)] {
        let scene = plane(split);
        let (stitched, charts_n, pages_n, seams) = bake(&scene, &charts(), 8);
        assert_eq!((charts_n, pages_n), (2, pages), "{split:?}: two charts on {pages} page(s)");
        assert_eq!(seams, 4, "{split:?}: the four 1 m edges along x = 0 are stitched");
        let (raw, _, _, none) = bake(&scene, &charts(), 0);
        assert_eq!(none, 0);
        let img = render(&mut r, &stitched);
        let unstitched = render(&mut r, &raw);
        let (e, e_raw) = (seam_error(&img, &reference), seam_error(&unstitched, &reference));
        let off = off_seam_error(&img, &reference);
        eprintln!("{split:?}: seam error {e}/255 stitched, {e_raw}/255 unstitched; {off}/255 off the seam");
        errors.push((split, e, e_raw, off));
    }

    let (grid, _, _, _) = bake(&plane(Split::None), &AtlasSettings::Grid(GridSettings::default()), 8);
    let grid_img = render(&mut r, &grid);
    let e_grid = seam_error(&grid_img, &reference);
    eprintln!("grid: seam error {e_grid}/255");

    for (split, e, e_raw, off) in errors {
        assert!(e <= 1, "{split:?}: seam error {e}/255 > 1/255 against one chart");
        assert!(off <= 1, "{split:?}: {off}/255 off the seam: the split plane differs elsewhere");
        assert!(e_raw > 1 && e_raw > e, "{split:?}: unstitched seam error {e_raw}/255 should exceed 1/255");
    }
    assert!(e_grid > 1, "grid mode should fail the seam metric: {e_grid}/255");
}
