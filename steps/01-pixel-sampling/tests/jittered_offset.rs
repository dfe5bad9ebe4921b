//! `jittered_offset` (extra credit): one sample in each stratum, uniform inside it. The
//! statistical test runs at the level `checks::level()`, Šidák's share of `checks::ALPHA` over
//! all of step 01's statistical tests.

#[path = "checks/mod.rs"]
mod checks;

use step01_pixel_sampling::PIXEL_SAMPLING;

#[test]
fn jittered_offset_gives_each_stratum_one_sample() {
    checks::jittered_offset_gives_each_stratum_one_sample(&PIXEL_SAMPLING);
}

#[test]
fn jittered_offset_is_uniform_within_each_stratum() {
    checks::jittered_offset_is_uniform_within_each_stratum(&PIXEL_SAMPLING);
}
