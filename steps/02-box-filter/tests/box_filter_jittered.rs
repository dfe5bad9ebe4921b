//! `box_filter_jittered` (extra credit): one sample a stratum, averaged, and the smaller spread
//! it gives a half-covered pixel. The statistical test runs at the level `checks::level()`,
//! Šidák's share of `checks::ALPHA` over all of step 02's statistical tests.

#[path = "checks/mod.rs"]
mod checks;

use step02_box_filter::FILTERING;

#[test]
fn box_filter_jittered_averages_one_sample_a_stratum() {
    checks::box_filter_jittered_averages_one_sample_a_stratum(&FILTERING);
}

#[test]
fn box_filter_jittered_gives_a_half_covered_pixel_its_spread() {
    checks::box_filter_jittered_gives_a_half_covered_pixel_its_spread(&FILTERING);
}
