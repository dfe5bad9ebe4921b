//! Step 06's checks against the catalogue: every planted mistake fails at least one of them and
//! none of the earlier steps'; every alternative passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01 to 05, once for
//! all the mutants: it holds by construction, since those checks call only their own step's
//! functions, which no mutant of step 06 changes (and a check is deterministic: the same
//! functions, the same verdict); it is asserted so that it stays so.
//!
//! Run with `--nocapture` to see which checks catch each mutant.

#[path = "../../steps/06-pure-path-tracing/tests/checks/mod.rs"]
mod checks;
#[path = "../../steps/01-pixel-sampling/tests/checks/mod.rs"]
mod step01_checks;
#[path = "../../steps/02-box-filter/tests/checks/mod.rs"]
mod step02_checks;
#[path = "../../steps/03-orthonormal-basis/tests/checks/mod.rs"]
mod step03_checks;
#[path = "../../steps/04-hemisphere-sampling/tests/checks/mod.rs"]
mod step04_checks;
#[path = "../../steps/05-kajiya-path-tracing/tests/checks/mod.rs"]
mod step05_checks;

use trax_catalogue::step06::{Reference, Student, alternatives as alt, mutants as m};
use trax_catalogue::{Check, assert_accepted, assert_caught, assert_not_blamed_on, check};

/// Every check of step 06, on the student `S`.
fn all_checks<S: Student>() -> Vec<Check<'static>> {
    use checks::{fresnel_dielectric, radiance, reflect, refract, scatter};
    vec![
        check("reflect::obeys_the_law_of_reflection", || reflect::obeys_the_law_of_reflection(S::reflect)),
        check("refract::obeys_snells_law", || refract::obeys_snells_law(S::refract)),
        check("fresnel_dielectric::matches_fresnels_equations", || {
            fresnel_dielectric::matches_fresnels_equations(S::fresnel_dielectric)
        }),
        check("scatter::mirror_reflects_wo_with_weight_ks", || scatter::mirror_reflects_wo_with_weight_ks(S::scatter)),
        check("scatter::lambertian_is_cosine_distributed_on_the_side_of_wo", || {
            scatter::lambertian_is_cosine_distributed_on_the_side_of_wo(S::scatter)
        }),
        check("scatter::glass_reflects_fresnels_share", || scatter::glass_reflects_fresnels_share(S::scatter)),
        check("radiance::furnace_without_roulette_sums_the_series", || {
            radiance::furnace_without_roulette_sums_the_series(S::radiance)
        }),
        check("radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo", || {
            radiance::furnace_with_roulette_glows_with_one_over_one_minus_albedo(S::radiance)
        }),
        check("radiance::counts_paths_segments_and_energy", || radiance::counts_paths_segments_and_energy(S::radiance)),
        check("radiance::emitters_shine_from_their_front_only", || {
            radiance::emitters_shine_from_their_front_only(S::radiance)
        }),
        check("radiance::agrees_with_step_05_on_the_cornell_box", || {
            radiance::agrees_with_step_05_on_the_cornell_box(S::radiance)
        }),
        check("radiance::finds_the_caustic_under_the_glass_sphere", || {
            radiance::finds_the_caustic_under_the_glass_sphere(S::radiance)
        }),
    ]
}

fn caught<S: Student>(name: &str) {
    assert_caught(name, all_checks::<S>());
}

fn accepted<S: Student>(name: &str) {
    assert_accepted(name, all_checks::<S>());
}

#[test]
fn the_reference_solution_passes_every_check() {
    accepted::<Reference>("the reference solution (the catalogue's copy of scatter and radiance)");
}

#[test]
fn every_mutant_of_the_directions_is_caught() {
    caught::<m::ReflectThroughTheSurface>("reflect: the mirror image through the surface (the normal term's sign)");
    caught::<m::ReflectWithoutTheTwo>("reflect: without the factor 2");
    caught::<m::RefractEtaInverted>("refract: eta inverted (n1/n2 swapped)");
    caught::<m::RefractNanUnderTotalInternalReflection>("refract: total internal reflection not handled (NaN)");
    caught::<m::RefractAnywayUnderTotalInternalReflection>("refract: refracts anyway under total internal reflection");
}

#[test]
fn every_mutant_of_fresnel_is_caught() {
    caught::<m::FresnelIndicesSwappedInSnell>("fresnel_dielectric: the indices swapped in Snell's law");
    caught::<m::FresnelCosinesExchangedInRp>("fresnel_dielectric: the transmitted cosine for the incident one in r_p");
    caught::<m::FresnelSchlick>("fresnel_dielectric: Schlick's approximation");
    caught::<m::FresnelSchlickR0NotSquared>("fresnel_dielectric: Schlick's approximation with r0 not squared");
    caught::<m::FresnelNanUnderTotalInternalReflection>(
        "fresnel_dielectric: total internal reflection not handled (NaN)",
    );
}

#[test]
fn every_mutant_of_scatter_is_caught() {
    caught::<m::MirrorGivenTheRayDirection>("scatter: the mirror given the ray's direction for wo");
    caught::<m::LambertianAroundTheGivenNormal>("scatter: Lambertian around the normal not turned to wo");
    caught::<m::LambertianUniformWeightedKd>("scatter: Lambertian with uniform directions weighted kd");
    caught::<m::GlassIndicesSwapped>("scatter: glass with the indices of refraction swapped");
    caught::<m::GlassFresnelAtTheTransmittedAngle>("scatter: Fresnel at the transmitted angle");
    caught::<m::GlassShareCountedTwice>("scatter: Fresnel's share in the choice and in the weight");
    caught::<m::GlassAbsorbsUnderTotalInternalReflection>("scatter: total internal reflection ends the path");
    caught::<m::GlassHalfAndHalfUnweighted>("scatter: reflect or refract half and half, unweighted");
    caught::<m::GlassAlwaysRefracts>("scatter: glass refracts whenever it can");
}

#[test]
fn every_mutant_of_radiance_is_caught() {
    caught::<m::EmissionFromBothSides>("radiance: emission counted on both sides (two-sided emitters)");
    caught::<m::NextEventEstimationToo>("radiance: next-event estimation added (direct light counted twice)");
    caught::<m::RouletteWithoutDividing>("radiance: Russian roulette without dividing");
    caught::<m::OneSegmentShort>("radiance: one segment short of --ray-depth");
    caught::<m::NewRayFromTheWrongSide>("radiance: the new ray starts on the wrong side");
    caught::<m::RefractedRayFromTheNearSide>("radiance: refracted rays start on the near side");
    caught::<m::BackgroundForEveryEscape>("radiance: the background for every escaped bounce");
    caught::<m::AlwaysLambertian>("radiance: every surface Lambertian (illum ignored)");
}

#[test]
fn every_alternative_passes_every_check() {
    accepted::<alt::ReflectByParts>("reflect from the normal and tangent parts");
    accepted::<alt::RefractByParts>("refract from the tangent part");
    accepted::<alt::FresnelRelativeIndex>("fresnel_dielectric with the relative index eta_t / eta_i");
    accepted::<alt::GlassHalfAndHalf>("scatter: glass half and half, weighted 2F and 2(1 - F)");
    accepted::<alt::LambertianAzimuthFirst>("scatter: the cosine lobe by its inverse CDF, azimuth first");
    accepted::<alt::RouletteBeforeTheBounce>("radiance: Russian roulette before the bounce");
}

/// Provided code, not the student's: `Surface::of` reads the MTL `illum` as the lesson's table
/// says. Tested here, with the instructors' tests, rather than among step 06's, where it would
/// pass before the student has written anything.
#[test]
fn provided_surface_of_follows_the_illum_table() {
    use glam::Vec3;
    use step06_pure_path_tracing::Surface;
    use trax_sim::context::Material;
    let material = |illum: i32, ni: f32| Material {
        illum,
        ka: Vec3::ZERO,
        kd: Vec3::splat(0.3),
        ks: Vec3::splat(0.9),
        ni,
        emission: Vec3::ZERO,
    };
    for illum in [0, 1, 2, 8, 9, 10] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Lambertian { kd: Vec3::splat(0.3) }, "illum {illum}");
    }
    for illum in [3, 5] {
        assert_eq!(Surface::of(&material(illum, 1.5)), Surface::Mirror { ks: Vec3::splat(0.9) }, "illum {illum}");
    }
    for illum in [4, 6, 7] {
        assert_eq!(Surface::of(&material(illum, 1.33)), Surface::Dielectric { ior: 1.33 }, "illum {illum}");
        // no usable index: glass
        for ni in [1.0, 0.5, f32::NAN] {
            assert_eq!(
                Surface::of(&material(illum, ni)),
                Surface::Dielectric { ior: Surface::DEFAULT_IOR },
                "illum {illum}, Ni {ni}"
            );
        }
    }
}

#[test]
fn no_mutant_is_blamed_on_an_earlier_step() {
    let mutants = "any mutant of step 06";
    assert_not_blamed_on("step 01", mutants, step01());
    assert_not_blamed_on("step 02", mutants, step02());
    assert_not_blamed_on("step 03", mutants, step03());
    assert_not_blamed_on("step 04", mutants, step04());
    assert_not_blamed_on("step 05", mutants, step05());
}

/// Step 01's checks on step 01's reference functions.
fn step01() -> Vec<Check<'static>> {
    use step01_checks as c;
    let s = &step01_pixel_sampling::PIXEL_SAMPLING;
    vec![
        check("pixel_centre_is_the_middle_of_the_pixel", move || c::pixel_centre_is_the_middle_of_the_pixel(s)),
        check("pixel_offset_stays_in_the_pixel", move || c::pixel_offset_stays_in_the_pixel(s)),
        check("pixel_offset_is_uniform_over_the_pixel", move || c::pixel_offset_is_uniform_over_the_pixel(s)),
        check("the_kernel_samples_the_whole_pixel", move || c::the_kernel_samples_the_whole_pixel(s)),
        check("jittered_offset_gives_each_stratum_one_sample", move || {
            c::jittered_offset_gives_each_stratum_one_sample(s)
        }),
        check("jittered_offset_is_uniform_within_each_stratum", move || {
            c::jittered_offset_is_uniform_within_each_stratum(s)
        }),
    ]
}

/// Step 02's checks on step 02's reference functions.
fn step02() -> Vec<Check<'static>> {
    use step02_checks as c;
    let f = &step02_box_filter::FILTERING;
    vec![
        check("box_filter_averages_num_samples_samples_of_the_pixel", move || {
            c::box_filter_averages_num_samples_samples_of_the_pixel(f)
        }),
        check("box_filter_gives_a_half_covered_pixel_its_binomial_spread", move || {
            c::box_filter_gives_a_half_covered_pixel_its_binomial_spread(f)
        }),
        check("box_filter_jittered_averages_one_sample_a_stratum", move || {
            c::box_filter_jittered_averages_one_sample_a_stratum(f)
        }),
        check("box_filter_jittered_gives_a_half_covered_pixel_its_spread", move || {
            c::box_filter_jittered_gives_a_half_covered_pixel_its_spread(f)
        }),
        check("filter_weight_vanishes_at_the_radius_and_integrates_to_one", move || {
            c::filter_weight_vanishes_at_the_radius_and_integrates_to_one(f)
        }),
        check("filter_weight_has_the_lectures_shapes", move || c::filter_weight_has_the_lectures_shapes(f)),
        check("filter_weight_counts_each_box_sample_in_its_own_pixel", move || {
            c::filter_weight_counts_each_box_sample_in_its_own_pixel(f)
        }),
        check("splat_filters_reproduce_a_constant", move || c::splat_filters_reproduce_a_constant(f)),
        check("box_splat_gives_the_box_filters_image", move || c::box_splat_gives_the_box_filters_image(f)),
        check("tent_and_gaussian_spill_an_edge_into_the_next_pixel", move || {
            c::tent_and_gaussian_spill_an_edge_into_the_next_pixel(f)
        }),
    ]
}

/// Step 03's checks on step 03's reference functions.
fn step03() -> Vec<Check<'static>> {
    use step03_checks as c;
    use step03_orthonormal_basis::{Onb, smallest_axis};
    vec![
        check("smallest_axis_picks_the_smallest_component_in_size", || {
            c::smallest_axis_picks_the_smallest_component_in_size(smallest_axis)
        }),
        check("basis_keeps_the_normal_as_z", || c::basis_keeps_the_normal_as_z(Onb::from_normal, "Onb::from_normal")),
        check("basis_is_orthonormal", || c::basis_is_orthonormal(Onb::from_normal, "Onb::from_normal")),
        check("basis_is_right_handed", || c::basis_is_right_handed(Onb::from_normal, "Onb::from_normal")),
        check("to_world_combines_the_frame_vectors", || {
            c::to_world_combines_the_frame_vectors(Onb::to_world, "Onb::to_world")
        }),
        check("to_local_finds_the_coordinates_in_the_frame", || {
            c::to_local_finds_the_coordinates_in_the_frame(Onb::to_local, "Onb::to_local")
        }),
    ]
}

/// Step 04's checks on step 04's reference functions.
fn step04() -> Vec<Check<'static>> {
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

/// Step 05's checks on step 05's reference functions.
fn step05() -> Vec<Check<'static>> {
    use step05_checks::{cornell, direct_light, furnace, glowing_sphere, light_sampling};
    use step05_kajiya_path_tracing::{
        Kajiya, KajiyaSettings, choose_light, emitted, pick_emitter, radiance, sample_triangle, termination,
        triangle_pdf,
    };
    use trax_sim::prelude::Kernel;
    fn kajiya(settings: KajiyaSettings) -> Box<dyn Kernel> {
        Box::new(Kajiya { settings })
    }
    vec![
        check("sample_triangle_is_uniform", || light_sampling::sample_triangle_is_uniform(sample_triangle)),
        check("triangle_pdf_is_one_over_the_area", || light_sampling::triangle_pdf_is_one_over_the_area(triangle_pdf)),
        check("emitted_is_one_sided", || light_sampling::emitted_is_one_sided(emitted)),
        check("choose_light_reports_its_probability", || {
            light_sampling::choose_light_reports_its_probability(choose_light)
        }),
        check("pick_emitter_picks_by_area", || light_sampling::pick_emitter_picks_by_area(pick_emitter)),
        check("termination_rules", || {
            light_sampling::termination_rules(&|settings, attenuation, segments, rng| {
                termination(settings, attenuation, segments, rng)
            })
        }),
        check("one_triangle_gives_lamberts_irradiance", || {
            direct_light::one_triangle_gives_lamberts_irradiance(&kajiya)
        }),
        check("unequal_triangles_give_the_sum_of_their_irradiances", || {
            direct_light::unequal_triangles_give_the_sum_of_their_irradiances(&kajiya)
        }),
        check("a_point_and_an_area_light_add_up", || direct_light::a_point_and_an_area_light_add_up(&kajiya)),
        check("depth_one_shows_only_the_lights_seen_directly", || {
            direct_light::depth_one_shows_only_the_lights_seen_directly(&kajiya)
        }),
        check("depth_two_is_step_01s_direct_light", || {
            direct_light::depth_two_is_step_01s_direct_light(&radiance, &kajiya)
        }),
        check("each_bounce_adds_kd_of_the_light_before_it", || {
            furnace::each_bounce_adds_kd_of_the_light_before_it(&kajiya)
        }),
        check("russian_roulette_leaves_the_mean_alone", || furnace::russian_roulette_leaves_the_mean_alone(&kajiya)),
        check("a_minimum_attenuation_loses_light", || furnace::a_minimum_attenuation_loses_light(&kajiya)),
        check("gi_rays_average_the_indirect_light", || furnace::gi_rays_average_the_indirect_light(&kajiya)),
        check("emission_counts_once_with_next_event_estimation", || {
            glowing_sphere::emission_counts_once_with_next_event_estimation(&kajiya)
        }),
        check("russian_roulette_keeps_the_glow", || glowing_sphere::russian_roulette_keeps_the_glow(&kajiya)),
        check("the_box_renders_without_nan_or_infinity", || cornell::the_box_renders_without_nan_or_infinity(&kajiya)),
        check("depth_one_shows_the_light_and_nothing_else", || {
            cornell::depth_one_shows_the_light_and_nothing_else(&radiance)
        }),
        check("gi_rays_and_more_samples_agree_in_the_box", || {
            cornell::gi_rays_and_more_samples_agree_in_the_box(&kajiya, &radiance)
        }),
    ]
}
