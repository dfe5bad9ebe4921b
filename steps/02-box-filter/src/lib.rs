//! # Step 02: filtering many samples into a pixel
//!
//! **Goal.** One random sample a pixel (step 01) is right on average but noisy. Take `N`
//! samples a pixel (`--num-samples`, memory word 17) and combine them.
//!
//! **Box filter** (slides 10-11): every sample of the pixel counts the same. Add up each
//! sample's colour, then divide by `N`:
//!
//! ```text
//! for each pixel (i, j)
//!     result = 0
//!     for each of N samples:  ray = camera.make_ray(random point in the pixel);  result += shade(ray)
//!     result /= N
//!     image.set(i, j, result)
//! ```
//!
//! The mean of `N` independent samples has `1/N` of one sample's variance: the noise falls
//! as `1/sqrt(N)`. A bright light makes `result` exceed 1 before the division, and the mean
//! can too; the PNG clamps to 0..1 for display, the EXR keeps the mean as it is.
//!
//! **Triangle and Gaussian filters** (slide 9, extra credit). A wider filter lets a sample
//! count toward neighbouring pixels too, with a weight `w(dx, dy)` that falls off with its
//! distance from each pixel's centre (in pixels). Each sample is *splatted*: added, weighted,
//! into every pixel its filter footprint covers, and each pixel is divided by the sum of the
//! weights it received:
//!
//! ```text
//! pixel = Σ w(s - centre) · L(s)  /  Σ w(s - centre)      over the samples s near the pixel
//! ```
//!
//! The tent is `(1 - |dx|/r)(1 - |dy|/r)`; the Gaussian is `exp(-d²/2σ²)` minus its value at
//! the radius, so it reaches zero there. On TRaX a thread must not add into another thread's
//! pixel (there is no atomic float add), so the splat runs as two passes over the image
//! ([`SplatFilter`]): pass 0 stores every pixel's samples (position and colour) in the heap,
//! pass 1 has each pixel collect the samples whose footprint covers it. The result is the
//! splat, computed without races, the same at any thread count.

use glam::Vec3;
use step01_pixel_sampling::{random_sample, shade};
use trax_sim::layout::{Settings, header};
use trax_sim::prelude::*;
use trax_sim::runner::Kernel;

/// The box filter: the mean of `ctx.num_samples()` random samples of pixel `px`, each the
/// colour `shade` gives its camera ray. (Slide 11.)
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

/// The box filter over jittered samples: `k x k` strata, `k = floor(sqrt(num_samples))`, one
/// sample in each (so `k²` samples; 15 samples use 9). Same mean as [`box_filter`], less noise.
pub fn box_filter_jittered(
    ctx: &mut ThreadContext,
    px: Pixel,
    mut shade: impl FnMut(&mut ThreadContext, &Ray) -> Vec3,
) -> Vec3 {
    let k = (ctx.num_samples().max(1) as f32).sqrt().floor() as u32;
    let mut result = Vec3::ZERO;
    for index in 0..k * k {
        let (x, y) = step01_pixel_sampling::jittered_sample(ctx, px, index, k);
        let ray = ctx.camera().make_ray(x, y);
        result += shade(ctx, &ray);
    }
    result / (k * k) as f32
}

/// Step 01's shading of a camera ray: trace it, then direct light, ambient and emission.
pub fn shade_direct(ctx: &mut ThreadContext, ray: &Ray) -> Vec3 {
    let hit = ctx.bvh().intersect(ray);
    shade(ctx, ray, hit)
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

/// A pixel reconstruction filter: weights as a function of the offset (in pixels) from a
/// pixel's centre, zero at and beyond `radius` in x or y, integrating to 1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    /// 1 inside the pixel (radius 0.5).
    Box,
    /// `(1 - |dx|/r)(1 - |dy|/r) / r²`.
    Tent { radius: f32 },
    /// `g(dx) g(dy)`, `g(x) = (exp(-x²/2σ²) - exp(-r²/2σ²)) / norm`.
    Gaussian { radius: f32, sigma: f32 },
}

impl Filter {
    pub fn radius(&self) -> f32 {
        match *self {
            Filter::Box => 0.5,
            Filter::Tent { radius } | Filter::Gaussian { radius, .. } => radius,
        }
    }

    /// The filter's weight for a sample `(dx, dy)` pixels from a pixel's centre.
    pub fn weight(&self, dx: f32, dy: f32) -> f32 {
        // BEGIN SOLUTION
        let r = self.radius();
        if dx.abs() >= r || dy.abs() >= r {
            return 0.0;
        }
        match *self {
            Filter::Box => 1.0,
            Filter::Tent { radius } => (1.0 - dx.abs() / radius) * (1.0 - dy.abs() / radius) / (radius * radius),
            Filter::Gaussian { radius, sigma } => {
                let g =
                    |x: f32| (-x * x / (2.0 * sigma * sigma)).exp() - (-radius * radius / (2.0 * sigma * sigma)).exp();
                g(dx) * g(dy) / (gaussian_norm(radius, sigma) * gaussian_norm(radius, sigma))
            }
        }
        // END SOLUTION
    }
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

/// The splatting filter kernel: two passes, the samples kept in the heap in between.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SplatFilter {
    pub filter: Filter,
}

/// Tent filter of radius 1 pixel.
pub static TENT: SplatFilter = SplatFilter { filter: Filter::Tent { radius: 1.0 } };
/// Gaussian of radius 1.5 pixels and σ = 0.5.
pub static GAUSSIAN: SplatFilter = SplatFilter { filter: Filter::Gaussian { radius: 1.5, sigma: 0.5 } };
/// The box filter run through the splatting machinery (each sample reaches its own pixel
/// only): the same image as [`kernel`].
pub static BOX_SPLAT: SplatFilter = SplatFilter { filter: Filter::Box };

impl SplatFilter {
    /// Pass 0: trace pixel `px`'s samples and store them.
    fn store_samples(ctx: &mut ThreadContext, px: Pixel) {
        let heap = ctx.loadi(0, header::END_MEMORY) + 2;
        let (w, h) = (ctx.width(), ctx.height());
        let n = ctx.num_samples();
        let (cx, cy) = step01_pixel_sampling::pixel_centre(px.i, px.j, w as u32, h as u32);
        let base = heap + SAMPLE_WORDS * n * (px.i as i32 * w + px.j as i32);
        for s in 0..n {
            let (x, y) = random_sample(ctx, px);
            let ray = ctx.camera().make_ray(x, y);
            let color = shade_direct(ctx, &ray);
            // image-plane offset to pixel units: a pixel is 2/W wide
            let at = base + SAMPLE_WORDS * s;
            ctx.storef((x - cx) * w as f32 / 2.0, at, 0);
            ctx.storef((y - cy) * h as f32 / 2.0, at, 1);
            ctx.storef(color.x, at, 2);
            ctx.storef(color.y, at, 3);
            ctx.storef(color.z, at, 4);
        }
    }

    /// Pass 1: pixel `px` collects every stored sample its filter footprint covers.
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
                    let dx = (qj - px.j as i32) as f32 + ctx.loadf(at, 0);
                    let dy = (qi - px.i as i32) as f32 + ctx.loadf(at, 1);
                    let wt = self.filter.weight(dx, dy);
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
    fn heap_words(&self, s: &Settings) -> u64 {
        SAMPLE_WORDS as u64 * s.num_samples as u64 * s.width as u64 * s.height as u64
    }
}
