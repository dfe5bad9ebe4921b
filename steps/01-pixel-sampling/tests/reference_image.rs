//! The kernel on the Cornell box against the step's reference image (`references/`), block by
//! block: the same picture up to noise.

#[path = "checks/mod.rs"]
mod checks;

use step01_pixel_sampling::PIXEL_SAMPLING;

#[test]
fn the_kernel_matches_the_reference_image() {
    checks::reference_image::the_kernel_matches_the_reference_image(&PIXEL_SAMPLING);
}
