//! What a timed run records of each pixel: its global memory accesses in program order and its
//! operations by class, for the [timing model](super::model) to replay.
//!
//! A [`Trace`] lives in the [`ThreadContext`](crate::context::ThreadContext) of a pixel only
//! when the run is timed ([`crate::runner::run_timed`]); an untimed run has none and pays one
//! test of an `Option` at each access (and one a ray in the BVH traversal, which picks a traced
//! or an untraced copy of its loop once).
//!
//! # What is counted
//!
//! A kernel is compiled Rust, so the model sees only what goes through `trax-sim`:
//! - the **intrinsics**: every word a load or a store moves (`LOAD`, `STORE`), `trax_rand`
//!   (`FPADD`, as simtrax runs `RAND` on the adder), `atomicinc`, `atomicdec` and the global
//!   register reads and sets (`ATOMIC_INC`), `printf` (`DEBUG`);
//! - **trax-sim's own routines** ([`Routine`]): a camera ray, a BVH traversal's setup, steps,
//!   box tests and triangle tests, the hit normal, the framebuffer address. Each counts a fixed
//!   mix of operations ([`Routine::mix`]), the instructions a TRaX kernel written the usual way
//!   would execute for it; the words it reads are counted as loads where it reads them. The
//!   other views (`material`, `light`, `emitters`, ...) count only their loads.
//!
//! **The kernel's own arithmetic is invisible**: the shading, the sampling warps, `min`, `max`
//! and `invsqrt` compile to host instructions the model never sees. Cycle counts are therefore a
//! lower bound on the work of a kernel that computes a lot between its loads; the memory side,
//! which dominates a ray tracer, is complete.
//!
//! # What a trace holds
//!
//! Each access is stamped with the instructions the thread issued before it in this pixel
//! ([`Access::before`]): the replay issues it that many cycles after the pixel started, plus
//! the stalls of the accesses before it.

use super::UnitClass;
use super::report::{OpClass, OpCounts};

/// A routine of `trax-sim` that a kernel calls, with the operations a TRaX kernel spends on it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Routine {
    /// `camera().make_ray(x, y)`: `dir = normalize(gaze + U·x + V·y)`. 6 multiplies and 6 adds
    /// for the sum, a dot product (3 multiplies, 2 adds), an inverse square root and 3
    /// multiplies to normalise. (The camera's 12 words are counted as loads.)
    CameraRay,
    /// The start of a traversal (`bvh().intersect`, `bvh().occluded`): the ray's reciprocal
    /// direction (3 divides) and the stack pointer. (Header word 8 and the root node's 8 words
    /// are counted as loads; the root's box is not tested, every box below lies inside it.)
    RaySetup,
    /// One ray-box slab test: per axis two subtractions and two multiplies for the plane
    /// distances and a min and a max; the entry is the max of the three nears and `t_min`, the
    /// exit the min of the three fars and `t_max` (6 more min/max); a compare and a branch.
    /// A traversal step tests up to four boxes: a node's grandchildren, or a leaf child's own
    /// box (the 16-word pairs it reads are counted as loads).
    BoxTest,
    /// Ordering the children a ray meets, nearest first: a compare and a branch for each two of
    /// them (what an insertion sort of up to four needs at most; none for one child).
    ChildOrder,
    /// One turn of the traversal loop: the loop test, the pop (a decrement and the 3 words of
    /// the entry from the thread's stack, which is local store: `OTHER`), the test of the
    /// entry distance against the closest hit, the leaf-or-interior branch.
    TraversalPop,
    /// A push onto the traversal stack: an increment and 3 local-store words.
    TraversalPush,
    /// One Möller-Trumbore ray-triangle test, counted whole (a real test often leaves early):
    /// the two edges (6 subtractions), `pvec = d × e2`, `det`, `1/det` (a divide), `tvec`,
    /// the two barycentrics and `t` (dot products and multiplies by `1/det`), 7 compares and
    /// branches on the way, and the leaf loop's increment, address and branch. (The triangle's
    /// 11 words are counted as loads.)
    TriangleTest,
    /// The normal of the closest hit, once a traversal: a cross product and a normalisation.
    HitNormal,
    /// `image().set(i, j, c)`: the pixel's address `fb + 3·(i·W + j)`. (The 2 header words and
    /// the 3 stored words are counted as loads and stores.)
    ImageAddress,
}

/// The operations of one call of a routine: a count for each row of the report's tables.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct OpMix(pub [u32; OpClass::COUNT]);

impl OpMix {
    /// A mix from `(class, count)` pairs (a class given twice adds up).
    pub const fn of(pairs: &[(OpClass, u32)]) -> OpMix {
        let mut counts = [0; OpClass::COUNT];
        let mut i = 0;
        while i < pairs.len() {
            counts[pairs[i].0.index()] += pairs[i].1;
            i += 1;
        }
        OpMix(counts)
    }

    /// Operations in all: the instructions a thread issues for one call.
    pub const fn total(&self) -> u32 {
        let mut sum = 0;
        let mut i = 0;
        while i < OpClass::COUNT {
            sum += self.0[i];
            i += 1;
        }
        sum
    }

    pub const fn get(&self, class: OpClass) -> u32 {
        self.0[class.index()]
    }
}

const FPADD: OpClass = OpClass::Unit(UnitClass::FpAdd);
const FPMIN: OpClass = OpClass::Unit(UnitClass::FpMin);
const FPCMP: OpClass = OpClass::Unit(UnitClass::FpCmp);
const INTADD: OpClass = OpClass::Unit(UnitClass::IntAdd);
const FPMUL: OpClass = OpClass::Unit(UnitClass::FpMul);
const INTMUL: OpClass = OpClass::Unit(UnitClass::IntMul);
const FPINV: OpClass = OpClass::Unit(UnitClass::FpInv);
const FPDIV: OpClass = OpClass::Unit(UnitClass::FpDiv);
const BLT: OpClass = OpClass::Unit(UnitClass::Blt);
const OTHER: OpClass = OpClass::Other;

/// The mixes, in [`Routine::ALL`] order. See each [`Routine`] for where the numbers come from.
const MIXES: [OpMix; Routine::COUNT] = [
    // CameraRay
    OpMix::of(&[(FPMUL, 12), (FPADD, 8), (FPINV, 1)]),
    // RaySetup
    OpMix::of(&[(FPDIV, 3), (INTADD, 1)]),
    // BoxTest
    OpMix::of(&[(FPADD, 6), (FPMUL, 6), (FPMIN, 12), (FPCMP, 1), (BLT, 1)]),
    // ChildOrder
    OpMix::of(&[(FPCMP, 1), (BLT, 1)]),
    // TraversalPop
    OpMix::of(&[(INTADD, 1), (BLT, 3), (FPCMP, 1), (OTHER, 3)]),
    // TraversalPush
    OpMix::of(&[(INTADD, 1), (OTHER, 3)]),
    // TriangleTest
    OpMix::of(&[(FPADD, 24), (FPMUL, 27), (FPDIV, 1), (FPCMP, 7), (BLT, 8), (INTADD, 2)]),
    // HitNormal
    OpMix::of(&[(FPMUL, 12), (FPADD, 5), (FPINV, 1)]),
    // ImageAddress
    OpMix::of(&[(INTMUL, 2), (INTADD, 2)]),
];

/// Instructions of each mix, in [`Routine::ALL`] order.
const INSTRUCTIONS: [u64; Routine::COUNT] = {
    let mut n = [0; Routine::COUNT];
    let mut i = 0;
    while i < Routine::COUNT {
        n[i] = MIXES[i].total() as u64;
        i += 1;
    }
    n
};

impl Routine {
    pub const COUNT: usize = 9;
    pub const ALL: [Routine; Routine::COUNT] = [
        Routine::CameraRay,
        Routine::RaySetup,
        Routine::BoxTest,
        Routine::ChildOrder,
        Routine::TraversalPop,
        Routine::TraversalPush,
        Routine::TriangleTest,
        Routine::HitNormal,
        Routine::ImageAddress,
    ];

    /// The operations one call counts.
    pub const fn mix(self) -> &'static OpMix {
        &MIXES[self as usize]
    }
}

/// A global memory access: `words` consecutive words from `addr`, loaded or stored.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Access {
    pub addr: u32,
    /// Consecutive words (a record read at once, a `vec3`); each is one instruction.
    pub words: u32,
    pub store: bool,
    /// Instructions the thread issued in this pixel before the access's first word.
    pub before: u64,
}

/// One pixel's accesses and operations (see the [module documentation](self)).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Trace {
    accesses: Vec<Access>,
    /// Instructions so far.
    instructions: u64,
    /// Calls of each routine, in [`Routine::ALL`] order.
    routines: [u64; Routine::COUNT],
    /// Operations counted directly: the words loaded and stored, the intrinsics.
    direct: [u64; OpClass::COUNT],
    /// The totals [`Trace::catch_up`] was last given, by class.
    seen: [u64; OpClass::COUNT],
}

impl Trace {
    pub fn new() -> Trace {
        Trace::default()
    }

    /// One call of `routine`.
    #[inline]
    pub fn routine(&mut self, routine: Routine) {
        self.routines[routine as usize] += 1;
        self.instructions += INSTRUCTIONS[routine as usize];
    }

    /// `n` operations of `class` that are not memory accesses (`trax_rand`, an atomic, ...).
    #[inline]
    pub fn op(&mut self, class: OpClass, n: u64) {
        self.direct[class.index()] += n;
        self.instructions += n;
    }

    /// Brings the count of `class` (an intrinsic counted elsewhere, like `trax_rand`) up to
    /// `total` for the pixel: the operations since the last call issue before whatever is
    /// recorded next.
    #[inline]
    pub fn catch_up(&mut self, class: OpClass, total: u64) {
        let seen = &mut self.seen[class.index()];
        let new = total.saturating_sub(*seen);
        *seen = (*seen).max(total);
        self.direct[class.index()] += new;
        self.instructions += new;
    }

    /// A load of `words` consecutive words from `addr`.
    #[inline]
    pub fn load(&mut self, addr: u32, words: u32) {
        self.access(addr, words, false);
    }

    /// A store of `words` consecutive words from `addr`.
    #[inline]
    pub fn store(&mut self, addr: u32, words: u32) {
        self.access(addr, words, true);
    }

    #[inline]
    fn access(&mut self, addr: u32, words: u32, store: bool) {
        self.accesses.push(Access { addr, words, store, before: self.instructions });
        let class = if store { OpClass::Store } else { OpClass::Load };
        self.direct[class.index()] += words as u64;
        self.instructions += words as u64;
    }

    /// The accesses, in program order.
    pub fn accesses(&self) -> &[Access] {
        &self.accesses
    }

    /// Instructions in all (every operation counts one).
    pub fn instructions(&self) -> u64 {
        self.instructions
    }

    /// Calls of `routine`.
    pub fn calls(&self, routine: Routine) -> u64 {
        self.routines[routine as usize]
    }

    /// The operations by class: the routines' mixes times their calls, plus the direct counts.
    pub fn op_counts(&self) -> OpCounts {
        let mut counts = OpCounts::default();
        for class in OpClass::ALL {
            let mut n = self.direct[class.index()];
            for (routine, &calls) in Routine::ALL.iter().zip(&self.routines) {
                n += calls * routine.mix().get(class) as u64;
            }
            counts.add(class, n);
        }
        counts
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mixes_have_the_documented_sizes() {
        assert_eq!(Routine::CameraRay.mix().total(), 21);
        assert_eq!(Routine::BoxTest.mix().total(), 26);
        assert_eq!(Routine::TriangleTest.mix().total(), 69);
        assert_eq!(Routine::TraversalPop.mix().get(OpClass::Other), 3);
        for (k, r) in Routine::ALL.iter().enumerate() {
            assert_eq!(*r as usize, k);
            assert!(r.mix().total() > 0);
            assert_eq!(r.mix().get(OpClass::Load), 0, "loads are counted where they happen");
        }
    }

    #[test]
    fn accesses_are_stamped_with_the_instructions_before_them() {
        let mut t = Trace::new();
        t.op(FPADD, 2);
        t.load(100, 3);
        t.routine(Routine::BoxTest);
        t.store(7, 1);
        let a = t.accesses();
        assert_eq!(a[0], Access { addr: 100, words: 3, store: false, before: 2 });
        assert_eq!(a[1], Access { addr: 7, words: 1, store: true, before: 2 + 3 + 26 });
        // Two trax_rand calls counted elsewhere, taken in before the next record.
        t.catch_up(FPADD, 2);
        t.load(9, 1);
        t.catch_up(FPADD, 2);
        assert_eq!(t.accesses()[2].before, 2 + 3 + 26 + 1 + 2);
        let ops = t.op_counts();
        assert_eq!(ops.total(), t.instructions());
        assert_eq!(t.instructions(), 2 + 3 + 26 + 1 + 2 + 1);
        assert_eq!((ops.loads, ops.stores), (4, 1));
        assert_eq!(ops.units[UnitClass::FpAdd], 2 + 6 + 2);
        assert_eq!(ops.units[UnitClass::FpMin], 12);
    }
}
