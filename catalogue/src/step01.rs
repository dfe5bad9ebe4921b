//! Step 01's checks, listed once: [`PixelSampling`] (the three functions of the exercise) as the
//! catalogue's [`Implementation`], its traced reference, and which of its functions a mutant
//! changes.

use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use step01_pixel_sampling::PIXEL_SAMPLING;
pub use step01_pixel_sampling::PixelSampling;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image, reference};

// Step 01's public checks (`steps/01-pixel-sampling/tests/checks/`).
#[path = "../../steps/01-pixel-sampling/tests/checks/mod.rs"]
pub mod checks;

/// The functions of step 01, as [`PartSet`] indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    PixelCentre,
    PixelOffset,
    JitteredOffset,
}

/// The reference solution, step 01's own functions: build implementations from it
/// ([`Implementation::reference`]).
pub static REFERENCE: PixelSampling = PIXEL_SAMPLING;

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls.
const TRACED: PixelSampling = PixelSampling {
    pixel_centre: traced!(CALLS, Part::PixelCentre, PIXEL_SAMPLING.pixel_centre, (i, j, w, h)),
    pixel_offset: traced!(CALLS, Part::PixelOffset, PIXEL_SAMPLING.pixel_offset, (u1, u2, iw, ih)),
    jittered_offset: traced!(CALLS, Part::JitteredOffset, PIXEL_SAMPLING.jittered_offset, (index, k, u1, u2, iw, ih)),
};

impl Implementation for PixelSampling {
    const STEP: &'static str = "step 01";
    fn reference() -> PixelSampling {
        REFERENCE
    }

    fn checks(self) -> Vec<Check<'static>> {
        let s = self;
        vec![
            function("pixel_centre_is_the_middle_of_the_pixel", move || {
                checks::pixel_centre_is_the_middle_of_the_pixel(&s)
            }),
            function("pixel_offset_stays_in_the_pixel", move || checks::pixel_offset_stays_in_the_pixel(&s)),
            function("pixel_offset_is_uniform_over_the_pixel", move || {
                checks::pixel_offset_is_uniform_over_the_pixel(&s)
            }),
            image("the_kernel_samples_the_whole_pixel", move || checks::the_kernel_samples_the_whole_pixel(&s)),
            function("jittered_offset_gives_each_stratum_one_sample", move || {
                checks::jittered_offset_gives_each_stratum_one_sample(&s)
            }),
            function("jittered_offset_is_uniform_within_each_stratum", move || {
                checks::jittered_offset_is_uniform_within_each_stratum(&s)
            }),
            reference("reference_image::the_kernel_matches_the_reference_image", move || {
                checks::reference_image::the_kernel_matches_the_reference_image(&s)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        let PixelSampling { pixel_centre, pixel_offset, jittered_offset } = *self;
        let r = REFERENCE;
        PartSet::EMPTY
            .with_if(!fn_addr_eq(pixel_centre, r.pixel_centre), Part::PixelCentre as usize)
            .with_if(!fn_addr_eq(pixel_offset, r.pixel_offset), Part::PixelOffset as usize)
            .with_if(!fn_addr_eq(jittered_offset, r.jittered_offset), Part::JitteredOffset as usize)
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, TRACED.checks()))
    }
}
