//! The path tracer against the reference image of the Cornell box that the step ships
//! (`references/step05-cornell.*.exr`, made by the reference solution): the same picture in
//! distribution, block by block, whatever order the random numbers are drawn in.

use step05_kajiya_path_tracing::KajiyaSettings;
use trax_testkit::references::reference_image;

use super::{MakeKernel, level};

/// The kernel with the default settings (Russian roulette from 5 segments) renders the Cornell
/// box, both its lights, paths of up to 8 segments, as the reference solution does: 32 x 32
/// pixels, 8 replicates of 96 samples a pixel, compared in 16 blocks of 8 x 8 pixels and 3
/// channels at [`level`] for the whole comparison (one of the step's statistical tests). It
/// detects a shift of a block's mean of about 2 % half the time (asserted by the catalogue's
/// tests; the settings are `trax_testkit::references`'s `step05-cornell`).
///
/// The closed-form checks judge the path tracer in grey spheres; this one judges it where the
/// walls have colour, the blocks cast shadows and the light is a small triangle pair: a bias of
/// a few percent anywhere in the picture (light lost at a vertex, a probability forgotten, a
/// bounce's colour taken from the wrong surface) shows here.
pub fn kajiya_matches_the_reference_image(make: MakeKernel) {
    reference_image("step05-cornell").check(
        "step05-kajiya_matches_the_reference_image",
        "radiance and continue_path in the step 05 kernel",
        &*make(KajiyaSettings::DEFAULT),
        level(),
    );
}
