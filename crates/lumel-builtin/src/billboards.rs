//! The cloister's billboards (the paper's figure 15): a brazier in the north gallery with
//! flames (additive, unlit) and a column of smoke (lit by the baked light where it stands, so
//! it is as dim as the gallery), and two trees in the courtyard as cylindrical cards that
//! cast alpha-tested baked shadows.

use super::flipbooks::{self, EXPLOSION_GRID, SMOKE_GRID};
use super::procedural::rand;
use super::shapes::MeshBuilder;
use glam::{Vec2, Vec3, Vec4};
use lumel_scene::{BillboardBlend, BillboardInstance, BillboardSet, Material, Orientation, PlayMode, Scene};
use std::f32::consts::FRAC_PI_8;

/// The brazier's foot, in the north gallery.
pub const BRAZIER: Vec3 = Vec3::new(1.2, 0.0, -7.7);
/// The trees' feet, in the courtyard's north-east and north-west corners.
pub const TREES: [Vec3; 2] = [Vec3::new(4.6, 0.0, -3.9), Vec3::new(-4.1, 0.0, -3.2)];

fn instance(position: Vec3, size: f32, rotation: f32, start: f32) -> BillboardInstance {
    BillboardInstance { position, size: Vec2::splat(size), rotation, start, light: None }
}

/// Adds the brazier (mesh, material), the flames, the smoke and the trees with their sheets.
pub fn add(scene: &mut Scene) {
    let iron = scene.materials.len();
    scene.materials.push(Material {
        name: "iron".into(),
        base_color: Vec4::new(0.06, 0.055, 0.05, 1.0),
        ..Default::default()
    });
    let mut b = MeshBuilder::default();
    let c = BRAZIER;
    b.cylinder(c, 0.07, 0.7, 12, 1);
    b.prism(c + Vec3::Y * 0.7, 0.14, 0.36, 0.22, 8, FRAC_PI_8, false);
    b.disc(c + Vec3::Y * 0.7, 0.14, 8, FRAC_PI_8, false);
    b.disc(c + Vec3::Y * 0.86, 0.33, 8, FRAC_PI_8, true);
    scene.meshes.push(b.finish("brazier", iron));

    let first = scene.textures.len();
    scene.textures.extend([flipbooks::smoke(64), flipbooks::explosion(64), flipbooks::tree(256)]);
    let (smoke, fire, tree) = (first, first + 1, first + 2);
    let r = |k: u32, c: i32| rand(k as i32, c, 7) * 2.0 - 1.0;
    let flames = (0..6)
        .map(|k| {
            let p = c + Vec3::new(0.12 * r(k, 0), 1.1 + 0.05 * r(k, 1), 0.12 * r(k, 2));
            instance(p, 0.42 + 0.06 * r(k, 3), 0.6 * r(k, 4), 0.5 * r(k, 5))
        })
        .collect();
    let puffs = (0..40)
        .map(|k| {
            let h = k as f32 / 39.0;
            let p = c + Vec3::new(0.12 * r(k, 0) + 0.25 * h, 1.15 + 2.6 * h, 0.12 * r(k, 2));
            instance(p, 0.4 + 0.9 * h, 3.1 * r(k, 4), 5.0 * (r(k, 5) * 0.5 + 0.5))
        })
        .collect();
    let trees = TREES
        .iter()
        .map(|&p| instance(p, 1.0, 0.0, 0.0))
        .map(|b| BillboardInstance { size: Vec2::new(3.4, 4.2), ..b });
    scene.billboards.extend([
        BillboardSet {
            name: "brazier flames".into(),
            sheet: fire,
            cols: EXPLOSION_GRID.0,
            rows: EXPLOSION_GRID.1,
            frames: EXPLOSION_GRID.0 * EXPLOSION_GRID.1,
            fps: 16.0,
            play: PlayMode::Loop,
            blend_frames: true,
            blend: BillboardBlend::Additive,
            lit: false,
            // Flame: cd/m², against about 30 for the lantern-lit gallery.
            intensity: 4000.0,
            soft_distance: 0.1,
            instances: flames,
            ..Default::default()
        },
        BillboardSet {
            name: "brazier smoke".into(),
            sheet: smoke,
            cols: SMOKE_GRID.0,
            rows: SMOKE_GRID.1,
            frames: SMOKE_GRID.0 * SMOKE_GRID.1,
            fps: 12.0,
            play: PlayMode::Loop,
            blend_frames: true,
            blend: BillboardBlend::Alpha,
            tint: Vec4::new(0.8, 0.78, 0.75, 0.75),
            soft_distance: 0.3,
            instances: puffs,
            ..Default::default()
        },
        BillboardSet {
            name: "trees".into(),
            sheet: tree,
            orientation: Orientation::Cylindrical(Vec3::Y),
            blend: BillboardBlend::AlphaTest(0.5),
            cast_shadows: true,
            instances: trees.collect(),
            ..Default::default()
        },
    ]);
}
