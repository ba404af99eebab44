//! Charting: welds vertices by position to find edge neighbours, then grows charts over
//! adjacent triangles whose normals stay inside a cone around the seed's normal.

use glam::Vec3;
use std::collections::HashMap;

/// Welded vertex id per vertex (equal positions share an id) and the number of ids.
pub fn weld(positions: &[Vec3]) -> (Vec<u32>, usize) {
    let mut ids = HashMap::new();
    let key = |p: Vec3| (p + Vec3::ZERO).to_array().map(f32::to_bits); // + 0 folds −0 into 0
    let welded = positions
        .iter()
        .map(|&p| {
            let n = ids.len() as u32;
            *ids.entry(key(p)).or_insert(n)
        })
        .collect();
    (welded, ids.len())
}

/// Per triangle and edge (corner e to e+1) the triangle across it, `u32::MAX` when the edge is
/// open or shared by more than two triangles (never charted across).
pub fn neighbours(tris: &[[u32; 3]]) -> Vec<[u32; 3]> {
    let mut edges: HashMap<(u32, u32), Vec<(u32, usize)>> = HashMap::new();
    for (t, v) in tris.iter().enumerate() {
        for e in 0..3 {
            let (a, b) = (v[e], v[(e + 1) % 3]);
            if a != b {
                edges.entry((a.min(b), a.max(b))).or_default().push((t as u32, e));
            }
        }
    }
    let mut out = vec![[u32::MAX; 3]; tris.len()];
    for users in edges.values() {
        if let [(t0, e0), (t1, e1)] = users[..] {
            out[t0 as usize][e0] = t1;
            out[t1 as usize][e1] = t0;
        }
    }
    out
}

/// Splits `subset` (triangle indices) into charts: seeds are taken largest first, and a chart
/// takes a neighbour when its unit normal is within the cone `cos_bound` of the seed's.
pub fn grow(
    subset: &[u32],
    adj: &[[u32; 3]],
    normals: &[Vec3],
    areas: &[f32],
    cos_bound: f32,
) -> Vec<Vec<u32>> {
    let mut chart: HashMap<u32, u32> = subset.iter().map(|&t| (t, u32::MAX)).collect();
    let mut seeds = subset.to_vec();
    seeds.sort_by(|&a, &b| areas[b as usize].total_cmp(&areas[a as usize]).then(a.cmp(&b)));
    let mut charts: Vec<Vec<u32>> = Vec::new();
    for seed in seeds {
        if chart[&seed] != u32::MAX {
            continue;
        }
        let id = charts.len() as u32;
        let axis = normals[seed as usize];
        chart.insert(seed, id);
        let mut members = vec![seed];
        let mut next = 0;
        while next < members.len() {
            let t = members[next];
            next += 1;
            for &nb in &adj[t as usize] {
                if chart.get(&nb) == Some(&u32::MAX) && normals[nb as usize].dot(axis) >= cos_bound {
                    chart.insert(nb, id);
                    members.push(nb);
                }
            }
        }
        members.sort_unstable();
        charts.push(members);
    }
    charts
}
