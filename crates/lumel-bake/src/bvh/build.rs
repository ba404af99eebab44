//! Binned-SAH build of 8-wide nodes, with leaf-ordered triangle packs.
//!
//! Each node is filled the way Embree's wide builders do it: start from one SAH split, then keep
//! splitting the child with the largest surface area until 8 children; SAH decides leaf or node
//! only when a child is itself built. Full nodes make the tree shallow, and a node test costs
//! the same whatever its fill.
//!
//! Every decision depends only on the input, so the tree is the same for any thread count:
//! rayon only runs independent subtrees side by side.

use glam::Vec3;
use rayon::prelude::*;

use super::layout::{leaf_ref, Node8, Tri4, LEAF_BIT, MAX_LEAF_PACKS, PACK, STACK, WIDTH};

const BINS: usize = 32;
/// Leaves hold at most this many triangles (two packs).
pub(crate) const MAX_LEAF_TRIS: usize = 2 * PACK;
/// SAH splits stop at this depth; median splits below it bound the depth by
/// `DEPTH_LIMIT + log2(n)`, which keeps the traversal stack within `STACK`.
const DEPTH_LIMIT: u32 = 40;
/// Subtrees smaller than this are built on the current thread.
const PAR_MIN: usize = 4096;
/// SAH costs: one node visit against one pack test.
const C_TRAV: f32 = 1.0;
const C_ISECT: f32 = 1.0;

const _: () = assert!((DEPTH_LIMIT as usize + 33) * (WIDTH - 1) < STACK);
const _: () = assert!(MAX_LEAF_TRIS.div_ceil(PACK) <= MAX_LEAF_PACKS);

#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    pub min: Vec3,
    pub max: Vec3,
}

impl Aabb {
    pub const EMPTY: Aabb = Aabb { min: Vec3::splat(f32::INFINITY), max: Vec3::splat(f32::NEG_INFINITY) };

    #[inline]
    fn grow(&mut self, o: &Aabb) {
        self.min = self.min.min(o.min);
        self.max = self.max.max(o.max);
    }

    #[inline]
    fn grow_point(&mut self, p: Vec3) {
        self.min = self.min.min(p);
        self.max = self.max.max(p);
    }

    /// Half the surface area; empty boxes give 0.
    #[inline]
    fn half_area(&self) -> f32 {
        let d = (self.max - self.min).max(Vec3::ZERO);
        d.x * d.y + d.y * d.z + d.z * d.x
    }
}

#[derive(Clone, Copy)]
struct PrimRef {
    b: Aabb,
    id: u32,
}

impl PrimRef {
    #[inline]
    fn centroid(&self) -> Vec3 {
        (self.b.min + self.b.max) * 0.5
    }
}

enum BNode {
    Leaf { start: u32, len: u32 },
    Inner(Vec<(Aabb, BNode)>),
}

#[inline]
fn packs(n: usize) -> f32 {
    n.div_ceil(PACK) as f32
}

/// The flattened result: 8-wide nodes (root at 0) and triangle packs in leaf order.
pub(crate) struct Built {
    pub nodes: Vec<Node8>,
    pub packs: Vec<Tri4>,
}

pub(crate) fn build(tris: &[[Vec3; 3]]) -> Built {
    if tris.is_empty() {
        return Built { nodes: Vec::new(), packs: Vec::new() };
    }
    assert!(tris.len() < u32::MAX as usize, "too many triangles");
    let mut refs: Vec<PrimRef> = tris
        .iter()
        .enumerate()
        .map(|(i, t)| {
            let mut b = Aabb::EMPTY;
            for &p in t {
                b.grow_point(p);
            }
            PrimRef { b, id: i as u32 }
        })
        .collect();
    let mut bounds = Aabb::EMPTY;
    for r in &refs {
        bounds.grow(&r.b);
    }
    let root = build_rec(&mut refs, 0, &bounds, 0);
    let order: Vec<u32> = refs.iter().map(|r| r.id).collect();
    drop(refs);

    let mut out = Built {
        nodes: Vec::with_capacity(tris.len() / 16 + 1),
        packs: Vec::with_capacity(tris.len() / 3 + 1),
    };
    match &root {
        // A single leaf still gets a root node, so traversal always starts at node 0.
        BNode::Leaf { .. } => {
            out.nodes.push(Node8::EMPTY);
            let r = emit(&root, tris, &order, &mut out);
            set_lane(&mut out.nodes[0], 0, &bounds, r);
        }
        BNode::Inner(_) => {
            emit(&root, tris, &order, &mut out);
        }
    }
    out
}

/// A range of `refs` that is to become one child: `(start, len, bounds)`.
type Range = (usize, usize, Aabb);

fn build_rec(refs: &mut [PrimRef], offset: u32, b: &Aabb, depth: u32) -> BNode {
    let n = refs.len();
    let leaf = BNode::Leaf { start: offset, len: n as u32 };
    if n <= 1 {
        return leaf;
    }
    let split = if depth < DEPTH_LIMIT { find_split(refs) } else { None };
    match &split {
        Some(s) => {
            let leaf_cost = C_ISECT * packs(n) * b.half_area();
            let split_cost = C_TRAV * b.half_area() + C_ISECT * s.cost;
            if n <= MAX_LEAF_TRIS && leaf_cost <= split_cost {
                return leaf;
            }
        }
        None if n <= MAX_LEAF_TRIS => return leaf,
        None => {}
    }
    let mut kids: Vec<Range> = Vec::with_capacity(WIDTH);
    kids.extend(split_range(refs, 0, split));
    while kids.len() < WIDTH {
        // Children of one pack or less gain nothing from another split.
        let widest = kids
            .iter()
            .enumerate()
            .filter(|(_, k)| k.1 > PACK)
            .max_by(|a, b| a.1 .2.half_area().total_cmp(&b.1 .2.half_area()))
            .map(|(i, _)| i);
        let Some(i) = widest else { break };
        let (start, len, _) = kids[i];
        let r = &mut refs[start..start + len];
        let s = if depth < DEPTH_LIMIT { find_split(r) } else { None };
        let [l, rr] = split_range(r, start, s);
        kids[i] = l;
        kids.push(rr);
    }
    // Ranges are disjoint; hand each child its own slice, in order.
    kids.sort_by_key(|k| k.0);
    let mut slices = Vec::with_capacity(kids.len());
    let mut rest = refs;
    let mut at = 0;
    for k in &kids {
        let (_, tail) = rest.split_at_mut(k.0 - at);
        let (mine, tail) = tail.split_at_mut(k.1);
        slices.push((mine, k.0, k.2));
        rest = tail;
        at = k.0 + k.1;
    }
    let build = |(r, start, kb): (&mut [PrimRef], usize, Aabb)| {
        let node = build_rec(r, offset + start as u32, &kb, depth + 1);
        (kb, node)
    };
    let mut children: Vec<(Aabb, BNode)> = if n >= PAR_MIN {
        slices.into_par_iter().map(build).collect()
    } else {
        slices.into_iter().map(build).collect()
    };
    // Largest boxes in the lowest lanes: any-hit queries visit lanes in order, and a large box
    // is the likeliest to hold an occluder. Closest-hit queries sort by distance instead.
    children.sort_by(|a, b| b.0.half_area().total_cmp(&a.0.half_area()));
    BNode::Inner(children)
}

/// Splits `refs` (which start at `start` in the parent's range) by `s`, or by count when SAH
/// found no plane.
fn split_range(refs: &mut [PrimRef], start: usize, s: Option<Split>) -> [Range; 2] {
    let (mid, lb, rb) = match s {
        Some(s) => (partition(refs, |r| s.side_left(r.centroid())), s.lb, s.rb),
        None => median_split(refs),
    };
    [(start, mid, lb), (start + mid, refs.len() - mid, rb)]
}

struct Split {
    axis: usize,
    /// Centroids in bins `< bin` go left.
    bin: usize,
    cmin: f32,
    scale: f32,
    /// `area(left) * packs(left) + area(right) * packs(right)`.
    cost: f32,
    lb: Aabb,
    rb: Aabb,
}

impl Split {
    #[inline]
    fn side_left(&self, c: Vec3) -> bool {
        bin_of(c[self.axis], self.cmin, self.scale) < self.bin
    }
}

#[inline]
fn bin_of(c: f32, cmin: f32, scale: f32) -> usize {
    // NaN maps to bin 0; the same formula runs when binning and when partitioning.
    (((c - cmin) * scale) as usize).min(BINS - 1)
}

fn find_split(refs: &[PrimRef]) -> Option<Split> {
    let mut cb = Aabb::EMPTY;
    for r in refs {
        cb.grow_point(r.centroid());
    }
    let mut best: Option<Split> = None;
    for axis in 0..3 {
        let (cmin, ext) = (cb.min[axis], cb.max[axis] - cb.min[axis]);
        // NaN, infinite or zero extent: no plane separates the centroids.
        if !ext.is_finite() || ext <= 0.0 {
            continue;
        }
        let scale = BINS as f32 / ext;
        let mut bins = [(Aabb::EMPTY, 0usize); BINS];
        for r in refs {
            let k = bin_of(r.centroid()[axis], cmin, scale);
            bins[k].0.grow(&r.b);
            bins[k].1 += 1;
        }
        // Right-to-left sweep: cost of the right side of each split plane.
        let mut right = [(Aabb::EMPTY, 0usize, 0.0f32); BINS];
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for k in (1..BINS).rev() {
            acc.grow(&bins[k].0);
            cnt += bins[k].1;
            right[k] = (acc, cnt, acc.half_area() * packs(cnt));
        }
        let (mut acc, mut cnt) = (Aabb::EMPTY, 0);
        for k in 1..BINS {
            acc.grow(&bins[k - 1].0);
            cnt += bins[k - 1].1;
            let (rb, rn, rcost) = right[k];
            if cnt == 0 || rn == 0 {
                continue;
            }
            let cost = acc.half_area() * packs(cnt) + rcost;
            if best.as_ref().is_none_or(|b| cost < b.cost) {
                best = Some(Split { axis, bin: k, cmin, scale, cost, lb: acc, rb });
            }
        }
    }
    best
}

/// Hoare-style in-place partition; returns the count of `left` items, now at the front.
fn partition(refs: &mut [PrimRef], left: impl Fn(&PrimRef) -> bool) -> usize {
    let (mut i, mut j) = (0, refs.len());
    loop {
        while i < j && left(&refs[i]) {
            i += 1;
        }
        while i < j && !left(&refs[j - 1]) {
            j -= 1;
        }
        if i >= j {
            return i;
        }
        refs.swap(i, j - 1);
        i += 1;
        j -= 1;
    }
}

/// Halves by count along the widest centroid axis: the fallback when SAH finds no split.
fn median_split(refs: &mut [PrimRef]) -> (usize, Aabb, Aabb) {
    let mut cb = Aabb::EMPTY;
    for r in refs.iter() {
        cb.grow_point(r.centroid());
    }
    let d = cb.max - cb.min;
    let axis = if d.x >= d.y && d.x >= d.z {
        0
    } else if d.y >= d.z {
        1
    } else {
        2
    };
    let mid = refs.len() / 2;
    refs.select_nth_unstable_by(mid, |a, b| {
        a.centroid()[axis].total_cmp(&b.centroid()[axis]).then(a.id.cmp(&b.id))
    });
    let (mut lb, mut rb) = (Aabb::EMPTY, Aabb::EMPTY);
    refs[..mid].iter().for_each(|r| lb.grow(&r.b));
    refs[mid..].iter().for_each(|r| rb.grow(&r.b));
    (mid, lb, rb)
}

fn set_lane(node: &mut Node8, lane: usize, b: &Aabb, r: u32) {
    for a in 0..3 {
        node.bounds[a][lane] = b.min[a];
        node.bounds[3 + a][lane] = b.max[a];
    }
    node.child[lane] = r;
    if r & LEAF_BIT != 0 {
        node.leaves |= 1 << lane;
    }
}

/// Writes `node` (and below) out in depth-first order; returns its child reference.
fn emit(node: &BNode, tris: &[[Vec3; 3]], order: &[u32], out: &mut Built) -> u32 {
    match node {
        BNode::Inner(children) => {
            let idx = out.nodes.len();
            out.nodes.push(Node8::EMPTY);
            for (lane, (b, c)) in children.iter().enumerate() {
                let r = emit(c, tris, order, out);
                set_lane(&mut out.nodes[idx], lane, b, r);
            }
            idx as u32
        }
        BNode::Leaf { start, len } => {
            let ids = &order[*start as usize..(*start + *len) as usize];
            let first = out.packs.len();
            for chunk in ids.chunks(PACK) {
                let mut p = Tri4::EMPTY;
                for (lane, &id) in chunk.iter().enumerate() {
                    for (k, v) in tris[id as usize].iter().enumerate() {
                        for a in 0..3 {
                            p.v[k][a][lane] = v[a];
                        }
                    }
                    p.prim[lane] = id;
                }
                out.packs.push(p);
            }
            leaf_ref(first, out.packs.len() - first)
        }
    }
}
