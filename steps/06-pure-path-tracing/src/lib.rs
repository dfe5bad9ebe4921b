//! Step 06: pure path tracing, mirrors and glass, tone mapping (slides 16 and 39-42).
//!
//! # The goal
//!
//! Step 05 asked a light at every vertex of a path how much it sends there directly. This step
//! drops that question and goes back to the most naive path tracer of slide 16: follow one
//! random path from the camera, multiply its attenuation by the colour of every surface it
//! bounces off, and when the path runs into a surface that glows, add that glow times the
//! attenuation. There are no light objects any more (slide 39): a light is a surface whose
//! material has an emission (MTL `Ke`), and the point light of the `.light` file is ignored.
//!
//! What this buys is generality. Every way light can travel from an emitter to the eye is a path
//! the tracer may find, including the ones next-event estimation cannot see: light focused by a
//! glass sphere onto the floor (a *caustic*), light seen in a mirror, the emitter seen through
//! glass. What it costs is noise: most paths never meet an emitter and bring back nothing
//! (slide 39, "bajillions of samples"). The kernel counts how many do; see [`PathCounters`].
//!
//! # The estimator
//!
//! The rendering equation at a surface point `x`, seen from direction `wo`:
//!
//! ```text
//! L(x, wo) = Le(x, wo) + ∫ f(x, wi, wo) · L_in(x, wi) · cos θi dwi
//! ```
//!
//! A path draws one direction `wi` from a density `pdf(wi)` and replaces the integral by
//! `f · L_in · cos θi / pdf`. Call the factor `f · cos θi / pdf` the *weight* of the bounce;
//! along a path `x1, x2, ...` the attenuation is the product of the weights so far, and
//!
//! ```text
//! L ≈ Le(x1) + T2 · Le(x2) + T3 · Le(x3) + ...     T1 = (1, 1, 1),  T(k+1) = T(k) · weight(x_k)
//! ```
//!
//! For the three kinds of surface this step knows, the weight is simple ([`scatter`]):
//!
//! - **Lambertian** (`f = kd / π`), with step 04's cosine-weighted direction
//!   (`pdf = cos θ / π`): the cosine and the π cancel, the weight is `kd`.
//! - **Perfect mirror**: the only direction is `wo` mirrored about the normal (the law of
//!   reflection, [`reflect`]); the weight is the mirror's colour `ks`.
//! - **Smooth dielectric** (glass): the light is either reflected or refracted. Fresnel's
//!   equations give the reflected share `F` ([`fresnel_dielectric`]); choosing reflection with
//!   probability `F` and refraction with `1 - F` makes the weight exactly 1 either way: the
//!   choice's probability cancels the share.
//!
//! Emission counts at every vertex, with step 05's one-sided rule ([`emitted`]): an emitter
//! shines from its front only.
//!
//! # Which surface: MTL `illum`
//!
//! The material's `illum` (word 0 of the TRaX material record) selects the surface, as the MTL
//! format's illumination models suggest ([`Surface::of`]):
//!
//! | `illum`        | surface                   | colour              |
//! |----------------|---------------------------|---------------------|
//! | 3, 5           | perfect mirror            | `Ks`                |
//! | 4, 6, 7        | smooth dielectric         | index of refraction `Ni` |
//! | anything else  | Lambertian                | `Kd`                |
//!
//! (3 is "reflection, ray traced", 5 the same with Fresnel; 4, 6 and 7 are the transparent
//! models.) A dielectric with `Ni` of 1 or less is treated as `Ni = 1.5`, since a glass the
//! light cannot tell from air makes no sense for a material marked transparent.
//!
//! # Why step 05 cannot render a caustic
//!
//! Under a glass sphere the floor is lit by light that went *through* the sphere. Step 05 finds
//! light at a floor point by a shadow ray toward a point on the light; that ray meets the glass
//! and counts as blocked (slide 38: direct light sampling "can't handle transparent
//! materials"), so the floor under the sphere is dark. The true light path is
//! emitter → glass → glass → floor → camera, and no straight line from the floor to the light
//! is on it. Pure path tracing finds it by chance: a path from the camera to the floor bounces
//! into the sphere, refracts through it, and happens to hit the emitter. A point light would be
//! found by no random path at all (slide 37); an area light behind glass is found as often as
//! its solid angle allows, which is why caustics come "for free" (slide 39), at the price of
//! noise.
//!
//! # Ending a path
//!
//! `--ray-depth` counts path segments, as in step 05: depth 1 shows the emitters seen directly,
//! depth 2 adds the light one bounce away, and so on. Step 05's [`termination`] rules apply
//! unchanged: Russian roulette from a given number of segments (unbiased), an optional minimum
//! attenuation (biased). A bounce that leaves the scene brings back nothing; a camera ray that
//! hits nothing shows the background (memory word 11), as before.
//!
//! # Tone mapping (slides 40-41)
//!
//! With the light reaching the image only through the few paths that find an emitter, the image
//! may be dark or have a few very bright pixels. [`tonemap`] maps the linear radiance to what a
//! display can show; the EXR the front end writes keeps the linear numbers, the PNG is tone
//! mapped.
//!
//! # Your part
//!
//! Write the bodies of [`reflect`], [`refract`], [`fresnel_dielectric`], [`scatter`] and
//! [`radiance`]. Directions follow the field's convention: `wo` points away from the surface,
//! back along the path (`wo = -ray.dir`), and the new direction `wi` away from it too. Each
//! function has a test file of its name (`cargo test -p step06-pure-path-tracing --test
//! refract`): the directions against Snell's law and the law of reflection, Fresnel's
//! equations against known values, `scatter`'s choices by their statistics, and `radiance` in a
//! closed box of glowing walls (whose radiance is a geometric series), on an emitter seen from
//! behind, against step 05's Cornell box block by block, and under a glass sphere that must
//! focus light. [`Surface::of`], [`PathCounters`] and the kernel are provided, and so is tone
//! mapping (the `trax-tonemap` crate, with its own tests).
//!
//! # The machine API you need
//!
//! [`reflect`], [`refract`] and [`fresnel_dielectric`] are vector arithmetic; [`scatter`] draws
//! from a [`Uniform`] source
//! ([`rng.uniform()`](trax_sim::rng::Uniform::uniform); the kernel passes `ctx`). [`radiance`]
//! reads the machine:
//!
//! - [`ctx.bvh().intersect(&ray)`](trax_sim::context::BvhView::intersect): the closest
//!   [`Hit`]; its [`normal`](trax_sim::ray::Hit::normal) is the mesh's
//!   geometric one, not turned toward the ray (which side the path is on matters for glass).
//! - [`ctx.material(id)`](trax_sim::context::ThreadContext::material): the whole
//!   [`Material`], whose
//!   [`illum`](trax_sim::context::Material::illum), [`kd`](trax_sim::context::Material::kd),
//!   [`ks`](trax_sim::context::Material::ks) and [`ni`](trax_sim::context::Material::ni)
//!   [`Surface::of`] turns into a surface, and whose
//!   [`emission`](trax_sim::context::Material::emission) is the only light there is.
//! - [`Ray::new(origin, dir, RayKind::Secondary)`](trax_sim::ray::Ray::new): a bounce over
//!   `(0, ∞)`, for an origin already lifted off the surface;
//!   [`ctx.background()`](trax_sim::context::ThreadContext::background) for a camera ray that
//!   misses.
//! - [`ctx.ray_depth()`](trax_sim::context::ThreadContext::ray_depth): `--ray-depth`, the
//!   most segments a path may have.
//! - [`ctx.count(slot, n)`](trax_sim::context::ThreadContext::count): adds to a counter of the
//!   report; [`PathCounters`] names the slots.

/// Tone mapping (slides 40-41): the `trax-tonemap` crate, provided with this step.
pub use trax_tonemap as tonemap;

use glam::Vec3;
use step01_pixel_sampling::{facing_normal, offset_point};
use step02_box_filter::box_filter;
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere};
pub use step05_kajiya_path_tracing::{KajiyaSettings, Termination, emitted, termination};
use trax_sim::prelude::*;
use trax_sim::stats::KERNEL_COUNTERS;

// ---- Directions --------------------------------------------------------------------------------

// ANCHOR: reflect
/// The direction `wi` in which a perfect mirror with unit normal `n` sends the path that
/// arrived from `wo` (a unit direction pointing away from the surface, back along the path:
/// `wo = -ray.dir`, as in pbrt). The law of reflection: `wi` lies in the plane of `wo` and `n`,
/// on the same side of the surface as `wo` but on the other side of the normal, at the same
/// angle to the normal (`θ_r = θ_i`). A unit vector; which side `n` faces does not matter.
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    // BEGIN SOLUTION
    -wo + 2.0 * wo.dot(n) * n
    // END SOLUTION
}
// ANCHOR_END: reflect

/// The direction `wt` in which the path that arrived from `wo` (a unit direction pointing away
/// from the surface, `wo · n > 0`) crosses a smooth boundary with unit normal `n`, where
/// `eta = η_i / η_t` is the index of refraction of `wo`'s side over that of the other side.
///
/// Snell's law: `wt` lies in the plane of `wo` and `n`, on the other side of the surface, on
/// the far side of the normal from `wo` (its component in the surface's plane points the other
/// way), and its angle `θ_t` to `-n` satisfies
///
/// ```text
/// η_i sin θ_i = η_t sin θ_t          (θ_i the angle between wo and n)
/// ```
///
/// A unit vector. `None` when no `θ_t` satisfies it, `sin θ_t > 1`: going from a denser medium
/// into a thinner one beyond the critical angle (`sin θ_c = η_t / η_i`, 41.8° from glass into
/// air), all the light is reflected (total internal reflection).
pub fn refract(wo: Vec3, n: Vec3, eta: f32) -> Option<Vec3> {
    // BEGIN SOLUTION
    // ANCHOR: refract_body
    let cos_i = wo.dot(n);
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t > 1.0 {
        return None;
    }
    let cos_t = (1.0 - sin2_t).sqrt();
    Some(-eta * wo + (eta * cos_i - cos_t) * n)
    // ANCHOR_END: refract_body
    // END SOLUTION
}

/// The share of unpolarised light a smooth boundary reflects (Fresnel's equations), for light
/// meeting it at the angle `θ_i` to the normal (`cos_i = cos θ_i`, in [0, 1]) on the side of
/// index `eta_i`, the other side having index `eta_t`: the mean of the reflectances of the two
/// polarisations,
///
/// ```text
/// r_s = (η_i cos θ_i - η_t cos θ_t) / (η_i cos θ_i + η_t cos θ_t)
/// r_p = (η_t cos θ_i - η_i cos θ_t) / (η_t cos θ_i + η_i cos θ_t)      F = (r_s² + r_p²) / 2
/// ```
///
/// with `θ_t` the angle of the refracted light (Snell's law, see [`refract`]); 1 under total
/// internal reflection. At normal incidence on glass (1 → 1.5) it is
/// `((1.5 - 1) / (1.5 + 1))² = 0.04`, from either side; at grazing incidence it tends to 1. The
/// lesson asks for these equations themselves, not Schlick's approximation of them.
pub fn fresnel_dielectric(cos_i: f32, eta_i: f32, eta_t: f32) -> f32 {
    // BEGIN SOLUTION
    // ANCHOR: fresnel_body
    let cos_i = cos_i.clamp(0.0, 1.0);
    let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
    if sin_t >= 1.0 {
        return 1.0;
    }
    let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    0.5 * (rs * rs + rp * rp)
    // ANCHOR_END: fresnel_body
    // END SOLUTION
}

// ---- Surfaces ----------------------------------------------------------------------------------

/// How a surface scatters light, from its material (see the crate docs for the `illum` table).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Surface {
    /// Diffuse, reflecting `kd`.
    Lambertian { kd: Vec3 },
    /// A perfect mirror reflecting `ks`.
    Mirror { ks: Vec3 },
    /// Smooth glass with this index of refraction; the outside is air (index 1).
    Dielectric { ior: f32 },
}

impl Surface {
    /// The index of refraction a transparent material without a usable `Ni` gets.
    pub const DEFAULT_IOR: f32 = 1.5;

    // ANCHOR: surface_of
    /// The surface a material describes: `illum` 3 or 5 a mirror, 4, 6 or 7 a dielectric,
    /// anything else Lambertian.
    pub fn of(material: &Material) -> Surface {
        match material.illum {
            3 | 5 => Surface::Mirror { ks: material.ks },
            4 | 6 | 7 => {
                let ior = if material.ni.is_finite() && material.ni > 1.0 { material.ni } else { Self::DEFAULT_IOR };
                Surface::Dielectric { ior }
            }
            _ => Surface::Lambertian { kd: material.kd },
        }
    }
    // ANCHOR_END: surface_of
}

/// One bounce: the direction the path goes on in, the weight `f · cos θ / pdf` its attenuation
/// is multiplied by, and which side of the surface the new ray leaves from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounce {
    pub wi: Vec3,
    pub weight: Vec3,
    /// True if `wi` goes through the surface (a refraction): the ray starts on the far side.
    pub transmitted: bool,
}

/// Draws the bounce of a path at a surface `surface` with geometric unit normal `normal` (for a
/// dielectric, its outside is the side `normal` points to), the path having arrived from the
/// unit direction `wo`: pointing away from the surface, back along the path (`wo = -ray.dir`).
///
/// - Lambertian: a cosine-weighted direction around the normal turned to `wo`'s side (steps 03
///   and 04), weight `kd`.
/// - Mirror: [`reflect`], weight `ks`.
/// - Dielectric: the mirror direction ([`reflect`]) or the refracted one ([`refract`]), entering
///   from air if `wo` is on the outside, leaving into air if it is on the inside. Fresnel's
///   share `F` of the light is reflected ([`fresnel_dielectric`]), so the expected weight of
///   the reflection must be `F` and that of the refraction `1 - F`: choose reflection with
///   probability `F` and the weight is 1 either way (another probability `p` works with the
///   weights `F / p` and `(1 - F) / (1 - p)`). Total internal reflection reflects.
///
/// Draws its uniform numbers from `rng`: the hemisphere sampler's for a Lambertian surface, one
/// for a dielectric, none for a mirror.
pub fn scatter(surface: Surface, wo: Vec3, normal: Vec3, rng: &mut impl Uniform) -> Bounce {
    // BEGIN SOLUTION
    // ANCHOR: scatter_match
    let n = if normal.dot(wo) < 0.0 { -normal } else { normal };
    match surface {
        Surface::Lambertian { kd } => {
            let wi = hemisphere_direction(&Onb::from_normal(n), sample_cosine_hemisphere(rng));
            Bounce { wi, weight: kd, transmitted: false }
        }
        Surface::Mirror { ks } => Bounce { wi: reflect(wo, n), weight: ks, transmitted: false },
        Surface::Dielectric { ior } => {
            let entering = normal.dot(wo) > 0.0;
            let (eta_i, eta_t) = if entering { (1.0, ior) } else { (ior, 1.0) };
            let f = fresnel_dielectric(wo.dot(n), eta_i, eta_t);
            let u = rng.uniform();
            match refract(wo, n, eta_i / eta_t) {
                Some(t) if u >= f => Bounce { wi: t.normalize(), weight: Vec3::ONE, transmitted: true },
                _ => Bounce { wi: reflect(wo, n), weight: Vec3::ONE, transmitted: false },
            }
        }
    }
    // ANCHOR_END: scatter_match
    // END SOLUTION
}

// ---- Path statistics ---------------------------------------------------------------------------

/// The kernel's own counters (slots of `Stats::kernel`), for the report after a render: the
/// lecture's claim that most paths find no light, in numbers.
#[derive(Clone, Copy, Debug)]
pub struct PathCounters;

impl PathCounters {
    /// Paths traced (camera samples).
    pub const PATHS: usize = 0;
    /// Paths that met an emitter's front at least once.
    pub const REACHED_EMITTER: usize = 1;
    /// Segments traced, summed over all paths (a path of `k` segments counts `k`).
    pub const SEGMENTS: usize = 2;
    /// Paths whose last ray left the scene.
    pub const ESCAPED: usize = 3;
    /// First slot of the energy by path length: slot `ENERGY + k - 1` holds the luminance the
    /// paths brought back from emitters met at segment `k`, the last slot also everything
    /// longer, in units of [`PathCounters::ENERGY_UNIT`].
    pub const ENERGY: usize = 4;
    /// Path lengths with a slot of their own; longer ones share the last.
    pub const ENERGY_SLOTS: usize = KERNEL_COUNTERS - Self::ENERGY;
    /// Energy is counted in integer units of 2^-20 (so sums are exact and the same at any
    /// thread count); contributions below that are lost to the report, not to the image.
    pub const ENERGY_UNIT: f64 = 1.0 / (1u64 << 20) as f64;

    /// Adds a contribution `c` found at path segment `segment` (1 = the camera ray).
    pub fn add_energy(ctx: &mut ThreadContext, segment: u32, c: Vec3) {
        let luminance = tonemap::luminance(c) as f64;
        if luminance.is_finite() && luminance > 0.0 {
            let slot = Self::ENERGY + (segment.max(1) as usize - 1).min(Self::ENERGY_SLOTS - 1);
            ctx.count(slot, (luminance / Self::ENERGY_UNIT).round() as u64);
        }
    }

    /// The lines of the report.
    pub fn report(stats: &Stats) -> String {
        use std::fmt::Write as _;
        let k = &stats.kernel.0;
        let paths = k[Self::PATHS];
        let share = |n: u64, d: u64| if d == 0 { 0.0 } else { 100.0 * n as f64 / d as f64 };
        let mut s = String::from("Path statistics (pure path tracing):\n");
        let _ = writeln!(s, "   paths               {paths}");
        let reached = k[Self::REACHED_EMITTER];
        let _ = writeln!(s, "   reached an emitter  {reached}  ({:.2} %)", share(reached, paths));
        let _ = writeln!(s, "   left the scene      {}  ({:.2} %)", k[Self::ESCAPED], share(k[Self::ESCAPED], paths));
        let mean = if paths == 0 { 0.0 } else { k[Self::SEGMENTS] as f64 / paths as f64 };
        let _ = writeln!(s, "   mean path length    {mean:.3} segments");
        let energy = &k[Self::ENERGY..];
        let total: u64 = energy.iter().sum();
        let _ = writeln!(s, "   energy by path length (segments from the camera to the emitter):");
        let last = energy.iter().rposition(|&e| e > 0).unwrap_or(0);
        for (i, &e) in energy.iter().enumerate().take(last + 1) {
            let label = if i + 1 == Self::ENERGY_SLOTS { format!("{}+", i + 1) } else { format!("{}", i + 1) };
            let _ = writeln!(s, "      {label:>3}  {:6.2} %", share(e, total));
        }
        s
    }
}

// ---- The path ----------------------------------------------------------------------------------

/// The radiance a camera ray brings back along one random path: the background if it hits
/// nothing; else, at every surface the path reaches (segment `k`, the camera ray being segment
/// 1), the attenuation times the surface's emission ([`emitted`]); then, if another segment
/// still fits in `--ray-depth` and the [`termination`] rules allow it (called with the number of
/// segments traced so far), the path bounces ([`scatter`]), its attenuation multiplied by the
/// bounce's weight and divided by the roulette's survival probability. A bounce that leaves the
/// scene ends the path. A loop, not a recursion.
///
/// Also counts, through [`PathCounters`]: one path, its segments, whether it reached an
/// emitter or left the scene, and the luminance it brought back at each segment.
pub fn radiance(ctx: &mut ThreadContext, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
    // BEGIN SOLUTION
    let max_depth = ctx.ray_depth().max(1) as u32;
    ctx.count(PathCounters::PATHS, 1);
    let mut ray = *ray;
    let mut attenuation = Vec3::ONE;
    let mut result = Vec3::ZERO;
    let mut segments = 0;
    let mut reached = false;
    // ANCHOR: radiance_loop
    loop {
        segments += 1;
        let Some(hit) = ctx.bvh().intersect(&ray) else {
            ctx.count(PathCounters::ESCAPED, 1);
            if segments == 1 {
                result = ctx.background();
            }
            break;
        };
        let material = ctx.material(hit.material);
        let le = emitted(material.emission, hit.normal, ray.dir);
        if le.max_element() > 0.0 {
            reached = true;
            let c = attenuation * le;
            PathCounters::add_energy(ctx, segments, c);
            result += c;
        }
        if segments + 1 > max_depth {
            break;
        }
        let bounce = scatter(Surface::of(&material), -ray.dir, hit.normal, ctx);
        attenuation *= bounce.weight;
        match termination(settings, attenuation, segments, ctx) {
            Termination::Continue { survival } => attenuation /= survival,
            _ => break,
        }
        let n = facing_normal(&hit, &ray);
        let side = if bounce.transmitted { -n } else { n };
        // The origin is already lifted off the surface, so the ray starts at distance 0: a
        // minimum distance on top would skip a wall nearer than it, as in a room's corners,
        // and let the path slip out of a closed room.
        let origin = offset_point(ctx, &ray, hit.t, side);
        ray = Ray::new(origin, bounce.wi, RayKind::Secondary);
    }
    // ANCHOR_END: radiance_loop
    ctx.count(PathCounters::SEGMENTS, segments as u64);
    ctx.count(PathCounters::REACHED_EMITTER, reached as u64);
    result
    // END SOLUTION
}

// ---- The kernel --------------------------------------------------------------------------------

/// Step 06's kernel: [`radiance`] of `--num-samples` random camera samples a pixel, averaged by
/// step 02's [`box_filter`], with paths of at most `--ray-depth` segments; one path a sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PurePathTracer {
    /// Step 05's termination rules (its `gi_rays` does not apply here).
    pub settings: KajiyaSettings,
}

/// The kernel with Russian roulette from five segments on.
pub static PURE_PATH_TRACER: PurePathTracer = PurePathTracer { settings: KajiyaSettings::DEFAULT };

impl Kernel for PurePathTracer {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        let color = box_filter(ctx, pixel, |ctx, ray| radiance(ctx, ray, &self.settings));
        ctx.image().set(pixel.i, pixel.j, color);
    }

    fn report(&self, stats: &Stats) -> Option<String> {
        Some(PathCounters::report(stats))
    }
}
