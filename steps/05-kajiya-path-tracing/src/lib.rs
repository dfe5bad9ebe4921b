//! Step 05: Kajiya path tracing (slides 16-17 and 32-38).
//!
//! # The goal
//!
//! Until now a surface was lit by the point light alone, and everything else it receives (light
//! bounced off the walls, the red and green tint the Cornell box walls throw on the blocks) was
//! faked with a constant ambient term (step 01) or an ambient term darkened in corners (step 04).
//! This step computes that light for real: *global illumination*. From the camera a path goes
//! from surface to surface in random directions, and at every surface it reaches (every *vertex*
//! of the path) it asks one light source, chosen at random, how much light arrives there
//! directly. That is Kajiya's path tracing as slide 35 describes it: pure path tracing (slide 16)
//! combined with the direct Lambertian shading of the earlier steps.
//!
//! # The estimator
//!
//! A Lambertian surface with diffuse colour `kd` sends toward the viewer its own emission plus
//! the light it receives from the hemisphere above it, weighted by `kd / π` and the cosine:
//!
//! ```text
//! L(x) = Le(x) + ∫ (kd / π) · L_in(x, ω) · cos θ dω
//! ```
//!
//! `L_in(x, ω)` is what the first surface along ω sends back. Split it in two: light that comes
//! straight from a light source, and light that comes from any other surface. The first part,
//! the *direct light* `D(x)`, is estimated by aiming a shadow ray at a point picked on a light
//! ([`direct_light_one`]). The second part is estimated with one direction ω drawn with step 04's
//! cosine-weighted sampler: with the pdf `cos θ / π` the integrand over the pdf is
//! `kd · L_in(ω)` (the cosine and the π cancel, slide 27), and `L_in` is again a surface's
//! radiance, with the same split. Unrolled along a path `x1, x2, ...`, starting at the camera,
//! this gives
//!
//! ```text
//! L ≈ Le(x1) + T1·D(x1) + T2·D(x2) + ...      T1 = (1, 1, 1),  T(s+1) = T(s) · kd(x_s)
//! ```
//!
//! where `T` is the path's *attenuation* (slide 34): the product of the colours of the
//! surfaces the path has bounced off. Only the camera's own hit adds its emission: from the
//! second vertex on, light coming straight from a light has already been counted, by the direct
//! light estimate at the vertex before, and adding it again would count it twice.
//!
//! This is slide 36's loop, written out:
//!
//! ```text
//! for each sample
//!     attenuation = (1, 1, 1); ray = camera ray through a random point of the pixel
//!     while the path may grow (the maximum depth, below)
//!         hit = intersect(ray);  if none: the background for a camera ray, else nothing; stop
//!         if ray is the camera ray: result += attenuation · emission(hit)
//!         result += attenuation · direct light at hit (one light, chosen at random)
//!         attenuation *= kd(hit)
//!         stop if the termination rules say so
//!         ray = cosine-weighted direction around the hit's normal
//! ```
//!
//! # Why point lights need the direct term
//!
//! Pure path tracing waits until a path happens to hit a light, and then adds the light's
//! emission times the attenuation (slide 16). A point light has no area: a random direction
//! finds it with probability zero, and a pure path tracer sees a scene lit only by point lights
//! as black (slide 37). Sampling the light at every vertex (*next-event estimation*) finds the
//! point light at every vertex it is visible from, and finds an area light far more often than
//! random bounces would, which is why area lights benefit too.
//!
//! # One light, chosen at random
//!
//! The candidates are the point light (if its intensity is not zero) and the emissive triangles
//! in the emitter list that the loader writes after the Hammersley points (slide 38: sample one
//! light, not all of them). Any choice works as long as the estimate is divided by the
//! probability of the choice made: its expectation is then the sum of all the lights'
//! contributions. [`choose_light`] takes the point light or the area lights with probability
//! 1/2 each when both exist, and the one kind there is otherwise. Among the triangles,
//! [`pick_emitter`] chooses triangle `k` with probability `A_k / A` (its share of the total area
//! `A`), by a binary search over the running sums of the areas in the list; [`sample_triangle`]
//! then puts a uniform point `y` on it, with density `1 / A_k` per unit area. Together every
//! point of every emitter has the density `1 / A`.
//!
//! An area light contributes through the solid angle a patch `dA` around `y` subtends at `x`,
//! `dω = cos θ_l dA / d²` (`θ_l` is the angle at the light between its normal and the direction
//! to `x`, `d` the distance). Per sample, with `p` the probability of choosing the area lights:
//!
//! ```text
//! D(x) ≈ (kd / π) · Ke · cos θ · cos θ_l / d² · A / p      if nothing blocks x → y, else 0
//! ```
//!
//! A light emits only from its front, the side its normal `(p1 - p0) x (p2 - p0)` points to
//! (the Cornell box's light faces down): seen from behind it is black, and it lights nothing
//! behind it ([`emitted`]). The point light's term is step 01's `direct_light`, divided by its
//! own probability of being chosen.
//!
//! # No recursion on TRaX
//!
//! The estimator reads naturally as a recursive function: the radiance at `x1` needs the
//! radiance at `x2`, which needs `x3`, and so on. A TRaX kernel must not recurse (slide 37): a
//! hardware thread's private memory is small, with no room for a stack frame per bounce. Nor
//! does it need to: the estimate above is a sum in which every term is the attenuation so far
//! times a direct light estimate, so a loop that carries the attenuation along computes it in
//! constant space ([`continue_path`]).
//!
//! # Path length: what `--ray-depth` counts
//!
//! `--ray-depth` (memory word 16) is the maximum *number of segments* of a path from the camera
//! to a light, as in Mitsuba's `max_depth`: the camera ray is segment 1, each bounce one more,
//! and the shadow ray of the direct light estimate the last. So
//!
//! - depth 1: only emitters seen directly (no direct lighting at all: the floor under a light is
//!   black);
//! - depth 2: direct lighting only, step 01's shading without the ambient term;
//! - depth 8: paths of up to seven reflections.
//!
//! At the vertex reached by segment `s` the direct light is added if `s + 1 <= depth`, and a new
//! bounce (segment `s + 1`) is traced only if its own direct light, segment `s + 2`, still fits:
//! `s + 2 <= depth`. A bounce that could only end in emission would add nothing, since emission
//! counts at the camera's hit alone.
//!
//! # Ending a path (slides 33-34)
//!
//! In a closed room a path would bounce forever; each of these rules stops it
//! ([`KajiyaSettings`], [`termination`]):
//!
//! - **Maximum depth**, always (above). Paths longer than the limit are missing, so the image is
//!   darker than the true answer: biased, by the light of the longer paths.
//! - **Minimum attenuation** (optional): stop once every channel of the attenuation is below a
//!   threshold. Those paths still carry light on average, so dropping them is biased low too,
//!   by more the higher the threshold.
//! - **Russian roulette** (optional, from a given number of segments on): go on with probability
//!   `q = min(1, largest channel of the attenuation)` and, when the path survives, divide the
//!   attenuation by `q`. On average the path then carries `q · T / q + (1 - q) · 0 = T`, exactly
//!   what it carried before: unbiased. The price is noise; it is paid mostly by paths that carry
//!   little light anyway.
//!
//! The defaults ([`KajiyaSettings::DEFAULT`]) play Russian roulette from five segments on,
//! with no minimum attenuation.
//!
//! # Two ways to spend rays (slide 32)
//!
//! More samples a pixel (option 2) also smooth the edges (anti-aliasing). Several indirect
//! rays at the first hit (option 1, [`KajiyaSettings::gi_rays`]) reuse the camera ray and the
//! first direct light estimate for several paths: each of the `gi_rays` paths continues on its
//! own, and their results are averaged. Both estimate the same image. Which one buys less noise
//! for the rays depends on where the noise comes from: option 1 averages only the light brought
//! by the paths after the first hit, while the noise of the first hit's direct light (one light
//! chosen at random, one point on it) and of the pixel's edges falls only with more samples.
//! The crate's tests print the error and the ray count of both in the Cornell box.
//!
//! # The background
//!
//! A camera ray that hits nothing shows the background colour (word 11), as in the earlier
//! steps. A bounce that leaves the scene brings back nothing: the background is what is behind
//! the scene, not a light (it is not in the direct light's candidates either). Treating it as a
//! sky that lights the scene would be the other consistent choice; for the Cornell box, open at
//! the front, it would pour a white sky in through the opening.
//!
//! Note that the Cornell box's `.light` file also places a point light, with the area light's
//! intensity, right under the area light, for the earlier steps, which know only point lights.
//! This kernel samples both, so it lights the box with both; a light file with intensity
//! `0 0 0` leaves the area light alone, as in the published box.
//!
//! # Mirrors and glass are black here
//!
//! This step knows one kind of surface, the Lambertian one: a surface reflects `kd`, and a
//! surface whose `kd` is black (`Kd 0 0 0` in the MTL file) reflects nothing at all. Mirrors and
//! glass are such surfaces (their light is in `Ks`, selected by MTL `illum` 3 to 7, which this
//! step does not read), so a camera ray that meets one shows only its emission, black; a path
//! that meets one ends there ([`Termination::Absorbed`]); and a shadow ray stops at one like at
//! any other surface, so glass casts the shadow of a stone. In `scenes/caustics/` the glass
//! sphere and the mirror are black, the sphere's shadow is whole and there is no caustic. Step
//! 06 follows paths through mirrors and glass.
//!
//! # Your part
//!
//! Write the bodies of [`sample_triangle`], [`triangle_pdf`], [`emitted`], [`choose_light`],
//! [`pick_emitter`], [`area_light_estimate`], [`direct_light_one`], [`termination`],
//! [`radiance`] and [`continue_path`]. The tests check each piece alone (the points on a
//! triangle are uniform, the emitters are picked by area, the roulette survives as often as it
//! says), compare the direct light under triangle lights, one of them and three of unequal area,
//! with the closed-form irradiance of a polygon, and render two closed spheres whose images are
//! known in closed form: one lit by a point light at its centre, where every bounce adds a known
//! share of light, and one whose walls glow, where next-event estimation must count the
//! emission once. They also check that Russian roulette leaves the mean alone while a minimum
//! attenuation does not. A test that fails names the function it suspects, the scene, what was
//! expected and what came.
//!
//! # The machine API you need
//!
//! Lights:
//!
//! - [`ctx.emitters()`](trax_sim::context::ThreadContext::emitters): the emitter list as
//!   `(address, count)`. Entry `k` is [`EMITTER_WORDS`](trax_sim::layout::EMITTER_WORDS) = 2
//!   words at `address + 2k`: word 0 the address of the emissive triangle's record (an int,
//!   [`ctx.loadi`](trax_sim::context::ThreadContext::loadi)), word 1 the running sum of the
//!   areas of entries `0..=k` (a float, [`ctx.loadf`](trax_sim::context::ThreadContext::loadf)),
//!   so the last entry's word 1 is the total area `A`. `count` is 0 in a scene without emitters.
//! - The triangle record at that address: [`TRIANGLE_WORDS`](trax_sim::bvh::TRIANGLE_WORDS) =
//!   11 words, `p0` in words 0-2, `p1` in 3-5, `p2` in 6-8 (three floats each:
//!   [`ctx.load_vec3(tri, 0)`](trax_sim::context::ThreadContext::load_vec3), `(tri, 3)`,
//!   `(tri, 6)`), the triangle's object id in word 9 and its material id in word 10 (an int).
//!   Its front is the side `(p1 - p0) x (p2 - p0)` points to.
//! - [`ctx.material_emission(id)`](trax_sim::context::ThreadContext::material_emission): the
//!   material's emitted radiance `Ke`, and
//!   [`ctx.material_kd(id)`](trax_sim::context::ThreadContext::material_kd) its `kd`: each in 4
//!   loads, where [`ctx.material(id)`](trax_sim::context::ThreadContext::material) reads all 16.
//! - [`ctx.light_intensity()`](trax_sim::context::ThreadContext::light_intensity): the point
//!   light's intensity; black means the scene has no point light.
//!   [`ctx.light()`](trax_sim::context::ThreadContext::light) gives its position as well (step
//!   01's `direct_light` reads it for you).
//!
//! Rays and hits:
//!
//! - [`ctx.bvh().intersect(&ray)`](trax_sim::context::BvhView::intersect): the closest
//!   [`Hit`]: its distance [`t`](trax_sim::ray::Hit::t), its
//!   [`material`](trax_sim::ray::Hit::material) id, and
//!   [`normal`](trax_sim::ray::Hit::normal), the unit geometric normal of the mesh, **not**
//!   turned toward the ray (step 01's [`facing_normal`] turns it).
//!   [`ctx.bvh().occluded(&ray)`](trax_sim::context::BvhView::occluded) only says whether
//!   something lies on the ray.
//! - [`Ray::shadow_to(p, y, epsilon)`](trax_sim::ray::Ray::shadow_to): the shadow ray from `p`
//!   to `y`, over `(epsilon, 1 - epsilon)` in units of the distance (its direction is `y - p`,
//!   not normalised).
//! - [`Ray::secondary(origin, dir, epsilon)`](trax_sim::ray::Ray::secondary): a bounce, over
//!   `(epsilon, ∞)` (its [`t_max`](trax_sim::ray::Ray::t_max) is infinite: a bounce goes as far
//!   as the scene does), with `epsilon` from
//!   [`ctx.epsilon()`](trax_sim::context::ThreadContext::epsilon).
//! - [`ctx.background()`](trax_sim::context::ThreadContext::background): what a camera ray that
//!   hits nothing shows.
//!
//! Settings and random numbers:
//!
//! - [`ctx.ray_depth()`](trax_sim::context::ThreadContext::ray_depth): `--ray-depth` (header
//!   word [`RAY_DEPTH`](trax_sim::layout::header::RAY_DEPTH)), the maximum number of segments.
//! - [`ctx.trax_rand()`](trax_sim::context::ThreadContext::trax_rand): a uniform number in
//!   `[0, 1)`. [`termination`] takes any [`Uniform`] source and calls
//!   [`rng.uniform()`](trax_sim::rng::Uniform::uniform); a `ThreadContext` is one, so the path
//!   loop passes `ctx`.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;
use step01_pixel_sampling::{direct_light, facing_normal, offset_point};
use step02_box_filter::box_filter;
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere};
use trax_sim::prelude::*;

/// The shadow ray toward a point on a light runs over `(SHADOW_EPSILON, 1 - SHADOW_EPSILON)` in
/// units of the distance to it, as step 01's shadow rays do: it stops just short of the light,
/// so the light's own triangle does not count as a blocker.
pub const SHADOW_EPSILON: f32 = 1e-4;

// ---- A uniform point on a triangle ------------------------------------------------------------

/// Barycentric weights `(b1, b2)` of `p1` and `p2` (the weight of `p0` is `1 - b1 - b2`) of a
/// point distributed uniformly over a triangle, from two uniform numbers in [0, 1): both
/// weights at least 0, their sum at most 1. Pdf: [`triangle_pdf`].
///
/// One way to get there, in two steps. Cut the triangle into segments parallel to the edge
/// `p1 p2`: the segment at `s` lies a fraction `s` of the way from `p0` to that edge, and its
/// length is `s` times the edge's. A uniform point of the triangle lies on segment `s` with a
/// density proportional to that length, so the marginal density of `s` on [0, 1] is `2s`, and
/// its distribution function is `F(s) = s²`. Inverting a distribution function turns a uniform
/// number into a number with that distribution (`s = F⁻¹(u)` has `P(s <= t) = P(u <= F(t)) =
/// F(t)`): that inverse is where a square root comes in. Given its segment, the point is
/// uniform along it, which the second number gives. The point's barycentric weights then follow
/// from where the segment's ends lie on the edges `p0 p1` and `p0 p2`.
///
/// Taking `s` uniform instead (no inversion) crowds the points toward `p0`, where the segments
/// are short. Any other construction that is uniform over the triangle is as good: the tests
/// check the distribution of the points, not the formula.
pub fn sample_triangle(u1: f32, u2: f32) -> (f32, f32) {
    // BEGIN SOLUTION
    // ANCHOR: sample_triangle_body
    let s = u1.sqrt();
    (u2 * s, (1.0 - u2) * s)
    // ANCHOR_END: sample_triangle_body
    // END SOLUTION
}

/// The area of the triangle `p0 p1 p2`: half the length of `(p1 - p0) x (p2 - p0)`.
pub fn triangle_area(p0: Vec3, p1: Vec3, p2: Vec3) -> f32 {
    0.5 * (p1 - p0).cross(p2 - p0).length()
}

/// The density of [`sample_triangle`]'s points on the triangle `p0 p1 p2`, per unit area:
/// `1 / area`, the same everywhere on the triangle.
pub fn triangle_pdf(p0: Vec3, p1: Vec3, p2: Vec3) -> f32 {
    // BEGIN SOLUTION
    1.0 / triangle_area(p0, p1, p2)
    // END SOLUTION
}

// ANCHOR: emitted
/// The radiance an emitter with emitted radiance `ke` and geometric normal `normal` sends back
/// along a ray travelling in direction `dir`: `ke` if the ray meets its front (the side the
/// normal points to, `normal · dir < 0`), black if it meets its back.
pub fn emitted(ke: Vec3, normal: Vec3, dir: Vec3) -> Vec3 {
    // BEGIN SOLUTION
    if normal.dot(dir) < 0.0 { ke } else { Vec3::ZERO }
    // END SOLUTION
}
// ANCHOR_END: emitted

// ---- Choosing a light -------------------------------------------------------------------------

/// Which light a direct light estimate asks, with the probability of that choice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LightChoice {
    /// The scene has no light: the direct light is black.
    Nothing,
    /// The point light, chosen with this probability.
    Point { probability: f32 },
    /// The emissive triangles, chosen with this probability (one of them is then picked by area).
    Area { probability: f32 },
}

// ANCHOR: choose_light
/// Chooses between the point light and the area lights with the uniform number `u` in [0, 1):
/// probability 1/2 each (point light for `u < 1/2`) when the scene has both, probability 1 for
/// the only kind it has. (Any split in (0, 1) gives an unbiased estimate, as long as the
/// probability the choice reports is the one it was made with: the tests check that, not the
/// 1/2.)
pub fn choose_light(has_point: bool, has_area: bool, u: f32) -> LightChoice {
    // BEGIN SOLUTION
    match (has_point, has_area) {
        (false, false) => LightChoice::Nothing,
        (true, false) => LightChoice::Point { probability: 1.0 },
        (false, true) => LightChoice::Area { probability: 1.0 },
        (true, true) if u < 0.5 => LightChoice::Point { probability: 0.5 },
        (true, true) => LightChoice::Area { probability: 0.5 },
    }
    // END SOLUTION
}
// ANCHOR_END: choose_light

// ANCHOR: pick_emitter
/// The index `k` of the entry of the emitter list at `list` (`count > 0` entries of 2 words:
/// triangle address, running sum of the areas up to and including `k`) that the uniform number
/// `u` in [0, 1) falls in: the first `k` whose running sum exceeds `u` times the total area,
/// found by a binary search over loads. Triangle `k` comes out with probability `A_k / A`.
pub fn pick_emitter(ctx: &mut ThreadContext, list: i32, count: i32, u: f32) -> i32 {
    // BEGIN SOLUTION
    let total = ctx.loadf(list, 2 * (count - 1) + 1);
    let target = u * total;
    // the answer lies in lo..=hi; u·total can round up to total, and then the last entry it is
    let (mut lo, mut hi) = (0, count - 1);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if ctx.loadf(list, 2 * mid + 1) > target {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
    // END SOLUTION
}
// ANCHOR_END: pick_emitter

/// One sample of the light the emissive triangles send to the point `p` with unit normal `n`
/// (facing the side the light should come from), before the surface's `kd / π`:
/// `Ke · cos θ · cos θ_l / d² · A` for a point `y` drawn with density `1 / A` over all the
/// emitters (total area `A`: [`pick_emitter`], then [`sample_triangle`]), or black if the light
/// faces away, `y` is below the surface, or something lies between `p` and `y`. Draws three
/// uniform numbers. Black if the scene has no emitters, or none with an area.
pub fn area_light_estimate(ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
    // BEGIN SOLUTION
    let (list, count) = ctx.emitters();
    if count <= 0 {
        return Vec3::ZERO;
    }
    let total = ctx.loadf(list, 2 * (count - 1) + 1);
    if total <= 0.0 {
        // emitters without area (only a scene built in code can have them) send no light
        return Vec3::ZERO;
    }
    let u = ctx.trax_rand();
    let k = pick_emitter(ctx, list, count, u);
    let tri = ctx.loadi(list, 2 * k);
    let (p0, p1, p2) = (ctx.load_vec3(tri, 0), ctx.load_vec3(tri, 3), ctx.load_vec3(tri, 6));
    let material = ctx.loadi(tri, 10) as u32;
    let ke = ctx.material_emission(material);
    // ANCHOR: area_light_geometry
    let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
    let (b1, b2) = sample_triangle(u1, u2);
    let y = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
    let light_normal = (p1 - p0).cross(p2 - p0).normalize();

    let to_light = y - p;
    let d2 = to_light.length_squared();
    let dir = to_light / d2.sqrt();
    let cos_surface = n.dot(dir);
    // the light shines from its front only: seen from behind it sends nothing
    let cos_light = -light_normal.dot(dir);
    if d2 <= 0.0 || cos_surface <= 0.0 || cos_light <= 0.0 {
        return Vec3::ZERO;
    }
    if ctx.bvh().occluded(&Ray::shadow_to(p, y, SHADOW_EPSILON)) {
        return Vec3::ZERO;
    }
    // the density of y is 1 / total per unit area
    ke * (cos_surface * cos_light / d2 * total)
    // ANCHOR_END: area_light_geometry
    // END SOLUTION
}

// ANCHOR: direct_light_one
/// An estimate of the direct light the hit `hit` of `ray` reflects back along the ray, from one
/// light chosen at random ([`choose_light`]): step 01's `direct_light` for the point light, or
/// `kd / π` times [`area_light_estimate`] for the area lights, divided by the probability of the
/// choice. Its expectation is the direct light of all the lights together. Draws one uniform
/// number for the choice when the scene has both kinds of light.
pub fn direct_light_one(ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
    // BEGIN SOLUTION
    let has_point = ctx.light_intensity().max_element() > 0.0;
    let has_area = ctx.emitters().1 > 0;
    let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
    match choose_light(has_point, has_area, u) {
        LightChoice::Nothing => Vec3::ZERO,
        LightChoice::Point { probability } => direct_light(ctx, ray, hit) / probability,
        LightChoice::Area { probability } => {
            let kd = ctx.material_kd(hit.material);
            let n = facing_normal(hit, ray);
            let p = offset_point(ctx, ray, hit.t, n);
            kd * FRAC_1_PI * area_light_estimate(ctx, p, n) / probability
        }
    }
    // END SOLUTION
}
// ANCHOR_END: direct_light_one

// ---- Ending paths ------------------------------------------------------------------------------

/// How paths end, besides the maximum depth, which always comes from `--ray-depth`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct KajiyaSettings {
    /// Stop a path once the largest channel of its attenuation is below this (biased low).
    pub min_attenuation: Option<f32>,
    /// Play Russian roulette before every segment after this many (unbiased): `Some(5)` traces
    /// the first five segments of a path for sure.
    pub roulette_from: Option<u32>,
    /// Indirect rays at the first hit, each continuing its own path, averaged (slide 32's
    /// option 1); 1 is option 2, one path a camera sample. 0 counts as 1.
    pub gi_rays: u32,
}

impl KajiyaSettings {
    /// Russian roulette from five segments on, no minimum attenuation, one path a camera sample.
    pub const DEFAULT: KajiyaSettings = KajiyaSettings { min_attenuation: None, roulette_from: Some(5), gi_rays: 1 };
}

impl Default for KajiyaSettings {
    fn default() -> Self {
        KajiyaSettings::DEFAULT
    }
}

/// What the termination rules decide for a path about to trace another segment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Termination {
    /// Go on, after dividing the attenuation by `survival` (the roulette's survival probability,
    /// or 1 when no roulette was played).
    Continue { survival: f32 },
    /// The attenuation is zero in every channel: nothing the path finds can count any more.
    Absorbed,
    /// The attenuation fell below [`KajiyaSettings::min_attenuation`].
    MinAttenuation,
    /// Russian roulette ended the path.
    Roulette,
}

// ANCHOR: termination
/// The termination rules for a path that has traced `segments` segments and has the attenuation
/// `attenuation` (after the reflection at its last vertex), about to trace one more: absorbed if
/// the attenuation is black; stopped if its largest channel is below the minimum attenuation; if
/// `segments >= roulette_from`, Russian roulette with survival probability
/// `q = min(1, largest channel)` (one uniform number from `rng`, drawn only if `q < 1`). The
/// maximum depth is the caller's business.
pub fn termination(settings: &KajiyaSettings, attenuation: Vec3, segments: u32, rng: &mut impl Uniform) -> Termination {
    // BEGIN SOLUTION
    let largest = attenuation.max_element();
    if largest <= 0.0 {
        return Termination::Absorbed;
    }
    if settings.min_attenuation.is_some_and(|min| largest < min) {
        return Termination::MinAttenuation;
    }
    match settings.roulette_from {
        Some(from) if segments >= from => {
            let q = largest.min(1.0);
            if q < 1.0 && rng.uniform() >= q { Termination::Roulette } else { Termination::Continue { survival: q } }
        }
        _ => Termination::Continue { survival: 1.0 },
    }
    // END SOLUTION
}
// ANCHOR_END: termination

// ---- The path ---------------------------------------------------------------------------------

// ANCHOR: radiance
/// The radiance a camera ray `ray` brings back, estimated along random paths: the background if
/// it hits nothing; else the emission of its hit ([`emitted`], one-sided), the direct light there
/// ([`direct_light_one`], if `--ray-depth` is 2 or more), and the average of
/// [`KajiyaSettings::gi_rays`] paths continued from the hit with [`continue_path`], each
/// starting with the attenuation `kd` of the hit.
pub fn radiance(ctx: &mut ThreadContext, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
    // BEGIN SOLUTION
    let max_depth = ctx.ray_depth().max(1) as u32;
    let Some(hit) = ctx.bvh().intersect(ray) else {
        return ctx.background();
    };
    let (emission, kd) = (ctx.material_emission(hit.material), ctx.material_kd(hit.material));
    // segment 1 ends on an emitter: a path of one segment
    let mut result = emitted(emission, hit.normal, ray.dir);
    // the direct light adds segment 2; a black surface (the light itself) reflects none
    if max_depth < 2 || kd.max_element() <= 0.0 {
        return result;
    }
    result += direct_light_one(ctx, ray, &hit);
    // ANCHOR: radiance_gi_rays
    let paths = settings.gi_rays.max(1);
    let mut indirect = Vec3::ZERO;
    for _ in 0..paths {
        indirect += continue_path(ctx, ray, &hit, kd, 1, max_depth, settings);
    }
    result + indirect / paths as f32
    // ANCHOR_END: radiance_gi_rays
    // END SOLUTION
}
// ANCHOR_END: radiance

/// The light gathered by one path continued from the hit `hit` of `ray`, the path's segment
/// number `segments`, with the attenuation `attenuation` (the product of the `kd`s up to and
/// including this hit's): while the termination rules let it, and while the next bounce's direct
/// light still fits in `max_depth` segments, draw a cosine-weighted direction around the hit's
/// normal (steps 03 and 04), trace it, and add the attenuation times the direct light
/// ([`direct_light_one`]) at the surface it reaches; then multiply the attenuation by that
/// surface's `kd`. Emission met on the way is not added, and a bounce that leaves the scene ends
/// the path (see the crate docs). A loop, not a recursion.
pub fn continue_path(
    ctx: &mut ThreadContext,
    ray: &Ray,
    hit: &Hit,
    attenuation: Vec3,
    segments: u32,
    max_depth: u32,
    settings: &KajiyaSettings,
) -> Vec3 {
    // BEGIN SOLUTION
    let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
    let mut result = Vec3::ZERO;
    let epsilon = ctx.epsilon();
    // ANCHOR: continue_path_loop
    // the bounce is segment `segments + 1`, its direct light segment `segments + 2`
    while segments + 2 <= max_depth {
        match termination(settings, attenuation, segments, ctx) {
            Termination::Continue { survival } => attenuation /= survival,
            _ => break,
        }
        let n = facing_normal(&hit, &ray);
        let origin = offset_point(ctx, &ray, hit.t, n);
        let local = sample_cosine_hemisphere(ctx);
        let dir = hemisphere_direction(&Onb::from_normal(n), local);
        ray = Ray::secondary(origin, dir, epsilon);
        segments += 1;
        let Some(next) = ctx.bvh().intersect(&ray) else {
            break;
        };
        hit = next;
        let kd = ctx.material_kd(hit.material);
        if kd.max_element() > 0.0 {
            result += attenuation * direct_light_one(ctx, &ray, &hit);
        }
        // the cosine pdf cancels cos θ / π: the reflection weighs kd
        attenuation *= kd;
    }
    // ANCHOR_END: continue_path_loop
    result
    // END SOLUTION
}

// ---- The kernel -------------------------------------------------------------------------------

/// Step 05's kernel: [`radiance`] of `--num-samples` random camera samples a pixel, averaged by
/// step 02's [`box_filter`], with paths of at most `--ray-depth` segments.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Kajiya {
    pub settings: KajiyaSettings,
}

/// The kernel with [`KajiyaSettings::DEFAULT`]: Russian roulette from five segments on.
pub static KAJIYA: Kajiya = Kajiya { settings: KajiyaSettings::DEFAULT };

impl Kernel for Kajiya {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        let color = box_filter(ctx, pixel, |ctx, ray| radiance(ctx, ray, &self.settings));
        ctx.image().set(pixel.i, pixel.j, color);
    }
}
