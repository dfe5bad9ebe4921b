//! Step 05's checks, listed once, on [`Parts`] as the catalogue's [`Implementation`]; and the
//! step's planted mistakes and alternative correct implementations.
//!
//! Step 05's functions call each other (the kernel calls `radiance`, which calls
//! `direct_light_one` and `continue_path`, which call `area_light_estimate`, which calls
//! `pick_emitter` and `sample_triangle`), so a mistake in one of them shows only through the
//! functions above it. [`Parts`] is a table of the step's functions, and the functions that
//! call others are copied here to call through the table ([`composed`]): a mutant is the
//! reference table with one entry replaced, and [`PathKernel`] renders with any table. The
//! catalogue's tests check that the reference table renders byte for byte what the step's own
//! kernel renders, so the copies are faithful.

use std::f32::consts::FRAC_1_PI;
use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use glam::Vec3;
use step01_pixel_sampling::{direct_light, facing_normal, offset_point};
use step02_box_filter::box_filter;
use step03_orthonormal_basis::Onb;
use step04_hemisphere_sampling::{hemisphere_direction, sample_cosine_hemisphere};
use step05_kajiya_path_tracing::{
    KajiyaSettings, LightChoice, SHADOW_EPSILON, Termination, choose_light, emitted, pick_emitter, sample_triangle,
    termination, triangle_pdf,
};
use trax_sim::prelude::*;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image, reference};

// Step 05's public checks (`steps/05-kajiya-path-tracing/tests/checks/`). (Their scene
// builders' `new` take no argument and have no `Default`: written for test files, where no one
// else builds them.)
#[path = "../../steps/05-kajiya-path-tracing/tests/checks/mod.rs"]
#[allow(clippy::new_without_default)]
pub mod checks;

/// `termination` on any uniform source, so that one table entry serves the kernel (which draws
/// from its `ThreadContext`) and the termination check (which draws from its own source).
pub type TerminationFn = fn(&KajiyaSettings, Vec3, u32, &mut dyn Uniform) -> Termination;

/// The step's functions, as a table the composed functions call through; and `triangle_pdf`,
/// which the kernel does not call (its density is the total area's), for its own check.
#[derive(Clone, Copy)]
pub struct Parts {
    pub sample_triangle: fn(f32, f32) -> (f32, f32),
    pub triangle_pdf: fn(Vec3, Vec3, Vec3) -> f32,
    pub emitted: fn(Vec3, Vec3, Vec3) -> Vec3,
    pub choose_light: fn(bool, bool, f32) -> LightChoice,
    pub pick_emitter: fn(&mut ThreadContext, i32, i32, f32) -> i32,
    pub termination: TerminationFn,
    pub area_light_estimate: fn(&Parts, &mut ThreadContext, Vec3, Vec3) -> Vec3,
    pub direct_light_one: fn(&Parts, &mut ThreadContext, &Ray, &Hit) -> Vec3,
    pub radiance: fn(&Parts, &mut ThreadContext, &Ray, &KajiyaSettings) -> Vec3,
    pub continue_path: ContinuePath,
}

/// `continue_path(parts, ctx, ray, hit, attenuation, segments, max_depth, settings)`.
pub type ContinuePath = fn(&Parts, &mut ThreadContext, &Ray, &Hit, Vec3, u32, u32, &KajiyaSettings) -> Vec3;

/// A `&mut dyn Uniform` as a sized source, for the step's generic `termination`.
struct DynUniform<'a>(&'a mut dyn Uniform);

impl Uniform for DynUniform<'_> {
    fn uniform(&mut self) -> f32 {
        self.0.uniform()
    }
}

fn reference_termination(
    settings: &KajiyaSettings,
    attenuation: Vec3,
    segments: u32,
    rng: &mut dyn Uniform,
) -> Termination {
    termination(settings, attenuation, segments, &mut DynUniform(rng))
}

/// The reference: the step's own functions, the composed copies for those that call others.
/// Build implementations from it ([`Implementation::reference`]).
pub static REFERENCE: Parts = Parts {
    sample_triangle,
    triangle_pdf,
    emitted,
    choose_light,
    pick_emitter,
    termination: reference_termination,
    area_light_estimate: composed::area_light_estimate,
    direct_light_one: composed::direct_light_one,
    radiance: composed::radiance,
    continue_path: composed::continue_path,
};

impl Parts {
    /// `radiance` through the table.
    pub fn radiance(&self, ctx: &mut ThreadContext, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
        (self.radiance)(self, ctx, ray, settings)
    }
}

/// Step 05's kernel on a table of functions: the box filter of its `radiance`.
#[derive(Clone, Copy)]
pub struct PathKernel {
    pub parts: Parts,
    pub settings: KajiyaSettings,
}

impl Kernel for PathKernel {
    fn shade(&self, ctx: &mut ThreadContext<'_>, pixel: Pixel) {
        let color = box_filter(ctx, pixel, |ctx, ray| self.parts.radiance(ctx, ray, &self.settings));
        ctx.image().set(pixel.i, pixel.j, color);
    }
}

/// The functions of step 05, as [`PartSet`] indices: one a field of [`Parts`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    SampleTriangle,
    TrianglePdf,
    Emitted,
    ChooseLight,
    PickEmitter,
    Termination,
    AreaLightEstimate,
    DirectLightOne,
    Radiance,
    ContinuePath,
}

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls. The composed functions call the others
/// through the table they are given, this one, so each call is noted.
const TRACED: Parts = Parts {
    sample_triangle: traced!(CALLS, Part::SampleTriangle, REFERENCE.sample_triangle, (u1, u2)),
    triangle_pdf: traced!(CALLS, Part::TrianglePdf, REFERENCE.triangle_pdf, (p0, p1, p2)),
    emitted: traced!(CALLS, Part::Emitted, REFERENCE.emitted, (ke, normal, dir)),
    choose_light: traced!(CALLS, Part::ChooseLight, REFERENCE.choose_light, (has_point, has_area, u)),
    pick_emitter: traced!(CALLS, Part::PickEmitter, REFERENCE.pick_emitter, (ctx, list, count, u)),
    termination: traced!(CALLS, Part::Termination, REFERENCE.termination, (settings, attenuation, segments, rng)),
    area_light_estimate: traced!(CALLS, Part::AreaLightEstimate, REFERENCE.area_light_estimate, (parts, ctx, p, n)),
    direct_light_one: traced!(CALLS, Part::DirectLightOne, REFERENCE.direct_light_one, (parts, ctx, ray, hit)),
    radiance: traced!(CALLS, Part::Radiance, REFERENCE.radiance, (parts, ctx, ray, settings)),
    continue_path: traced!(
        CALLS,
        Part::ContinuePath,
        REFERENCE.continue_path,
        (parts, ctx, ray, hit, attenuation, segments, max_depth, settings)
    ),
};

impl Implementation for Parts {
    const STEP: &'static str = "step 05";
    fn reference() -> Parts {
        REFERENCE
    }

    fn checks(self) -> Vec<Check<'static>> {
        use checks::{cornell, direct_light, furnace, glowing_sphere, light_sampling, reference_image};
        let parts = self;
        let make = move |settings: KajiyaSettings| -> Box<dyn Kernel> { Box::new(PathKernel { parts, settings }) };
        let radiance =
            move |ctx: &mut ThreadContext<'_>, ray: &Ray, settings: &KajiyaSettings| parts.radiance(ctx, ray, settings);
        vec![
            function("light_sampling::sample_triangle_is_uniform", move || {
                light_sampling::sample_triangle_is_uniform(parts.sample_triangle)
            }),
            function("light_sampling::triangle_pdf_is_one_over_the_area", move || {
                light_sampling::triangle_pdf_is_one_over_the_area(parts.triangle_pdf)
            }),
            function("light_sampling::emitted_is_one_sided", move || {
                light_sampling::emitted_is_one_sided(parts.emitted)
            }),
            function("light_sampling::choose_light_reports_its_probability", move || {
                light_sampling::choose_light_reports_its_probability(parts.choose_light)
            }),
            function("light_sampling::pick_emitter_picks_by_area", move || {
                light_sampling::pick_emitter_picks_by_area(parts.pick_emitter)
            }),
            function("light_sampling::termination_rules", move || {
                light_sampling::termination_rules(&|settings, attenuation, segments, rng| {
                    (parts.termination)(settings, attenuation, segments, rng)
                })
            }),
            image("direct_light::one_triangle_gives_lamberts_irradiance", move || {
                direct_light::one_triangle_gives_lamberts_irradiance(&make)
            }),
            image("direct_light::unequal_triangles_give_the_sum_of_their_irradiances", move || {
                direct_light::unequal_triangles_give_the_sum_of_their_irradiances(&make)
            }),
            image("direct_light::a_point_and_an_area_light_add_up", move || {
                direct_light::a_point_and_an_area_light_add_up(&make)
            }),
            image("direct_light::a_floor_seen_from_behind_is_lit_as_from_the_front", move || {
                direct_light::a_floor_seen_from_behind_is_lit_as_from_the_front(&make)
            }),
            image("direct_light::depth_one_shows_only_the_lights_seen_directly", move || {
                direct_light::depth_one_shows_only_the_lights_seen_directly(&make)
            }),
            image("direct_light::depth_two_is_step_01s_direct_light", move || {
                direct_light::depth_two_is_step_01s_direct_light(&radiance, &make)
            }),
            image("furnace::each_bounce_adds_kd_of_the_light_before_it", move || {
                furnace::each_bounce_adds_kd_of_the_light_before_it(&make)
            }),
            image("furnace::russian_roulette_leaves_the_mean_alone", move || {
                furnace::russian_roulette_leaves_the_mean_alone(&make)
            }),
            image("furnace::a_minimum_attenuation_loses_light", move || {
                furnace::a_minimum_attenuation_loses_light(&make)
            }),
            image("furnace::gi_rays_average_the_indirect_light", move || {
                furnace::gi_rays_average_the_indirect_light(&make)
            }),
            image("furnace::a_sphere_seen_from_behind_reflects_as_from_the_front", move || {
                furnace::a_sphere_seen_from_behind_reflects_as_from_the_front(&make)
            }),
            image("glowing_sphere::emission_counts_once_with_next_event_estimation", move || {
                glowing_sphere::emission_counts_once_with_next_event_estimation(&make)
            }),
            image("glowing_sphere::russian_roulette_keeps_the_glow", move || {
                glowing_sphere::russian_roulette_keeps_the_glow(&make)
            }),
            image("cornell::the_box_renders_without_nan_or_infinity", move || {
                cornell::the_box_renders_without_nan_or_infinity(&make)
            }),
            image("cornell::depth_one_shows_the_light_and_nothing_else", move || {
                cornell::depth_one_shows_the_light_and_nothing_else(&radiance)
            }),
            image("cornell::gi_rays_and_more_samples_agree_in_the_box", move || {
                cornell::gi_rays_and_more_samples_agree_in_the_box(&make, &radiance)
            }),
            reference("reference_image::kajiya_matches_the_reference_image", move || {
                reference_image::kajiya_matches_the_reference_image(&make)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        let Parts {
            sample_triangle,
            triangle_pdf,
            emitted,
            choose_light,
            pick_emitter,
            termination,
            area_light_estimate,
            direct_light_one,
            radiance,
            continue_path,
        } = *self;
        let r = REFERENCE;
        PartSet::EMPTY
            .with_if(!fn_addr_eq(sample_triangle, r.sample_triangle), Part::SampleTriangle as usize)
            .with_if(!fn_addr_eq(triangle_pdf, r.triangle_pdf), Part::TrianglePdf as usize)
            .with_if(!fn_addr_eq(emitted, r.emitted), Part::Emitted as usize)
            .with_if(!fn_addr_eq(choose_light, r.choose_light), Part::ChooseLight as usize)
            .with_if(!fn_addr_eq(pick_emitter, r.pick_emitter), Part::PickEmitter as usize)
            .with_if(!fn_addr_eq(termination, r.termination), Part::Termination as usize)
            .with_if(!fn_addr_eq(area_light_estimate, r.area_light_estimate), Part::AreaLightEstimate as usize)
            .with_if(!fn_addr_eq(direct_light_one, r.direct_light_one), Part::DirectLightOne as usize)
            .with_if(!fn_addr_eq(radiance, r.radiance), Part::Radiance as usize)
            .with_if(!fn_addr_eq(continue_path, r.continue_path), Part::ContinuePath as usize)
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, TRACED.checks()))
    }
}

/// The step's functions that call others, copied from the reference solution to call through
/// a [`Parts`] table.
pub mod composed {
    use super::*;

    pub fn area_light_estimate(parts: &Parts, ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
        let (list, count) = ctx.emitters();
        if count <= 0 {
            return Vec3::ZERO;
        }
        let total = ctx.loadf(list, 2 * (count - 1) + 1);
        if total <= 0.0 {
            return Vec3::ZERO;
        }
        let u = ctx.trax_rand();
        let k = (parts.pick_emitter)(ctx, list, count, u);
        let tri = ctx.loadi(list, 2 * k);
        let (p0, p1, p2) = (ctx.load_vec3(tri, 0), ctx.load_vec3(tri, 3), ctx.load_vec3(tri, 6));
        let material = ctx.loadi(tri, 10) as u32;
        let ke = ctx.material_emission(material);
        let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
        let (b1, b2) = (parts.sample_triangle)(u1, u2);
        let y = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
        let light_normal = (p1 - p0).cross(p2 - p0).normalize();
        let to_light = y - p;
        let d2 = to_light.length_squared();
        let dir = to_light / d2.sqrt();
        let cos_surface = n.dot(dir);
        let cos_light = -light_normal.dot(dir);
        if d2 <= 0.0 || cos_surface <= 0.0 || cos_light <= 0.0 {
            return Vec3::ZERO;
        }
        if ctx.bvh().occluded(&Ray::shadow_to(p, y, SHADOW_EPSILON)) {
            return Vec3::ZERO;
        }
        ke * (cos_surface * cos_light / d2 * total)
    }

    pub fn direct_light_one(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
        let has_point = ctx.light_intensity().max_element() > 0.0;
        let has_area = ctx.emitters().1 > 0;
        let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
        match (parts.choose_light)(has_point, has_area, u) {
            LightChoice::Nothing => Vec3::ZERO,
            LightChoice::Point { probability } => direct_light(ctx, ray, hit) / probability,
            LightChoice::Area { probability } => {
                let kd = ctx.material_kd(hit.material);
                let n = facing_normal(hit, ray);
                let p = offset_point(ctx, ray, hit.t, n);
                kd * FRAC_1_PI * (parts.area_light_estimate)(parts, ctx, p, n) / probability
            }
        }
    }

    pub fn radiance(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
        let max_depth = ctx.ray_depth().max(1) as u32;
        let Some(hit) = ctx.bvh().intersect(ray) else {
            return ctx.background();
        };
        let (emission, kd) = (ctx.material_emission(hit.material), ctx.material_kd(hit.material));
        let mut result = (parts.emitted)(emission, hit.normal, ray.dir);
        if max_depth < 2 || kd.max_element() <= 0.0 {
            return result;
        }
        result += (parts.direct_light_one)(parts, ctx, ray, &hit);
        let paths = settings.gi_rays.max(1);
        let mut indirect = Vec3::ZERO;
        for _ in 0..paths {
            indirect += (parts.continue_path)(parts, ctx, ray, &hit, kd, 1, max_depth, settings);
        }
        result + indirect / paths as f32
    }

    #[allow(clippy::too_many_arguments)]
    pub fn continue_path(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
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
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd;
        }
        result
    }
}

/// Plausible mistakes, one each: a copy of one function with one thing wrong.
pub mod mutants {
    use super::*;

    /// `continue_path` adding the emission of every surface it reaches, as pure path tracing
    /// does, on top of the direct light estimated at the vertex before: the light is counted
    /// twice.
    #[allow(clippy::too_many_arguments)]
    pub fn continue_path_adds_emission(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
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
            // the mistake: emission again, after next-event estimation has counted it
            let emission = ctx.material_emission(hit.material);
            result += attenuation * (parts.emitted)(emission, hit.normal, ray.dir);
            let kd = ctx.material_kd(hit.material);
            if kd.max_element() > 0.0 {
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd;
        }
        result
    }

    /// The shared body of the `area_light_estimate` mutants below: the reference with the
    /// sample's weight (`total`, one over the density of the point) and the light's cosine as
    /// `weight` and `light_cosine` compute them.
    fn area_light_estimate_with(
        parts: &Parts,
        ctx: &mut ThreadContext,
        p: Vec3,
        n: Vec3,
        weight: impl Fn(f32, f32) -> f32,
        light_cosine: impl Fn(f32) -> f32,
        with_cos_light: bool,
    ) -> Vec3 {
        let (list, count) = ctx.emitters();
        if count <= 0 {
            return Vec3::ZERO;
        }
        let total = ctx.loadf(list, 2 * (count - 1) + 1);
        if total <= 0.0 {
            return Vec3::ZERO;
        }
        let u = ctx.trax_rand();
        let k = (parts.pick_emitter)(ctx, list, count, u);
        let tri = ctx.loadi(list, 2 * k);
        let (p0, p1, p2) = (ctx.load_vec3(tri, 0), ctx.load_vec3(tri, 3), ctx.load_vec3(tri, 6));
        let material = ctx.loadi(tri, 10) as u32;
        let ke = ctx.material_emission(material);
        let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
        let (b1, b2) = (parts.sample_triangle)(u1, u2);
        let y = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
        let light_normal = (p1 - p0).cross(p2 - p0).normalize();
        let to_light = y - p;
        let d2 = to_light.length_squared();
        let dir = to_light / d2.sqrt();
        let cos_surface = n.dot(dir);
        let cos_light = light_cosine(-light_normal.dot(dir));
        if d2 <= 0.0 || cos_surface <= 0.0 || cos_light <= 0.0 {
            return Vec3::ZERO;
        }
        if ctx.bvh().occluded(&Ray::shadow_to(p, y, SHADOW_EPSILON)) {
            return Vec3::ZERO;
        }
        let area = step05_kajiya_path_tracing::triangle_area(p0, p1, p2);
        let cosines = if with_cos_light { cos_surface * cos_light } else { cos_surface };
        ke * (cosines / d2 * weight(total, area))
    }

    /// `area_light_estimate` weighting the sample by the picked triangle's area (one over
    /// `triangle_pdf`) instead of the total area: the probability of picking that triangle,
    /// `A_k / A`, is forgotten.
    pub fn area_weighted_by_the_picked_triangle(parts: &Parts, ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
        area_light_estimate_with(parts, ctx, p, n, |_total, area| area, |c| c, true)
    }

    /// `area_light_estimate` without the light's cosine `cos θ_l` (the solid angle of `dA` as
    /// if every patch faced the point); the light still shines from its front only.
    pub fn area_without_cos_light(parts: &Parts, ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
        area_light_estimate_with(parts, ctx, p, n, |total, _area| total, |c| c, false)
    }

    /// `area_light_estimate` lighting from both sides of a light: `|cos θ_l|`.
    pub fn area_two_sided(parts: &Parts, ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
        area_light_estimate_with(parts, ctx, p, n, |total, _area| total, f32::abs, true)
    }

    /// `direct_light_one` taking the area light's cosine, and lifting the shading point, with the
    /// mesh's normal as it is (`hit.normal`), not turned toward the ray: a surface seen from its
    /// back is black under the area lights.
    pub fn direct_light_with_the_mesh_normal(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
        let has_point = ctx.light_intensity().max_element() > 0.0;
        let has_area = ctx.emitters().1 > 0;
        let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
        match (parts.choose_light)(has_point, has_area, u) {
            LightChoice::Nothing => Vec3::ZERO,
            LightChoice::Point { probability } => direct_light(ctx, ray, hit) / probability,
            LightChoice::Area { probability } => {
                let kd = ctx.material_kd(hit.material);
                // the mistake: the mesh's normal, which may point away from the ray
                let n = hit.normal;
                let p = offset_point(ctx, ray, hit.t, n);
                kd * FRAC_1_PI * (parts.area_light_estimate)(parts, ctx, p, n) / probability
            }
        }
    }

    /// `continue_path` drawing the bounce around the mesh's normal as it is (`hit.normal`), not
    /// turned toward the ray: off a surface seen from its back the path goes on through it.
    #[allow(clippy::too_many_arguments)]
    pub fn bounce_around_the_mesh_normal(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
                Termination::Continue { survival } => attenuation /= survival,
                _ => break,
            }
            // the mistake: the mesh's normal, which may point away from the ray
            let n = hit.normal;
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
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd;
        }
        result
    }

    /// `emitted` giving `ke` whichever side the ray meets.
    pub fn emitted_two_sided(ke: Vec3, _normal: Vec3, _dir: Vec3) -> Vec3 {
        ke
    }

    /// `direct_light_one` choosing a light at random but not dividing by the probability of
    /// the choice: each light counts only in the share of the estimates that ask it.
    pub fn light_choice_not_divided(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
        let has_point = ctx.light_intensity().max_element() > 0.0;
        let has_area = ctx.emitters().1 > 0;
        let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
        match (parts.choose_light)(has_point, has_area, u) {
            LightChoice::Nothing => Vec3::ZERO,
            LightChoice::Point { .. } => direct_light(ctx, ray, hit),
            LightChoice::Area { .. } => {
                let kd = ctx.material_kd(hit.material);
                let n = facing_normal(hit, ray);
                let p = offset_point(ctx, ray, hit.t, n);
                kd * FRAC_1_PI * (parts.area_light_estimate)(parts, ctx, p, n)
            }
        }
    }

    /// `direct_light_one` without the area light's `1 / π`: `kd` times the irradiance, an extra
    /// π.
    pub fn area_without_one_over_pi(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
        let has_point = ctx.light_intensity().max_element() > 0.0;
        let has_area = ctx.emitters().1 > 0;
        let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
        match (parts.choose_light)(has_point, has_area, u) {
            LightChoice::Nothing => Vec3::ZERO,
            LightChoice::Point { probability } => direct_light(ctx, ray, hit) / probability,
            LightChoice::Area { probability } => {
                let kd = ctx.material_kd(hit.material);
                let n = facing_normal(hit, ray);
                let p = offset_point(ctx, ray, hit.t, n);
                kd * (parts.area_light_estimate)(parts, ctx, p, n) / probability
            }
        }
    }

    /// `continue_path` playing Russian roulette without dividing the survivor's attenuation by
    /// its survival probability.
    #[allow(clippy::too_many_arguments)]
    pub fn roulette_not_divided(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
                // the mistake: the survival probability is not divided by
                Termination::Continue { .. } => {}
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
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd;
        }
        result
    }

    /// `continue_path` tracing one bounce more than the maximum depth allows (`segments + 1 <=
    /// max_depth`: the last bounce's direct light is a segment too many).
    #[allow(clippy::too_many_arguments)]
    pub fn one_bounce_too_many(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        composed::continue_path(parts, ctx, ray, hit, attenuation, segments, max_depth + 1, settings)
    }

    /// `radiance` summing the `gi_rays` paths instead of averaging them.
    pub fn gi_rays_summed(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, settings: &KajiyaSettings) -> Vec3 {
        let max_depth = ctx.ray_depth().max(1) as u32;
        let Some(hit) = ctx.bvh().intersect(ray) else {
            return ctx.background();
        };
        let (emission, kd) = (ctx.material_emission(hit.material), ctx.material_kd(hit.material));
        let mut result = (parts.emitted)(emission, hit.normal, ray.dir);
        if max_depth < 2 || kd.max_element() <= 0.0 {
            return result;
        }
        result += (parts.direct_light_one)(parts, ctx, ray, &hit);
        let paths = settings.gi_rays.max(1);
        let mut indirect = Vec3::ZERO;
        for _ in 0..paths {
            indirect += (parts.continue_path)(parts, ctx, ray, &hit, kd, 1, max_depth, settings);
        }
        result + indirect
    }

    /// `continue_path` keeping the attenuation grey: each bounce multiplies it by the largest
    /// channel of `kd` (the number Russian roulette looks at) instead of `kd` itself. In a grey
    /// scene that is the same; in the Cornell box the light bounced off the red and green walls
    /// loses its colour and comes out too bright.
    #[allow(clippy::too_many_arguments)]
    pub fn attenuation_kept_grey(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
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
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd.max_element();
        }
        result
    }

    /// `radiance` 3 % too bright everywhere (the reference's, times 1.03): no plausible single
    /// slip, but a test of the reference-image check itself, a bias of the size it promises to
    /// detect, spread over the whole picture.
    pub fn radiance_three_percent_too_bright(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        1.03 * composed::radiance(parts, ctx, ray, settings)
    }

    /// `sample_triangle` without the square root: `s = u1`, so the points crowd toward `p0`
    /// (density `∝ 1 / s` across the triangle).
    pub fn sample_triangle_without_sqrt(u1: f32, u2: f32) -> (f32, f32) {
        (u2 * u1, (1.0 - u2) * u1)
    }

    /// `pick_emitter` comparing the running sums with `u` itself instead of `u` times the total
    /// area.
    pub fn pick_emitter_unscaled(ctx: &mut ThreadContext, list: i32, count: i32, u: f32) -> i32 {
        let target = u;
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
    }

    /// `termination` ending the path with probability `q` instead of letting it survive with
    /// probability `q` (the comparison turned around), still dividing the survivor by `q`.
    pub fn roulette_turned_around(
        settings: &KajiyaSettings,
        attenuation: Vec3,
        segments: u32,
        rng: &mut dyn Uniform,
    ) -> Termination {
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
                if q < 1.0 && rng.uniform() < q { Termination::Roulette } else { Termination::Continue { survival: q } }
            }
            _ => Termination::Continue { survival: 1.0 },
        }
    }
}

/// Correct implementations other than the reference.
pub mod alternatives {
    use super::*;

    /// `continue_path` drawing the direction of each bounce before the light sample at the
    /// vertex it leaves from (the first bounce's before the roulette): another order of random
    /// numbers, the same estimator.
    #[allow(clippy::too_many_arguments)]
    pub fn bounce_drawn_before_the_light(
        parts: &Parts,
        ctx: &mut ThreadContext,
        ray: &Ray,
        hit: &Hit,
        attenuation: Vec3,
        segments: u32,
        max_depth: u32,
        settings: &KajiyaSettings,
    ) -> Vec3 {
        let (mut ray, mut hit, mut attenuation, mut segments) = (*ray, *hit, attenuation, segments);
        let mut result = Vec3::ZERO;
        let epsilon = ctx.epsilon();
        let mut local = sample_cosine_hemisphere(ctx);
        while segments + 2 <= max_depth {
            match (parts.termination)(settings, attenuation, segments, ctx) {
                Termination::Continue { survival } => attenuation /= survival,
                _ => break,
            }
            let n = facing_normal(&hit, &ray);
            let origin = offset_point(ctx, &ray, hit.t, n);
            let dir = hemisphere_direction(&Onb::from_normal(n), local);
            ray = Ray::secondary(origin, dir, epsilon);
            segments += 1;
            let Some(next) = ctx.bvh().intersect(&ray) else {
                break;
            };
            hit = next;
            // the next bounce's direction, before this vertex's light sample
            local = sample_cosine_hemisphere(ctx);
            let kd = ctx.material_kd(hit.material);
            if kd.max_element() > 0.0 {
                result += attenuation * (parts.direct_light_one)(parts, ctx, &ray, &hit);
            }
            attenuation *= kd;
        }
        result
    }

    /// `area_light_estimate` drawing the point on the triangle before the number that picks
    /// the triangle.
    pub fn triangle_point_before_the_pick(parts: &Parts, ctx: &mut ThreadContext, p: Vec3, n: Vec3) -> Vec3 {
        let (list, count) = ctx.emitters();
        if count <= 0 {
            return Vec3::ZERO;
        }
        let total = ctx.loadf(list, 2 * (count - 1) + 1);
        if total <= 0.0 {
            return Vec3::ZERO;
        }
        let (u1, u2) = (ctx.trax_rand(), ctx.trax_rand());
        let u = ctx.trax_rand();
        let k = (parts.pick_emitter)(ctx, list, count, u);
        let tri = ctx.loadi(list, 2 * k);
        let (p0, p1, p2) = (ctx.load_vec3(tri, 0), ctx.load_vec3(tri, 3), ctx.load_vec3(tri, 6));
        let material = ctx.loadi(tri, 10) as u32;
        let ke = ctx.material_emission(material);
        let (b1, b2) = (parts.sample_triangle)(u1, u2);
        let y = p0 + b1 * (p1 - p0) + b2 * (p2 - p0);
        let light_normal = (p1 - p0).cross(p2 - p0).normalize();
        let to_light = y - p;
        let d2 = to_light.length_squared();
        let dir = to_light / d2.sqrt();
        let (cos_surface, cos_light) = (n.dot(dir), -light_normal.dot(dir));
        if d2 <= 0.0 || cos_surface <= 0.0 || cos_light <= 0.0 {
            return Vec3::ZERO;
        }
        if ctx.bvh().occluded(&Ray::shadow_to(p, y, SHADOW_EPSILON)) {
            return Vec3::ZERO;
        }
        ke * (cos_surface * cos_light / d2 * total)
    }

    /// `direct_light_one` choosing between the point light and the area lights in proportion
    /// to estimates of their power (the point light's `4π I`, the area lights' `π Ke A` with
    /// the first emitter's `Ke`, each by its largest channel), and dividing by that
    /// probability. Any probability computed from the scene alone is correct if divided by;
    /// this one asks the brighter kind more often.
    pub fn light_chosen_by_power(parts: &Parts, ctx: &mut ThreadContext, ray: &Ray, hit: &Hit) -> Vec3 {
        let intensity = ctx.light_intensity();
        let (list, count) = ctx.emitters();
        let point_power = 4.0 * std::f32::consts::PI * intensity.max_element();
        let area_power = if count > 0 {
            let total = ctx.loadf(list, 2 * (count - 1) + 1);
            let first = ctx.loadi(list, 0);
            let material = ctx.loadi(first, 10) as u32;
            let ke = ctx.material_emission(material);
            std::f32::consts::PI * ke.max_element() * total
        } else {
            0.0
        };
        let (has_point, has_area) = (point_power > 0.0, count > 0);
        let point_probability = match (has_point, has_area) {
            (false, false) => return Vec3::ZERO,
            (true, false) => 1.0,
            (false, true) => 0.0,
            // kept inside (0, 1), so that neither kind is left out when both exist
            (true, true) => (point_power / (point_power + area_power)).clamp(0.05, 0.95),
        };
        let u = if has_point && has_area { ctx.trax_rand() } else { 0.0 };
        if has_point && (u < point_probability || !has_area) {
            direct_light(ctx, ray, hit) / point_probability
        } else {
            let kd = ctx.material_kd(hit.material);
            let n = facing_normal(hit, ray);
            let p = offset_point(ctx, ray, hit.t, n);
            kd * FRAC_1_PI * (parts.area_light_estimate)(parts, ctx, p, n) / (1.0 - point_probability)
        }
    }

    /// `choose_light` taking the point light with probability 1/4 when both kinds exist, and
    /// saying so.
    pub fn choose_light_one_in_four(has_point: bool, has_area: bool, u: f32) -> LightChoice {
        match (has_point, has_area) {
            (false, false) => LightChoice::Nothing,
            (true, false) => LightChoice::Point { probability: 1.0 },
            (false, true) => LightChoice::Area { probability: 1.0 },
            (true, true) if u < 0.25 => LightChoice::Point { probability: 0.25 },
            (true, true) => LightChoice::Area { probability: 0.75 },
        }
    }

    /// `pick_emitter` by a linear search: the first entry whose running sum exceeds `u` times
    /// the total, the last if rounding puts the target at the total.
    pub fn pick_emitter_linear(ctx: &mut ThreadContext, list: i32, count: i32, u: f32) -> i32 {
        let target = u * ctx.loadf(list, 2 * (count - 1) + 1);
        (0..count).find(|&k| ctx.loadf(list, 2 * k + 1) > target).unwrap_or(count - 1)
    }

    /// `sample_triangle` by folding the unit square onto the triangle: `(u1, u2)` if it lies in
    /// the triangle, else its mirror image `(1 - u1, 1 - u2)`.
    pub fn sample_triangle_folded(u1: f32, u2: f32) -> (f32, f32) {
        if u1 + u2 > 1.0 { (1.0 - u1, 1.0 - u2) } else { (u1, u2) }
    }
}
