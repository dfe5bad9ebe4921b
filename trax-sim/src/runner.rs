//! The runner: hands pixels to simulated hardware threads and runs them on the host's cores.
//!
//! A TRaX program's threads all run `for (p = atomicinc(0); p < W*H; p = atomicinc(0))`.
//! With every thread advancing at the same rate, that loop gives pixel `p` to hardware thread
//! `p mod T` (T = all threads on the chip); the runner makes exactly that assignment, so
//! `trax_getid` answers are reproducible. Pixels are then shaded in parallel on the host
//! (rayon), in blocks; each pixel draws its random numbers from its own `(seed, pixel)` stream
//! and its statistics are summed in pixel order, so the framebuffer and the report are the
//! same at any host thread count.
//!
//! A timed run ([`run_timed`]) shades the same pixels the same way, recording each one's
//! [`Trace`], and replays the traces in pixel order on a [`TimingModel`]: the framebuffer and
//! the statistics are those of an untimed run, and the model's numbers too are the same at any
//! host thread count.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use rayon::prelude::*;

use crate::context::{HardwareThread, KernelFault, Pixel, ThreadContext};
use crate::machine::Machine;
use crate::stats::Stats;
use crate::timing::model::TimingModel;
use crate::timing::trace::Trace;

/// A kernel shades one pixel: the body of the lecture's "for each pixel (i, j)".
///
/// A kernel may make several passes over the image (a filter that splats samples into
/// neighbouring pixels stores them in pass 0 and gathers them in pass 1): pass `k + 1` starts
/// when pass `k` has finished for every pixel, as after a TRaX whole-chip `barrier`. Data
/// between passes lives in the heap the kernel asks for.
pub trait Kernel: Sync {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel);

    /// Passes over the image (at least 1).
    fn passes(&self) -> usize {
        1
    }

    /// Pass `pass` for `pixel`; pass 0 is [`Kernel::shade`].
    fn shade_pass(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel, pass: usize) {
        debug_assert_eq!(pass, 0, "a one-pass kernel runs pass 0 only");
        self.shade(ctx, pixel)
    }

    /// Heap words the kernel needs with these settings (see [`crate::layout::Settings::heap_words`]):
    /// for any run of at most `settings.num_samples` samples a pixel.
    fn heap_words(&self, _settings: &crate::layout::Settings) -> u64 {
        0
    }

    /// What the kernel's own counters ([`Stats::kernel`]) say, as lines for the report after a
    /// render; `None` if it keeps none.
    fn report(&self, _stats: &Stats) -> Option<String> {
        None
    }
}

impl<F> Kernel for F
where
    F: Fn(&mut ThreadContext<'_>, Pixel) + Sync,
{
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        self(ctx, pixel)
    }
}

/// How to run.
#[derive(Clone, Copy, Debug, Default)]
pub struct RunOptions {
    /// Seed of every pixel's `trax_rand` stream.
    pub seed: u64,
    /// Host threads; `None` for all cores.
    pub threads: Option<usize>,
}

/// Progress so far, for a progress bar.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    pub pixels_done: u64,
    pub pixels_total: u64,
    pub rays: u64,
    pub elapsed: Duration,
}

/// What a finished run gives back.
#[derive(Clone, Debug)]
pub struct RunResult {
    pub stats: Stats,
    /// Everything kernels printed, in pixel order.
    pub output: String,
    pub elapsed: Duration,
    pub host_threads: usize,
}

/// Why a run stopped.
#[derive(Debug)]
pub enum RunError {
    Fault(KernelFault),
    ThreadPool(String),
    /// The cancel flag of [`run_cancellable`] was raised; the framebuffer is incomplete.
    Cancelled,
}

impl std::fmt::Display for RunError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            RunError::Fault(KernelFault::Memory(m)) => write!(f, "{m}"),
            RunError::Fault(KernelFault::TraversalStack { pixel, node }) => {
                write!(f, "pixel (i={}, j={}): BVH traversal stack overflow at node {node}", pixel.0, pixel.1)
            }
            RunError::Fault(KernelFault::ReadOnlyStore { pixel, address, region }) => write!(
                f,
                "pixel (i={}, j={}): store to word {address}, in the {} region (words {}..{}); the scene is \
                 read-only while a kernel runs: store to the framebuffer, the z-buffer or the heap",
                pixel.0, pixel.1, region.kind, region.start, region.end
            ),
            RunError::Fault(KernelFault::Panic { pixel, caught }) => {
                write!(f, "pixel (i={}, j={}): the kernel panicked", pixel.0, pixel.1)?;
                if let Some(at) = &caught.location {
                    write!(f, " at {at}")?;
                }
                write!(f, ": {}", caught.message)
            }
            RunError::ThreadPool(e) => write!(f, "cannot start the host threads: {e}"),
            RunError::Cancelled => write!(f, "the render was interrupted"),
        }
    }
}

impl std::error::Error for RunError {}

/// Pixels per block of host work.
const BLOCK: u64 = 64;

/// The hardware thread that TRaX's `atomicinc(0)` loop gives pixel `p`.
pub fn hardware_thread(machine: &Machine, p: u64) -> HardwareThread {
    let hw = machine.settings().hardware;
    let t = (p % hw.total_threads() as u64) as u32;
    let per_tm = hw.threads_per_tm();
    let tm_global = t / per_tm;
    HardwareThread { thread: t % per_tm, core: tm_global, l2: tm_global / hw.num_tms }
}

/// Runs `kernel` over every pixel. `progress` is called after each block.
pub fn run(
    machine: &Machine,
    kernel: &dyn Kernel,
    options: &RunOptions,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
) -> Result<RunResult, RunError> {
    run_cancellable(machine, kernel, options, progress, &AtomicBool::new(false))
}

/// [`run`], stopping early with [`RunError::Cancelled`] once `cancel` is raised (from a Ctrl-C
/// handler, say): blocks not yet started are skipped, so the run ends within one block's time.
pub fn run_cancellable(
    machine: &Machine,
    kernel: &dyn Kernel,
    options: &RunOptions,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
    cancel: &AtomicBool,
) -> Result<RunResult, RunError> {
    let partial = run_blocks(machine, kernel, options, progress, cancel, None)?;
    if partial.done.iter().all(|&d| d) { Ok(partial.result) } else { Err(RunError::Cancelled) }
}

/// Pixels a block of the runner's work: block `b` is pixels `64·b .. 64·(b + 1)` in raster
/// order (`p = i·W + j`), the last block shorter.
pub const BLOCK_PIXELS: u64 = BLOCK;

/// The blocks of a `width` x `height` image.
pub fn blocks(width: u32, height: u32) -> usize {
    (width as u64 * height as u64).div_ceil(BLOCK) as usize
}

/// A run that may have covered only some blocks of the image.
#[derive(Clone, Debug)]
pub struct PartialRun {
    pub result: RunResult,
    /// Per block ([`blocks`]), whether its pixels were shaded (all of them, in every pass).
    pub done: Vec<bool>,
}

/// Runs `kernel` over the blocks `selected` marks (every block if `None`), stopping early once
/// `cancel` is raised, and says which blocks were shaded. A block's pixels get the same values
/// whichever other blocks run, since every pixel has its own random stream: a run of some
/// blocks and a later run of the others together make the run of all.
///
/// A kernel of one pass keeps the blocks it finished before `cancel`. A kernel of several
/// passes (a splatting filter writes into its neighbours' pixels) either finishes every pass
/// of every selected block or returns [`RunError::Cancelled`].
pub fn run_blocks(
    machine: &Machine,
    kernel: &dyn Kernel,
    options: &RunOptions,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
    cancel: &AtomicBool,
    selected: Option<&[bool]>,
) -> Result<PartialRun, RunError> {
    let pool = thread_pool(options)?;
    let host_threads = pool.current_num_threads();
    let decoded = crate::bvh::Decoded::new(machine);

    let (w, h) = (machine.width() as u64, machine.height() as u64);
    let pixels = w * h;
    let passes = kernel.passes().max(1) as u64;
    let total = pixels * passes;
    let blocks_per_pass = pixels.div_ceil(BLOCK);
    let wanted = |local: u64| selected.is_none_or(|sel| sel.get(local as usize).copied().unwrap_or(false));
    let total = if selected.is_some() {
        (0..blocks_per_pass).filter(|&b| wanted(b)).map(|b| ((b + 1) * BLOCK).min(pixels) - b * BLOCK).sum::<u64>()
            * passes
    } else {
        total
    };
    // Blocks finished, in the last pass run.
    let finished: Vec<AtomicBool> = (0..blocks_per_pass).map(|_| AtomicBool::new(false)).collect();
    // The lowest block that faulted: blocks after it are skipped, blocks before it still run,
    // so the error reported is the first fault in pixel order whatever the scheduling.
    let first_fault = AtomicU64::new(u64::MAX);
    // Whether a block was left out because of `cancel`.
    let skipped = AtomicBool::new(false);
    let done = AtomicU64::new(0);
    let rays = AtomicU64::new(0);
    let start = Instant::now();

    let mut results: Vec<(Stats, String, Option<KernelFault>)> = Vec::new();
    for pass in 0..passes {
        let first_block = pass * blocks_per_pass;
        let pass_results: Vec<(Stats, String, Option<KernelFault>)> = pool.install(|| {
            (first_block..first_block + blocks_per_pass)
                .into_par_iter()
                .map(|b| {
                    let mut stats = Stats::default();
                    let mut output = String::new();
                    if b > first_fault.load(Ordering::Relaxed) {
                        return (stats, output, None);
                    }
                    let local = b - first_block;
                    if !wanted(local) {
                        return (stats, output, None);
                    }
                    if cancel.load(Ordering::Relaxed) {
                        skipped.store(true, Ordering::Relaxed);
                        return (stats, output, None);
                    }
                    let range = local * BLOCK..((local + 1) * BLOCK).min(pixels);
                    let n = range.end - range.start;
                    for p in range {
                        let pixel = Pixel { i: (p / w) as u32, j: (p % w) as u32 };
                        let hw = hardware_thread(machine, p);
                        let mut ctx = ThreadContext::new(machine, &decoded, None, pixel, hw, options.seed, pass);
                        shade(kernel, &mut ctx, pixel, pass);
                        ctx.stats.pixels += (pass == 0) as u64;
                        stats.merge(&ctx.stats);
                        output.push_str(&ctx.output);
                        if let Some(fault) = ctx.fault {
                            first_fault.fetch_min(b, Ordering::Relaxed);
                            return (stats, output, Some(fault));
                        }
                    }
                    finished[local as usize].store(true, Ordering::Relaxed);
                    let d = done.fetch_add(n, Ordering::Relaxed) + n;
                    let r = rays.fetch_add(stats.rays.total(), Ordering::Relaxed) + stats.rays.total();
                    if let Some(report) = progress {
                        report(Progress { pixels_done: d, pixels_total: total, rays: r, elapsed: start.elapsed() });
                    }
                    (stats, output, None)
                })
                .collect()
        });
        let faulted = pass_results.iter().any(|r| r.2.is_some());
        results.extend(pass_results);
        if faulted {
            break;
        }
        if skipped.load(Ordering::Relaxed) {
            if passes > 1 {
                return Err(RunError::Cancelled);
            }
            break;
        }
        if pass + 1 < passes {
            for f in &finished {
                f.store(false, Ordering::Relaxed);
            }
        }
    }

    let mut stats = Stats::default();
    let mut output = String::new();
    for (s, o, fault) in results {
        if let Some(fault) = fault {
            return Err(RunError::Fault(fault));
        }
        stats.merge(&s);
        output.push_str(&o);
    }
    set_pixel_counter(machine);
    let done = finished.into_iter().map(AtomicBool::into_inner).collect();
    Ok(PartialRun { result: RunResult { stats, output, elapsed: start.elapsed(), host_threads }, done })
}

/// Pass `pass` of `kernel` on `pixel`; a panic in the kernel becomes the pixel's fault (the
/// first: a fault before it, say a load out of memory that the kernel went on from, stays).
fn shade(kernel: &dyn Kernel, ctx: &mut ThreadContext<'_>, pixel: Pixel, pass: u64) {
    if let Err(caught) = crate::panics::shade_caught(|| kernel.shade_pass(ctx, pixel, pass as usize))
        && ctx.fault.is_none()
    {
        ctx.fault = Some(KernelFault::Panic { pixel: (pixel.i, pixel.j), caught });
    }
}

/// The pool of `options.threads` host threads (all cores if `None`).
fn thread_pool(options: &RunOptions) -> Result<rayon::ThreadPool, RunError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(n) = options.threads {
        builder = builder.num_threads(n);
    }
    builder.build().map_err(|e| RunError::ThreadPool(e.to_string()))
}

/// Pass `pass` of `kernel` on pixel `p` (raster order) in a timed run (`kinds` is the run's
/// [`crate::context::traced_kinds`]): what it counted, printed and recorded.
fn shade_traced(
    machine: &Machine,
    decoded: &crate::bvh::Decoded,
    kinds: &[u8],
    kernel: &dyn Kernel,
    seed: u64,
    pass: u64,
    p: u64,
) -> Shaded {
    let w = machine.width() as u64;
    let pixel = Pixel { i: (p / w) as u32, j: (p % w) as u32 };
    let hw = hardware_thread(machine, p);
    let mut ctx = ThreadContext::new(machine, decoded, Some(kinds), pixel, hw, seed, pass);
    shade(kernel, &mut ctx, pixel, pass);
    ctx.stats.pixels += (pass == 0) as u64;
    let trace = ctx.take_trace().unwrap_or_default();
    Shaded { stats: std::mem::take(&mut ctx.stats), output: std::mem::take(&mut ctx.output), fault: ctx.fault, trace }
}

/// Each hardware thread's last atomicinc(0) found the queue empty: global register 0 ends at
/// `W·H + T`.
fn set_pixel_counter(machine: &Machine) {
    let pixels = machine.width() as u64 * machine.height() as u64;
    machine.globals().set(0, (pixels + machine.settings().hardware.total_threads() as u64).min(i32::MAX as u64) as i32);
}

/// The most pixels a chunk of a timed run holds: shaded in parallel, then replayed in pixel
/// order. Two chunks are alive at once (one replayed while the next is shaded).
pub const TIMED_CHUNK: u64 = 256;

/// Samples whose traces a chunk holds at most. A sample of a path tracer (step 05, 8 segments)
/// makes some 150 accesses (a thousand words), 24 bytes each in a trace, so a chunk's traces
/// stay within some 30 MB at any `--num-samples`.
const TIMED_CHUNK_SAMPLES: u64 = 8192;

/// The pixels of a chunk of a timed run of `samples` samples a pixel: [`TIMED_CHUNK`], fewer
/// for many samples (but at least 4). The chunk size changes nothing but the memory: the traces
/// are replayed in pixel order whatever it is.
pub fn timed_chunk(samples: u32) -> u64 {
    (TIMED_CHUNK_SAMPLES / u64::from(samples.max(1))).clamp(4, TIMED_CHUNK)
}

/// One pixel of a timed run, shaded and waiting to be replayed.
struct Shaded {
    stats: Stats,
    output: String,
    fault: Option<KernelFault>,
    trace: Box<Trace>,
}

/// [`run_cancellable`] with the timing model: every pixel is shaded with a [`Trace`], and the
/// traces are replayed on `model` in pixel order, pass after pass (with a
/// [`TimingModel::barrier`] between the passes of a kernel of several; the caches and the
/// threads' clocks carry over). `model.report()` then gives the cycles.
///
/// The pixels of a chunk ([`timed_chunk`]) are shaded in parallel while the chunk before is
/// replayed, so the model sees the same traces in the same order at any host thread count; the
/// framebuffer and the statistics are those of an untimed run. A fault stops the run with the
/// first fault in pixel order; `cancel` stops it between chunks with [`RunError::Cancelled`].
pub fn run_timed(
    machine: &Machine,
    kernel: &dyn Kernel,
    options: &RunOptions,
    model: &mut TimingModel,
    progress: Option<&(dyn Fn(Progress) + Sync)>,
    cancel: &AtomicBool,
) -> Result<RunResult, RunError> {
    let pool = thread_pool(options)?;
    let host_threads = pool.current_num_threads();
    let decoded = crate::bvh::Decoded::new(machine);
    let kinds = crate::context::traced_kinds(machine);
    let pixels = machine.width() as u64 * machine.height() as u64;
    let passes = kernel.passes().max(1) as u64;
    let chunk = timed_chunk(machine.pass_samples());
    let chunks = pixels.div_ceil(chunk);
    let start = Instant::now();
    let mut stats = Stats::default();
    let mut output = String::new();

    let shade_chunk = |pass: u64, c: u64| -> Vec<Shaded> {
        (c * chunk..((c + 1) * chunk).min(pixels))
            .into_par_iter()
            .map(|p| shade_traced(machine, &decoded, &kinds, kernel, options.seed, pass, p))
            .collect()
    };
    // The pixels of a chunk, in pixel order: their counts, their output, their traces.
    let replay = |shaded: Vec<Shaded>, model: &mut TimingModel, stats: &mut Stats, output: &mut String| {
        for s in shaded {
            stats.merge(&s.stats);
            output.push_str(&s.output);
            if let Some(fault) = s.fault {
                return Err(fault);
            }
            model.replay(&s.trace);
        }
        Ok(())
    };

    let mut done = 0;
    for pass in 0..passes {
        if pass > 0 {
            model.barrier();
        }
        let mut pending: Option<Vec<Shaded>> = None;
        for c in 0..=chunks {
            if c < chunks && cancel.load(Ordering::Relaxed) {
                return Err(RunError::Cancelled);
            }
            let (replayed, next) = pool.install(|| {
                rayon::join(
                    || pending.take().map(|shaded| replay(shaded, model, &mut stats, &mut output)),
                    || (c < chunks).then(|| shade_chunk(pass, c)),
                )
            });
            if let Some(Err(fault)) = replayed {
                return Err(RunError::Fault(fault));
            }
            if c > 0 {
                done += ((c * chunk).min(pixels)) - (c - 1) * chunk;
                if let Some(report) = progress {
                    report(Progress {
                        pixels_done: done,
                        pixels_total: pixels * passes,
                        rays: stats.rays.total(),
                        elapsed: start.elapsed(),
                    });
                }
            }
            pending = next;
        }
    }
    set_pixel_counter(machine);
    Ok(RunResult { stats, output, elapsed: start.elapsed(), host_threads })
}
