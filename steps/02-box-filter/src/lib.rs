//! Step 02: many samples a pixel, and the filters that combine them (slides 9-11).
//!
//! # The goal
//!
//! One random sample a pixel (step 01) is right on average but noisy. This step takes `N`
//! samples a pixel (`--num-samples`, memory word 17) and combines them into the pixel's value:
//! with the box filter, all alike (slides 10-11); with the tent and Gaussian filters, weighted by
//! their distance from the pixel's centre, samples of the neighbouring pixels included (slide 9).
//!
//! # The estimator: the box filter (slides 10-11)
//!
//! The pixel's value is the mean radiance over its footprint `P`, `I = (1/|P|) ∫_P L`. Step 01
//! draws points `X_1 ... X_N` independently with the uniform density `1/|P|` on the footprint;
//! each `L(X_k)` has expectation `I`, and so does their mean:
//!
//! ```text
//! I ≈ (1/N) Σ_k L(X_k)
//! ```
//!
//! Every sample counts the same, which is what *box filter* means. The mean of `N` independent
//! samples has `1/N` of one sample's variance: the noise falls as `1/√N`. The sum of the
//! samples' colours often exceeds 1 before it is divided by `N`, and a bright light makes even
//! the mean exceed 1: the PNG clamps to `0..1` for display (slide 10), the EXR keeps the mean as
//! it is.
//!
//! With jittered samples (step 01's extra credit), `k = ⌊√N⌋` and the `k²` samples, one a
//! stratum, are averaged the same way: `(1/k²) Σ_s L(X_s)`, still with expectation `I`, and with
//! less variance than `k²` independent samples.
//!
//! # Wider filters: tent and Gaussian (slide 9, extra credit)
//!
//! A filter is a weight `w(dx, dy)` of a sample's offset from a pixel's centre, in pixels. A
//! wider filter than the box lets a sample count toward the neighbouring pixels too, with a
//! weight that falls off with its distance from each pixel's centre. Each sample is *splatted*
//! into every pixel its filter footprint covers, and each pixel divides what it received by the
//! sum of the weights:
//!
//! ```text
//! pixel = Σ_s w(X_s - centre) · L(X_s)  /  Σ_s w(X_s - centre)      over the samples s near the pixel
//! ```
//!
//! The filters here are separable, `w(dx, dy) = f(dx) f(dy)`, vanish at and beyond a radius
//! `r`, and integrate to 1 over the plane:
//!
//! - the box: `f = 1` on `[-1/2, 1/2)`, half-open as the pixel is, so that every sample counts
//!   in its own pixel only and the splat gives the plain box filter's image;
//! - the tent: `f(x) = (1 - |x|/r) / r` for `|x| < r`;
//! - the Gaussian: `f(x) = (exp(-x²/2σ²) - exp(-r²/2σ²)) / c` for `|x| < r`: the bell minus its
//!   value at the radius, so that it reaches zero there, and `c` its integral over `(-r, r)`
//!   ([`gaussian_norm`]).
//!
//! On TRaX a thread must not add into another thread's pixel (there is no atomic float add),
//! so the splat runs as two passes over the image ([`SplatFilter`]): pass 0 stores every pixel's
//! samples (offset and colour) in the heap, pass 1 has each pixel gather the samples whose
//! footprint covers it. That is the splat, computed without races, the same at any thread count.
//!
//! # Your part
//!
//! Write the bodies of [`box_filter`] (slides 10-11), and for extra credit
//! [`box_filter_jittered`] and [`Filter::weight`] (slide 9). The library builds the kernels from
//! them ([`kernel`], [`kernel_jittered`], [`TENT`], [`GAUSSIAN`]). The tests are named after
//! what they check: `tests/box_filter.rs` that the box filter averages `num_samples` samples of
//! the pixel and converges to a half-covered pixel's known value, `tests/box_filter_jittered.rs`
//! that the jittered one averages one sample a stratum and is less noisy, and
//! `tests/filter_weight.rs` that the weights have the shapes above, integrate to one, keep every
//! sample of the box in its own pixel and spill an edge into the next pixel as they should.
//!
//! # The machine API you need
//!
//! - [`ctx.num_samples()`](trax_sim::context::ThreadContext::num_samples): `--num-samples`,
//!   the samples a pixel (header word [`NUM_SAMPLES`](trax_sim::layout::header::NUM_SAMPLES)).
//! - [`ctx.camera().make_ray(x, y)`](trax_sim::context::CameraView::make_ray): the camera
//!   [`Ray`] through the image-plane point of a sample, which you hand to
//!   `shade`.
//! - Step 01's [`random_sample`] and [`step01_pixel_sampling::jittered_sample`] give the sample
//!   points; they draw their numbers with
//!   [`ctx.trax_rand()`](trax_sim::context::ThreadContext::trax_rand).
//! - [`Pixel`]: the pixel the filter averages for. The kernel, not
//!   your function, writes the mean with
//!   [`ctx.image().set`](trax_sim::context::ImageView::set).
//!
//! [`Filter::weight`] needs nothing from the machine. The splatting kernels keep their samples
//! in the heap that starts two words after
//! [`END_MEMORY`](trax_sim::layout::header::END_MEMORY), with
//! [`ctx.storef`](trax_sim::context::ThreadContext::storef) and
//! [`ctx.loadf`](trax_sim::context::ThreadContext::loadf); that part is provided.

use glam::Vec3;
use step01_pixel_sampling::{pixel_centre, random_sample, shade};
use trax_sim::layout::{Settings, header};
use trax_sim::prelude::*;
use trax_sim::runner::Kernel;

// ANCHOR: box_filter
/// The box filter (slides 10-11): the mean of `ctx.num_samples()` uniform random samples of
/// pixel `px` (step 01's [`random_sample`]), each the colour `shade` gives the camera ray
/// through it.
pub fn box_filter(ctx: &mut ThreadContext, px: Pixel, mut shade: impl FnMut(&mut ThreadContext, &Ray) -> Vec3) -> Vec3 {
    // BEGIN SOLUTION
    let n = ctx.num_samples();
    let mut result = Vec3::ZERO;
    for _ in 0..n {
        let (x, y) = random_sample(ctx, px);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / n as f32
    // END SOLUTION
}
// ANCHOR_END: box_filter

/// The box filter over jittered samples (extra credit): `k = ⌊√num_samples⌋`, and the mean of
/// the `k²` samples of step 01's [`step01_pixel_sampling::jittered_sample`], one in each of the
/// `k x k` strata, each the colour `shade` gives the camera ray through it. (15 samples a pixel
/// use 9.)
pub fn box_filter_jittered(
    ctx: &mut ThreadContext,
    px: Pixel,
    mut shade: impl FnMut(&mut ThreadContext, &Ray) -> Vec3,
) -> Vec3 {
    // BEGIN SOLUTION
    let k = (ctx.num_samples().max(1) as f32).sqrt().floor() as u32;
    let mut result = Vec3::ZERO;
    for index in 0..k * k {
        let (x, y) = step01_pixel_sampling::jittered_sample(ctx, px, index, k);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / (k * k) as f32
    // END SOLUTION
}

/// Step 01's shading of a camera ray: trace it, then direct light, ambient and emission.
pub fn shade_direct(ctx: &mut ThreadContext, ray: &Ray) -> Vec3 {
    let hit = ctx.bvh().intersect(ray);
    shade(ctx, ray, hit)
}

/// A box filter as a plain function pointer: the pixel, and the shading of a camera ray.
pub type BoxFilterFn = fn(&mut ThreadContext, Pixel, &mut dyn FnMut(&mut ThreadContext, &Ray) -> Vec3) -> Vec3;

/// The functions this step asks for, held together so that the library's kernels can run with
/// any implementation of them: [`FILTERING`] holds this crate's, and a test can hand in others.
#[derive(Clone, Copy, Debug)]
pub struct Filtering {
    /// See [`box_filter`].
    pub box_filter: BoxFilterFn,
    /// See [`box_filter_jittered`].
    pub box_filter_jittered: BoxFilterFn,
    /// See [`Filter::weight`].
    pub weight: fn(&Filter, f32, f32) -> f32,
}

/// This crate's [`box_filter`], [`box_filter_jittered`] and [`Filter::weight`].
pub const FILTERING: Filtering = Filtering {
    box_filter: |ctx, px, shade| box_filter(ctx, px, shade),
    box_filter_jittered: |ctx, px, shade| box_filter_jittered(ctx, px, shade),
    weight: Filter::weight,
};

impl Filtering {
    /// Step 02's kernel with this box filter: pixel `px` is [`Filtering::box_filter`] of
    /// [`shade_direct`].
    pub fn shade_box(&self, ctx: &mut ThreadContext, px: Pixel) {
        let color = (self.box_filter)(ctx, px, &mut shade_direct);
        ctx.image().set(px.i, px.j, color);
    }

    /// Step 02's kernel with this jittered box filter.
    pub fn shade_jittered(&self, ctx: &mut ThreadContext, px: Pixel) {
        let color = (self.box_filter_jittered)(ctx, px, &mut shade_direct);
        ctx.image().set(px.i, px.j, color);
    }

    /// The splatting kernel of `filter`, with this weight function.
    pub fn splat(&self, filter: Filter) -> SplatFilter {
        SplatFilter { filter, weight: self.weight }
    }
}

/// Step 02's kernel: `--num-samples` random samples a pixel, box filtered.
pub fn kernel(ctx: &mut ThreadContext, px: Pixel) {
    let color = box_filter(ctx, px, shade_direct);
    ctx.image().set(px.i, px.j, color);
}

/// Step 02 with jittered samples (step 01's extra credit).
pub fn kernel_jittered(ctx: &mut ThreadContext, px: Pixel) {
    let color = box_filter_jittered(ctx, px, shade_direct);
    ctx.image().set(px.i, px.j, color);
}

/// A pixel reconstruction filter: a weight of the offset `(dx, dy)`, in pixels, from a pixel's
/// centre, separable, zero at and beyond its radius in x or y, integrating to 1 over the plane.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// 1 on the pixel's own footprint, the half-open square `[-1/2, 1/2)²`; 0 elsewhere.
    Box,
    /// `f(dx) f(dy)` with `f(x) = (1 - |x|/r) / r` for `|x| < r`.
    Tent { radius: f32 },
    /// `g(dx) g(dy)` with `g(x) = (exp(-x²/2σ²) - exp(-r²/2σ²)) / c` for `|x| < r`, `c` making
    /// `g` integrate to 1 ([`gaussian_norm`]).
    Gaussian { radius: f32, sigma: f32 },
}

impl Filter {
    /// How far from a pixel's centre the filter reaches, in pixels.
    pub fn radius(&self) -> f32 {
        match *self {
            Filter::Box => 0.5,
            Filter::Tent { radius } | Filter::Gaussian { radius, .. } => radius,
        }
    }

    // ANCHOR: filter_weight
    /// The filter's weight for a sample `(dx, dy)` pixels from a pixel's centre (slide 9): the
    /// functions in [`Filter`]'s variants. Zero at and beyond the radius, except for the box,
    /// whose square is half-open: weight 1 at `dx = -1/2`, 0 at `dx = +1/2` (and the same in y).
    pub fn weight(&self, dx: f32, dy: f32) -> f32 {
        // BEGIN SOLUTION
        if let Filter::Box = *self {
            let inside = |d: f32| (-0.5..0.5).contains(&d);
            return if inside(dx) && inside(dy) { 1.0 } else { 0.0 };
        }
        let r = self.radius();
        if dx.abs() >= r || dy.abs() >= r {
            return 0.0;
        }
        match *self {
            Filter::Box => unreachable!("the box returned above"),
            Filter::Tent { radius } => (1.0 - dx.abs() / radius) * (1.0 - dy.abs() / radius) / (radius * radius),
            Filter::Gaussian { radius, sigma } => {
                let g =
                    |x: f32| (-x * x / (2.0 * sigma * sigma)).exp() - (-radius * radius / (2.0 * sigma * sigma)).exp();
                g(dx) * g(dy) / (gaussian_norm(radius, sigma) * gaussian_norm(radius, sigma))
            }
        }
        // END SOLUTION
    }
    // ANCHOR_END: filter_weight
}

/// `∫_{-r}^{r} (exp(-x²/2σ²) - exp(-r²/2σ²)) dx`, in closed form with the error function.
pub fn gaussian_norm(radius: f32, sigma: f32) -> f32 {
    let (r, s) = (radius as f64, sigma as f64);
    let erf = statrs::function::erf::erf(r / (s * std::f64::consts::SQRT_2));
    (s * (2.0 * std::f64::consts::PI).sqrt() * erf - 2.0 * r * (-r * r / (2.0 * s * s)).exp()) as f32
}

/// Words a stored sample takes in the heap: its offset from its pixel's centre (2, in
/// pixels) and its colour (3).
pub const SAMPLE_WORDS: i32 = 5;

/// The offset, in pixels, of the image-plane point `(x, y)` of a sample of pixel `px` from the
/// pixel's centre: what the splat's first pass stores. A sample of the pixel lies in its
/// half-open footprint, so the offset is in `[-1/2, 1/2)`; rounding can push it just outside,
/// so it is clamped to `[-1/2, 1/2 - 2^-24]`. The top is the largest offset `s` for which
/// `s - 1`, the offset from the centre of the pixel to the right, still rounds to less than
/// `-1/2` in f32: so the box filter's half-open square takes every sample into its own pixel
/// and no other ([`offset_to`]).
pub fn offset_in_pixels(x: f32, y: f32, px: Pixel, width: u32, height: u32) -> (f32, f32) {
    const TOP: f32 = 0.5 - 1.0 / 16_777_216.0;
    let (cx, cy) = pixel_centre(px.i, px.j, width, height);
    // image-plane offset to pixel units: a pixel is 2/W wide
    let dx = (x - cx) * width as f32 / 2.0;
    let dy = (y - cy) * height as f32 / 2.0;
    (dx.clamp(-0.5, TOP), dy.clamp(-0.5, TOP))
}

/// The offset, in pixels, of a sample from the centre of pixel `to` (a column or a row), given
/// its stored offset from the centre of its own pixel `from`: what the splat's second pass hands
/// the weight function.
pub fn offset_to(stored: f32, from: u32, to: u32) -> f32 {
    (from as i32 - to as i32) as f32 + stored
}

/// The splatting filter kernel: two passes, the samples kept in the heap in between. `weight`
/// is the filter's weight function ([`Filter::weight`]; [`Filtering::splat`] takes another).
#[derive(Clone, Copy, Debug)]
pub struct SplatFilter {
    pub filter: Filter,
    pub weight: fn(&Filter, f32, f32) -> f32,
}

impl SplatFilter {
    /// The splatting kernel of `filter`, with [`Filter::weight`].
    pub const fn new(filter: Filter) -> SplatFilter {
        SplatFilter { filter, weight: Filter::weight }
    }
}

/// Tent filter of radius 1 pixel.
pub static TENT: SplatFilter = SplatFilter::new(Filter::Tent { radius: 1.0 });
/// Gaussian of radius 1.5 pixels and σ = 0.5.
pub static GAUSSIAN: SplatFilter = SplatFilter::new(Filter::Gaussian { radius: 1.5, sigma: 0.5 });
/// The box filter run through the splatting machinery (each sample reaches its own pixel
/// only): the same image as [`kernel`].
pub static BOX_SPLAT: SplatFilter = SplatFilter::new(Filter::Box);

impl SplatFilter {
    /// Pass 0: trace pixel `px`'s samples and store them.
    fn store_samples(ctx: &mut ThreadContext, px: Pixel) {
        let heap = ctx.loadi(0, header::END_MEMORY) + 2;
        let (w, h) = (ctx.width(), ctx.height());
        let n = ctx.num_samples();
        let base = heap + SAMPLE_WORDS * n * (px.i as i32 * w + px.j as i32);
        for s in 0..n {
            let (x, y) = random_sample(ctx, px);
            let ray = ctx.camera().make_ray(x, y);
            let color = shade_direct(ctx, &ray);
            let (dx, dy) = offset_in_pixels(x, y, px, w as u32, h as u32);
            let at = base + SAMPLE_WORDS * s;
            ctx.storef(dx, at, 0);
            ctx.storef(dy, at, 1);
            ctx.storef(color.x, at, 2);
            ctx.storef(color.y, at, 3);
            ctx.storef(color.z, at, 4);
        }
    }

    // ANCHOR: splat_gather
    /// Pass 1: pixel `px` gathers every stored sample its filter footprint covers.
    fn gather(&self, ctx: &mut ThreadContext, px: Pixel) {
        let heap = ctx.loadi(0, header::END_MEMORY) + 2;
        let (w, h) = (ctx.width(), ctx.height());
        let n = ctx.num_samples();
        let reach = (self.filter.radius() + 0.5).ceil() as i32;
        let (mut sum, mut weights) = (Vec3::ZERO, 0.0f32);
        for qi in (px.i as i32 - reach).max(0)..=(px.i as i32 + reach).min(h - 1) {
            for qj in (px.j as i32 - reach).max(0)..=(px.j as i32 + reach).min(w - 1) {
                let base = heap + SAMPLE_WORDS * n * (qi * w + qj);
                for s in 0..n {
                    let at = base + SAMPLE_WORDS * s;
                    let dx = offset_to(ctx.loadf(at, 0), qj as u32, px.j);
                    let dy = offset_to(ctx.loadf(at, 1), qi as u32, px.i);
                    let wt = (self.weight)(&self.filter, dx, dy);
                    if wt > 0.0 {
                        sum += wt * ctx.load_vec3(at, 2);
                        weights += wt;
                    }
                }
            }
        }
        let color = if weights > 0.0 { sum / weights } else { Vec3::ZERO };
        ctx.image().set(px.i, px.j, color);
    }
    // ANCHOR_END: splat_gather
}

impl Kernel for SplatFilter {
    fn shade(&self, ctx: &mut ThreadContext<'_>, px: Pixel) {
        Self::store_samples(ctx, px)
    }
    fn passes(&self) -> usize {
        2
    }
    fn shade_pass(&self, ctx: &mut ThreadContext<'_>, px: Pixel, pass: usize) {
        if pass == 0 { Self::store_samples(ctx, px) } else { self.gather(ctx, px) }
    }
    /// Every sample of one run: `num_samples` is the most a run takes (a render's largest pass).
    fn heap_words(&self, s: &Settings) -> u64 {
        SAMPLE_WORDS as u64 * s.num_samples as u64 * s.width as u64 * s.height as u64
    }
}
