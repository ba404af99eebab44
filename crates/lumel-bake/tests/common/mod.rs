//! Meshes shared by the baker's tests.
#![allow(dead_code)]

use glam::{Vec2, Vec3};
use lumel_scene::Mesh;

/// An n×n grid of quads spanning [-h, h]² in the plane y = height, facing `up`.
pub fn plane(h: f32, n: usize, height: f32, material: usize) -> Mesh {
    let mut m = Mesh { name: "plane".into(), material, ..Default::default() };
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f32 / n as f32, j as f32 / n as f32);
            m.positions.push(Vec3::new(-h + 2.0 * h * u, height, -h + 2.0 * h * v));
            m.normals.push(Vec3::Y);
            m.uv0.push(Vec2::new(u, v));
        }
    }
    let w = (n + 1) as u32;
    for j in 0..n as u32 {
        for i in 0..n as u32 {
            let a = j * w + i;
            // Counter-clockwise seen from +y.
            m.indices.extend([a, a + w, a + 1, a + 1, a + w, a + w + 1]);
        }
    }
    m
}

/// A closed axis-aligned box with outward normals.
pub fn cuboid(lo: Vec3, hi: Vec3, material: usize) -> Mesh {
    let mut m = Mesh { name: "box".into(), material, ..Default::default() };
    let faces: [(Vec3, Vec3, Vec3); 6] = [
        (Vec3::X, Vec3::Y, Vec3::Z),
        (Vec3::NEG_X, Vec3::Z, Vec3::Y),
        (Vec3::Y, Vec3::Z, Vec3::X),
        (Vec3::NEG_Y, Vec3::X, Vec3::Z),
        (Vec3::Z, Vec3::X, Vec3::Y),
        (Vec3::NEG_Z, Vec3::Y, Vec3::X),
    ];
    let c = 0.5 * (lo + hi);
    let e = 0.5 * (hi - lo);
    for (n, a, b) in faces {
        let base = m.positions.len() as u32;
        for (s, t) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
            m.positions.push(c + (n + a * s + b * t) * e);
            m.normals.push(n);
            m.uv0.push(Vec2::ZERO);
        }
        m.indices.extend([base, base + 1, base + 2, base, base + 2, base + 3]);
    }
    m
}

/// The same box seen from inside: normals and winding turned inwards.
pub fn room(lo: Vec3, hi: Vec3, material: usize) -> Mesh {
    let mut m = cuboid(lo, hi, material);
    m.normals.iter_mut().for_each(|n| *n = -*n);
    m.indices.chunks_exact_mut(3).for_each(|t| t.swap(1, 2));
    m.name = "room".into();
    m
}
