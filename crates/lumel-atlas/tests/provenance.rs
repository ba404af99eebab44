//! Every batch triangle knows its input mesh and triangle (`Mesh::provenance`), so the writer
//! can give each object its own primitive back: exactly, in every layout, and each texel a
//! triangle's footprint covers belongs to a triangle of the same input mesh.

use glam::{Vec2, Vec3};
use lumel_atlas::layout::Ownership;
use lumel_atlas::{layout, AtlasSettings, ChartSettings, GridSettings};
use lumel_scene::{Mesh, Origin, Scene};

mod common;
use common::sheet;

/// Three meshes of one material (so one batch holds all), each from a node of its own.
fn scene() -> Scene {
    let meshes = [
        sheet(6, |s, t| Vec3::new(4.0 * s, 3.0 * t, 0.0)),
        sheet(8, |s, t| Vec3::new(3.0 * s, 0.6 * (5.0 * s).sin() * (4.0 * t).cos(), 3.0 * t)),
        sheet(4, |s, t| Vec3::new(5.0, 2.0 * s, 2.0 * t)),
    ];
    let mut scene = common::scene(vec![]);
    scene.materials.push(lumel_scene::Material::default());
    for (i, m) in meshes.into_iter().enumerate() {
        let origin = Some(Origin { node: i, primitive: 0 });
        scene.meshes.push(Mesh { name: format!("part{i}"), material: 0, origin, ..m });
    }
    scene
}

fn corners(m: &Mesh, t: usize) -> [Vec3; 3] {
    [0, 1, 2].map(|c| m.positions[m.indices[3 * t + c] as usize])
}

/// Checks `settings`' layout of [`scene`]; returns the texels whose owner it checked.
fn check(settings: AtlasSettings) -> usize {
    let input = scene();
    let atlas = layout(&input, &settings).unwrap();
    let mut texels = 0;
    let mut seen: Vec<Vec<u32>> = input.meshes.iter().map(|m| vec![0; m.indices.len() / 3]).collect();
    for page in &atlas.pages {
        let batch = &atlas.scene.meshes[page.batch];
        let p = batch.provenance.as_ref().expect("a batch has its provenance");
        assert_eq!(p.triangles.len(), batch.indices.len() / 3);
        for (bt, &[part, source]) in p.triangles.iter().enumerate() {
            let part = &p.parts[part as usize];
            assert_eq!(part.origin, input.meshes[part.input].origin);
            assert_eq!(corners(batch, bt), corners(&input.meshes[part.input], source as usize));
            seen[part.input][source as usize] += 1;
        }
        let Ownership::Raster { owner, .. } = &page.ownership else { continue };
        // Each texel whose centre a footprint covers is owned by a triangle of the same mesh.
        for (bt, f) in page.footprints.iter().enumerate() {
            let (lo, hi) = (f[0].min(f[1]).min(f[2]), f[0].max(f[1]).max(f[2]));
            for y in lo.y.floor() as u32..hi.y.ceil() as u32 {
                for x in lo.x.floor() as u32..hi.x.ceil() as u32 {
                    let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
                    let e = |a: Vec2, b: Vec2| (b - a).perp_dot(c - a);
                    let s = [e(f[0], f[1]), e(f[1], f[2]), e(f[2], f[0])];
                    if !(s.iter().all(|&v| v > 1e-4) || s.iter().all(|&v| v < -1e-4)) {
                        continue;
                    }
                    let o = owner[(y * page.width + x) as usize] as usize;
                    texels += 1;
                    assert_eq!(p.triangles[o][0], p.triangles[bt][0], "texel ({x}, {y}) of triangle {bt}");
                }
            }
        }
    }
    for (i, counts) in seen.iter().enumerate() {
        assert!(counts.iter().all(|&c| c == 1), "mesh {i}: triangles seen {counts:?}");
    }
    texels
}

#[test]
fn chart_batches_trace_every_triangle_to_its_input() {
    let texels = check(AtlasSettings::Charts(ChartSettings { texel_size: Some(0.05), ..Default::default() }));
    assert!(texels > 10_000, "{texels} texels checked");
}

#[test]
fn grid_batches_trace_every_triangle_to_its_input() {
    check(AtlasSettings::Grid(GridSettings::default()));
}
