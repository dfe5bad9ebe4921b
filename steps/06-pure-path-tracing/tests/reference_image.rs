//! `radiance` in the step's kernel against the step's reference images (`references/`), block
//! by block: the Cornell box and the caustics scene, the same pictures up to noise (the checks
//! are in `checks/reference_image.rs`).

mod checks;

use step06_pure_path_tracing::radiance;

#[test]
fn radiance_matches_the_cornell_box_reference() {
    checks::reference_image::radiance_matches_the_cornell_box_reference(radiance);
}

#[test]
fn radiance_matches_the_caustics_reference() {
    checks::reference_image::radiance_matches_the_caustics_reference(radiance);
}
