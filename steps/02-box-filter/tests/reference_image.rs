//! The box and tent filters' kernels on the Cornell box against the step's reference images
//! (`references/`), block by block: the same pictures up to noise.

#[path = "checks/mod.rs"]
mod checks;

use step02_box_filter::FILTERING;

#[test]
fn box_filter_matches_the_reference_image() {
    checks::reference_image::box_filter_matches_the_reference_image(&FILTERING);
}

#[test]
fn tent_splat_matches_the_reference_image() {
    checks::reference_image::tent_splat_matches_the_reference_image(&FILTERING);
}
