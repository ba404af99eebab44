//! Ray-query benchmark (`lumel bench rays`): reads the shared workload files, times closest-hit
//! and occlusion throughput, and prints a checksum comparable with other tracers' (hits, sum_t).

use std::fmt;
use std::io;
use std::path::Path;
use std::time::Instant;

use glam::Vec3;

pub use crate::bvh::{Bvh, Kernel, Ray};

/// Bytes per ray in a ray file: little-endian f32 x 7 (origin, direction, tmax).
pub const RAY_BYTES: usize = 28;

fn invalid(msg: String) -> io::Error {
    io::Error::new(io::ErrorKind::InvalidData, msg)
}

/// Reads a ray file: little-endian f32 x 7 per ray (origin xyz, direction xyz, tmax).
pub fn read_rays(path: impl AsRef<Path>) -> io::Result<Vec<Ray>> {
    let path = path.as_ref();
    let bytes = std::fs::read(path)?;
    parse_rays(&bytes).map_err(|e| invalid(format!("{}: {e}", path.display())))
}

/// [`read_rays`] on bytes in memory.
pub fn parse_rays(bytes: &[u8]) -> Result<Vec<Ray>, String> {
    if !bytes.len().is_multiple_of(RAY_BYTES) {
        return Err(format!("size {} is not a multiple of {RAY_BYTES} bytes (f32 x 7 per ray)", bytes.len()));
    }
    Ok(bytes
        .chunks_exact(RAY_BYTES)
        .map(|c| {
            let f = |i: usize| f32::from_le_bytes(c[4 * i..4 * i + 4].try_into().unwrap());
            Ray { origin: Vec3::new(f(0), f(1), f(2)), dir: Vec3::new(f(3), f(4), f(5)), tmax: f(6) }
        })
        .collect())
}

/// Reads the triangles of an OBJ file: only `v` and `f` lines; polygons are fan-triangulated,
/// indices are 1-based or negative (relative), `v/vt/vn` forms use the vertex index.
pub fn read_obj_triangles(path: impl AsRef<Path>) -> io::Result<Vec<[Vec3; 3]>> {
    let path = path.as_ref();
    let text = std::fs::read(path)?;
    parse_obj_triangles(&text).map_err(|e| invalid(format!("{}: {e}", path.display())))
}

/// [`read_obj_triangles`] on bytes in memory.
pub fn parse_obj_triangles(text: &[u8]) -> Result<Vec<[Vec3; 3]>, String> {
    let mut verts: Vec<Vec3> = Vec::new();
    let mut tris = Vec::new();
    let mut poly: Vec<Vec3> = Vec::new();
    for (n, line) in text.split(|&b| b == b'\n').enumerate() {
        let line = std::str::from_utf8(line).map_err(|_| format!("line {}: not UTF-8", n + 1))?;
        let mut it = line.split_ascii_whitespace();
        match it.next() {
            Some("v") => {
                let mut c = [0.0f32; 3];
                for x in &mut c {
                    *x = it
                        .next()
                        .and_then(|s| s.parse().ok())
                        .ok_or_else(|| format!("line {}: bad vertex", n + 1))?;
                }
                verts.push(Vec3::from(c));
            }
            Some("f") => {
                poly.clear();
                for tok in it {
                    let idx = tok.split('/').next().unwrap_or("");
                    let i: i64 = idx.parse().map_err(|_| format!("line {}: bad index {tok:?}", n + 1))?;
                    let k = if i > 0 { i - 1 } else { verts.len() as i64 + i };
                    if i == 0 || k < 0 || k >= verts.len() as i64 {
                        return Err(format!(
                            "line {}: index {i} out of range ({} vertices so far)",
                            n + 1,
                            verts.len()
                        ));
                    }
                    poly.push(verts[k as usize]);
                }
                if poly.len() < 3 {
                    return Err(format!("line {}: face with fewer than 3 vertices", n + 1));
                }
                for j in 1..poly.len() - 1 {
                    tris.push([poly[0], poly[j], poly[j + 1]]);
                }
            }
            _ => {}
        }
    }
    Ok(tris)
}

/// Throughput and checksum of one `bench_rays` run.
#[derive(Clone, Debug, PartialEq)]
pub struct RayBenchReport {
    /// Rays traced.
    pub rays: usize,
    /// Worker threads.
    pub threads: usize,
    /// Wall time of the closest-hit queries, seconds.
    pub closest_wall_s: f64,
    /// Closest-hit throughput, million rays a second.
    pub closest_mrays_s: f64,
    /// Rays with a closest hit.
    pub hits_closest: u64,
    /// Sum of the closest-hit distances, in ray order (f64).
    pub sum_t: f64,
    /// Wall time of the occlusion queries, seconds.
    pub occluded_wall_s: f64,
    /// Occlusion throughput, million rays a second.
    pub occluded_mrays_s: f64,
    /// Rays found occluded.
    pub hits_occluded: u64,
    /// Set by the caller when it timed the build (see [`build_bvh`]).
    pub build_s: Option<f64>,
}

impl fmt::Display for RayBenchReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "lumel closest: wall_s={:.3} Mrays_per_s={:.2} hits={} sum_t={}",
            self.closest_wall_s,
            self.closest_mrays_s,
            self.hits_closest,
            sci(self.sum_t)
        )?;
        write!(
            f,
            "lumel occluded: wall_s={:.3} Mrays_per_s={:.2} hits={}",
            self.occluded_wall_s, self.occluded_mrays_s, self.hits_occluded
        )
    }
}

/// `x` as C's `%.6e` prints it (`8.346582e+06`), so checksums compare with other tracers'
/// output as text.
pub fn sci(x: f64) -> String {
    let s = format!("{x:.6e}");
    match s.split_once('e') {
        Some((m, e)) => {
            let (sign, digits) = e.strip_prefix('-').map_or(("+", e), |d| ("-", d));
            format!("{m}e{sign}{digits:0>2}")
        }
        None => s,
    }
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(threads.max(1)).build().expect("rayon pool")
}

/// Builds the BVH on a pool of `threads` threads; returns it with the build time in seconds.
pub fn build_bvh(tris: &[[Vec3; 3]], threads: usize) -> (Bvh, f64) {
    pool(threads).install(|| {
        let t = Instant::now();
        let bvh = Bvh::build(tris);
        (bvh, t.elapsed().as_secs_f64())
    })
}

/// Times every ray as a closest-hit query, then as an occlusion query, on a rayon pool of
/// `threads` threads, through the batch API (chunks of rays per task, each chunk streamed).
/// Results go to per-ray arrays inside the timed region, as a tracer's caller would keep
/// them; the checksum is summed afterwards in ray order.
pub fn bench_rays(bvh: &Bvh, rays: &[Ray], threads: usize) -> RayBenchReport {
    let pool = pool(threads);
    let mut hits = vec![None; rays.len()];
    let mut occluded = vec![false; rays.len()];
    let closest_wall_s = pool.install(|| {
        let t = Instant::now();
        bvh.intersect_batch(rays, &mut hits);
        t.elapsed().as_secs_f64()
    });
    let hits_closest = hits.iter().filter(|h| h.is_some()).count() as u64;
    let sum_t = hits.iter().flatten().map(|h| h.t as f64).sum();
    let occluded_wall_s = pool.install(|| {
        let t = Instant::now();
        bvh.occluded_batch(rays, &mut occluded);
        t.elapsed().as_secs_f64()
    });
    let hits_occluded = occluded.iter().filter(|&&h| h).count() as u64;
    let mrays = |s: f64| rays.len() as f64 / s.max(1e-12) / 1e6;
    RayBenchReport {
        rays: rays.len(),
        threads,
        closest_wall_s,
        closest_mrays_s: mrays(closest_wall_s),
        hits_closest,
        sum_t,
        occluded_wall_s,
        occluded_mrays_s: mrays(occluded_wall_s),
        hits_occluded,
        build_s: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rays_round_trip_and_bad_size_is_an_error() {
        let vals = [1.0f32, 2.0, 3.0, 0.0, 0.0, -1.0, 5.5];
        let bytes: Vec<u8> = vals.iter().flat_map(|v| v.to_le_bytes()).collect();
        let rays = parse_rays(&bytes).unwrap();
        assert_eq!(rays.len(), 1);
        assert_eq!(rays[0].origin, Vec3::new(1.0, 2.0, 3.0));
        assert_eq!(rays[0].dir, Vec3::new(0.0, 0.0, -1.0));
        assert_eq!(rays[0].tmax, 5.5);
        let err = parse_rays(&bytes[..27]).unwrap_err();
        assert!(err.contains("not a multiple of 28"), "{err}");
        assert!(parse_rays(&[]).unwrap().is_empty());
    }

    #[test]
    fn obj_fans_polygons_and_resolves_negative_indices() {
        let obj =
            b"# quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\nf -4 -3 -1\n";
        let t = parse_obj_triangles(obj).unwrap();
        assert_eq!(t.len(), 3);
        assert_eq!(t[0], [Vec3::ZERO, Vec3::X, Vec3::new(1., 1., 0.)]);
        assert_eq!(t[1], [Vec3::ZERO, Vec3::new(1., 1., 0.), Vec3::Y]);
        assert_eq!(t[2], [Vec3::ZERO, Vec3::X, Vec3::Y]);
        for bad in [&b"v 0 0 0\nf 1 2 3\n"[..], b"v 0 0 0\nf 0 1 1\n", b"v 0 0\n", b"v 0 0 0\nf 1 1\n"] {
            assert!(parse_obj_triangles(bad).is_err());
        }
    }

    #[test]
    fn sci_matches_c_printf() {
        assert_eq!(sci(8346582.4), "8.346582e+06");
        assert_eq!(sci(0.0), "0.000000e+00");
        assert_eq!(sci(-1.5e-7), "-1.500000e-07");
        assert_eq!(sci(2.5e123), "2.500000e+123");
    }

    #[test]
    fn bench_counts_hits_and_sums_t() {
        let tris = parse_obj_triangles(b"v -1 -1 2\nv 1 -1 2\nv 0 1 2\nf 1 2 3\n").unwrap();
        let (bvh, build_s) = build_bvh(&tris, 2);
        assert!(build_s >= 0.0);
        let up = |tmax| Ray { origin: Vec3::ZERO, dir: Vec3::Z, tmax };
        let rays = vec![up(10.0), up(1.0), up(1e30), up(3.0)];
        let r = bench_rays(&bvh, &rays, 2);
        assert_eq!((r.rays, r.hits_closest, r.hits_occluded), (4, 3, 3));
        assert_eq!(r.sum_t, 6.0);
        let text = r.to_string();
        assert!(text.starts_with("lumel closest: wall_s="), "{text}");
        assert!(text.contains("hits=3 sum_t=6.000000e+00"), "{text}");
        assert!(text.contains("\nlumel occluded: wall_s="), "{text}");
    }
}
