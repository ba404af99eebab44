//! Bounding volume hierarchy over world-space triangles: closest-hit and any-hit queries,
//! plain or filtered (a callback keeps or passes through each hit, for alpha-tested and
//! translucent casters).
//!
//! A binned-SAH build fills 8-wide nodes with SoA child boxes; leaves hold triangles in SoA
//! packs of 4, stored in leaf order and tested with a watertight ray/triangle test.
//! Queries run an AVX2 kernel when the CPU has it and a scalar one on the same data otherwise.
// The stream queries, kernel choice and statistics serve the ray benchmark (`bench`).
#![cfg_attr(not(feature = "bench"), allow(dead_code))]

mod build;
#[cfg(test)]
mod filter_tests;
mod layout;
mod ray;
#[cfg(target_arch = "x86_64")]
mod simd;
#[cfg(test)]
mod tests;
mod traverse;
mod triangle;

use glam::Vec3;
use rayon::prelude::*;

use layout::{Node8, Tri4};
pub use ray::{Hit, Ray};

/// Which implementation of the node and triangle tests a query runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kernel {
    /// Portable code, any CPU.
    Scalar,
    /// x86_64 AVX2 + FMA, chosen at build time when the CPU reports both.
    Avx2,
}

impl Kernel {
    /// The fastest kernel this CPU runs.
    pub fn detect() -> Kernel {
        #[cfg(target_arch = "x86_64")]
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            return Kernel::Avx2;
        }
        Kernel::Scalar
    }
}

/// An immutable BVH; `Send + Sync`, so one tree serves every worker thread.
pub struct Bvh {
    nodes: Vec<Node8>,
    packs: Vec<Tri4>,
    kernel: Kernel,
}

impl Bvh {
    /// Builds over `tris` (parallel on the current rayon pool; the tree does not depend on the
    /// thread count). Hits report indices into `tris`. Degenerate triangles are never hit.
    pub fn build(tris: &[[Vec3; 3]]) -> Self {
        let b = build::build(tris);
        Self { nodes: b.nodes, packs: b.packs, kernel: Kernel::detect() }
    }

    /// The kernel queries run.
    pub fn kernel(&self) -> Kernel {
        self.kernel
    }

    /// Forces a kernel (tests, comparisons). Falls back to `Scalar` if the CPU lacks `k`.
    pub fn with_kernel(mut self, k: Kernel) -> Self {
        self.kernel = if k == Kernel::Avx2 && Kernel::detect() != Kernel::Avx2 { Kernel::Scalar } else { k };
        self
    }

    /// Closest hit with `t` in `(0, tmax)`.
    pub fn intersect(&self, ray: &Ray) -> Option<Hit> {
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: `Avx2` is only set when the CPU reports AVX2 and FMA.
            Kernel::Avx2 => unsafe { simd::closest(&self.nodes, &self.packs, ray) },
            _ => traverse::closest::<traverse::Scalar>(&self.nodes, &self.packs, ray),
        }
    }

    /// Whether anything is hit with `t` in `(0, tmax)`; stops at the first hit found.
    pub fn occluded(&self, ray: &Ray) -> bool {
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `intersect`.
            Kernel::Avx2 => unsafe { simd::any(&self.nodes, &self.packs, ray) },
            _ => traverse::any::<traverse::Scalar>(&self.nodes, &self.packs, ray),
        }
    }

    /// Closest hit with `t` in `(0, tmax)` that `accept` keeps; hits it rejects are passed
    /// through (alpha-tested cutouts). `accept` sees only real hits, each triangle at most once
    /// per query, not in distance order, and may see hits farther than the one returned; it
    /// should be a pure test. With `|_| true` the result is `intersect`'s.
    pub fn intersect_filtered(&self, ray: &Ray, accept: impl FnMut(&Hit) -> bool) -> Option<Hit> {
        let mut f = traverse::Accept(accept);
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `intersect`.
            Kernel::Avx2 => unsafe { simd::closest_filtered(&self.nodes, &self.packs, ray, &mut f) },
            _ => traverse::closest_filtered::<traverse::Scalar, _>(&self.nodes, &self.packs, ray, &mut f),
        }
    }

    /// Whether any hit with `t` in `(0, tmax)` is one `accept` keeps; stops at the first.
    /// `accept` sees each triangle the ray hits at most once, in no set order, until it keeps
    /// one, so it may gather along the way (a product of transmittances, say).
    pub fn occluded_filtered(&self, ray: &Ray, accept: impl FnMut(&Hit) -> bool) -> bool {
        let mut f = traverse::Accept(accept);
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `intersect`.
            Kernel::Avx2 => unsafe { simd::any_filtered(&self.nodes, &self.packs, ray, &mut f) },
            _ => traverse::any_filtered::<traverse::Scalar, _>(&self.nodes, &self.packs, ray, &mut f),
        }
    }

    /// `intersect` for each ray, on the calling thread. Several rays are traversed in turn so
    /// that their memory accesses overlap: faster than one `intersect` after another, with
    /// the same results.
    pub fn intersect_stream(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), out.len(), "one output per ray");
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `intersect`.
            Kernel::Avx2 => unsafe { simd::closest_stream(&self.nodes, &self.packs, rays, out) },
            _ => traverse::closest_stream::<traverse::Scalar>(&self.nodes, &self.packs, rays, out),
        }
    }

    /// `occluded` for each ray, on the calling thread (see [`Bvh::intersect_stream`]).
    pub fn occluded_stream(&self, rays: &[Ray], out: &mut [bool]) {
        assert_eq!(rays.len(), out.len(), "one output per ray");
        match self.kernel {
            #[cfg(target_arch = "x86_64")]
            // SAFETY: as in `intersect`.
            Kernel::Avx2 => unsafe { simd::any_stream(&self.nodes, &self.packs, rays, out) },
            _ => traverse::any_stream::<traverse::Scalar>(&self.nodes, &self.packs, rays, out),
        }
    }

    /// `intersect` for each ray, in parallel on the current rayon pool.
    pub fn intersect_batch(&self, rays: &[Ray], out: &mut [Option<Hit>]) {
        assert_eq!(rays.len(), out.len(), "one output per ray");
        out.par_chunks_mut(BATCH_CHUNK)
            .zip(rays.par_chunks(BATCH_CHUNK))
            .for_each(|(o, r)| self.intersect_stream(r, o));
    }

    /// `occluded` for each ray, in parallel on the current rayon pool.
    pub fn occluded_batch(&self, rays: &[Ray], out: &mut [bool]) {
        assert_eq!(rays.len(), out.len(), "one output per ray");
        out.par_chunks_mut(BATCH_CHUNK)
            .zip(rays.par_chunks(BATCH_CHUNK))
            .for_each(|(o, r)| self.occluded_stream(r, o));
    }

    /// Bytes held by nodes and triangle packs.
    pub fn memory_bytes(&self) -> usize {
        self.nodes.len() * size_of::<Node8>() + self.packs.len() * size_of::<Tri4>()
    }

    /// Shape of the tree, for tuning and reports.
    pub fn stats(&self) -> BvhStats {
        BvhStats {
            nodes: self.nodes.len(),
            // Unused lanes have an inverted box: minimum +inf.
            children: self.nodes.iter().map(|n| n.bounds[0].iter().filter(|&&x| x <= f32::MAX).count()).sum(),
            packs: self.packs.len(),
            triangles: self.packs.iter().map(|p| p.prim.iter().filter(|&&i| i != u32::MAX).count()).sum(),
        }
    }
}

/// Counts describing a built [`Bvh`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BvhStats {
    pub nodes: usize,
    /// Used child slots over all nodes (at most 8 per node).
    pub children: usize,
    /// Triangle packs of 4.
    pub packs: usize,
    pub triangles: usize,
}

/// Rays per parallel work item: large enough to amortise scheduling, small enough to balance.
const BATCH_CHUNK: usize = 1024;
