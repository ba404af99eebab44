//! Billboards in the bake: shadow-casting sets cast their sheet's alpha-tested shape, and lit
//! sets read the baked texel under each instance.

use glam::{Vec2, Vec3, Vec4};
use lumel_atlas::{layout, Atlas, AtlasSettings, ChartSettings};
use lumel_bake::surface::SurfacePoint;
use lumel_bake::{bake, baked_scene, light_billboards, BakeSettings, Samples};
use lumel_scene::*;

mod common;
use common::plane;

/// A 2 × 1 card sheet: the left half opaque, the right half clear.
fn half_sheet() -> Texture {
    Texture { name: "half".into(), width: 2, height: 1, srgb: true, rgba8: vec![40, 90, 30, 255, 0, 0, 0, 0] }
}

/// A 2 m ground under a sun from +Z at 45°, a 1 m card set standing at the origin.
fn scene(cast: bool) -> Scene {
    let sun = Light {
        name: "sun".into(),
        kind: LightKind::Directional,
        intensity: 1000.0,
        direction: Vec3::new(0.0, -1.0, -1.0).normalize(),
        ..Default::default()
    };
    let tree = BillboardInstance {
        position: Vec3::ZERO,
        size: Vec2::splat(1.0),
        rotation: 0.0,
        start: 0.0,
        light: None,
    };
    let lamp =
        |x: f32| BillboardInstance { position: Vec3::new(x, 1.5, -0.6), size: Vec2::splat(0.2), ..tree };
    Scene {
        name: "cards".into(),
        meshes: vec![plane(1.0, 8, 0.0, 0)],
        materials: vec![Material { base_color: Vec4::new(0.5, 0.5, 0.5, 1.0), ..Default::default() }],
        textures: vec![half_sheet()],
        lights: vec![sun],
        billboards: vec![
            BillboardSet {
                name: "tree".into(),
                orientation: Orientation::Cylindrical(Vec3::Y),
                blend: BillboardBlend::AlphaTest(0.5),
                cast_shadows: cast,
                instances: vec![tree],
                ..Default::default()
            },
            BillboardSet {
                name: "smoke".into(),
                instances: vec![lamp(-0.25), lamp(0.25)],
                ..Default::default()
            },
        ],
        ..Default::default()
    }
}

fn bake_direct(scene: &Scene) -> (Atlas, Vec<Lightmap>) {
    let atlas =
        layout(scene, &AtlasSettings::Charts(ChartSettings { texel_size: Some(0.05), ..Default::default() }))
            .unwrap();
    let settings = BakeSettings {
        direct_samples: Samples { min: 4, max: 4, target: 0.0 },
        bounces: 0,
        denoise: None,
        seam_sweeps: 0,
        ..Default::default()
    };
    let (pages, _) = bake(&atlas, &settings, &|_, _| {}).unwrap();
    (atlas, pages)
}

/// Irradiance of the ground texel nearest `at`.
fn ground_at(atlas: &Atlas, pages: &[Lightmap], at: Vec3) -> Vec3 {
    let (page, lm) = (&atlas.pages[0], &pages[0]);
    let mesh = &atlas.scene.meshes[page.batch];
    let mut best = (f32::MAX, Vec3::ZERO);
    for y in 0..page.height {
        for x in 0..page.width {
            let Some(s) = page.sample(x, y).filter(|s| s.inside) else { continue };
            let d = SurfacePoint::at(mesh, &s).position.distance(at);
            if d < best.0 {
                best = (d, Vec3::from(lm.texels[(y * page.width + x) as usize]));
            }
        }
    }
    best.1
}

#[test]
fn a_tree_card_casts_its_sheets_alpha_tested_shadow() {
    // The card facing the sun (normal +Z) throws its shadow 0.25–0.75 m behind it (−Z); the
    // opaque half is at x < 0, the clear half at x > 0.
    let open = 1000.0 / 2f32.sqrt();
    let (atlas, pages) = bake_direct(&scene(true));
    assert_eq!(atlas.shadow_cards, 1);
    let shade = ground_at(&atlas, &pages, Vec3::new(-0.25, 0.0, -0.5)).x;
    let sun = ground_at(&atlas, &pages, Vec3::new(0.3, 0.0, -0.5)).x;
    assert!(shade < 0.05 * open, "behind the opaque half: {shade}");
    assert!((sun - open).abs() < 0.03 * open, "behind the clear half: {sun} vs {open}");
    // The failing control: without cast_shadows the ground there is open.
    let (atlas, pages) = bake_direct(&scene(false));
    assert_eq!(atlas.shadow_cards, 0);
    let shade = ground_at(&atlas, &pages, Vec3::new(-0.25, 0.0, -0.5)).x;
    assert!((shade - open).abs() < 0.03 * open, "no cards: {shade}");
    // The baked scene has no cards left to draw.
    let baked = baked_scene(&atlas, pages);
    assert_eq!((baked.meshes.len(), baked.materials.len()), (1, 1));
}

#[test]
fn lit_billboards_read_the_baked_texel_under_them() {
    let (atlas, pages) = bake_direct(&scene(true));
    let below = |x: f32| ground_at(&atlas, &pages, Vec3::new(x, 0.0, -0.6));
    let (dark, bright) = (below(-0.25), below(0.25));
    let mut baked = baked_scene(&atlas, pages.clone());
    light_billboards(&mut baked);
    let got: Vec<Vec3> = baked.billboards[1].instances.iter().map(|b| b.light.expect("lit")).collect();
    // Texel centres vs the exact point: within the bilinear neighbourhood's spread.
    assert!(got[0].distance(dark) < 0.05 * bright.x, "{} vs {dark}", got[0]);
    assert!(got[1].distance(bright) < 0.05 * bright.x, "{} vs {bright}", got[1]);
    assert!(got[1].x > 10.0 * got[0].x, "the lamp over the shadow should be dark: {got:?}");
}
