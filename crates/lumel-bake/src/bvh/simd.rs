//! AVX2 + FMA kernels: all 8 child boxes in one 256-bit slab test, a triangle pack in one
//! 128-bit Möller–Trumbore. The generic traversal is inlined into the `target_feature`
//! entry points below, so the intrinsics compile to straight-line vector code.

use std::arch::x86_64::*;

use super::layout::{leaf_range, Node8, Tri4, LEAF_BIT, WIDTH};
use super::traverse::{self, Filter, Kernel};
use super::triangle::Lanes;
use super::triangle::{PreRay, FAR_SCALE};
use super::{Hit, Ray};

pub(crate) struct Avx2;

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn closest(nodes: &[Node8], packs: &[Tri4], ray: &Ray) -> Option<Hit> {
    traverse::closest::<Avx2>(nodes, packs, ray)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn any(nodes: &[Node8], packs: &[Tri4], ray: &Ray) -> bool {
    traverse::any::<Avx2>(nodes, packs, ray)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn closest_stream(nodes: &[Node8], packs: &[Tri4], rays: &[Ray], out: &mut [Option<Hit>]) {
    traverse::closest_stream::<Avx2>(nodes, packs, rays, out)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn any_stream(nodes: &[Node8], packs: &[Tri4], rays: &[Ray], out: &mut [bool]) {
    traverse::any_stream::<Avx2>(nodes, packs, rays, out)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn closest_filtered<F: Filter>(
    nodes: &[Node8],
    packs: &[Tri4],
    ray: &Ray,
    filter: &mut F,
) -> Option<Hit> {
    traverse::closest_filtered::<Avx2, F>(nodes, packs, ray, filter)
}

/// # Safety
/// The CPU must support AVX2 and FMA.
#[target_feature(enable = "avx2,fma")]
pub(crate) unsafe fn any_filtered<F: Filter>(
    nodes: &[Node8],
    packs: &[Tri4],
    ray: &Ray,
    filter: &mut F,
) -> bool {
    traverse::any_filtered::<Avx2, F>(nodes, packs, ray, filter)
}

/// The watertight test of `triangle::lane_test` on 4 lanes. Returns the mask of lanes hit in
/// `(0, tmax)` and `(T, V, W, det)`, with `t = T / |det|` and barycentrics `V / det`, `W / det`.
#[inline(always)]
unsafe fn tri4(p: &Tri4, r: &PreRay, tmax: f32) -> (i32, [__m128; 4]) {
    let [kx, ky, kz] = r.k;
    let (ox, oy, oz) = (_mm_set1_ps(r.org[kx]), _mm_set1_ps(r.org[ky]), _mm_set1_ps(r.org[kz]));
    let (sx, sy, sz) = (_mm_set1_ps(r.shear[0]), _mm_set1_ps(r.shear[1]), _mm_set1_ps(r.shear[2]));
    let vert = |k: usize| {
        let v = &p.v[k];
        let x = _mm_sub_ps(_mm_load_ps(v[kx].as_ptr()), ox);
        let y = _mm_sub_ps(_mm_load_ps(v[ky].as_ptr()), oy);
        let z = _mm_sub_ps(_mm_load_ps(v[kz].as_ptr()), oz);
        // Per-vertex values: any fixed rounding keeps shared vertices identical.
        (_mm_fnmadd_ps(sx, z, x), _mm_fnmadd_ps(sy, z, y), _mm_mul_ps(sz, z))
    };
    let (a, b, c) = (vert(0), vert(1), vert(2));
    // Separate multiply and subtract (no FMA), as in the scalar test, so that a shared edge
    // gives exactly opposite values in its two triangles.
    let cross = |p: (__m128, __m128, __m128), q: (__m128, __m128, __m128)| {
        _mm_sub_ps(_mm_mul_ps(p.0, q.1), _mm_mul_ps(p.1, q.0))
    };
    let u = cross(c, b);
    let v = cross(a, c);
    let w = cross(b, a);
    let zero = _mm_setzero_ps();
    let lo = _mm_min_ps(u, _mm_min_ps(v, w));
    let hi = _mm_max_ps(u, _mm_max_ps(v, w));
    let inside = _mm_or_ps(_mm_cmp_ps::<_CMP_GE_OQ>(lo, zero), _mm_cmp_ps::<_CMP_LE_OQ>(hi, zero));
    let det = _mm_add_ps(_mm_add_ps(u, v), w);
    let t = _mm_fmadd_ps(u, a.2, _mm_fmadd_ps(v, b.2, _mm_mul_ps(w, c.2)));
    let neg0 = _mm_set1_ps(-0.0);
    let t = _mm_xor_ps(t, _mm_and_ps(det, neg0));
    let abs_det = _mm_andnot_ps(neg0, det);
    // T > 0 together with T < tmax * |det| also rejects det == 0 (padding, degenerate).
    let ok = _mm_and_ps(
        inside,
        _mm_and_ps(
            _mm_cmp_ps::<_CMP_GT_OQ>(t, zero),
            _mm_cmp_ps::<_CMP_LT_OQ>(t, _mm_mul_ps(_mm_set1_ps(tmax), abs_det)),
        ),
    );
    (_mm_movemask_ps(ok), [t, v, w, det])
}

impl Kernel for Avx2 {
    #[inline(always)]
    fn prefetch(nodes: &[Node8], packs: &[Tri4], child: u32) {
        let (ptr, bytes) = if child & LEAF_BIT == 0 {
            (nodes.as_ptr().wrapping_add(child as usize) as *const i8, size_of::<Node8>())
        } else {
            let (first, count) = leaf_range(child);
            (packs.as_ptr().wrapping_add(first) as *const i8, count * size_of::<Tri4>())
        };
        let mut off = 0;
        while off < bytes {
            // SAFETY: a prefetch never faults, whatever the address.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(ptr.wrapping_add(off)) };
            off += 64;
        }
    }

    #[inline(always)]
    fn node(n: &Node8, r: &PreRay, tmax: f32, dist: &mut [f32; WIDTH]) -> u32 {
        // SAFETY: only reached through the `target_feature` entry points above.
        unsafe {
            let row = |i: usize| _mm256_load_ps(n.bounds[i].as_ptr());
            let slab = |i: usize, a: usize| {
                _mm256_mul_ps(_mm256_sub_ps(row(i), _mm256_set1_ps(r.org[a])), _mm256_set1_ps(r.inv[a]))
            };
            let t0 = _mm256_max_ps(
                _mm256_max_ps(slab(r.near[0], 0), slab(r.near[1], 1)),
                _mm256_max_ps(slab(r.near[2], 2), _mm256_setzero_ps()),
            );
            let t1 = _mm256_min_ps(
                _mm256_mul_ps(
                    _mm256_min_ps(_mm256_min_ps(slab(r.far[0], 0), slab(r.far[1], 1)), slab(r.far[2], 2)),
                    _mm256_set1_ps(FAR_SCALE),
                ),
                _mm256_set1_ps(tmax),
            );
            _mm256_storeu_ps(dist.as_mut_ptr(), t0);
            _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(t0, t1)) as u32
        }
    }

    #[inline(always)]
    fn tri4_closest(p: &Tri4, r: &PreRay, tmax: f32) -> Option<(f32, usize, f32, f32)> {
        // SAFETY: as in `node`.
        unsafe {
            let (mask, [t, v, w, det]) = tri4(p, r, tmax);
            if mask == 0 {
                return None;
            }
            // True divisions (only for packs with a hit): exact t for exact input.
            let mut ts = [0.0f32; 4];
            let (mut us, mut vs) = ([0.0f32; 4], [0.0f32; 4]);
            _mm_storeu_ps(ts.as_mut_ptr(), _mm_div_ps(t, _mm_andnot_ps(_mm_set1_ps(-0.0), det)));
            _mm_storeu_ps(us.as_mut_ptr(), _mm_div_ps(v, det));
            _mm_storeu_ps(vs.as_mut_ptr(), _mm_div_ps(w, det));
            let mut best: Option<(f32, usize, f32, f32)> = None;
            let mut tmax = tmax;
            let mut m = mask;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                // Same open-interval guard as the scalar path after the division.
                if ts[i] > 0.0 && ts[i] < tmax {
                    tmax = ts[i];
                    best = Some((ts[i], i, us[i], vs[i]));
                }
            }
            best
        }
    }

    #[inline(always)]
    fn tri4_hits(p: &Tri4, r: &PreRay, tmax: f32) -> Lanes {
        // SAFETY: as in `node`.
        unsafe {
            let (mask, [t, v, w, det]) = tri4(p, r, tmax);
            let mut l = Lanes { mask: 0, t: [0.0; 4], u: [0.0; 4], v: [0.0; 4] };
            if mask == 0 {
                return l;
            }
            _mm_storeu_ps(l.t.as_mut_ptr(), _mm_div_ps(t, _mm_andnot_ps(_mm_set1_ps(-0.0), det)));
            _mm_storeu_ps(l.u.as_mut_ptr(), _mm_div_ps(v, det));
            _mm_storeu_ps(l.v.as_mut_ptr(), _mm_div_ps(w, det));
            let mut m = mask as u32;
            while m != 0 {
                let i = m.trailing_zeros() as usize;
                m &= m - 1;
                // The open interval again after the division, as in `tri4_closest`.
                if l.t[i] > 0.0 && l.t[i] < tmax {
                    l.mask |= 1 << i;
                }
            }
            l
        }
    }

    #[inline(always)]
    fn tri4_any(p: &Tri4, r: &PreRay, tmax: f32) -> bool {
        // SAFETY: as in `node`.
        unsafe { tri4(p, r, tmax).0 != 0 }
    }
}
