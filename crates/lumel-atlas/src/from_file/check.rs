//! Checks of one mesh's TEXCOORD_1 that need no raster: presence, finite values, the unit
//! square, zero-area triangles; and its UV islands.

use super::report::{Problem, ProblemKind, EXAMPLES};
use glam::Vec2;
use lumel_scene::Mesh;
use std::collections::HashMap;

/// UVs this far outside [0, 1] still count as inside (export rounding).
const RANGE_SLACK: f32 = 1e-6;
/// A UV triangle thinner than this fraction of its longest edge has no area.
const MIN_UV_THINNESS: f32 = 1e-6;
/// A 3D triangle smaller than this (m²) may have no UV area.
const MIN_AREA: f32 = 1e-10;

/// The problems found without rasterising; an empty list means the UVs can be rasterised.
pub fn basic(mesh: &Mesh) -> Vec<Problem> {
    if mesh.indices.is_empty() {
        return Vec::new();
    }
    let Some(uv) = mesh.uv1.as_ref().filter(|uv| uv.len() == mesh.positions.len()) else {
        let count = mesh.uv1.as_ref().map_or(0, Vec::len);
        return vec![Problem {
            kind: ProblemKind::Missing,
            count,
            examples: Vec::new(),
            partners: Vec::new(),
        }];
    };
    let mut found: HashMap<ProblemKind, Problem> = HashMap::new();
    let mut note = |kind, t: usize| {
        let p = found.entry(kind).or_insert(Problem {
            kind,
            count: 0,
            examples: Vec::new(),
            partners: Vec::new(),
        });
        p.count += 1;
        if p.examples.len() < EXAMPLES {
            p.examples.push(t as u32);
        }
    };
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        let q = [0, 1, 2].map(|c| uv[tri[c] as usize]);
        if !q.iter().all(|v| v.is_finite()) {
            note(ProblemKind::NotFinite, t);
            continue;
        }
        let inside = |v: &Vec2| {
            v.cmpge(Vec2::splat(-RANGE_SLACK)).all() && v.cmple(Vec2::splat(1.0 + RANGE_SLACK)).all()
        };
        if !q.iter().all(inside) {
            note(ProblemKind::OutOfRange, t);
        }
        let longest = (0..3).map(|e| q[e].distance_squared(q[(e + 1) % 3])).fold(0.0, f32::max);
        if uv_area(&q) <= MIN_UV_THINNESS * longest && area3(mesh, tri) > MIN_AREA {
            note(ProblemKind::ZeroArea, t);
        }
    }
    let mut out: Vec<Problem> = found.into_values().collect();
    out.sort_by_key(|p| p.kind as u8);
    out
}

/// Area of a UV triangle.
pub fn uv_area(q: &[Vec2; 3]) -> f32 {
    0.5 * (q[1] - q[0]).perp_dot(q[2] - q[0]).abs()
}

pub fn area3(mesh: &Mesh, tri: &[u32]) -> f32 {
    let [a, b, c] = [0, 1, 2].map(|i| mesh.positions[tri[i] as usize]);
    0.5 * (b - a).cross(c - a).length()
}

/// Per triangle its island (triangles joined by edges with the same UVs at both ends), and
/// the number of islands; numbered in triangle order.
pub fn islands(mesh: &Mesh, uv: &[Vec2]) -> (Vec<u32>, usize) {
    let n = mesh.indices.len() / 3;
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            parent[i as usize] = parent[parent[i as usize] as usize];
            i = parent[i as usize];
        }
        i
    }
    let key = |v: u32| uv[v as usize].to_array().map(f32::to_bits);
    let mut edges: HashMap<([u32; 2], [u32; 2]), u32> = HashMap::new();
    for (t, tri) in mesh.indices.chunks_exact(3).enumerate() {
        for e in 0..3 {
            let (a, b) = (key(tri[e]), key(tri[(e + 1) % 3]));
            if a == b {
                continue;
            }
            match edges.entry((a.min(b), a.max(b))) {
                std::collections::hash_map::Entry::Vacant(v) => {
                    v.insert(t as u32);
                }
                std::collections::hash_map::Entry::Occupied(o) => {
                    let (x, y) = (root(&mut parent, *o.get()), root(&mut parent, t as u32));
                    parent[x.max(y) as usize] = x.min(y);
                }
            }
        }
    }
    let mut number = HashMap::new();
    let island = (0..n as u32)
        .map(|t| {
            let r = root(&mut parent, t);
            let next = number.len() as u32;
            *number.entry(r).or_insert(next)
        })
        .collect();
    (island, number.len())
}
