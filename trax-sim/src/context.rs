//! What a kernel sees: one simulated hardware thread shading one pixel.
//!
//! The intrinsics keep their TRaX names and signatures (`loadf(base, offset)`, `trax_rand()`,
//! `atomicinc(reg)`, ...). The typed views ([`ThreadContext::camera`], [`ThreadContext::bvh`],
//! [`ThreadContext::image`], [`ThreadContext::material`]) are built on those loads and stores,
//! so everything a kernel reads from the scene is counted.
//!
//! An access outside memory does not panic: it records a [`MemoryFault`] (the first one a
//! pixel makes), returns 0, and the runner stops the render with that error.
//!
//! In a timed run ([`crate::runner::run_timed`]) the context also keeps a
//! [`crate::timing::trace::Trace`] of the pixel: every global access in program order
//! and the operations of the intrinsics and of the views' routines, for the timing model. The
//! kernel's own arithmetic is not seen (see [`crate::timing::trace`]).
//!
//! An untimed run pays nothing for this. Every access already looks its word's region up in a
//! per-word table and counts it in an array indexed by the region, with a bounds check; a timed
//! run's table (`traced_kinds`) holds every region index plus `TRACED`, past the end of the
//! counters, so that same bounds check sends each access of a timed run to the out-of-line
//! code that records it. `trax_rand`, the atomics and `printf` are taken into the trace from
//! their counters in [`Stats`] whenever the trace records something.
//!
//! The header's words, which kernels read more than any others, come from the copy the run
//! decoded ([`bvh::Decoded`]; the header is read-only while a kernel runs) and are counted
//! without the table lookup. A timed run's contexts have no copy, so their header loads take
//! the table's path and are traced.

use std::fmt::Write as _;
use std::sync::atomic::{AtomicU32, Ordering};

use glam::Vec3;

use crate::bvh;
use crate::camera;
use crate::layout::{self, header};
use crate::machine::Machine;
use crate::memory::{AccessKind, MemoryFault, Region, RegionKind};
use crate::ray::{Hit, Ray, RayKind};
use crate::rng::TraxRng;
use crate::stats::Stats;
use crate::timing::UnitClass;
use crate::timing::report::OpClass;
use crate::timing::trace::{Routine, Trace};

/// A pixel: row `i` (0 at the bottom of the image), column `j`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Pixel {
    pub i: u32,
    pub j: u32,
}

/// Where a simulated hardware thread sits on the chip.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct HardwareThread {
    /// Index inside its TM (`trax_getid(1)`).
    pub thread: u32,
    /// Globally unique TM index (`trax_getid(2)`).
    pub core: u32,
    /// L2 group (`trax_getid(3)`).
    pub l2: u32,
}

/// Why a pixel's run went wrong.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum KernelFault {
    Memory(MemoryFault),
    /// The BVH at the given node is deeper than the traversal stack.
    TraversalStack {
        pixel: (u32, u32),
        node: u32,
    },
    /// A store to scene data, which is read-only while a kernel runs
    /// ([`RegionKind::is_scene`]).
    ReadOnlyStore {
        pixel: (u32, u32),
        address: u32,
        region: Region,
    },
    /// The kernel panicked (an index out of range, a `todo!()`): what it said and where
    /// ([`crate::panics`]).
    Panic {
        pixel: (u32, u32),
        caught: crate::panics::Caught,
    },
}

/// Added to every entry of a timed run's region table, to reach past [`RegionKind::COUNT`].
pub(crate) const TRACED: u8 = 128;

const _: () = assert!(RegionKind::COUNT < TRACED as usize);

/// The region table of a timed run: per word of `machine`'s memory, its
/// [`RegionKind::index`] plus [`TRACED`] (see the [module documentation](self)).
pub(crate) fn traced_kinds(machine: &Machine) -> Box<[u8]> {
    let kinds = machine.regions().kinds();
    let unassigned = RegionKind::Unassigned.index() as u8;
    (0..machine.memory().len()).map(|a| kinds.get(a).copied().unwrap_or(unassigned) + TRACED).collect()
}

/// The state of one simulated thread while it shades one pixel.
pub struct ThreadContext<'m> {
    machine: &'m Machine,
    /// The BVH nodes and triangles of `machine`, decoded when the run started.
    decoded: &'m bvh::Decoded,
    /// Per word, its region's [`RegionKind::index`]: `machine`'s own table, or in a timed run
    /// [`traced_kinds`].
    kinds: &'m [u8],
    /// `machine`'s memory words.
    words: &'m [AtomicU32],
    /// The header's words as the run decoded them ([`bvh::Decoded`]); empty in a timed run,
    /// whose every load goes through `kinds`.
    header: &'m [u32],
    pixel: Pixel,
    hw: HardwareThread,
    rng: TraxRng,
    pub(crate) stats: Stats,
    pub(crate) fault: Option<KernelFault>,
    pub(crate) output: String,
    /// The BVH traversal's stack: nodes still to visit, with where the ray enters them.
    pub(crate) traversal_stack: Box<[(u32, u32, f32)]>,
    /// The pixel's accesses and operations, in a timed run only.
    pub(crate) trace: Option<Box<Trace>>,
}

impl<'m> ThreadContext<'m> {
    /// A context for `pixel`. `traced` (a timed run) is the table of [`traced_kinds`], and
    /// the context records a trace; `None` for an untimed run.
    #[inline]
    pub(crate) fn new(
        machine: &'m Machine,
        decoded: &'m bvh::Decoded,
        traced: Option<&'m [u8]>,
        pixel: Pixel,
        hw: HardwareThread,
        seed: u64,
        pass: u64,
    ) -> Self {
        let index = pixel.i as u64 * machine.width() as u64 + pixel.j as u64;
        ThreadContext {
            machine,
            decoded,
            kinds: traced.unwrap_or(machine.regions().kinds()),
            words: machine.memory().words(),
            header: if traced.is_some() { &[] } else { &decoded.header },
            pixel,
            hw,
            rng: TraxRng::for_pixel_pass(seed, index, pass),
            stats: Stats::default(),
            fault: None,
            output: String::new(),
            traversal_stack: Box::default(),
            trace: traced.map(|_| Box::default()),
        }
    }

    /// The trace of a timed run, brought up to date with the operations counted in
    /// [`Stats`] (`trax_rand`, atomics, `printf`) since it last recorded something.
    #[inline]
    pub(crate) fn trace_mut(&mut self) -> Option<&mut Trace> {
        let trace = self.trace.as_deref_mut()?;
        let s = &self.stats;
        trace.catch_up(OpClass::Unit(UnitClass::FpAdd), s.trax_rand_calls);
        trace.catch_up(OpClass::Atomic, s.atomic_ops);
        trace.catch_up(OpClass::Unit(UnitClass::Debug), s.printf_calls);
        Some(trace)
    }

    /// The finished trace of a timed run.
    pub(crate) fn take_trace(&mut self) -> Option<Box<Trace>> {
        self.trace_mut();
        self.trace.take()
    }

    /// Counts one call of `routine` in a timed run.
    #[inline]
    pub(crate) fn routine(&mut self, routine: Routine) {
        if self.trace.is_some() {
            self.trace_routine(routine);
        }
    }

    #[cold]
    #[inline(never)]
    fn trace_routine(&mut self, routine: Routine) {
        if let Some(t) = self.trace_mut() {
            t.routine(routine);
        }
    }

    /// The [`RegionKind::index`] of `addr`'s region, plus [`TRACED`] in a timed run.
    #[inline(always)]
    fn kind(&self, addr: u32) -> usize {
        self.kinds.get(addr as usize).map_or(RegionKind::Unassigned.index(), |&k| k as usize)
    }

    /// Counts the loads of `n` words from `start`, each in its region, and records them in a
    /// timed run's trace: the path of a record that spans regions, and of every load of a
    /// timed run.
    #[cold]
    #[inline(never)]
    fn count_loads_word_by_word(&mut self, start: u32, n: u32) {
        for a in start..start + n {
            self.stats.loads.0[self.kind(a) % TRACED as usize] += 1;
        }
        if let Some(t) = self.trace_mut() {
            t.load(start, n);
        }
    }

    pub(crate) fn decoded(&self) -> &'m bvh::Decoded {
        self.decoded
    }

    /// The pixel this thread is shading.
    pub fn pixel(&self) -> Pixel {
        self.pixel
    }

    /// The first fault this pixel made, if any.
    pub fn fault(&self) -> Option<&KernelFault> {
        self.fault.as_ref()
    }

    fn fail(&mut self, access: AccessKind, address: i64) {
        if self.fault.is_none() {
            let memory = self.machine.memory();
            self.fault = Some(KernelFault::Memory(MemoryFault {
                pixel: (self.pixel.i, self.pixel.j),
                access,
                address,
                memory_words: memory.len(),
                nearest: self.machine.regions().nearest(address),
            }));
        }
    }

    pub(crate) fn fail_traversal(&mut self, node: u32) {
        if self.fault.is_none() {
            self.fault = Some(KernelFault::TraversalStack { pixel: (self.pixel.i, self.pixel.j), node });
        }
    }

    #[inline]
    fn load(&mut self, base: i32, offset: i32) -> u32 {
        let addr = base as i64 + offset as i64;
        // The header, read-only while a kernel runs, from the run's copy: the same word and the
        // same count, without the region lookup.
        if let Some(&w) = usize::try_from(addr).ok().and_then(|a| self.header.get(a)) {
            self.stats.loads.0[RegionKind::Header.index()] += 1;
            return w;
        }
        // Any other word of a region, counted in it; the rest (a timed run's, a word the
        // region table does not cover, an address outside memory) out of line.
        if let Ok(i) = usize::try_from(addr)
            && let (Some(w), Some(&kind)) = (self.words.get(i), self.kinds.get(i))
            && let Some(n) = self.stats.loads.0.get_mut(kind as usize)
        {
            *n += 1;
            return w.load(Ordering::Relaxed);
        }
        self.load_elsewhere(addr)
    }

    #[cold]
    #[inline(never)]
    fn load_elsewhere(&mut self, addr: i64) -> u32 {
        match self.machine.memory().get(addr) {
            Some(w) => {
                self.count_loads_word_by_word(addr as u32, 1);
                w
            }
            None => {
                self.fail(AccessKind::Load, addr);
                0
            }
        }
    }

    #[inline]
    fn store(&mut self, value: u32, base: i32, offset: i32) {
        let addr = base as i64 + offset as i64;
        let Ok(at) = u32::try_from(addr) else {
            return self.fail(AccessKind::Store, addr);
        };
        if (at as usize) >= self.machine.memory().len() {
            return self.fail(AccessKind::Store, addr);
        }
        let kind = self.kind(at);
        match RegionKind::ALL.get(kind) {
            Some(region) => {
                if region.is_scene() {
                    return self.fail_read_only(at);
                }
                self.machine.memory().set(addr, value);
                self.stats.stores.0[kind] += 1;
            }
            None => self.store_traced(at, value),
        }
    }

    /// [`ThreadContext::store`] in a timed run: the same, and recorded.
    #[cold]
    #[inline(never)]
    fn store_traced(&mut self, at: u32, value: u32) {
        let kind = self.kind(at) % TRACED as usize;
        if RegionKind::ALL[kind].is_scene() {
            return self.fail_read_only(at);
        }
        self.machine.memory().set(at as i64, value);
        self.stats.stores.0[kind] += 1;
        if let Some(t) = self.trace_mut() {
            t.store(at, 1);
        }
    }

    #[cold]
    #[inline(never)]
    fn fail_read_only(&mut self, address: u32) {
        if self.fault.is_none() {
            let region = self.machine.regions().region_at(address);
            self.fault = Some(KernelFault::ReadOnlyStore { pixel: (self.pixel.i, self.pixel.j), address, region });
        }
    }

    /// `N` consecutive words from `addr` (a record), counted as `N` loads: of one region when
    /// the first and last word lie in the same region (regions are contiguous), word by word
    /// otherwise. `None` (and a fault) if the record leaves memory.
    #[inline]
    pub(crate) fn load_record<const N: usize>(&mut self, addr: i64) -> Option<[u32; N]> {
        if let Ok(i) = usize::try_from(addr)
            && let Some(words) = i.checked_add(N).and_then(|end| self.words.get(i..end))
            && let (Some(&first), Some(&last)) = (self.kinds.get(i), self.kinds.get(i + N - 1))
            && first == last
            && first as usize != RegionKind::Unassigned.index()
            && let Some(n) = self.stats.loads.0.get_mut(first as usize)
        {
            *n += N as u64;
            return Some(std::array::from_fn(|k| words[k].load(Ordering::Relaxed)));
        }
        self.load_record_elsewhere(addr)
    }

    #[cold]
    #[inline(never)]
    fn load_record_elsewhere<const N: usize>(&mut self, addr: i64) -> Option<[u32; N]> {
        match self.machine.memory().get_n::<N>(addr) {
            Some(words) => {
                self.count_loads_word_by_word(addr as u32, N as u32);
                Some(words)
            }
            None => {
                self.fail_record(addr, N);
                None
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn fail_record(&mut self, addr: i64, n: usize) {
        let bad = (addr..addr + n as i64).find(|&a| self.machine.memory().get(a).is_none()).unwrap_or(addr);
        self.fail(AccessKind::Load, bad);
    }

    /// Three floats from `base + offset`, counted as three loads.
    #[inline]
    fn vec3_at(&mut self, base: i32, offset: i32) -> Vec3 {
        let w = self.load_record::<3>(base as i64 + offset as i64).unwrap_or([0; 3]);
        vec3(&w)
    }

    // ---- TRaX intrinsics -------------------------------------------------------------------

    /// `mem[base + offset]` as an int.
    #[inline]
    pub fn loadi(&mut self, base: i32, offset: i32) -> i32 {
        self.load(base, offset) as i32
    }

    /// `mem[base + offset]` as a float. `loadf(0, 2)` is 1/width.
    #[inline]
    pub fn loadf(&mut self, base: i32, offset: i32) -> f32 {
        f32::from_bits(self.load(base, offset))
    }

    /// `mem[base + offset] = value`.
    #[inline]
    pub fn storei(&mut self, value: i32, base: i32, offset: i32) {
        self.store(value as u32, base, offset);
    }

    /// `mem[base + offset] = value`.
    #[inline]
    pub fn storef(&mut self, value: f32, base: i32, offset: i32) {
        self.store(value.to_bits(), base, offset);
    }

    /// Uniform in [0, 1), from this pixel's stream.
    #[inline]
    pub fn trax_rand(&mut self) -> f32 {
        self.stats.trax_rand_calls += 1;
        self.rng.next_f32()
    }

    /// Adds `n` to the kernel's own counter `slot` (0 to [`crate::stats::KERNEL_COUNTERS`] - 1;
    /// other slots are ignored). A host-side tally for the report, like a simulator's
    /// performance counter: it costs the kernel nothing and is not a memory access.
    #[inline]
    pub fn count(&mut self, slot: usize, n: u64) {
        if let Some(c) = self.stats.kernel.0.get_mut(slot) {
            *c += n;
        }
    }

    /// Returns the old value of global register `reg`, then adds 1. Register 0 belongs to the
    /// runner's pixel loop.
    pub fn atomicinc(&mut self, reg: i32) -> i32 {
        self.stats.atomic_ops += 1;
        self.machine.globals().inc(reg)
    }

    /// Returns the old value of global register `reg`, then subtracts 1.
    pub fn atomicdec(&mut self, reg: i32) -> i32 {
        self.stats.atomic_ops += 1;
        self.machine.globals().dec(reg)
    }

    pub fn global_reg_read(&mut self, reg: i32) -> i32 {
        self.stats.atomic_ops += 1;
        self.machine.globals().read(reg)
    }

    pub fn global_reg_set(&mut self, reg: i32, value: i32) {
        self.stats.atomic_ops += 1;
        self.machine.globals().set(reg, value)
    }

    /// `trax_getid(1)`: thread index inside its TM; `2`: TM (core) id; `3`: L2 id.
    ///
    /// The answer is the thread of the runner's fixed assignment (pixel `p` on thread
    /// `p mod T`, see [`crate::runner::hardware_thread`]), in a timed run too: there the pixels
    /// are shaded before the timing model decides which simulated thread replays them, so the
    /// model's thread may differ (it does not count this call either).
    pub fn trax_getid(&self, n: i32) -> i32 {
        match n {
            1 => self.hw.thread as i32,
            2 => self.hw.core as i32,
            3 => self.hw.l2 as i32,
            _ => 0,
        }
    }

    /// TRaX `printf`, captured: the runner prints it after the render, prefixed by the thread
    /// and pixel, in pixel order. Use with `format_args!`, or the [`trax_printf!`](crate::trax_printf) macro.
    pub fn printf(&mut self, args: std::fmt::Arguments<'_>) {
        self.stats.printf_calls += 1;
        let _ = write!(
            self.output,
            "<Thread: {}.{} pixel ({}, {})> {}",
            self.hw.core, self.hw.thread, self.pixel.i, self.pixel.j, args
        );
        if !self.output.ends_with('\n') {
            self.output.push('\n');
        }
    }

    // ---- Scene views -----------------------------------------------------------------------

    /// Image width (`loadi(0, 1)`).
    #[inline]
    pub fn width(&mut self) -> i32 {
        self.loadi(0, header::XRES)
    }

    /// Image height (`loadi(0, 4)`).
    #[inline]
    pub fn height(&mut self) -> i32 {
        self.loadi(0, header::YRES)
    }

    /// Samples a pixel this run takes (`loadi(0, 17)`): `--num-samples`, or in a render in
    /// passes the pass's ([`Machine::pass_samples`](crate::machine::Machine::pass_samples)).
    #[inline]
    pub fn num_samples(&mut self) -> i32 {
        self.loadi(0, header::NUM_SAMPLES)
    }

    /// Maximum ray depth (`loadi(0, 16)`, `--ray-depth`).
    #[inline]
    pub fn ray_depth(&mut self) -> i32 {
        self.loadi(0, header::RAY_DEPTH)
    }

    /// Self-intersection epsilon (`loadf(0, 18)`, `--epsilon`).
    #[inline]
    pub fn epsilon(&mut self) -> f32 {
        self.loadf(0, header::EPSILON)
    }

    /// Reads three consecutive floats, counted as three `loadf`s.
    #[inline]
    pub fn load_vec3(&mut self, base: i32, offset: i32) -> Vec3 {
        self.vec3_at(base, offset)
    }

    /// Background colour (word 11; TRaX hard-codes white).
    #[inline]
    pub fn background(&mut self) -> Vec3 {
        let bg = self.loadi(0, header::START_BG);
        self.vec3_at(bg, 0)
    }

    /// The camera block (word 10).
    #[inline]
    pub fn camera(&mut self) -> CameraView<'_, 'm> {
        let base = self.loadi(0, header::START_CAMERA);
        CameraView { ctx: self, base }
    }

    /// The BVH (word 8) with its triangles.
    #[inline]
    pub fn bvh(&mut self) -> BvhView<'_, 'm> {
        BvhView { ctx: self }
    }

    /// The framebuffer (word 7).
    #[inline]
    pub fn image(&mut self) -> ImageView<'_, 'm> {
        ImageView { ctx: self }
    }

    /// Material `id`: its 25 TRaX words and its emission.
    #[inline]
    pub fn material(&mut self, id: u32) -> Material {
        let base = self.material_base(id);
        let emission = self.loadi(0, header::START_EMISSION) + 3 * id as i32;
        // words 0-9: illum, ka, kd, ks
        let w = self.load_record::<10>(base as i64).unwrap_or([0; 10]);
        Material {
            illum: w[0] as i32,
            ka: vec3(&w[1..4]),
            kd: vec3(&w[4..7]),
            ks: vec3(&w[7..10]),
            ni: self.loadf(base, 16),
            emission: self.vec3_at(emission, 0),
        }
    }

    /// Material `id`'s diffuse colour alone (its words 4-6): [`Material::kd`] in 4 loads rather than 16.
    #[inline]
    pub fn material_kd(&mut self, id: u32) -> Vec3 {
        let base = self.material_base(id);
        self.vec3_at(base, 4)
    }

    /// Material `id`'s emission alone: [`Material::emission`] in 4 loads rather than 16.
    #[inline]
    pub fn material_emission(&mut self, id: u32) -> Vec3 {
        let emission = self.loadi(0, header::START_EMISSION) + 3 * id as i32;
        self.vec3_at(emission, 0)
    }

    /// The address of material `id`'s 25 words (a header load).
    #[inline]
    fn material_base(&mut self, id: u32) -> i32 {
        self.loadi(0, header::START_MATLS) + (layout::MATERIAL_WORDS as i32) * id as i32
    }

    /// The point light: position (3 words at word 12's address) and, our extension, intensity
    /// in the next 3 words.
    #[inline]
    pub fn light(&mut self) -> Light {
        let base = self.loadi(0, header::START_LIGHT);
        Light { position: self.vec3_at(base, 0), intensity: self.vec3_at(base, 3) }
    }

    /// The point light's intensity alone: [`Light::intensity`] in 4 loads rather than 7.
    #[inline]
    pub fn light_intensity(&mut self) -> Vec3 {
        let base = self.loadi(0, header::START_LIGHT);
        self.vec3_at(base, 3)
    }

    /// The emitter list (ours): its address and the number of emissive triangles, from words
    /// 6 and 7 of the light region. Entry `k` is 2 words at `address + 2k`: the triangle's
    /// address, and the total area of emitters `0..=k`.
    #[inline]
    pub fn emitters(&mut self) -> (i32, i32) {
        let base = self.loadi(0, header::START_LIGHT);
        (self.loadi(base, 6), self.loadi(base, 7))
    }
}

impl crate::rng::Uniform for ThreadContext<'_> {
    /// `trax_rand()`.
    #[inline]
    fn uniform(&mut self) -> f32 {
        self.trax_rand()
    }
}

/// A material as a kernel reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    pub illum: i32,
    pub ka: Vec3,
    pub kd: Vec3,
    pub ks: Vec3,
    pub ni: f32,
    /// Emitted radiance (MTL `Ke`).
    pub emission: Vec3,
}

/// The point light as a kernel reads it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Light {
    pub position: Vec3,
    pub intensity: Vec3,
}

/// The camera, read from its block in memory.
pub struct CameraView<'c, 'm> {
    ctx: &'c mut ThreadContext<'m>,
    base: i32,
}

impl CameraView<'_, '_> {
    /// The pinhole ray through image-plane point (x, y), each in [-1, 1] (x to the right,
    /// y up): `origin = eye`, `dir = norm(gaze + U·x + V·y)`.
    #[inline]
    pub fn make_ray(self, x: f32, y: f32) -> Ray {
        let ctx = self.ctx;
        ctx.stats.samples += 1;
        ctx.routine(Routine::CameraRay);
        let eye = ctx.vec3_at(self.base, camera::EYE);
        let gaze = ctx.vec3_at(self.base, camera::GAZE);
        let u = ctx.vec3_at(self.base, camera::U);
        let v = ctx.vec3_at(self.base, camera::V);
        Ray::new(eye, (gaze + u * x + v * y).normalize(), RayKind::Camera)
    }

    /// The camera's eye point.
    #[inline]
    pub fn eye(self) -> Vec3 {
        self.ctx.vec3_at(self.base, camera::EYE)
    }
}

/// The BVH, traversed with counted loads.
pub struct BvhView<'c, 'm> {
    ctx: &'c mut ThreadContext<'m>,
}

impl BvhView<'_, '_> {
    /// The closest hit along `ray` in `(ray.t_min, ray.t_max)`.
    #[inline]
    pub fn intersect(self, ray: &Ray) -> Option<Hit> {
        bvh::intersect(self.ctx, ray)
    }

    /// Whether anything lies along `ray` in `(ray.t_min, ray.t_max)`.
    #[inline]
    pub fn occluded(self, ray: &Ray) -> bool {
        bvh::occluded(self.ctx, ray)
    }
}

/// The framebuffer: 3 floats a pixel, row 0 at the bottom.
pub struct ImageView<'c, 'm> {
    ctx: &'c mut ThreadContext<'m>,
}

impl ImageView<'_, '_> {
    /// Writes pixel (i, j)'s colour, unclamped (the PNG writer clamps; the EXR keeps it).
    #[inline]
    pub fn set(self, i: u32, j: u32, color: Vec3) {
        let ctx = self.ctx;
        ctx.routine(Routine::ImageAddress);
        let fb = ctx.loadi(0, header::START_FB);
        let width = ctx.loadi(0, header::XRES);
        let at = fb + 3 * (i as i32 * width + j as i32);
        ctx.storef(color.x, at, 0);
        ctx.storef(color.y, at, 1);
        ctx.storef(color.z, at, 2);
    }
}

#[inline]
fn vec3(w: &[u32]) -> Vec3 {
    Vec3::new(f32::from_bits(w[0]), f32::from_bits(w[1]), f32::from_bits(w[2]))
}

/// `trax_printf!(ctx, "x = {}", x)`: TRaX's `printf`, captured by the runner.
#[macro_export]
macro_rules! trax_printf {
    ($ctx:expr, $($arg:tt)*) => {
        $ctx.printf(format_args!($($arg)*))
    };
}

/// TRaX `min` (FPMIN unit).
#[inline]
pub fn min(a: f32, b: f32) -> f32 {
    a.min(b)
}

/// TRaX `max` (FPMIN unit).
#[inline]
pub fn max(a: f32, b: f32) -> f32 {
    a.max(b)
}

/// TRaX `invsqrt`: `1 / sqrt(x)` (FPINV unit).
#[inline]
pub fn invsqrt(x: f32) -> f32 {
    1.0 / x.sqrt()
}
