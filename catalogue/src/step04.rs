//! Step 04's checks, listed once, on [`Step04`] as the catalogue's [`Implementation`]: the warps,
//! one set of them at a time ([`Warps`]), and the ambient-occlusion estimate built on a set of
//! warps ([`visibility`]), with or without one planted mistake ([`AoMistake`]); and the step's
//! planted mistakes and alternative correct warps.
//!
//! The warps here take `&mut dyn Uniform` so that one function pointer serves the warp checks
//! (a test's stream) and the kernels (`trax_rand`); [`Dyn`] hands such a source to the
//! reference solution's functions, which take `&mut impl Uniform`.

use std::f32::consts::{FRAC_1_PI, PI, TAU};
use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use glam::Vec3;
use step02_box_filter::box_filter;
use step04_hemisphere_sampling::{
    AoSettings, HemisphereSampler, Onb, cosine_hemisphere_pdf, hemisphere_direction, project_to_hemisphere,
    sample_cosine_hemisphere, sample_disc_rejection, sample_hemicube_rejection, shade_visibility,
    uniform_hemisphere_pdf,
};
use trax_sim::prelude::*;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image, reference};

// Step 04's public checks (`steps/04-hemisphere-sampling/tests/checks/`).
#[path = "../../steps/04-hemisphere-sampling/tests/checks/mod.rs"]
pub mod checks;

/// A `&mut dyn Uniform` as an `impl Uniform`.
pub struct Dyn<'a>(pub &'a mut dyn Uniform);

impl Uniform for Dyn<'_> {
    fn uniform(&mut self) -> f32 {
        self.0.uniform()
    }
}

/// One implementation of each of the step's warps.
#[derive(Clone, Copy)]
pub struct Warps {
    pub hemicube: fn(&mut dyn Uniform) -> Vec3,
    pub uniform_pdf: fn(Vec3) -> f32,
    pub disc: fn(&mut dyn Uniform) -> (f32, f32),
    pub project: fn(f32, f32) -> Vec3,
    pub cosine: fn(&mut dyn Uniform) -> Vec3,
    pub cosine_pdf: fn(Vec3) -> f32,
}

/// The reference solution's warps: build others from them ([`Implementation::reference`]).
pub static REFERENCE: Warps = Warps {
    hemicube: |r| sample_hemicube_rejection(&mut Dyn(r)),
    uniform_pdf: uniform_hemisphere_pdf,
    disc: |r| sample_disc_rejection(&mut Dyn(r)),
    project: project_to_hemisphere,
    cosine: |r| sample_cosine_hemisphere(&mut Dyn(r)),
    cosine_pdf: cosine_hemisphere_pdf,
};

impl Warps {
    fn sample(&self, sampler: HemisphereSampler, rng: &mut dyn Uniform) -> Vec3 {
        match sampler {
            HemisphereSampler::Uniform => (self.hemicube)(rng),
            HemisphereSampler::Cosine => (self.cosine)(rng),
        }
    }

    fn pdf(&self, sampler: HemisphereSampler, local: Vec3) -> f32 {
        match sampler {
            HemisphereSampler::Uniform => (self.uniform_pdf)(local),
            HemisphereSampler::Cosine => (self.cosine_pdf)(local),
        }
    }
}

/// A planted mistake in `ambient_visibility`, or none.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AoMistake {
    None,
    /// A free ray scores `cos θ`: Lambert's cosine without the division by the pdf.
    CosineOnly,
    /// A free ray scores `cos θ / p`: the `1/π` of `A`'s definition forgotten.
    WithoutInvPi,
    /// A free ray scores `cos θ · cos θ / (π p)`: Lambert's cosine a second time (slide 27).
    CosineTwice,
    /// The sum over the rays is not divided by their number.
    NotAveraged,
    /// The local direction used as the world direction (around +z whatever the normal).
    LocalDirection,
    /// Rays that look for occluders without limit (no `t_max`).
    Unlimited,
    /// A correct variant: the cosine taken from the world direction, `ω · n`.
    WorldCosine,
}

/// What a student writes in step 04: the warps and `ambient_visibility` (here, the reference
/// estimate on the warps, with one planted mistake or none).
#[derive(Clone, Copy)]
pub struct Step04 {
    warps: Warps,
    ao: AoMistake,
    /// Called with each part [`visibility`] runs: nothing, but in the traced reference.
    note: fn(Part),
}

impl Step04 {
    /// The reference estimate on `warps` (built from [`REFERENCE`]).
    pub fn with_warps(warps: Warps) -> Step04 {
        Step04 { warps, ao: AoMistake::None, note: |_| {} }
    }

    /// The reference warps, and the estimate with `ao`'s mistake.
    pub fn with_ao(ao: AoMistake) -> Step04 {
        Step04 { ao, ..Step04::with_warps(REFERENCE) }
    }
}

/// The functions of step 04, as [`PartSet`] indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    Hemicube,
    UniformPdf,
    Disc,
    Project,
    Cosine,
    CosinePdf,
    Visibility,
}

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls. The reference cosine sampler calls the step's
/// own disc sampler and projection, not the table's: a mistake in either is planted in the
/// cosine sampler too, as it would be in a student's code.
const TRACED: Step04 = Step04 {
    warps: Warps {
        hemicube: traced!(CALLS, Part::Hemicube, REFERENCE.hemicube, (r)),
        uniform_pdf: traced!(CALLS, Part::UniformPdf, REFERENCE.uniform_pdf, (local)),
        disc: traced!(CALLS, Part::Disc, REFERENCE.disc, (r)),
        project: traced!(CALLS, Part::Project, REFERENCE.project, (u, v)),
        cosine: traced!(CALLS, Part::Cosine, REFERENCE.cosine, (r)),
        cosine_pdf: traced!(CALLS, Part::CosinePdf, REFERENCE.cosine_pdf, (local)),
    },
    ao: AoMistake::None,
    note: |part| CALLS.note(part as usize),
};

impl Implementation for Step04 {
    const STEP: &'static str = "step 04";
    /// The step's warps and the catalogue's copy of `ambient_visibility`.
    fn reference() -> Step04 {
        Step04::with_ao(AoMistake::None)
    }

    fn checks(self) -> Vec<Check<'static>> {
        use checks::{Source, occlusion, warps};
        let (s, w) = (self, self.warps);
        let vis = move |ctx: &mut ThreadContext, sampler: HemisphereSampler, p: Vec3, n: Vec3, ao: &AoSettings| {
            visibility(ctx, &s, sampler, p, n, ao)
        };
        vec![
            function("hemicube_directions_are_uniform_on_the_hemisphere", move || {
                warps::hemicube_directions_are_uniform_on_the_hemisphere(
                    |r: &mut Source| (w.hemicube)(r),
                    "sample_hemicube_rejection",
                )
            }),
            function("hemicube_skips_the_centre", move || {
                warps::hemicube_skips_the_centre(|r: &mut Source| (w.hemicube)(r), "sample_hemicube_rejection")
            }),
            function("uniform_pdf_is_one_over_two_pi_on_the_hemisphere", move || {
                warps::uniform_pdf_is_one_over_two_pi_on_the_hemisphere(w.uniform_pdf, "uniform_hemisphere_pdf")
            }),
            function("disc_points_are_uniform_in_the_unit_disc", move || {
                warps::disc_points_are_uniform_in_the_unit_disc(|r: &mut Source| (w.disc)(r), "sample_disc_rejection")
            }),
            function("disc_points_exclude_the_circle", move || {
                warps::disc_points_exclude_the_circle(|r: &mut Source| (w.disc)(r), "sample_disc_rejection")
            }),
            function("projection_lifts_the_point_straight_up", move || {
                warps::projection_lifts_the_point_straight_up(w.project, "project_to_hemisphere")
            }),
            function("projected_disc_points_follow_the_cosine_density", move || {
                warps::projected_disc_points_follow_the_cosine_density(w.project, "project_to_hemisphere")
            }),
            function("cosine_directions_follow_cos_theta_over_pi", move || {
                warps::cosine_directions_follow_cos_theta_over_pi(
                    |r: &mut Source| (w.cosine)(r),
                    "sample_cosine_hemisphere",
                )
            }),
            function("cosine_pdf_is_cos_theta_over_pi", move || {
                warps::cosine_pdf_is_cos_theta_over_pi(w.cosine_pdf, "cosine_hemisphere_pdf")
            }),
            function("hemisphere_direction_carries_directions_to_the_normal", move || {
                warps::hemisphere_direction_carries_directions_to_the_normal(
                    hemisphere_direction,
                    Onb::from_normal,
                    "hemisphere_direction",
                )
            }),
            function("an_open_floor_sees_everything", move || occlusion::an_open_floor_sees_everything(&vis)),
            function("next_to_a_wall_the_estimate_is_the_exact_visibility", move || {
                occlusion::next_to_a_wall_the_estimate_is_the_exact_visibility(&vis)
            }),
            image("both_samplers_shade_the_cornell_box_alike", move || {
                occlusion::both_samplers_shade_the_cornell_box_alike(&vis)
            }),
            image("occlusion_only_takes_ambient_light_away", move || {
                occlusion::occlusion_only_takes_ambient_light_away(&vis)
            }),
            image("the_kernels_render_the_cornell_box", move || {
                let cosine = kernel(s, HemisphereSampler::Cosine);
                let uniform = kernel(s, HemisphereSampler::Uniform);
                occlusion::the_kernels_render_the_cornell_box(&cosine, &uniform)
            }),
            function("ao_settings_follow_the_scene_size", occlusion::ao_settings_follow_the_scene_size),
            reference("reference_image::the_kernels_match_the_reference_image", move || {
                let cosine = kernel(s, HemisphereSampler::Cosine);
                let uniform = kernel(s, HemisphereSampler::Uniform);
                checks::reference_image::the_kernels_match_the_reference_image(&cosine, &uniform)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        let Step04 { warps, ao, note: _ } = *self;
        let Warps { hemicube, uniform_pdf, disc, project, cosine, cosine_pdf } = warps;
        let r = REFERENCE;
        PartSet::EMPTY
            .with_if(!fn_addr_eq(hemicube, r.hemicube), Part::Hemicube as usize)
            .with_if(!fn_addr_eq(uniform_pdf, r.uniform_pdf), Part::UniformPdf as usize)
            .with_if(!fn_addr_eq(disc, r.disc), Part::Disc as usize)
            .with_if(!fn_addr_eq(project, r.project), Part::Project as usize)
            .with_if(!fn_addr_eq(cosine, r.cosine), Part::Cosine as usize)
            .with_if(!fn_addr_eq(cosine_pdf, r.cosine_pdf), Part::CosinePdf as usize)
            .with_if(ao != AoMistake::None, Part::Visibility as usize)
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, TRACED.checks()))
    }
}

/// The reference `ambient_visibility` on the warps of `s`, with its planted mistake.
pub fn visibility(
    ctx: &mut ThreadContext,
    s: &Step04,
    sampler: HemisphereSampler,
    p: Vec3,
    n: Vec3,
    ao: &AoSettings,
) -> f32 {
    (s.note)(Part::Visibility);
    let (warps, mistake) = (&s.warps, s.ao);
    let onb = Onb::from_normal(n);
    let origin = p + n * ao.offset;
    let epsilon = ctx.epsilon();
    let mut sum = 0.0;
    for _ in 0..ao.rays {
        let local = warps.sample(sampler, ctx);
        let pdf = warps.pdf(sampler, local);
        if pdf <= 0.0 {
            continue;
        }
        let dir = if mistake == AoMistake::LocalDirection { local } else { hemisphere_direction(&onb, local) };
        let ray = if mistake == AoMistake::Unlimited {
            Ray::secondary(origin, dir, epsilon)
        } else {
            Ray { t_max: ao.distance, ..Ray::secondary(origin, dir, epsilon) }
        };
        if !ctx.bvh().occluded(&ray) {
            sum += match mistake {
                AoMistake::CosineOnly => local.z,
                AoMistake::WithoutInvPi => local.z / pdf,
                AoMistake::CosineTwice => local.z * local.z / (PI * pdf),
                AoMistake::WorldCosine => dir.dot(n) / (PI * pdf),
                _ => local.z / (PI * pdf),
            };
        }
    }
    if mistake == AoMistake::NotAveraged { sum } else { sum / ao.rays as f32 }
}

/// The step's kernel (box filter, the ambient visibility `A` as grey) on `s`, with `sampler`.
pub fn kernel(s: Step04, sampler: HemisphereSampler) -> impl Kernel {
    move |ctx: &mut ThreadContext, px: Pixel| {
        let ao = AoSettings::for_scene(ctx);
        let color = box_filter(ctx, px, |ctx, ray| {
            shade_visibility(ctx, ray, |ctx, p, n| visibility(ctx, &s, sampler, p, n, &ao))
        });
        ctx.image().set(px.i, px.j, color);
    }
}

/// Plausible mistakes in the warps, one each.
pub mod mutants {
    use super::*;

    /// The hemicube sampler that does not reject: every point of the half cube, normalised
    /// (directions crowd toward the cube's corners).
    pub fn hemicube_without_rejection(rng: &mut dyn Uniform) -> Vec3 {
        loop {
            let p = Vec3::new(2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, rng.uniform());
            if p.length_squared() > 0.0 {
                return p.normalize();
            }
        }
    }

    /// The hemicube sampler drawing in the whole cube: `z = 2u - 1`, half the directions below
    /// the horizon.
    pub fn hemicube_whole_cube(rng: &mut dyn Uniform) -> Vec3 {
        loop {
            let p = Vec3::new(2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0);
            let r2 = p.length_squared();
            if r2 > 0.0 && r2 < 1.0 {
                return p / r2.sqrt();
            }
        }
    }

    /// The hemicube sampler that keeps the point it accepted as it is, not scaled to length 1.
    pub fn hemicube_unscaled(rng: &mut dyn Uniform) -> Vec3 {
        loop {
            let p = Vec3::new(2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, rng.uniform());
            if p.length_squared() < 1.0 {
                return p;
            }
        }
    }

    /// The hemicube sampler that accepts the centre of the cube, where it divides 0 by 0.
    pub fn hemicube_accepting_the_centre(rng: &mut dyn Uniform) -> Vec3 {
        loop {
            let p = Vec3::new(2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0, rng.uniform());
            let r2 = p.length_squared();
            if r2 < 1.0 {
                return p / r2.sqrt();
            }
        }
    }

    /// The uniform pdf of the whole sphere, `1/(4π)`.
    pub fn uniform_pdf_of_the_sphere(local: Vec3) -> f32 {
        if local.z >= 0.0 { 0.25 * FRAC_1_PI } else { 0.0 }
    }

    /// The uniform pdf as `1/π`.
    pub fn uniform_pdf_one_over_pi(local: Vec3) -> f32 {
        if local.z >= 0.0 { FRAC_1_PI } else { 0.0 }
    }

    /// The disc sampler that does not reject: a uniform point of the square `[-1, 1]²`.
    pub fn disc_without_rejection(rng: &mut dyn Uniform) -> (f32, f32) {
        (rng.uniform() * 2.0 - 1.0, rng.uniform() * 2.0 - 1.0)
    }

    /// The disc sampler without the mapping to `[-1, 1]`: points of the quarter disc in `[0, 1)²`.
    pub fn disc_in_the_unit_square(rng: &mut dyn Uniform) -> (f32, f32) {
        loop {
            let (u, v) = (rng.uniform(), rng.uniform());
            if u * u + v * v < 1.0 {
                return (u, v);
            }
        }
    }

    /// The disc sampler that keeps points on the circle: it draws again only when
    /// `u² + v² > 1` (slide 25 has `>= 1`).
    pub fn disc_keeping_the_circle(rng: &mut dyn Uniform) -> (f32, f32) {
        loop {
            let u = rng.uniform() * 2.0 - 1.0;
            let v = rng.uniform() * 2.0 - 1.0;
            if u * u + v * v <= 1.0 {
                return (u, v);
            }
        }
    }

    /// The projection without the square root, normalised afterwards: unit directions, too
    /// many of them near the horizon.
    pub fn project_without_sqrt_normalised(u: f32, v: f32) -> Vec3 {
        Vec3::new(u, v, (1.0 - u * u - v * v).max(0.0)).normalize()
    }

    /// The projection without the square root: `(u, v, 1 - u² - v²)`, not of unit length.
    pub fn project_without_sqrt(u: f32, v: f32) -> Vec3 {
        Vec3::new(u, v, (1.0 - u * u - v * v).max(0.0))
    }

    /// The projection without the clamp: NaN for points on the circle or just outside it.
    pub fn project_without_clamp(u: f32, v: f32) -> Vec3 {
        Vec3::new(u, v, (1.0 - u * u - v * v).sqrt())
    }

    /// The reference cosine sampler (a disc point, projected) on the disc sampler `disc` and the
    /// projection `project`: what a student's `sample_cosine_hemisphere` does with their own.
    fn cosine_on(
        rng: &mut dyn Uniform,
        disc: fn(&mut dyn Uniform) -> (f32, f32),
        project: fn(f32, f32) -> Vec3,
    ) -> Vec3 {
        let (u, v) = disc(rng);
        project(u, v)
    }

    fn reference_disc(rng: &mut dyn Uniform) -> (f32, f32) {
        sample_disc_rejection(&mut Dyn(rng))
    }

    /// The cosine sampler on [`disc_without_rejection`].
    pub fn cosine_from_the_square(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, disc_without_rejection, project_to_hemisphere)
    }

    /// The cosine sampler on [`disc_in_the_unit_square`].
    pub fn cosine_from_the_quarter_disc(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, disc_in_the_unit_square, project_to_hemisphere)
    }

    /// The cosine sampler on [`disc_keeping_the_circle`].
    pub fn cosine_keeping_the_circle(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, disc_keeping_the_circle, project_to_hemisphere)
    }

    /// The cosine sampler on [`project_without_sqrt_normalised`].
    pub fn cosine_without_sqrt_normalised(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, reference_disc, project_without_sqrt_normalised)
    }

    /// The cosine sampler on [`project_without_sqrt`].
    pub fn cosine_without_sqrt(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, reference_disc, project_without_sqrt)
    }

    /// The cosine sampler on [`project_without_clamp`].
    pub fn cosine_without_clamp(rng: &mut dyn Uniform) -> Vec3 {
        cosine_on(rng, reference_disc, project_without_clamp)
    }

    /// The cosine sampler returning `z` of the wrong sign: directions below the surface.
    pub fn cosine_below(rng: &mut dyn Uniform) -> Vec3 {
        let (u, v) = sample_disc_rejection(&mut Dyn(rng));
        let p = project_to_hemisphere(u, v);
        Vec3::new(p.x, p.y, -p.z)
    }

    /// The cosine sampler that returns uniform directions (the hemicube's) where cosine-weighted
    /// ones are asked.
    pub fn cosine_as_uniform(rng: &mut dyn Uniform) -> Vec3 {
        sample_hemicube_rejection(&mut Dyn(rng))
    }

    /// The cosine pdf without its `1/π`.
    pub fn cosine_pdf_without_inv_pi(local: Vec3) -> f32 {
        if local.z >= 0.0 { local.z } else { 0.0 }
    }

    /// The cosine pdf as `cos θ / (2π)`, the uniform pdf's constant kept.
    pub fn cosine_pdf_over_two_pi(local: Vec3) -> f32 {
        if local.z >= 0.0 { local.z / TAU } else { 0.0 }
    }

    /// The cosine pdf without the hemisphere's bound: `z / π`, negative below the horizon.
    pub fn cosine_pdf_everywhere(local: Vec3) -> f32 {
        local.z * FRAC_1_PI
    }
}

/// Correct implementations other than the reference solution.
pub mod alternatives {
    use super::*;

    /// The hemicube by rejection, drawing `z` before `x` and `y`.
    pub fn hemicube_z_first(rng: &mut dyn Uniform) -> Vec3 {
        loop {
            let z = rng.uniform();
            let x = 2.0 * rng.uniform() - 1.0;
            let y = 2.0 * rng.uniform() - 1.0;
            let p = Vec3::new(x, y, z);
            let r2 = p.length_squared();
            if r2 > 0.0 && r2 < 1.0 {
                return p / r2.sqrt();
            }
        }
    }

    /// Uniform directions without rejection: `z = u1` is uniform for uniform directions
    /// (Archimedes), the azimuth `2π u2`.
    pub fn uniform_from_z(rng: &mut dyn Uniform) -> Vec3 {
        let z = rng.uniform();
        let phi = TAU * rng.uniform();
        let r = (1.0 - z * z).max(0.0).sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), z)
    }

    /// A uniform disc point by inverting the radial distribution: `r = √u1`, `φ = 2π u2`
    /// (strictly inside the circle, since `u1 < 1`).
    pub fn disc_polar(rng: &mut dyn Uniform) -> (f32, f32) {
        let r = rng.uniform().sqrt();
        let phi = TAU * rng.uniform();
        let (u, v) = (r * phi.cos(), r * phi.sin());
        // rounding may put the point a hair outside for r next to 1: pull it in
        if u * u + v * v < 1.0 { (u, v) } else { (u * 0.999_999, v * 0.999_999) }
    }

    /// Cosine-weighted directions by inverting the cumulative distribution: `cos² θ = 1 - u1`,
    /// the azimuth `2π u2`.
    pub fn cosine_inverse_cdf(rng: &mut dyn Uniform) -> Vec3 {
        let u1 = rng.uniform();
        let phi = TAU * rng.uniform();
        let r = u1.sqrt();
        Vec3::new(r * phi.cos(), r * phi.sin(), (1.0 - u1).max(0.0).sqrt())
    }

    /// Malley's method without rejection: Shirley and Chiu's concentric map of the square onto
    /// the disc, then the projection.
    pub fn cosine_malley_concentric(rng: &mut dyn Uniform) -> Vec3 {
        let (a, b) = (2.0 * rng.uniform() - 1.0, 2.0 * rng.uniform() - 1.0);
        let (r, phi) = if a == 0.0 && b == 0.0 {
            (0.0, 0.0)
        } else if a.abs() > b.abs() {
            (a, std::f32::consts::FRAC_PI_4 * (b / a))
        } else {
            (b, std::f32::consts::FRAC_PI_2 - std::f32::consts::FRAC_PI_4 * (a / b))
        };
        project_to_hemisphere(r * phi.cos(), r * phi.sin())
    }
}
