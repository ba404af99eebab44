//! Memory layout shared by the builder and the traversal kernels.

/// Children per node; the AVX2 kernel tests all of them in one 256-bit pass.
pub(crate) const WIDTH: usize = 8;
/// Triangles per leaf pack; the SIMD triangle test handles one pack in a 128-bit pass.
pub(crate) const PACK: usize = 4;

/// Child reference flag: set for a leaf (a run of triangle packs), clear for an inner node.
pub(crate) const LEAF_BIT: u32 = 1 << 31;
const COUNT_SHIFT: u32 = 27;
const FIRST_MASK: u32 = (1 << COUNT_SHIFT) - 1;
/// Most packs a leaf reference can name (3 count bits).
pub(crate) const MAX_LEAF_PACKS: usize = 8;

/// Traversal stack entries: each level pushes at most `WIDTH - 1`, and the builder caps the
/// depth so `depth * (WIDTH - 1) + 1` fits.
pub(crate) const STACK: usize = 512;

/// An 8-wide node with its children's boxes in SoA form: `bounds[a]` holds the minimum on axis
/// `a` for every child and `bounds[3 + a]` the maximum. Unused lanes have an inverted
/// (empty) box, which no ray enters.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(64))]
pub(crate) struct Node8 {
    pub bounds: [[f32; WIDTH]; 6],
    pub child: [u32; WIDTH],
    /// Bit `i` set when child `i` is a leaf.
    pub leaves: u32,
}

impl Node8 {
    pub const EMPTY: Node8 = Node8 {
        bounds: [
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
            [f32::NEG_INFINITY; WIDTH],
        ],
        child: [0; WIDTH],
        leaves: 0,
    };
}

/// Four triangles in SoA form (`v[k][axis][lane]` is vertex `k`), in the order the leaves
/// reference them. Vertices are stored as given, not as edges: the watertight test needs a
/// shared vertex to be the same floats in every triangle that uses it. Padding lanes are all
/// zero, a degenerate triangle the test rejects.
#[derive(Clone, Debug, PartialEq)]
#[repr(C, align(16))]
pub(crate) struct Tri4 {
    pub v: [[[f32; PACK]; 3]; 3],
    pub prim: [u32; PACK],
}

impl Tri4 {
    pub const EMPTY: Tri4 = Tri4 { v: [[[0.0; PACK]; 3]; 3], prim: [u32::MAX; PACK] };
}

#[inline(always)]
pub(crate) fn leaf_ref(first: usize, packs: usize) -> u32 {
    debug_assert!((1..=MAX_LEAF_PACKS).contains(&packs));
    assert!(first <= FIRST_MASK as usize, "too many triangles for the BVH");
    LEAF_BIT | (((packs - 1) as u32) << COUNT_SHIFT) | first as u32
}

/// `(first pack, pack count)` of a leaf reference.
#[inline(always)]
pub(crate) fn leaf_range(r: u32) -> (usize, usize) {
    ((r & FIRST_MASK) as usize, (((r & !LEAF_BIT) >> COUNT_SHIFT) + 1) as usize)
}
