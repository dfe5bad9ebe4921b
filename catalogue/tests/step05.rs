//! Step 05's checks against the catalogue: every planted mistake fails at least one of them,
//! every alternative correct implementation passes them all.
//!
//! The implementations are tables of the step's functions ([`Parts`]), the reference table with
//! one entry replaced; [`PathKernel`] renders with a table. One test a mutant or alternative, so
//! that the harness runs them side by side. Run with `--nocapture` to see which checks catch
//! each mutant.
//!
//! "Not blamed on an earlier step" is asserted once for all the mutants, against the checks of
//! steps 01 to 04. It holds by construction:
//! a step-05 mutant replaces step-05 functions only, and those checks read only their own
//! step's functions, the same (the reference) for every mutant here, so one run gives every
//! mutant's verdict (the checks are deterministic). It is asserted so that it stays so.

#[path = "../../steps/05-kajiya-path-tracing/tests/checks/mod.rs"]
mod checks;
#[path = "../../steps/01-pixel-sampling/tests/checks/mod.rs"]
mod step01_checks;
#[path = "../../steps/02-box-filter/tests/checks/mod.rs"]
mod step02_checks;
#[path = "../../steps/03-orthonormal-basis/tests/checks/mod.rs"]
mod step03_checks;
#[path = "../../steps/04-hemisphere-sampling/tests/checks/mod.rs"]
mod step04_checks;

use step05_kajiya_path_tracing::{Kajiya, KajiyaSettings};
use trax_catalogue::step05::{Parts, PathKernel, REFERENCE, alternatives, mutants};
use trax_catalogue::{assert_accepted, assert_caught, assert_not_blamed_on, check};
use trax_sim::prelude::*;
use trax_sim::scene::Scene;

/// Named checks, as `assert_caught` and `assert_accepted` take them.
type Checks = Vec<(&'static str, Box<dyn FnOnce()>)>;

fn leak(parts: Parts) -> &'static Parts {
    Box::leak(Box::new(parts))
}

/// Every check of step 05, on the implementation `parts`.
fn all_checks(parts: &'static Parts) -> Checks {
    use checks::{cornell, direct_light, furnace, glowing_sphere, light_sampling};
    let make = move |settings: KajiyaSettings| -> Box<dyn Kernel> { Box::new(PathKernel { parts, settings }) };
    let radiance =
        move |ctx: &mut ThreadContext<'_>, ray: &Ray, settings: &KajiyaSettings| parts.radiance(ctx, ray, settings);
    vec![
        check("light_sampling::sample_triangle_is_uniform", move || {
            light_sampling::sample_triangle_is_uniform(parts.sample_triangle)
        }),
        check("light_sampling::emitted_is_one_sided", move || light_sampling::emitted_is_one_sided(parts.emitted)),
        check("light_sampling::choose_light_reports_its_probability", move || {
            light_sampling::choose_light_reports_its_probability(parts.choose_light)
        }),
        check("light_sampling::pick_emitter_picks_by_area", move || {
            light_sampling::pick_emitter_picks_by_area(parts.pick_emitter)
        }),
        check("light_sampling::termination_rules", move || {
            light_sampling::termination_rules(&|settings, attenuation, segments, rng| {
                (parts.termination)(settings, attenuation, segments, rng)
            })
        }),
        check("direct_light::one_triangle_gives_lamberts_irradiance", move || {
            direct_light::one_triangle_gives_lamberts_irradiance(&make)
        }),
        check("direct_light::unequal_triangles_give_the_sum_of_their_irradiances", move || {
            direct_light::unequal_triangles_give_the_sum_of_their_irradiances(&make)
        }),
        check("direct_light::a_point_and_an_area_light_add_up", move || {
            direct_light::a_point_and_an_area_light_add_up(&make)
        }),
        check("direct_light::depth_one_shows_only_the_lights_seen_directly", move || {
            direct_light::depth_one_shows_only_the_lights_seen_directly(&make)
        }),
        check("direct_light::depth_two_is_step_01s_direct_light", move || {
            direct_light::depth_two_is_step_01s_direct_light(&radiance, &make)
        }),
        check("furnace::each_bounce_adds_kd_of_the_light_before_it", move || {
            furnace::each_bounce_adds_kd_of_the_light_before_it(&make)
        }),
        check("furnace::russian_roulette_leaves_the_mean_alone", move || {
            furnace::russian_roulette_leaves_the_mean_alone(&make)
        }),
        check("furnace::a_minimum_attenuation_loses_light", move || furnace::a_minimum_attenuation_loses_light(&make)),
        check("furnace::gi_rays_average_the_indirect_light", move || {
            furnace::gi_rays_average_the_indirect_light(&make)
        }),
        check("glowing_sphere::emission_counts_once_with_next_event_estimation", move || {
            glowing_sphere::emission_counts_once_with_next_event_estimation(&make)
        }),
        check("glowing_sphere::russian_roulette_keeps_the_glow", move || {
            glowing_sphere::russian_roulette_keeps_the_glow(&make)
        }),
        check("cornell::the_box_renders_without_nan_or_infinity", move || {
            cornell::the_box_renders_without_nan_or_infinity(&make)
        }),
        check("cornell::depth_one_shows_the_light_and_nothing_else", move || {
            cornell::depth_one_shows_the_light_and_nothing_else(&radiance)
        }),
        check("cornell::gi_rays_and_more_samples_agree_in_the_box", move || {
            cornell::gi_rays_and_more_samples_agree_in_the_box(&make, &radiance)
        }),
    ]
}

/// The checks `triangle_pdf` has: it is not part of the kernel (the kernel's density is the
/// total area's), so its mutants are judged by its own check alone.
fn triangle_pdf_checks(triangle_pdf: fn(Vec3, Vec3, Vec3) -> f32) -> Checks {
    vec![check("light_sampling::triangle_pdf_is_one_over_the_area", move || {
        checks::light_sampling::triangle_pdf_is_one_over_the_area(triangle_pdf)
    })]
}

#[test]
fn the_reference_table_renders_what_the_step_renders() {
    // The composed copies must be the step's functions: byte for byte the same image, with
    // both lights, bounces, roulette, a minimum attenuation and several paths a first hit.
    let scene: Scene = load_scene(&ScenePaths {
        model: concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/cornell/cornell.obj").into(),
        ..Default::default()
    })
    .unwrap_or_else(|e| panic!("the Cornell box: {e}"));
    for settings in
        [KajiyaSettings::DEFAULT, KajiyaSettings { min_attenuation: Some(0.05), roulette_from: Some(1), gi_rays: 3 }]
    {
        let (expected, _) = checks::render(&scene, 16, 4, 8, 3, &Kajiya { settings });
        let (got, _) = checks::render(&scene, 16, 4, 8, 3, &PathKernel { parts: &REFERENCE, settings });
        assert!(
            got == expected,
            "the catalogue's reference table renders another image than step 05's Kajiya, {settings:?}"
        );
    }
}

#[test]
fn the_reference_passes_every_check() {
    let reference = leak(REFERENCE);
    assert_accepted("the reference solution", all_checks(reference));
    assert_accepted("the reference solution", triangle_pdf_checks(step05_kajiya_path_tracing::triangle_pdf));
}

macro_rules! mutant {
    ($test:ident, $name:literal, $parts:expr) => {
        #[test]
        fn $test() {
            assert_caught($name, all_checks(leak($parts)));
        }
    };
}

macro_rules! alternative {
    ($test:ident, $name:literal, $parts:expr) => {
        #[test]
        fn $test() {
            assert_accepted($name, all_checks(leak($parts)));
        }
    };
}

mutant!(
    emission_counted_twice,
    "continue_path adding the emission of every vertex on top of next-event estimation",
    Parts { continue_path: mutants::continue_path_adds_emission, ..REFERENCE }
);
mutant!(
    area_weighted_by_the_picked_triangle,
    "area_light_estimate weighting by the picked triangle's area (the pick's probability forgotten)",
    Parts { area_light_estimate: mutants::area_weighted_by_the_picked_triangle, ..REFERENCE }
);
mutant!(
    light_choice_not_divided,
    "direct_light_one not dividing by the probability of the light chosen",
    Parts { direct_light_one: mutants::light_choice_not_divided, ..REFERENCE }
);
mutant!(
    roulette_not_divided,
    "continue_path not dividing a roulette survivor by its survival probability",
    Parts { continue_path: mutants::roulette_not_divided, ..REFERENCE }
);
mutant!(
    area_without_one_over_pi,
    "direct_light_one without the area light's 1/π (an extra π)",
    Parts { direct_light_one: mutants::area_without_one_over_pi, ..REFERENCE }
);
mutant!(
    area_without_cos_light,
    "area_light_estimate without the light's cosine",
    Parts { area_light_estimate: mutants::area_without_cos_light, ..REFERENCE }
);
mutant!(
    area_two_sided,
    "area_light_estimate lighting from the back of a light too",
    Parts { area_light_estimate: mutants::area_two_sided, ..REFERENCE }
);
mutant!(
    emitted_two_sided,
    "emitted from both sides of a light",
    Parts { emitted: mutants::emitted_two_sided, ..REFERENCE }
);
mutant!(
    sample_triangle_without_sqrt,
    "sample_triangle without the square root",
    Parts { sample_triangle: mutants::sample_triangle_without_sqrt, ..REFERENCE }
);
mutant!(
    pick_emitter_unscaled,
    "pick_emitter comparing the running sums with u, not u times the total area",
    Parts { pick_emitter: mutants::pick_emitter_unscaled, ..REFERENCE }
);
mutant!(
    roulette_turned_around,
    "termination ending the path with probability q instead of keeping it",
    Parts { termination: mutants::roulette_turned_around, ..REFERENCE }
);
mutant!(
    one_bounce_too_many,
    "continue_path tracing one bounce past the maximum depth",
    Parts { continue_path: mutants::one_bounce_too_many, ..REFERENCE }
);
mutant!(
    gi_rays_summed,
    "radiance summing the gi_rays paths instead of averaging them",
    Parts { radiance: mutants::gi_rays_summed, ..REFERENCE }
);

#[test]
fn triangle_pdf_as_the_area() {
    assert_caught("triangle_pdf returning the area", triangle_pdf_checks(step05_kajiya_path_tracing::triangle_area));
}

alternative!(
    bounce_drawn_before_the_light,
    "continue_path drawing each bounce's direction before the light sample",
    Parts { continue_path: alternatives::bounce_drawn_before_the_light, ..REFERENCE }
);
alternative!(
    triangle_point_before_the_pick,
    "area_light_estimate drawing the point on the triangle before the pick",
    Parts { area_light_estimate: alternatives::triangle_point_before_the_pick, ..REFERENCE }
);
alternative!(
    light_chosen_by_power,
    "direct_light_one choosing the light by power, divided by that probability",
    Parts { direct_light_one: alternatives::light_chosen_by_power, ..REFERENCE }
);
alternative!(
    choose_light_one_in_four,
    "choose_light taking the point light with probability 1/4",
    Parts { choose_light: alternatives::choose_light_one_in_four, ..REFERENCE }
);
alternative!(
    pick_emitter_linear,
    "pick_emitter by a linear search",
    Parts { pick_emitter: alternatives::pick_emitter_linear, ..REFERENCE }
);
alternative!(
    sample_triangle_folded,
    "sample_triangle folding the unit square onto the triangle",
    Parts { sample_triangle: alternatives::sample_triangle_folded, ..REFERENCE }
);

/// Step 01's checks on step 01's reference, what every step-05 mutant calls of step 01.
fn step01_checks() -> Checks {
    let s = &step01_pixel_sampling::PIXEL_SAMPLING;
    vec![
        check("pixel_centre_is_the_middle_of_the_pixel", move || {
            step01_checks::pixel_centre_is_the_middle_of_the_pixel(s)
        }),
        check("pixel_offset_stays_in_the_pixel", move || step01_checks::pixel_offset_stays_in_the_pixel(s)),
        check("pixel_offset_is_uniform_over_the_pixel", move || {
            step01_checks::pixel_offset_is_uniform_over_the_pixel(s)
        }),
        check("the_kernel_samples_the_whole_pixel", move || step01_checks::the_kernel_samples_the_whole_pixel(s)),
        check("jittered_offset_gives_each_stratum_one_sample", move || {
            step01_checks::jittered_offset_gives_each_stratum_one_sample(s)
        }),
        check("jittered_offset_is_uniform_within_each_stratum", move || {
            step01_checks::jittered_offset_is_uniform_within_each_stratum(s)
        }),
    ]
}

/// Step 02's checks on step 02's reference: the box filter step 05's kernel averages with.
fn step02_checks() -> Checks {
    let f = &step02_box_filter::FILTERING;
    vec![
        check("box_filter_averages_num_samples_samples_of_the_pixel", move || {
            step02_checks::box_filter_averages_num_samples_samples_of_the_pixel(f)
        }),
        check("box_filter_gives_a_half_covered_pixel_its_binomial_spread", move || {
            step02_checks::box_filter_gives_a_half_covered_pixel_its_binomial_spread(f)
        }),
        check("box_filter_jittered_averages_one_sample_a_stratum", move || {
            step02_checks::box_filter_jittered_averages_one_sample_a_stratum(f)
        }),
        check("box_filter_jittered_gives_a_half_covered_pixel_its_spread", move || {
            step02_checks::box_filter_jittered_gives_a_half_covered_pixel_its_spread(f)
        }),
        check("filter_weight_vanishes_at_the_radius_and_integrates_to_one", move || {
            step02_checks::filter_weight_vanishes_at_the_radius_and_integrates_to_one(f)
        }),
        check("filter_weight_has_the_lectures_shapes", move || step02_checks::filter_weight_has_the_lectures_shapes(f)),
        check("filter_weight_counts_each_box_sample_in_its_own_pixel", move || {
            step02_checks::filter_weight_counts_each_box_sample_in_its_own_pixel(f)
        }),
        check("splat_filters_reproduce_a_constant", move || step02_checks::splat_filters_reproduce_a_constant(f)),
        check("box_splat_gives_the_box_filters_image", move || step02_checks::box_splat_gives_the_box_filters_image(f)),
        check("tent_and_gaussian_spill_an_edge_into_the_next_pixel", move || {
            step02_checks::tent_and_gaussian_spill_an_edge_into_the_next_pixel(f)
        }),
    ]
}

/// Step 03's checks on step 03's reference.
fn step03_checks() -> Checks {
    use step03_orthonormal_basis::{Onb, smallest_axis};
    vec![
        check("smallest_axis_picks_the_smallest_component_in_size", || {
            step03_checks::smallest_axis_picks_the_smallest_component_in_size(smallest_axis)
        }),
        check("basis_keeps_the_normal_as_z", || {
            step03_checks::basis_keeps_the_normal_as_z(Onb::from_normal, "Onb::from_normal")
        }),
        check("basis_is_orthonormal", || step03_checks::basis_is_orthonormal(Onb::from_normal, "Onb::from_normal")),
        check("basis_is_right_handed", || step03_checks::basis_is_right_handed(Onb::from_normal, "Onb::from_normal")),
        check("to_world_combines_the_frame_vectors", || {
            step03_checks::to_world_combines_the_frame_vectors(Onb::to_world, "Onb::to_world")
        }),
        check("to_local_finds_the_coordinates_in_the_frame", || {
            step03_checks::to_local_finds_the_coordinates_in_the_frame(Onb::to_local, "Onb::to_local")
        }),
    ]
}

/// Step 04's checks on step 04's reference: the warps step 05 bounces with, the ambient
/// occlusion estimate and kernels.
fn step04_checks() -> Checks {
    use step04_checks::{occlusion, warps};
    use step04_hemisphere_sampling::{
        COSINE, Onb, UNIFORM, ambient_visibility, cosine_hemisphere_pdf, hemisphere_direction, project_to_hemisphere,
        sample_cosine_hemisphere, sample_disc_rejection, sample_hemicube_rejection, uniform_hemisphere_pdf,
    };
    vec![
        check("hemicube_directions_are_uniform_on_the_hemisphere", || {
            warps::hemicube_directions_are_uniform_on_the_hemisphere(
                sample_hemicube_rejection,
                "sample_hemicube_rejection",
            )
        }),
        check("hemicube_skips_the_centre", || {
            warps::hemicube_skips_the_centre(sample_hemicube_rejection, "sample_hemicube_rejection")
        }),
        check("uniform_pdf_is_one_over_two_pi_on_the_hemisphere", || {
            warps::uniform_pdf_is_one_over_two_pi_on_the_hemisphere(uniform_hemisphere_pdf, "uniform_hemisphere_pdf")
        }),
        check("disc_points_are_uniform_in_the_unit_disc", || {
            warps::disc_points_are_uniform_in_the_unit_disc(sample_disc_rejection, "sample_disc_rejection")
        }),
        check("disc_points_exclude_the_circle", || {
            warps::disc_points_exclude_the_circle(sample_disc_rejection, "sample_disc_rejection")
        }),
        check("projection_lifts_the_point_straight_up", || {
            warps::projection_lifts_the_point_straight_up(project_to_hemisphere, "project_to_hemisphere")
        }),
        check("projected_disc_points_follow_the_cosine_density", || {
            warps::projected_disc_points_follow_the_cosine_density(project_to_hemisphere, "project_to_hemisphere")
        }),
        check("cosine_directions_follow_cos_theta_over_pi", || {
            warps::cosine_directions_follow_cos_theta_over_pi(sample_cosine_hemisphere, "sample_cosine_hemisphere")
        }),
        check("cosine_pdf_is_cos_theta_over_pi", || {
            warps::cosine_pdf_is_cos_theta_over_pi(cosine_hemisphere_pdf, "cosine_hemisphere_pdf")
        }),
        check("hemisphere_direction_carries_directions_to_the_normal", || {
            warps::hemisphere_direction_carries_directions_to_the_normal(
                hemisphere_direction,
                Onb::from_normal,
                "hemisphere_direction",
            )
        }),
        check("an_open_floor_sees_everything", || occlusion::an_open_floor_sees_everything(&ambient_visibility)),
        check("next_to_a_wall_the_estimate_is_the_exact_visibility", || {
            occlusion::next_to_a_wall_the_estimate_is_the_exact_visibility(&ambient_visibility)
        }),
        check("both_samplers_shade_the_cornell_box_alike", || {
            occlusion::both_samplers_shade_the_cornell_box_alike(&ambient_visibility)
        }),
        check("occlusion_only_takes_ambient_light_away", || {
            occlusion::occlusion_only_takes_ambient_light_away(&ambient_visibility)
        }),
        check("the_kernels_render_the_cornell_box", || {
            occlusion::the_kernels_render_the_cornell_box(&COSINE, &UNIFORM)
        }),
        check("ao_settings_follow_the_scene_size", occlusion::ao_settings_follow_the_scene_size),
    ]
}

#[test]
fn no_mutant_is_blamed_on_an_earlier_step() {
    let group = "every step-05 mutant above";
    assert_not_blamed_on("step 01", group, step01_checks());
    assert_not_blamed_on("step 02", group, step02_checks());
    assert_not_blamed_on("step 03", group, step03_checks());
    assert_not_blamed_on("step 04", group, step04_checks());
}
