//! Functional statistics: exact counts of what a render did.
//!
//! Every count is an integer gathered per pixel and summed, so the totals are the same at any
//! thread count.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use serde::Serialize;

use crate::memory::RegionKind;

/// What a ray is for; set where the ray is made, counted where it is traced.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum RayKind {
    /// From the camera through the image plane.
    Camera,
    /// Toward a light, asking only whether anything is in the way.
    Shadow,
    /// Any other ray: reflections, bounces of a path.
    Secondary,
}

/// Rays traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct RayCounts {
    pub camera: u64,
    pub shadow: u64,
    pub secondary: u64,
}

impl RayCounts {
    pub fn total(&self) -> u64 {
        self.camera + self.shadow + self.secondary
    }
    pub fn add(&mut self, kind: RayKind) {
        match kind {
            RayKind::Camera => self.camera += 1,
            RayKind::Shadow => self.shadow += 1,
            RayKind::Secondary => self.secondary += 1,
        }
    }
}

/// Accesses per memory region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RegionCounts(pub [u64; RegionKind::COUNT]);

impl Default for RegionCounts {
    fn default() -> Self {
        RegionCounts([0; RegionKind::COUNT])
    }
}

impl RegionCounts {
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }
    pub fn get(&self, kind: RegionKind) -> u64 {
        self.0[kind.index()]
    }
    /// The non-zero counts, by region name.
    pub fn by_name(&self) -> BTreeMap<&'static str, u64> {
        RegionKind::ALL.iter().filter(|k| self.0[k.index()] > 0).map(|k| (k.name(), self.0[k.index()])).collect()
    }
}

impl Serialize for RegionCounts {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.by_name().serialize(s)
    }
}

/// The counts of one render (or of one pixel, before they are summed).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Stats {
    pub pixels: u64,
    /// Camera samples: calls of `make_ray`.
    pub samples: u64,
    pub rays: RayCounts,
    pub bvh_nodes_visited: u64,
    pub triangle_tests: u64,
    pub loads: RegionCounts,
    pub stores: RegionCounts,
    pub trax_rand_calls: u64,
    pub atomic_ops: u64,
    pub printf_calls: u64,
    /// A kernel's own counts ([`crate::context::ThreadContext::count`]): what slot `k` means
    /// is the kernel's business ([`crate::runner::Kernel::report`] explains them). Integers, so
    /// that sums do not depend on the order pixels finish in.
    #[serde(skip_serializing_if = "KernelCounters::is_zero")]
    pub kernel: KernelCounters,
}

/// Slots of [`Stats::kernel`].
pub const KERNEL_COUNTERS: usize = 24;

/// A kernel's own counts: [`KERNEL_COUNTERS`] integers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub struct KernelCounters(pub [u64; KERNEL_COUNTERS]);

impl Default for KernelCounters {
    fn default() -> Self {
        KernelCounters([0; KERNEL_COUNTERS])
    }
}

impl KernelCounters {
    pub fn is_zero(&self) -> bool {
        self.0.iter().all(|&n| n == 0)
    }
}

impl Stats {
    pub fn merge(&mut self, o: &Stats) {
        self.pixels += o.pixels;
        self.samples += o.samples;
        self.rays.camera += o.rays.camera;
        self.rays.shadow += o.rays.shadow;
        self.rays.secondary += o.rays.secondary;
        self.bvh_nodes_visited += o.bvh_nodes_visited;
        self.triangle_tests += o.triangle_tests;
        for k in 0..RegionKind::COUNT {
            self.loads.0[k] += o.loads.0[k];
            self.stores.0[k] += o.stores.0[k];
        }
        self.trax_rand_calls += o.trax_rand_calls;
        self.atomic_ops += o.atomic_ops;
        self.printf_calls += o.printf_calls;
        for (a, b) in self.kernel.0.iter_mut().zip(o.kernel.0) {
            *a += b;
        }
    }

    /// The short report printed after a render.
    pub fn report(&self) -> String {
        let mut s = String::new();
        let per = |n: u64, d: u64| if d == 0 { 0.0 } else { n as f64 / d as f64 };
        let _ = writeln!(s, "Functional statistics (exact counts; not a cycle-accurate simulation):");
        let _ = writeln!(s, "   pixels              {}", self.pixels);
        let _ =
            writeln!(s, "   camera samples      {}  ({:.2} per pixel)", self.samples, per(self.samples, self.pixels));
        let _ = writeln!(
            s,
            "   rays traced         {}  (camera {}, shadow {}, secondary {})",
            self.rays.total(),
            self.rays.camera,
            self.rays.shadow,
            self.rays.secondary
        );
        let _ = writeln!(
            s,
            "   BVH nodes visited   {}  ({:.2} per ray)",
            self.bvh_nodes_visited,
            per(self.bvh_nodes_visited, self.rays.total())
        );
        let _ = writeln!(
            s,
            "   triangle tests      {}  ({:.2} per ray)",
            self.triangle_tests,
            per(self.triangle_tests, self.rays.total())
        );
        let _ = writeln!(s, "   trax_rand calls     {}", self.trax_rand_calls);
        if self.atomic_ops > 0 {
            let _ = writeln!(s, "   atomic operations   {}", self.atomic_ops);
        }
        let _ = writeln!(s, "   loads               {}", self.loads.total());
        for (name, n) in self.loads.by_name() {
            let _ = writeln!(s, "      {name:<20} {n}");
        }
        let _ = writeln!(s, "   stores              {}", self.stores.total());
        for (name, n) in self.stores.by_name() {
            let _ = writeln!(s, "      {name:<20} {n}");
        }
        s
    }
}
