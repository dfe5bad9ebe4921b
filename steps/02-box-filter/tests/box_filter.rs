//! `box_filter`: the mean of `num_samples` samples of the pixel, and the spread a half-covered
//! pixel must show. The statistical test runs at the level `checks::level()`, Šidák's share of
//! `checks::ALPHA` over all of step 02's statistical tests.

#[path = "checks/mod.rs"]
mod checks;

use step02_box_filter::FILTERING;

#[test]
fn box_filter_averages_num_samples_samples_of_the_pixel() {
    checks::box_filter_averages_num_samples_samples_of_the_pixel(&FILTERING);
}

#[test]
fn box_filter_gives_a_half_covered_pixel_its_binomial_spread() {
    checks::box_filter_gives_a_half_covered_pixel_its_binomial_spread(&FILTERING);
}
