//! The paper's G.L grid: texel ownership, vertex cloning, page sizes.

use glam::{Vec2, Vec3};
use lumel_atlas::{grid, GridSettings};
use lumel_scene::{Material, Mesh, Scene};

mod common;
use common::Rng;

/// A random point in [0, 10)³.
fn vec3(rng: &mut Rng) -> Vec3 {
    Vec3::new(rng.next(), rng.next(), rng.next()) * 10.0
}

fn random_soup(n: usize, seed: u64) -> Scene {
    let mut rng = Rng(seed);
    let mut mesh = Mesh { name: "soup".into(), ..Default::default() };
    for t in 0..n {
        let p = [vec3(&mut rng), vec3(&mut rng), vec3(&mut rng)];
        let nrm = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        for c in p {
            mesh.positions.push(c);
            mesh.normals.push(nrm);
            mesh.uv0.push(Vec2::ZERO);
        }
        mesh.indices.extend([3 * t as u32, 3 * t as u32 + 1, 3 * t as u32 + 2]);
    }
    // Share vertices between consecutive triangles to exercise the cloning.
    for t in 1..n {
        mesh.indices[3 * t] = mesh.indices[3 * (t - 1) + 1];
    }
    Scene { meshes: vec![mesh], materials: vec![Material::default()], ..Default::default() }
}

#[test]
fn every_tap_inside_a_triangle_reads_its_own_cell() {
    let scene = random_soup(1000, 7);
    let atlas = grid::layout(&scene, &GridSettings::default()).unwrap();
    let page = &atlas.pages[0];
    let mesh = &atlas.scene.meshes[0];
    let uv1 = mesh.uv1.as_ref().unwrap();
    let size = Vec2::new(page.width as f32, page.height as f32);
    let mut rng = Rng(11);
    let mut taps = 0;
    for tri in 0..1000u32 {
        let corners = [0, 1, 2].map(|c| uv1[mesh.indices[(3 * tri + c) as usize] as usize]);
        for _ in 0..100 {
            let (mut a, mut b) = (rng.next(), rng.next());
            if a + b > 1.0 {
                (a, b) = (1.0 - a, 1.0 - b);
            }
            // The point the rasteriser interpolates, in texel units of the page.
            let uv = corners[0] * (1.0 - a - b) + corners[1] * a + corners[2] * b;
            let p = uv * size;
            let nearest = [(p.x.floor() as i64, p.y.floor() as i64)];
            let (bx, by) = ((p.x - 0.5).floor() as i64, (p.y - 0.5).floor() as i64);
            let bilinear = [(bx, by), (bx + 1, by), (bx, by + 1), (bx + 1, by + 1)];
            for (x, y) in nearest.into_iter().chain(bilinear) {
                assert!(x >= 0 && y >= 0 && x < page.width as i64 && y < page.height as i64);
                let (x, y) = (x as u32, y as u32);
                assert_eq!(page.owner(x, y), Some(tri), "tap ({x},{y}) of triangle {tri}");
                let s = page.sample(x, y).expect("tapped texel is baked or filled");
                assert_eq!(s.triangle, tri);
                taps += 1;
            }
        }
    }
    assert_eq!(taps, 1000 * 100 * 5);
}

#[test]
fn vertices_are_cloned_and_uv2_stays_in_its_cell() {
    let scene = random_soup(1000, 3);
    let atlas = grid::layout(&scene, &GridSettings::default()).unwrap();
    assert_eq!(atlas.vertices_in, 3000);
    let mesh = &atlas.scene.meshes[0];
    assert_eq!(mesh.positions.len(), 3 * 1000);
    assert_eq!(atlas.vertices_out, 3 * 1000);
    let page = &atlas.pages[0];
    let lumel_atlas::layout::Ownership::Grid { k, cell, .. } = page.ownership else { panic!("grid") };
    assert_eq!(k, 32);
    assert_eq!(page.width, 32 * 32);
    let uv1 = mesh.uv1.as_ref().unwrap();
    for (i, &v) in mesh.indices.iter().enumerate() {
        assert_eq!(v as usize, i, "each vertex belongs to exactly one triangle corner");
        let t = (i / 3) as u32;
        let lo = Vec2::new(((t % k) * cell) as f32, ((t / k) * cell) as f32);
        let p = uv1[v as usize] * page.width as f32;
        assert!(p.x > lo.x && p.y > lo.y && p.x < lo.x + cell as f32 && p.y < lo.y + cell as f32);
    }
}

#[test]
fn cell_corners_land_on_texel_boundaries() {
    let scene = random_soup(5, 1);
    let settings = GridSettings { atlas_size: Some(64), ..Default::default() };
    let atlas = grid::layout(&scene, &settings).unwrap();
    let page = &atlas.pages[0];
    assert_eq!((page.width, page.height), (64, 64));
    let lumel_atlas::layout::Ownership::Grid { k, cell, .. } = page.ownership else { panic!("grid") };
    assert_eq!((k, cell), (4, 16));
    // Footprint corners are exact in f32 UV: inset 1 texel from integer cell corners.
    for uv in atlas.scene.meshes[0].uv1.as_ref().unwrap() {
        let p = *uv * 64.0;
        assert_eq!(p, p.round(), "{p}");
    }
    // Texels of unused cells belong to nobody.
    assert_eq!(page.owner(63, 63), None);
}

#[test]
fn a_grid_too_fine_is_a_clear_error() {
    let scene = random_soup(100, 1);
    let settings = GridSettings { atlas_size: Some(64), ..Default::default() };
    let err = grid::layout(&scene, &settings).unwrap_err().to_string();
    assert!(err.contains("16×16 grid") && err.contains("GridSettings::atlas_size"), "{err}");
    let err = grid::layout(&scene, &GridSettings { atlas_size: Some(100), ..Default::default() });
    assert!(err.unwrap_err().to_string().contains("power of two"));
}

#[test]
fn one_batch_and_page_per_material() {
    let mut scene = random_soup(10, 1);
    let mut second = scene.meshes[0].clone();
    second.material = 1;
    scene.meshes.push(second);
    scene.materials.push(Material::default());
    scene.materials.push(Material::default()); // unused: no batch
    let atlas = grid::layout(&scene, &GridSettings::default()).unwrap();
    assert_eq!(atlas.scene.meshes.len(), 2);
    assert_eq!(atlas.pages.len(), 2);
    assert_eq!(atlas.scene.materials[1].lightmap.unwrap().page, 1);
    assert!(atlas.scene.materials[2].lightmap.is_none());
}
