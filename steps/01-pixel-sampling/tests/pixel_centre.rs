//! `pixel_centre`: the centre of every pixel is the middle of its footprint on the image plane.

#[path = "checks/mod.rs"]
mod checks;

use step01_pixel_sampling::PIXEL_SAMPLING;

#[test]
fn pixel_centre_is_the_middle_of_the_pixel() {
    checks::pixel_centre_is_the_middle_of_the_pixel(&PIXEL_SAMPLING);
}
