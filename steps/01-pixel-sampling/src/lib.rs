//! # Step 01: sampling a pixel
//!
//! **Goal.** So far each pixel got one ray through its centre, so each pixel shows whatever
//! lies exactly there: edges come out as stair steps. A pixel is an *area*; this step picks
//! points at random inside that area. One random ray a pixel is already a (noisy, unbiased)
//! estimate of the pixel's mean colour; step 02 averages several.
//!
//! **From pixel to image plane** (slide 5). The camera's `make_ray(x, y)` takes `x` and `y`
//! in [-1, 1]. Pixel (i, j) of a `W x H` image (row `i` from the bottom, column `j` from the
//! left) has its centre at
//!
//! ```text
//! x = 2 (j - W/2 + 1/2) / W        y = 2 (i - H/2 + 1/2) / H
//! ```
//!
//! so in a 2x2 image the centres sit at x, y = ±0.5, and everything in x ∈ [-1, 0),
//! y ∈ [-1, 0) belongs to pixel (0, 0).
//!
//! **A random point in the pixel** (slides 6-8). The pixel reaches `1/W` to either side of its
//! centre in x (`1/H` in y). TRaX keeps `1/W` in memory word 2 and `1/H` in word 5
//! (`loadf(0, 2)`, `loadf(0, 5)`). With `u` uniform in [0, 1), `(u - 1/2)·2` is uniform in
//! [-1, 1), so
//!
//! ```text
//! x += (trax_rand() - 0.5) * 2 * inv_width        y += (trax_rand() - 0.5) * 2 * inv_height
//! ```
//!
//! is a uniform point of the pixel.
//!
//! **Jittered sampling** (slide 3, extra credit). Split the pixel into `k x k` strata and put
//! one uniform point in each: still uniform over the pixel when the strata are pooled, but
//! never two samples in one corner, so `k²` jittered samples estimate the pixel mean with less
//! variance than `k²` independent ones.
//!
//! **The kernel** renders one random sample a pixel with the shading the course had before
//! global illumination: Lambertian direct light from the point light, with inverse-square
//! falloff and a hard shadow, plus a constant ambient term ([`shade`]).

use glam::Vec3;
use trax_sim::layout::header;
use trax_sim::prelude::*;

/// The constant ambient intensity of the pre-global-illumination shading: every surface gets
/// `AMBIENT * kd` whatever its surroundings. Step 04 replaces it with ambient occlusion.
pub const AMBIENT: f32 = 0.1;

/// Image-plane point of pixel (i, j)'s centre, each coordinate in (-1, 1) (slide 5).
pub fn pixel_centre(i: u32, j: u32, width: u32, height: u32) -> (f32, f32) {
    // BEGIN SOLUTION
    let (w, h) = (width as f32, height as f32);
    let x = 2.0 * (j as f32 - w / 2.0 + 0.5) / w;
    let y = 2.0 * (i as f32 - h / 2.0 + 0.5) / h;
    (x, y)
    // END SOLUTION
}

/// Offset from the pixel centre for uniform numbers `u1`, `u2` in [0, 1): uniform over the
/// pixel, which reaches `inv_width` to either side in x and `inv_height` in y (slide 8).
pub fn pixel_offset(u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    // BEGIN SOLUTION
    ((u1 - 0.5) * 2.0 * inv_width, (u2 - 0.5) * 2.0 * inv_height)
    // END SOLUTION
}

/// Offset from the pixel centre of jittered sample `index` of `k * k`: stratum
/// `(index % k, index / k)` of the pixel, and the uniform numbers `u1`, `u2` place the
/// sample inside its stratum.
pub fn jittered_offset(index: u32, k: u32, u1: f32, u2: f32, inv_width: f32, inv_height: f32) -> (f32, f32) {
    // BEGIN SOLUTION
    let (sx, sy) = ((index % k) as f32, ((index / k) % k) as f32);
    let k = k as f32;
    // the stratum's uniform number in [0, 1), then the same mapping as `pixel_offset`
    pixel_offset((sx + u1) / k, (sy + u2) / k, inv_width, inv_height)
    // END SOLUTION
}

/// Keeps an image-plane coordinate inside its pixel's half-open interval
/// `[2c/n - 1, 2(c+1)/n - 1)` (pixel `c` of `n`). The arithmetic above is exact in real
/// numbers, but in f32 a sum near the far edge can round onto it, which would put the
/// sample in the next pixel.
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

/// Image-plane point of a uniform random sample in pixel `px`, with `1/W` and `1/H` read
/// from memory as TRaX programs do.
pub fn random_sample(ctx: &mut ThreadContext, px: Pixel) -> (f32, f32) {
    let (w, h) = (ctx.loadi(0, header::XRES) as u32, ctx.loadi(0, header::YRES) as u32);
    let (inv_width, inv_height) = (ctx.loadf(0, header::INV_XRES), ctx.loadf(0, header::INV_YRES));
    let (x, y) = pixel_centre(px.i, px.j, w, h);
    let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
    let (dx, dy) = pixel_offset(u1, u2, inv_width, inv_height);
    (keep_in_pixel(x + dx, px.j, w), keep_in_pixel(y + dy, px.i, h))
}

/// Image-plane point of jittered sample `index` of `k * k` in pixel `px`.
pub fn jittered_sample(ctx: &mut ThreadContext, px: Pixel, index: u32, k: u32) -> (f32, f32) {
    let (w, h) = (ctx.loadi(0, header::XRES) as u32, ctx.loadi(0, header::YRES) as u32);
    let (inv_width, inv_height) = (ctx.loadf(0, header::INV_XRES), ctx.loadf(0, header::INV_YRES));
    let (x, y) = pixel_centre(px.i, px.j, w, h);
    let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
    let (dx, dy) = jittered_offset(index, k, u1, u2, inv_width, inv_height);
    (keep_in_pixel(x + dx, px.j, w), keep_in_pixel(y + dy, px.i, h))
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

/// Step 01's kernel: one uniform random sample per pixel, shaded with [`shade`].
pub fn kernel(ctx: &mut ThreadContext, px: Pixel) {
    let (x, y) = random_sample(ctx, px);
    let ray = ctx.camera().make_ray(x, y);
    let hit = ctx.bvh().intersect(&ray);
    let color = shade(ctx, &ray, hit);
    ctx.image().set(px.i, px.j, color);
}
