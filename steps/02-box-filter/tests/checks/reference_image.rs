//! The box filter's and the tent filter's kernels against the reference images of the Cornell
//! box that the step ships (`references/step02-cornell-box.*.exr`, `step02-cornell-tent.*`,
//! made by the reference solution): the same pictures in distribution, block by block, whatever
//! order the random numbers are drawn in.

use step02_box_filter::{Filter, Filtering};
use trax_sim::prelude::*;
use trax_testkit::references::reference_image;

use super::level;

/// The box filter's kernel (`box_filter` of the direct shading) renders the Cornell box as the
/// reference solution does: 32 x 32 pixels, 8 replicates of 48 samples a pixel, compared in 16
/// blocks of 8 x 8 pixels and 3 channels at [`level`] for the whole comparison (one of the
/// step's statistical tests). It detects a shift of a block's mean of about 2 % half the time
/// (asserted by the catalogue's tests; the settings are `trax_testkit::references`'s
/// `step02-cornell-box`).
///
/// Catches a mean that is not one: dividing by one sample too few or too many, weighting the
/// first sample twice, samples drawn outside the pixel (light moved between pixels at edges).
pub fn box_filter_matches_the_reference_image(f: &Filtering) {
    let f = *f;
    let kernel = move |ctx: &mut ThreadContext, px: Pixel| f.shade_box(ctx, px);
    reference_image("step02-cornell-box").check(
        "step02-box_filter_matches_the_reference_image",
        "box_filter in the step 02 kernel",
        &kernel,
        level(),
    );
}

/// The tent filter of radius 1 pixel, splatted with the `Filter::weight` under test, renders the
/// Cornell box as the reference solution does: 32 x 32 pixels, 8 replicates of 32 samples a
/// pixel, 16 blocks of 8 x 8, at [`level`] (one test). It detects a shift of a block's mean of
/// about 2 % half the time (`step02-cornell-tent`).
///
/// Catches a tent of another width or shape where the image has edges (a wider tent blurs the
/// walls' edges into each other), weights that favour one side.
pub fn tent_splat_matches_the_reference_image(f: &Filtering) {
    let kernel = f.splat(Filter::Tent { radius: 1.0 });
    reference_image("step02-cornell-tent").check(
        "step02-tent_splat_matches_the_reference_image",
        "Filter::weight (the tent of radius 1) in the step 02 splatting kernel",
        &kernel,
        level(),
    );
}
