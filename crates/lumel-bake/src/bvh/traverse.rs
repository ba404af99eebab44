//! Stack traversal of the 8-wide tree, generic over the node and triangle kernels so the
//! scalar and AVX2 paths share one loop (monomorphised and inlined into each entry point).
//!
//! A traversal is a resumable state machine: `step` visits one node or leaf, picks what comes
//! next and prefetches it. A single query steps one state to the end; a stream steps several
//! rays in turn, so each ray's next cache miss is in flight while the others work. The rays
//! are independent, so every ray gets exactly the result of a single query.
//!
//! A `Filter` may pass through hits (alpha cut-outs); the plain queries use `All`, whose
//! checks fold away, so they compile to the same code as before filters existed.

use std::mem::MaybeUninit;

use super::layout::{leaf_range, Node8, Tri4, LEAF_BIT, STACK, WIDTH};
use super::triangle::{node_scalar, tri4_any_scalar, tri4_closest_scalar, tri4_hits_scalar, Lanes, PreRay};
use super::{Hit, Ray};

pub(crate) trait Kernel {
    /// Bit `i` set when child `i` is entered within `(0, tmax]`; `dist[i]` its entry distance.
    fn node(n: &Node8, r: &PreRay, tmax: f32, dist: &mut [f32; WIDTH]) -> u32;
    /// Nearest hit of a pack in `(0, tmax)`: `(t, lane, u, v)`.
    fn tri4_closest(p: &Tri4, r: &PreRay, tmax: f32) -> Option<(f32, usize, f32, f32)>;
    /// Any hit of a pack in `(0, tmax)`.
    fn tri4_any(p: &Tri4, r: &PreRay, tmax: f32) -> bool;
    /// All hits of a pack in `(0, tmax)`, for filtered queries.
    fn tri4_hits(p: &Tri4, r: &PreRay, tmax: f32) -> Lanes;
    /// Starts loading a child that will be visited later (a no-op where unsupported).
    #[inline(always)]
    fn prefetch(_nodes: &[Node8], _packs: &[Tri4], _child: u32) {}
}

pub(crate) struct Scalar;

impl Kernel for Scalar {
    #[inline(always)]
    fn node(n: &Node8, r: &PreRay, tmax: f32, dist: &mut [f32; WIDTH]) -> u32 {
        node_scalar(n, r, tmax, dist)
    }
    #[inline(always)]
    fn tri4_closest(p: &Tri4, r: &PreRay, tmax: f32) -> Option<(f32, usize, f32, f32)> {
        tri4_closest_scalar(p, r, tmax)
    }
    #[inline(always)]
    fn tri4_any(p: &Tri4, r: &PreRay, tmax: f32) -> bool {
        tri4_any_scalar(p, r, tmax)
    }
    #[inline(always)]
    fn tri4_hits(p: &Tri4, r: &PreRay, tmax: f32) -> Lanes {
        tri4_hits_scalar(p, r, tmax)
    }
}

/// Which triangle hits a query keeps. `ON` is a constant, so the unfiltered traversal
/// (`All`) compiles to exactly the code it had before filters existed.
pub(crate) trait Filter {
    const ON: bool;
    /// True to keep the hit; false passes through it and traversal goes on.
    fn accept(&mut self, h: &Hit) -> bool;
}

/// Keeps every hit: the plain queries.
pub(crate) struct All;

impl Filter for All {
    const ON: bool = false;
    #[inline(always)]
    fn accept(&mut self, _: &Hit) -> bool {
        true
    }
}

/// Keeps the hits a closure accepts.
pub(crate) struct Accept<F>(pub F);

impl<F: FnMut(&Hit) -> bool> Filter for Accept<F> {
    const ON: bool = true;
    #[inline(always)]
    fn accept(&mut self, h: &Hit) -> bool {
        (self.0)(h)
    }
}

/// Rays a stream keeps in flight: enough to cover a memory miss with other rays' work, few
/// enough that their top-of-stack data stays in L1.
const IN_FLIGHT: usize = 8;

/// Closest-hit traversal of one ray.
pub(crate) struct Closest {
    r: PreRay,
    tmax: f32,
    hit: Option<Hit>,
    cur: u32,
    sp: usize,
    // Uninitialised: zeroing 4 KiB per ray would cost as much as a node visit.
    stack: [MaybeUninit<(u32, f32)>; STACK],
}

impl Closest {
    #[inline(always)]
    fn new() -> Self {
        Closest {
            r: PreRay::new(&Ray { origin: glam::Vec3::ZERO, dir: glam::Vec3::ONE, tmax: 0.0 }),
            tmax: 0.0,
            hit: None,
            cur: 0,
            sp: 0,
            stack: [const { MaybeUninit::uninit() }; STACK],
        }
    }

    /// Starts `ray` from the root; false when there is nothing to traverse.
    #[inline(always)]
    fn start(&mut self, nodes: &[Node8], ray: &Ray) -> bool {
        self.hit = None;
        if nodes.is_empty() || ray.tmax.is_nan() || ray.tmax <= 0.0 {
            return false;
        }
        self.r = PreRay::new(ray);
        self.tmax = ray.tmax;
        self.cur = 0;
        self.sp = 0;
        true
    }

    #[inline(always)]
    fn push(&mut self, c: u32, d: f32) {
        self.stack[self.sp] = MaybeUninit::new((c, d));
        self.sp += 1;
    }

    /// Visits `cur`; returns false once the traversal is over.
    #[inline(always)]
    fn step<K: Kernel, F: Filter, const STREAM: bool>(
        &mut self,
        nodes: &[Node8],
        packs: &[Tri4],
        filter: &mut F,
    ) -> bool {
        let cur = self.cur;
        if cur & LEAF_BIT == 0 {
            let n = &nodes[cur as usize];
            let mut dist = [0.0f32; WIDTH];
            let mut mask = K::node(n, &self.r, self.tmax, &mut dist);
            if mask != 0 {
                let a = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    return self.go::<K, STREAM>(nodes, packs, n.child[a]);
                }
                let b = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if mask == 0 {
                    let (near, far) = if dist[a] <= dist[b] { (a, b) } else { (b, a) };
                    K::prefetch(nodes, packs, n.child[far]);
                    self.push(n.child[far], dist[far]);
                    return self.go::<K, STREAM>(nodes, packs, n.child[near]);
                }
                // Three or more: push all, then insertion-sort the new entries so the nearest
                // ends on top (far to near going up).
                let base = self.sp;
                self.push(n.child[a], dist[a]);
                self.push(n.child[b], dist[b]);
                while mask != 0 {
                    let c = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    self.push(n.child[c], dist[c]);
                }
                for i in base + 1..self.sp {
                    // SAFETY: base..sp were written just above.
                    let e = unsafe { self.stack[i].assume_init() };
                    K::prefetch(nodes, packs, e.0);
                    let mut j = i;
                    while j > base && unsafe { self.stack[j - 1].assume_init().1 } < e.1 {
                        self.stack[j] = self.stack[j - 1];
                        j -= 1;
                    }
                    self.stack[j] = MaybeUninit::new(e);
                }
                self.sp -= 1;
                // SAFETY: written above.
                let next = unsafe { self.stack[self.sp].assume_init().0 };
                return self.go::<K, STREAM>(nodes, packs, next);
            }
        } else {
            let (first, count) = leaf_range(cur);
            for p in &packs[first..first + count] {
                if F::ON {
                    self.filtered_pack::<K, F>(p, filter);
                } else if let Some((t, lane, u, v)) = K::tri4_closest(p, &self.r, self.tmax) {
                    self.tmax = t;
                    self.hit = Some(Hit { t, prim: p.prim[lane], u, v });
                }
            }
        }
        loop {
            if self.sp == 0 {
                return false;
            }
            self.sp -= 1;
            // SAFETY: every slot below `sp` was written before `sp` moved past it.
            let (c, d) = unsafe { self.stack[self.sp].assume_init() };
            // Entries found before a closer hit may now lie beyond it.
            if d <= self.tmax {
                return self.go::<K, STREAM>(nodes, packs, c);
            }
        }
    }

    /// Offers a pack's hits to the filter nearest first (lowest lane on ties, as the plain
    /// test picks); the first one kept is the pack's closest.
    #[inline(always)]
    fn filtered_pack<K: Kernel, F: Filter>(&mut self, p: &Tri4, filter: &mut F) {
        let l = K::tri4_hits(p, &self.r, self.tmax);
        let mut mask = l.mask;
        while mask != 0 {
            let mut i = mask.trailing_zeros() as usize;
            let mut m = mask & (mask - 1);
            while m != 0 {
                let j = m.trailing_zeros() as usize;
                m &= m - 1;
                if l.t[j] < l.t[i] {
                    i = j;
                }
            }
            mask &= !(1 << i);
            let h = Hit { t: l.t[i], prim: p.prim[i], u: l.u[i], v: l.v[i] };
            if filter.accept(&h) {
                self.tmax = h.t;
                self.hit = Some(h);
                return;
            }
        }
    }

    #[inline(always)]
    fn go<K: Kernel, const STREAM: bool>(&mut self, nodes: &[Node8], packs: &[Tri4], next: u32) -> bool {
        self.cur = next;
        // A single query visits `next` right away; a stream steps other rays first.
        if STREAM {
            K::prefetch(nodes, packs, next);
        }
        true
    }
}

/// Any-hit traversal of one ray. Hit leaves go on top of the stack, so they are tested before
/// any deeper (colder) node: a hit there ends the query.
pub(crate) struct Any {
    r: PreRay,
    tmax: f32,
    hit: bool,
    cur: u32,
    sp: usize,
    stack: [MaybeUninit<u32>; STACK],
}

impl Any {
    #[inline(always)]
    fn new() -> Self {
        Any {
            r: PreRay::new(&Ray { origin: glam::Vec3::ZERO, dir: glam::Vec3::ONE, tmax: 0.0 }),
            tmax: 0.0,
            hit: false,
            cur: 0,
            sp: 0,
            stack: [const { MaybeUninit::uninit() }; STACK],
        }
    }

    #[inline(always)]
    fn start(&mut self, nodes: &[Node8], ray: &Ray) -> bool {
        self.hit = false;
        if nodes.is_empty() || ray.tmax.is_nan() || ray.tmax <= 0.0 {
            return false;
        }
        self.r = PreRay::new(ray);
        self.tmax = ray.tmax;
        self.cur = 0;
        self.sp = 0;
        true
    }

    #[inline(always)]
    fn step<K: Kernel, F: Filter, const STREAM: bool>(
        &mut self,
        nodes: &[Node8],
        packs: &[Tri4],
        filter: &mut F,
    ) -> bool {
        let cur = self.cur;
        if cur & LEAF_BIT == 0 {
            let n = &nodes[cur as usize];
            let mut dist = [0.0f32; WIDTH];
            let mask = K::node(n, &self.r, self.tmax, &mut dist);
            // Inner children below leaves; within each group the lowest lane pops first.
            for group in [mask & !n.leaves, mask & n.leaves] {
                let mut m = group;
                while m != 0 {
                    let lane = 31 - m.leading_zeros();
                    m &= !(1 << lane);
                    let c = n.child[lane as usize];
                    // A single query tests leaves in its very next steps, too soon for a
                    // prefetch to pay; in a stream, other rays' steps come in between.
                    if STREAM || c & LEAF_BIT == 0 {
                        K::prefetch(nodes, packs, c);
                    }
                    self.stack[self.sp] = MaybeUninit::new(c);
                    self.sp += 1;
                }
            }
        } else {
            let (first, count) = leaf_range(cur);
            // A plain loop: iterator adapters may stay out of line, and then so would the
            // kernel's intrinsics (they inline only into `target_feature` code).
            for p in &packs[first..first + count] {
                if F::ON {
                    let l = K::tri4_hits(p, &self.r, self.tmax);
                    let mut m = l.mask;
                    while m != 0 {
                        let i = m.trailing_zeros() as usize;
                        m &= m - 1;
                        if filter.accept(&Hit { t: l.t[i], prim: p.prim[i], u: l.u[i], v: l.v[i] }) {
                            self.hit = true;
                            return false;
                        }
                    }
                } else if K::tri4_any(p, &self.r, self.tmax) {
                    self.hit = true;
                    return false;
                }
            }
        }
        if self.sp == 0 {
            return false;
        }
        self.sp -= 1;
        // SAFETY: every slot below `sp` was written before `sp` moved past it.
        self.cur = unsafe { self.stack[self.sp].assume_init() };
        true
    }
}

#[inline(always)]
pub(crate) fn closest<K: Kernel>(nodes: &[Node8], packs: &[Tri4], ray: &Ray) -> Option<Hit> {
    let mut s = Closest::new();
    if s.start(nodes, ray) {
        while s.step::<K, All, false>(nodes, packs, &mut All) {}
    }
    s.hit
}

/// Closest hit that `filter` keeps.
#[inline(always)]
pub(crate) fn closest_filtered<K: Kernel, F: Filter>(
    nodes: &[Node8],
    packs: &[Tri4],
    ray: &Ray,
    filter: &mut F,
) -> Option<Hit> {
    let mut s = Closest::new();
    if s.start(nodes, ray) {
        while s.step::<K, F, false>(nodes, packs, filter) {}
    }
    s.hit
}

#[inline(always)]
pub(crate) fn any<K: Kernel>(nodes: &[Node8], packs: &[Tri4], ray: &Ray) -> bool {
    let mut s = Any::new();
    if s.start(nodes, ray) {
        while s.step::<K, All, false>(nodes, packs, &mut All) {}
    }
    s.hit
}

/// Whether any hit is one `filter` keeps; stops at the first such hit.
#[inline(always)]
pub(crate) fn any_filtered<K: Kernel, F: Filter>(
    nodes: &[Node8],
    packs: &[Tri4],
    ray: &Ray,
    filter: &mut F,
) -> bool {
    let mut s = Any::new();
    if s.start(nodes, ray) {
        while s.step::<K, F, false>(nodes, packs, filter) {}
    }
    s.hit
}

/// Runs `IN_FLIGHT` traversals round-robin over `rays`, refilling a slot as soon as its ray
/// finishes; `done(i, state)` receives each finished ray.
macro_rules! stream {
    ($state:ident, $nodes:expr, $packs:expr, $rays:expr, $done:expr) => {{
        let (nodes, packs, rays) = ($nodes, $packs, $rays);
        let mut slots: [($state, usize, bool); IN_FLIGHT] =
            std::array::from_fn(|_| ($state::new(), 0, false));
        let mut next = 0;
        let mut live = 0;
        loop {
            for slot in slots.iter_mut() {
                if !slot.2 {
                    // Start the next ray; those with nothing to traverse finish at once.
                    while next < rays.len() {
                        let i = next;
                        next += 1;
                        if slot.0.start(nodes, &rays[i]) {
                            (slot.1, slot.2) = (i, true);
                            live += 1;
                            break;
                        }
                        $done(i, &slot.0);
                    }
                    continue;
                }
                if !slot.0.step::<K, All, true>(nodes, packs, &mut All) {
                    slot.2 = false;
                    live -= 1;
                    $done(slot.1, &slot.0);
                }
            }
            if live == 0 && next >= rays.len() {
                break;
            }
        }
    }};
}

#[inline(always)]
pub(crate) fn closest_stream<K: Kernel>(
    nodes: &[Node8],
    packs: &[Tri4],
    rays: &[Ray],
    out: &mut [Option<Hit>],
) {
    stream!(Closest, nodes, packs, rays, |i: usize, s: &Closest| out[i] = s.hit);
}

#[inline(always)]
pub(crate) fn any_stream<K: Kernel>(nodes: &[Node8], packs: &[Tri4], rays: &[Ray], out: &mut [bool]) {
    stream!(Any, nodes, packs, rays, |i: usize, s: &Any| out[i] = s.hit);
}
