//! Per-ray precomputation and the portable (scalar) node and triangle tests.

use super::layout::{Node8, Tri4, PACK, WIDTH};
use super::Ray;

/// Every hit of a pack in `(0, tmax)`: bit `i` of `mask` set for lane `i`, with its `t` and
/// barycentrics `u`, `v` (of vertices 1 and 2).
pub(crate) struct Lanes {
    pub mask: u32,
    pub t: [f32; 4],
    pub u: [f32; 4],
    pub v: [f32; 4],
}

/// `1 + 2 * gamma(3)` (PBRT): widening the far slab distance by this keeps the f32 slab test
/// conservative, so rounding never culls a box the ray actually crosses.
pub(crate) const FAR_SCALE: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// Ray data reused by every node and triangle test of one query.
pub(crate) struct PreRay {
    pub org: [f32; 3],
    pub inv: [f32; 3],
    /// Row of `Node8::bounds` holding the entry (`near`) and exit (`far`) plane per axis,
    /// chosen by the sign of the direction so no per-lane min/max swap is needed.
    pub near: [usize; 3],
    pub far: [usize; 3],
    /// Watertight test frame (Woop, Benthin, Wald 2013): `k = [kx, ky, kz]` with `kz` the
    /// dominant axis of the direction `d`, and `shear = (d[kx] / d[kz], d[ky] / d[kz], 1 / d[kz])`
    /// maps `d` to +z.
    pub k: [usize; 3],
    pub shear: [f32; 3],
}

impl PreRay {
    #[inline(always)]
    pub fn new(r: &Ray) -> Self {
        let dir = r.dir.to_array();
        let mut inv = [0.0; 3];
        let (mut near, mut far) = ([0; 3], [0; 3]);
        for a in 0..3 {
            // A zero component would give 0 * inf = NaN on a slab through the origin; a tiny
            // one keeps the inverse finite and huge, with the right sign.
            let d = if dir[a].abs() < 1e-30 { 1e-30f32.copysign(dir[a]) } else { dir[a] };
            inv[a] = 1.0 / d;
            let neg = dir[a].is_sign_negative();
            near[a] = if neg { 3 + a } else { a };
            far[a] = if neg { a } else { 3 + a };
        }
        let a = dir.map(f32::abs);
        let kz = if a[0] > a[1] && a[0] > a[2] {
            0
        } else if a[1] > a[2] {
            1
        } else {
            2
        };
        let (mut kx, mut ky) = ((kz + 1) % 3, (kz + 2) % 3);
        // Keep the winding, so the sign of the determinant still tells the facing.
        if dir[kz] < 0.0 {
            std::mem::swap(&mut kx, &mut ky);
        }
        let shear = [dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]];
        PreRay { org: r.origin.to_array(), inv, near, far, k: [kx, ky, kz], shear }
    }
}

/// Slab test of a node's 8 boxes over `(0, tmax]`: bit `i` of the result is set when child `i`
/// is entered, and `dist[i]` is its entry distance.
#[inline(always)]
pub(crate) fn node_scalar(n: &Node8, r: &PreRay, tmax: f32, dist: &mut [f32; WIDTH]) -> u32 {
    let mut mask = 0;
    for (i, d) in dist.iter_mut().enumerate() {
        let mut t0 = 0.0f32;
        let mut t1 = tmax;
        for a in 0..3 {
            let tn = (n.bounds[r.near[a]][i] - r.org[a]) * r.inv[a];
            let tf = (n.bounds[r.far[a]][i] - r.org[a]) * r.inv[a] * FAR_SCALE;
            t0 = t0.max(tn);
            t1 = t1.min(tf);
        }
        *d = t0;
        mask |= ((t0 <= t1) as u32) << i;
    }
    mask
}

/// Watertight ray/triangle test on lane `i`: vertices go to a frame where the ray is the +z
/// axis, and the 2D edge functions `(U, V, W)` of a shared edge are then the same products in
/// both triangles, so a ray through an edge or vertex never slips between them. Returns
/// `(T, V, W, det)` with `t = T / |det|` (T sign-corrected) and barycentrics `V / det`,
/// `W / det` of vertices 1 and 2, when the hit lies in `(0, tmax)`.
#[inline(always)]
fn lane_test(p: &Tri4, i: usize, r: &PreRay, tmax: f32) -> Option<(f32, f32, f32, f32)> {
    let [kx, ky, kz] = r.k;
    let [sx, sy, sz] = r.shear;
    // Vertex k relative to the origin, sheared: (x, y) in the ray's plane, z along it.
    let vert = |k: usize| {
        let (x, y, z) = (p.v[k][kx][i] - r.org[kx], p.v[k][ky][i] - r.org[ky], p.v[k][kz][i] - r.org[kz]);
        (x - sx * z, y - sy * z, sz * z)
    };
    let (a, b, c) = (vert(0), vert(1), vert(2));
    // No fused multiply-add here: `x * y - z * w` must round the same whichever triangle of a
    // shared edge evaluates it.
    let u = c.0 * b.1 - c.1 * b.0;
    let v = a.0 * c.1 - a.1 * c.0;
    let w = b.0 * a.1 - b.1 * a.0;
    let inside = (u >= 0.0 && v >= 0.0 && w >= 0.0) || (u <= 0.0 && v <= 0.0 && w <= 0.0);
    let det = u + v + w;
    if !inside || det == 0.0 {
        return None;
    }
    let t = u * a.2 + v * b.2 + w * c.2;
    let sign = det.to_bits() & 0x8000_0000;
    let t = f32::from_bits(t.to_bits() ^ sign);
    let abs_det = det.abs();
    (t > 0.0 && t < tmax * abs_det).then_some((t, v, w, det))
}

/// Nearest hit in a pack closer than `tmax`: `(t, lane, u, v)`.
#[inline(always)]
pub(crate) fn tri4_closest_scalar(p: &Tri4, r: &PreRay, tmax: f32) -> Option<(f32, usize, f32, f32)> {
    let mut best: Option<(f32, usize, f32, f32)> = None;
    let mut tmax = tmax;
    for i in 0..PACK {
        if let Some((t, v, w, det)) = lane_test(p, i, r, tmax) {
            let t = t / det.abs();
            // Rounding of the division can land on an end point; keep the interval open.
            if t > 0.0 && t < tmax {
                tmax = t;
                best = Some((t, i, v / det, w / det));
            }
        }
    }
    best
}

#[inline(always)]
pub(crate) fn tri4_any_scalar(p: &Tri4, r: &PreRay, tmax: f32) -> bool {
    (0..PACK).any(|i| lane_test(p, i, r, tmax).is_some())
}

/// Every lane hit in `(0, tmax)`, t divided out as in `tri4_closest_scalar`.
#[inline(always)]
pub(crate) fn tri4_hits_scalar(p: &Tri4, r: &PreRay, tmax: f32) -> Lanes {
    let mut l = Lanes { mask: 0, t: [0.0; PACK], u: [0.0; PACK], v: [0.0; PACK] };
    for i in 0..PACK {
        if let Some((t, v, w, det)) = lane_test(p, i, r, tmax) {
            let t = t / det.abs();
            if t > 0.0 && t < tmax {
                l.mask |= 1 << i;
                (l.t[i], l.u[i], l.v[i]) = (t, v / det, w / det);
            }
        }
    }
    l
}
