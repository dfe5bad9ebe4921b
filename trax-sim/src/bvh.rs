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
//! **Traversal** ([`intersect`], [`occluded`]) reads every node and triangle from global memory,
//! each word counted as a load of its region, as a TRaX kernel's would be. It reads a node's
//! two children as one 16-word pair, tests both boxes at once (SIMD, one lane per plane) and
//! visits the nearer first; a pushed child whose entry distance lies beyond the closest hit found
//! by the time it is popped is skipped without being read again.

use std::sync::atomic::{AtomicU32, Ordering};
use std::time::Duration;

use glam::{Vec3, Vec3A, Vec4, Vec4Swizzles};
use obvhs::{BvhBuildParams, bvh2::builder::build_bvh2_from_tris, triangle::Triangle};

use crate::context::ThreadContext;
use crate::memory::RegionKind;
use crate::ray::{Hit, Ray};

pub const NODE_WORDS: usize = 8;
pub const TRIANGLE_WORDS: usize = 11;
/// Most triangles in a leaf. Small leaves trade cheap box tests for costly triangle tests:
/// on the ambient-occlusion benchmark 2 was 25 % faster than obvhs's preset of 8.
pub const MAX_LEAF_TRIANGLES: u32 = 2;
/// The deepest BVH the traversal stack can hold.
pub const MAX_DEPTH: usize = 64;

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
    let (p0, o, d) = (p0.as_dvec3(), ray.origin.as_dvec3(), ray.dir.as_dvec3());
    let e1 = p1.as_dvec3() - p0;
    let e2 = p2.as_dvec3() - p0;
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
    (t > ray.t_min && t < t_max).then_some((t, b1 as f32, b2 as f32))
}

/// Per-ray constants of the slab test (SIMD lanes).
struct SlabRay {
    origin: Vec3A,
    inv_dir: Vec3A,
    /// Per axis, for the test of a node pair: the origin and `1 / dir` in every lane, and what
    /// a lane's `0 * inf` stands for (see [`SlabRay::enter_pair`]).
    axes: [(Vec4, Vec4, Vec4); 3],
    t_min: Vec4,
}

/// 1 + 2·gamma(3) for f32 (PBRT's bound on the rounding of the slab test).
const SLAB_SLACK: f32 = 1.0 + 2.0 * (3.0 * f32::EPSILON * 0.5) / (1.0 - 3.0 * f32::EPSILON * 0.5);

/// The lanes of a node pair's planes along one axis: first box min, max, second box min, max.
const LOW_HIGH: Vec4 = Vec4::new(-1.0, 1.0, -1.0, 1.0);

impl SlabRay {
    fn new(ray: &Ray) -> Self {
        let inv_dir = Vec3A::from(ray.dir).recip();
        let axis = |o: f32, inv: f32| (Vec4::splat(o), Vec4::splat(inv), Vec4::splat(inv) * LOW_HIGH);
        SlabRay {
            origin: Vec3A::from(ray.origin),
            inv_dir,
            axes: [axis(ray.origin.x, inv_dir.x), axis(ray.origin.y, inv_dir.y), axis(ray.origin.z, inv_dir.z)],
            t_min: Vec4::splat(ray.t_min),
        }
    }

    /// Where the ray enters the box of the node `w` (its 8 words), if it meets the box within
    /// `[t_min, t_max]`, conservatively: the box is grown by a relative 2^-16 of its
    /// coordinates so a triangle test can never hit outside it.
    #[inline(always)]
    fn enter(&self, w: &[AtomicU32], t_min: f32, t_max: f32) -> Option<f32> {
        let (min, max) = (Vec3A::from(vec3_at(w, 0)), Vec3A::from(vec3_at(w, 3)));
        let pad = min.abs().max(max.abs()) * (1.0 / 65536.0);
        let t0 = (min - pad - self.origin) * self.inv_dir;
        let t1 = (max + pad - self.origin) * self.inv_dir;
        // 0 * inf: the origin lies on a slab plane of an axis the ray does not move along;
        // it is inside that slab for every t.
        let t0 = Vec3A::select(t0.is_nan_mask(), Vec3A::NEG_INFINITY, t0);
        let t1 = Vec3A::select(t1.is_nan_mask(), Vec3A::INFINITY, t1);
        let near = t0.min(t1).max_element();
        let far = t0.max(t1).min_element() * SLAB_SLACK;
        (near <= far && far >= t_min && near <= t_max).then_some(near)
    }

    /// [`SlabRay::enter`] for both nodes of the pair `w` (16 words) at once, one SIMD lane per
    /// plane: bit 0 of the mask for the first node, bit 2 for the second, and where the ray
    /// enters them in lanes 0 and 2.
    #[inline(always)]
    fn enter_pair(&self, w: &[AtomicU32], t_max: f32) -> (u32, Vec4) {
        let axis = |k: usize| {
            let (o, inv, zero_dir) = self.axes[k];
            let p = Vec4::new(f32_at(w, k), f32_at(w, k + 3), f32_at(w, k + 8), f32_at(w, k + 11));
            let m = p.abs();
            let pad = m.max(m.yxwz()) * (1.0 / 65536.0);
            let t = (p + pad * LOW_HIGH - o) * inv;
            // 0 * inf: the origin lies on a plane of an axis the ray does not move along; it is
            // inside that slab for every t, so the lane gets the infinity that leaves the other
            // plane's distance to decide: -inf for a near plane, +inf for a far one.
            let t = Vec4::select(t.is_nan_mask(), zero_dir, t);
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

/// Word 6 of an interior node.
const INTERIOR: u32 = -1i32 as u32;

#[inline(always)]
fn word(w: &[AtomicU32], k: usize) -> u32 {
    w[k].load(Ordering::Relaxed)
}

#[inline(always)]
fn f32_at(w: &[AtomicU32], k: usize) -> f32 {
    f32::from_bits(word(w, k))
}

#[inline(always)]
fn vec3_at(w: &[AtomicU32], k: usize) -> Vec3 {
    Vec3::new(f32::from_bits(word(w, k)), f32::from_bits(word(w, k + 1)), f32::from_bits(word(w, k + 2)))
}

/// Counted reads of the nodes and triangles for one traversal. A record that lies inside its
/// region (the usual case) is read straight from the region's words and counted in bulk, as
/// that many loads of the region, when the traversal ends; any other record goes through
/// [`ThreadContext::load_record`], which counts it word by word or records the fault.
struct Records<'m> {
    nodes: &'m [AtomicU32],
    nodes_start: i64,
    triangles: &'m [AtomicU32],
    triangles_start: i64,
    /// Words read from `nodes` and `triangles` so far, not yet counted.
    node_words: u64,
    triangle_words: u64,
    /// A record read the slow way.
    spare: [AtomicU32; 2 * NODE_WORDS],
}

impl<'m> Records<'m> {
    fn new(ctx: &ThreadContext<'m>) -> Self {
        let (memory, regions) = (ctx.machine().memory(), ctx.machine().regions());
        let region = |kind| regions.get(kind).unwrap_or(crate::memory::Region { kind, start: 0, end: 0 });
        let (nodes, triangles) = (region(RegionKind::BvhNodes), region(RegionKind::Triangles));
        Records {
            nodes: memory.region_words(nodes),
            nodes_start: nodes.start as i64,
            triangles: memory.region_words(triangles),
            triangles_start: triangles.start as i64,
            node_words: 0,
            triangle_words: 0,
            spare: Default::default(),
        }
    }

    /// The `N` words at `addr`, expected in the region `kind` (the nodes or the triangles).
    #[inline(always)]
    fn read<const N: usize>(
        &mut self,
        ctx: &mut ThreadContext<'_>,
        addr: i64,
        kind: RegionKind,
    ) -> Option<&[AtomicU32]> {
        let (words, start, counted) = match kind {
            RegionKind::Triangles => (self.triangles, self.triangles_start, &mut self.triangle_words),
            _ => (self.nodes, self.nodes_start, &mut self.node_words),
        };
        let at = addr.wrapping_sub(start) as u64 as usize;
        match words.get(at..at.wrapping_add(N)) {
            Some(w) => {
                *counted += N as u64;
                Some(w)
            }
            _ => {
                let w = ctx.load_record::<N>(addr, kind)?;
                for (s, v) in self.spare.iter_mut().zip(w) {
                    *s.get_mut() = v;
                }
                Some(&self.spare[..N])
            }
        }
    }

    /// The node pair (16 words) at `addr`.
    #[inline(always)]
    fn pair(&mut self, ctx: &mut ThreadContext<'_>, addr: i64) -> Option<&[AtomicU32]> {
        self.read::<{ 2 * NODE_WORDS }>(ctx, addr, RegionKind::BvhNodes)
    }

    /// The node (8 words) at `addr`.
    #[inline(always)]
    fn node(&mut self, ctx: &mut ThreadContext<'_>, addr: i64) -> Option<&[AtomicU32]> {
        self.read::<NODE_WORDS>(ctx, addr, RegionKind::BvhNodes)
    }

    /// The triangle (11 words) at `addr`.
    #[inline(always)]
    fn triangle(&mut self, ctx: &mut ThreadContext<'_>, addr: i64) -> Option<&[AtomicU32]> {
        self.read::<TRIANGLE_WORDS>(ctx, addr, RegionKind::Triangles)
    }

    /// Adds the words read to the thread's load counts.
    fn count(&self, ctx: &mut ThreadContext<'_>) {
        ctx.stats.loads.0[RegionKind::BvhNodes.index()] += self.node_words;
        ctx.stats.loads.0[RegionKind::Triangles.index()] += self.triangle_words;
    }
}

/// Walks the tree nearest child first; `on_triangle` gets each triangle (its address and words)
/// of each reached leaf and the current `t_max`, returns the new `t_max` and whether to stop.
///
/// The children of a node are read together (the two 8-word nodes of a pair are adjacent) and
/// both boxes are tested before descending. The children the ray meets are pushed with their
/// entry distances, the nearer on top; a popped node whose entry lies beyond the closest hit
/// found by then is skipped, and a popped leaf has its triangles tested.
#[inline(always)]
fn traverse(
    ctx: &mut ThreadContext<'_>,
    ray: &Ray,
    on_triangle: impl FnMut(&Ray, u32, &[AtomicU32], f32) -> (f32, bool),
) {
    ctx.stats.rays.add(ray.kind);
    let mut records = Records::new(ctx);
    let mut visited = 0u64;
    let mut tests = 0u64;
    // The thread's stack, allocated once for all its rays rather than cleared for each.
    let mut stack = std::mem::take(&mut ctx.traversal_stack);
    if stack.is_empty() {
        stack = vec![(0, 0, 0.0); MAX_DEPTH + 2].into_boxed_slice();
    }
    walk(ctx, ray, &mut records, &mut stack, &mut visited, &mut tests, on_triangle);
    ctx.traversal_stack = stack;
    records.count(ctx);
    ctx.stats.bvh_nodes_visited += visited;
    ctx.stats.triangle_tests += tests;
}

#[inline(always)]
fn walk(
    ctx: &mut ThreadContext<'_>,
    ray: &Ray,
    records: &mut Records<'_>,
    stack: &mut [(u32, u32, f32)],
    visited: &mut u64,
    tests: &mut u64,
    mut on_triangle: impl FnMut(&Ray, u32, &[AtomicU32], f32) -> (f32, bool),
) {
    let slab = SlabRay::new(ray);
    let start = ctx.loadi(0, 8) as i64;
    let mut t_max = ray.t_max;
    // A leaf's triangles; false to stop the walk (a fault, or `on_triangle` said so).
    let mut leaf = |ctx: &mut ThreadContext<'_>, records: &mut Records<'_>, count: u32, first: u32, t_max: &mut f32| {
        for k in 0..count as i64 {
            let addr = first as i64 + TRIANGLE_WORDS as i64 * k;
            let Some(tri) = records.triangle(ctx, addr) else {
                return false;
            };
            *tests += 1;
            let (t, stop) = on_triangle(ray, addr as u32, tri, *t_max);
            *t_max = t;
            if stop {
                return false;
            }
        }
        true
    };

    let Some(root) = records.node(ctx, start) else {
        return;
    };
    *visited += 1;
    if slab.enter(root, ray.t_min, t_max).is_none() {
        return;
    }
    // Nodes still to visit: words 6 and 7, and where the ray enters the node's box; the nearest
    // on top.
    stack[0] = (word(root, 6), word(root, 7), f32::NEG_INFINITY);
    let mut top = 1usize;
    while top > 0 {
        top -= 1;
        let (count, first, near) = stack[top];
        if near > t_max {
            continue;
        }
        if count != INTERIOR {
            if !leaf(ctx, records, count, first, &mut t_max) {
                return;
            }
            continue;
        }
        let Some(w) = records.pair(ctx, start + NODE_WORDS as i64 * first as i64) else {
            return;
        };
        *visited += 2;
        let (hits, near) = slab.enter_pair(w, t_max);
        if hits == 0 {
            continue;
        }
        if top + 2 > stack.len() {
            ctx.fail_traversal(first);
            return;
        }
        let a = (word(w, 6), word(w, 7), near.x);
        let b = (word(w, 14), word(w, 15), near.z);
        match hits {
            1 => stack[top] = a,
            4 => stack[top] = b,
            // both: the farther child below the nearer one
            _ => {
                let (far, near) = if near.z < near.x { (a, b) } else { (b, a) };
                stack[top] = far;
                top += 1;
                stack[top] = near;
            }
        }
        top += 1;
    }
}

/// The closest hit along `ray`, or `None`. Ties in `t` go to the lower triangle index, so the
/// answer does not depend on the order in which leaves are visited.
pub fn intersect(ctx: &mut ThreadContext<'_>, ray: &Ray) -> Option<Hit> {
    // The closest hit so far, with its triangle's two edges: the normal is worked out once, for
    // the hit that wins, rather than for every candidate.
    let mut best: Option<(Hit, Vec3, Vec3)> = None;
    traverse(ctx, ray, |ray, addr, tri, t_max| {
        let (p0, p1, p2) = (vec3_at(tri, 0), vec3_at(tri, 3), vec3_at(tri, 6));
        // Accept t == t_max too, so that the tie rule below can see equal hits.
        let limit = if best.is_some() { t_max.next_up() } else { t_max };
        if let Some((t, b1, b2)) = intersect_triangle(ray, p0, p1, p2, limit) {
            let triangle = word(tri, 9);
            match best {
                Some((b, ..)) if b.t < t || (b.t == t && b.triangle <= triangle) => {}
                _ => {
                    let hit = Hit {
                        t,
                        triangle,
                        triangle_address: addr,
                        material: word(tri, 10),
                        normal: Vec3::ZERO,
                        b1,
                        b2,
                    };
                    best = Some((hit, p1 - p0, p2 - p0));
                }
            }
        }
        (best.map_or(t_max, |(b, ..)| b.t), false)
    });
    best.map(|(hit, e1, e2)| Hit { normal: e1.cross(e2).normalize_or_zero(), ..hit })
}

/// Whether anything blocks `ray` between `t_min` and `t_max` (a shadow ray). Stops at the first hit.
pub fn occluded(ctx: &mut ThreadContext<'_>, ray: &Ray) -> bool {
    let mut blocked = false;
    traverse(ctx, ray, |ray, _, tri, t_max| {
        blocked = intersect_triangle(ray, vec3_at(tri, 0), vec3_at(tri, 3), vec3_at(tri, 6), t_max).is_some();
        (t_max, blocked)
    });
    blocked
}
