//! Ray-query throughput of lumel's BVH, and with `--features peers` of the `obvhs` (CWBVH) and
//! `bvh` crates, on the shared workload (see BENCHMARKS.md):
//!
//!     cargo run --release -p lumel-bake --example ray_peers [--features peers] -- \
//!         MESH.obj RAYS.bin THREADS [scalar]
//!
//! Prints one closest and one occluded line per tracer, with the (hits, sum_t) checksum:
//! `lumel` is `bench_rays` (the batch API, as `lumel bench rays` runs it), `lumel-single-ray`
//! calls `intersect`/`occluded` once per ray, like the peers and Embree's `rtcIntersect1`.
//! `REPS=n` repeats each measurement and keeps the best; `NO_PEERS=1` skips the peers.

use std::time::Instant;

use lumel_bake::bench::{bench_rays, build_bvh, read_obj_triangles, read_rays, sci};
use lumel_bake::bench::{Kernel, Ray};
use rayon::prelude::*;

fn main() -> std::io::Result<()> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 3 {
        eprintln!("usage: ray_peers MESH.obj RAYS.bin THREADS [scalar]");
        std::process::exit(2);
    }
    let threads: usize = args[2].parse().expect("THREADS");
    let t = Instant::now();
    let tris = read_obj_triangles(&args[0])?;
    let rays = read_rays(&args[1])?;
    eprintln!("read {} triangles, {} rays in {:.2}s", tris.len(), rays.len(), t.elapsed().as_secs_f64());

    let (mut bvh, build_s) = build_bvh(&tris, threads);
    if args.get(3).is_some_and(|a| a == "scalar") {
        bvh = bvh.with_kernel(Kernel::Scalar);
    }
    println!(
        "lumel: triangles={} rays={} threads={threads} build_s={build_s:.3} kernel={:?} mem_mb={:.1}",
        tris.len(),
        rays.len(),
        bvh.kernel(),
        bvh.memory_bytes() as f64 / 1e6
    );
    println!("lumel: {:?}", bvh.stats());
    // Best of REPS runs: the machine is shared, so the fastest run is the least disturbed.
    let reps: usize = std::env::var("REPS").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let mut r = bench_rays(&bvh, &rays, threads);
    for _ in 1..reps {
        let s = bench_rays(&bvh, &rays, threads);
        r.closest_wall_s = r.closest_wall_s.min(s.closest_wall_s);
        r.closest_mrays_s = r.closest_mrays_s.max(s.closest_mrays_s);
        r.occluded_wall_s = r.occluded_wall_s.min(s.occluded_wall_s);
        r.occluded_mrays_s = r.occluded_mrays_s.max(s.occluded_mrays_s);
    }
    println!("{r}");
    for _ in 0..reps {
        time_queries(
            "lumel-single-ray",
            &rays,
            threads,
            |r| bvh.intersect(r).map(|h| h.t),
            |r| bvh.occluded(r),
        );
    }
    drop(bvh);

    #[cfg(feature = "peers")]
    if std::env::var_os("NO_PEERS").is_none() {
        peers::run(&tris, &rays, threads);
    }
    Ok(())
}

const CHUNK: usize = 1024;

/// Times `closest` then `occluded` over all rays like `bench_rays`, and prints the same lines,
/// plus throughput per CPU second.
pub fn time_queries(
    name: &str,
    rays: &[Ray],
    threads: usize,
    closest: impl Fn(&Ray) -> Option<f32> + Sync,
    occluded: impl Fn(&Ray) -> bool + Sync,
) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
    let mut th = vec![0.0f32; rays.len()];
    let mut hit = vec![false; rays.len()];
    let timed = |f: &mut (dyn FnMut() + Send)| {
        pool.install(|| {
            let (t, c) = (Instant::now(), cpu_s());
            f();
            (t.elapsed().as_secs_f64(), cpu_s() - c)
        })
    };
    let mrays = |s: f64| rays.len() as f64 / s.max(1e-9) / 1e6;
    let (wall, cpu) = timed(&mut || {
        th.par_chunks_mut(CHUNK).zip(hit.par_chunks_mut(CHUNK)).zip(rays.par_chunks(CHUNK)).for_each(
            |((th, h), r)| {
                for i in 0..r.len() {
                    let x = closest(&r[i]);
                    h[i] = x.is_some();
                    th[i] = x.unwrap_or(0.0);
                }
            },
        )
    });
    let hits = hit.iter().filter(|&&h| h).count();
    let sum_t: f64 = th.iter().map(|&t| t as f64).sum();
    println!(
        "{name} closest: wall_s={wall:.3} Mrays_per_s={:.2} per_cpu_s={:.2} hits={hits} sum_t={}",
        mrays(wall),
        mrays(cpu),
        sci(sum_t)
    );
    let (wall, cpu) = timed(&mut || {
        hit.par_chunks_mut(CHUNK).zip(rays.par_chunks(CHUNK)).for_each(|(h, r)| {
            for i in 0..r.len() {
                h[i] = occluded(&r[i]);
            }
        })
    });
    let hits = hit.iter().filter(|&&h| h).count();
    println!(
        "{name} occluded: wall_s={wall:.3} Mrays_per_s={:.2} per_cpu_s={:.2} hits={hits}",
        mrays(wall),
        mrays(cpu)
    );
}

/// CPU seconds used by this process so far (user + system), from /proc on Linux: a steadier
/// measure than wall time while other jobs share the cores.
fn cpu_s() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let f: Vec<&str> = stat.rsplit(')').next().unwrap_or("").split_whitespace().collect();
    let tick = |i: usize| f.get(i).and_then(|s| s.parse::<f64>().ok()).unwrap_or(0.0);
    // Fields 14 and 15 of stat(5), counted here from field 3; clock ticks of 1/100 s.
    (tick(11) + tick(12)) / 100.0
}

#[cfg(feature = "peers")]
mod peers {
    use std::time::Instant;

    use glam::Vec3;
    use lumel_bake::bench::Ray;

    use super::time_queries;

    /// Double-sided Möller–Trumbore with t in (0, tmax), for the `bvh` crate (its own test
    /// culls back faces).
    fn mt(o: Vec3, d: Vec3, tri: &[Vec3; 3], tmax: f32) -> Option<f32> {
        let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
        let p = d.cross(e2);
        let det = e1.dot(p);
        if det == 0.0 {
            return None;
        }
        let inv = 1.0 / det;
        let s = o - tri[0];
        let u = s.dot(p) * inv;
        let q = s.cross(e1);
        let v = d.dot(q) * inv;
        let t = e2.dot(q) * inv;
        (u >= 0.0 && v >= 0.0 && u + v <= 1.0 && t > 0.0 && t < tmax).then_some(t)
    }

    pub fn run(tris: &[[Vec3; 3]], rays: &[Ray], threads: usize) {
        obvhs_cwbvh(tris, rays, threads);
        bvh_crate(tris, rays, threads);
    }

    fn obvhs_cwbvh(tris: &[[Vec3; 3]], rays: &[Ray], threads: usize) {
        use obvhs::{cwbvh::builder::build_cwbvh_from_tris, ray::RayHit, triangle::Triangle};
        let otris: Vec<Triangle> = tris
            .iter()
            .map(|t| Triangle {
                v0: t[0].to_array().into(),
                v1: t[1].to_array().into(),
                v2: t[2].to_array().into(),
            })
            .collect();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let t = Instant::now();
        let (bvh, leaf_tris) = pool.install(|| {
            let bvh =
                build_cwbvh_from_tris(&otris, obvhs::BvhBuildParams::medium_build(), &mut Default::default());
            // Triangles in leaf order, as the crate's own examples do.
            let leaf_tris: Vec<Triangle> = bvh.primitive_indices.iter().map(|&i| otris[i as usize]).collect();
            (bvh, leaf_tris)
        });
        println!("obvhs-cwbvh: build_s={:.3} (medium_build)", t.elapsed().as_secs_f64());
        let oray =
            |r: &Ray| obvhs::ray::Ray::new(r.origin.to_array().into(), r.dir.to_array().into(), 0.0, r.tmax);
        time_queries(
            "obvhs-cwbvh",
            rays,
            threads,
            |r| {
                let mut hit = RayHit::none();
                bvh.ray_traverse(oray(r), &mut hit, |ray, id| leaf_tris[id].intersect(ray)).then_some(hit.t)
            },
            |r| !bvh.ray_traverse_miss(oray(r), |ray, id| leaf_tris[id].intersect(ray)),
        );
    }

    struct Shape {
        tri: [Vec3; 3],
        node: usize,
    }

    impl bvh::aabb::Bounded<f32, 3> for Shape {
        fn aabb(&self) -> bvh::aabb::Aabb<f32, 3> {
            let (lo, hi) = (
                self.tri[0].min(self.tri[1]).min(self.tri[2]),
                self.tri[0].max(self.tri[1]).max(self.tri[2]),
            );
            bvh::aabb::Aabb::with_bounds(
                nalgebra::Point3::new(lo.x, lo.y, lo.z),
                nalgebra::Point3::new(hi.x, hi.y, hi.z),
            )
        }
    }

    impl bvh::bounding_hierarchy::BHShape<f32, 3> for Shape {
        fn set_bh_node_index(&mut self, i: usize) {
            self.node = i;
        }
        fn bh_node_index(&self) -> usize {
            self.node
        }
    }

    fn bvh_crate(tris: &[[Vec3; 3]], rays: &[Ray], threads: usize) {
        use bvh::aabb::Bounded;
        let mut shapes: Vec<Shape> = tris.iter().map(|&tri| Shape { tri, node: 0 }).collect();
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let t = Instant::now();
        let tree = pool.install(|| bvh::bvh::Bvh::build_with_executor(&mut shapes, bvh::bvh::rayon_executor));
        println!("bvh-crate: build_s={:.3}", t.elapsed().as_secs_f64());
        let bray = |r: &Ray| {
            bvh::ray::Ray::new(
                nalgebra::Point3::new(r.origin.x, r.origin.y, r.origin.z),
                nalgebra::Vector3::new(r.dir.x, r.dir.y, r.dir.z),
            )
        };
        time_queries(
            "bvh-crate",
            rays,
            threads,
            |r| {
                let ray = bray(r);
                let mut best: Option<f32> = None;
                // Shapes come nearest box first; stop once a box starts beyond the best hit.
                for s in tree.nearest_traverse_iterator(&ray, &shapes) {
                    let tmax = best.unwrap_or(r.tmax);
                    match ray.intersection_slice_for_aabb(&s.aabb()) {
                        Some((t0, _)) if t0 > tmax => break,
                        _ => {}
                    }
                    if let Some(t) = mt(r.origin, r.dir, &s.tri, tmax) {
                        best = Some(t);
                    }
                }
                best
            },
            |r| {
                let ray = bray(r);
                tree.traverse_iterator(&ray, &shapes).any(|s| mt(r.origin, r.dir, &s.tri, r.tmax).is_some())
            },
        );
    }
}
