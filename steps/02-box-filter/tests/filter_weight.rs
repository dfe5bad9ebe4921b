//! `Filter::weight` (extra credit): the box, tent and Gaussian weights, alone and splatted into
//! images. `tent_and_gaussian_spill_an_edge_into_the_next_pixel` compares a mean with a tolerance
//! of 5 measured standard deviations (stated in the check).

#[path = "checks/mod.rs"]
mod checks;

use step02_box_filter::FILTERING;

#[test]
fn filter_weight_vanishes_at_the_radius_and_integrates_to_one() {
    checks::filter_weight_vanishes_at_the_radius_and_integrates_to_one(&FILTERING);
}

#[test]
fn filter_weight_has_the_lectures_shapes() {
    checks::filter_weight_has_the_lectures_shapes(&FILTERING);
}

#[test]
fn filter_weight_counts_each_box_sample_in_its_own_pixel() {
    checks::filter_weight_counts_each_box_sample_in_its_own_pixel(&FILTERING);
}

#[test]
fn splat_filters_reproduce_a_constant() {
    checks::splat_filters_reproduce_a_constant(&FILTERING);
}

#[test]
fn box_splat_gives_the_box_filters_image() {
    checks::box_splat_gives_the_box_filters_image(&FILTERING);
}

#[test]
fn tent_and_gaussian_spill_an_edge_into_the_next_pixel() {
    checks::tent_and_gaussian_spill_an_edge_into_the_next_pixel(&FILTERING);
}
