//! Flattening one chart: planar projection when its normals are nearly parallel, least-squares
//! conformal maps (LSCM, Lévy et al. 2002) otherwise; the result is refused when its stretch is
//! over the bound so the caller can split the chart.

use glam::{Vec2, Vec3};

/// UVs (world units) for the chart's local vertices, or `None` when a triangle is flipped or
/// stretched beyond `max_stretch` (singular values of the 3D → 2D map outside [1/s, s]).
pub fn flatten(p: &[Vec3], tris: &[[u32; 3]], planar_cos: f32, max_stretch: f32) -> Option<Vec<Vec2>> {
    let normal: Vec3 = tris.iter().map(|t| face(p, t)).sum();
    let normal = normal.try_normalize().unwrap_or(Vec3::Z);
    let planar = planar_uv(p, normal);
    let flat = tris.iter().all(|t| face(p, t).normalize_or_zero().dot(normal) >= planar_cos);
    if flat {
        return Some(planar);
    }
    let uv = lscm(p, tris, planar);
    (max_stretch_of(p, tris, &uv) <= max_stretch).then_some(uv)
}

/// Twice the area, along the normal.
fn face(p: &[Vec3], t: &[u32; 3]) -> Vec3 {
    let [a, b, c] = t.map(|i| p[i as usize]);
    (b - a).cross(c - a)
}

/// Projection onto the plane of `n`, in a right-handed basis so triangles keep their winding.
fn planar_uv(p: &[Vec3], n: Vec3) -> Vec<Vec2> {
    let t = n.any_orthonormal_vector();
    let b = n.cross(t);
    p.iter().map(|&q| Vec2::new(q.dot(t), q.dot(b))).collect()
}

/// Corners of a triangle in its own plane: (0,0), (|e|,0), third counter-clockwise.
fn local(p: &[Vec3], t: &[u32; 3]) -> [Vec2; 3] {
    let [a, b, c] = t.map(|i| p[i as usize]);
    let e1 = (b - a).normalize_or_zero();
    let n = (b - a).cross(c - a).normalize_or_zero();
    let e2 = n.cross(e1);
    [Vec2::ZERO, Vec2::new((b - a).length(), 0.0), Vec2::new((c - a).dot(e1), (c - a).dot(e2))]
}

/// LSCM: per triangle the complex condition Σ W_j U_j = 0 (W_j its edge opposite corner j,
/// U_j = u_j + i v_j), weighted by 1/√area, with two far-apart vertices pinned; solved by
/// conjugate gradients on the normal equations, starting from the planar projection.
fn lscm(p: &[Vec3], tris: &[[u32; 3]], start: Vec<Vec2>) -> Vec<Vec2> {
    let n = p.len();
    // Rows: per triangle the three complex weights W_j / √A.
    let rows: Vec<[Vec2; 3]> = tris
        .iter()
        .map(|t| {
            let z = local(p, t);
            let area = 0.5 * (z[1] - z[0]).perp_dot(z[2] - z[0]);
            let s = 1.0 / area.max(1e-20).sqrt();
            [0, 1, 2].map(|j| (z[(j + 2) % 3] - z[(j + 1) % 3]) * s)
        })
        .collect();
    let far = |from: usize| {
        (0..n).max_by(|&a, &b| p[a].distance_squared(p[from]).total_cmp(&p[b].distance_squared(p[from])))
    };
    let p0 = far(0).unwrap_or(0);
    let p1 = far(p0).unwrap_or(0);
    let mut x = start;
    // Pin p1 at its true distance from p0 along the planar direction, so the scale is right.
    let dir = (x[p1] - x[p0]).try_normalize().unwrap_or(Vec2::X);
    x[p1] = x[p0] + dir * p[p0].distance(p[p1]);
    let free = |i: usize| i != p0 && i != p1;
    // y = Aᵀ A x on the free variables.
    let normal_op = |x: &[Vec2]| {
        let mut y = vec![Vec2::ZERO; n];
        for (t, w) in tris.iter().zip(&rows) {
            let mut r = Vec2::ZERO; // (real, imaginary) of Σ W U
            for j in 0..3 {
                let (a, b) = (w[j].x, w[j].y);
                let u = x[t[j] as usize];
                r += Vec2::new(a * u.x - b * u.y, b * u.x + a * u.y);
            }
            for j in 0..3 {
                let (a, b) = (w[j].x, w[j].y);
                y[t[j] as usize] += Vec2::new(a * r.x + b * r.y, -b * r.x + a * r.y);
            }
        }
        for (i, v) in y.iter_mut().enumerate() {
            if !free(i) {
                *v = Vec2::ZERO;
            }
        }
        y
    };
    let dot = |a: &[Vec2], b: &[Vec2]| a.iter().zip(b).map(|(u, v)| (u.dot(*v)) as f64).sum::<f64>();
    let mut r: Vec<Vec2> = normal_op(&x).into_iter().map(|v| -v).collect();
    let mut d = r.clone();
    let mut rr = dot(&r, &r);
    let tol = rr * 1e-12;
    for _ in 0..(4 * n).clamp(50, 4000) {
        if rr <= tol || rr == 0.0 {
            break;
        }
        let ad = normal_op(&d);
        let alpha = (rr / dot(&d, &ad).max(1e-300)) as f32;
        for i in 0..n {
            x[i] += d[i] * alpha;
            r[i] -= ad[i] * alpha;
        }
        let next = dot(&r, &r);
        let beta = (next / rr) as f32;
        rr = next;
        for i in 0..n {
            d[i] = r[i] + d[i] * beta;
        }
    }
    // Area-preserving scale overall.
    let (a3, a2): (f32, f32) = tris.iter().fold((0.0, 0.0), |(a3, a2), t| {
        let [a, b, c] = t.map(|i| x[i as usize]);
        (a3 + 0.5 * face(p, t).length(), a2 + 0.5 * (b - a).perp_dot(c - a))
    });
    let s = if a2 > 0.0 { (a3 / a2).sqrt() } else { 1.0 };
    x.iter().map(|&v| v * s).collect()
}

/// Largest stretch over the chart: max(σ₁, 1/σ₂) of each triangle's map; infinite if flipped.
pub fn max_stretch_of(p: &[Vec3], tris: &[[u32; 3]], uv: &[Vec2]) -> f32 {
    let mut worst = 1.0f32;
    for t in tris {
        let z = local(p, t);
        let q = [z[1] - z[0], z[2] - z[0]];
        let [a, b, c] = t.map(|i| uv[i as usize]);
        let w = [b - a, c - a];
        let det_q = q[0].perp_dot(q[1]);
        let det_w = w[0].perp_dot(w[1]);
        if det_q <= 1e-20 {
            continue; // no area in 3D: no stretch to speak of
        }
        if det_w <= 0.0 {
            return f32::INFINITY;
        }
        // J = W Q⁻¹ (columns are edge vectors).
        let inv = [Vec2::new(q[1].y, -q[0].y) / det_q, Vec2::new(-q[1].x, q[0].x) / det_q];
        let j0 = w[0] * inv[0].x + w[1] * inv[0].y;
        let j1 = w[0] * inv[1].x + w[1] * inv[1].y;
        let f = j0.length_squared() + j1.length_squared();
        let det = j0.perp_dot(j1);
        let disc = (f * f - 4.0 * det * det).max(0.0).sqrt();
        let s1 = ((f + disc) * 0.5).sqrt();
        let s2 = ((f - disc) * 0.5).max(0.0).sqrt();
        worst = worst.max(s1).max(1.0 / s2.max(1e-12));
    }
    worst
}
