//! Step 04: random directions on the hemisphere (slides 24-27), and ambient occlusion with them.
//!
//! # The goal
//!
//! From a hit point, a path tracer goes on in one random direction, and ambient occlusion looks
//! around the point in many. Either way we need directions drawn at random on the *hemisphere*
//! around the surface normal: the half of the unit sphere on the side the normal points to.
//! The samplers below work in the local frame of step 03, where the normal is the z axis: they
//! return a unit vector `(u, v, w)` with `w >= 0`, and `w` is cos θ, θ being the angle from the
//! normal. [`hemisphere_direction`] then turns it into a world direction, `X·u + Y·v + N·w`
//! (slide 26), with the frame `X, Y, N` of [`Onb::from_normal`].
//!
//! Every sampler comes with its *pdf*: the density of its directions per unit solid angle
//! (steradian). A Monte Carlo estimator divides by it, and the tests check each sampler against
//! its pdf with a chi-square test.
//!
//! # Two samplers (slide 24)
//!
//! **Option 1, the hemicube.** Put a half cube `[-1, 1] x [-1, 1] x [0, 1]` on the surface,
//! draw points uniformly inside it, keep the first one that lies inside the unit half-ball, and
//! scale it to length 1 ([`sample_hemicube_rejection`]). The half-ball looks the same in every
//! direction from its centre, so every direction is equally likely: the pdf is constant, and
//! as the hemisphere spans 2π steradians, it is `1 / (2π)` ([`uniform_hemisphere_pdf`]). About
//! half of the points are thrown away (the half-ball fills 2π/3 of the box's volume 4).
//!
//! **Option 2, the disc.** Draw a point `(u, v)` uniformly in the unit disc, by drawing in the
//! square `[-1, 1]²` until the point falls inside the circle (slide 25's do/while loop,
//! [`sample_disc_rejection`]), then push it straight up onto the hemisphere: the height that
//! makes the vector unit length is `w = √(1 - u² - v²)` (slide 26, [`project_to_hemisphere`]).
//! These directions are not uniform. A small patch of directions of solid angle dω at angle θ
//! from the normal lies over a patch of the disc of area `cos θ · dω` (its shadow cast straight
//! down), and the disc points have density `1/π` per unit area, so the pdf is
//! `cos θ / π` ([`cosine_hemisphere_pdf`]): directions crowd around the normal and thin out
//! toward the horizon (slide 27). That is *cosine weighting*, and it is what we want.
//!
//! # Why cosine weighting pays
//!
//! A Lambertian surface with diffuse colour `kd` reflects
//!
//! ```text
//! L_out = ∫ f · L_in(ω) · cos θ dω      over the hemisphere, with f = kd / π.
//! ```
//!
//! One direction ω drawn with pdf `p` gives the unbiased estimate `f · L_in(ω) · cos θ / p(ω)`.
//! With the uniform pdf `1 / (2π)` the estimate is `2 kd · L_in · cos θ`: the cosine stays in
//! every sample, so even under a perfectly even sky the estimates scatter between 0 and
//! `2 kd L`. With the cosine pdf it cancels:
//!
//! ```text
//! (kd / π) · L_in · cos θ / (cos θ / π) = kd · L_in
//! ```
//!
//! The sample positions already carry Lambert's cosine, so the shader must not multiply by it a
//! second time (slide 27), and what is left varies only as much as the incoming light does.
//!
//! # The kernel: ambient occlusion
//!
//! Until now every surface got the same constant ambient light, `AMBIENT · kd` (step 01), even
//! in a corner or under a block. Ambient occlusion, one of the global-illumination methods of
//! slide 15, scales it by how open the surroundings of the point are:
//!
//! ```text
//! A = (1/π) ∫ V(ω) cos θ dω
//! ```
//!
//! where `V(ω)` is 1 if a ray from the point in direction ω meets nothing within the occlusion
//! distance, and 0 if it does. `A` is 1 on an open plane and 0 at the bottom of a narrow well.
//! [`ambient_visibility`] estimates it with [`AoSettings::rays`] rays: with the cosine sampler
//! each ray that gets through scores 1, with the uniform one it scores
//! `cos θ / (π · 1/(2π)) = 2 cos θ`. Both have expectation `A`; the first varies less (the
//! crate's noise test measures by how much).
//!
//! [`AmbientOcclusion`] shows `A` itself, as a grey level: white where a point sees its
//! surroundings open, darker the more nearby geometry closes them off (the corners, the floor
//! around and under the blocks), whatever the point's colour or its direct light. That is the
//! picture ambient occlusion is known by. Put into the shading, as
//! `direct light + AMBIENT · kd · A + emission` ([`shade_occluded`]), it only scales the small
//! ambient term, and the render would hardly differ from step 01's.
//!
//! # Your part
//!
//! Write the bodies of the samplers and pdfs ([`sample_hemicube_rejection`],
//! [`uniform_hemisphere_pdf`], [`sample_disc_rejection`], [`project_to_hemisphere`],
//! [`sample_cosine_hemisphere`], [`cosine_hemisphere_pdf`]) and of [`ambient_visibility`];
//! [`hemisphere_direction`] is step 03's [`Onb::to_world`].
//!
//! The tests judge what each function computes, not how: they compare the histogram of a
//! million directions of each sampler with the density it must have (whatever order it draws
//! its random numbers in), check each pdf against its formula, the projection against its
//! definition, and the ambient-occlusion estimate against answers worked out by hand, and they
//! render the Cornell box with both samplers.
//!
//! # The machine API you need
//!
//! The samplers take their random numbers from any source of uniform numbers:
//!
//! - [`Uniform`], with its one method
//!   [`rng.uniform()`](trax_sim::rng::Uniform::uniform): the next number, uniform in `[0, 1)`.
//!   A [`ThreadContext`] is one (each call is a
//!   [`trax_rand()`](trax_sim::context::ThreadContext::trax_rand)), so a kernel passes `ctx`
//!   where a sampler asks for `rng`; the tests pass a seeded
//!   [`TraxRng`](trax_sim::rng::TraxRng).
//!
//! [`ambient_visibility`] traces rays:
//!
//! - [`Ray::secondary(origin, dir, epsilon)`](trax_sim::ray::Ray::secondary): a ray counted as
//!   secondary, over `(epsilon, ∞)`. Its [`t_max`](trax_sim::ray::Ray::t_max) is **infinite**:
//!   the occlusion distance [`AoSettings::distance`] is not applied for you, so set the ray's
//!   `t_max` field to it yourself, or every wall of the box, however far, counts as an
//!   occluder.
//! - [`ctx.epsilon()`](trax_sim::context::ThreadContext::epsilon): `--epsilon` (header word
//!   [`EPSILON`](trax_sim::layout::header::EPSILON)), the ray's `t_min`.
//! - [`ctx.bvh().occluded(&ray)`](trax_sim::context::BvhView::occluded): whether anything lies
//!   on the ray between `t_min` and `t_max`, cheaper than
//!   [`intersect`](trax_sim::context::BvhView::intersect), which finds the closest hit.
//!
//! The provided code reads the rest: [`shade_occluded`] takes `kd`
//! ([`Material::kd`](trax_sim::context::Material::kd)) from
//! [`ctx.material(id)`](trax_sim::context::ThreadContext::material) with the hit's
//! [`Hit::material`](trax_sim::ray::Hit::material), and [`scene_size`] reads the BVH root's
//! box through [`ctx.loadi(0, header::START_SCENE)`](trax_sim::layout::header::START_SCENE)
//! and [`ctx.load_vec3`](trax_sim::context::ThreadContext::load_vec3).

use std::f32::consts::{FRAC_1_PI, PI};

use glam::Vec3;
use step01_pixel_sampling::{AMBIENT, direct_light, facing_normal};
use step02_box_filter::box_filter;
pub use step03_orthonormal_basis::Onb;
use trax_sim::layout::header;
use trax_sim::prelude::*;

// ---- Option 1: uniform directions from the hemicube ------------------------------------------

// ANCHOR: sample_hemicube_rejection
/// A uniformly distributed unit direction on the hemisphere around +z (option 1 of slide 24).
///
/// Draws points in the half cube `[-1, 1] x [-1, 1] x [0, 1]` until one lies inside the unit
/// half-ball, and not at its centre (which has no direction), then scales it to length 1. Uses
/// three uniform numbers a try, in any order, about 1.9 tries on average. Pdf:
/// [`uniform_hemisphere_pdf`].
pub fn sample_hemicube_rejection(rng: &mut impl Uniform) -> Vec3 {
    // BEGIN SOLUTION
    loop {
        let p = Vec3::new(2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, rng.uniform());
        let r2 = p.length_squared();
        if r2 > 0.0 && r2 < 1.0 {
            return p / r2.sqrt();
        }
    }
    // END SOLUTION
}
// ANCHOR_END: sample_hemicube_rejection

// ANCHOR: uniform_hemisphere_pdf
/// The density of [`sample_hemicube_rejection`] at the unit direction `local`, per steradian:
/// `1 / (2π)` on the hemisphere `z >= 0`, 0 below it.
pub fn uniform_hemisphere_pdf(local: Vec3) -> f32 {
    // BEGIN SOLUTION
    if local.z >= 0.0 { 0.5 * FRAC_1_PI } else { 0.0 }
    // END SOLUTION
}
// ANCHOR_END: uniform_hemisphere_pdf

// ---- Option 2: cosine-weighted directions from the disc --------------------------------------

// ANCHOR: sample_disc_rejection
/// A uniform point `(u, v)` of the open unit disc, by rejection from the square `[-1, 1]²`
/// (slide 25): draw until `u² + v² < 1`. Accepts π/4 of the tries.
pub fn sample_disc_rejection(rng: &mut impl Uniform) -> (f32, f32) {
    // BEGIN SOLUTION
    loop {
        let u = rng.uniform() * 2.0 - 1.0;
        let v = rng.uniform() * 2.0 - 1.0;
        if u * u + v * v < 1.0 {
            return (u, v);
        }
    }
    // END SOLUTION
}
// ANCHOR_END: sample_disc_rejection

// ANCHOR: project_to_hemisphere
/// The point of the upper unit hemisphere straight above the disc point `(u, v)`:
/// `(u, v, √(1 - u² - v²))` (slide 26). The radicand is clamped at 0, so a point on or, by
/// rounding, just outside the circle lands on the horizon instead of giving NaN.
pub fn project_to_hemisphere(u: f32, v: f32) -> Vec3 {
    // BEGIN SOLUTION
    Vec3::new(u, v, (1.0 - u * u - v * v).max(0.0).sqrt())
    // END SOLUTION
}
// ANCHOR_END: project_to_hemisphere

// ANCHOR: sample_cosine_hemisphere
/// A cosine-weighted unit direction on the hemisphere around +z (option 2 of slide 24): a
/// uniform disc point projected up. Pdf: [`cosine_hemisphere_pdf`].
pub fn sample_cosine_hemisphere(rng: &mut impl Uniform) -> Vec3 {
    // BEGIN SOLUTION
    let (u, v) = sample_disc_rejection(rng);
    project_to_hemisphere(u, v)
    // END SOLUTION
}
// ANCHOR_END: sample_cosine_hemisphere

// ANCHOR: cosine_hemisphere_pdf
/// The density of [`sample_cosine_hemisphere`] at the unit direction `local`, per steradian:
/// `cos θ / π = local.z / π` on the hemisphere `z >= 0`, 0 below it.
pub fn cosine_hemisphere_pdf(local: Vec3) -> f32 {
    // BEGIN SOLUTION
    if local.z >= 0.0 { local.z * FRAC_1_PI } else { 0.0 }
    // END SOLUTION
}
// ANCHOR_END: cosine_hemisphere_pdf

// ---- Choosing a sampler, and leaving the local frame -----------------------------------------

/// Which of the lecture's two hemisphere samplers to use.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum HemisphereSampler {
    /// Option 1: uniform directions from the hemicube ([`sample_hemicube_rejection`]).
    Uniform,
    /// Option 2: cosine-weighted directions from the disc ([`sample_cosine_hemisphere`]).
    Cosine,
}

impl HemisphereSampler {
    /// A unit direction around +z drawn with this sampler.
    pub fn sample(&self, rng: &mut impl Uniform) -> Vec3 {
        match self {
            HemisphereSampler::Uniform => sample_hemicube_rejection(rng),
            HemisphereSampler::Cosine => sample_cosine_hemisphere(rng),
        }
    }

    /// This sampler's density at the unit direction `local`, per steradian.
    pub fn pdf(&self, local: Vec3) -> f32 {
        match self {
            HemisphereSampler::Uniform => uniform_hemisphere_pdf(local),
            HemisphereSampler::Cosine => cosine_hemisphere_pdf(local),
        }
    }

    /// Lower-case name, for messages and file names.
    pub fn name(&self) -> &'static str {
        match self {
            HemisphereSampler::Uniform => "uniform",
            HemisphereSampler::Cosine => "cosine",
        }
    }
}

/// The world direction of the local direction `local = (u, v, w)` in the frame `onb`:
/// `X·u + Y·v + N·w` (slide 26), which is step 03's [`Onb::to_world`]. A direction around +z
/// becomes one around the normal `onb.z`, at the same angle θ from it, so the pdf of the result
/// is the pdf of `local`. Provided: the step-03 function under the name the later steps use.
pub fn hemisphere_direction(onb: &Onb, local: Vec3) -> Vec3 {
    onb.to_world(local)
}

// ---- Ambient occlusion -----------------------------------------------------------------------

/// Rays a shading point sends for its ambient-occlusion estimate, for every camera sample.
///
/// A constant rather than `--ray-depth` (which will count bounces in the path tracer): the pixel
/// already averages `--num-samples` camera samples, each at a slightly different point, so the
/// estimate converges with the sample count either way. Eight rays a sample keep the camera ray
/// from dominating the cost of the estimate.
pub const AO_RAYS: u32 = 8;

/// The occlusion distance as a fraction of the scene's size (the largest side of its bounding
/// box). Geometry farther away than this does not darken a point.
///
/// Why not infinitely far: the Cornell box is closed on five sides, so with unlimited rays
/// nearly every ray would end on a wall and `A` would only say how much of the open front a
/// point sees. The ambient term stands for light arriving from all around; ambient occlusion
/// models how nearby geometry (corners, the gap under a block) shuts it out. A quarter of the
/// scene (140 mm in the 559 mm Cornell box) darkens the corners and the floor around the blocks
/// and leaves the middle of the walls open.
pub const AO_RANGE: f32 = 0.25;

/// What one ambient-occlusion estimate needs besides the point and its normal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AoSettings {
    /// Rays per estimate (at least 1).
    pub rays: u32,
    /// How far a ray looks for an occluder, in scene units (its `t_max`; directions are unit).
    pub distance: f32,
    /// How far the rays' origin is lifted off the surface along the normal, in scene units.
    pub offset: f32,
}

impl AoSettings {
    /// [`AO_RAYS`] rays reaching [`AO_RANGE`] times the scene's size, starting `--epsilon`
    /// times the scene's size off the surface. The size is read from the bounding box of the BVH
    /// root (words 0-5 of the node at memory word 8), as a TRaX kernel would.
    ///
    /// The offset: `--epsilon` (memory word 18, 1e-4 by default) is meant for scenes about one
    /// unit across, and the Cornell box is 559 mm across. Its hit points are computed from a
    /// camera 800 mm in front of it, so they are off by a few f32 steps of numbers near 1000
    /// (one step is 6e-5 mm): a ray could restart just below its own triangle. Scaled by the
    /// scene, the offset is 0.056 mm, a hundred times that error and more, and still far thinner
    /// than anything in the box, so no ray starts behind a neighbouring surface. The origin is moved along the normal
    /// rather than a larger `t_min` being used, because a ray at angle θ from the normal only
    /// clears a surface error `e` after `e / cos θ`, which no fixed `t_min` covers at grazing
    /// angles.
    pub fn for_scene(ctx: &mut ThreadContext) -> AoSettings {
        let size = scene_size(ctx);
        AoSettings { rays: AO_RAYS, distance: AO_RANGE * size, offset: ctx.epsilon() * size }
    }
}

/// The largest side of the scene's bounding box: the BVH root's box, read with six loads.
pub fn scene_size(ctx: &mut ThreadContext) -> f32 {
    let root = ctx.loadi(0, header::START_SCENE);
    let lo = ctx.load_vec3(root, 0);
    let hi = ctx.load_vec3(root, 3);
    (hi - lo).max_element()
}

/// An estimate of the ambient visibility `A = (1/π) ∫ V(ω) cos θ dω` at the point `p` with unit
/// normal `n` (facing the viewer): the mean over `ao.rays` directions ω drawn with `sampler` in
/// the frame [`Onb::from_normal`]`(n)` of `V(ω) cos θ / (π p(ω))`, where `V(ω)` is 1 if nothing
/// lies within `ao.distance` along ω. With the cosine sampler a free ray scores 1, with the
/// uniform sampler `2 cos θ`.
///
/// The rays ([`Ray::secondary`], counted as secondary rays, `t_min = --epsilon`) start at
/// `p + ao.offset · n`; see [`AoSettings::for_scene`] for why.
pub fn ambient_visibility(
    ctx: &mut ThreadContext,
    sampler: HemisphereSampler,
    p: Vec3,
    n: Vec3,
    ao: &AoSettings,
) -> f32 {
    // BEGIN SOLUTION
    let onb = Onb::from_normal(n);
    let origin = p + n * ao.offset;
    let epsilon = ctx.epsilon();
    let mut sum = 0.0;
    // ANCHOR: ambient_visibility_loop
    for _ in 0..ao.rays {
        let local = sampler.sample(ctx);
        let pdf = sampler.pdf(local);
        if pdf <= 0.0 {
            // a direction the sampler (almost) never makes: it scores 0
            continue;
        }
        let dir = hemisphere_direction(&onb, local);
        let ray = Ray { t_max: ao.distance, ..Ray::secondary(origin, dir, epsilon) };
        if !ctx.bvh().occluded(&ray) {
            sum += local.z / (PI * pdf);
        }
    }
    sum / ao.rays as f32
    // ANCHOR_END: ambient_visibility_loop
    // END SOLUTION
}

// ---- The kernel ------------------------------------------------------------------------------

/// Step 04's kernel: the ambient visibility `A` of the point each camera ray hits, as grey
/// `(A, A, A)` (the background where the ray hits nothing), over `--num-samples` random camera
/// samples a pixel averaged by step 02's [`box_filter`]. Each camera sample makes its own
/// estimate of `A` with [`AO_RAYS`] rays drawn by `sampler`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AmbientOcclusion {
    pub sampler: HemisphereSampler,
}

/// Ambient occlusion with cosine-weighted rays (option 2): the kernel to use.
pub static COSINE: AmbientOcclusion = AmbientOcclusion { sampler: HemisphereSampler::Cosine };

/// Ambient occlusion with uniform rays (option 1): the same image on average, noisier.
pub static UNIFORM: AmbientOcclusion = AmbientOcclusion { sampler: HemisphereSampler::Uniform };

impl AmbientOcclusion {
    /// The grey level seen along the camera ray `ray`: the background if it hits nothing, else
    /// the ambient visibility `A` of the hit point, in every channel.
    pub fn shade_ray(&self, ctx: &mut ThreadContext, ray: &Ray, ao: &AoSettings) -> Vec3 {
        shade_visibility(ctx, ray, |ctx, p, n| ambient_visibility(ctx, self.sampler, p, n, ao))
    }
}

/// The picture of [`AmbientOcclusion::shade_ray`] with the ambient visibility estimated by
/// `visibility(ctx, p, n)` at the hit point `p` with facing normal `n`: the background if the
/// ray hits nothing, else `(A, A, A)`. The catalogue renders other estimators of `A` with it.
pub fn shade_visibility(
    ctx: &mut ThreadContext,
    ray: &Ray,
    mut visibility: impl FnMut(&mut ThreadContext, Vec3, Vec3) -> f32,
) -> Vec3 {
    match ctx.bvh().intersect(ray) {
        Some(hit) => {
            let n = facing_normal(&hit, ray);
            Vec3::splat(visibility(ctx, ray.at(hit.t), n))
        }
        None => ctx.background(),
    }
}

/// Step 01's shading with its constant ambient term scaled by the ambient visibility, which
/// `visibility(ctx, p, n)` estimates at the hit point `p` with facing normal `n`: the background
/// if the ray hits nothing, else `direct light + AMBIENT · kd · A + emission`. Ambient
/// occlusion as a lighting term, beside the kernel's picture of `A` alone
/// ([`AmbientOcclusion`]); the tests shade with it to judge an estimator of `A` in a whole
/// scene.
pub fn shade_occluded(
    ctx: &mut ThreadContext,
    ray: &Ray,
    mut visibility: impl FnMut(&mut ThreadContext, Vec3, Vec3) -> f32,
) -> Vec3 {
    match ctx.bvh().intersect(ray) {
        Some(hit) => {
            let material = ctx.material(hit.material);
            let n = facing_normal(&hit, ray);
            let a = visibility(ctx, ray.at(hit.t), n);
            direct_light(ctx, ray, &hit) + AMBIENT * material.kd * a + material.emission
        }
        None => ctx.background(),
    }
}

impl Kernel for AmbientOcclusion {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        let ao = AoSettings::for_scene(ctx);
        let color = box_filter(ctx, pixel, |ctx, ray| self.shade_ray(ctx, ray, &ao));
        ctx.image().set(pixel.i, pixel.j, color);
    }
}
