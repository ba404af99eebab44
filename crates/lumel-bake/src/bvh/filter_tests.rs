//! Filtered queries: the filter sees exactly the real hits, rejected hits are passed through,
//! and the scalar and AVX2 kernels agree.

use std::collections::HashSet;

use glam::Vec3;

use super::tests::{random_ray, ref_tri, soup, Rng};
use super::{Bvh, Hit, Kernel, Ray};

/// A fixed pseudo-random half of the primitives: the ones a test filter rejects.
fn cut(prim: u32) -> bool {
    (prim.wrapping_mul(0x9E37_79B9) >> 16) & 1 == 1
}

/// Brute-force hits of `r` (prim, t), or `None` when some triangle is ambiguous for f32.
fn ref_hits(r: &Ray, tris: &[[Vec3; 3]]) -> Option<Vec<(u32, f64)>> {
    let mut hits = Vec::new();
    for (i, tri) in tris.iter().enumerate() {
        let (hit, ambiguous) = ref_tri(r, tri);
        if ambiguous {
            return None;
        }
        if let Some((t, _, _)) = hit {
            hits.push((i as u32, t));
        }
    }
    Some(hits)
}

#[test]
fn accepting_every_hit_matches_the_plain_queries() {
    let mut rng = Rng(31);
    let tris = soup(&mut rng, 3000, 1.0);
    for k in [Kernel::Scalar, Kernel::detect()] {
        let b = Bvh::build(&tris).with_kernel(k);
        let mut occluded = 0;
        for _ in 0..3000 {
            let r = random_ray(&mut rng);
            assert_eq!(b.intersect_filtered(&r, |_| true), b.intersect(&r), "{k:?} {r:?}");
            let o = b.occluded(&r);
            assert_eq!(b.occluded_filtered(&r, |_| true), o, "{k:?} {r:?}");
            occluded += o as usize;
        }
        assert!(occluded > 300, "{occluded}");
    }
}

#[test]
fn filter_sees_each_real_hit_once_and_rejected_hits_pass_through() {
    let mut rng = Rng(32);
    let tris = soup(&mut rng, 1500, 1.5);
    for k in [Kernel::Scalar, Kernel::detect()] {
        let b = Bvh::build(&tris).with_kernel(k);
        let (mut compared, mut multi, mut through) = (0, 0, 0);
        for _ in 0..2000 {
            let r = random_ray(&mut rng);
            let Some(want) = ref_hits(&r, &tris) else { continue };
            compared += 1;
            // Rejecting everything, the any-hit query offers every hit exactly once.
            let mut seen = Vec::new();
            let hit = b.occluded_filtered(&r, |h| {
                seen.push(h.prim);
                false
            });
            assert!(!hit);
            let mut want_prims: Vec<u32> = want.iter().map(|h| h.0).collect();
            want_prims.sort_unstable();
            seen.sort_unstable();
            assert_eq!(seen, want_prims, "{k:?} {r:?}");
            multi += (want.len() > 1) as usize;
            // The closest kept hit is the nearest uncut one; cut ones in front pass through.
            let mut offered = HashSet::new();
            let got = b.intersect_filtered(&r, |h: &Hit| {
                assert!(offered.insert(h.prim), "offered twice: {h:?}");
                assert!(want.iter().any(|w| w.0 == h.prim), "not a real hit: {h:?}");
                !cut(h.prim)
            });
            let near = want.iter().filter(|w| !cut(w.0)).min_by(|a, b| a.1.total_cmp(&b.1));
            assert_eq!(got.map(|h| h.prim), near.map(|w| w.0), "{k:?} {r:?}");
            if let (Some(h), Some(w)) = (got, near) {
                assert!((h.t as f64 - w.1).abs() <= 1e-4 * w.1.max(1.0));
                through += want.iter().any(|x| x.1 < w.1) as usize;
            }
            assert_eq!(b.occluded_filtered(&r, |h| !cut(h.prim)), near.is_some());
        }
        assert!(compared > 1900 && multi > 100 && through > 50, "{compared} {multi} {through}");
    }
}

#[test]
fn kernels_agree_on_filtered_queries() {
    let mut rng = Rng(33);
    let tris = soup(&mut rng, 5000, 0.8);
    let a = Bvh::build(&tris).with_kernel(Kernel::Scalar);
    let b = Bvh::build(&tris);
    // Cut by primitive and by position on the triangle, as an alpha test does.
    let keep = |h: &Hit| !cut(h.prim) && h.u < 0.6;
    let mut hits = 0;
    for _ in 0..5000 {
        let r = random_ray(&mut rng);
        let (ha, hb) = (a.intersect_filtered(&r, keep), b.intersect_filtered(&r, keep));
        assert_eq!(ha.map(|h| h.prim), hb.map(|h| h.prim), "ray {r:?}");
        if let (Some(x), Some(y)) = (ha, hb) {
            hits += 1;
            assert!((x.t - y.t).abs() <= 1e-5 * x.t.max(1.0));
            assert!((x.u - y.u).abs() <= 1e-5 && (x.v - y.v).abs() <= 1e-5);
        }
        assert_eq!(a.occluded_filtered(&r, keep), b.occluded_filtered(&r, keep));
        let offered = |bvh: &Bvh| {
            let mut s = Vec::new();
            bvh.occluded_filtered(&r, |h| {
                s.push(h.prim);
                false
            });
            s.sort_unstable();
            s
        };
        assert_eq!(offered(&a), offered(&b), "ray {r:?}");
    }
    assert!(hits > 300, "{hits}");
}

#[test]
fn empty_bvh_and_empty_rays_never_call_the_filter() {
    let quad = [[Vec3::ZERO, Vec3::X, Vec3::Y]];
    for tris in [&[][..], &quad[..]] {
        let b = Bvh::build(tris);
        for tmax in [0.0, -1.0, f32::NAN] {
            let r = Ray { origin: Vec3::new(0.2, 0.2, 1.0), dir: Vec3::NEG_Z, tmax };
            assert!(b.intersect_filtered(&r, |_| panic!("called")).is_none());
            assert!(!b.occluded_filtered(&r, |_| panic!("called")));
        }
    }
}
