//! Helpers shared by the atlas tests.
#![allow(dead_code)]

use glam::{Vec2, Vec3};
use lumel_scene::{Material, Mesh, Scene};

/// SplitMix64, so the tests need no extra crate.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f32 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 40) as f32 / (1u64 << 24) as f32
    }

    /// A uniform point of triangle `q`.
    pub fn in_triangle(&mut self, q: [Vec2; 3]) -> Vec2 {
        let (mut a, mut b) = (self.next(), self.next());
        if a + b > 1.0 {
            (a, b) = (1.0 - a, 1.0 - b);
        }
        q[0] * (1.0 - a - b) + q[1] * a + q[2] * b
    }
}

/// An indexed (vertex-sharing) grid of `n × n` quads over `f(s, t)`, s, t ∈ [0, 1].
pub fn sheet(n: u32, f: impl Fn(f32, f32) -> Vec3) -> Mesh {
    let mut m = Mesh { name: "sheet".into(), ..Default::default() };
    for j in 0..=n {
        for i in 0..=n {
            let (s, t) = (i as f32 / n as f32, j as f32 / n as f32);
            m.positions.push(f(s, t));
            m.uv0.push(Vec2::new(s, t));
        }
    }
    let id = |i: u32, j: u32| j * (n + 1) + i;
    for j in 0..n {
        for i in 0..n {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            m.indices.extend([a, b, c, a, c, d]);
        }
    }
    // Vertex normals: sum of face normals.
    let mut normals = vec![Vec3::ZERO; m.positions.len()];
    for t in m.indices.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| m.positions[t[k] as usize]);
        for k in 0..3 {
            normals[t[k] as usize] += (b - a).cross(c - a);
        }
    }
    m.normals = normals.into_iter().map(|n| n.normalize_or(Vec3::Z)).collect();
    m
}

/// A scene with one material per mesh.
pub fn scene(meshes: Vec<Mesh>) -> Scene {
    let materials =
        (0..meshes.len()).map(|i| Material { name: format!("m{i}"), ..Default::default() }).collect();
    let meshes = meshes.into_iter().enumerate().map(|(i, m)| Mesh { material: i, ..m }).collect();
    Scene { meshes, materials, ..Default::default() }
}
