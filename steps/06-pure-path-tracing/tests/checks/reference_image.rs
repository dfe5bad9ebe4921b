//! The pure path tracer against the reference images the step ships (`references/`, made by the
//! reference solution): the Cornell box, and the caustics scene with its glass sphere and
//! mirror. The same pictures in distribution, block by block, whatever order the random numbers
//! are drawn in.

use step06_pure_path_tracing::KajiyaSettings;
use trax_testkit::references::reference_image;

use super::radiance::PathTracer;
use super::{Radiance, check_level};

/// The step's kernel around the `radiance` under test (default settings: Russian roulette from
/// 5 segments, paths of up to 8) renders the Cornell box as the reference solution does: 32 x
/// 32 pixels, 8 replicates of 128 samples a pixel, compared in 4 blocks of 16 x 16 pixels and 3
/// channels at [`check_level`] (one statistical check). It detects a shift of a block's mean of
/// about 3 % half the time (asserted by the catalogue's tests; the settings are
/// `trax_testkit::references`'s `step06-cornell`). Pure path tracing is noisy, hence the larger
/// blocks.
///
/// Catches light lost or made on Lambertian surfaces where the box has colour and shadows, the
/// emitter seen from its back, paths one segment short.
pub fn radiance_matches_the_cornell_box_reference(radiance: Radiance) {
    reference_image("step06-cornell").check(
        "step06-radiance_matches_the_cornell_box_reference",
        "radiance in the step 06 kernel",
        &PathTracer { radiance, settings: KajiyaSettings::DEFAULT },
        check_level(),
    );
}

/// The same on `scenes/caustics/` (`step06-caustics`): the glass sphere's refractions and
/// reflections, its caustic on the floor, the mirror on the red wall; 4 blocks of 16 x 16 at
/// [`check_level`], about 3 % detectable half the time.
///
/// Catches what the glass and the mirror do wrong: Fresnel's share mistaken, rays started on
/// the wrong side of a surface, glass that never reflects, a mirror reflecting the wrong way.
pub fn radiance_matches_the_caustics_reference(radiance: Radiance) {
    reference_image("step06-caustics").check(
        "step06-radiance_matches_the_caustics_reference",
        "radiance (with scatter, reflect, refract, fresnel_dielectric) in the step 06 kernel",
        &PathTracer { radiance, settings: KajiyaSettings::DEFAULT },
        check_level(),
    );
}
