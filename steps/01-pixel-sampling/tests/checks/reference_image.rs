//! The kernel against the reference image of the Cornell box that the step ships
//! (`references/step01-cornell.*.exr`, made by the reference solution): the same picture in
//! distribution, block by block, whatever order the random numbers are drawn in.

use step01_pixel_sampling::PixelSampling;
use trax_testkit::references::reference_image;

use super::level;

/// The step's kernel (one uniform random sample a pixel through `pixel_centre` and
/// `pixel_offset`, the pre-GI shading) renders the Cornell box as the reference solution does:
/// 32 x 32 pixels, 512 replicates of one sample each, compared in 16 blocks of 8 x 8 pixels and
/// 3 channels, at [`level`] for the whole comparison (one of the step's statistical tests). It
/// detects a shift of a block's mean of about 2 % half the time (the catalogue's tests assert
/// the number; the settings are `trax_testkit::references`'s `step01-cornell`).
///
/// Catches what moves light between pixels: samples outside their pixel (an offset over two
/// pixels' width, the image shifted by half a pixel), rows and columns swapped, samples crowded
/// to a corner, which the pixel's own tests may not see in a picture with edges.
pub fn the_kernel_matches_the_reference_image(s: &PixelSampling) {
    reference_image("step01-cornell").check(
        "step01-the_kernel_matches_the_reference_image",
        "the step 01 kernel (pixel_centre, pixel_offset)",
        s,
        level(),
    );
}
