//! Self-overlap of a flattened chart: two of its triangles covering the same point of the
//! plane would own the same texels. Triangles are binned in a uniform grid and candidate
//! pairs tested with separating axes; touching (shared edges and corners) is not overlap.

use glam::Vec2;

/// Whether any two triangles of the chart overlap with positive area.
pub fn overlaps(uv: &[Vec2], tris: &[[u32; 3]]) -> bool {
    if tris.len() < 2 {
        return false;
    }
    let corners = |t: &[u32; 3]| t.map(|i| uv[i as usize]);
    let lo = uv.iter().fold(Vec2::splat(f32::INFINITY), |a, &b| a.min(b));
    let hi = uv.iter().fold(Vec2::splat(f32::NEG_INFINITY), |a, &b| a.max(b));
    let side = (tris.len() as f32).sqrt().ceil().clamp(1.0, 512.0) as usize;
    let cell = ((hi - lo) / side as f32).max(Vec2::splat(f32::MIN_POSITIVE));
    let to_cell = |p: Vec2| {
        let c = ((p - lo) / cell).floor();
        (c.x.clamp(0.0, side as f32 - 1.0) as usize, c.y.clamp(0.0, side as f32 - 1.0) as usize)
    };
    let boxes: Vec<(Vec2, Vec2)> = tris
        .iter()
        .map(|t| {
            let c = corners(t);
            (c[0].min(c[1]).min(c[2]), c[0].max(c[1]).max(c[2]))
        })
        .collect();
    let mut bins: Vec<Vec<u32>> = vec![Vec::new(); side * side];
    for (i, &(a, b)) in boxes.iter().enumerate() {
        let ((x0, y0), (x1, y1)) = (to_cell(a), to_cell(b));
        for y in y0..=y1 {
            for x in x0..=x1 {
                bins[y * side + x].push(i as u32);
            }
        }
    }
    for (k, bin) in bins.iter().enumerate() {
        for (n, &i) in bin.iter().enumerate() {
            for &j in &bin[n + 1..] {
                let (a, b) = (boxes[i as usize], boxes[j as usize]);
                let (blo, bhi) = (a.0.max(b.0), a.1.min(b.1));
                if blo.x > bhi.x || blo.y > bhi.y {
                    continue;
                }
                // Test each pair once: in the bin holding the corner of their boxes' overlap.
                let (x, y) = to_cell(blo);
                if y * side + x == k && overlap(corners(&tris[i as usize]), corners(&tris[j as usize])) {
                    return true;
                }
            }
        }
    }
    false
}

/// Separating-axis test of two triangles, with a tolerance so touching ones do not overlap.
pub fn overlap(a: [Vec2; 3], b: [Vec2; 3]) -> bool {
    let size = [a, b].iter().flatten().fold(0.0f32, |m, p| m.max(p.abs().max_element()));
    let extent = a.iter().chain(&b).fold(0.0f32, |m, p| m.max((*p - a[0]).length()));
    let eps = 1e-5 * extent + 1e-7 * size;
    for (t, e) in [(a, 0), (a, 1), (a, 2), (b, 0), (b, 1), (b, 2)] {
        let axis = (t[(e + 1) % 3] - t[e]).perp();
        if axis == Vec2::ZERO {
            continue;
        }
        let axis = axis.normalize();
        let range = |t: &[Vec2; 3]| {
            let d = t.map(|p| p.dot(axis));
            (d[0].min(d[1]).min(d[2]), d[0].max(d[1]).max(d[2]))
        };
        let (ra, rb) = (range(&a), range(&b));
        if ra.1 <= rb.0 + eps || rb.1 <= ra.0 + eps {
            return false;
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn neighbours_touch_but_do_not_overlap() {
        let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::Y];
        assert!(!overlaps(&uv, &[[0, 1, 2], [0, 2, 3]]));
        // Corner contact only.
        let uv = [Vec2::ZERO, Vec2::X, Vec2::Y, Vec2::new(-1.0, 0.0), Vec2::new(0.0, -1.0)];
        assert!(!overlaps(&uv, &[[0, 1, 2], [0, 3, 4]]));
    }

    #[test]
    fn folded_triangles_overlap() {
        // The second triangle folded back over the first across their shared edge.
        let uv = [Vec2::ZERO, Vec2::X, Vec2::ONE, Vec2::new(0.9, 0.2)];
        assert!(overlaps(&uv, &[[0, 1, 2], [0, 2, 3]]));
    }

    #[test]
    fn distant_overlap_is_found_among_many() {
        // A strip of 200 quads whose last quad is laid back over the first.
        let mut uv = Vec::new();
        let mut tris = Vec::new();
        for i in 0..=200u32 {
            uv.push(Vec2::new(i as f32, 0.0));
            uv.push(Vec2::new(i as f32, 1.0));
        }
        for i in 0..200u32 {
            let v = 2 * i;
            tris.push([v, v + 2, v + 3]);
            tris.push([v, v + 3, v + 1]);
        }
        assert!(!overlaps(&uv, &tris));
        let n = uv.len() as u32;
        uv.extend([Vec2::new(0.25, 0.25), Vec2::new(0.75, 0.25), Vec2::new(0.5, 0.75)]);
        tris.push([n, n + 1, n + 2]);
        assert!(overlaps(&uv, &tris));
    }
}
