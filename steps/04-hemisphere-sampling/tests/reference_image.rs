//! The ambient-occlusion kernels on the Cornell box against the step's reference image
//! (`references/`), block by block: the same picture up to noise, with either sampler.

mod checks;

use step04_hemisphere_sampling::{COSINE, UNIFORM};

#[test]
fn the_kernels_match_the_reference_image() {
    checks::reference_image::the_kernels_match_the_reference_image(&COSINE, &UNIFORM);
}
