//! The ambient-occlusion kernels against the reference image of the Cornell box that the step
//! ships (`references/step04-cornell-cosine.*.exr`, made by the reference solution with
//! cosine-weighted directions): the same picture in distribution, block by block. Both samplers
//! estimate the same ambient occlusion, so the uniform one is held to the same image.

use trax_sim::prelude::*;
use trax_testkit::references::reference_image;

use super::level;

/// The kernels with cosine-weighted and with uniform directions each render the Cornell box as
/// the reference solution does: 32 x 32 pixels, 8 replicates of 56 samples a pixel, compared in
/// 16 blocks of 8 x 8 pixels and 3 channels; two comparisons, each at [`level`]. The cosine
/// kernel's detects a shift of a block's mean of about 2 % half the time, the uniform one's
/// (noisier) about 3 % (asserted by the catalogue's tests; the settings are
/// `trax_testkit::references`'s `step04-cornell-cosine`).
///
/// Catches an estimate that is biased in corners only: a pdf off by a constant, directions
/// crowded toward the normal or the horizon and weighted as if not, occlusion rays that start
/// inside the surface.
pub fn the_kernels_match_the_reference_image(cosine: &dyn Kernel, uniform: &dyn Kernel) {
    let reference = reference_image("step04-cornell-cosine");
    for (kernel, sampler) in [(cosine, "cosine"), (uniform, "uniform")] {
        reference.check(
            &format!("step04-the_kernels_match_the_reference_image-{sampler}"),
            &format!("ambient_visibility with the {sampler} sampler in the step 04 kernel"),
            kernel,
            level(),
        );
    }
}
