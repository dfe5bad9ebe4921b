//! `pixel_offset`, and the kernel built from it and `pixel_centre`: random points stay in their
//! pixel, cover all of it, and are uniform there. The statistical tests run at the level
//! `checks::level()`, Šidák's share of `checks::ALPHA` over all of step 01's statistical tests.

#[path = "checks/mod.rs"]
mod checks;

use step01_pixel_sampling::PIXEL_SAMPLING;

#[test]
fn pixel_offset_stays_in_the_pixel() {
    checks::pixel_offset_stays_in_the_pixel(&PIXEL_SAMPLING);
}

#[test]
fn pixel_offset_is_uniform_over_the_pixel() {
    checks::pixel_offset_is_uniform_over_the_pixel(&PIXEL_SAMPLING);
}

#[test]
fn the_kernel_samples_the_whole_pixel() {
    checks::the_kernel_samples_the_whole_pixel(&PIXEL_SAMPLING);
}
