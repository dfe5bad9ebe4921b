//! The BVH: built by `obvhs`, flattened into TRaX's 8-word node format, traversed with loads.
//!
//! **Node format** (simtrax `BVH.cc`): words 0-2 box min, 3-5 box max plus 0.001 ("don't allow
//! 2d boxes"), word 6 `-1` for an interior node or the triangle count of a leaf, word 7 the
//! interior node's left-child *index* (the right child is the next node; address =
//! `start_scene + 8·index`) or the leaf's *absolute address* of its first triangle (the
//! leaf's triangles follow contiguously, 11 words apart). The root is node 0 and children are
//! allocated in pairs in depth-first pre-order, as TRaX does.
//!
//! **Build**: `obvhs` BVH2 with its `medium_build` preset (PLOC with reinsertion), but at most
//! [`MAX_LEAF_TRIANGLES`] triangles a leaf, serial (the crate's `parallel` feature is off), so the same triangles
//! always give the same layout.
//!
//! **Traversal** ([`intersect`], [`occluded`]) reads every node and triangle it uses from global
//! memory, each word counted as a load of its region, as a TRaX kernel's would be. From an
//! interior node it reads the node pair of its children and, for each child that is itself
//! interior, that child's pair too, and tests the (up to) four boxes one level further down at
//! once (SIMD, one lane per box): two levels a step, as a four-wide BVH would, on TRaX's two-wide
//! format. The boxes the ray meets are pushed nearest on top; a popped node whose entry distance
//! lies beyond the closest hit found by then is skipped without being read again. "Nodes
//! visited" counts the nodes read (8 words each).
//!
//! The records come from [`Decoded`], a copy made when a run starts; the loads are counted all
//! the same.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use glam::{DVec3, Vec3, Vec3A, Vec4, Vec4Swizzles};
use obvhs::{BvhBuildParams, bvh2::builder::build_bvh2_from_tris, triangle::Triangle};

use crate::context::ThreadContext;
use crate::memory::RegionKind;
use crate::ray::{Hit, Ray};
use crate::timing::trace::{Routine, Trace};

pub const NODE_WORDS: usize = 8;
pub const TRIANGLE_WORDS: usize = 11;
/// Most triangles in a leaf. Small leaves trade cheap box tests for costly triangle tests:
/// on the ambient-occlusion benchmark 2 was 25 % faster than obvhs's preset of 8.
pub const MAX_LEAF_TRIANGLES: u32 = 2;
/// The deepest BVH the traversal stack can hold.
pub const MAX_DEPTH: usize = 64;
/// Entries of the traversal stack: a step pops one node and pushes up to four (its
/// grandchildren), and descends two levels.
const STACK_ENTRIES: usize = 2 * MAX_DEPTH + 8;

/// A flattened node, before addresses are known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FlatNode {
    pub min: Vec3,
    pub max: Vec3,
    pub kind: NodeKind,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NodeKind {
    /// Children at `left` and `left + 1`.
    Interior { left: u32 },
    /// Triangles `first..first + count` of [`FlatBvh::order`].
    Leaf { first: u32, count: u32 },
}

/// A BVH in TRaX order.
#[derive(Clone, Debug, PartialEq)]
pub struct FlatBvh {
    pub nodes: Vec<FlatNode>,
    /// `order[k]` is the input index of the k-th triangle in BVH (leaf) order.
    pub order: Vec<u32>,
    /// Number of levels (1 for a root leaf).
    pub depth: usize,
}

/// Builds the BVH of `triangles` (at least one). Boxes are the exact bounds of the f32
/// vertices, without padding (the memory image adds TRaX's 0.001).
pub fn build(triangles: &[[Vec3; 3]]) -> FlatBvh {
    assert!(!triangles.is_empty(), "a BVH needs at least one triangle");
    let tris: Vec<Triangle> = triangles
        .iter()
        .map(|t| Triangle { v0: Vec3A::from(t[0]), v1: Vec3A::from(t[1]), v2: Vec3A::from(t[2]) })
        .collect();
    let params = BvhBuildParams { max_prims_per_leaf: MAX_LEAF_TRIANGLES, ..BvhBuildParams::medium_build() };
    let bvh = build_bvh2_from_tris(&tris, params, &mut Duration::default());

    let mut nodes: Vec<FlatNode> =
        vec![FlatNode { min: Vec3::ZERO, max: Vec3::ZERO, kind: NodeKind::Leaf { first: 0, count: 0 } }];
    let mut order = Vec::with_capacity(triangles.len());
    let mut depth = 0;
    // (source node, destination index, level): explicit stack, left subtree before right.
    let mut stack = vec![(0usize, 0usize, 1usize)];
    while let Some((src, dst, level)) = stack.pop() {
        depth = depth.max(level);
        let node = &bvh.nodes[src];
        if node.prim_count > 0 {
            let first = order.len() as u32;
            let range = node.first_index as usize..(node.first_index + node.prim_count) as usize;
            order.extend(range.map(|k| bvh.primitive_indices[k]));
            nodes[dst].kind = NodeKind::Leaf { first, count: node.prim_count };
        } else {
            let left = nodes.len();
            nodes.push(nodes[0]);
            nodes.push(nodes[0]);
            nodes[dst].kind = NodeKind::Interior { left: left as u32 };
            let child = node.first_index as usize;
            stack.push((child + 1, left + 1, level + 1));
            stack.push((child, left, level + 1));
        }
    }
    // Exact boxes, children before parents: every child has a larger index than its parent.
    for k in (0..nodes.len()).rev() {
        let (min, max) = match nodes[k].kind {
            NodeKind::Leaf { first, count } => (first..first + count)
                .flat_map(|s| triangles[order[s as usize] as usize])
                .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(p), hi.max(p))),
            NodeKind::Interior { left } => {
                let (a, b) = (nodes[left as usize], nodes[left as usize + 1]);
                (a.min.min(b.min), a.max.max(b.max))
            }
        };
        nodes[k].min = min;
        nodes[k].max = max;
    }
    FlatBvh { nodes, order, depth }
}

impl FlatBvh {
    /// The node's 8 TRaX words, given where the triangles start in memory.
    pub fn node_words(&self, k: usize, start_triangles: u32) -> [u32; NODE_WORDS] {
        let n = &self.nodes[k];
        let max = n.max + Vec3::splat(0.001);
        let (w6, w7) = match n.kind {
            NodeKind::Interior { left } => (-1i32 as u32, left),
            NodeKind::Leaf { first, count } => (count, start_triangles + TRIANGLE_WORDS as u32 * first),
        };
        [
            n.min.x.to_bits(),
            n.min.y.to_bits(),
            n.min.z.to_bits(),
            max.x.to_bits(),
            max.y.to_bits(),
            max.z.to_bits(),
            w6,
            w7,
        ]
    }

    /// Nodes in each node's subtree, itself included (TRaX's subtree sizes).
    pub fn subtree_sizes(&self) -> Vec<u32> {
        let mut sizes = vec![1u32; self.nodes.len()];
        for k in (0..self.nodes.len()).rev() {
            if let NodeKind::Interior { left } = self.nodes[k].kind {
                sizes[k] += sizes[left as usize] + sizes[left as usize + 1];
            }
        }
        sizes
    }
}

/// Möller-Trumbore ray-triangle test. Returns `(t, b1, b2)` for a hit with
/// `t_min < t < t_max`. Used by the traversal and by the brute-force reference alike.
///
/// The arithmetic is done in f64 and rounded to f32 at the end: in f32, a ray grazing a
/// triangle gets a `t` whose error puts the hit point outside the triangle's bounding box,
/// and then a BVH and a brute-force loop disagree. In f64 the hit point stays within a few
/// f32 ulps of the exact one, which the conservative box test covers.
#[inline]
pub fn intersect_triangle(ray: &Ray, p0: Vec3, p1: Vec3, p2: Vec3, t_max: f32) -> Option<(f32, f32, f32)> {
    let p0d = p0.as_dvec3();
    let tri = (p0d, p1.as_dvec3() - p0d, p2.as_dvec3() - p0d);
    moller_trumbore(ray.origin.as_dvec3(), ray.dir.as_dvec3(), ray.t_min, tri, t_max)
}

/// [`intersect_triangle`] on the f64 ray and the triangle's f64 corner and edges. The f32
/// coordinates convert to f64 exactly, and so does the difference of two of them, so a
/// caller that converts once gets the very same answers.
#[inline(always)]
fn moller_trumbore(
    o: DVec3,
    d: DVec3,
    t_min: f32,
    (p0, e1, e2): (DVec3, DVec3, DVec3),
    t_max: f32,
) -> Option<(f32, f32, f32)> {
    let pvec = d.cross(e2);
    let det = e1.dot(pvec);
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv_det = 1.0 / det;
    let tvec = o - p0;
    let b1 = tvec.dot(pvec) * inv_det;
    if !(0.0..=1.0).contains(&b1) {
        return None;
    }
    let qvec = tvec.cross(e1);
    let b2 = d.dot(qvec) * inv_det;
    if b2 < 0.0 || b1 + b2 > 1.0 {
        return None;
    }
    let t = (e2.dot(qvec) * inv_det) as f32;
    (t > t_min && t < t_max).then_some((t, b1 as f32, b2 as f32))
}

/// Relative growth of a box for the conservative slab test: 2^-16 of its largest coordinate
/// on each axis, so that a hit the triangle test finds always lies inside its leaf's box.
const BOX_PAD: f32 = 1.0 / 65536.0;

/// 1 + 2·gamma(3) for f32 (PBRT's bound on the rounding of the slab test).
const SLAB_SLACK: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// The lanes of a node pair's planes along one axis: first box min, max, second box min, max.
const LOW_HIGH: Vec4 = Vec4::new(-1.0, 1.0, -1.0, 1.0);

/// Word 6 of an interior node.
const INTERIOR: u32 = -1i32 as u32;

/// Two sibling nodes (16 words) as the slab test uses them: per axis, the planes of both
/// boxes already grown by [`BOX_PAD`] (lanes: first min, first max, second min, second max),
/// and each node's words 6 and 7.
#[derive(Clone, Copy, Debug, Default)]
struct Pair {
    planes: [Vec4; 3],
    children: [(u32, u32); 2],
}

impl Pair {
    fn from_words(w: &[u32; 2 * NODE_WORDS]) -> Self {
        let f = |k: usize| f32::from_bits(w[k]);
        let axis = |k: usize| {
            let p = Vec4::new(f(k), f(k + 3), f(k + 8), f(k + 11));
            let m = p.abs();
            p + m.max(m.yxwz()) * BOX_PAD * LOW_HIGH
        };
        Pair { planes: [axis(0), axis(1), axis(2)], children: [(w[6], w[7]), (w[14], w[15])] }
    }
}

/// The grandchildren of a node, for a four-wide slab test: for each of the node's two
/// children (lanes 0-1 and 2-3), the child's own two children if it is an interior node,
/// else the child itself (a leaf) in the first of its lanes. Boxes grown as in [`Pair`],
/// one lane a box: `planes[axis][0]` the low planes, `planes[axis][1]` the high ones.
#[derive(Clone, Copy, Debug, Default)]
struct Quad {
    planes: [[Vec4; 2]; 3],
    /// Words 6 and 7 of the node in each lane.
    entries: [(u32, u32); 4],
    /// Bit `k` set if lane `k` holds a node.
    valid: u32,
    /// Node pairs read to make it (16 words each): the children, and each expanded child's.
    pairs_read: u32,
    /// Which pairs those expanded children's are (`u32::MAX`: a leaf child, none read), for a
    /// timed run's trace.
    expanded: [u32; 2],
}

impl Quad {
    /// The quad of the node whose children are the pair `first`, if that pair is in `pairs`.
    fn new(pairs: &[Pair], first: usize) -> Option<Self> {
        let pair = pairs.get(first)?;
        let mut q = Quad { pairs_read: 1, expanded: [u32::MAX; 2], ..Quad::default() };
        let mut lo = [[0.0f32; 4]; 3];
        let mut hi = [[0.0f32; 4]; 3];
        for (i, &(w6, w7)) in pair.children.iter().enumerate() {
            let lanes = 2 * i..2 * i + 2;
            match pairs.get(w7 as usize).filter(|_| w6 == INTERIOR) {
                Some(inner) => {
                    for (lane, j) in lanes.zip(0..2) {
                        for k in 0..3 {
                            lo[k][lane] = inner.planes[k][2 * j];
                            hi[k][lane] = inner.planes[k][2 * j + 1];
                        }
                        q.entries[lane] = inner.children[j];
                        q.valid |= 1 << lane;
                    }
                    q.pairs_read += 1;
                    q.expanded[i] = w7;
                }
                None => {
                    let lane = 2 * i;
                    for k in 0..3 {
                        lo[k][lane] = pair.planes[k][2 * i];
                        hi[k][lane] = pair.planes[k][2 * i + 1];
                    }
                    q.entries[lane] = (w6, w7);
                    q.valid |= 1 << lane;
                }
            }
        }
        q.planes = [0, 1, 2].map(|k| [Vec4::from_array(lo[k]), Vec4::from_array(hi[k])]);
        Some(q)
    }
}

/// One triangle (11 words) as the triangle test uses them: its unit geometric normal
/// `(p1 - p0) x (p2 - p0)` (zero for a degenerate triangle), worked out once in f32 as a kernel
/// would, the f64 corner and edges (for [`moller_trumbore`]), its id (word 9) and material
/// (word 10).
#[derive(Clone, Copy, Debug)]
struct Tri {
    normal: Vec3,
    f64: (DVec3, DVec3, DVec3),
    id: u32,
    material: u32,
}

impl Tri {
    fn from_words(w: &[u32; TRIANGLE_WORDS]) -> Self {
        let v = |k: usize| Vec3::new(f32::from_bits(w[k]), f32::from_bits(w[k + 1]), f32::from_bits(w[k + 2]));
        let p = [v(0), v(3), v(6)];
        let p0 = p[0].as_dvec3();
        Tri {
            normal: (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero(),
            f64: (p0, p[1].as_dvec3() - p0, p[2].as_dvec3() - p0),
            id: w[9],
            material: w[10],
        }
    }
}

/// The BVH nodes and triangles of a memory image, decoded once when a run starts, for the
/// traversal: for each node pair, the four boxes one level below it, grown and laid
/// out by axis; triangles with their f64 edges. Also the header's words, for the loads of
/// [`ThreadContext`].
///
/// The traversal still counts every word it would read from memory (16 a node pair, 11 a
/// triangle, 8 for the root, 1 for header word 8), so the statistics are those of a TRaX
/// kernel reading the records. The copy cannot go stale: while a kernel runs, the scene's
/// words are read-only ([`crate::memory::RegionKind::is_scene`]), and a run decodes them afresh.
/// A record the copy does not hold (an address outside the regions, which the loader never
/// writes) is read from memory, where a bad address becomes a fault.
#[derive(Debug, Default)]
pub struct Decoded {
    /// Header word 8: the address of node 0.
    start: i64,
    /// Entry `k`: the quad of the node whose children are nodes `k` and `k + 1`.
    quads: Box<[Quad]>,
    /// Node 0's 8 words.
    root: Option<[u32; NODE_WORDS]>,
    /// The address of the first triangle of the triangle region.
    triangles_start: i64,
    triangles: Box<[Tri]>,
    /// The header's words (0 to [`crate::layout::HEADER_WORDS`] - 1), or none if the machine's
    /// region map does not put the header there. Kernels read them more than any other words.
    pub(crate) header: Box<[u32]>,
}

impl Decoded {
    /// Decodes the BVH (from header word 8's address to the end of the node region) and the
    /// triangle region of `machine`'s memory. Host-side: nothing is counted.
    pub fn new(machine: &crate::machine::Machine) -> Self {
        let (memory, regions) = (machine.memory(), machine.regions());
        let start = memory.get(crate::layout::header::START_SCENE as i64).unwrap_or(0) as i32 as i64;
        let words = |r: Option<crate::memory::Region>| r.map_or(&[][..], |r| memory.region_words(r));
        let read = |w: &[AtomicU32]| -> Vec<u32> { w.iter().map(|a| a.load(Ordering::Relaxed)).collect() };
        let nodes_region = regions.get(RegionKind::BvhNodes);
        let nodes: Vec<u32> = match nodes_region {
            Some(r) if r.start as i64 <= start && start <= r.end as i64 => {
                read(&words(nodes_region)[(start - r.start as i64) as usize..])
            }
            _ => Vec::new(),
        };
        let count = nodes.len() / NODE_WORDS;
        let node = |k: usize| -> &[u32] { &nodes[k * NODE_WORDS..(k + 1) * NODE_WORDS] };
        let pairs: Vec<Pair> = (0..count.saturating_sub(1))
            .map(|k| {
                let mut w = [0u32; 2 * NODE_WORDS];
                w[..NODE_WORDS].copy_from_slice(node(k));
                w[NODE_WORDS..].copy_from_slice(node(k + 1));
                Pair::from_words(&w)
            })
            .collect();
        let quads = (0..pairs.len()).map(|k| Quad::new(&pairs, k).expect("k is a pair")).collect();
        let root = (count > 0).then(|| node(0).try_into().expect("8 words"));
        let tri_region = regions.get(RegionKind::Triangles);
        let tri_words = read(words(tri_region));
        let triangles =
            tri_words.chunks_exact(TRIANGLE_WORDS).map(|w| Tri::from_words(w.try_into().expect("11 words"))).collect();
        let header = match regions.get(RegionKind::Header) {
            Some(r) if r.start == 0 && r.end == crate::layout::HEADER_WORDS => read(words(Some(r))),
            _ => Vec::new(),
        };
        Decoded {
            start,
            quads,
            root,
            triangles_start: tri_region.map_or(0, |r| r.start as i64),
            triangles,
            header: header.into_boxed_slice(),
        }
    }
}

/// Per-ray constants of the slab test (SIMD lanes).
struct SlabRay {
    /// Per axis: the origin and `1 / dir` in every lane.
    axes: [(Vec4, Vec4); 3],
    /// Per axis, which planes of a [`Quad`] the ray meets first: 1 (the high ones) if it moves
    /// toward lower coordinates (`1 / dir` negative, -0 and -inf included), else 0.
    near_side: [usize; 3],
    t_min: Vec4,
    /// Whether a lane can be NaN: `1 / dir` is infinite on some axis (or the origin is not
    /// finite). Otherwise the NaN repair is skipped, which changes no result.
    nan_possible: bool,
}

impl SlabRay {
    fn new(ray: &Ray) -> Self {
        // one lane an axis (the fourth is padding), so that the setup is SIMD too
        let origin = Vec4::from((ray.origin, 0.0));
        let inv_dir = Vec4::from((ray.dir, 1.0)).recip();
        SlabRay {
            axes: [(origin.xxxx(), inv_dir.xxxx()), (origin.yyyy(), inv_dir.yyyy()), (origin.zzzz(), inv_dir.zzzz())],
            near_side: inv_dir.xyz().to_array().map(|inv| inv.is_sign_negative() as usize),
            t_min: Vec4::splat(ray.t_min),
            nan_possible: !(inv_dir.is_finite() && origin.is_finite()),
        }
    }

    /// Where the ray enters each box of `pair`, if it meets the box within `[t_min, t_max]`:
    /// bit 0 of the mask for the first node, bit 2 for the second, the entry distances in lanes
    /// 0 and 2. One SIMD lane per plane; the boxes are conservative (see [`Pair`]).
    #[inline(always)]
    fn enter_pair<const NAN_POSSIBLE: bool>(&self, pair: &Pair, t_max: f32) -> (u32, Vec4) {
        let axis = |k: usize| {
            let (o, inv) = self.axes[k];
            let t = (pair.planes[k] - o) * inv;
            // 0 * inf: the origin lies on a plane of an axis the ray does not move along; it is
            // inside that slab for every t, so the lane gets the infinity that leaves the other
            // plane's distance to decide: -inf for a near plane, +inf for a far one.
            let t = if NAN_POSSIBLE { Vec4::select(t.is_nan_mask(), inv * LOW_HIGH, t) } else { t };
            let swapped = t.yxwz();
            (t.min(swapped), t.max(swapped))
        };
        let ((near_x, far_x), (near_y, far_y), (near_z, far_z)) = (axis(0), axis(1), axis(2));
        let near = near_x.max(near_y).max(near_z);
        let far = far_x.min(far_y).min(far_z) * SLAB_SLACK;
        let hit = near.cmple(far) & far.cmpge(self.t_min) & near.cmple(Vec4::splat(t_max));
        (hit.bitmask() & 0b0101, near)
    }
}

impl SlabRay {
    /// [`SlabRay::enter_pair`] for the four boxes of `quad`: bit `k` of the mask for lane `k`,
    /// and where the ray enters each box. Each box's numbers are those a pair test gives it:
    /// the planes the ray meets first along an axis are known from the sign of its direction
    /// ([`SlabRay::near_side`]), so the distance to them is the smaller of the two, which a
    /// pair test picks with a min.
    #[inline(always)]
    fn enter_quad<const NAN_POSSIBLE: bool>(&self, quad: &Quad, t_max: f32) -> (u32, Vec4) {
        let axis = |k: usize| {
            let (o, inv) = self.axes[k];
            let side = self.near_side[k];
            let near = (quad.planes[k][side] - o) * inv;
            let far = (quad.planes[k][1 - side] - o) * inv;
            // as in `enter_pair`: a near plane's NaN stands for -inf, a far one's for +inf
            if NAN_POSSIBLE {
                (
                    Vec4::select(near.is_nan_mask(), Vec4::NEG_INFINITY, near),
                    Vec4::select(far.is_nan_mask(), Vec4::INFINITY, far),
                )
            } else {
                (near, far)
            }
        };
        let ((near_x, far_x), (near_y, far_y), (near_z, far_z)) = (axis(0), axis(1), axis(2));
        let near = near_x.max(near_y).max(near_z);
        let far = far_x.min(far_y).min(far_z) * SLAB_SLACK;
        let hit = near.cmple(far) & far.cmpge(self.t_min) & near.cmple(Vec4::splat(t_max));
        (hit.bitmask() & quad.valid, near)
    }
}

/// Words read so far by one traversal, counted as loads when it ends.
#[derive(Default)]
struct Reads {
    /// Node pairs read from the copy (16 words, 2 nodes each).
    pairs: u64,
    node_words: u64,
    triangle_words: u64,
    visited: u64,
    tests: u64,
}

/// Walks the tree nearest child first; `on_triangle` gets each triangle (its address and
/// record) of each reached leaf and the current `t_max`, returns the new `t_max` and whether
/// to stop.
///
/// From an interior node the walk reads its children's pair and each interior child's pair, and
/// tests the up to four boxes two levels down at once ([`Quad`]). The nearest box the ray meets
/// is visited next, and the others are pushed with their entry distances, the nearest on top
/// (the order a stack of all of them gives, without the nearest's push and pop); a popped
/// node whose entry lies beyond the closest hit found by then is skipped, and a leaf has its
/// triangles tested. A timed run's trace still counts a push and a pop for the nearest.
///
/// `TRACED` (a timed run) also records the reads and operations in the pixel's trace: header
/// word 8, the root at `start`, pairs at `start + 8·first`, triangles at their address.
#[inline(always)]
fn traverse<const TRACED: bool>(ctx: &mut ThreadContext<'_>, ray: &Ray, on_triangle: &mut impl LeafVisitor) {
    ctx.stats.rays.add(ray.kind);
    let decoded = ctx.decoded();
    let mut reads = Reads::default();
    // The thread's stack, allocated once for all its rays rather than cleared for each.
    let mut stack = std::mem::take(&mut ctx.traversal_stack);
    if stack.is_empty() {
        stack = vec![(0, 0, 0.0); STACK_ENTRIES].into_boxed_slice();
    }
    let slab = SlabRay::new(ray);
    note::<TRACED>(ctx, |t| {
        t.load(crate::layout::header::START_SCENE as u32, 1);
        t.routine(Routine::RaySetup);
    });
    if slab.nan_possible {
        walk::<true, TRACED>(ctx, decoded, ray, &slab, &mut stack, &mut reads, on_triangle);
    } else {
        walk::<false, TRACED>(ctx, decoded, ray, &slab, &mut stack, &mut reads, on_triangle);
    }
    ctx.traversal_stack = stack;
    let loads = &mut ctx.stats.loads.0;
    loads[RegionKind::Header.index()] += 1;
    loads[RegionKind::BvhNodes.index()] += reads.node_words + 2 * NODE_WORDS as u64 * reads.pairs;
    loads[RegionKind::Triangles.index()] += reads.triangle_words;
    ctx.stats.bvh_nodes_visited += reads.visited + 2 * reads.pairs;
    ctx.stats.triangle_tests += reads.tests;
}

/// In a traced walk (a timed run), records into the pixel's trace; nothing otherwise.
#[inline(always)]
fn note<const TRACED: bool>(ctx: &mut ThreadContext<'_>, record: impl FnOnce(&mut Trace)) {
    if TRACED && let Some(t) = ctx.trace_mut() {
        record(t);
    }
}

#[inline(always)]
fn walk<const NAN_POSSIBLE: bool, const TRACED: bool>(
    ctx: &mut ThreadContext<'_>,
    decoded: &Decoded,
    ray: &Ray,
    slab: &SlabRay,
    stack: &mut [(u32, u32, f32)],
    reads: &mut Reads,
    on_triangle: &mut impl LeafVisitor,
) {
    let start = decoded.start;
    let mut t_max = ray.t_max;
    // The root's words 6 and 7, from the copy or from memory (which faults if it lies outside).
    // Its box is not tested: every box below lies inside it, so a ray that misses it misses them
    // all, and the answer is the same.
    let root = match &decoded.root {
        Some(w) => {
            reads.node_words += NODE_WORDS as u64;
            note::<TRACED>(ctx, |t| t.load(start as u32, NODE_WORDS as u32));
            *w
        }
        None => match ctx.load_record::<NODE_WORDS>(start) {
            Some(w) => w,
            None => return,
        },
    };
    reads.visited += 1;
    // The node being visited (its words 6 and 7), which the ray enters within `t_max`, and the
    // nodes still to visit: words 6 and 7, and where the ray enters the node's box; the nearest
    // on top. The nearest child the ray meets is visited next without a trip through the stack,
    // in the order a stack of all of them would give.
    let (mut count, mut first) = (root[6], root[7]);
    note::<TRACED>(ctx, |t| t.routine(Routine::TraversalPop));
    let mut top = 0usize;
    let mut spare_tri;
    loop {
        if count != INTERIOR {
            // A leaf: `count` triangles from address `first`, 11 words apart.
            let slot = (first as i64 - decoded.triangles_start) as u64;
            let in_copy = slot.is_multiple_of(TRIANGLE_WORDS as u64)
                && (slot / TRIANGLE_WORDS as u64)
                    .checked_add(count as u64)
                    .is_some_and(|end| end <= decoded.triangles.len() as u64);
            for k in 0..count {
                let addr = first.wrapping_add(TRIANGLE_WORDS as u32 * k);
                let tri = if in_copy {
                    reads.triangle_words += TRIANGLE_WORDS as u64;
                    note::<TRACED>(ctx, |t| t.load(addr, TRIANGLE_WORDS as u32));
                    &decoded.triangles[slot as usize / TRIANGLE_WORDS + k as usize]
                } else {
                    let at = first as i64 + TRIANGLE_WORDS as i64 * k as i64;
                    match ctx.load_record::<TRIANGLE_WORDS>(at) {
                        Some(w) => {
                            spare_tri = Tri::from_words(&w);
                            &spare_tri
                        }
                        None => return,
                    }
                };
                reads.tests += 1;
                note::<TRACED>(ctx, |t| t.routine(Routine::TriangleTest));
                let (t, stop) = on_triangle.triangle(addr, tri, t_max);
                t_max = t;
                if stop {
                    return;
                }
            }
        } else if let Some(quad) = decoded.quads.get(first as usize) {
            // The node's grandchildren (or leaf children), four boxes in one test.
            reads.pairs += quad.pairs_read as u64;
            note::<TRACED>(ctx, |t| {
                let at = |pair: u32| (start + NODE_WORDS as i64 * pair as i64) as u32;
                t.load(at(first), 2 * NODE_WORDS as u32);
                for &pair in quad.expanded.iter().filter(|&&p| p != u32::MAX) {
                    t.load(at(pair), 2 * NODE_WORDS as u32);
                }
                (0..quad.valid.count_ones()).for_each(|_| t.routine(Routine::BoxTest));
            });
            let (hits, near) = slab.enter_quad::<NAN_POSSIBLE>(quad, t_max);
            if hits != 0 {
                if !entered::<TRACED>(ctx, hits, top + 4 <= stack.len(), first) {
                    return;
                }
                let near = near.to_array();
                let entry = |lane: usize| (quad.entries[lane].0, quad.entries[lane].1, near[lane]);
                let first_lane = hits.trailing_zeros() as usize;
                let rest = hits & (hits - 1);
                if rest == 0 {
                    (count, first, _) = entry(first_lane);
                    continue;
                }
                if rest.is_power_of_two() {
                    // two: the nearer next (the later lane on a tie, as the sort below does)
                    let (a, b) = (entry(first_lane), entry(rest.trailing_zeros() as usize));
                    let (farther, nearer) = if a.2 < b.2 { (b, a) } else { (a, b) };
                    stack[top] = farther;
                    top += 1;
                    (count, first, _) = nearer;
                    continue;
                }
                // Several: pushed farthest first (insertion sort, ties in lane order), and the
                // nearest, on top, taken off again.
                let base = top;
                let mut rest = hits;
                while rest != 0 {
                    let e = entry(rest.trailing_zeros() as usize);
                    rest &= rest - 1;
                    let mut k = top;
                    while k > base && stack[k - 1].2 < e.2 {
                        stack[k] = stack[k - 1];
                        k -= 1;
                    }
                    stack[k] = e;
                    top += 1;
                }
                top -= 1;
                (count, first, _) = stack[top];
                continue;
            }
        } else {
            // A pair the copy does not hold: read from memory (a bad address faults), one level.
            let Some(w) = ctx.load_record::<{ 2 * NODE_WORDS }>(start + NODE_WORDS as i64 * first as i64) else {
                return;
            };
            let pair = Pair::from_words(&w);
            reads.visited += 2;
            note::<TRACED>(ctx, |t| (0..2).for_each(|_| t.routine(Routine::BoxTest)));
            let (hits, near) = slab.enter_pair::<NAN_POSSIBLE>(&pair, t_max);
            if hits != 0 {
                if !entered::<TRACED>(ctx, hits, top + 2 <= stack.len(), first) {
                    return;
                }
                let [(a6, a7), (b6, b7)] = pair.children;
                let (a, b) = ((a6, a7, near.x), (b6, b7, near.z));
                let (farther, nearer) = if near.z < near.x { (a, b) } else { (b, a) };
                (count, first, _) = match hits {
                    1 => a,
                    4 => b,
                    // both: the farther child waits
                    _ => {
                        stack[top] = farther;
                        top += 1;
                        nearer
                    }
                };
                continue;
            }
        }
        // The next node on the stack that the ray enters before the closest hit so far.
        loop {
            if top == 0 {
                return;
            }
            top -= 1;
            note::<TRACED>(ctx, |t| t.routine(Routine::TraversalPop));
            let near;
            (count, first, near) = stack[top];
            // (never NaN: a box test reports a hit only for `near <= far`)
            if near <= t_max {
                break;
            }
        }
    }
}

/// The children `hits` of `node` the ray meets, about to be pushed but for the nearest, which is
/// visited next: in a timed run, the trace's pushes, ordering and pop; whether there is `room`
/// on the stack for them (a fault if not).
#[inline(always)]
fn entered<const TRACED: bool>(ctx: &mut ThreadContext<'_>, hits: u32, room: bool, node: u32) -> bool {
    note::<TRACED>(ctx, |t| {
        pushed(t, hits.count_ones());
        t.routine(Routine::TraversalPop);
    });
    if !room {
        ctx.fail_traversal(node);
    }
    room
}

/// `n` children the ray meets, ordered nearest first and pushed.
fn pushed(t: &mut Trace, n: u32) {
    (0..n * n.saturating_sub(1) / 2).for_each(|_| t.routine(Routine::ChildOrder));
    (0..n).for_each(|_| t.routine(Routine::TraversalPush));
}

/// What a traversal does with each triangle of each leaf it reaches.
trait LeafVisitor {
    /// Tests the triangle at address `addr` against the ray within `t_max`; returns the new
    /// `t_max` and whether to stop the walk.
    fn triangle(&mut self, addr: u32, tri: &Tri, t_max: f32) -> (f32, bool);
}

/// The closest hit so far.
struct Closest {
    o: DVec3,
    d: DVec3,
    t_min: f32,
    best: Option<Hit>,
}

impl LeafVisitor for Closest {
    #[inline(always)]
    fn triangle(&mut self, addr: u32, tri: &Tri, t_max: f32) -> (f32, bool) {
        // Accept t == t_max too, so that the tie rule below can see equal hits.
        let limit = if self.best.is_some() { t_max.next_up() } else { t_max };
        if let Some((t, b1, b2)) = moller_trumbore(self.o, self.d, self.t_min, tri.f64, limit) {
            match self.best {
                Some(b) if b.t < t || (b.t == t && b.triangle <= tri.id) => {}
                _ => {
                    let (triangle, material, normal) = (tri.id, tri.material, tri.normal);
                    self.best = Some(Hit { t, triangle, triangle_address: addr, material, normal, b1, b2 });
                }
            }
        }
        (self.best.map_or(t_max, |b| b.t), false)
    }
}

/// Any hit: stops at the first.
struct Blocked {
    o: DVec3,
    d: DVec3,
    t_min: f32,
    blocked: bool,
}

impl LeafVisitor for Blocked {
    #[inline(always)]
    fn triangle(&mut self, _addr: u32, tri: &Tri, t_max: f32) -> (f32, bool) {
        self.blocked = moller_trumbore(self.o, self.d, self.t_min, tri.f64, t_max).is_some();
        (t_max, self.blocked)
    }
}

/// The closest hit along `ray`, or `None`. Ties in `t` go to the lower triangle index, so the
/// answer does not depend on the order in which leaves are visited.
pub fn intersect(ctx: &mut ThreadContext<'_>, ray: &Ray) -> Option<Hit> {
    if ctx.trace.is_some() {
        return intersect_traced(ctx, ray);
    }
    closest_hit::<false>(ctx, ray)
}

/// Whether anything blocks `ray` between `t_min` and `t_max` (a shadow ray). Stops at the first hit.
pub fn occluded(ctx: &mut ThreadContext<'_>, ray: &Ray) -> bool {
    if ctx.trace.is_some() {
        return occluded_traced(ctx, ray);
    }
    any_hit::<false>(ctx, ray)
}

// A timed run's traversals, out of line: the untimed ones above stay the code they were.
#[inline(never)]
fn intersect_traced(ctx: &mut ThreadContext<'_>, ray: &Ray) -> Option<Hit> {
    closest_hit::<true>(ctx, ray)
}

#[inline(never)]
fn occluded_traced(ctx: &mut ThreadContext<'_>, ray: &Ray) -> bool {
    any_hit::<true>(ctx, ray)
}

#[inline(always)]
fn closest_hit<const TRACED: bool>(ctx: &mut ThreadContext<'_>, ray: &Ray) -> Option<Hit> {
    let mut closest = Closest { o: ray.origin.as_dvec3(), d: ray.dir.as_dvec3(), t_min: ray.t_min, best: None };
    traverse::<TRACED>(ctx, ray, &mut closest);
    if closest.best.is_some() {
        note::<TRACED>(ctx, |t| t.routine(Routine::HitNormal));
    }
    closest.best
}

#[inline(always)]
fn any_hit<const TRACED: bool>(ctx: &mut ThreadContext<'_>, ray: &Ray) -> bool {
    let mut any = Blocked { o: ray.origin.as_dvec3(), d: ray.dir.as_dvec3(), t_min: ray.t_min, blocked: false };
    traverse::<TRACED>(ctx, ray, &mut any);
    any.blocked
}
