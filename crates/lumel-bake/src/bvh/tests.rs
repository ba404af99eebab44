use glam::Vec3;

use super::layout::{STACK, WIDTH};
use super::{Bvh, Hit, Kernel, Ray};

/// splitmix64: a tiny seeded generator so the soups are the same on every run.
pub(super) struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    pub fn f(&mut self) -> f32 {
        (self.next() >> 40) as f32 / (1u64 << 24) as f32
    }
    fn v(&mut self) -> Vec3 {
        Vec3::new(self.f(), self.f(), self.f())
    }
}

pub(super) fn soup(rng: &mut Rng, n: usize, size: f32) -> Vec<[Vec3; 3]> {
    (0..n)
        .map(|_| {
            let c = rng.v() * 10.0;
            let j = |r: &mut Rng| (r.v() - 0.5) * size;
            [c + j(rng), c + j(rng), c + j(rng)]
        })
        .collect()
}

pub(super) fn random_ray(rng: &mut Rng) -> Ray {
    let origin = rng.v() * 12.0 - 1.0;
    let dir = (rng.v() - 0.5) * 2.0;
    let tmax = match rng.next() % 3 {
        0 => f32::INFINITY,
        1 => 1e30,
        _ => rng.f() * 8.0 / dir.length().max(1e-3),
    };
    Ray { origin, dir, tmax }
}

/// f64 Möller–Trumbore: `(t, u, v)` and a flag when the ray passes within a hair of an edge or
/// of the interval ends, where f32 tracers may legitimately disagree.
pub(super) fn ref_tri(r: &Ray, tri: &[Vec3; 3]) -> (Option<(f64, f64, f64)>, bool) {
    let g = |v: Vec3| [v.x as f64, v.y as f64, v.z as f64];
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let (o, d) = (g(r.origin), g(r.dir));
    let (v0, e1, e2) = (g(tri[0]), sub(g(tri[1]), g(tri[0])), sub(g(tri[2]), g(tri[0])));
    let p = cross(d, e2);
    let det = dot(e1, p);
    let scale = (dot(e1, e1) * dot(e2, e2) * dot(d, d)).sqrt();
    if det.abs() <= 1e-9 * scale {
        return (None, det != 0.0 && scale > 0.0);
    }
    let s = sub(o, v0);
    let u = dot(s, p) / det;
    let q = cross(s, e1);
    let v = dot(d, q) / det;
    let t = dot(e2, q) / det;
    let w = 1.0 - u - v;
    let eps = 1e-5;
    let tmax = r.tmax as f64;
    let near_edge = u.min(v).min(w).abs() < eps;
    let near_end = t.abs() < eps * (1.0 + t.abs()) || (t - tmax).abs() < eps * tmax.abs();
    let inside = u >= 0.0 && v >= 0.0 && w >= 0.0 && t > 0.0 && t < tmax;
    let ambiguous = (near_edge || near_end) && t > -eps && t < tmax * (1.0 + eps);
    (inside.then_some((t, u, v)), ambiguous)
}

/// Brute force closest hit; `None` when the ray is ambiguous (skipped by the comparison).
fn ref_closest(r: &Ray, tris: &[[Vec3; 3]]) -> Option<Option<(f64, u32, f64, f64)>> {
    let mut best: Option<(f64, u32, f64, f64)> = None;
    let mut hits = Vec::new();
    for (i, tri) in tris.iter().enumerate() {
        let (h, amb) = ref_tri(r, tri);
        if amb {
            return None;
        }
        if let Some((t, u, v)) = h {
            hits.push(t);
            if best.is_none_or(|b| t < b.0) {
                best = Some((t, i as u32, u, v));
            }
        }
    }
    // Two hits at nearly the same distance: either prim is a right answer.
    if let Some(b) = best {
        if hits.iter().filter(|&&t| (t - b.0).abs() < 1e-4 * b.0.max(1.0)).count() > 1 {
            return None;
        }
    }
    Some(best)
}

fn check_against_brute_force(kernel: Kernel, n_tris: usize, size: f32, seed: u64, min_hits: usize) {
    let mut rng = Rng(seed);
    let tris = soup(&mut rng, n_tris, size);
    let bvh = Bvh::build(&tris).with_kernel(kernel);
    let (mut compared, mut hits, mut skipped) = (0, 0, 0);
    for _ in 0..3000 {
        let r = random_ray(&mut rng);
        let Some(want) = ref_closest(&r, &tris) else {
            skipped += 1;
            continue;
        };
        compared += 1;
        let got = bvh.intersect(&r);
        match (want, got) {
            (None, None) => {}
            (Some((t, prim, u, v)), Some(h)) => {
                hits += 1;
                assert_eq!(h.prim, prim, "ray {r:?}: {h:?} vs t={t}");
                assert!((h.t as f64 - t).abs() <= 1e-4 * t.max(1.0), "{h:?} t={t}");
                assert!((h.u as f64 - u).abs() < 1e-3 && (h.v as f64 - v).abs() < 1e-3);
            }
            (w, g) => panic!("ray {r:?}: want {w:?}, got {g:?}"),
        }
        assert_eq!(bvh.occluded(&r), want.is_some(), "occluded, ray {r:?}");
    }
    assert!(skipped * 50 < compared, "{skipped} skipped of {compared}");
    assert!(hits >= min_hits, "too few hits to mean much: {hits}/{compared}");
}

#[test]
fn matches_brute_force_scalar() {
    check_against_brute_force(Kernel::Scalar, 2000, 1.0, 1, 300);
    check_against_brute_force(Kernel::Scalar, 300, 4.0, 2, 300);
}

#[test]
fn matches_brute_force_simd() {
    check_against_brute_force(Kernel::detect(), 2000, 1.0, 3, 300);
    check_against_brute_force(Kernel::detect(), 300, 4.0, 4, 300);
    check_against_brute_force(Kernel::detect(), 5, 3.0, 5, 20);
}

#[test]
fn kernels_agree_exactly_on_hit_sets() {
    let mut rng = Rng(9);
    let tris = soup(&mut rng, 5000, 0.8);
    let a = Bvh::build(&tris).with_kernel(Kernel::Scalar);
    let b = Bvh::build(&tris);
    let mut hits = 0;
    for _ in 0..5000 {
        let r = random_ray(&mut rng);
        let (ha, hb) = (a.intersect(&r), b.intersect(&r));
        assert_eq!(ha.map(|h| h.prim), hb.map(|h| h.prim), "ray {r:?}");
        if let (Some(x), Some(y)) = (ha, hb) {
            hits += 1;
            assert!((x.t - y.t).abs() <= 1e-5 * x.t.max(1.0));
        }
        assert_eq!(a.occluded(&r), b.occluded(&r));
    }
    assert!(hits > 500, "{hits}");
}

/// Within a few ulps: the watertight test computes t in a sheared frame, so exact input does
/// not always give an exact t.
fn near(t: f32, want: f32) -> bool {
    (t - want).abs() <= 4.0 * f32::EPSILON * want
}

fn ray(o: [f32; 3], d: [f32; 3], tmax: f32) -> Ray {
    Ray { origin: Vec3::from(o), dir: Vec3::from(d), tmax }
}

/// Unit square in z = 0 split along its diagonal, plus a triangle at z = 2 above it.
fn quad_scene() -> Vec<[Vec3; 3]> {
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    vec![
        [p(0., 0., 0.), p(1., 0., 0.), p(1., 1., 0.)],
        [p(0., 0., 0.), p(1., 1., 0.), p(0., 1., 0.)],
        [p(0., 0., 2.), p(1., 0., 2.), p(0., 1., 2.)],
    ]
}

fn for_each_kernel(tris: &[[Vec3; 3]], f: impl Fn(&Bvh)) {
    for k in [Kernel::Scalar, Kernel::detect()] {
        f(&Bvh::build(tris).with_kernel(k));
    }
}

#[test]
fn exact_hit_reports_t_prim_and_barycentrics() {
    for_each_kernel(&quad_scene(), |b| {
        let h = b.intersect(&ray([0.75, 0.25, 1.0], [0., 0., -1.], 10.)).unwrap();
        assert_eq!(h.prim, 0);
        assert!(near(h.t, 1.0), "{h:?}");
        // p = v0 + u (v1 - v0) + v (v2 - v0) = (u + v, v) = (0.75, 0.25)
        assert!((h.u - 0.5).abs() < 1e-6 && (h.v - 0.25).abs() < 1e-6, "{h:?}");
        // From below, the near surface is the quad; from between, upwards hits prim 2.
        let h = b.intersect(&ray([0.2, 0.2, 1.0], [0., 0., 1.], 10.)).unwrap();
        assert!(h.prim == 2 && near(h.t, 1.0), "{h:?}");
        let h = b.intersect(&ray([0.2, 0.2, -1.0], [0., 0., 2.], 10.)).unwrap();
        assert!(h.prim == 0 && near(h.t, 0.5), "{h:?} non-unit dir scales t");
    });
}

#[test]
fn tmax_is_exclusive_and_limits_hits() {
    for_each_kernel(&quad_scene(), |b| {
        let r = |tmax| ray([0.25, 0.75, 1.0], [0., 0., -1.], tmax);
        assert_eq!(b.intersect(&r(1.0)), None);
        assert!(!b.occluded(&r(1.0)));
        assert!(b.intersect(&r(0.5)).is_none() && !b.occluded(&r(0.5)));
        assert_eq!(b.intersect(&r(1.001)).map(|h| h.prim), Some(1));
        assert!(b.occluded(&r(1.001)));
        assert!(b.intersect(&r(0.0)).is_none() && !b.occluded(&r(0.0)));
        assert!(b.intersect(&r(-1.0)).is_none() && !b.occluded(&r(f32::NAN)));
        assert!(b.occluded(&r(f32::INFINITY)));
    });
}

#[test]
fn parallel_rays_miss() {
    for_each_kernel(&quad_scene(), |b| {
        // In the plane of the quad, and just above it.
        for o in [[-1.0, 0.5, 0.0], [-1.0, 0.3, 1e-3], [-1.0, 0.3, 2.0]] {
            let r = ray(o, [1., 0., 0.], 100.);
            assert_eq!(b.intersect(&r), None, "{o:?}");
            assert!(!b.occluded(&r));
        }
    });
}

#[test]
fn origin_on_a_surface_or_edge() {
    for_each_kernel(&quad_scene(), |b| {
        // Start on the quad's shared diagonal: t = 0 is outside (0, tmax), so going down misses
        // and going up reaches the upper triangle.
        assert_eq!(b.intersect(&ray([0.5, 0.5, 0.], [0., 0., -1.], 10.)), None);
        let h = b.intersect(&ray([0.25, 0.25, 0.], [0., 0., 1.], 10.)).unwrap();
        assert!(h.prim == 2 && near(h.t, 2.0), "{h:?}");
        // Start on an outer edge, and on the upper triangle's vertex, heading down.
        assert!(!b.occluded(&ray([1.0, 0.5, 0.], [0., 0., -1.], 10.)));
        let h = b.intersect(&ray([0., 0., 2.], [0.25, 0.5, -1.], 10.)).unwrap();
        assert!(near(h.t, 2.0), "{h:?}");
        // A ray through the shared diagonal hits one of its two triangles (no crack).
        let h = b.intersect(&ray([0.5, 0.5, 1.], [0., 0., -1.], 10.)).unwrap();
        assert!(h.prim < 2 && near(h.t, 1.0), "{h:?}");
    });
}

/// A closed axis-aligned box, each face an `n` x `n` grid of quads split along a diagonal.
fn tessellated_box(lo: Vec3, hi: Vec3, n: usize) -> Vec<[Vec3; 3]> {
    let mut tris = Vec::new();
    for axis in 0..3 {
        for side in [lo[axis], hi[axis]] {
            let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
            let p = |i: usize, j: usize| {
                let mut v = Vec3::splat(side);
                v[a] = lo[a] + (hi[a] - lo[a]) * i as f32 / n as f32;
                v[b] = lo[b] + (hi[b] - lo[b]) * j as f32 / n as f32;
                v
            };
            for i in 0..n {
                for j in 0..n {
                    tris.push([p(i, j), p(i + 1, j), p(i + 1, j + 1)]);
                    tris.push([p(i, j), p(i + 1, j + 1), p(i, j + 1)]);
                }
            }
        }
    }
    tris
}

#[test]
fn rays_through_shared_edges_and_vertices_never_leak() {
    let (lo, hi) = (Vec3::new(-0.5, 1.0, -0.5), Vec3::new(0.5, 2.0, 0.5));
    let mut tris = tessellated_box(lo, hi, 1);
    tris.extend(tessellated_box(Vec3::splat(-3.0), Vec3::splat(3.0), 6));
    for_each_kernel(&tris, |b| {
        // Towards a light above the box: the ray meets it only on a vertical edge and on the
        // top face's diagonal (x = z), both shared by two triangles.
        let o = Vec3::new(-0.7166617, 0.0, -0.7166617);
        let to = Vec3::new(0.0, 4.0, 0.0) - o;
        assert!(b.occluded(&Ray { origin: o, dir: to, tmax: 0.999 }));
        let h = b.intersect(&Ray { origin: o, dir: to, tmax: 0.999 }).unwrap();
        assert!(h.prim < 12, "{h:?}");
        // From inside the outer box, aim at every grid vertex and edge midpoint of it.
        let mut rng = Rng(5);
        let mut aimed = 0;
        for tri in &tris[12..] {
            for target in [tri[0], (tri[0] + tri[1]) * 0.5, (tri[1] + tri[2]) * 0.5, (tri[0] + tri[2]) * 0.5]
            {
                let origin = (rng.v() - 0.5) * 4.0;
                let r = Ray { origin, dir: target - origin, tmax: 2.0 };
                assert!(b.intersect(&r).is_some() && b.occluded(&r), "leak towards {target}");
                aimed += 1;
            }
        }
        assert_eq!(aimed, 6 * 72 * 4);
    });
}

#[test]
fn empty_bvh_hits_nothing() {
    for_each_kernel(&[], |b| {
        let r = ray([0., 0., 0.], [1., 0., 0.], f32::INFINITY);
        assert_eq!(b.intersect(&r), None);
        assert!(!b.occluded(&r));
    });
}

#[test]
fn degenerate_triangles_are_never_hit() {
    let p = |x: f32, y: f32, z: f32| Vec3::new(x, y, z);
    let mut tris = vec![
        [p(0., 0., 1.), p(0., 0., 1.), p(0., 0., 1.)],  // a point
        [p(-1., 0., 1.), p(0., 0., 1.), p(1., 0., 1.)], // collinear, crossed by the ray
        [p(0., -1., 1.), p(0., 1., 1.), p(0., 1., 1.)], // repeated vertex
        [p(f32::NAN, 0., 1.), p(1., 0., 1.), p(0., 1., 1.)],
    ];
    tris.push([p(-1., -1., 3.), p(1., -1., 3.), p(0., 1., 3.)]);
    for_each_kernel(&tris, |b| {
        let r = ray([0., 0., 0.], [0., 0., 1.], 10.);
        let h = b.intersect(&r).unwrap();
        assert!(h.prim == 4 && near(h.t, 3.0), "{h:?}");
        assert!(!b.occluded(&ray([0., 0., 0.], [0., 0., 1.], 2.9)));
    });
}

#[test]
fn coincident_triangles_build_and_hit() {
    // Identical centroids defeat every SAH plane; the median fallback must still terminate.
    let t = [Vec3::ZERO, Vec3::X, Vec3::Y];
    let mut tris = vec![t; 1000];
    tris.push([Vec3::new(0., 0., -1.), Vec3::new(1., 0., -1.), Vec3::new(0., 1., -1.)]);
    for_each_kernel(&tris, |b| {
        let h = b.intersect(&ray([0.2, 0.2, 1.], [0., 0., -1.], 10.)).unwrap();
        assert!(h.prim < 1000 && near(h.t, 1.0), "{h:?}");
        let h = b.intersect(&ray([0.2, 0.2, -0.5], [0., 0., -1.], 10.)).unwrap();
        assert!(h.prim == 1000 && near(h.t, 0.5), "{h:?}");
    });
}

#[test]
fn build_is_independent_of_thread_count() {
    let tris = soup(&mut Rng(11), 40_000, 0.5);
    let build_in = |threads| {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| Bvh::build(&tris))
    };
    let (a, b) = (build_in(1), build_in(3));
    assert!(a.nodes.len() > 40_000 / 64, "{}", a.nodes.len());
    assert!(a.nodes == b.nodes && a.packs == b.packs);
    let st = a.stats();
    assert_eq!(st.triangles, 40_000);
    assert!(st.packs >= 10_000 && st.children == st.nodes - 1 + count_leaves(&a), "{st:?}");
}

#[test]
fn batch_and_stream_queries_match_single_queries() {
    let mut rng = Rng(21);
    let tris = soup(&mut rng, 3000, 1.0);
    let mut rays: Vec<Ray> = (0..3000).map(|_| random_ray(&mut rng)).collect();
    // Rays with nothing to traverse finish as soon as they enter a stream slot.
    for (i, t) in [(5, 0.0), (6, -1.0), (7, f32::NAN), (2000, 0.0)] {
        rays[i].tmax = t;
    }
    for k in [Kernel::Scalar, Kernel::detect()] {
        let b = Bvh::build(&tris).with_kernel(k);
        let mut hits: Vec<Option<Hit>> = vec![None; rays.len()];
        let mut occ = vec![false; rays.len()];
        b.intersect_batch(&rays, &mut hits);
        b.occluded_batch(&rays, &mut occ);
        let (mut s_hits, mut s_occ) = (vec![None; 100], vec![true; 100]);
        b.intersect_stream(&rays[..100], &mut s_hits);
        b.occluded_stream(&rays[..100], &mut s_occ);
        for (i, r) in rays.iter().enumerate() {
            assert_eq!(hits[i], b.intersect(r), "{k:?} ray {i}");
            assert_eq!(occ[i], b.occluded(r), "{k:?} ray {i}");
            if i < 100 {
                assert_eq!((s_hits[i], s_occ[i]), (hits[i], occ[i]));
            }
        }
        assert!(hits[5].is_none() && !occ[6] && !occ[7] && !occ[2000]);
        assert!(occ.iter().filter(|&&o| o).count() > 300);
    }
}

#[test]
fn skewed_input_stays_within_the_stack_bound() {
    // Geometrically spaced triangles make SAH peel off one at a time, the deepest trees it
    // builds; the depth cap must switch to median splits in time.
    let tris: Vec<[Vec3; 3]> = (0..4000)
        .map(|i| {
            let x = 1.004f32.powi(i);
            [Vec3::new(x, 0., 0.), Vec3::new(x, 1., 0.), Vec3::new(x, 0., 1.)]
        })
        .collect();
    for_each_kernel(&tris, |b| {
        for (i, tri) in tris.iter().enumerate().step_by(97) {
            let x = tri[0].x;
            let h = b.intersect(&ray([x - 1e-3 * x, 0.25, 0.25], [1., 0., 0.], 1e30)).unwrap();
            assert_eq!(h.prim, i as u32);
            // Backwards from just past it: the next one down is hit, and beyond the last none.
            let back = ray([x * 1.001, 0.25, 0.25], [-1., 0., 0.], 1e30);
            assert_eq!(b.intersect(&back).unwrap().prim, i as u32);
        }
        let last = tris[tris.len() - 1][0].x;
        assert!(!b.occluded(&ray([last * 1.01, 0.25, 0.25], [1., 0., 0.], 1e30)));
        let d = depth(b, 0);
        assert!(d > 8 && d * (WIDTH - 1) < STACK, "depth {d}");
    });
}

fn count_leaves(b: &Bvh) -> usize {
    b.nodes.iter().map(|n| n.leaves.count_ones() as usize).sum()
}

fn depth(b: &Bvh, node: u32) -> usize {
    let n = &b.nodes[node as usize];
    let inner = n.child.iter().enumerate().filter(|&(i, &c)| n.leaves & (1 << i) == 0 && c != 0);
    1 + inner.map(|(_, &c)| depth(b, c)).max().unwrap_or(0)
}

#[test]
fn bvh_is_send_and_sync() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<Bvh>();
}
