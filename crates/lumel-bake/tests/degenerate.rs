//! Degenerate geometry straight to the layout and the baker (no importer clean-up): zero-area
//! and zero-length-edge triangles, duplicate and non-manifold edges, double-sided duplicates,
//! isolated vertices, non-finite positions. Each bakes cleanly (the lit floor beside them keeps
//! its analytic irradiance) or fails with a clear error; none panics.

use glam::{Vec2, Vec3};
use lumel_atlas::{AtlasSettings, GridSettings};
use lumel_bake::{BakeSettings, Resources};
use lumel_scene::{Light, LightKind, Lightmap, Material, Mesh, Scene};

mod common;
use common::plane;

/// A 2 m floor lit by 1 cd at 1 m above its centre (1 lux there), and `extra` meshes.
fn scene(extra: Vec<Mesh>) -> Scene {
    let light = Light {
        name: "lamp".into(),
        kind: LightKind::Point,
        color: Vec3::ONE,
        intensity: 1.0,
        range: None,
        position: Vec3::new(0.0, 1.0, 0.0),
        direction: Vec3::NEG_Y,
        radius: 0.0,
        ..Default::default()
    };
    let mut meshes = vec![plane(1.0, 4, 0.0, 0)];
    meshes.extend(extra);
    Scene { meshes, materials: vec![Material::default()], lights: vec![light], ..Default::default() }
}

/// A mesh of `material` 0 from positions and triangles, normals +Y.
fn mesh(name: &str, positions: &[[f32; 3]], indices: &[u32]) -> Mesh {
    let n = positions.len();
    Mesh {
        name: name.into(),
        positions: positions.iter().map(|&p| Vec3::from(p)).collect(),
        normals: vec![Vec3::Y; n],
        uv0: vec![Vec2::ZERO; n],
        indices: indices.to_vec(),
        ..Default::default()
    }
}

fn bake_with(s: &Scene, atlas: &AtlasSettings) -> Result<Vec<Lightmap>, String> {
    let atlas = lumel_atlas::layout(s, atlas).map_err(|e| e.to_string())?;
    let resources = Resources { threads: Some(2), ..Default::default() };
    lumel_bake::bake_with(&atlas, &BakeSettings::direct_only(), &resources, &|_, _| {})
        .map(|(pages, _)| pages)
        .map_err(|e| e.to_string())
}

/// Bakes with the chart and grid layouts; every texel must be finite and the floor's brightest
/// texel near the 1 lux under the lamp.
fn assert_clean_bake(s: &Scene) {
    for layout in [AtlasSettings::default(), AtlasSettings::Grid(GridSettings::default())] {
        let pages = bake_with(s, &layout).unwrap_or_else(|e| panic!("bake failed: {e}"));
        let texels = pages.iter().flat_map(|p| p.texels.iter().flatten());
        assert!(texels.clone().all(|c| c.is_finite() && *c >= 0.0), "non-finite or negative texel");
        let max = texels.fold(0.0f32, |a, &c| a.max(c));
        assert!((0.9..=1.001).contains(&max), "brightest texel {max} lux, expected about 1");
    }
}

#[test]
fn zero_area_and_zero_length_edge_triangles() {
    let collinear = mesh("collinear", &[[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [5.0, 0.0, 0.0]], &[0, 1, 2]);
    let point = mesh("point", &[[3.0, 0.0, 1.0]; 3], &[0, 1, 2]);
    // Two corners at one place, and a triangle naming one vertex twice.
    let short = mesh(
        "short",
        &[[3.0, 0.0, 2.0], [3.0, 0.0, 2.0], [4.0, 0.0, 3.0], [3.0, 0.0, 3.0]],
        &[0, 1, 2, 2, 2, 3],
    );
    assert_clean_bake(&scene(vec![collinear, point, short]));
}

#[test]
fn duplicate_edges_and_repeated_triangles() {
    // A quad whose two triangles do not share vertices, then the same triangle twice.
    let q = [
        [3.0, 0.0, 0.0],
        [4.0, 0.0, 0.0],
        [4.0, 0.0, 1.0],
        [3.0, 0.0, 0.0],
        [4.0, 0.0, 1.0],
        [3.0, 0.0, 1.0],
    ];
    let unwelded = mesh("unwelded", &q, &[0, 2, 1, 3, 5, 4]);
    let twice = mesh("twice", &q[..3], &[0, 2, 1, 0, 2, 1]);
    assert_clean_bake(&scene(vec![unwelded, twice]));
}

#[test]
fn non_manifold_edge() {
    // Three fins on the edge (3, 0, 0)–(3, 0, 1).
    let p = [[3.0, 0.0, 0.0], [3.0, 0.0, 1.0], [4.0, 0.0, 0.5], [3.0, 1.0, 0.5], [2.5, -1.0, 0.5]];
    assert_clean_bake(&scene(vec![mesh("fins", &p, &[0, 1, 2, 0, 1, 3, 1, 0, 4])]));
}

#[test]
fn double_sided_duplicate() {
    let p = [[3.0, 0.0, 0.0], [4.0, 0.0, 0.0], [4.0, 0.0, 1.0], [3.0, 0.0, 1.0]];
    assert_clean_bake(&scene(vec![mesh("both", &p, &[0, 2, 1, 0, 3, 2, 0, 1, 2, 0, 2, 3])]));
}

#[test]
fn isolated_vertices() {
    let mut floor = plane(1.0, 4, 0.0, 0);
    floor.name = "floor".into();
    // Vertices no triangle uses, one far away.
    for p in [Vec3::new(0.0, 5.0, 0.0), Vec3::new(200.0, 0.0, 0.0)] {
        floor.positions.push(p);
        floor.normals.push(Vec3::Y);
        floor.uv0.push(Vec2::ZERO);
    }
    let mut s = scene(Vec::new());
    s.meshes = vec![floor];
    assert_clean_bake(&s);
}

#[test]
fn non_finite_positions_are_an_error() {
    for bad in [f32::NAN, f32::INFINITY] {
        let m = mesh("broken", &[[3.0, 0.0, 0.0], [4.0, bad, 0.0], [4.0, 0.0, 1.0]], &[0, 2, 1]);
        for layout in [AtlasSettings::default(), AtlasSettings::Grid(GridSettings::default())] {
            let e = bake_with(&scene(vec![m.clone()]), &layout).expect_err("a non-finite vertex must fail");
            assert!(e.contains("mesh \"broken\"") && e.contains("position of vertex 1 is not finite"), "{e}");
        }
    }
}
