//! Step 02's checks, listed once: [`Filtering`] (the box filter, the jittered box filter and the
//! filters' weight) as the catalogue's [`Implementation`], its traced reference, and which of its
//! functions a mutant changes.

use std::ptr::fn_addr_eq;
use std::sync::OnceLock;

use step02_box_filter::FILTERING;
pub use step02_box_filter::Filtering;

use crate::{Calls, Check, Implementation, PartSet, Trace, function, image, reference};

// Step 02's public checks (`steps/02-box-filter/tests/checks/`).
#[path = "../../steps/02-box-filter/tests/checks/mod.rs"]
pub mod checks;

/// The functions of step 02, as [`PartSet`] indices.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Part {
    BoxFilter,
    BoxFilterJittered,
    Weight,
}

/// The reference solution, step 02's own functions: build implementations from it
/// ([`Implementation::reference`]).
pub static REFERENCE: Filtering = FILTERING;

static CALLS: Calls = Calls::new();

/// The reference, each function noting its calls.
const TRACED: Filtering = Filtering {
    box_filter: traced!(CALLS, Part::BoxFilter, FILTERING.box_filter, (ctx, px, shade)),
    box_filter_jittered: traced!(CALLS, Part::BoxFilterJittered, FILTERING.box_filter_jittered, (ctx, px, shade)),
    weight: traced!(CALLS, Part::Weight, FILTERING.weight, (filter, dx, dy)),
};

impl Implementation for Filtering {
    const STEP: &'static str = "step 02";
    fn reference() -> Filtering {
        REFERENCE
    }

    fn checks(self) -> Vec<Check<'static>> {
        let f = self;
        vec![
            function("box_filter_averages_num_samples_samples_of_the_pixel", move || {
                checks::box_filter_averages_num_samples_samples_of_the_pixel(&f)
            }),
            image("box_filter_gives_a_half_covered_pixel_its_binomial_spread", move || {
                checks::box_filter_gives_a_half_covered_pixel_its_binomial_spread(&f)
            }),
            function("box_filter_jittered_averages_one_sample_a_stratum", move || {
                checks::box_filter_jittered_averages_one_sample_a_stratum(&f)
            }),
            image("box_filter_jittered_gives_a_half_covered_pixel_its_spread", move || {
                checks::box_filter_jittered_gives_a_half_covered_pixel_its_spread(&f)
            }),
            function("filter_weight_vanishes_at_the_radius_and_integrates_to_one", move || {
                checks::filter_weight_vanishes_at_the_radius_and_integrates_to_one(&f)
            }),
            function("filter_weight_has_the_lectures_shapes", move || {
                checks::filter_weight_has_the_lectures_shapes(&f)
            }),
            function("filter_weight_counts_each_box_sample_in_its_own_pixel", move || {
                checks::filter_weight_counts_each_box_sample_in_its_own_pixel(&f)
            }),
            image("splat_filters_reproduce_a_constant", move || checks::splat_filters_reproduce_a_constant(&f)),
            image("box_splat_gives_the_box_filters_image", move || checks::box_splat_gives_the_box_filters_image(&f)),
            image("tent_and_gaussian_spill_an_edge_into_the_next_pixel", move || {
                checks::tent_and_gaussian_spill_an_edge_into_the_next_pixel(&f)
            }),
            reference("reference_image::box_filter_matches_the_reference_image", move || {
                checks::reference_image::box_filter_matches_the_reference_image(&f)
            }),
            reference("reference_image::tent_splat_matches_the_reference_image", move || {
                checks::reference_image::tent_splat_matches_the_reference_image(&f)
            }),
        ]
    }

    fn changed(&self) -> PartSet {
        let Filtering { box_filter, box_filter_jittered, weight } = *self;
        let r = REFERENCE;
        PartSet::EMPTY
            .with_if(!fn_addr_eq(box_filter, r.box_filter), Part::BoxFilter as usize)
            .with_if(!fn_addr_eq(box_filter_jittered, r.box_filter_jittered), Part::BoxFilterJittered as usize)
            .with_if(!fn_addr_eq(weight, r.weight), Part::Weight as usize)
    }

    fn trace() -> &'static Trace {
        static TRACE: OnceLock<Trace> = OnceLock::new();
        TRACE.get_or_init(|| Trace::record(&CALLS, TRACED.checks()))
    }
}
