//! Step 03's checks against the catalogue: every planted mistake fails at least one of them,
//! every alternative construction passes them all.
//!
//! "Not blamed on an earlier step" is asserted against the checks of steps 01 and 02. It holds
//! by construction, since those checks call only their own step's functions, which no mutant of
//! this step changes; it is asserted so that it stays so.
//!
//! Run with `--nocapture` to see which checks catch each mutant.

#[path = "../../steps/03-orthonormal-basis/tests/checks/mod.rs"]
mod checks;
#[path = "../../steps/01-pixel-sampling/tests/checks/mod.rs"]
mod step01_checks;
#[path = "../../steps/02-box-filter/tests/checks/mod.rs"]
mod step02_checks;

use glam::Vec3;
use step03_orthonormal_basis::{Onb, show_tangent, smallest_axis};
use trax_catalogue::step03::{alternatives, mutants};
use trax_catalogue::{assert_accepted, assert_caught, assert_not_blamed_on, check};
use trax_sim::prelude::*;

/// The functions a student writes in step 03.
/// A named check, as the catalogue's assertions take it.
type Check = (&'static str, Box<dyn FnOnce()>);
type Checks = Vec<Check>;

#[derive(Clone, Copy)]
struct Step03 {
    smallest_axis: fn(Vec3) -> Vec3,
    from_normal: fn(Vec3) -> Onb,
    to_world: fn(&Onb, Vec3) -> Vec3,
    to_local: fn(&Onb, Vec3) -> Vec3,
}

const REFERENCE: Step03 =
    Step03 { smallest_axis, from_normal: Onb::from_normal, to_world: Onb::to_world, to_local: Onb::to_local };

/// Every check of the step, on `s`.
fn all_checks(s: Step03) -> Checks {
    let basis = s.from_normal;
    vec![
        check("smallest_axis_picks_the_smallest_component_in_size", move || {
            checks::smallest_axis_picks_the_smallest_component_in_size(s.smallest_axis)
        }),
        check("basis_keeps_the_normal_as_z", move || checks::basis_keeps_the_normal_as_z(basis, "Onb::from_normal")),
        check("basis_is_orthonormal", move || checks::basis_is_orthonormal(basis, "Onb::from_normal")),
        check("basis_is_right_handed", move || checks::basis_is_right_handed(basis, "Onb::from_normal")),
        check("to_world_combines_the_frame_vectors", move || {
            checks::to_world_combines_the_frame_vectors(s.to_world, "Onb::to_world")
        }),
        check("to_local_finds_the_coordinates_in_the_frame", move || {
            checks::to_local_finds_the_coordinates_in_the_frame(s.to_local, "Onb::to_local")
        }),
        check("kernel_colours_show_a_frame_around_the_normal", move || {
            let kernel_x = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.x);
            let kernel_y = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.y);
            checks::kernel_colours_show_a_frame_around_the_normal(&kernel_x, &kernel_y, "Onb::from_normal")
        }),
        check("kernel_samples_repeat_the_centre_ray", move || {
            let kernel = move |ctx: &mut ThreadContext, px: Pixel| show_tangent(ctx, px, basis, |b| b.x);
            checks::kernel_samples_repeat_the_centre_ray(&kernel)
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

#[test]
fn the_reference_solution_passes_every_check() {
    assert_accepted("the reference solution", all_checks(REFERENCE));
}

#[test]
fn every_mutant_is_caught() {
    let cases: [(&str, Step03); 10] = [
        (
            "smallest_axis with slide 21's signed comparison",
            Step03 { smallest_axis: mutants::slide_axis, from_normal: mutants::from_normal_slide_axis, ..REFERENCE },
        ),
        (
            "smallest_axis picking the largest component",
            Step03 {
                smallest_axis: mutants::largest_axis,
                from_normal: mutants::from_normal_largest_axis,
                ..REFERENCE
            },
        ),
        ("from_normal with x not normalised", Step03 { from_normal: mutants::unnormalised, ..REFERENCE }),
        ("from_normal with the normal in x, z not n", Step03 { from_normal: mutants::normal_in_x, ..REFERENCE }),
        ("from_normal with y = x × n (left-handed)", Step03 { from_normal: mutants::left_handed, ..REFERENCE }),
        (
            "from_normal as Frisvad's frame (inaccurate next to -z)",
            Step03 { from_normal: mutants::frisvad, ..REFERENCE },
        ),
        ("to_world as the transpose", Step03 { to_world: mutants::to_world_transposed, ..REFERENCE }),
        ("to_world without the normal's part", Step03 { to_world: mutants::to_world_without_z, ..REFERENCE }),
        ("to_local with x and y swapped", Step03 { to_local: mutants::to_local_swapped, ..REFERENCE }),
        ("to_local as the combination to_world makes", Step03 { to_local: mutants::to_local_as_to_world, ..REFERENCE }),
    ];
    for (name, s) in cases {
        assert_caught(name, all_checks(s));
    }
    // Steps 01 and 02's checks read only their own step's functions, the same for every mutant
    // here: once is enough (a check is deterministic: the same functions, the same verdict).
    assert_not_blamed_on("step 01", "the mutants of step 03", step01_checks());
    assert_not_blamed_on("step 02", "the mutants of step 03", step02_checks());
}

#[test]
fn every_alternative_passes_every_check() {
    let cases: [(&str, Step03); 4] = [
        ("from_normal as Duff et al.'s frame", Step03 { from_normal: alternatives::duff, ..REFERENCE }),
        (
            "from_normal by Gram-Schmidt on the smallest axis",
            Step03 { from_normal: alternatives::gram_schmidt, ..REFERENCE },
        ),
        (
            "smallest_axis breaking ties toward the first axis",
            Step03 {
                smallest_axis: alternatives::smallest_axis_first_of_ties,
                from_normal: alternatives::from_normal_first_of_ties,
                ..REFERENCE
            },
        ),
        (
            "to_world and to_local as matrix products",
            Step03 { to_world: alternatives::to_world_matrix, to_local: alternatives::to_local_matrix, ..REFERENCE },
        ),
    ];
    for (name, s) in cases {
        assert_accepted(name, all_checks(s));
    }
}
