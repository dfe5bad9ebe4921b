//! Step 06's checks, listed once, on [`Step06`] as the catalogue's [`Implementation`]; and the
//! step's students who made one plausible mistake (mutants), and students who solved the step
//! another correct way (alternatives).
//!
//! A student is a type implementing [`Student`]: the three functions of step 06's exercise that
//! call no other ([`Student::REFLECT`], [`Student::REFRACT`], [`Student::FRESNEL`]), each
//! defaulting to the reference solution, and a mistake or alternative in `scatter` or
//! `radiance`, if any. As in a student's code, the functions call each other: the copy of
//! `scatter` ([`scatter_as`]) calls the student's `reflect`, `refract` and `fresnel_dielectric`,
//! and the copy of `radiance` ([`radiance_as`]) the student's `scatter`; so a mistake in
//! `refract` reaches the renders too. A mutant replaces one function, or switches one mistake on
//! in the copies of the solution's `scatter` and `radiance` here ([`BounceVariant`],
//! [`PathVariant`]). The checks see every one of them through `fn` pointers ([`Step06::of`]).

use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use glam::Vec3;
use step01_pixel_sampling::{facing_normal, offset_point};
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere, sample_hemicube_rejection};
use step05_kajiya_path_tracing::direct_light_one;
use step06_pure_path_tracing::{
    Bounce, KajiyaSettings, PathCounters, Surface, Termination, emitted, fresnel_dielectric, reflect, refract,
    termination,
};
use trax_sim::prelude::*;
use trax_sim::rng::TraxRng;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image, reference};

// Step 06's public checks (`steps/06-pure-path-tracing/tests/checks/`).
#[path = "../../steps/06-pure-path-tracing/tests/checks/mod.rs"]
pub mod checks;

use checks::{Fresnel, Radiance, Reflect, Refract, Scatter};

/// A mistake, or another correct way, in the copy of the solution's `scatter`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BounceVariant {
    /// The reference solution.
    Reference,
    /// Mistake: the mirror given the ray's direction where `reflect` wants `wo`.
    MirrorGivenTheRayDirection,
    /// Mistake: the cosine-weighted direction around the normal as given, not turned to `wo`.
    LambertianAroundTheGivenNormal,
    /// Mistake: uniform directions on the hemisphere, weighted `kd` as if cosine-weighted.
    LambertianUniformWeightedKd,
    /// Mistake: glass entering with the indices of leaving, and the reverse.
    GlassIndicesSwapped,
    /// Mistake: Fresnel's reflectance at the angle of the refracted ray.
    GlassFresnelAtTheTransmittedAngle,
    /// Mistake: reflection chosen with probability `F` and weighted `F` too (refraction `1 - F`).
    GlassShareCountedTwice,
    /// Mistake: under total internal reflection the path ends (weight 0).
    GlassAbsorbsUnderTotalInternalReflection,
    /// Mistake: reflection or refraction with probability 1/2 each, weight 1.
    GlassHalfAndHalfUnweighted,
    /// Mistake: glass that refracts whenever it can, never reflecting then.
    GlassAlwaysRefracts,
    /// Alternative: reflection or refraction with probability 1/2 each, weights `2F` and
    /// `2(1 - F)`.
    GlassHalfAndHalf,
    /// Alternative: the cosine-weighted direction by inverting its distribution, drawing the
    /// azimuth first (another order of random numbers than step 04's sampler).
    LambertianAzimuthFirst,
}

/// A mistake, or another correct way, in the copy of the solution's `radiance`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathVariant {
    /// The reference solution.
    Reference,
    /// Mistake: the material's emission added whichever side the path meets.
    EmissionFromBothSides,
    /// Mistake: step 05's next-event estimate added at every diffuse vertex as well.
    NextEventEstimationToo,
    /// Mistake: Russian roulette without dividing by the survival probability.
    RouletteWithoutDividing,
    /// Mistake: one segment fewer than `--ray-depth` allows.
    OneSegmentShort,
    /// Mistake: reflected rays start behind the surface, refracted ones in front of it.
    NewRayFromTheWrongSide,
    /// Mistake: refracted rays start on the side the path came from, as reflected ones do.
    RefractedRayFromTheNearSide,
    /// Mistake: the background added whenever a bounce leaves the scene, not only for camera
    /// rays.
    BackgroundForEveryEscape,
    /// Mistake: every surface taken as Lambertian (`illum` not consulted).
    AlwaysLambertian,
    /// Alternative: the roulette played before the bounce, on the attenuation so far (another
    /// order of random numbers, other survival probabilities, the same mean).
    RouletteBeforeTheBounce,
}

/// The five functions a student writes in step 06: `reflect`, `refract` and
/// `fresnel_dielectric`, each the reference solution unless a student type replaces it, and
/// `scatter` and `radiance`, the copies of the solution here ([`scatter_as`], [`radiance_as`]) on
/// the student's other functions, with the student's mistake (or alternative) in them if any.
pub trait Student {
    /// `reflect(wo, n)`.
    const REFLECT: Reflect = reflect;

    /// `refract(wo, n, eta)`.
    const REFRACT: Refract = refract;

    /// `fresnel_dielectric(cos_i, eta_i, eta_t)`.
    const FRESNEL: Fresnel = fresnel_dielectric;

    /// The mistake (or alternative) in `scatter`, if any.
    const BOUNCE: BounceVariant = BounceVariant::Reference;

    /// The mistake (or alternative) in `radiance`, if any.
    const PATH: PathVariant = PathVariant::Reference;

    /// Called with each part of the step the copies of `scatter` and `radiance` run: nothing,
    /// but in the traced reference.
    fn note(_part: Part) {}
}

/// The reference solution's `scatter`, on the student's `reflect`, `refract` and
/// `fresnel_dielectric`, with the student's [`Student::BOUNCE`].
pub fn scatter_as<S: Student + ?Sized, R: Uniform>(surface: Surface, wo: Vec3, normal: Vec3, rng: &mut R) -> Bounce {
    use BounceVariant as V;
    let n = if normal.dot(wo) < 0.0 { -normal } else { normal };
    match surface {
        Surface::Lambertian { kd } => {
            S::note(Part::ScatterLambertian);
            let local = match S::BOUNCE {
                V::LambertianUniformWeightedKd => sample_hemicube_rejection(rng),
                V::LambertianAzimuthFirst => {
                    // pdf cos θ / π: φ uniform, cos² θ uniform
                    let phi = std::f32::consts::TAU * rng.uniform();
                    let cos2 = 1.0 - rng.uniform();
                    let sin = (1.0 - cos2).max(0.0).sqrt();
                    Vec3::new(sin * phi.cos(), sin * phi.sin(), cos2.sqrt())
                }
                _ => sample_cosine_hemisphere(rng),
            };
            let around = if S::BOUNCE == V::LambertianAroundTheGivenNormal { normal } else { n };
            Bounce { wi: hemisphere_direction(&Onb::from_normal(around), local), weight: kd, transmitted: false }
        }
        Surface::Mirror { ks } => {
            S::note(Part::ScatterMirror);
            let wi =
                if S::BOUNCE == V::MirrorGivenTheRayDirection { (S::REFLECT)(-wo, n) } else { (S::REFLECT)(wo, n) };
            Bounce { wi, weight: ks, transmitted: false }
        }
        Surface::Dielectric { ior } => {
            S::note(Part::ScatterGlass);
            let entering = normal.dot(wo) > 0.0;
            let (eta_i, eta_t) =
                if entering != (S::BOUNCE == V::GlassIndicesSwapped) { (1.0, ior) } else { (ior, 1.0) };
            let refracted = (S::REFRACT)(wo, n, eta_i / eta_t);
            let f = match (S::BOUNCE, refracted) {
                (V::GlassFresnelAtTheTransmittedAngle, Some(t)) => (S::FRESNEL)(-t.dot(n), eta_i, eta_t),
                _ => (S::FRESNEL)(wo.dot(n), eta_i, eta_t),
            };
            let u = rng.uniform();
            let reflection = Bounce { wi: (S::REFLECT)(wo, n), weight: Vec3::ONE, transmitted: false };
            let Some(t) = refracted else {
                let weight =
                    if S::BOUNCE == V::GlassAbsorbsUnderTotalInternalReflection { Vec3::ZERO } else { Vec3::ONE };
                return Bounce { weight, ..reflection };
            };
            let refraction = Bounce { wi: t.normalize(), weight: Vec3::ONE, transmitted: true };
            match S::BOUNCE {
                V::GlassShareCountedTwice if u >= f => Bounce { weight: Vec3::splat(1.0 - f), ..refraction },
                V::GlassShareCountedTwice => Bounce { weight: Vec3::splat(f), ..reflection },
                V::GlassHalfAndHalfUnweighted if u >= 0.5 => refraction,
                V::GlassHalfAndHalfUnweighted => reflection,
                V::GlassHalfAndHalf if u >= 0.5 => Bounce { weight: Vec3::splat(2.0 * (1.0 - f)), ..refraction },
                V::GlassHalfAndHalf => Bounce { weight: Vec3::splat(2.0 * f), ..reflection },
                V::GlassAlwaysRefracts => refraction,
                _ if u >= f => refraction,
                _ => reflection,
            }
        }
    }
}

/// The reference solution's `radiance`, on the student's `scatter`, with the student's
/// [`Student::PATH`].
pub fn radiance_as<S: Student + ?Sized>(ctx: &mut ThreadContext<'_>, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
    use PathVariant as V;
    S::note(Part::Radiance);
    let max_depth = ctx.ray_depth().max(1) as u32;
    ctx.count(PathCounters::PATHS, 1);
    let mut ray = *ray;
    let mut attenuation = Vec3::ONE;
    let mut result = Vec3::ZERO;
    let mut segments = 0;
    let mut reached = false;
    loop {
        segments += 1;
        let Some(hit) = ctx.bvh().intersect(&ray) else {
            ctx.count(PathCounters::ESCAPED, 1);
            if segments == 1 || S::PATH == V::BackgroundForEveryEscape {
                result += attenuation * ctx.background();
            }
            break;
        };
        let material = ctx.material(hit.material);
        let le = if S::PATH == V::EmissionFromBothSides {
            material.emission
        } else {
            emitted(material.emission, hit.normal, ray.dir)
        };
        if le.max_element() > 0.0 {
            reached = true;
            let c = attenuation * le;
            PathCounters::add_energy(ctx, segments, c);
            result += c;
        }
        let last = if S::PATH == V::OneSegmentShort { segments + 2 } else { segments + 1 };
        if last > max_depth {
            break;
        }
        let surface = if S::PATH == V::AlwaysLambertian {
            Surface::Lambertian { kd: material.kd }
        } else {
            Surface::of(&material)
        };
        if S::PATH == V::NextEventEstimationToo && matches!(surface, Surface::Lambertian { .. }) {
            result += attenuation * direct_light_one(ctx, &ray, &hit);
        }
        if S::PATH == V::RouletteBeforeTheBounce {
            match termination(settings, attenuation, segments, ctx) {
                Termination::Continue { survival } => attenuation /= survival,
                _ => break,
            }
        }
        let bounce = scatter_as::<S, _>(surface, -ray.dir, hit.normal, ctx);
        attenuation *= bounce.weight;
        if S::PATH == V::RouletteBeforeTheBounce {
            if attenuation.max_element() <= 0.0 {
                break;
            }
        } else {
            match termination(settings, attenuation, segments, ctx) {
                Termination::Continue { survival } => {
                    if S::PATH != V::RouletteWithoutDividing {
                        attenuation /= survival
                    }
                }
                _ => break,
            }
        }
        let n = facing_normal(&hit, &ray);
        let side = match S::PATH {
            V::NewRayFromTheWrongSide if bounce.transmitted => n,
            V::NewRayFromTheWrongSide => -n,
            V::RefractedRayFromTheNearSide => n,
            _ if bounce.transmitted => -n,
            _ => n,
        };
        let origin = offset_point(ctx, &ray, hit.t, side);
        ray = Ray::new(origin, bounce.wi, RayKind::Secondary);
    }
    ctx.count(PathCounters::SEGMENTS, segments as u64);
    ctx.count(PathCounters::REACHED_EMITTER, reached as u64);
    result
}

/// The reference solution, through the copies above.
pub struct Reference;
impl Student for Reference {}

/// The functions of step 06, as [`PartSet`] indices; `scatter` in three, one for each kind of
/// surface, each an arm of [`scatter_as`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Reflect,
    Refract,
    Fresnel,
    ScatterLambertian,
    ScatterMirror,
    ScatterGlass,
    Radiance,
}

impl BounceVariant {
    /// The arm of [`scatter_as`] the variant changes: every variant is tested in the arm of one
    /// kind of surface only, and nowhere else.
    fn arm(self) -> Option<Part> {
        use BounceVariant as V;
        match self {
            V::Reference => None,
            V::LambertianAroundTheGivenNormal | V::LambertianUniformWeightedKd | V::LambertianAzimuthFirst => {
                Some(Part::ScatterLambertian)
            }
            V::MirrorGivenTheRayDirection => Some(Part::ScatterMirror),
            V::GlassIndicesSwapped
            | V::GlassFresnelAtTheTransmittedAngle
            | V::GlassShareCountedTwice
            | V::GlassAbsorbsUnderTotalInternalReflection
            | V::GlassHalfAndHalfUnweighted
            | V::GlassAlwaysRefracts
            | V::GlassHalfAndHalf => Some(Part::ScatterGlass),
        }
    }
}

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls.
struct Traced;
impl Student for Traced {
    const REFLECT: Reflect = traced!(CALLS, Part::Reflect, reflect, (wo, n));
    const REFRACT: Refract = traced!(CALLS, Part::Refract, refract, (wo, n, eta));
    const FRESNEL: Fresnel = traced!(CALLS, Part::Fresnel, fresnel_dielectric, (cos_i, eta_i, eta_t));
    fn note(part: Part) {
        CALLS.note(part as usize);
    }
}

/// A student's five functions as the checks take them, [`Step06::of`] a [`Student`], and the
/// parts in which they differ from the reference's.
#[derive(Clone, Copy)]
pub struct Step06 {
    reflect: Reflect,
    refract: Refract,
    fresnel: Fresnel,
    scatter: Scatter,
    radiance: Radiance,
    changed: PartSet,
}

impl Step06 {
    /// The functions of the student `S`. The parts it changes: the leaves whose pointers are not
    /// the reference's (compared here, in one function, so that the same function has one
    /// address); `scatter` in the arm its variant changes (`scatter` also calls the student's
    /// leaves, and a check that reaches them through it notes them); `radiance` if its variant
    /// is not the reference. This is the only way to build a `Step06`, so `scatter` and
    /// `radiance` are always the copies here on the student's leaves and variants.
    pub fn of<S: Student>() -> Step06 {
        let changed = PartSet::EMPTY
            .with_if(!fn_addr_eq(S::REFLECT, Reference::REFLECT), Part::Reflect as usize)
            .with_if(!fn_addr_eq(S::REFRACT, Reference::REFRACT), Part::Refract as usize)
            .with_if(!fn_addr_eq(S::FRESNEL, Reference::FRESNEL), Part::Fresnel as usize)
            .with_if(S::PATH != PathVariant::Reference, Part::Radiance as usize);
        let changed = match S::BOUNCE.arm() {
            Some(arm) => changed.with(arm as usize),
            None => changed,
        };
        Step06 {
            reflect: S::REFLECT,
            refract: S::REFRACT,
            fresnel: S::FRESNEL,
            scatter: scatter_as::<S, TraxRng>,
            radiance: radiance_as::<S>,
            changed,
        }
    }
}

impl Implementation for Step06 {
    const STEP: &'static str = "step 06";
    fn reference() -> Step06 {
        Step06::of::<Reference>()
    }

    fn checks(self) -> Vec<Check<'static>> {
        use checks::{fresnel_dielectric, radiance, reference_image, reflect, refract, scatter};
        let s = self;
        vec![
            function("reflect::obeys_the_law_of_reflection", move || reflect::obeys_the_law_of_reflection(s.reflect)),
            function("refract::obeys_snells_law", move || refract::obeys_snells_law(s.refract)),
            function("fresnel_dielectric::matches_fresnels_equations", move || {
                fresnel_dielectric::matches_fresnels_equations(s.fresnel)
            }),
            function("scatter::mirror_reflects_wo_with_weight_ks", move || {
                scatter::mirror_reflects_wo_with_weight_ks(s.scatter)
            }),
            function("scatter::lambertian_is_cosine_distributed_on_the_side_of_wo", move || {
                scatter::lambertian_is_cosine_distributed_on_the_side_of_wo(s.scatter)
            }),
            function("scatter::glass_reflects_fresnels_share", move || {
                scatter::glass_reflects_fresnels_share(s.scatter)
            }),
            image("radiance::furnace_without_roulette_sums_the_series", move || {
                radiance::furnace_without_roulette_sums_the_series(s.radiance)
            }),
            image("radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo", move || {
                radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo(s.radiance)
            }),
            image("radiance::counts_paths_segments_and_energy", move || {
                radiance::counts_paths_segments_and_energy(s.radiance)
            }),
            image("radiance::emitters_shine_from_their_front_only", move || {
                radiance::emitters_shine_from_their_front_only(s.radiance)
            }),
            image("radiance::agrees_with_step_05_on_the_cornell_box", move || {
                radiance::agrees_with_step_05_on_the_cornell_box(s.radiance)
            }),
            image("radiance::finds_the_caustic_under_the_glass_sphere", move || {
                radiance::finds_the_caustic_under_the_glass_sphere(s.radiance)
            }),
            reference("reference_image::radiance_matches_the_cornell_box_reference", move || {
                reference_image::radiance_matches_the_cornell_box_reference(s.radiance)
            }),
            reference("reference_image::radiance_matches_the_caustics_reference", move || {
                reference_image::radiance_matches_the_caustics_reference(s.radiance)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        self.changed
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, Step06::of::<Traced>().checks()))
    }
}

/// A student with a mistake in `scatter` or `radiance` only.
macro_rules! students {
    ($($(#[$doc:meta])* $name:ident: $const:ident = $variant:ident::$value:ident;)*) => {
        $(
            $(#[$doc])*
            pub struct $name;
            impl Student for $name {
                const $const: $variant = $variant::$value;
            }
        )*
    };
}

/// The mutants: one plausible mistake each.
pub mod mutants {
    use super::*;

    // ---- reflect ------------------------------------------------------------------------------

    /// `reflect` returning the mirror image through the surface (the sign of the normal term
    /// wrong: the formula for the ray's direction applied to `wo`).
    pub struct ReflectThroughTheSurface;
    impl Student for ReflectThroughTheSurface {
        const REFLECT: Reflect = |wo, n| wo - 2.0 * wo.dot(n) * n;
    }

    /// `reflect` without the factor 2 on the normal part.
    pub struct ReflectWithoutTheTwo;
    impl Student for ReflectWithoutTheTwo {
        const REFLECT: Reflect = |wo, n| -wo + wo.dot(n) * n;
    }

    // ---- refract ------------------------------------------------------------------------------

    /// `refract` with the ratio of the indices inverted (η_t / η_i).
    pub struct RefractEtaInverted;
    impl Student for RefractEtaInverted {
        const REFRACT: Refract = |wo, n, eta| refract(wo, n, 1.0 / eta);
    }

    /// `refract` without the test for total internal reflection: the square root of a negative
    /// number, a NaN direction.
    pub struct RefractNanUnderTotalInternalReflection;
    impl Student for RefractNanUnderTotalInternalReflection {
        const REFRACT: Refract = |wo, n, eta| {
            let cos_i = wo.dot(n);
            let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
            let cos_t = (1.0 - sin2_t).sqrt();
            Some(-eta * wo + (eta * cos_i - cos_t) * n)
        };
    }

    /// `refract` refracting anyway under total internal reflection (`sin² θ_t` clamped to 1:
    /// a direction along the surface).
    pub struct RefractAnywayUnderTotalInternalReflection;
    impl Student for RefractAnywayUnderTotalInternalReflection {
        const REFRACT: Refract = |wo, n, eta| {
            let cos_i = wo.dot(n);
            let sin2_t = (eta * eta * (1.0 - cos_i * cos_i).max(0.0)).min(1.0);
            let cos_t = (1.0 - sin2_t).sqrt();
            Some((-eta * wo + (eta * cos_i - cos_t) * n).normalize())
        };
    }

    // ---- fresnel_dielectric -------------------------------------------------------------------

    /// Fresnel with the indices swapped in Snell's law (`sin θ_t = η_t / η_i sin θ_i`).
    pub struct FresnelIndicesSwappedInSnell;
    impl Student for FresnelIndicesSwappedInSnell {
        const FRESNEL: Fresnel = |cos_i, eta_i, eta_t| {
            let cos_i = cos_i.clamp(0.0, 1.0);
            let sin_t = eta_t / eta_i * (1.0 - cos_i * cos_i).max(0.0).sqrt();
            if sin_t >= 1.0 {
                return 1.0;
            }
            let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
            let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
            let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
            0.5 * (rs * rs + rp * rp)
        };
    }

    /// Fresnel with the transmitted cosine where the incident one belongs in `r_p` (and the
    /// reverse).
    pub struct FresnelCosinesExchangedInRp;
    impl Student for FresnelCosinesExchangedInRp {
        const FRESNEL: Fresnel = |cos_i, eta_i, eta_t| {
            let cos_i = cos_i.clamp(0.0, 1.0);
            let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
            if sin_t >= 1.0 {
                return 1.0;
            }
            let cos_t = (1.0 - sin_t * sin_t).max(0.0).sqrt();
            let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
            let rp = (eta_t * cos_t - eta_i * cos_i) / (eta_t * cos_t + eta_i * cos_i);
            0.5 * (rs * rs + rp * rp)
        };
    }

    /// Schlick's approximation `r0 + (1 - r0)(1 - cos θ)^5`, done well (with the larger angle's
    /// cosine, and total internal reflection), where the lesson asks for Fresnel's equations.
    pub struct FresnelSchlick;
    impl Student for FresnelSchlick {
        const FRESNEL: Fresnel =
            |cos_i, eta_i, eta_t| schlick(cos_i, eta_i, eta_t, ((eta_i - eta_t) / (eta_i + eta_t)).powi(2));
    }

    /// Schlick's approximation with `r0` not squared.
    pub struct FresnelSchlickR0NotSquared;
    impl Student for FresnelSchlickR0NotSquared {
        const FRESNEL: Fresnel =
            |cos_i, eta_i, eta_t| schlick(cos_i, eta_i, eta_t, ((eta_i - eta_t) / (eta_i + eta_t)).abs());
    }

    fn schlick(cos_i: f32, eta_i: f32, eta_t: f32, r0: f32) -> f32 {
        let cos_i = cos_i.clamp(0.0, 1.0);
        let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
        if sin_t >= 1.0 {
            return 1.0;
        }
        let cos = if eta_i > eta_t { (1.0 - sin_t * sin_t).sqrt() } else { cos_i };
        r0 + (1.0 - r0) * (1.0 - cos).powi(5)
    }

    /// Fresnel without the test for total internal reflection (a NaN beyond the critical
    /// angle).
    pub struct FresnelNanUnderTotalInternalReflection;
    impl Student for FresnelNanUnderTotalInternalReflection {
        const FRESNEL: Fresnel = |cos_i, eta_i, eta_t| {
            let cos_i = cos_i.clamp(0.0, 1.0);
            let sin_t = eta_i / eta_t * (1.0 - cos_i * cos_i).max(0.0).sqrt();
            let cos_t = (1.0 - sin_t * sin_t).sqrt();
            let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
            let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
            0.5 * (rs * rs + rp * rp)
        };
    }

    // ---- scatter and radiance -----------------------------------------------------------------

    students! {
        /// `scatter`: the mirror given the ray's direction where `reflect` wants `wo`.
        MirrorGivenTheRayDirection: BOUNCE = BounceVariant::MirrorGivenTheRayDirection;
        /// `scatter`: the cosine-weighted direction around the normal as given.
        LambertianAroundTheGivenNormal: BOUNCE = BounceVariant::LambertianAroundTheGivenNormal;
        /// `scatter`: uniform directions weighted `kd`.
        LambertianUniformWeightedKd: BOUNCE = BounceVariant::LambertianUniformWeightedKd;
        /// `scatter`: glass with the indices swapped.
        GlassIndicesSwapped: BOUNCE = BounceVariant::GlassIndicesSwapped;
        /// `scatter`: Fresnel at the refracted ray's angle.
        GlassFresnelAtTheTransmittedAngle: BOUNCE = BounceVariant::GlassFresnelAtTheTransmittedAngle;
        /// `scatter`: Fresnel's share in the choice and in the weight.
        GlassShareCountedTwice: BOUNCE = BounceVariant::GlassShareCountedTwice;
        /// `scatter`: total internal reflection ends the path.
        GlassAbsorbsUnderTotalInternalReflection: BOUNCE = BounceVariant::GlassAbsorbsUnderTotalInternalReflection;
        /// `scatter`: reflection or refraction half and half, unweighted.
        GlassHalfAndHalfUnweighted: BOUNCE = BounceVariant::GlassHalfAndHalfUnweighted;
        /// `scatter`: glass refracting whenever it can.
        GlassAlwaysRefracts: BOUNCE = BounceVariant::GlassAlwaysRefracts;
        /// `radiance`: emission counted on both sides of an emitter.
        EmissionFromBothSides: PATH = PathVariant::EmissionFromBothSides;
        /// `radiance`: next-event estimation added to pure path tracing.
        NextEventEstimationToo: PATH = PathVariant::NextEventEstimationToo;
        /// `radiance`: Russian roulette without dividing.
        RouletteWithoutDividing: PATH = PathVariant::RouletteWithoutDividing;
        /// `radiance`: one segment short of `--ray-depth`.
        OneSegmentShort: PATH = PathVariant::OneSegmentShort;
        /// `radiance`: the new ray starts on the wrong side of the surface.
        NewRayFromTheWrongSide: PATH = PathVariant::NewRayFromTheWrongSide;
        /// `radiance`: refracted rays start on the near side.
        RefractedRayFromTheNearSide: PATH = PathVariant::RefractedRayFromTheNearSide;
        /// `radiance`: the background for every bounce that leaves the scene.
        BackgroundForEveryEscape: PATH = PathVariant::BackgroundForEveryEscape;
        /// `radiance`: every surface Lambertian.
        AlwaysLambertian: PATH = PathVariant::AlwaysLambertian;
    }
}

/// The alternatives: correct solutions written another way.
pub mod alternatives {
    use super::*;

    /// `reflect` from the parts of `wo` along the normal and in the surface's plane.
    pub struct ReflectByParts;
    impl Student for ReflectByParts {
        const REFLECT: Reflect = |wo, n| {
            let along = wo.dot(n) * n;
            along - (wo - along)
        };
    }

    /// `refract` from the tangent part: scaled by `eta` and reversed, the normal part from the
    /// unit length.
    pub struct RefractByParts;
    impl Student for RefractByParts {
        const REFRACT: Refract = |wo, n, eta| {
            let tangent = -eta * (wo - wo.dot(n) * n);
            let sin2_t = tangent.length_squared();
            (sin2_t <= 1.0).then(|| tangent - (1.0 - sin2_t).sqrt() * n)
        };
    }

    /// Fresnel's equations written with the relative index `η = η_t / η_i` (as pbrt does).
    pub struct FresnelRelativeIndex;
    impl Student for FresnelRelativeIndex {
        const FRESNEL: Fresnel = |cos_i, eta_i, eta_t| {
            let eta = eta_t / eta_i;
            let cos_i = cos_i.clamp(0.0, 1.0);
            let sin2_t = (1.0 - cos_i * cos_i) / (eta * eta);
            if sin2_t >= 1.0 {
                return 1.0;
            }
            let cos_t = (1.0 - sin2_t).sqrt();
            let parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
            let perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
            (parallel * parallel + perpendicular * perpendicular) / 2.0
        };
    }

    students! {
        /// `scatter`: glass half and half, weighted by the share over the probability.
        GlassHalfAndHalf: BOUNCE = BounceVariant::GlassHalfAndHalf;
        /// `scatter`: the cosine-weighted direction drawn azimuth first.
        LambertianAzimuthFirst: BOUNCE = BounceVariant::LambertianAzimuthFirst;
        /// `radiance`: the roulette before the bounce.
        RouletteBeforeTheBounce: PATH = PathVariant::RouletteBeforeTheBounce;
    }
}
