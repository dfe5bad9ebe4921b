//! Step 04's checks against the catalogue: every planted mistake fails at least one of them and
//! none of the earlier steps'; every alternative passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01, 02 and 03. It
//! holds by construction, since those checks call only their own step's functions, which no
//! mutant of this step changes; it is asserted so that it stays so.
//!
//! Run with `--nocapture` to see which checks catch each mutant.

#[path = "../../steps/04-hemisphere-sampling/tests/checks/mod.rs"]
mod checks;
#[path = "../../steps/01-pixel-sampling/tests/checks/mod.rs"]
mod step01_checks;
#[path = "../../steps/02-box-filter/tests/checks/mod.rs"]
mod step02_checks;
#[path = "../../steps/03-orthonormal-basis/tests/checks/mod.rs"]
mod step03_checks;

use checks::{Source, occlusion, warps};
use glam::Vec3;
use step04_hemisphere_sampling::{AoSettings, HemisphereSampler, Onb, hemisphere_direction};
use trax_catalogue::step04::{AoMistake, REFERENCE, Warps, alternatives, kernel, mutants, visibility};
use trax_catalogue::{assert_accepted, assert_caught, assert_not_blamed_on, check};
use trax_sim::prelude::*;

/// What a student writes in step 04: the warps and `ambient_visibility` (here, the reference
/// estimate on the warps with one planted mistake, or none).
/// A named check, as the catalogue's assertions take it.
type Check = (&'static str, Box<dyn FnOnce()>);
type Checks = Vec<Check>;

#[derive(Clone, Copy)]
struct Step04 {
    warps: Warps,
    ao: AoMistake,
}

const SOLUTION: Step04 = Step04 { warps: REFERENCE, ao: AoMistake::None };

fn warps(warps: Warps) -> Step04 {
    Step04 { warps, ..SOLUTION }
}

/// The functions of the step a check reads.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Part {
    Hemicube,
    UniformPdf,
    Disc,
    Project,
    Cosine,
    CosinePdf,
    Visibility,
}

/// What the ambient-occlusion checks read: the two samplers, their pdfs and the estimate (a
/// mistake in the disc or the projection reaches them through the cosine sampler, where the
/// catalogue plants it too).
const OCCLUSION: &[Part] = &[Part::Hemicube, Part::UniformPdf, Part::Cosine, Part::CosinePdf, Part::Visibility];

/// The parts in which `s` differs from the reference solution. Function pointers are compared
/// by address: two functions may share one when their code is the same, and then so is their
/// behaviour; one function may have two, and then a check runs for nothing.
fn changed(s: &Step04) -> Vec<Part> {
    let (w, r) = (&s.warps, &REFERENCE);
    let mut parts = Vec::new();
    let mut differs = |same: bool, part| {
        if !same {
            parts.push(part)
        }
    };
    differs(std::ptr::fn_addr_eq(w.hemicube, r.hemicube), Part::Hemicube);
    differs(std::ptr::fn_addr_eq(w.uniform_pdf, r.uniform_pdf), Part::UniformPdf);
    differs(std::ptr::fn_addr_eq(w.disc, r.disc), Part::Disc);
    differs(std::ptr::fn_addr_eq(w.project, r.project), Part::Project);
    differs(std::ptr::fn_addr_eq(w.cosine, r.cosine), Part::Cosine);
    differs(std::ptr::fn_addr_eq(w.cosine_pdf, r.cosine_pdf), Part::CosinePdf);
    differs(s.ao == AoMistake::None, Part::Visibility);
    parts
}

/// The checks of the step that read a part in which `s` differs from the reference solution
/// (every check, for the reference itself). The others read only the reference's functions
/// with the same seeds, so their verdict is the reference's: the checks are deterministic.
fn all_checks(s: Step04) -> Checks {
    let parts = changed(&s);
    let reference = parts.is_empty();
    every_check(s)
        .into_iter()
        .filter(|(reads, _)| reference || reads.iter().any(|p| parts.contains(p)))
        .map(|(_, c)| c)
        .collect()
}

/// Every check of the step, on `s`, with the parts it reads.
fn every_check(s: Step04) -> Vec<(&'static [Part], Check)> {
    let w = s.warps;
    let vis = move |ctx: &mut ThreadContext, sampler: HemisphereSampler, p: Vec3, n: Vec3, ao: &AoSettings| {
        visibility(ctx, &w, s.ao, sampler, p, n, ao)
    };
    vec![
        (
            &[Part::Hemicube],
            check("hemicube_directions_are_uniform_on_the_hemisphere", move || {
                warps::hemicube_directions_are_uniform_on_the_hemisphere(
                    |r: &mut Source| (w.hemicube)(r),
                    "sample_hemicube_rejection",
                )
            }),
        ),
        (
            &[Part::Hemicube],
            check("hemicube_skips_the_centre", move || {
                warps::hemicube_skips_the_centre(|r: &mut Source| (w.hemicube)(r), "sample_hemicube_rejection")
            }),
        ),
        (
            &[Part::UniformPdf],
            check("uniform_pdf_is_one_over_two_pi_on_the_hemisphere", move || {
                warps::uniform_pdf_is_one_over_two_pi_on_the_hemisphere(w.uniform_pdf, "uniform_hemisphere_pdf")
            }),
        ),
        (
            &[Part::Disc],
            check("disc_points_are_uniform_in_the_unit_disc", move || {
                warps::disc_points_are_uniform_in_the_unit_disc(|r: &mut Source| (w.disc)(r), "sample_disc_rejection")
            }),
        ),
        (
            &[Part::Disc],
            check("disc_points_exclude_the_circle", move || {
                warps::disc_points_exclude_the_circle(|r: &mut Source| (w.disc)(r), "sample_disc_rejection")
            }),
        ),
        (
            &[Part::Project],
            check("projection_lifts_the_point_straight_up", move || {
                warps::projection_lifts_the_point_straight_up(w.project, "project_to_hemisphere")
            }),
        ),
        (
            &[Part::Project],
            check("projected_disc_points_follow_the_cosine_density", move || {
                warps::projected_disc_points_follow_the_cosine_density(w.project, "project_to_hemisphere")
            }),
        ),
        (
            &[Part::Cosine],
            check("cosine_directions_follow_cos_theta_over_pi", move || {
                warps::cosine_directions_follow_cos_theta_over_pi(
                    |r: &mut Source| (w.cosine)(r),
                    "sample_cosine_hemisphere",
                )
            }),
        ),
        (
            &[Part::CosinePdf],
            check("cosine_pdf_is_cos_theta_over_pi", move || {
                warps::cosine_pdf_is_cos_theta_over_pi(w.cosine_pdf, "cosine_hemisphere_pdf")
            }),
        ),
        (
            &[],
            check("hemisphere_direction_carries_directions_to_the_normal", move || {
                warps::hemisphere_direction_carries_directions_to_the_normal(
                    hemisphere_direction,
                    Onb::from_normal,
                    "hemisphere_direction",
                )
            }),
        ),
        (OCCLUSION, check("an_open_floor_sees_everything", move || occlusion::an_open_floor_sees_everything(&vis))),
        (
            OCCLUSION,
            check("next_to_a_wall_the_estimate_is_the_exact_visibility", move || {
                occlusion::next_to_a_wall_the_estimate_is_the_exact_visibility(&vis)
            }),
        ),
        (
            OCCLUSION,
            check("both_samplers_shade_the_cornell_box_alike", move || {
                occlusion::both_samplers_shade_the_cornell_box_alike(&vis)
            }),
        ),
        (
            OCCLUSION,
            check("occlusion_only_takes_ambient_light_away", move || {
                occlusion::occlusion_only_takes_ambient_light_away(&vis)
            }),
        ),
        (
            OCCLUSION,
            check("the_kernels_render_the_cornell_box", move || {
                let cosine = kernel(w, s.ao, HemisphereSampler::Cosine);
                let uniform = kernel(w, s.ao, HemisphereSampler::Uniform);
                occlusion::the_kernels_render_the_cornell_box(&cosine, &uniform)
            }),
        ),
        (&[], check("ao_settings_follow_the_scene_size", occlusion::ao_settings_follow_the_scene_size)),
    ]
}

/// Step 03's checks on step 03's reference functions, which no mutant of this step changes.
fn step03_checks() -> Checks {
    use step03_orthonormal_basis::smallest_axis;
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

/// Step 02's checks on step 02's reference functions, which no mutant here changes.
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

/// Step 01's checks on step 01's reference functions, which no mutant here changes.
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

/// Asserts that each of `cases` fails a check of this step and none of steps 01 to 03. The
/// earlier steps' checks read only their own step's functions, the same for every mutant here,
/// so they run once for the group (a check is deterministic: the same functions, the same
/// verdict).
fn assert_all_caught(group: &str, cases: Vec<(&str, Step04)>) {
    for (name, s) in cases {
        assert_caught(name, all_checks(s));
    }
    assert_not_blamed_on("step 01", group, step01_checks());
    assert_not_blamed_on("step 02", group, step02_checks());
    assert_not_blamed_on("step 03", group, step03_checks());
}

#[test]
fn the_reference_solution_passes_every_check() {
    assert_accepted("the reference solution", all_checks(SOLUTION));
}

#[test]
fn every_mutant_of_the_uniform_sampler_is_caught() {
    assert_all_caught(
        "the mutants of the uniform sampler",
        vec![
            (
                "sample_hemicube_rejection without rejection",
                warps(Warps { hemicube: mutants::hemicube_without_rejection, ..REFERENCE }),
            ),
            (
                "sample_hemicube_rejection in the whole cube",
                warps(Warps { hemicube: mutants::hemicube_whole_cube, ..REFERENCE }),
            ),
            (
                "sample_hemicube_rejection not scaled to length 1",
                warps(Warps { hemicube: mutants::hemicube_unscaled, ..REFERENCE }),
            ),
            (
                "sample_hemicube_rejection accepting the centre",
                warps(Warps { hemicube: mutants::hemicube_accepting_the_centre, ..REFERENCE }),
            ),
            (
                "uniform_hemisphere_pdf as 1/(4π)",
                warps(Warps { uniform_pdf: mutants::uniform_pdf_of_the_sphere, ..REFERENCE }),
            ),
            (
                "uniform_hemisphere_pdf as 1/π",
                warps(Warps { uniform_pdf: mutants::uniform_pdf_one_over_pi, ..REFERENCE }),
            ),
        ],
    );
}

#[test]
fn every_mutant_of_the_cosine_sampler_is_caught() {
    // A student's sample_cosine_hemisphere calls their disc sampler and projection: a mistake in
    // either is planted in the cosine sampler too, as it would be in the student's code.
    assert_all_caught(
        "the mutants of the cosine sampler",
        vec![
            (
                "sample_disc_rejection without rejection",
                warps(Warps {
                    disc: mutants::disc_without_rejection,
                    cosine: mutants::cosine_from_the_square,
                    ..REFERENCE
                }),
            ),
            (
                "sample_disc_rejection in [0, 1)² (a quarter disc)",
                warps(Warps {
                    disc: mutants::disc_in_the_unit_square,
                    cosine: mutants::cosine_from_the_quarter_disc,
                    ..REFERENCE
                }),
            ),
            (
                "sample_disc_rejection keeping the circle (u² + v² <= 1)",
                warps(Warps {
                    disc: mutants::disc_keeping_the_circle,
                    cosine: mutants::cosine_keeping_the_circle,
                    ..REFERENCE
                }),
            ),
            (
                "project_to_hemisphere without the square root (normalised)",
                warps(Warps {
                    project: mutants::project_without_sqrt_normalised,
                    cosine: mutants::cosine_without_sqrt_normalised,
                    ..REFERENCE
                }),
            ),
            (
                "project_to_hemisphere without the square root",
                warps(Warps {
                    project: mutants::project_without_sqrt,
                    cosine: mutants::cosine_without_sqrt,
                    ..REFERENCE
                }),
            ),
            (
                "project_to_hemisphere without the clamp",
                warps(Warps {
                    project: mutants::project_without_clamp,
                    cosine: mutants::cosine_without_clamp,
                    ..REFERENCE
                }),
            ),
            (
                "sample_cosine_hemisphere with z of the wrong sign",
                warps(Warps { cosine: mutants::cosine_below, ..REFERENCE }),
            ),
            (
                "sample_cosine_hemisphere returning uniform directions",
                warps(Warps { cosine: mutants::cosine_as_uniform, ..REFERENCE }),
            ),
            (
                "cosine_hemisphere_pdf without 1/π",
                warps(Warps { cosine_pdf: mutants::cosine_pdf_without_inv_pi, ..REFERENCE }),
            ),
            (
                "cosine_hemisphere_pdf as cos θ/(2π)",
                warps(Warps { cosine_pdf: mutants::cosine_pdf_over_two_pi, ..REFERENCE }),
            ),
            (
                "cosine_hemisphere_pdf negative below the horizon",
                warps(Warps { cosine_pdf: mutants::cosine_pdf_everywhere, ..REFERENCE }),
            ),
        ],
    );
}

#[test]
fn every_mutant_of_ambient_visibility_is_caught() {
    let ao = |mistake| Step04 { ao: mistake, ..SOLUTION };
    assert_all_caught(
        "the mutants of ambient_visibility",
        vec![
            ("ambient_visibility scoring cos θ without the pdf", ao(AoMistake::CosineOnly)),
            ("ambient_visibility without the 1/π", ao(AoMistake::WithoutInvPi)),
            ("ambient_visibility with Lambert's cosine twice", ao(AoMistake::CosineTwice)),
            ("ambient_visibility not divided by the number of rays", ao(AoMistake::NotAveraged)),
            ("ambient_visibility with directions left in the local frame", ao(AoMistake::LocalDirection)),
            ("ambient_visibility without the occlusion distance", ao(AoMistake::Unlimited)),
        ],
    );
}

#[test]
fn every_alternative_passes_every_check() {
    let cases = [
        (
            "sample_hemicube_rejection drawing z first",
            warps(Warps { hemicube: alternatives::hemicube_z_first, ..REFERENCE }),
        ),
        ("uniform directions from z = u1", warps(Warps { hemicube: alternatives::uniform_from_z, ..REFERENCE })),
        ("the disc from r = √u1", warps(Warps { disc: alternatives::disc_polar, ..REFERENCE })),
        (
            "cosine directions from the inverse CDF",
            warps(Warps { cosine: alternatives::cosine_inverse_cdf, ..REFERENCE }),
        ),
        (
            "cosine directions by Malley's method on the concentric disc",
            warps(Warps { cosine: alternatives::cosine_malley_concentric, ..REFERENCE }),
        ),
        (
            "ambient_visibility with the cosine of the world direction",
            Step04 { ao: AoMistake::WorldCosine, ..SOLUTION },
        ),
    ];
    for (name, s) in cases {
        assert_accepted(name, all_checks(s));
    }
}

/// `hemisphere_direction` is provided (step 03's `to_world`), so no student writes it; its check
/// still has to be able to fail, on the mistake a later step could make with it: a direction
/// left in the local frame, around +z whatever the normal.
#[test]
fn the_frame_check_catches_a_direction_left_in_the_local_frame() {
    assert_caught(
        "hemisphere_direction returning the local direction",
        vec![check("hemisphere_direction_carries_directions_to_the_normal", || {
            warps::hemisphere_direction_carries_directions_to_the_normal(
                |_: &Onb, local: Vec3| local,
                Onb::from_normal,
                "hemisphere_direction",
            )
        })],
    );
}
