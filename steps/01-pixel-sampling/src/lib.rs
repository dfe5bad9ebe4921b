//! Step 01: sampling a pixel (slides 3-8).
//!
//! # The goal
//!
//! So far each pixel got one ray through its centre, so each pixel shows whatever lies exactly
//! there, and edges come out as stair steps. A pixel is an *area* of the image plane, not a point
//! (slide 5): this step picks points at random inside that area (slides 6-8). One random ray a
//! pixel is already a noisy but unbiased estimate of the pixel's mean colour; step 02 averages
//! several of them.
//!
//! # The estimator
//!
//! Call `P` the pixel's footprint on the image plane and `L(x, y)` the radiance the camera ray
//! through `(x, y)` brings back. The pixel's value is the mean of `L` over the footprint,
//!
//! ```text
//! I = (1 / |P|) ∫_P L(x, y) dx dy
//! ```
//!
//! Draw one point `X` with the uniform density `p(x, y) = 1 / |P|` on `P`: then `L(X) / (|P| p(X))
//! = L(X)`, and its expectation is `I`. The estimate is right on average whatever the scene, as
//! long as every point of the footprint is equally likely and no point outside it is drawn; its
//! noise is `L`'s spread over the pixel.
//!
//! # The footprint of a pixel (slide 5)
//!
//! The camera's `make_ray(x, y)` takes image-plane coordinates `x, y` in `[-1, 1]`. A `W x H`
//! image cuts that square into `W` columns of width `2/W` and `H` rows of height `2/H`; column
//! `j` counts from the left, row `i` from the bottom. Pixel `(i, j)` covers the half-open
//! rectangle
//!
//! ```text
//! [2j/W - 1, 2(j+1)/W - 1)  x  [2i/H - 1, 2(i+1)/H - 1)
//! ```
//!
//! and its centre is that rectangle's midpoint. In slide 5's 2x2 image the centres are at
//! `x, y = ±1/2`, and everything in `x ∈ [-1, 0), y ∈ [-1, 0)` belongs to pixel (0, 0).
//!
//! # A uniform point of the pixel (slides 6-8)
//!
//! Seen from its centre, the pixel reaches `1/W` to either side in x and `1/H` in y (slide 7);
//! TRaX keeps `1/W` in memory word 2 and `1/H` in word 5. A uniform point of the pixel is its
//! centre plus an offset `(dx, dy)` uniform on `[-1/W, 1/W) x [-1/H, 1/H)`, density `W H / 4`.
//! `trax_rand()` gives numbers uniform on `[0, 1)`, and an affine map `t ↦ a + (b - a) t` sends
//! a uniform number on `[0, 1)` to a uniform one on `[a, b)`: one such number for each axis,
//! drawn independently, makes the offset (slide 8).
//!
//! # Jittered sampling (slide 3, extra credit)
//!
//! With several samples a pixel (step 02), independent uniform points can crowd into one corner
//! and leave another empty. Jittering cuts the pixel into `k x k` equal cells, the *strata*, and
//! gives each stratum exactly one sample, uniform inside it (density `k² / |P|` there). Pooled,
//! the `k²` points are still uniform over the pixel, so their mean still estimates `I`; but each
//! sample now only varies within its own stratum, and the mean of `k²` jittered samples has less
//! variance than the mean of `k²` independent ones. Which sample index gets which stratum does
//! not matter, as long as each of the `k²` strata gets exactly one of the indices `0..k²`.
//!
//! # The kernel
//!
//! The kernel traces one random sample a pixel and shades it as the course did before global
//! illumination (provided, [`shade`]): Lambertian direct light from the point light, with
//! inverse-square falloff and a hard shadow, a constant ambient term, and the surface's own
//! emission.
//!
//! # Your part
//!
//! Write the bodies of [`pixel_centre`] (slide 5) and [`pixel_offset`] (slides 7-8), and for extra
//! credit [`jittered_offset`] (slide 3). The library turns them into samples ([`random_sample`],
//! [`jittered_sample`]) and into the kernel ([`kernel`]). The tests are named after what they
//! check: `tests/pixel_centre.rs` compares the centres with the pixels' footprints,
//! `tests/pixel_offset.rs` checks that the random points stay in their pixel and are uniform
//! there (also in rendered images), and `tests/jittered_offset.rs` that every stratum gets one
//! sample and that the samples are uniform within their strata. `tests/provided.rs` tests the
//! code this step gives you (the shading and [`keep_in_pixel`]); it passes before you write
//! anything.
//!
//! # The machine API you need
//!
//! Your three functions are plain arithmetic on the numbers they are given; the library reads
//! those numbers from the machine (`trax_sim`) for you. To see where they come from:
//!
//! - [`ctx.loadf(0, header::INV_XRES)`](trax_sim::context::ThreadContext::loadf): slide 7's
//!   `loadf(0, 2)`, the `inv_width` your offsets are measured in
//!   ([`INV_XRES`](trax_sim::layout::header::INV_XRES) and
//!   [`INV_YRES`](trax_sim::layout::header::INV_YRES) are the header words of 1/width and
//!   1/height; [`XRES`](trax_sim::layout::header::XRES) and
//!   [`YRES`](trax_sim::layout::header::YRES) the sizes themselves).
//! - [`ctx.trax_rand()`](trax_sim::context::ThreadContext::trax_rand): one uniform number in
//!   `[0, 1)` from the pixel's own stream; the `u1`, `u2` your functions receive.
//! - [`ctx.camera().make_ray(x, y)`](trax_sim::context::CameraView::make_ray): the camera ray
//!   through the image-plane point `(x, y)` your sample gives.
//! - [`ctx.bvh().intersect(&ray)`](trax_sim::context::BvhView::intersect): the closest
//!   [`Hit`] along the ray, which [`shade`] turns into a colour, and
//!   [`ctx.image().set(i, j, colour)`](trax_sim::context::ImageView::set) writes the pixel.
//! - [`Pixel`]: the pixel being shaded, row `i` from the bottom,
//!   column `j` from the left.

use glam::Vec3;
use trax_sim::layout::header;
use trax_sim::prelude::*;

/// The constant ambient intensity of the pre-global-illumination shading: every surface gets
/// `AMBIENT * kd` whatever its surroundings. Step 04 replaces it with ambient occlusion.
pub const AMBIENT: f32 = 0.1;

// ANCHOR: pixel_centre
/// Image-plane point of the centre of pixel `(i, j)` (row `i` from the bottom, column `j` from
/// the left) of a `width x height` image: the midpoint of the pixel's footprint
/// `[2j/W - 1, 2(j+1)/W - 1) x [2i/H - 1, 2(i+1)/H - 1)` (slide 5). Each coordinate lies in
/// `(-1, 1)`.
pub fn pixel_centre(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    // BEGIN SOLUTION
    let (w, h) = (width as f32, height as f32);
    let x = 2.0 * (j as f32 - w / 2.0 + 0.5) / w;
    let y = 2.0 * (i as f32 - h / 2.0 + 0.5) / h;
    (x, y)
    // END SOLUTION
}
// ANCHOR_END: pixel_centre

// ANCHOR: pixel_offset
/// Offset `(dx, dy)` from a pixel's centre to a uniform random point of the pixel, made from two
/// independent numbers `u1`, `u2` uniform on `[0, 1)`: the offset must be uniform on
/// `[-inv_width, inv_width) x [-inv_height, inv_height)` (the pixel reaches `1/W` either side of
/// its centre in x, `1/H` in y; slides 7-8), density `1 / (4 · inv_width · inv_height)`. Which
/// of `u1`, `u2` goes to which axis is yours to choose. An offset may touch the far edges
/// `+inv_width`, `+inv_height` after rounding; [`keep_in_pixel`] moves such a point back.
pub fn pixel_offset(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    // BEGIN SOLUTION
    ((u1 - 0.5) * 2.0 * inv_width, (u2 - 0.5) * 2.0 * inv_height)
    // END SOLUTION
}
// ANCHOR_END: pixel_offset

// ANCHOR: jittered_offset
/// Offset from a pixel's centre of jittered sample `index` of `k * k` (slide 3, extra credit).
/// Cut the pixel's footprint, `[-inv_width, inv_width) x [-inv_height, inv_height)` around its
/// centre, into `k x k` equal strata. Each index in `0..k * k` must get a stratum of its own (any
/// one-to-one assignment will do), and `u1`, `u2`, independent and uniform on `[0, 1)`, must
/// place the sample uniformly inside it: density `k² / (4 · inv_width · inv_height)` on the
/// stratum, zero elsewhere.
pub fn jittered_offset(index: u32, k: u32, u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    // BEGIN SOLUTION
    let (sx, sy) = ((index % k) as f32, ((index / k) % k) as f32);
    let k = k as f32;
    // the stratum's uniform number in [0, 1), then the same mapping as `pixel_offset`
    pixel_offset((sx + u1) / k, (sy + u2) / k, inv_width, inv_height)
    // END SOLUTION
}
// ANCHOR_END: jittered_offset

/// Keeps an image-plane coordinate inside its pixel's half-open interval
/// `[2c/n - 1, 2(c+1)/n - 1)` (pixel `c` of `n`). A centre plus an offset is inside the pixel in
/// real numbers, but in f32 a sum near the far edge can round onto it, which would put the sample
/// in the next pixel.
pub fn keep_in_pixel(v: f32, c: u32, n: u32) -> f32 {
    let lo = 2.0 * c as f64 / n as f64 - 1.0;
    let hi = 2.0 * (c + 1) as f64 / n as f64 - 1.0;
    // the smallest f32 at or above lo, the largest strictly below hi
    let mut lo32 = lo as f32;
    if (lo32 as f64) < lo {
        lo32 = lo32.next_up();
    }
    let mut hi32 = hi as f32;
    if (hi32 as f64) >= hi {
        hi32 = hi32.next_down();
    }
    v.clamp(lo32, hi32)
}

/// The image's size as a TRaX program reads it: `W` and `H` (memory words 1 and 4) and their
/// reciprocals `1/W`, `1/H` (words 2 and 5) as the loader stores them, in f32.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Resolution {
    pub width: u32,
    pub height: u32,
    pub inv_width: f32,
    pub inv_height: f32,
}

impl Resolution {
    /// The words a kernel reads for a `width x height` image.
    pub fn new(width: u32, height: u32) -> Resolution {
        Resolution { width, height, inv_width: 1.0 / width as f32, inv_height: 1.0 / height as f32 }
    }

    /// Reads the four words from memory (counted header loads).
    pub fn read(ctx: &mut ThreadContext) -> Resolution {
        let (width, height) = (ctx.loadi(0, header::XRES) as u32, ctx.loadi(0, header::YRES) as u32);
        let (inv_width, inv_height) = (ctx.loadf(0, header::INV_XRES), ctx.loadf(0, header::INV_YRES));
        Resolution { width, height, inv_width, inv_height }
    }
}

/// The functions this step asks for, held together so that the library's samplers and kernel
/// can run with any implementation of them: [`PIXEL_SAMPLING`] holds this crate's, and a test
/// can hand in others.
#[derive(Clone, Copy, Debug)]
pub struct PixelSampling {
    /// See [`pixel_centre`].
    pub pixel_centre: fn(u32, u32, u32, u32) -> (f32, f32),
    /// See [`pixel_offset`].
    pub pixel_offset: fn(f32, f32, f32, f32) -> (f32, f32),
    /// See [`jittered_offset`].
    pub jittered_offset: fn(u32, u32, f32, f32, f32, f32) -> (f32, f32),
}

/// This crate's [`pixel_centre`], [`pixel_offset`] and [`jittered_offset`].
pub const PIXEL_SAMPLING: PixelSampling = PixelSampling { pixel_centre, pixel_offset, jittered_offset };

impl PixelSampling {
    // ANCHOR: random_point
    /// Image-plane point of the uniform random sample of pixel `px` that the uniform numbers
    /// `u = (u1, u2)` give: the centre plus [`pixel_offset`], kept inside the pixel.
    pub fn random_point(&self, px: Pixel, res: &Resolution, u: (f32, f32)) -> (f32, f32) {
        let (x, y) = (self.pixel_centre)(px.i, px.j, res.width, res.height);
        let (dx, dy) = (self.pixel_offset)(u.0, u.1, res.inv_width, res.inv_height);
        (keep_in_pixel(x + dx, px.j, res.width), keep_in_pixel(y + dy, px.i, res.height))
    }
    // ANCHOR_END: random_point

    /// Image-plane point of jittered sample `index` of `k * k` of pixel `px`, placed in its
    /// stratum by the uniform numbers `u`: the centre plus [`jittered_offset`], kept inside the
    /// pixel.
    pub fn jittered_point(&self, px: Pixel, res: &Resolution, index: u32, k: u32, u: (f32, f32)) -> (f32, f32) {
        let (x, y) = (self.pixel_centre)(px.i, px.j, res.width, res.height);
        let (dx, dy) = (self.jittered_offset)(index, k, u.0, u.1, res.inv_width, res.inv_height);
        (keep_in_pixel(x + dx, px.j, res.width), keep_in_pixel(y + dy, px.i, res.height))
    }

    /// A uniform random sample of pixel `px`, the image size read from memory and the two
    /// numbers drawn with `trax_rand`, as a TRaX program does.
    pub fn random_sample(&self, ctx: &mut ThreadContext, px: Pixel) -> (f32, f32) {
        let res = Resolution::read(ctx);
        let u = (ctx.trax_rand(), ctx.trax_rand());
        self.random_point(px, &res, u)
    }

    /// Jittered sample `index` of `k * k` of pixel `px`, as [`PixelSampling::random_sample`].
    pub fn jittered_sample(&self, ctx: &mut ThreadContext, px: Pixel, index: u32, k: u32) -> (f32, f32) {
        let res = Resolution::read(ctx);
        let u = (ctx.trax_rand(), ctx.trax_rand());
        self.jittered_point(px, &res, index, k, u)
    }
}

/// Step 01's kernel with these functions: one uniform random sample a pixel, shaded with
/// [`shade`].
impl Kernel for PixelSampling {
    fn shade(&self, ctx: &mut ThreadContext<'_>, px: Pixel) {
        let (x, y) = self.random_sample(ctx, px);
        let ray = ctx.camera().make_ray(x, y);
        let hit = ctx.bvh().intersect(&ray);
        let color = shade(ctx, &ray, hit);
        ctx.image().set(px.i, px.j, color);
    }
}

/// Image-plane point of a uniform random sample in pixel `px` ([`PixelSampling::random_sample`]
/// with this crate's functions).
pub fn random_sample(ctx: &mut ThreadContext, px: Pixel) -> (f32, f32) {
    PIXEL_SAMPLING.random_sample(ctx, px)
}

/// Image-plane point of jittered sample `index` of `k * k` in pixel `px`
/// ([`PixelSampling::jittered_sample`] with this crate's functions).
pub fn jittered_sample(ctx: &mut ThreadContext, px: Pixel, index: u32, k: u32) -> (f32, f32) {
    PIXEL_SAMPLING.jittered_sample(ctx, px, index, k)
}

/// The hit's geometric normal, turned to face the ray.
pub fn facing_normal(hit: &Hit, ray: &Ray) -> Vec3 {
    if hit.normal.dot(ray.dir) > 0.0 { -hit.normal } else { hit.normal }
}

/// The point `ray.at(t)` moved just off the surface, along the facing normal `n`, for rays
/// that leave it. The rounding error of `origin + t·dir` grows with the size of the numbers
/// involved, so the offset is the scene's epsilon (`--epsilon`, memory word 18) times the
/// largest coordinate of the origin and the point: right for scenes in metres and in
/// millimetres alike.
pub fn offset_point(ctx: &mut ThreadContext, ray: &Ray, t: f32, n: Vec3) -> Vec3 {
    let p = ray.at(t);
    let scale = p.abs().max_element().max(ray.origin.abs().max_element()).max(1.0);
    p + n * ctx.epsilon() * scale
}

/// Lambertian direct light from the scene's point light at the hit: `kd / π · I cos θ / d²`
/// if nothing blocks the way, else black. Emission and ambient are not included.
pub fn direct_light(ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
    let light = ctx.light();
    let n = facing_normal(hit, ray);
    let p = offset_point(ctx, ray, hit.t, n);
    let to_light = light.position - p;
    let d2 = to_light.length_squared();
    let cos = n.dot(to_light) / d2.sqrt();
    if cos <= 0.0 || ctx.bvh().occluded(&Ray::shadow_to(p, light.position, 1e-4)) {
        return Vec3::ZERO;
    }
    // only the diffuse colour: the material's other words are not needed
    let kd = ctx.material_kd(hit.material);
    kd * std::f32::consts::FRAC_1_PI * light.intensity * cos / d2
}

/// The course's shading before global illumination: direct light, a constant ambient term,
/// and the surface's own emission; the background where the ray misses.
pub fn shade(ctx: &mut ThreadContext, ray: &Ray, hit: Option<Hit>) -> Vec3 {
    match hit {
        Some(hit) => {
            let material = ctx.material(hit.material);
            direct_light(ctx, ray, &hit) + AMBIENT * material.kd + material.emission
        }
        None => ctx.background(),
    }
}

/// Step 01's kernel: one uniform random sample per pixel, shaded with [`shade`]
/// ([`PIXEL_SAMPLING`] run as a kernel).
pub fn kernel(ctx: &mut ThreadContext, px: Pixel) {
    PIXEL_SAMPLING.shade(ctx, px)
}
